// LineChart: x-y line plots for the benchmark reports (our curves over a reference's, runtime
// against error). Axes with ticks and labels, one colour per series, solid or dashed, optional
// point markers, a legend. Uses the built-in pixel font (pixel_font.h), so it needs no plotting
// library.
//
//   LineChart chart;
//   chart.title = "closed-room: layer height";
//   chart.x_label = "time s";
//   chart.y_label = "height m";
//   chart.series.push_back({"ours", kChartBlue, false, false, {{0, 3.0}, {15, 1.7}}});
//   absl::Status s = WriteLineChartPng(chart, "out/layer.png");
//
// Axis ranges default to the data's (with y from 0 when all values are >= 0); log_x plots the x
// axis in decades. Errors: InvalidArgument for a chart without any finite point or a log axis
// over values <= 0; otherwise those of WritePngFile. Pure; thread-safe.
#ifndef SMOKE_SERVER_REPORT_LINE_CHART_H_
#define SMOKE_SERVER_REPORT_LINE_CHART_H_

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "image/rgb_image.h"

namespace smoke::report {

inline constexpr image::Rgb kChartBlue{31, 119, 180};
inline constexpr image::Rgb kChartOrange{255, 127, 14};
inline constexpr image::Rgb kChartGreen{44, 160, 44};
inline constexpr image::Rgb kChartRed{214, 39, 40};
inline constexpr image::Rgb kChartPurple{148, 103, 189};
inline constexpr image::Rgb kChartGrey{127, 127, 127};

struct ChartSeries {
  std::string name;
  image::Rgb color;
  bool dashed = false;
  bool markers = false;  // a square at every point; with no line when `points_only`
  std::vector<std::pair<double, double>> points;  // (x, y); non-finite points are skipped
  bool points_only = false;
};

struct LineChart {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<ChartSeries> series;
  std::optional<double> x_min, x_max, y_min, y_max;
  bool log_x = false;
  int width = 900;
  int height = 520;
};

absl::StatusOr<image::RgbImage> RenderLineChart(const LineChart& chart);
absl::Status WriteLineChartPng(const LineChart& chart, const std::string& path);

}  // namespace smoke::report

#endif  // SMOKE_SERVER_REPORT_LINE_CHART_H_
