#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "gtest/gtest.h"
#include "server/report/csv_writer.h"
#include "server/report/png_plot.h"
#include "tests/support/status_matchers.h"

namespace smoke::report {
namespace {

using ::smoke::image::Rgb;
using ::smoke::image::RgbImage;
using ::smoke::testing::IsOk;
using ::smoke::testing::StatusIs;

std::string TempPath(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      ("smoke_report_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(CsvWriterTest, WritesHeaderAndRowsQuotingWhereNeeded) {
  const std::string path = TempPath("rows.csv");
  SMOKE_ASSERT_OK_AND_ASSIGN(CsvWriter csv, CsvWriter::Open(path, {"name", "value"}));
  ASSERT_THAT(csv.WriteRow({"plain", "1"}), IsOk());
  ASSERT_THAT(csv.WriteRow({"a,b", "say \"hi\""}), IsOk());
  EXPECT_THAT(csv.WriteRow({"too", "many", "fields"}),
              StatusIs(absl::StatusCode::kInvalidArgument, ""));
  ASSERT_THAT(csv.Close(), IsOk());
  EXPECT_EQ(ReadAll(path), "name,value\nplain,1\n\"a,b\",\"say \"\"hi\"\"\"\n");
  EXPECT_THAT(csv.WriteRow({"x", "y"}), StatusIs(absl::StatusCode::kFailedPrecondition, ""));
}

TEST(CsvWriterTest, MissingDirectoryNamesThePath) {
  EXPECT_THAT(CsvWriter::Open("/nonexistent-dir/x.csv", {"a"}),
              StatusIs(absl::StatusCode::kNotFound, "/nonexistent-dir/x.csv"));
}

TEST(ProfilePlotTest, DrawsTheDenseLayerUnderTheCeilingBrighterThanTheFloor) {
  ProfileSeries series;
  series.cell_size_m = 0.5;
  for (int t = 0; t < 10; ++t) {
    series.times_s.push_back(t);
    series.profiles.push_back({0.0, 0.0, 1.0, 8.0});  // smoke in the top layer only
  }
  ProfilePlotLayout layout;
  SMOKE_ASSERT_OK_AND_ASSIGN(RgbImage image, RenderProfilePlot(series, {}, &layout));
  ASSERT_GT(layout.plot_width, 0);
  ASSERT_GT(layout.plot_height, 0);
  auto brightness = [&](int x, int y) {
    const Rgb px = image.At(x, y);
    return px.r + px.g + px.b;
  };
  const int x = layout.plot_x + layout.plot_width / 2;
  const int top = layout.plot_y + layout.plot_height / 8;          // inside the ceiling layer
  const int bottom = layout.plot_y + layout.plot_height * 7 / 8;   // inside the floor layer
  EXPECT_GT(brightness(x, top), brightness(x, bottom) + 100);
}

TEST(ProfilePlotTest, WritesAPngFileAndRejectsRaggedSeries) {
  ProfileSeries series;
  series.cell_size_m = 0.1;
  series.times_s = {0.0, 1.0};
  series.profiles = {{0.0, 1.0}, {0.0, 2.0}};
  const std::string path = TempPath("plot.png");
  ASSERT_THAT(WriteProfilePlotPng(series, path), IsOk());
  EXPECT_EQ(ReadAll(path).substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  series.profiles[1].push_back(3.0);
  EXPECT_THAT(WriteProfilePlotPng(series, path), StatusIs(absl::StatusCode::kInvalidArgument, ""));
}

}  // namespace
}  // namespace smoke::report
