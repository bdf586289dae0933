// smoke-sim's runner end to end: a short scenario into a temporary directory.
#include "server/tools/sim_runner.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "tests/support/status_matchers.h"

namespace smoke::tools {
namespace {

using ::smoke::testing::IsOk;
using ::smoke::testing::StatusIs;

std::vector<std::string> Lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

class SimRunnerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("smoke_sim_runner_test_" +
            std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    scenario_ = (dir_ / "room.textproto").string();
    std::ofstream(scenario_) << R"pb(
      name: "tiny"
      room { size_m { x: 1.0 y: 1.0 z: 1.0 } cell_size_m: 0.1 }
      settings { backend: BACKEND_CPU }
      fires { name: "f" position_m { x: 0.5 y: 0.0 z: 0.5 } area_m2: 0.04
              emission_particles_per_s: 500 ignited: true }
    )pb";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path dir_;
  std::string scenario_;
};

TEST_F(SimRunnerTest, WritesLayerAndProfileTablesAndAPlot) {
  SimRunOptions options;
  options.scenario_path = scenario_;
  options.duration_s = 2.0;
  options.out_dir = (dir_ / "out" / "nested").string();
  options.sample_every_s = 0.5;
  SMOKE_ASSERT_OK_AND_ASSIGN(SimRunner runner, SimRunner::Create(options));
  std::ostringstream table, progress;
  ASSERT_THAT(runner.Run(table, progress), IsOk());

  const std::vector<std::string> layer = Lines(options.out_dir + "/layer.csv");
  ASSERT_EQ(layer.size(), 1u + 5u);  // header + t = 0, 0.5, 1, 1.5, 2
  EXPECT_EQ(layer[0],
            "time_s,particles,exited,layer_height_m,layer_height_thermal_m,upper_temperature_c,"
            "lower_temperature_c,soot_in_room_kg,soot_exited_kg,f_hrr_kw");
  EXPECT_EQ(layer[1].substr(0, 2), "0.");  // t = 0 first
  EXPECT_NE(layer.back().find(",1000,"), std::string::npos) << layer.back();  // 500/s for 2 s

  const std::vector<std::string> profile = Lines(options.out_dir + "/profile.csv");
  EXPECT_EQ(profile[0], "time_s,y_m,particles_per_cell,soot_kg_m3,temperature_c,space");
  EXPECT_EQ(profile.size(), 1u + 5u * 10u);  // ten cell layers per sample
  EXPECT_TRUE(std::filesystem::exists(options.out_dir + "/profile.png"));
  EXPECT_NE(table.str().find("layer_m"), std::string::npos) << table.str();
  EXPECT_NE(table.str().find("soot: 0 kg produced"), std::string::npos) << table.str();
  EXPECT_FALSE(progress.str().empty());
}

// A physical fire and a probe: the fire's HRR column, the probe's five columns, and the soot.
TEST_F(SimRunnerTest, PhysicalFireAndProbeHaveTheirColumns) {
  std::ofstream(scenario_) << R"pb(
    name: "tiny-fire"
    room { size_m { x: 1.0 y: 1.0 z: 1.0 } cell_size_m: 0.1 }
    settings { backend: BACKEND_CPU }
    fires { name: "pan" position_m { x: 0.5 y: 0.0 z: 0.5 } area_m2: 0.04
            hrr { steady { hrr_kw: 10 ramp_s: 0.5 } } ignited: true }
    probes { name: "head" position_m { x: 0.5 y: 0.35 z: 0.5 } }
  )pb";
  SimRunOptions options;
  options.scenario_path = scenario_;
  options.duration_s = 1.0;
  options.out_dir = (dir_ / "out").string();
  options.sample_every_s = 0.5;
  SMOKE_ASSERT_OK_AND_ASSIGN(SimRunner runner, SimRunner::Create(options));
  std::ostringstream table, progress;
  ASSERT_THAT(runner.Run(table, progress), IsOk());

  const std::vector<std::string> layer = Lines(options.out_dir + "/layer.csv");
  ASSERT_EQ(layer.size(), 1u + 3u);  // header + t = 0, 0.5, 1
  EXPECT_EQ(layer[0],
            "time_s,particles,exited,layer_height_m,layer_height_thermal_m,upper_temperature_c,"
            "lower_temperature_c,soot_in_room_kg,soot_exited_kg,pan_hrr_kw,head_soot_kg_m3,"
            "head_visibility_m,head_optical_density_per_m,head_temperature_c,head_detector");
  auto fields = [](const std::string& line) {
    std::vector<std::string> out;
    std::stringstream in(line);
    for (std::string f; std::getline(in, f, ',');) out.push_back(f);
    return out;
  };
  const std::vector<std::string> first = fields(layer[1]);
  const std::vector<std::string> last = fields(layer.back());
  ASSERT_EQ(first.size(), 15u);
  ASSERT_EQ(last.size(), 15u);
  EXPECT_EQ(first[1], "0");          // no particles yet
  EXPECT_EQ(first[9], "0.00");       // no step taken: no HRR read yet
  EXPECT_EQ(first[11], "30.0000");   // clear air: the 30 m cap
  EXPECT_EQ(first[14], "0");
  EXPECT_EQ(last[9], "10.00");       // past the 0.5 s ramp
  EXPECT_GT(std::stod(last[1]), 0.0);
  EXPECT_GT(std::stod(last[7]), 0.0);   // soot in the room
  EXPECT_EQ(std::stod(last[8]), 0.0);   // closed room: none left
  EXPECT_GT(std::stod(last[13]), 20.0);  // the probe over the fire is warm
  EXPECT_LT(std::stod(last[11]), 30.0);  // and sees smoke
  EXPECT_TRUE(last[14] == "0" || last[14] == "1") << last[14];
  const double layer_m = std::stod(last[3]);
  EXPECT_GE(layer_m, 0.0);
  EXPECT_LE(layer_m, 1.0);

  const std::vector<std::string> profile = Lines(options.out_dir + "/profile.csv");
  EXPECT_EQ(profile.size(), 1u + 3u * 10u);
  EXPECT_NE(table.str().find("head_vis_m"), std::string::npos) << table.str();
  EXPECT_NE(table.str().find("detector at head"), std::string::npos) << table.str();
}

TEST_F(SimRunnerTest, BadInputsFailBeforeAnythingRuns) {
  SimRunOptions options;
  options.scenario_path = (dir_ / "missing.textproto").string();
  options.duration_s = 1.0;
  options.out_dir = (dir_ / "out").string();
  EXPECT_THAT(SimRunner::Create(options), StatusIs(absl::StatusCode::kNotFound, "missing"));
  options.scenario_path = scenario_;
  options.duration_s = -1.0;
  EXPECT_THAT(SimRunner::Create(options), StatusIs(absl::StatusCode::kInvalidArgument, ""));
  options.duration_s = 1.0;
  options.backend = smoke::v1::BACKEND_GPU;
  ::setenv("SMOKE_GPU_DEVICE", "none", 1);  // as on a machine without any EGL device
  EXPECT_THAT(SimRunner::Create(options), StatusIs(absl::StatusCode::kUnavailable, ""));
  ::unsetenv("SMOKE_GPU_DEVICE");
  EXPECT_THAT(ParseBackend("cuda"), StatusIs(absl::StatusCode::kInvalidArgument, "cuda"));
  EXPECT_THAT(ParseBackend("reference"), ::testing::Not(StatusIs(absl::StatusCode::kInvalidArgument, "")));
}

TEST_F(SimRunnerTest, ABuildingGetsAColumnSetProfileRowsAndATablePerSpace) {
  const std::string path = (dir_ / "building.textproto").string();
  std::ofstream(path) << R"pb(
    name: "two-rooms"
    room {
      size_m { x: 2.1 y: 1.0 z: 1.0 }
      cell_size_m: 0.1
      spaces { name: "fire_room" box_m { min_m {} max_m { x: 1.0 y: 1.0 z: 1.0 } } }
      spaces { name: "hall" box_m { min_m { x: 1.1 } max_m { x: 2.1 y: 1.0 z: 1.0 } } }
      openings {
        name: "door"
        kind: OPENING_KIND_DOOR
        box_m { min_m { x: 1.0 z: 0.3 } max_m { x: 1.1 y: 0.8 z: 0.7 } }
        open: true
      }
    }
    settings { backend: BACKEND_CPU }
    fires { name: "pan" position_m { x: 0.5 y: 0.0 z: 0.5 } area_m2: 0.04
            hrr { steady { hrr_kw: 10 ramp_s: 0.5 } } ignited: true }
  )pb";
  SimRunOptions options;
  options.scenario_path = path;
  options.duration_s = 2.0;
  options.out_dir = (dir_ / "building").string();
  options.sample_every_s = 1.0;
  SMOKE_ASSERT_OK_AND_ASSIGN(SimRunner runner, SimRunner::Create(options));
  std::ostringstream table, progress;
  ASSERT_THAT(runner.Run(table, progress), IsOk());
  const std::vector<std::string> layer = Lines(options.out_dir + "/layer.csv");
  ASSERT_EQ(layer.size(), 1u + 3u);
  EXPECT_NE(layer[0].find(",pan_hrr_kw,door_smoke_out_kg_per_s,door_smoke_in_kg_per_s,"
                          "fire_room_layer_height_m,fire_room_layer_height_thermal_m,"
                          "fire_room_upper_temperature_c,fire_room_lower_temperature_c,"
                          "fire_room_soot_kg,hall_layer_height_m,"),
            std::string::npos)
      << layer[0];
  EXPECT_NE(layer[0].find(",hall_soot_kg"), std::string::npos) << layer[0];
  const std::vector<std::string> profile = Lines(options.out_dir + "/profile.csv");
  ASSERT_EQ(profile.size(), 1u + 3u * 2u * 10u);  // ten cell layers per space and sample
  EXPECT_EQ(profile[1].substr(profile[1].rfind(',')), ",fire_room");
  EXPECT_EQ(profile.back().substr(profile.back().rfind(',')), ",hall");
  EXPECT_NE(table.str().find("space"), std::string::npos) << table.str();
  EXPECT_NE(table.str().find(" hall "), std::string::npos) << table.str();
}

}  // namespace
}  // namespace smoke::tools
