#include "server/scenario/scenario_loader.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "google/protobuf/descriptor.pb.h"
#include "gtest/gtest.h"
#include "server/scenario/scenario_validator.h"
#include "server/sim/cell_map.h"
#include "smoke/v1/scenario.pb.h"
#include "tests/support/status_matchers.h"

namespace smoke::scenario {
namespace {

using smoke::testing::IsOk;
using smoke::testing::StatusIs;

namespace fs = std::filesystem;

constexpr char kMinimalScenario[] = R"pb(
  name: "minimal"
  room {
    size_m { x: 2 y: 2 z: 2 }
    cell_size_m: 0.5
  }
)pb";

// A fresh, empty directory under the test temp dir, removed with the fixture.
class ScenarioFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) /
           absl::StrCat("scenario_loader_test_", info->name(), "_", getpid());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& contents) {
    const fs::path path = dir_ / name;
    std::ofstream out(path, std::ios::binary);
    out << contents;
    return path.string();
  }

  fs::path dir_;
};

TEST(ParseScenarioTextTest, ParsesText) {
  SMOKE_ASSERT_OK_AND_ASSIGN(smoke::v1::Scenario scenario,
                             ParseScenarioText(kMinimalScenario, "minimal"));
  EXPECT_EQ(scenario.name(), "minimal");
  EXPECT_EQ(scenario.room().size_m().y(), 2.0);
  EXPECT_EQ(scenario.room().cell_size_m(), 0.5);
  EXPECT_FALSE(scenario.has_settings());
}

TEST(ParseScenarioTextTest, EmptyTextIsAnEmptyScenario) {
  SMOKE_ASSERT_OK_AND_ASSIGN(smoke::v1::Scenario scenario, ParseScenarioText("", "empty"));
  EXPECT_EQ(scenario.ByteSizeLong(), 0u);
}

TEST(ParseScenarioTextTest, SyntaxErrorNamesOneBasedLineAndColumn) {
  // Line 3, column 17 is the string where a number is expected.
  constexpr char kText[] =
      "name: \"x\"\n"
      "room {\n"
      "  cell_size_m: \"big\"\n"
      "}\n";
  EXPECT_THAT(ParseScenarioText(kText, "bad.textproto"),
              StatusIs(absl::StatusCode::kInvalidArgument, "bad.textproto:3:16: "));
}

TEST(ParseScenarioTextTest, MissingBraceAtEndOfInputIsLocated) {
  EXPECT_THAT(ParseScenarioText("room {\n  cell_size_m: 1\n", "open.textproto"),
              StatusIs(absl::StatusCode::kInvalidArgument, "open.textproto:3:1: "));
}

TEST(ParseScenarioTextTest, UnknownFieldIsRejectedWithItsLocation) {
  constexpr char kText[] =
      "room {\n"
      "  size_m { x: 1 y: 1 z: 1 }\n"
      "    colour: 3\n"
      "}\n";
  absl::StatusOr<smoke::v1::Scenario> scenario = ParseScenarioText(kText, "typo.textproto");
  EXPECT_THAT(scenario, StatusIs(absl::StatusCode::kInvalidArgument, "typo.textproto:3:5: "));
  EXPECT_THAT(scenario, StatusIs(absl::StatusCode::kInvalidArgument, "no field named \"colour\""));
}

TEST(ParseScenarioTextTest, UnknownEnumValueIsLocatedAtTheValue) {
  EXPECT_THAT(ParseScenarioText("settings { backend: BACKEND_TPU }", "enum.textproto"),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "enum.textproto:1:21: Unknown enumeration value of \"BACKEND_TPU\""));
  // The parser notices only at the next token, here on the next line; the error still points at
  // the value.
  EXPECT_THAT(ParseScenarioText("settings {\n  backend: BACKEND_TPU\n}\n", "enum.textproto"),
              StatusIs(absl::StatusCode::kInvalidArgument, "enum.textproto:2:12: "));
}

TEST(ParseScenarioTextTest, BadBoolIsLocatedAtTheValue) {
  EXPECT_THAT(ParseScenarioText("room { openings { open: maybe } }", "bool.textproto"),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "bool.textproto:1:25: Invalid value for boolean field \"open\""));
}

TEST(ParseScenarioTextTest, SingularFieldGivenTwiceIsRejected) {
  EXPECT_THAT(ParseScenarioText("name: \"a\"\nname: \"b\"\n", "twice.textproto"),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "twice.textproto:2:1: Non-repeated field \"name\" is specified multiple "
                       "times."));
}

TEST(ParseScenarioTextTest, TwoActionsInOneEventAreRejected) {
  constexpr char kText[] =
      "events {\n"
      "  ignite_fire { fire: \"a\" }\n"
      "  extinguish_fire { fire: \"a\" }\n"
      "}\n";
  EXPECT_THAT(ParseScenarioText(kText, "oneof.textproto"),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "oneof.textproto:3:3: Field \"extinguish_fire\" is specified along with "
                       "field \"ignite_fire\""));
}

TEST(ParseScenarioTextTest, EveryProblemIsReported) {
  // "1x": the tokenizer complains, then the parser reads "x" as a field name.
  EXPECT_THAT(ParseScenarioText("room { cell_size_m: 1x }", "two"),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "two:1:22: Need space between number and identifier.; two:1:22: Message "
                       "type \"smoke.v1.Room\" has no field named \"x\"."));
}

TEST(ParseScenarioTextTest, NonFiniteNumbersParseAndAreLeftToValidation) {
  SMOKE_ASSERT_OK_AND_ASSIGN(smoke::v1::Scenario scenario,
                             ParseScenarioText("room { cell_size_m: nan size_m { x: -inf } }", "nan"));
  EXPECT_TRUE(std::isnan(scenario.room().cell_size_m()));
  EXPECT_THAT(ValidateScenario(scenario),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "room.size_m.x: must be finite and > 0, got -inf"));
}

TEST(ParseScenarioTextTest, TextOverTheSizeLimitIsRefused) {
  const std::string text(static_cast<size_t>(kMaxScenarioFileBytes) + 1, ' ');
  EXPECT_THAT(ParseScenarioText(text, "huge"),
              StatusIs(absl::StatusCode::kResourceExhausted, "huge: 16777217 bytes exceeds"));
}

TEST(ParseTextMessageTest, WarningsAreErrors) {
  // FileOptions.java_generate_equals_and_hash is marked deprecated: the parser warns about it.
  google::protobuf::FileOptions options;
  EXPECT_THAT(ParseTextMessage("java_package: \"p\"\njava_generate_equals_and_hash: true\n",
                               "options.textproto", &options),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "options.textproto:2:1: warning: text format contains deprecated field "
                       "\"java_generate_equals_and_hash\""));
}

TEST(ParseTextMessageTest, ParsesAnyMessageTypeAndClearsIt) {
  smoke::v1::SimSettings settings;
  settings.set_seed(7);
  ASSERT_THAT(ParseTextMessage("dt_s: 0.02", "override", &settings), IsOk());
  EXPECT_EQ(settings.dt_s(), 0.02);
  EXPECT_FALSE(settings.has_seed());
}

TEST_F(ScenarioFileTest, LoadsAndValidatesAFile) {
  const std::string path = Write("ok.textproto", kMinimalScenario);
  SMOKE_ASSERT_OK_AND_ASSIGN(smoke::v1::Scenario scenario, LoadScenarioFile(path));
  EXPECT_EQ(scenario.name(), "minimal");
}

TEST_F(ScenarioFileTest, MissingFileIsNotFound) {
  const std::string path = (dir_ / "nope.textproto").string();
  EXPECT_THAT(LoadScenarioFile(path), StatusIs(absl::StatusCode::kNotFound, path));
}

TEST_F(ScenarioFileTest, DirectoryIsNotARegularFile) {
  EXPECT_THAT(LoadScenarioFile(dir_.string()),
              StatusIs(absl::StatusCode::kFailedPrecondition,
                       absl::StrCat(dir_.string(), ": not a regular file")));
}

TEST_F(ScenarioFileTest, OversizedFileIsResourceExhausted) {
  const std::string path = Write("big.textproto", kMinimalScenario);
  fs::resize_file(path, static_cast<uintmax_t>(kMaxScenarioFileBytes) + 1);  // sparse: fast
  EXPECT_THAT(LoadScenarioFile(path),
              StatusIs(absl::StatusCode::kResourceExhausted,
                       absl::StrCat(path, ": 16777217 bytes exceeds the limit of 16777216 bytes")));
}

TEST_F(ScenarioFileTest, FileAtTheSizeLimitIsRead) {
  std::string text = kMinimalScenario;
  text.resize(static_cast<size_t>(kMaxScenarioFileBytes), '\n');
  const std::string path = Write("limit.textproto", text);
  EXPECT_THAT(LoadScenarioFile(path), IsOk());
}

TEST_F(ScenarioFileTest, ParseErrorsAreLocatedInTheFile) {
  const std::string path = Write("bad.textproto", "name: \"x\"\nroom { size_m { w: 1 } }\n");
  EXPECT_THAT(LoadScenarioFile(path),
              StatusIs(absl::StatusCode::kInvalidArgument, absl::StrCat(path, ":2:17: ")));
}

TEST_F(ScenarioFileTest, ValidationErrorsArePrefixedWithThePath) {
  const std::string path =
      Write("invalid.textproto", "room { size_m { x: -1 y: 1 z: 1 } cell_size_m: 0.5 }\n");
  EXPECT_THAT(LoadScenarioFile(path),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       absl::StrCat(path, ": room.size_m.x: must be finite and > 0, got -1")));
}

std::vector<fs::path> ShippedScenarios() {
  std::vector<fs::path> paths;
  for (const fs::directory_entry& entry :
       fs::directory_iterator(fs::path(SMOKE_SOURCE_DIR) / "scenarios")) {
    if (entry.path().extension() == ".textproto") paths.push_back(entry.path());
  }
  std::sort(paths.begin(), paths.end());
  return paths;
}

TEST(ShippedScenariosTest, EveryFileInScenariosValidates) {
  const std::vector<fs::path> paths = ShippedScenarios();
  ASSERT_GE(paths.size(), 2u);
  for (const fs::path& path : paths) {
    SCOPED_TRACE(path.string());
    EXPECT_THAT(LoadScenarioFile(path.string()), IsOk());
  }
}

TEST(ShippedScenariosTest, ClosedRoomMatchesTheFdsReference) {
  SMOKE_ASSERT_OK_AND_ASSIGN(
      smoke::v1::Scenario scenario,
      LoadScenarioFile(absl::StrCat(SMOKE_SOURCE_DIR, "/scenarios/closed-room.textproto")));
  SMOKE_ASSERT_OK_AND_ASSIGN(smoke::sim::CellMap map, smoke::sim::CellMap::Build(scenario.room()));
  EXPECT_EQ(map.nx(), 32);
  EXPECT_EQ(map.ny(), 24);
  EXPECT_EQ(map.nz(), 32);
  // The 0.25 m x 0.25 m leak: 2 x 2 wall cells, repeated through every halo layer.
  EXPECT_EQ(std::count(map.types().begin(), map.types().end(), smoke::sim::CellType::kOpen),
            2 * 2 * smoke::sim::CellMap::kHalo);
  ASSERT_EQ(scenario.fires_size(), 1);
  EXPECT_EQ(scenario.fires(0).area_m2(), 0.25);
  EXPECT_EQ(scenario.settings().backend(), smoke::v1::BACKEND_CPU);
  ASSERT_EQ(scenario.probes_size(), 2);
  EXPECT_EQ(scenario.probes(1).name(), "head_loc2");
}

TEST(ShippedScenariosTest, DoorRoomDoorIsSevenCellsByTwoMetres) {
  SMOKE_ASSERT_OK_AND_ASSIGN(
      smoke::v1::Scenario scenario,
      LoadScenarioFile(absl::StrCat(SMOKE_SOURCE_DIR, "/scenarios/door-room.textproto")));
  SMOKE_ASSERT_OK_AND_ASSIGN(smoke::sim::CellMap map, smoke::sim::CellMap::Build(scenario.room()));
  // Door 7 x 16 cells plus the 2 x 2 leak, in every halo layer.
  EXPECT_EQ(std::count(map.types().begin(), map.types().end(), smoke::sim::CellType::kOpen),
            (7 * 16 + 2 * 2) * smoke::sim::CellMap::kHalo);
  // Just outside the door centre (x = 4 + h / 2, y = 1 m, z = 1.9375 m) is open.
  EXPECT_EQ(map.TypeAt(4.0625f, 1.0f, 1.9375f), smoke::sim::CellType::kOpen);
  EXPECT_EQ(map.TypeAt(4.0625f, 2.0625f, 1.9375f), smoke::sim::CellType::kSolid);  // above it
}

}  // namespace
}  // namespace smoke::scenario
