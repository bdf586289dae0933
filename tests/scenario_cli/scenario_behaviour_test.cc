// Short behavioural checks of the training scenarios: scenarios/kitchen-fire.textproto,
// scenarios/large-hall.textproto and the buildings scenarios/flat.textproto and
// scenarios/two-storey.textproto run in the real smoke-sim binary for their first tens of
// simulated seconds (a few seconds of wall time each), and their layer.csv must show real smoke:
// a layer that forms under the ceiling and comes down, ceiling detectors before head-height
// probes, clear air at head height in the tall hall, smoke that spreads from the fire room
// through open doors only, and up a stairwell to the floor above. The long checks (door against no door,
// vents against no vents) are in scenarios/README.md with their figures.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "gtest/gtest.h"
#include "tests/scenario_cli/run_command.h"
#include "tests/server/test_server.h"

namespace smoke::testing {
namespace {

// layer.csv as rows keyed by column name.
using Row = std::map<std::string, double>;

std::vector<Row> ReadCsv(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::vector<Row> rows;
  if (!std::getline(in, line)) return rows;
  const std::vector<std::string> header = absl::StrSplit(line, ',');
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = absl::StrSplit(line, ',');
    Row row;
    for (size_t i = 0; i < header.size() && i < cells.size(); ++i) {
      double value = 0.0;
      EXPECT_TRUE(absl::SimpleAtod(cells[i], &value)) << header[i] << " = " << cells[i];
      row[header[i]] = value;
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

// Runs smoke-sim on scenarios/<name>.textproto for `duration_s`, sampling every 5 s.
std::vector<Row> Simulate(const std::string& name, double duration_s, const TempDir& dir) {
  const std::string scenario =
      (std::filesystem::path(SMOKE_SOURCE_DIR) / "scenarios" / (name + ".textproto")).string();
  const CommandResult result = RunCommand(
      SMOKE_SIM_BIN, {"--scenario", scenario, "--duration_s", std::to_string(duration_s), "--out",
                      dir.path(), "--sample_every_s", "5"});
  EXPECT_EQ(result.exit_code, 0) << result.output;
  return ReadCsv(dir.path() + "/layer.csv");
}

const Row& At(const std::vector<Row>& rows, double t_s) {
  for (const Row& row : rows) {
    if (std::abs(row.at("time_s") - t_s) < 1e-6) return row;
  }
  ADD_FAILURE() << "no sample at " << t_s << " s";
  static const Row kEmpty;
  return kEmpty;
}

double Get(const Row& row, const std::string& column) {
  const auto it = row.find(column);
  if (it == row.end()) {
    ADD_FAILURE() << "no column " << column;
    return 0.0;
  }
  return it->second;
}

TEST(ScenarioCliBehaviour, KitchenLayerFormsUnderTheCeilingAndComesDown) {
  TempDir dir;
  const std::vector<Row> rows = Simulate("kitchen-fire", 45.0, dir);
  ASSERT_GE(rows.size(), 10u);
  const double ceiling_m = 2.5;
  EXPECT_DOUBLE_EQ(Get(At(rows, 0.0), "layer_height_m"), ceiling_m);
  // t-squared fast: 42 kW at 30 s, 95 kW at 45 s. The layer is under the ceiling and descends.
  const double layer30 = Get(At(rows, 30.0), "layer_height_m");
  const double layer45 = Get(At(rows, 45.0), "layer_height_m");
  EXPECT_LT(layer30, ceiling_m - 0.3);
  EXPECT_GT(layer30, 1.0);
  EXPECT_LT(layer45, layer30);
  EXPECT_GT(layer45, 0.5);
  // The ceiling alarm goes off by 30 s; the head-height probe by the door still sees clearly
  // then (it is the farthest from the stove) and less well 15 s later.
  EXPECT_EQ(Get(At(rows, 30.0), "ceiling_detector_detector"), 1.0);
  EXPECT_EQ(Get(At(rows, 30.0), "head_door_visibility_m"), 30.0);
  EXPECT_LT(Get(At(rows, 45.0), "head_door_visibility_m"), 30.0);
  EXPECT_GT(Get(At(rows, 45.0), "ceiling_detector_soot_kg_m3"),
            Get(At(rows, 45.0), "head_door_soot_kg_m3"));
}

TEST(ScenarioCliBehaviour, HallLayerFormsUnderTheRoofAboveClearAir) {
  TempDir dir;
  const std::vector<Row> rows = Simulate("large-hall", 60.0, dir);
  ASSERT_GE(rows.size(), 12u);
  const double roof_m = 8.0;
  EXPECT_DOUBLE_EQ(Get(At(rows, 0.0), "layer_height_m"), roof_m);
  // 169 kW at 60 s: a layer under the roof, well above head height.
  const double layer60 = Get(At(rows, 60.0), "layer_height_m");
  EXPECT_LT(layer60, roof_m - 0.5);
  EXPECT_GT(layer60, 4.0);
  // The detector 2 m from the fire axis goes off first, the one 10 m away later.
  EXPECT_EQ(Get(At(rows, 30.0), "detector_near_detector"), 1.0);
  EXPECT_EQ(Get(At(rows, 30.0), "detector_mid_detector"), 0.0);
  EXPECT_GT(Get(At(rows, 60.0), "detector_near_soot_kg_m3"), 0.0);
  for (const char* probe : {"head_center", "head_exit", "head_far"}) {
    EXPECT_EQ(Get(At(rows, 60.0), std::string(probe) + "_visibility_m"), 30.0) << probe;
  }
}

TEST(ScenarioCliBehaviour, FlatSmokeSpillsIntoTheCorridorButNotBehindTheShutDoor) {
  TempDir dir;
  const std::vector<Row> rows = Simulate("flat", 90.0, dir);
  ASSERT_GE(rows.size(), 18u);
  // The bedroom fills first (t-squared fast: 42 kW at 30 s, 169 kW at 60 s) and its layer
  // comes down; the corridor gets smoke through the open bedroom door; the living room, behind
  // its shut door, none at all.
  EXPECT_GT(Get(At(rows, 30.0), "bedroom_soot_kg"), Get(At(rows, 30.0), "corridor_soot_kg"));
  EXPECT_GT(Get(At(rows, 60.0), "corridor_soot_kg"), 0.0);
  EXPECT_LT(Get(At(rows, 60.0), "bedroom_layer_height_m"), 2.4 - 0.3);
  for (const Row& row : rows) EXPECT_EQ(Get(row, "living_soot_kg"), 0.0) << row.at("time_s");
  EXPECT_EQ(Get(At(rows, 90.0), "living_head_detector"), 0.0);
  // Along the corridor the smoke arrives by the bedroom door first.
  EXPECT_EQ(Get(At(rows, 45.0), "bedroom_head_detector"), 1.0);
  EXPECT_GT(Get(At(rows, 60.0), "corridor_by_bedroom_soot_kg_m3"),
            Get(At(rows, 60.0), "corridor_by_stair_soot_kg_m3"));
}

TEST(ScenarioCliBehaviour, TwoStoreySmokeRisesUpTheStairwellToTheFloorAbove) {
  TempDir dir;
  const std::vector<Row> rows = Simulate("two-storey", 150.0, dir);
  ASSERT_GE(rows.size(), 30u);
  // Fire room, then the hall through its door, then up the stair to the upper floor, whose
  // layer hangs from its own ceiling (5.4 m) above its floor (2.8 m).
  const Row& end = At(rows, 150.0);
  EXPECT_GT(Get(end, "fire_room_soot_kg"), Get(end, "hall_soot_kg"));
  EXPECT_GT(Get(end, "hall_soot_kg"), 0.0);
  EXPECT_GT(Get(end, "stair_soot_kg"), 0.0);
  EXPECT_GT(Get(end, "upper_soot_kg"), 0.0);
  EXPECT_GT(Get(end, "upper_layer_height_m"), 2.8);
  EXPECT_LT(Get(end, "upper_layer_height_m"), 5.4);
  EXPECT_EQ(Get(At(rows, 60.0), "fire_room_head_detector"), 1.0);
  EXPECT_EQ(Get(At(rows, 120.0), "hall_head_detector"), 1.0);
  EXPECT_EQ(Get(At(rows, 120.0), "upper_head_detector"), 0.0);
}

}  // namespace
}  // namespace smoke::testing
