#include "client/scenario_preview.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <filesystem>
#include <iterator>
#include <system_error>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "image/png_encoder.h"
#include "server/sim/cell_map.h"

namespace smoke::client {
namespace {

using image::Rgb;
using image::RgbImage;
using sim::CellCoord;
using sim::CellMap;
using sim::CellType;

constexpr double kPlanHeightM = 1.5;
constexpr int kTargetLongSidePx = 800;
constexpr int kMinCellPx = 2;

// A slice of the map, in cells: the interior plus one wall layer each side. Image column u and
// row v (cells, from the top left) map to a cell; a point's two in-plane coordinates (metres:
// x and z on the plan, x and y on the section) map to a pixel.
struct Slice {
  bool plan = true;
  int layer = 0;   // interior j (plan) or k (section) of the slice
  int across = 0;  // cells
  int down = 0;
  int ny = 0;
  double cell_m = 0.0;

  CellCoord CellAt(int u, int v) const {
    if (plan) return {u - 1, layer, v - 1};
    return {u - 1, ny - v, layer};
  }
  // Pixel of a point, `second_m` being z on the plan and y on the section.
  std::pair<double, double> PixelOf(double x_m, double second_m, int cell_px) const {
    const double px = (x_m / cell_m + 1.0) * cell_px;
    const double rows = plan ? second_m / cell_m + 1.0 : ny + 1.0 - second_m / cell_m;
    return {px, rows * cell_px};
  }
};

bool InBox(CellCoord c, CellCoord first, CellCoord last) {
  return c.i >= first.i && c.i <= last.i && c.j >= first.j && c.j <= last.j && c.k >= first.k &&
         c.k <= last.k;
}

// An opening's colour when `c` is one of its cells (internal openings: their inner-wall cells
// only), else nullptr.
const Rgb* OpeningColour(const CellMap& map, CellCoord c) {
  for (const CellMap::OpeningGeometry& opening : map.openings()) {
    if (!InBox(c, opening.first_cell, opening.last_cell)) continue;
    if (opening.internal && map.SpaceOf(map.Index(c)) >= 0) continue;
    if (!opening.open) return &kPreviewClosedOpening;
    return opening.internal ? &kPreviewInternalOpen : &kPreviewOutsideOpen;
  }
  return nullptr;
}

Rgb CellColour(const CellMap& map, CellCoord c) {
  if (const Rgb* opening = OpeningColour(map, c)) return *opening;
  const int64_t index = map.Index(c);
  switch (map.Type(index)) {
    case CellType::kSolid:
      return kPreviewSolid;
    case CellType::kOpen:
      return kPreviewOutsideOpen;
    case CellType::kFree:
      break;
  }
  const int space = map.SpaceOf(index);
  if (space < 0) return kPreviewInternalOpen;  // an open internal opening's cell
  return kPreviewSpacePalette[static_cast<size_t>(space) % std::size(kPreviewSpacePalette)];
}

void FillBox(RgbImage& image, double x0, double y0, double x1, double y1, Rgb colour) {
  const int left = static_cast<int>(std::floor(x0));
  const int top = static_cast<int>(std::floor(y0));
  const int w = std::max(2, static_cast<int>(std::ceil(x1)) - left);
  const int h = std::max(2, static_cast<int>(std::ceil(y1)) - top);
  image.FillRect(left, top, w, h, colour);
}

void FillDot(RgbImage& image, double cx, double cy, int radius, Rgb colour) {
  const int x = static_cast<int>(std::lround(cx));
  const int y = static_cast<int>(std::lround(cy));
  for (int dy = -radius; dy <= radius; ++dy) {
    for (int dx = -radius; dx <= radius; ++dx) {
      if (dx * dx + dy * dy <= radius * radius) image.Set(x + dx, y + dy, colour);
    }
  }
}

void DrawCells(const CellMap& map, const Slice& slice, int cell_px, RgbImage& image) {
  for (int v = 0; v < slice.down; ++v) {
    for (int u = 0; u < slice.across; ++u) {
      image.FillRect(u * cell_px, v * cell_px, cell_px, cell_px,
                     CellColour(map, slice.CellAt(u, v)));
    }
  }
}

// Fires: the burner square on the plan; on the section a bar of the burner's width rising from
// the fuel surface. Probes: dots.
void DrawMarks(const smoke::v1::Scenario& scenario, const Slice& slice, int cell_px,
               RgbImage& image) {
  for (const smoke::v1::Fire& fire : scenario.fires()) {
    const smoke::v1::Vec3& p = fire.position_m();
    const double half_m = 0.5 * std::sqrt(std::max(0.0, fire.area_m2()));
    if (slice.plan) {
      const auto [x0, y0] = slice.PixelOf(p.x() - half_m, p.z() - half_m, cell_px);
      const auto [x1, y1] = slice.PixelOf(p.x() + half_m, p.z() + half_m, cell_px);
      FillBox(image, x0, y0, x1, y1, kPreviewFire);
    } else {
      const auto [x0, y1] = slice.PixelOf(p.x() - half_m, p.y(), cell_px);
      const auto [x1, unused] = slice.PixelOf(p.x() + half_m, p.y(), cell_px);
      FillBox(image, x0, y1 - std::max(4, cell_px), x1, y1, kPreviewFire);
    }
  }
  const int radius = std::max(2, cell_px / 3);
  for (const smoke::v1::Probe& probe : scenario.probes()) {
    const smoke::v1::Vec3& p = probe.position_m();
    const auto [x, y] = slice.PixelOf(p.x(), slice.plan ? p.z() : p.y(), cell_px);
    FillDot(image, x, y, radius, kPreviewProbe);
  }
}

PreviewImage RenderSlice(const smoke::v1::Scenario& scenario, const CellMap& map,
                         const Slice& slice, std::string description) {
  const int cell_px = PreviewPixelsPerCell(slice.across, slice.down);
  PreviewImage preview{RgbImage(slice.across * cell_px, slice.down * cell_px, kPreviewSolid),
                       cell_px, std::move(description)};
  DrawCells(map, slice, cell_px, preview.image);
  DrawMarks(scenario, slice, cell_px, preview.image);
  return preview;
}

Slice BaseSlice(const CellMap& map, bool plan) {
  Slice slice;
  slice.plan = plan;
  slice.across = map.nx() + 2;
  slice.down = (plan ? map.nz() : map.ny()) + 2;
  slice.ny = map.ny();
  slice.cell_m = map.cell_size_m();
  return slice;
}

absl::Status WriteImage(const PreviewImage& preview, const std::string& path,
                        std::vector<PreviewFile>& files) {
  if (absl::Status written = image::WritePngFile(preview.image, path); !written.ok()) {
    if (absl::StartsWith(written.message(), path)) return written;  // the file's errno text
    return absl::Status(written.code(), absl::StrCat(path, ": ", written.message()));
  }
  files.push_back({path, preview.image.width(), preview.image.height(), preview.description});
  return absl::OkStatus();
}

absl::Status MakeDirectory(const std::string& dir) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) {
    return absl::ErrnoToStatus(error.value(),
                               absl::StrCat(dir, ": cannot create the preview directory"));
  }
  if (!std::filesystem::is_directory(dir, error)) {
    return absl::ErrnoToStatus(ENOTDIR,
                               absl::StrCat(dir, ": cannot create the preview directory"));
  }
  return absl::OkStatus();
}

}  // namespace

int PreviewPixelsPerCell(int cells_across, int cells_down) {
  const int longer = std::max({cells_across, cells_down, 1});
  return std::max(kMinCellPx, (kTargetLongSidePx + longer / 2) / longer);
}

absl::StatusOr<PreviewImage> RenderPlan(const smoke::v1::Scenario& scenario) {
  absl::StatusOr<CellMap> map = CellMap::Build(scenario.room());
  if (!map.ok()) return map.status();
  const double y_m = std::min(kPlanHeightM, 0.5 * scenario.room().size_m().y());
  Slice slice = BaseSlice(*map, /*plan=*/true);
  slice.layer = map->AxisCell(static_cast<float>(y_m), map->ny());
  return RenderSlice(scenario, *map, slice,
                     absl::StrFormat("plan at y = %.2f m, x right, z down", y_m));
}

absl::StatusOr<PreviewImage> RenderSection(const smoke::v1::Scenario& scenario) {
  absl::StatusOr<CellMap> map = CellMap::Build(scenario.room());
  if (!map.ok()) return map.status();
  const double z_m = 0.5 * scenario.room().size_m().z();
  Slice slice = BaseSlice(*map, /*plan=*/false);
  slice.layer = map->AxisCell(static_cast<float>(z_m), map->nz());
  return RenderSlice(scenario, *map, slice,
                     absl::StrFormat("section at z = %.2f m, x right, y up", z_m));
}

absl::StatusOr<std::vector<PreviewFile>> WriteScenarioPreview(
    const std::string& scenario_path, const smoke::v1::Scenario& scenario,
    const std::string& dir) {
  absl::StatusOr<PreviewImage> plan = RenderPlan(scenario);
  if (!plan.ok()) return plan.status();
  absl::StatusOr<PreviewImage> section = RenderSection(scenario);
  if (!section.ok()) return section.status();
  if (absl::Status made = MakeDirectory(dir); !made.ok()) return made;
  const std::string stem = std::filesystem::path(scenario_path).stem().string();
  const std::filesystem::path base(dir);
  std::vector<PreviewFile> files;
  if (absl::Status s = WriteImage(*plan, (base / (stem + "-plan.png")).string(), files); !s.ok()) {
    return s;
  }
  if (absl::Status s = WriteImage(*section, (base / (stem + "-section.png")).string(), files);
      !s.ok()) {
    return s;
  }
  return files;
}

std::string PreviewLine(const PreviewFile& file) {
  return absl::StrFormat("preview: %s (%d x %d px, %s)", file.path, file.width, file.height,
                         file.description);
}

}  // namespace smoke::client
