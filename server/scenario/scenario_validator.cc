#include "server/scenario/scenario_validator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include "absl/container/flat_hash_map.h"
#include "absl/container/flat_hash_set.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "server/physics/fire_spec.h"
#include "server/sim/cell_map.h"
#include "server/sim/emitter.h"
#include "server/sim/model_params.h"

namespace smoke::scenario {
namespace {

using smoke::sim::CellMap;
using smoke::sim::CellType;
using smoke::v1::Vec3;

constexpr std::array<const char*, 3> kAxisNames = {"x", "y", "z"};

double Component(const Vec3& v, int axis) {
  switch (axis) {
    case 0:
      return v.x();
    case 1:
      return v.y();
    default:
      return v.z();
  }
}

template <typename... Parts>
absl::Status Invalid(const Parts&... parts) {
  return absl::InvalidArgumentError(absl::StrCat(parts...));
}

std::string Indexed(absl::string_view field, int index) {
  return absl::StrCat(field, "[", index, "]");
}

// A name that other fields refer to or that outputs carry: 1 to kMaxNameBytes bytes.
absl::Status CheckName(absl::string_view path, const std::string& name) {
  if (name.empty()) return Invalid(path, ": must not be empty");
  if (name.size() > static_cast<size_t>(kMaxNameBytes)) {
    return Invalid(path, ": must be at most ", kMaxNameBytes, " bytes, got ", name.size());
  }
  return absl::OkStatus();
}

// A name that may be empty (scenario.name, room.name), at most kMaxNameBytes bytes.
absl::Status CheckOptionalName(absl::string_view path, const std::string& name) {
  return name.empty() ? absl::OkStatus() : CheckName(path, name);
}

// A repeated field's count against its limit.
absl::Status CheckCount(absl::string_view path, absl::string_view what, int count, int limit) {
  if (count <= limit) return absl::OkStatus();
  return Invalid(path, ": at most ", limit, " ", what, ", got ", count);
}

absl::Status CheckPositive(absl::string_view path, double value) {
  if (std::isfinite(value) && value > 0.0) return absl::OkStatus();
  return Invalid(path, ": must be finite and > 0, got ", value);
}

absl::Status CheckNonNegative(absl::string_view path, double value) {
  if (std::isfinite(value) && value >= 0.0) return absl::OkStatus();
  return Invalid(path, ": must be finite and >= 0, got ", value);
}

// A bare source's particle rate: [0, Emitter::kMaxRatePerS].
absl::Status CheckEmissionRate(absl::string_view path, double value) {
  if (std::isfinite(value) && value >= 0.0 && value <= sim::Emitter::kMaxRatePerS) {
    return absl::OkStatus();
  }
  return Invalid(path, ": must be in [0, ", sim::Emitter::kMaxRatePerS, "] particles/s, got ", value);
}

absl::Status CheckFinite(absl::string_view path, double value) {
  if (std::isfinite(value)) return absl::OkStatus();
  return Invalid(path, ": must be finite, got ", value);
}

absl::Status CheckFinite(absl::string_view path, const Vec3& v) {
  for (int axis = 0; axis < 3; ++axis) {
    if (absl::Status st = CheckFinite(absl::StrCat(path, ".", kAxisNames[axis]), Component(v, axis));
        !st.ok()) {
      return st;
    }
  }
  return absl::OkStatus();
}

// Room size, cell size and the grid limit: everything CellMap::Build needs to allocate.
absl::Status CheckRoomGrid(const smoke::v1::Room& room) {
  for (int axis = 0; axis < 3; ++axis) {
    if (absl::Status st = CheckPositive(absl::StrCat("room.size_m.", kAxisNames[axis]),
                                        Component(room.size_m(), axis));
        !st.ok()) {
      return st;
    }
  }
  const double h = room.cell_size_m();
  if (absl::Status st = CheckPositive("room.cell_size_m", h); !st.ok()) return st;
  const double smallest =
      std::min({room.size_m().x(), room.size_m().y(), room.size_m().z()});
  if (h > smallest) {
    return Invalid("room.cell_size_m: must not exceed the smallest room dimension (", smallest,
                   " m), got ", h);
  }
  const double n[3] = {sim::CellMap::CellsAlong(room.size_m().x(), h),
                       sim::CellMap::CellsAlong(room.size_m().y(), h),
                       sim::CellMap::CellsAlong(room.size_m().z(), h)};
  const double cells = n[0] * n[1] * n[2];
  if (cells > static_cast<double>(CellMap::kMaxInteriorCells)) {
    // Print exact integers while they are exact; beyond 2^53 the %g form is honest.
    auto count = [](double c) {
      return c < 0x1p53 ? absl::StrCat(static_cast<int64_t>(c)) : absl::StrCat(c);
    };
    return Invalid("room.cell_size_m: a grid of ", count(n[0]), " x ", count(n[1]), " x ",
                   count(n[2]), " = ", count(cells), " cells exceeds the limit of ",
                   CellMap::kMaxInteriorCells, " cells");
  }
  return absl::OkStatus();
}

// A box in the room frame: finite, min < max, inside the room.
absl::Status CheckBox(const std::string& path, const smoke::v1::Box& box,
                      const smoke::v1::Room& room) {
  if (absl::Status st = CheckFinite(path + ".min_m", box.min_m()); !st.ok()) return st;
  if (absl::Status st = CheckFinite(path + ".max_m", box.max_m()); !st.ok()) return st;
  for (int axis = 0; axis < 3; ++axis) {
    const char* a = kAxisNames[axis];
    const double lo = Component(box.min_m(), axis);
    const double hi = Component(box.max_m(), axis);
    const double size = Component(room.size_m(), axis);
    if (!(lo < hi)) {
      return Invalid(path, ": min_m.", a, " must be < max_m.", a, ", got ", lo, " >= ", hi);
    }
    if (lo < 0.0) {
      return Invalid(path, ".min_m.", a, ": must be >= 0 (inside the room), got ", lo);
    }
    if (hi > size) {
      return Invalid(path, ".max_m.", a, ": must be <= ", size, " (inside the room), got ", hi);
    }
  }
  return absl::OkStatus();
}

// How many cell centres (c + 0.5) h, c in [0, n), lie in [lo, hi], give or take the rounding
// at the ends: a bound on what CellMap::Build fills for a box, not its exact rule.
double CentresCovered(double lo, double hi, double h, double n) {
  const double first = std::max(0.0, std::ceil(lo / h - 0.5));
  const double last = std::min(n - 1.0, std::floor(hi / h - 0.5));
  return std::max(0.0, last - first + 1.0);
}

absl::Status CheckObstacles(const smoke::v1::Room& room, const ScenarioLimits& limits) {
  if (absl::Status st =
          CheckCount("room.obstacles", "obstacles", room.obstacles_size(), limits.max_obstacles);
      !st.ok()) {
    return st;
  }
  const double h = room.cell_size_m();
  const double n[3] = {sim::CellMap::CellsAlong(room.size_m().x(), h),
                       sim::CellMap::CellsAlong(room.size_m().y(), h),
                       sim::CellMap::CellsAlong(room.size_m().z(), h)};
  const double coverage_limit = kMaxObstacleCoverage * n[0] * n[1] * n[2];
  double covered = 0.0;
  for (int o = 0; o < room.obstacles_size(); ++o) {
    const smoke::v1::Box& box = room.obstacles(o);
    if (absl::Status st = CheckBox(Indexed("room.obstacles", o), box, room); !st.ok()) return st;
    double cells = 1.0;
    for (int axis = 0; axis < 3; ++axis) {
      cells *= CentresCovered(Component(box.min_m(), axis), Component(box.max_m(), axis), h,
                              n[axis]);
    }
    covered += cells;
    if (covered > coverage_limit) {
      return Invalid(Indexed("room.obstacles", o), ": the obstacles up to here cover ", covered,
                     " cells, over ", kMaxObstacleCoverage, " times the room's ",
                     n[0] * n[1] * n[2], " cells (overlapping obstacles count each time)");
    }
  }
  return absl::OkStatus();
}

// Whether some cell centre (c + 0.5) h, c in [0, n), lies in [lo, hi]: CellMap's rule.
bool CoversCentre(double lo, double hi, double h, double n);

// A name that starts CSV columns: 1-64 characters from [A-Za-z0-9_-].
absl::Status CheckColumnName(const std::string& path, const std::string& name) {
  if (name.empty() || name.size() > static_cast<size_t>(kMaxNameBytes)) {
    return Invalid(path, ": must be 1-", kMaxNameBytes, " characters, got ", name.size());
  }
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) return Invalid(path, ": only [A-Za-z0-9_-] may name a space (it names CSV columns)");
  }
  return absl::OkStatus();
}

absl::Status CheckSpaces(const smoke::v1::Room& room) {
  if (room.spaces_size() > CellMap::kMaxSpaces) {
    return Invalid("room.spaces: at most ", CellMap::kMaxSpaces, " spaces, got ",
                   room.spaces_size());
  }
  absl::flat_hash_map<absl::string_view, int> first_with_name;
  const double h = room.cell_size_m();
  for (int s = 0; s < room.spaces_size(); ++s) {
    const smoke::v1::Space& space = room.spaces(s);
    const std::string path = Indexed("room.spaces", s);
    if (absl::Status st = CheckColumnName(path + ".name", space.name()); !st.ok()) return st;
    if (auto [it, inserted] = first_with_name.emplace(space.name(), s); !inserted) {
      return Invalid(path, ".name: duplicate name \"", space.name(), "\" (also room.spaces[",
                     it->second, "])");
    }
    if (absl::Status st = CheckBox(path + ".box_m", space.box_m(), room); !st.ok()) return st;
    for (int axis = 0; axis < 3; ++axis) {
      const double lo = Component(space.box_m().min_m(), axis);
      const double hi = Component(space.box_m().max_m(), axis);
      if (!CoversCentre(lo, hi, h, CellMap::CellsAlong(Component(room.size_m(), axis), h))) {
        return Invalid(path, ".box_m: covers no cell centre along ", kAxisNames[axis], " ([", lo,
                       ", ", hi, "] m; centres lie at (i + 0.5) * ", h, " m)");
      }
    }
  }
  return absl::OkStatus();
}

// The room axes that carry an opening's u and v coordinates (see Opening in scenario.proto).
struct WallAxes {
  int u_axis;
  int v_axis;
};

bool AxesOf(smoke::v1::Wall wall, WallAxes* axes) {
  switch (wall) {
    case smoke::v1::WALL_X_MIN:
    case smoke::v1::WALL_X_MAX:
      *axes = {2, 1};
      return true;
    case smoke::v1::WALL_Z_MIN:
    case smoke::v1::WALL_Z_MAX:
      *axes = {0, 1};
      return true;
    case smoke::v1::WALL_FLOOR:
    case smoke::v1::WALL_CEILING:
      *axes = {0, 2};
      return true;
    default:
      return false;
  }
}

bool CoversCentre(double lo, double hi, double h, double n) {
  const double first = std::max(0.0, std::floor(lo / h - 0.5) - 1.0);
  // The first centre >= lo is within a few cells of `first`, whatever the rounding.
  for (double c = first; c < first + 4.0 && c < n; c += 1.0) {
    const double centre = (c + 0.5) * h;
    if (centre >= lo && centre <= hi) return true;
  }
  return false;
}

absl::Status CheckOpenings(const smoke::v1::Room& room, const ScenarioLimits& limits) {
  if (absl::Status st =
          CheckCount("room.openings", "openings", room.openings_size(), limits.max_openings);
      !st.ok()) {
    return st;
  }
  absl::flat_hash_map<absl::string_view, int> first_with_name;
  const double h = room.cell_size_m();
  for (int o = 0; o < room.openings_size(); ++o) {
    const smoke::v1::Opening& op = room.openings(o);
    const std::string path = Indexed("room.openings", o);
    if (absl::Status st = CheckName(path + ".name", op.name()); !st.ok()) return st;
    if (auto [it, inserted] = first_with_name.emplace(op.name(), o); !inserted) {
      return Invalid(path, ".name: duplicate name \"", op.name(), "\" (also room.openings[",
                     it->second, "])");
    }
    if (op.kind() == smoke::v1::OPENING_KIND_UNSPECIFIED) {
      return Invalid(path, ".kind: must be set (OPENING_KIND_DOOR, _WINDOW or _VENT)");
    }
    if (!smoke::v1::OpeningKind_IsValid(op.kind())) {
      return Invalid(path, ".kind: unknown OpeningKind ", op.kind());
    }
    if (op.wall() == smoke::v1::WALL_UNSPECIFIED && op.has_box_m()) {
      // Internal: its cells and the spaces it joins are CellMap::Build's to check.
      if (room.spaces().empty()) {
        return Invalid(path, ".box_m: an internal opening needs room.spaces to join");
      }
      if (absl::Status st = CheckBox(path + ".box_m", op.box_m(), room); !st.ok()) return st;
      continue;
    }
    if (op.has_box_m()) {
      return Invalid(path, ".box_m: only for an internal opening (leave wall unset)");
    }
    if (op.wall() == smoke::v1::WALL_UNSPECIFIED) {
      return Invalid(path, ".wall: must be set (WALL_X_MIN ... WALL_CEILING), or box_m for an "
                     "internal opening");
    }
    WallAxes axes{};
    if (!AxesOf(op.wall(), &axes)) return Invalid(path, ".wall: unknown Wall ", op.wall());

    struct Range {
      const char* name;  // "u" or "v"
      double lo;
      double hi;
      int axis;
    };
    const Range ranges[2] = {{"u", op.u_min_m(), op.u_max_m(), axes.u_axis},
                             {"v", op.v_min_m(), op.v_max_m(), axes.v_axis}};
    for (const Range& r : ranges) {
      const std::string min_field = absl::StrCat(r.name, "_min_m");
      const std::string max_field = absl::StrCat(r.name, "_max_m");
      if (absl::Status st = CheckFinite(absl::StrCat(path, ".", min_field), r.lo); !st.ok()) {
        return st;
      }
      if (absl::Status st = CheckFinite(absl::StrCat(path, ".", max_field), r.hi); !st.ok()) {
        return st;
      }
      if (!(r.lo < r.hi)) {
        return Invalid(path, ": ", min_field, " must be < ", max_field, ", got ", r.lo,
                       " >= ", r.hi);
      }
      const double extent = Component(room.size_m(), r.axis);
      const std::string where =
          absl::StrCat(" (", r.name, " is the room's ", kAxisNames[r.axis], " on ",
                       smoke::v1::Wall_Name(op.wall()), ", which spans [0, ", extent, "] m)");
      if (r.lo < 0.0) return Invalid(path, ".", min_field, ": must be >= 0", where, ", got ", r.lo);
      if (r.hi > extent) {
        return Invalid(path, ".", max_field, ": must be <= ", extent, where, ", got ", r.hi);
      }
      if (!CoversCentre(r.lo, r.hi, h, sim::CellMap::CellsAlong(extent, h))) {
        return Invalid(path, ": covers no cell centre of its wall (", r.name, " range [", r.lo,
                       ", ", r.hi, "] m; centres lie at (i + 0.5) * ", h, " m)");
      }
    }
  }
  return absl::OkStatus();
}

// Every opening to the outside has a free cell of a space behind it (solids do not block it).
absl::Status CheckOpeningsReachAir(const CellMap& map) {
  for (size_t o = 0; o < map.openings().size(); ++o) {
    const CellMap::OpeningGeometry& g = map.openings()[o];
    if (g.internal || g.space_a >= 0) continue;
    return Invalid("room.openings[", o, "]: solids fill every cell behind it (walls between "
                   "spaces or obstacles), so no smoke can reach it");
  }
  return absl::OkStatus();
}

// A fire or probe position: finite, inside the grid's interior, in a free cell of a space.
absl::Status CheckPointInFreeCell(const std::string& path, const Vec3& p, const CellMap& map) {
  if (absl::Status st = CheckFinite(path, p); !st.ok()) return st;
  const int n[3] = {map.nx(), map.ny(), map.nz()};
  const double h = map.cell_size_m();
  for (int axis = 0; axis < 3; ++axis) {
    const double v = Component(p, axis);
    const double extent = n[axis] * h;
    if (v >= 0.0 && v < extent) continue;
    return Invalid(path, ".", kAxisNames[axis], ": outside the room interior [0, ", extent,
                   ") m, got ", v);
  }
  const auto x = static_cast<float>(p.x());
  const auto y = static_cast<float>(p.y());
  const auto z = static_cast<float>(p.z());
  switch (map.TypeAt(x, y, z)) {
    case CellType::kFree:
      if (map.SpaceAt(x, y, z) >= 0) return absl::OkStatus();
      return Invalid(path, ": in an internal opening (a cell of no space)");
    case CellType::kSolid: {
      // Single-precision rounding can carry a point a hair inside the far wall into it.
      const smoke::sim::CellCoord c = map.CellOf(x, y, z);
      if (c.i < 0 || c.j < 0 || c.k < 0 || c.i >= n[0] || c.j >= n[1] || c.k >= n[2]) {
        return Invalid(path, ": in the wall (solid cell)");
      }
      if (map.SpaceAt(x, y, z) < 0) return Invalid(path, ": in a wall between spaces (solid cell)");
      return Invalid(path, ": inside obstacle (solid cell)");
    }
    case CellType::kOpen:
      return Invalid(path, ": in an opening (open cell)");
  }
  return Invalid(path, ": in a cell of unknown type");
}

absl::Status CheckFires(const smoke::v1::Scenario& scenario, const CellMap& map,
                        const ScenarioLimits& limits) {
  if (absl::Status st = CheckCount("fires", "fires", scenario.fires_size(), limits.max_fires);
      !st.ok()) {
    return st;
  }
  absl::flat_hash_map<absl::string_view, int> first_with_name;
  for (int f = 0; f < scenario.fires_size(); ++f) {
    const smoke::v1::Fire& fire = scenario.fires(f);
    const std::string path = Indexed("fires", f);
    if (absl::Status st = CheckName(path + ".name", fire.name()); !st.ok()) return st;
    if (auto [it, inserted] = first_with_name.emplace(fire.name(), f); !inserted) {
      return Invalid(path, ".name: duplicate name \"", fire.name(), "\" (also fires[", it->second,
                     "])");
    }
    if (absl::Status st = CheckPointInFreeCell(path + ".position_m", fire.position_m(), map);
        !st.ok()) {
      return st;
    }
    if (absl::Status st = CheckPositive(path + ".area_m2", fire.area_m2()); !st.ok()) return st;
    if (absl::Status st =
            CheckEmissionRate(path + ".emission_particles_per_s", fire.emission_particles_per_s());
        !st.ok()) {
      return st;
    }
    if (fire.hrr().table().points_size() > kMaxHrrTablePoints) {
      return Invalid(path, ".hrr.table.points: at most ", kMaxHrrTablePoints, " points, got ",
                     fire.hrr().table().points_size());
    }
    if (absl::StatusOr<std::optional<physics::FireSpec>> spec = physics::FireSpecFromProto(fire);
        !spec.ok()) {
      return Invalid(path, ".", spec.status().message());
    }
  }
  return absl::OkStatus();
}

absl::Status CheckEvents(const smoke::v1::Scenario& scenario, const ScenarioLimits& limits) {
  if (absl::Status st = CheckCount("events", "events", scenario.events_size(), limits.max_events);
      !st.ok()) {
    return st;
  }
  // Hashed once, so that the events are checked in time linear in their count (a search of
  // the fires per event made 40,000 fires and events cost seconds).
  absl::flat_hash_map<absl::string_view, bool> fire_has_hrr;  // by name
  for (const smoke::v1::Fire& fire : scenario.fires()) {
    fire_has_hrr.emplace(fire.name(), fire.has_hrr());
  }
  absl::flat_hash_set<absl::string_view> openings;
  for (const smoke::v1::Opening& op : scenario.room().openings()) openings.insert(op.name());
  double previous_time_s = 0.0;
  for (int e = 0; e < scenario.events_size(); ++e) {
    const smoke::v1::Event& event = scenario.events(e);
    const std::string path = Indexed("events", e);
    if (absl::Status st = CheckNonNegative(path + ".time_s", event.time_s()); !st.ok()) return st;
    if (e > 0 && event.time_s() < previous_time_s) {
      return Invalid(path, ".time_s: events must not go back in time (", event.time_s(),
                     " after ", previous_time_s, ")");
    }
    previous_time_s = event.time_s();

    auto check_fire = [&](absl::string_view action, const std::string& fire) {
      if (fire_has_hrr.contains(fire)) return absl::OkStatus();
      return Invalid(path, ".", action, ".fire: unknown fire \"", fire.substr(0, kMaxNameBytes),
                     "\"");
    };
    switch (event.action_case()) {
      case smoke::v1::Event::kIgniteFire:
        if (absl::Status st = check_fire("ignite_fire", event.ignite_fire().fire()); !st.ok()) {
          return st;
        }
        break;
      case smoke::v1::Event::kChangeFire: {
        const smoke::v1::ChangeFire& change = event.change_fire();
        if (absl::Status st = check_fire("change_fire", change.fire()); !st.ok()) return st;
        const bool physical = fire_has_hrr.at(change.fire());
        if (physical) {
          if (!change.has_hrr_kw()) {
            return Invalid(path, ".change_fire.hrr_kw: required for fire \"", change.fire(),
                           "\", which has an hrr curve");
          }
          if (change.emission_particles_per_s() != 0.0) {
            return Invalid(path, ".change_fire.emission_particles_per_s: must be 0 for fire \"",
                           change.fire(), "\", which has an hrr curve (use hrr_kw)");
          }
          if (absl::Status st = physics::CheckHrrKw(path + ".change_fire.hrr_kw", change.hrr_kw());
              !st.ok()) {
            return st;
          }
        } else {
          if (change.has_hrr_kw()) {
            return Invalid(path, ".change_fire.hrr_kw: fire \"", change.fire(),
                           "\" is a bare model source without an hrr curve");
          }
          if (absl::Status st = CheckEmissionRate(path + ".change_fire.emission_particles_per_s",
                                                 change.emission_particles_per_s());
              !st.ok()) {
            return st;
          }
        }
        break;
      }
      case smoke::v1::Event::kExtinguishFire:
        if (absl::Status st = check_fire("extinguish_fire", event.extinguish_fire().fire());
            !st.ok()) {
          return st;
        }
        if (event.extinguish_fire().has_decay_s()) {
          if (absl::Status st = CheckNonNegative(path + ".extinguish_fire.decay_s",
                                                 event.extinguish_fire().decay_s());
              !st.ok()) {
            return st;
          }
        }
        break;
      case smoke::v1::Event::kSetOpening:
        if (!openings.contains(event.set_opening().opening())) {
          return Invalid(path, ".set_opening.opening: unknown opening \"",
                         event.set_opening().opening().substr(0, kMaxNameBytes), "\"");
        }
        break;
      case smoke::v1::Event::ACTION_NOT_SET:
        return Invalid(path,
                       ": no action set (ignite_fire, change_fire, extinguish_fire or "
                       "set_opening)");
    }
  }
  return absl::OkStatus();
}

absl::Status CheckProbes(const smoke::v1::Scenario& scenario, const CellMap& map,
                         const ScenarioLimits& limits) {
  if (absl::Status st = CheckCount("probes", "probes", scenario.probes_size(), limits.max_probes);
      !st.ok()) {
    return st;
  }
  absl::flat_hash_map<absl::string_view, int> first_with_name;
  for (int p = 0; p < scenario.probes_size(); ++p) {
    const smoke::v1::Probe& probe = scenario.probes(p);
    const std::string path = Indexed("probes", p);
    if (absl::Status st = CheckName(path + ".name", probe.name()); !st.ok()) return st;
    if (auto [it, inserted] = first_with_name.emplace(probe.name(), p); !inserted) {
      return Invalid(path, ".name: duplicate name \"", probe.name(), "\" (also probes[",
                     it->second, "])");
    }
    if (absl::Status st = CheckPointInFreeCell(path + ".position_m", probe.position_m(), map);
        !st.ok()) {
      return st;
    }
    if (probe.has_visibility_factor() &&
        !(std::isfinite(probe.visibility_factor()) && probe.visibility_factor() > 0.0 &&
          probe.visibility_factor() <= 20.0)) {
      return Invalid(path, ".visibility_factor: must be in (0, 20], got ",
                     probe.visibility_factor());
    }
    if (probe.has_detector_obscuration_percent_per_m() &&
        !(std::isfinite(probe.detector_obscuration_percent_per_m()) &&
          probe.detector_obscuration_percent_per_m() > 0.0 &&
          probe.detector_obscuration_percent_per_m() < 100.0)) {
      return Invalid(path, ".detector_obscuration_percent_per_m: must be in (0, 100), got ",
                     probe.detector_obscuration_percent_per_m());
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status ValidateScenario(const smoke::v1::Scenario& scenario, const ScenarioLimits& limits) {
  if (absl::Status st = CheckOptionalName("name", scenario.name()); !st.ok()) return st;
  if (scenario.description().size() > static_cast<size_t>(kMaxDescriptionBytes)) {
    return Invalid("description: must be at most ", kMaxDescriptionBytes, " bytes, got ",
                   scenario.description().size());
  }
  const smoke::v1::Room& room = scenario.room();
  if (absl::Status st = CheckOptionalName("room.name", room.name()); !st.ok()) return st;
  if (room.has_mesh()) {
    return Invalid("room.mesh: not resolved; load the scenario with LoadScenarioFile or call "
                   "ResolveMesh");
  }
  if (absl::Status st = CheckRoomGrid(room); !st.ok()) return st;
  if (absl::Status st = CheckObstacles(room, limits); !st.ok()) return st;
  if (absl::Status st = CheckSpaces(room); !st.ok()) return st;
  if (absl::Status st = CheckOpenings(room, limits); !st.ok()) return st;
  // The checks above cover CellMap::Build's own; should it still refuse, its message already
  // carries a "room." field path.
  absl::StatusOr<CellMap> map = CellMap::Build(room);
  if (!map.ok()) return map.status();
  if (absl::Status st = CheckOpeningsReachAir(*map); !st.ok()) return st;

  const absl::StatusOr<smoke::sim::ModelParams> params =
      smoke::sim::ModelParams::FromSettings(scenario.settings());
  const absl::Status settings =
      params.ok() ? params->CheckStepLength(scenario.room().cell_size_m()) : params.status();
  if (!settings.ok()) {
    return absl::Status(settings.code(), absl::StrCat("settings.", settings.message()));
  }
  if (absl::Status st = CheckFires(scenario, *map, limits); !st.ok()) return st;
  if (absl::Status st = CheckEvents(scenario, limits); !st.ok()) return st;
  if (absl::Status st = CheckProbes(scenario, *map, limits); !st.ok()) return st;
  return absl::OkStatus();
}

std::vector<std::string> ScenarioWarnings(const smoke::v1::Scenario& scenario) {
  std::vector<std::string> warnings;
  const smoke::v1::Room& room = scenario.room();
  if (room.spaces_size() < 2 || scenario.fires_size() == 0) return warnings;
  absl::StatusOr<CellMap> map = CellMap::Build(room);
  if (!map.ok()) return warnings;
  // The spaces smoke can reach: those with a fire, then every space an internal opening joins
  // to one already reached.
  std::vector<bool> reached(map->spaces().size(), false);
  for (const smoke::v1::Fire& fire : scenario.fires()) {
    const int space = map->SpaceAt(static_cast<float>(fire.position_m().x()),
                                   static_cast<float>(fire.position_m().y()),
                                   static_cast<float>(fire.position_m().z()));
    if (space >= 0) reached[static_cast<size_t>(space)] = true;
  }
  // Spaces join where their free cells touch (an L-shape, a stairwell) or through an internal
  // opening.
  std::vector<std::pair<int, int>> joins;
  for (const CellMap::OpeningGeometry& g : map->openings()) {
    if (g.internal && g.space_a >= 0 && g.space_b >= 0) joins.emplace_back(g.space_a, g.space_b);
  }
  const int64_t steps[3] = {1, map->stride_y(), map->stride_z()};
  for (int k = 0; k < map->nz(); ++k) {
    for (int j = 0; j < map->ny(); ++j) {
      for (int i = 0; i < map->nx(); ++i) {
        const int64_t at = map->Index(i, j, k);
        const int a = map->SpaceOf(at);
        if (a < 0 || map->Type(at) != smoke::sim::CellType::kFree) continue;
        for (const int64_t step : steps) {
          const int b = map->SpaceOf(at + step);
          if (b >= 0 && b != a && map->Type(at + step) == smoke::sim::CellType::kFree) {
            joins.emplace_back(a, b);
          }
        }
      }
    }
  }
  for (bool grew = true; grew;) {
    grew = false;
    for (const auto& [a, b] : joins) {
      if (reached[static_cast<size_t>(a)] != reached[static_cast<size_t>(b)]) {
        reached[static_cast<size_t>(a)] = reached[static_cast<size_t>(b)] = true;
        grew = true;
      }
    }
  }
  for (size_t s = 0; s < reached.size(); ++s) {
    if (reached[s]) continue;
    warnings.push_back(absl::StrCat("room.spaces[", s, "]: \"", map->spaces()[s].name,
                                    "\": no fire burns in it, and neither an internal opening nor a "
                                    "shared face joins it to a space with a fire: no smoke will "
                                    "reach it"));
  }
  return warnings;
}

}  // namespace smoke::scenario
