#include "server/sim/model_params.h"

#include "server/sim/model_tables.h"

#include "gtest/gtest.h"
#include "tests/support/status_matchers.h"

namespace smoke::sim {
namespace {

using ::smoke::testing::StatusIs;

TEST(ModelParamsTest, UnsetFieldsTakeTheDocumentedDefaults) {
  SMOKE_ASSERT_OK_AND_ASSIGN(ModelParams p, ModelParams::FromSettings({}));
  EXPECT_EQ(p.dt_s, 0.1);
  EXPECT_EQ(p.target_particles_per_cell, 4.0);
  EXPECT_EQ(p.sample_levels, 2);
  EXPECT_EQ(p.heat_decay_s, 400.0);
  EXPECT_EQ(p.rise_bias, 1.8);
  EXPECT_EQ(p.particle_budget, 1'000'000);
  EXPECT_EQ(p.backend, smoke::v1::BACKEND_AUTO);
  EXPECT_EQ(p.bias_mode, BiasMode::kRelative);
  EXPECT_TRUE(ModelTables::Build(p).relative_heat);
}

TEST(ModelParamsTest, SetFieldsAreTakenAsGiven) {
  smoke::v1::SimSettings s;
  s.set_dt_s(0.02);
  s.set_sample_levels(1);
  s.set_bias_mode(smoke::v1::BIAS_MODE_MULTIPLY);
  s.set_backend(smoke::v1::BACKEND_REFERENCE);
  SMOKE_ASSERT_OK_AND_ASSIGN(ModelParams p, ModelParams::FromSettings(s));
  EXPECT_EQ(p.dt_s, 0.02);
  EXPECT_EQ(p.sample_levels, 1);
  EXPECT_EQ(p.bias_mode, BiasMode::kMultiply);
  EXPECT_EQ(p.backend, smoke::v1::BACKEND_REFERENCE);
  s.set_bias_mode(smoke::v1::BIAS_MODE_BUOYANT);
  SMOKE_ASSERT_OK_AND_ASSIGN(ModelParams buoyant, ModelParams::FromSettings(s));
  EXPECT_EQ(buoyant.bias_mode, BiasMode::kBuoyant);
  EXPECT_FALSE(ModelTables::Build(buoyant).relative_heat);
  EXPECT_FALSE(ModelTables::Build(p).relative_heat);
}

TEST(ModelParamsTest, RejectsOutOfRangeValuesNamingTheField) {
  struct Case {
    void (*mutate)(smoke::v1::SimSettings*);
    const char* field;
  };
  const Case cases[] = {
      {[](smoke::v1::SimSettings* s) { s->set_dt_s(0.0); }, "dt_s"},
      {[](smoke::v1::SimSettings* s) { s->set_dt_s(NAN); }, "dt_s"},
      {[](smoke::v1::SimSettings* s) { s->set_speed_scale_m_per_s(-1.0); }, "speed_scale_m_per_s"},
      {[](smoke::v1::SimSettings* s) { s->set_target_particles_per_cell(0.5); },
       "target_particles_per_cell"},
      {[](smoke::v1::SimSettings* s) { s->set_sigmoid_steepness(INFINITY); }, "sigmoid_steepness"},
      {[](smoke::v1::SimSettings* s) { s->set_sample_levels(4); }, "sample_levels"},
      {[](smoke::v1::SimSettings* s) { s->set_particle_budget(0); }, "particle_budget"},
      {[](smoke::v1::SimSettings* s) { s->set_heat_decay_s(0.0); }, "heat_decay_s"},
      {[](smoke::v1::SimSettings* s) { s->set_rise_bias(-0.1); }, "rise_bias"},
      {[](smoke::v1::SimSettings* s) { s->set_overdense_slope(11.0); }, "overdense_slope"},
      {[](smoke::v1::SimSettings* s) { s->set_backend(static_cast<smoke::v1::Backend>(99)); },
       "backend"},
  };
  for (const Case& c : cases) {
    smoke::v1::SimSettings s;
    c.mutate(&s);
    EXPECT_THAT(ModelParams::FromSettings(s),
                StatusIs(absl::StatusCode::kInvalidArgument, std::string(c.field) + ":"))
        << c.field;
  }
}

}  // namespace
}  // namespace smoke::sim
