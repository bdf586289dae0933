#include "server/report/line_chart.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "absl/strings/str_format.h"
#include "image/png_encoder.h"
#include "server/report/pixel_font.h"

namespace smoke::report {
namespace {

constexpr image::Rgb kWhite{255, 255, 255};
constexpr image::Rgb kBlack{0, 0, 0};
constexpr image::Rgb kGridGrey{225, 225, 225};
constexpr int kMarginLeft = 90;
constexpr int kMarginRight = 200;  // legend
constexpr int kMarginTop = 40;
constexpr int kMarginBottom = 60;

// A "nice" tick step (1, 2 or 5 times a power of ten) giving about `ticks` intervals.
double NiceStep(double span, int ticks) {
  const double raw = span / ticks;
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    if (raw <= m * decade) return m * decade;
  }
  return 10.0 * decade;
}

// Plots a line of thickness 2 from (x0, y0) to (x1, y1); `dash` counts pixels along dashed
// lines across segments.
void DrawLine(image::RgbImage* img, int x0, int y0, int x1, int y1, image::Rgb c, bool dashed,
              int* dash) {
  const int dx = std::abs(x1 - x0), sx = x0 < x1 ? 1 : -1;
  const int dy = -std::abs(y1 - y0), sy = y0 < y1 ? 1 : -1;
  int err = dx + dy;
  for (;;) {
    if (!dashed || (*dash / 6) % 2 == 0) img->FillRect(x0, y0, 2, 2, c);
    ++*dash;
    if (x0 == x1 && y0 == y1) break;
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x0 += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y0 += sy;
    }
  }
}

std::string TickLabel(double v, double step) {
  if (step >= 1.0) return absl::StrFormat("%.0f", v);
  const int digits = std::clamp(static_cast<int>(std::ceil(-std::log10(step))), 1, 6);
  return absl::StrFormat("%.*f", digits, v);
}

}  // namespace

absl::StatusOr<image::RgbImage> RenderLineChart(const LineChart& chart) {
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo;
  double y_lo = x_lo, y_hi = -x_lo;
  for (const ChartSeries& s : chart.series) {
    for (const auto& [x, y] : s.points) {
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      if (chart.log_x && x <= 0.0) {
        return absl::InvalidArgumentError(
            absl::StrFormat("series \"%s\": x = %g on a log axis", s.name, x));
      }
      x_lo = std::min(x_lo, x);
      x_hi = std::max(x_hi, x);
      y_lo = std::min(y_lo, y);
      y_hi = std::max(y_hi, y);
    }
  }
  if (!std::isfinite(x_lo)) return absl::InvalidArgumentError("the chart has no finite point");
  if (y_lo >= 0.0) y_lo = 0.0;
  x_lo = chart.x_min.value_or(x_lo);
  x_hi = chart.x_max.value_or(x_hi);
  y_lo = chart.y_min.value_or(y_lo);
  y_hi = chart.y_max.value_or(y_hi * 1.05);
  if (chart.log_x) {
    x_lo = std::pow(10.0, std::floor(std::log10(x_lo)));
    x_hi = std::pow(10.0, std::ceil(std::log10(x_hi)));
  }
  if (!(x_hi > x_lo)) x_hi = x_lo + 1.0;
  if (!(y_hi > y_lo)) y_hi = y_lo + 1.0;

  image::RgbImage img(chart.width, chart.height, kWhite);
  const int px0 = kMarginLeft, py0 = kMarginTop;
  const int pw = chart.width - kMarginLeft - kMarginRight;
  const int ph = chart.height - kMarginTop - kMarginBottom;
  auto to_x = [&](double x) {
    const double t = chart.log_x ? (std::log10(x) - std::log10(x_lo)) /
                                       (std::log10(x_hi) - std::log10(x_lo))
                                 : (x - x_lo) / (x_hi - x_lo);
    return px0 + static_cast<int>(std::lround(std::clamp(t, -0.02, 1.02) * pw));
  };
  auto to_y = [&](double y) {
    const double t = (y - y_lo) / (y_hi - y_lo);
    return py0 + ph - static_cast<int>(std::lround(std::clamp(t, -0.02, 1.02) * ph));
  };

  // Grid, ticks and labels.
  const double y_step = NiceStep(y_hi - y_lo, 5);
  for (double v = std::ceil(y_lo / y_step) * y_step; v <= y_hi + 1e-9 * y_step; v += y_step) {
    const int y = to_y(v);
    img.FillRect(px0, y, pw, 1, kGridGrey);
    const std::string label = TickLabel(v, y_step);
    DrawText(&img, px0 - 8 - TextWidth(label, 2), y - 5, label, 2, kBlack);
  }
  if (chart.log_x) {
    for (double v = x_lo; v <= x_hi * 1.0001; v *= 10.0) {
      const int x = to_x(v);
      img.FillRect(x, py0, 1, ph, kGridGrey);
      const std::string label = absl::StrFormat("%g", v);
      DrawText(&img, x - TextWidth(label, 2) / 2, py0 + ph + 10, label, 2, kBlack);
    }
  } else {
    const double x_step = NiceStep(x_hi - x_lo, 6);
    for (double v = std::ceil(x_lo / x_step) * x_step; v <= x_hi + 1e-9 * x_step; v += x_step) {
      const int x = to_x(v);
      img.FillRect(x, py0, 1, ph, kGridGrey);
      const std::string label = TickLabel(v, x_step);
      DrawText(&img, x - TextWidth(label, 2) / 2, py0 + ph + 10, label, 2, kBlack);
    }
  }
  img.FillRect(px0, py0 + ph, pw + 1, 2, kBlack);
  img.FillRect(px0 - 1, py0, 2, ph + 1, kBlack);
  DrawText(&img, px0, 12, chart.title, 3, kBlack);
  DrawText(&img, px0 + pw / 2 - TextWidth(chart.x_label, 2) / 2, py0 + ph + 32, chart.x_label, 2,
           kBlack);
  DrawText(&img, 8, py0 - 18, chart.y_label, 2, kBlack);

  // Series and legend.
  int legend_y = py0 + 10;
  for (const ChartSeries& s : chart.series) {
    int dash = 0;
    bool have_last = false;
    int lx = 0, ly = 0;
    for (const auto& [x, y] : s.points) {
      if (!std::isfinite(x) || !std::isfinite(y)) {
        have_last = false;
        continue;
      }
      const int X = to_x(x), Y = to_y(y);
      if (have_last && !s.points_only) DrawLine(&img, lx, ly, X, Y, s.color, s.dashed, &dash);
      if (s.markers || s.points_only) img.FillRect(X - 3, Y - 3, 7, 7, s.color);
      lx = X;
      ly = Y;
      have_last = true;
    }
    const int lx0 = px0 + pw + 16;
    int legend_dash = 0;
    if (!s.points_only) {
      DrawLine(&img, lx0, legend_y + 4, lx0 + 30, legend_y + 4, s.color, s.dashed, &legend_dash);
    }
    if (s.markers || s.points_only) img.FillRect(lx0 + 12, legend_y + 1, 7, 7, s.color);
    DrawText(&img, lx0 + 38, legend_y, s.name, 2, kBlack);
    legend_y += 22;
  }
  return img;
}

absl::Status WriteLineChartPng(const LineChart& chart, const std::string& path) {
  absl::StatusOr<image::RgbImage> img = RenderLineChart(chart);
  if (!img.ok()) return img.status();
  return image::WritePngFile(*img, path);
}

}  // namespace smoke::report
