// `smoke-scenario check --preview DIR`: the rendering library (client/scenario_preview.h) on the
// shipped flat scenario, pixel by pixel, and the binary writing the PNG pair of the printed size.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "client/scenario_check.h"
#include "client/scenario_preview.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/scenario_cli/run_command.h"
#include "tests/server/test_server.h"

namespace smoke::testing {
namespace {

using ::smoke::client::PreviewImage;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr double kFlatCellM = 0.2;  // scenarios/flat.textproto: 10 x 2.4 x 5 m at 0.2 m

std::string SourcePath(const std::string& relative) {
  return (std::filesystem::path(SMOKE_SOURCE_DIR) / relative).string();
}

smoke::v1::Scenario Flat() {
  smoke::client::ScenarioCheck check =
      smoke::client::CheckScenarioFile(SourcePath("scenarios/flat.textproto"));
  EXPECT_TRUE(check.ok()) << check.status;
  return check.scenario.value_or(smoke::v1::Scenario());
}

// The colour at the centre of the cell holding (x, second) m (pick points inside a cell, not
// on its edge): second is z on the plan and y on
// the section (rows counted down from the top wall layer, ny = 12 in the flat).
image::Rgb PlanAt(const PreviewImage& plan, double x_m, double z_m) {
  const int u = static_cast<int>(std::floor(x_m / kFlatCellM)) + 1;  // + the wall layer
  const int v = static_cast<int>(std::floor(z_m / kFlatCellM)) + 1;
  return plan.image.At(u * plan.cell_px + plan.cell_px / 2, v * plan.cell_px + plan.cell_px / 2);
}
image::Rgb SectionAt(const PreviewImage& section, double x_m, double y_m) {
  const int u = static_cast<int>(std::floor(x_m / kFlatCellM)) + 1;
  const int v = 12 - static_cast<int>(std::floor(y_m / kFlatCellM));
  return section.image.At(u * section.cell_px + section.cell_px / 2,
                          v * section.cell_px + section.cell_px / 2);
}

TEST(ScenarioPreview, PixelsPerCellAimAt800PxWithAtLeastTwo) {
  EXPECT_EQ(smoke::client::PreviewPixelsPerCell(52, 27), 15);
  EXPECT_EQ(smoke::client::PreviewPixelsPerCell(10, 100), 8);
  EXPECT_EQ(smoke::client::PreviewPixelsPerCell(2000, 40), 2);
}

TEST(ScenarioPreview, PlanShowsSpacesWallsOpeningsFiresAndProbes) {
  absl::StatusOr<PreviewImage> plan = smoke::client::RenderPlan(Flat());
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->cell_px, 15);
  EXPECT_EQ(plan->image.width(), 52 * 15);  // 50 x 25 cells plus the wall layer each side
  EXPECT_EQ(plan->image.height(), 27 * 15);
  EXPECT_EQ(plan->description, "plan at y = 1.20 m, x right, z down");  // mid-height of 2.4 m

  const image::Rgb bedroom = PlanAt(*plan, 3.1, 1.1);
  const image::Rgb wall = PlanAt(*plan, 3.7, 1.1);  // between bedroom and living room
  EXPECT_NE(bedroom, wall);
  EXPECT_EQ(bedroom, smoke::client::kPreviewSpacePalette[0]);
  EXPECT_EQ(wall, smoke::client::kPreviewSolid);
  EXPECT_EQ(PlanAt(*plan, 8.1, 2.1), smoke::client::kPreviewSpacePalette[1]);  // living
  EXPECT_EQ(PlanAt(*plan, 8.1, 4.5), smoke::client::kPreviewSpacePalette[2]);  // corridor
  EXPECT_EQ(PlanAt(*plan, 2.5, 3.7), smoke::client::kPreviewInternalOpen);     // bedroom door
  EXPECT_EQ(PlanAt(*plan, 5.3, 3.7), smoke::client::kPreviewClosedOpening);    // living door
  EXPECT_EQ(PlanAt(*plan, 10.1, 4.5), smoke::client::kPreviewClosedOpening);   // stair door
  EXPECT_EQ(PlanAt(*plan, -0.1, 2.1), smoke::client::kPreviewSolid);           // outer wall
  EXPECT_EQ(PlanAt(*plan, 1.1, 2.1), smoke::client::kPreviewFire);            // the bed fire
  EXPECT_EQ(PlanAt(*plan, 0.3, 2.1), smoke::client::kPreviewSpacePalette[0]);  // beyond its 0.71 m
  // The corridor_by_stair probe at (9.0, 4.4) m.
  EXPECT_EQ(plan->image.At(46 * 15, 23 * 15), smoke::client::kPreviewProbe);
}

TEST(ScenarioPreview, AnOpenDoorToTheOutsideIsGreen) {
  smoke::v1::Scenario flat = Flat();
  ASSERT_EQ(flat.room().openings(2).name(), "stair_door");
  flat.mutable_room()->mutable_openings(2)->set_open(true);
  absl::StatusOr<PreviewImage> plan = smoke::client::RenderPlan(flat);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(PlanAt(*plan, 10.1, 4.5), smoke::client::kPreviewOutsideOpen);
}

TEST(ScenarioPreview, SectionRunsAlongXWithYUp) {
  absl::StatusOr<PreviewImage> section = smoke::client::RenderSection(Flat());
  ASSERT_TRUE(section.ok()) << section.status();
  EXPECT_EQ(section->image.width(), 52 * 15);
  EXPECT_EQ(section->image.height(), 14 * 15);  // 12 layers plus floor and ceiling
  EXPECT_EQ(section->description, "section at z = 2.50 m, x right, y up");
  EXPECT_EQ(SectionAt(*section, 3.1, 1.1), smoke::client::kPreviewSpacePalette[0]);
  EXPECT_EQ(SectionAt(*section, 3.7, 1.1), smoke::client::kPreviewSolid);
  EXPECT_EQ(SectionAt(*section, 8.1, 2.3), smoke::client::kPreviewSpacePalette[1]);
  EXPECT_EQ(SectionAt(*section, 8.1, 2.5), smoke::client::kPreviewSolid);  // the ceiling
  // The fire's mark rises from its fuel surface (y = 0.4 m) at x = 1.0 m.
  const int x = static_cast<int>(std::lround((1.0 / kFlatCellM + 1.0) * section->cell_px));
  const int y = static_cast<int>(std::lround((12 + 1 - 0.4 / kFlatCellM) * section->cell_px));
  EXPECT_EQ(section->image.At(x, y - 3), smoke::client::kPreviewFire);
  EXPECT_EQ(section->image.At(x, y + 3), smoke::client::kPreviewSpacePalette[0]);
}

// ---- the binary -------------------------------------------------------------------------------

CommandResult RunTool(const std::vector<std::string>& args) {
  return RunCommand(SMOKE_SCENARIO_BIN, args, "env -u SMOKE_TOKEN");
}

struct PrintedPreview {
  std::string path;
  int width = 0;
  int height = 0;
};

// The "preview: PATH (W x H px, ...)" lines of an output.
std::vector<PrintedPreview> PrintedPreviews(const std::string& output) {
  std::vector<PrintedPreview> previews;
  for (absl::string_view line : absl::StrSplit(output, '\n')) {
    if (!absl::ConsumePrefix(&line, "preview: ")) continue;
    const size_t open = line.rfind(" (");
    std::vector<absl::string_view> size = absl::StrSplit(line.substr(open + 2), ' ');
    PrintedPreview preview;
    preview.path = std::string(line.substr(0, open));
    EXPECT_GE(size.size(), 4u) << line;
    if (size.size() < 4 || !absl::SimpleAtoi(size[0], &preview.width) ||
        !absl::SimpleAtoi(size[2], &preview.height)) {
      ADD_FAILURE() << "bad preview line: " << line;
      continue;
    }
    previews.push_back(preview);
  }
  return previews;
}

uint32_t BigEndian(const std::string& bytes, size_t at) {
  uint32_t value = 0;
  for (size_t i = 0; i < 4; ++i) value = (value << 8) | static_cast<uint8_t>(bytes[at + i]);
  return value;
}

// Checks that `path` is a PNG of width x height (the signature and the IHDR chunk).
void ExpectPngOfSize(const std::string& path, int width, int height) {
  std::ifstream in(path, std::ios::binary);
  std::string bytes(24, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_EQ(in.gcount(), 24) << path;
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << path;
  EXPECT_EQ(bytes.substr(12, 4), "IHDR") << path;
  EXPECT_EQ(BigEndian(bytes, 16), static_cast<uint32_t>(width)) << path;
  EXPECT_EQ(BigEndian(bytes, 20), static_cast<uint32_t>(height)) << path;
}

TEST(ScenarioCliPreview, WritesPlanAndSectionPngsOfThePrintedSize) {
  TempDir dir;
  const std::string out = (std::filesystem::path(dir.path()) / "new" / "preview").string();
  const CommandResult result =
      RunTool({"check", SourcePath("scenarios/flat.textproto"), "--preview", out});
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const std::vector<PrintedPreview> previews = PrintedPreviews(result.output);
  ASSERT_EQ(previews.size(), 2u) << result.output;
  EXPECT_EQ(previews[0].path, out + "/flat-plan.png");
  EXPECT_EQ(previews[1].path, out + "/flat-section.png");
  EXPECT_THAT(result.output, HasSubstr("(780 x 405 px, plan at y = 1.20 m, x right, z down)"));
  for (const PrintedPreview& preview : previews) {
    ExpectPngOfSize(preview.path, preview.width, preview.height);
  }
}

TEST(ScenarioCliPreview, OnePairPerValidFileAndNoneForABadOne) {
  TempDir dir;
  const std::string bad = dir.Write("bad.textproto", "name: \"x\"\nroom {\n  colour: 1\n}\n");
  const std::string out = (std::filesystem::path(dir.path()) / "out").string();
  const CommandResult result =
      RunTool({"check", SourcePath("scenarios/flat.textproto"), bad,
               SourcePath("scenarios/two-storey.textproto"), "--preview", out});
  EXPECT_EQ(result.exit_code, 1) << result.output;
  const std::vector<PrintedPreview> previews = PrintedPreviews(result.output);
  ASSERT_EQ(previews.size(), 4u) << result.output;
  EXPECT_EQ(previews[2].path, out + "/two-storey-plan.png");
  EXPECT_EQ(previews[3].path, out + "/two-storey-section.png");
  for (const PrintedPreview& preview : previews) {
    ExpectPngOfSize(preview.path, preview.width, preview.height);
  }
  EXPECT_FALSE(std::filesystem::exists(out + "/bad-plan.png"));
}

TEST(ScenarioCliPreview, UncreatableDirectoryExitsOneNamingIt) {
  TempDir dir;
  const std::string file = dir.Write("not-a-dir", "x");
  const std::string out = file + "/preview";
  const CommandResult result =
      RunTool({"check", SourcePath("scenarios/flat.textproto"), "--preview", out});
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_THAT(result.output,
              HasSubstr(absl::StrCat("smoke-scenario: preview: ", out,
                                     ": cannot create the preview directory")));
  EXPECT_THAT(result.output, HasSubstr(": ok: "));  // the check itself still reports
  EXPECT_THAT(result.output, Not(HasSubstr("preview: " + out + "/")));
}

TEST(ScenarioCliPreview, HelpDocumentsThePreviewFlag) {
  const CommandResult result = RunTool({"--help"});
  EXPECT_THAT(result.output, HasSubstr("check FILE... [--preview DIR]"));
  EXPECT_THAT(result.output, HasSubstr("-plan.png"));
}

}  // namespace
}  // namespace smoke::testing
