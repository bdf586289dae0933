#include "server/report/png_plot.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "image/png_encoder.h"
#include "server/report/color_map.h"
#include "server/report/pixel_font.h"

namespace smoke::report {
namespace {

constexpr image::Rgb kBackground = {24, 24, 28};
constexpr image::Rgb kInk = {210, 210, 210};
constexpr image::Rgb kLayerLine = {255, 255, 255};
constexpr int kFontScale = 2;
constexpr int kTickPx = 5;
constexpr int kGapPx = 4;
constexpr int kMarginPx = 10;
constexpr int kBarGapPx = 16;
constexpr int kBarWidthPx = 14;
constexpr int kTargetTicks = 6;

absl::Status Check(const ProfileSeries& s) {
  if (!(std::isfinite(s.cell_size_m) && s.cell_size_m > 0.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("profile plot: cell_size_m must be finite and > 0, got ", s.cell_size_m));
  }
  if (s.times_s.empty()) return absl::InvalidArgumentError("profile plot: no samples");
  if (s.profiles.size() != s.times_s.size()) {
    return absl::InvalidArgumentError(absl::StrCat("profile plot: ", s.profiles.size(),
                                                   " profiles for ", s.times_s.size(), " times"));
  }
  if (!s.layer_height_m.empty() && s.layer_height_m.size() != s.times_s.size()) {
    return absl::InvalidArgumentError(absl::StrCat("profile plot: ", s.layer_height_m.size(),
                                                   " layer heights for ", s.times_s.size(),
                                                   " times"));
  }
  const size_t layers = s.profiles.front().size();
  if (layers == 0) return absl::InvalidArgumentError("profile plot: profiles[0] has no layers");
  for (size_t c = 0; c < s.times_s.size(); ++c) {
    if (s.profiles[c].size() != layers) {
      return absl::InvalidArgumentError(absl::StrCat("profile plot: profiles[", c, "] has ",
                                                     s.profiles[c].size(), " layers, profiles[0] ",
                                                     layers));
    }
    if (!std::isfinite(s.times_s[c]) || (c > 0 && !(s.times_s[c] > s.times_s[c - 1]))) {
      return absl::InvalidArgumentError(
          absl::StrCat("profile plot: times_s[", c, "] = ", s.times_s[c],
                       " is not finite or not after the previous sample"));
    }
  }
  return absl::OkStatus();
}

// A round tick spacing (1, 2 or 5 times a power of ten) giving about kTargetTicks over `span`.
double NiceStep(double span) {
  if (!(span > 0.0)) return 1.0;
  const double raw = span / kTargetTicks;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double n = raw / magnitude;
  return (n < 1.5 ? 1.0 : n < 3.0 ? 2.0 : n < 7.0 ? 5.0 : 10.0) * magnitude;
}

// The multiples of `step` in [lo, hi] and their labels.
struct Tick {
  double value;
  std::string label;
};
std::vector<Tick> Ticks(double lo, double hi, double step) {
  const int decimals = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  std::vector<Tick> ticks;
  const double eps = step * 1e-9;
  for (double k = std::ceil((lo - eps) / step); k * step <= hi + eps; k += 1.0) {
    const double v = k * step;
    ticks.push_back({v, absl::StrFormat("%.*f", decimals, v == 0.0 ? 0.0 : v)});
  }
  return ticks;
}

int WidestLabel(const std::vector<Tick>& ticks) {
  int w = 0;
  for (const Tick& t : ticks) w = std::max(w, TextWidth(t.label, kFontScale));
  return w;
}

}  // namespace

absl::StatusOr<image::RgbImage> RenderProfilePlot(const ProfileSeries& series,
                                           const ProfilePlotOptions& options,
                                           ProfilePlotLayout* layout_out) {
  if (absl::Status status = Check(series); !status.ok()) return status;
  const int cols = static_cast<int>(series.times_s.size());
  const int rows = static_cast<int>(series.profiles.front().size());
  const double room_height_m = series.cell_size_m * rows;

  double max_value = options.max_value;
  if (!(max_value > 0.0)) {
    max_value = 0.0;
    for (const auto& profile : series.profiles) {
      for (const double v : profile) {
        if (std::isfinite(v)) max_value = std::max(max_value, v);
      }
    }
    if (!(max_value > 0.0)) max_value = 1.0;
  }

  // Plot area: whole pixel blocks per data cell, or nearest-sample columns when too many.
  const int min_w = std::max(1, options.min_plot_width_px);
  const int min_h = std::max(1, options.min_plot_height_px);
  const int max_w = std::max(min_w, options.max_plot_width_px);
  const int block_w = std::max(1, (min_w + cols - 1) / cols);
  const int plot_w = cols > max_w ? max_w : cols * block_w;
  const int block_h = std::max(1, (min_h + rows - 1) / rows);
  const int plot_h = rows * block_h;

  const double t0 = series.times_s.front();
  const double t1 = series.times_s.back();
  const std::vector<Tick> x_ticks = Ticks(t0, t1, NiceStep(t1 - t0));
  const std::vector<Tick> y_ticks = Ticks(0.0, room_height_m, NiceStep(room_height_m));
  const std::vector<Tick> bar_ticks = Ticks(0.0, max_value, NiceStep(max_value));

  const int glyph_h = kGlyphHeight * kFontScale;
  const int left = kMarginPx + WidestLabel(y_ticks) + kGapPx + kTickPx;
  const int top = kMarginPx + glyph_h / 2;
  const int bar_x = left + plot_w + kBarGapPx;
  // Room for the last x label to overhang the plot's right edge.
  const int right_extent =
      std::max(bar_x + kBarWidthPx + kTickPx + kGapPx + WidestLabel(bar_ticks),
               left + plot_w + WidestLabel(x_ticks) / 2);
  const int width = right_extent + kMarginPx;
  const int height = top + plot_h + kTickPx + kGapPx + glyph_h + kMarginPx;
  image::RgbImage image(width, height, kBackground);

  const auto column_of = [&](int px) {
    return static_cast<int>(static_cast<int64_t>(px) * cols / plot_w);
  };
  // Height (m) to image row; the ceiling maps to the top row of the plot.
  const auto row_of_height = [&](double h_m) {
    const double frac = std::clamp(h_m / room_height_m, 0.0, 1.0);
    const int y = top + static_cast<int>(std::lround((1.0 - frac) * plot_h));
    return std::clamp(y, top, top + plot_h - 1);
  };

  // The heat map.
  for (int px = 0; px < plot_w; ++px) {
    const std::vector<double>& profile = series.profiles[static_cast<size_t>(column_of(px))];
    for (int r = 0; r < rows; ++r) {
      const double v = profile[static_cast<size_t>(rows - 1 - r)];
      image.FillRect(left + px, top + r * block_h, 1, block_h, Viridis(v / max_value));
    }
  }

  // The layer-height trace: a 2 px line, joined vertically between neighbouring columns.
  if (!series.layer_height_m.empty()) {
    int previous_y = -1;
    for (int px = 0; px < plot_w; ++px) {
      const double h = series.layer_height_m[static_cast<size_t>(column_of(px))];
      if (!std::isfinite(h)) {
        previous_y = -1;
        continue;
      }
      const int y = row_of_height(h);
      const int from = previous_y < 0 ? y : std::min(previous_y, y);
      const int to = previous_y < 0 ? y : std::max(previous_y, y);
      image.FillRect(left + px, from, 1, to - from + 1, kLayerLine);
      if (y + 1 < top + plot_h) image.Set(left + px, y + 1, kLayerLine);
      previous_y = y;
    }
  }

  // X ticks: time, placed by interpolating between the column centres around it.
  const auto x_of_time = [&](double t) {
    const auto centre = [&](int c) { return (c + 0.5) * plot_w / cols; };
    if (cols == 1) return left + static_cast<int>(centre(0));
    const auto it = std::upper_bound(series.times_s.begin(), series.times_s.end(), t);
    const int c = std::clamp(static_cast<int>(it - series.times_s.begin()) - 1, 0, cols - 2);
    const double ta = series.times_s[static_cast<size_t>(c)];
    const double tb = series.times_s[static_cast<size_t>(c + 1)];
    const double x = centre(c) + (t - ta) / (tb - ta) * (centre(c + 1) - centre(c));
    return left + static_cast<int>(std::lround(x));
  };
  const int tick_y = top + plot_h;
  for (const Tick& tick : x_ticks) {
    const int x = x_of_time(tick.value);
    image.FillRect(x, tick_y, 1, kTickPx, kInk);
    const int w = TextWidth(tick.label, kFontScale);
    DrawText(&image, x - w / 2, tick_y + kTickPx + kGapPx, tick.label, kFontScale, kInk);
  }

  // Y ticks: height in metres.
  for (const Tick& tick : y_ticks) {
    const int y = row_of_height(tick.value);
    image.FillRect(left - kTickPx, y, kTickPx, 1, kInk);
    const int w = TextWidth(tick.label, kFontScale);
    DrawText(&image, left - kTickPx - kGapPx - w, y - glyph_h / 2, tick.label, kFontScale, kInk);
  }

  // Colour bar, 0 at the bottom, max_value at the top, with its ticks on the right.
  for (int py = 0; py < plot_h; ++py) {
    const double t = 1.0 - (py + 0.5) / plot_h;
    image.FillRect(bar_x, top + py, kBarWidthPx, 1, Viridis(t));
  }
  for (const Tick& tick : bar_ticks) {
    const int y = top + std::clamp(static_cast<int>(std::lround((1.0 - tick.value / max_value) *
                                                                plot_h)),
                                   0, plot_h - 1);
    image.FillRect(bar_x + kBarWidthPx, y, kTickPx, 1, kInk);
    DrawText(&image, bar_x + kBarWidthPx + kTickPx + kGapPx, y - glyph_h / 2, tick.label,
             kFontScale, kInk);
  }

  if (layout_out != nullptr) *layout_out = {left, top, plot_w, plot_h};
  return image;
}

absl::Status WriteProfilePlotPng(const ProfileSeries& series, const std::string& path,
                                 const ProfilePlotOptions& options) {
  absl::StatusOr<image::RgbImage> image = RenderProfilePlot(series, options);
  if (!image.ok()) return image.status();
  return image::WritePngFile(*image, path);
}

}  // namespace smoke::report
