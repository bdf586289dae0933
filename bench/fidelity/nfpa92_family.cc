#include "bench/fidelity/nfpa92_family.h"

#include <algorithm>
#include <cmath>

#include "server/physics/nfpa92_filling.h"

namespace smoke::bench {
namespace {

// The floor the grid holds: whole cells along each side (CellMap's rule).
physics::FillingSpace GriddedSpace(const smoke::v1::Scenario& s) {
  const double h = s.room().cell_size_m();
  const double x = std::floor(s.room().size_m().x() / h + 1e-3) * h;
  const double z = std::floor(s.room().size_m().z() / h + 1e-3) * h;
  return {s.room().size_m().y(), x * z};
}

}  // namespace

const std::vector<Nfpa92Case>& Nfpa92Family() {
  static const std::vector<Nfpa92Case> family = {
      {"nfpa92-h2.5-a4-50kw", 2.5, 4.0, 50.0, 0.0},
      {"nfpa92-h3-a14-300kw", 3.0, 14.0, 300.0, 0.0},
      {"nfpa92-h6-a1-500kw", 6.0, 1.0, 500.0, 0.0},
      {"nfpa92-h6-a4-2mw", 6.0, 4.0, 2000.0, 0.0},
      {"nfpa92-h12-a1-5mw", 12.0, 1.0, 5000.0, 0.0},
      {"nfpa92-h12-a14-5mw", 12.0, 14.0, 5000.0, 0.0},
      {"nfpa92-h8-a4-fast", 8.0, 4.0, 0.0, 0.0469},
      {"nfpa92-h4-a10-medium", 4.0, 10.0, 0.0, 0.01172},
  };
  return family;
}

smoke::v1::Scenario Nfpa92Scenario(const Nfpa92Case& c) {
  const double side = std::sqrt(c.aspect) * c.height_m;
  const double h = c.height_m / kCellsUpTheHeight;
  smoke::v1::Scenario s;
  s.set_name(c.name);
  s.set_description("NFPA 92 filling correlation case (bench_fidelity's analytic family)");
  smoke::v1::Room* room = s.mutable_room();
  room->set_name("space");
  room->mutable_size_m()->set_x(side);
  room->mutable_size_m()->set_y(c.height_m);
  room->mutable_size_m()->set_z(side);
  room->set_cell_size_m(h);
  // A leak of two cells at floor level, mid-wall: the gas the fire expands escapes.
  smoke::v1::Opening* leak = room->add_openings();
  leak->set_name("leak");
  leak->set_kind(smoke::v1::OPENING_KIND_VENT);
  leak->set_wall(smoke::v1::WALL_X_MAX);
  leak->set_u_min_m(0.5 * side - h);
  leak->set_u_max_m(0.5 * side + h);
  leak->set_v_min_m(0.0);
  leak->set_v_max_m(h);
  leak->set_open(true);
  s.mutable_settings()->set_backend(smoke::v1::BACKEND_CPU);
  s.mutable_settings()->set_seed(1);
  smoke::v1::Fire* fire = s.add_fires();
  fire->set_name("burner");
  fire->mutable_position_m()->set_x(0.5 * side);
  fire->mutable_position_m()->set_z(0.5 * side);
  // At most 1 MW per m^2 of burner, at least 0.25 m^2 (the FDS cases' burner).
  const double peak_kw = c.alpha_kw_per_s2 > 0.0 ? c.alpha_kw_per_s2 * kMaxDurationS * kMaxDurationS
                                                 : c.hrr_kw;
  fire->set_area_m2(std::max(0.25, peak_kw / 1000.0));
  if (c.alpha_kw_per_s2 > 0.0) {
    fire->mutable_hrr()->mutable_t_squared()->set_alpha_kw_per_s2(c.alpha_kw_per_s2);
    fire->mutable_hrr()->mutable_t_squared()->set_peak_kw(peak_kw);
  } else {
    fire->mutable_hrr()->mutable_steady()->set_hrr_kw(c.hrr_kw);
  }
  fire->set_ignited(true);
  for (const char* name : {"head_loc1", "head_loc2"}) {
    smoke::v1::Probe* probe = s.add_probes();
    probe->set_name(name);
    probe->mutable_position_m()->set_x(name[8] == '1' ? 0.25 * side : 0.75 * side);
    probe->mutable_position_m()->set_y(std::min(1.8, 0.9 * c.height_m));
    probe->mutable_position_m()->set_z(0.25 * side);
  }
  return s;
}

double Nfpa92DurationS(const Nfpa92Case& c, const smoke::v1::Scenario& scenario) {
  const physics::FillingSpace space = GriddedSpace(scenario);
  const double valid = c.alpha_kw_per_s2 > 0.0
                           ? physics::Nfpa92TSquaredValidUntilS(space, c.alpha_kw_per_s2)
                           : physics::Nfpa92SteadyValidUntilS(space, c.hrr_kw);
  return std::min(kMaxDurationS, std::floor(valid));
}

FdsReference Nfpa92Reference(const Nfpa92Case& c, const smoke::v1::Scenario& scenario) {
  const physics::FillingSpace space = GriddedSpace(scenario);
  FdsReference ref;
  ref.name = c.name;
  const double end_s = Nfpa92DurationS(c, scenario);
  for (double t = 0.0; t <= end_s + 1e-9; t += 1.0) {
    ref.soot50_m.t_s.push_back(t);
    ref.soot50_m.value.push_back(
        c.alpha_kw_per_s2 > 0.0 ? physics::Nfpa92TSquaredLayerHeightM(space, c.alpha_kw_per_s2, t)
                                : physics::Nfpa92SteadyLayerHeightM(space, c.hrr_kw, t));
  }
  ref.zint_locmean_m = ref.soot50_m;  // no separate thermal interface: the plots show one curve
  return ref;
}

}  // namespace smoke::bench
