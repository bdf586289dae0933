#include "tests/stress/stress_case.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "google/protobuf/text_format.h"
#include "server/sim/cell_map.h"
#include "server/sim/model_params.h"

namespace smoke::testing {
namespace {

// What one backend can run in well under a second per case on two shared cores.
struct BackendBounds {
  int64_t max_cells;
  int64_t max_budget;
  int min_steps;
  int max_steps;
};

BackendBounds BoundsOf(smoke::v1::Backend backend) {
  switch (backend) {
    case smoke::v1::BACKEND_REFERENCE:
      return {1'500, 3'000, 30, 80};
    case smoke::v1::BACKEND_GPU:  // llvmpipe: every step is a dispatch plus two read-backs
      return {2'000, 4'000, 20, 50};
    default:
      return {6'000, 20'000, 40, 150};
  }
}

// Seeded draws. libstdc++'s distributions are fixed for a given seed, which is all replay needs.
class Draw {
 public:
  explicit Draw(uint64_t seed) : rng_(seed) {}
  double Uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }
  double LogUniform(double lo, double hi) { return std::exp(Uniform(std::log(lo), std::log(hi))); }
  int Int(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }  // [lo, hi]
  bool Chance(double p) { return Uniform(0.0, 1.0) < p; }
  template <typename T>
  const T& Pick(const std::vector<T>& items) {
    return items[static_cast<size_t>(Int(0, static_cast<int>(items.size()) - 1))];
  }

 private:
  std::mt19937_64 rng_;
};

smoke::v1::Vec3 MakeVec(double x, double y, double z) {
  smoke::v1::Vec3 v;
  v.set_x(x);
  v.set_y(y);
  v.set_z(z);
  return v;
}

// Cells per axis: mostly 3 to 24 (16 high), sometimes one or two (the halo-heavy rooms), then
// shrunk, largest axis first, to the backend's cell bound.
void DrawRoom(Draw& d, const BackendBounds& bounds, smoke::v1::Room* room) {
  static const std::vector<double> kCellsM = {0.05, 0.08, 0.1, 0.125, 0.2, 0.25, 0.3, 0.5};
  const double h = d.Pick(kCellsM);
  int n[3];
  for (int axis = 0; axis < 3; ++axis) {
    n[axis] = d.Chance(0.12) ? d.Int(1, 2) : d.Int(3, axis == 1 ? 16 : 24);
  }
  while (int64_t{n[0]} * n[1] * n[2] > bounds.max_cells) {
    int* largest = std::max_element(n, n + 3);
    --*largest;
  }
  room->set_name("stress-room");
  room->set_cell_size_m(h);
  // A fraction of a cell over the whole cells: the grid has n cells (CellMap::CellsAlong).
  *room->mutable_size_m() = MakeVec((n[0] + d.Uniform(0.0, 0.9)) * h,
                                    (n[1] + d.Uniform(0.0, 0.9)) * h,
                                    (n[2] + d.Uniform(0.0, 0.9)) * h);
  const double size[3] = {room->size_m().x(), room->size_m().y(), room->size_m().z()};

  // Obstacles: each at most 40 % of the room along an axis, so free cells always remain.
  if (n[0] >= 3 && n[1] >= 3 && n[2] >= 3) {
    const int obstacles = d.Int(0, 2);
    for (int o = 0; o < obstacles; ++o) {
      double lo[3];
      double hi[3];
      for (int axis = 0; axis < 3; ++axis) {
        lo[axis] = d.Uniform(0.0, 0.6) * size[axis];
        hi[axis] = std::min(size[axis], lo[axis] + d.Uniform(0.05, 0.4) * size[axis]);
      }
      smoke::v1::Box* box = room->add_obstacles();
      *box->mutable_min_m() = MakeVec(lo[0], lo[1], lo[2]);
      *box->mutable_max_m() = MakeVec(hi[0], hi[1], hi[2]);
    }
  }

  // Openings on any wall, cell-aligned so that each covers whole cell centres.
  static const std::vector<smoke::v1::Wall> kWalls = {
      smoke::v1::WALL_X_MIN, smoke::v1::WALL_X_MAX, smoke::v1::WALL_Z_MIN,
      smoke::v1::WALL_Z_MAX, smoke::v1::WALL_FLOOR, smoke::v1::WALL_CEILING};
  const int openings = d.Int(0, 3);
  for (int o = 0; o < openings; ++o) {
    const smoke::v1::Wall wall = d.Pick(kWalls);
    int nu = 0;
    int nv = 0;
    switch (wall) {
      case smoke::v1::WALL_X_MIN:
      case smoke::v1::WALL_X_MAX:
        nu = n[2];
        nv = n[1];
        break;
      case smoke::v1::WALL_Z_MIN:
      case smoke::v1::WALL_Z_MAX:
        nu = n[0];
        nv = n[1];
        break;
      default:
        nu = n[0];
        nv = n[2];
        break;
    }
    const int u0 = d.Int(0, nu - 1);
    const int u1 = d.Int(u0 + 1, nu);
    // Side-wall openings are doors from the floor half the time.
    const int v0 = d.Chance(0.5) ? 0 : d.Int(0, nv - 1);
    const int v1 = d.Int(v0 + 1, nv);
    smoke::v1::Opening* op = room->add_openings();
    op->set_name(absl::StrCat("opening", o));
    op->set_kind(static_cast<smoke::v1::OpeningKind>(d.Int(1, 3)));
    op->set_wall(wall);
    op->set_u_min_m(u0 * h);
    op->set_u_max_m(u1 * h);
    op->set_v_min_m(v0 * h);
    op->set_v_max_m(v1 * h);
    op->set_open(d.Chance(0.6));
  }
}

// Settings anywhere in their documented ranges, with the speed kept under the validator's
// step-length cap for the drawn dt, cell and mixing.
void DrawSettings(Draw& d, uint64_t seed, smoke::v1::Backend backend,
                  const BackendBounds& bounds, double h, smoke::v1::SimSettings* s) {
  s->set_backend(backend);
  s->set_seed(seed);
  const double default_dt = sim::ModelParams{}.dt_s;
  const double dt = d.Chance(0.2) ? default_dt : d.LogUniform(0.01, 1.0);
  if (dt != default_dt || d.Chance(0.5)) s->set_dt_s(dt);
  double diffusivity = sim::kDefaultTurbulentDiffusivityM2PerS;
  switch (d.Int(0, 2)) {
    case 0:
      break;  // the default
    case 1:
      diffusivity = 0.0;
      s->set_turbulent_diffusivity_m2_per_s(0.0);
      break;
    default:
      diffusivity = d.Uniform(0.0, 0.05);
      s->set_turbulent_diffusivity_m2_per_s(diffusivity);
      break;
  }
  const double cap_m = 0.98 * sim::ModelParams::kMaxStepCells * h;
  double kick_m = std::sqrt(3.0) * std::sqrt(2.0 * diffusivity * dt);
  if (kick_m > 0.5 * cap_m) {
    s->set_turbulent_diffusivity_m2_per_s(0.0);
    kick_m = 0.0;
  }
  const double max_speed = (cap_m - kick_m) / (dt * sim::ModelParams::kMaxSampleLengthCells);
  if (max_speed >= 0.6 && d.Chance(0.2)) {
    // the default 0.6 m/s
  } else {
    const double hi = std::min(5.0, max_speed);
    s->set_speed_scale_m_per_s(d.LogUniform(std::min(0.05, 0.5 * hi), hi));
  }
  if (d.Chance(0.7)) s->set_target_particles_per_cell(d.Int(1, 20));
  if (d.Chance(0.5)) s->set_sigmoid_steepness(d.LogUniform(0.5, 20.0));
  if (d.Chance(0.8)) s->set_sample_levels(d.Int(1, 3));
  s->set_particle_budget(d.Int(static_cast<int>(bounds.max_budget / 4),
                               static_cast<int>(bounds.max_budget)));
  if (d.Chance(0.5)) s->set_heat_decay_s(d.LogUniform(0.5, 1000.0));
  if (d.Chance(0.5)) s->set_thin_cooling_factor(d.Uniform(0.0, 5.0));
  if (d.Chance(0.5)) s->set_rise_bias(d.Uniform(0.0, 3.0));
  if (d.Chance(0.5)) s->set_sink_bias(d.Uniform(0.0, 0.5));
  if (d.Chance(0.5)) s->set_overdense_slope(d.Uniform(0.0, 10.0));
  s->set_bias_mode(static_cast<smoke::v1::BiasMode>(d.Int(0, 3)));
  s->set_wall_mode(static_cast<smoke::v1::WallMode>(d.Int(0, 3)));
}

// A point in a free cell: random tries, then the first free cell centre.
smoke::v1::Vec3 FreePoint(Draw& d, const sim::CellMap& cells, bool on_floor) {
  const double h = static_cast<double>(cells.cell_size_m());
  const double extent[3] = {h * cells.nx(), h * cells.ny(), h * cells.nz()};
  for (int attempt = 0; attempt < 64; ++attempt) {
    const double x = d.Uniform(0.0, extent[0]);
    const double y = on_floor ? 0.0 : d.Uniform(0.0, extent[1]);
    const double z = d.Uniform(0.0, extent[2]);
    if (cells.TypeAt(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)) ==
        sim::CellType::kFree) {
      return MakeVec(x, y, z);
    }
  }
  for (int k = 0; k < cells.nz(); ++k) {
    for (int j = 0; j < cells.ny(); ++j) {
      for (int i = 0; i < cells.nx(); ++i) {
        if (cells.Type(cells.Index(i, j, k)) == sim::CellType::kFree) {
          return MakeVec((i + 0.5) * h, (j + 0.5) * h, (k + 0.5) * h);
        }
      }
    }
  }
  return MakeVec(0.0, 0.0, 0.0);  // no free cell: the validator says so
}

// One fire of a random kind: 0 bare source, 1 steady, 2 t-squared class, 3 t-squared alpha,
// 4 linear ramp, 5 table.
void DrawFire(Draw& d, int index, const sim::CellMap& cells, smoke::v1::Fire* fire) {
  fire->set_name(absl::StrCat("fire", index));
  *fire->mutable_position_m() = FreePoint(d, cells, d.Chance(0.8));
  fire->set_area_m2(d.LogUniform(0.005, 1.0));
  fire->set_ignited(d.Chance(0.75));
  const int kind = d.Int(0, 5);
  if (kind == 0) {
    fire->set_emission_particles_per_s(d.Uniform(0.0, 4000.0));
    return;
  }
  smoke::v1::HrrCurve* hrr = fire->mutable_hrr();
  switch (kind) {
    case 1:
      hrr->mutable_steady()->set_hrr_kw(d.LogUniform(1.0, 5000.0));
      if (d.Chance(0.5)) hrr->mutable_steady()->set_ramp_s(d.Uniform(0.0, 20.0));
      break;
    case 2:
      hrr->mutable_t_squared()->set_growth(static_cast<smoke::v1::FireGrowth>(d.Int(1, 4)));
      hrr->mutable_t_squared()->set_peak_kw(d.LogUniform(10.0, 5000.0));
      break;
    case 3:
      hrr->mutable_t_squared()->set_alpha_kw_per_s2(d.LogUniform(0.001, 2.0));
      hrr->mutable_t_squared()->set_peak_kw(d.LogUniform(10.0, 5000.0));
      break;
    case 4:
      hrr->mutable_linear_ramp()->set_rate_kw_per_s(d.LogUniform(0.5, 500.0));
      hrr->mutable_linear_ramp()->set_peak_kw(d.LogUniform(10.0, 5000.0));
      break;
    default: {
      const int points = d.Int(1, 5);
      double t = d.Chance(0.5) ? 0.0 : d.Uniform(0.0, 2.0);
      for (int p = 0; p < points; ++p) {
        smoke::v1::HrrPoint* point = hrr->mutable_table()->add_points();
        point->set_t_s(t);
        point->set_hrr_kw(d.Chance(0.2) ? 0.0 : d.Uniform(0.0, 3000.0));
        t += d.Uniform(0.1, 10.0);
      }
      break;
    }
  }
  if (d.Chance(0.3)) fire->set_convective_fraction(d.Uniform(0.3, 1.0));
  if (d.Chance(0.3)) fire->set_soot_yield_kg_per_kg(d.Uniform(0.0, 0.2));
  if (d.Chance(0.3)) fire->set_heat_of_combustion_kj_per_kg(d.Uniform(1000.0, 100000.0));
  if (d.Chance(0.5)) fire->set_extinguish_decay_s(d.Uniform(0.0, 5.0));
}

void DrawEvents(Draw& d, double duration_s, smoke::v1::Scenario* s) {
  std::vector<double> times(static_cast<size_t>(d.Int(0, 6)));
  for (double& t : times) t = d.Uniform(0.0, duration_s);
  std::sort(times.begin(), times.end());
  for (double t : times) {
    smoke::v1::Event* e = s->add_events();
    e->set_time_s(t);
    const smoke::v1::Fire& fire = s->fires(d.Int(0, s->fires_size() - 1));
    switch (d.Int(0, s->room().openings_size() > 0 ? 3 : 2)) {
      case 0:
        e->mutable_ignite_fire()->set_fire(fire.name());
        break;
      case 1:
        e->mutable_extinguish_fire()->set_fire(fire.name());
        if (d.Chance(0.5)) e->mutable_extinguish_fire()->set_decay_s(d.Uniform(0.0, 3.0));
        break;
      case 2:
        e->mutable_change_fire()->set_fire(fire.name());
        if (fire.has_hrr()) {
          e->mutable_change_fire()->set_hrr_kw(d.Uniform(0.0, 3000.0));
        } else {
          e->mutable_change_fire()->set_emission_particles_per_s(d.Uniform(0.0, 4000.0));
        }
        break;
      default: {
        const smoke::v1::Opening& op =
            s->room().openings(d.Int(0, s->room().openings_size() - 1));
        e->mutable_set_opening()->set_opening(op.name());
        e->mutable_set_opening()->set_open(d.Chance(0.5));
        break;
      }
    }
  }
}

void DrawActions(Draw& d, const smoke::v1::Scenario& s, int steps,
                 std::vector<StressAction>* actions) {
  auto at = [&](int step) {
    StressAction a;
    a.step = step;
    return a;
  };
  const int count = d.Int(0, 8);
  for (int n = 0; n < count; ++n) {
    StressAction a = at(d.Int(1, steps));
    const smoke::v1::Fire& fire = s.fires(d.Int(0, s.fires_size() - 1));
    a.name = fire.name();
    switch (d.Int(0, 5)) {
      case 0:
        if (s.room().openings_size() == 0) {
          a.kind = StressAction::Kind::kSetOpening;
          a.name = "no-such-opening";
          a.expected = absl::StatusCode::kNotFound;
        } else {
          a.kind = StressAction::Kind::kSetOpening;
          a.name = s.room().openings(d.Int(0, s.room().openings_size() - 1)).name();
          a.open = d.Chance(0.5);
        }
        break;
      case 1:
        a.kind = StressAction::Kind::kIgnite;
        break;
      case 2:
        a.kind = StressAction::Kind::kExtinguish;
        a.has_decay = d.Chance(0.5);
        a.value = a.has_decay ? d.Uniform(0.0, 3.0) : 0.0;
        break;
      case 3:
        a.kind = StressAction::Kind::kSetHrr;
        a.value = d.Uniform(0.0, 3000.0);
        if (!fire.has_hrr()) a.expected = absl::StatusCode::kFailedPrecondition;
        break;
      case 4:
        a.kind = StressAction::Kind::kSetRate;
        a.value = d.Uniform(0.0, 4000.0);
        if (fire.has_hrr()) a.expected = absl::StatusCode::kFailedPrecondition;
        break;
      default:
        a.kind = StressAction::Kind::kIgnite;
        a.name = "no-such-fire";
        a.expected = absl::StatusCode::kNotFound;
        break;
    }
    actions->push_back(std::move(a));
  }
  // Half the cases put a fire out and relight it, sometimes on the same step.
  if (steps >= 2 && d.Chance(0.5)) {
    const std::string& name = s.fires(d.Int(0, s.fires_size() - 1)).name();
    StressAction out = at(d.Int(1, steps - 1));
    out.kind = StressAction::Kind::kExtinguish;
    out.name = name;
    out.has_decay = d.Chance(0.5);
    out.value = out.has_decay ? d.Uniform(0.0, 3.0) : 0.0;
    StressAction relight = at(d.Chance(0.2) ? out.step : d.Int(out.step + 1, steps));
    relight.kind = StressAction::Kind::kIgnite;
    relight.name = name;
    actions->push_back(std::move(out));
    actions->push_back(std::move(relight));
  }
  std::stable_sort(actions->begin(), actions->end(),
                   [](const StressAction& a, const StressAction& b) { return a.step < b.step; });
}

}  // namespace

std::string StressAction::Describe() const {
  std::string what;
  switch (kind) {
    case Kind::kSetOpening:
      what = absl::StrCat("SetOpening(\"", name, "\", ", open ? "open" : "closed", ")");
      break;
    case Kind::kIgnite:
      what = absl::StrCat("IgniteFire(\"", name, "\")");
      break;
    case Kind::kExtinguish:
      what = has_decay ? absl::StrCat("ExtinguishFire(\"", name, "\", ", value, " s)")
                       : absl::StrCat("ExtinguishFire(\"", name, "\")");
      break;
    case Kind::kSetHrr:
      what = absl::StrCat("SetFireHrr(\"", name, "\", ", value, " kW)");
      break;
    case Kind::kSetRate:
      what = absl::StrCat("SetFireRate(\"", name, "\", ", value, " /s)");
      break;
  }
  return absl::StrCat("before step ", step, ": ", what, " -> ", absl::StatusCodeToString(expected));
}

absl::Status StressAction::ApplyTo(sim::Simulation& sim) const {
  absl::Status got;
  switch (kind) {
    case Kind::kSetOpening:
      got = sim.SetOpening(name, open);
      break;
    case Kind::kIgnite:
      got = sim.IgniteFire(name);
      break;
    case Kind::kExtinguish:
      got = has_decay ? sim.ExtinguishFire(name, value) : sim.ExtinguishFire(name);
      break;
    case Kind::kSetHrr:
      got = sim.SetFireHrr(name, value);
      break;
    case Kind::kSetRate:
      got = sim.SetFireRate(name, value);
      break;
  }
  if (got.code() == expected) return absl::OkStatus();
  return absl::InternalError(
      absl::StrCat("live control ", Describe(), " returned ", got.ToString()));
}

smoke::v1::Backend StressBackendOf(uint64_t seed) {
  switch (seed % 3) {
    case 0:
      return smoke::v1::BACKEND_REFERENCE;
    case 1:
      return smoke::v1::BACKEND_CPU;
    default:
      return smoke::v1::BACKEND_GPU;
  }
}

std::string StressBackendName(smoke::v1::Backend backend) {
  switch (backend) {
    case smoke::v1::BACKEND_REFERENCE:
      return "Reference";
    case smoke::v1::BACKEND_GPU:
      return "Gpu";
    default:
      return "Cpu";
  }
}

std::string StressCase::Describe() const {
  std::string text;
  google::protobuf::TextFormat::PrintToString(scenario, &text);
  std::string out =
      absl::StrCat("stress case seed ", seed, " (backend ", StressBackendName(backend), ", ", steps,
                   " steps, ", threads, " threads); replay it alone with SMOKE_STRESS_SEED=", seed,
                   "\n--- scenario (textproto) ---\n", text, "--- live controls ---\n");
  if (actions.empty()) absl::StrAppend(&out, "(none)\n");
  for (const StressAction& a : actions) absl::StrAppend(&out, a.Describe(), "\n");
  return out;
}

StressCase MakeStressCase(uint64_t seed) {
  StressCase c;
  c.seed = seed;
  c.backend = StressBackendOf(seed);
  const BackendBounds bounds = BoundsOf(c.backend);
  Draw d(seed);
  smoke::v1::Scenario& s = c.scenario;
  s.set_name(absl::StrCat("stress-", seed));
  s.set_description("generated by tests/stress/stress_case.cc");
  DrawRoom(d, bounds, s.mutable_room());
  DrawSettings(d, seed, c.backend, bounds, s.room().cell_size_m(), s.mutable_settings());
  c.steps = d.Int(bounds.min_steps, bounds.max_steps);
  c.threads = c.backend == smoke::v1::BACKEND_CPU ? d.Int(1, 2) : 1;

  // Fires and probes go in free cells of the room as the simulation will grid it. A room the
  // cell map refuses is left without them: the validator then reports the room itself.
  absl::StatusOr<sim::CellMap> cells = sim::CellMap::Build(s.room());
  if (!cells.ok()) return c;
  const int fires = d.Int(1, 3);
  for (int f = 0; f < fires; ++f) DrawFire(d, f, *cells, s.add_fires());
  const double dt_s = s.settings().has_dt_s() ? s.settings().dt_s() : sim::ModelParams{}.dt_s;
  DrawEvents(d, c.steps * dt_s, &s);
  const int probes = d.Int(0, 3);
  for (int p = 0; p < probes; ++p) {
    smoke::v1::Probe* probe = s.add_probes();
    probe->set_name(absl::StrCat("probe", p));
    *probe->mutable_position_m() = FreePoint(d, *cells, false);
    if (d.Chance(0.3)) probe->set_visibility_factor(d.Uniform(0.5, 20.0));
    if (d.Chance(0.3)) probe->set_detector_obscuration_percent_per_m(d.Uniform(0.5, 99.0));
  }
  DrawActions(d, s, c.steps, &c.actions);
  return c;
}

}  // namespace smoke::testing
