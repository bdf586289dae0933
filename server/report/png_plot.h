// Profile-over-time plot: how the smoke's vertical profile evolves, as a PNG heat map.
//
//   x axis: time; one column per output sample, left to right, ticks in seconds;
//   y axis: height; one row per horizontal cell layer, floor at the bottom, ceiling at the top,
//           ticks in metres;
//   colour: particles per free cell of the layer (viridis: dark violet = 0, yellow = the scale's
//           maximum); a colour bar at the right, ticks in particles per cell;
//   a thin white line traces the layer height of each column.
// Tick labels are plain numbers (no units in the image; the units are those above). Each data
// cell is a block of pixels, so the plot area is at least min_plot_width_px x min_plot_height_px;
// with more samples than max_plot_width_px each pixel column shows the nearest sample.
//
//   ProfileSeries series{.cell_size_m = 0.125};
//   ...one times_s / profiles / layer_height_m entry per sample...
//   absl::Status status = WriteProfilePlotPng(series, "out/profile.png");
//
// Errors: InvalidArgument when the series is malformed (named in the message); otherwise those of
// WritePngFile (image/png_encoder.h). Pure functions of their inputs; thread-safe.
#ifndef SMOKE_SERVER_REPORT_PNG_PLOT_H_
#define SMOKE_SERVER_REPORT_PNG_PLOT_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "image/rgb_image.h"

namespace smoke::report {

struct ProfileSeries {
  double cell_size_m = 0.0;  // thickness of one layer; finite and > 0
  std::vector<double> times_s;  // one per sample, finite, strictly increasing; at least one
  // One per sample, each with one value per layer, bottom layer first (VerticalProfile's
  // order); every profile has the same, non-zero, number of layers.
  std::vector<std::vector<double>> profiles;
  // One per sample, metres above the floor; or empty for no layer trace.
  std::vector<double> layer_height_m;
};

struct ProfilePlotOptions {
  // The particles-per-cell value drawn in the top colour; <= 0 uses the series' maximum.
  double max_value = 0.0;
  int min_plot_width_px = 600;
  int min_plot_height_px = 300;
  int max_plot_width_px = 2000;
};

// Where the data area lies in the rendered image (for tests and annotations).
struct ProfilePlotLayout {
  int plot_x = 0;  // left edge of the first column
  int plot_y = 0;  // top edge of the ceiling layer
  int plot_width = 0;
  int plot_height = 0;
};

absl::StatusOr<image::RgbImage> RenderProfilePlot(const ProfileSeries& series,
                                           const ProfilePlotOptions& options = {},
                                           ProfilePlotLayout* layout = nullptr);

// Renders and writes the plot to `path` as PNG.
absl::Status WriteProfilePlotPng(const ProfileSeries& series, const std::string& path,
                                 const ProfilePlotOptions& options = {});

}  // namespace smoke::report

#endif  // SMOKE_SERVER_REPORT_PNG_PLOT_H_
