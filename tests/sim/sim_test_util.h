// Test helpers for the simulation tests: small rooms and scenarios built in code.
#ifndef SMOKE_TESTS_SIM_SIM_TEST_UTIL_H_
#define SMOKE_TESTS_SIM_SIM_TEST_UTIL_H_

#include <string>

#include "smoke/v1/scenario.pb.h"

namespace smoke::testing {

inline smoke::v1::Room MakeRoom(double x_m, double y_m, double z_m, double cell_m) {
  smoke::v1::Room room;
  room.set_name("test-room");
  room.mutable_size_m()->set_x(x_m);
  room.mutable_size_m()->set_y(y_m);
  room.mutable_size_m()->set_z(z_m);
  room.set_cell_size_m(cell_m);
  return room;
}

inline smoke::v1::Opening* AddOpening(smoke::v1::Room* room, const std::string& name,
                                      smoke::v1::Wall wall, double u0, double u1, double v0,
                                      double v1, bool open) {
  smoke::v1::Opening* op = room->add_openings();
  op->set_name(name);
  op->set_kind(smoke::v1::OPENING_KIND_DOOR);
  op->set_wall(wall);
  op->set_u_min_m(u0);
  op->set_u_max_m(u1);
  op->set_v_min_m(v0);
  op->set_v_max_m(v1);
  op->set_open(open);
  return op;
}

inline smoke::v1::Fire* AddFire(smoke::v1::Scenario* s, const std::string& name, double x,
                                double y, double z, double area_m2, double rate, bool ignited) {
  smoke::v1::Fire* fire = s->add_fires();
  fire->set_name(name);
  fire->mutable_position_m()->set_x(x);
  fire->mutable_position_m()->set_y(y);
  fire->mutable_position_m()->set_z(z);
  fire->set_area_m2(area_m2);
  fire->set_emission_particles_per_s(rate);
  fire->set_ignited(ignited);
  return fire;
}

// A 2 m x 1.5 m x 2 m room on 0.1 m cells with a burning fire at floor centre.
inline smoke::v1::Scenario SmallFireScenario(smoke::v1::Backend backend, double rate = 1500.0) {
  smoke::v1::Scenario s;
  s.set_name("small-fire");
  *s.mutable_room() = MakeRoom(2.0, 1.5, 2.0, 0.1);
  s.mutable_settings()->set_backend(backend);
  s.mutable_settings()->set_seed(7);
  AddFire(&s, "burner", 1.0, 0.0, 1.0, 0.25, rate, true);
  return s;
}

// A 1.5 m cube on 0.125 m cells (12 x 12 x 12) with a physical fire "burner" at floor centre:
// steady `hrr_kw`, reached over `ramp_s`, default fuel, burning from t = 0. No openings.
inline smoke::v1::Scenario SmallPhysicalFireScenario(smoke::v1::Backend backend, double hrr_kw,
                                                     double ramp_s = 0.0) {
  smoke::v1::Scenario s;
  s.set_name("small-physical-fire");
  *s.mutable_room() = MakeRoom(1.5, 1.5, 1.5, 0.125);
  s.mutable_settings()->set_backend(backend);
  s.mutable_settings()->set_seed(7);
  smoke::v1::Fire* fire = AddFire(&s, "burner", 0.75, 0.0, 0.75, 0.0625, 0.0, true);
  smoke::v1::SteadyHrr* steady = fire->mutable_hrr()->mutable_steady();
  steady->set_hrr_kw(hrr_kw);
  steady->set_ramp_s(ramp_s);
  return s;
}

}  // namespace smoke::testing

#endif  // SMOKE_TESTS_SIM_SIM_TEST_UTIL_H_
