// Helpers for the renderer tests: scenes built in code (grids and particle batches as the
// decoders produce them, a two-space building as GetRoom describes it), image regions derived
// from projected room points, pixel statistics, and the skip rule: the tests run on whatever EGL
// offers (llvmpipe included) and skip only when EGL is switched off (SMOKE_GPU_DEVICE=none or
// SMOKE_GPU_TESTS=off).
#ifndef SMOKE_TESTS_RENDER_RENDER_TEST_UTIL_H_
#define SMOKE_TESTS_RENDER_RENDER_TEST_UTIL_H_

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <initializer_list>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "client/render/scene_renderer.h"
#include "client/render/view_transform.h"
#include "codec/grid_codec.h"
#include "codec/particle_codec.h"
#include "gtest/gtest.h"
#include "smoke/v1/service.pb.h"

namespace smoke::render::testing {

inline bool EglSwitchedOff() {
  const char* device = std::getenv("SMOKE_GPU_DEVICE");
  const char* tests = std::getenv("SMOKE_GPU_TESTS");
  return (device != nullptr && std::string(device) == "none") ||
         (tests != nullptr && std::string(tests) == "off");
}

// A full-resolution (lod 0) grid over a room of `n` cells of `h` metres whose density in cell
// (i, j, k) is density(centre of the cell in metres).
inline codec::DecodedGrid MakeGrid(std::array<int, 3> n, double h,
                                   const std::function<float(float, float, float)>& density) {
  codec::DecodedGrid grid;
  grid.geometry.nx = n[0];
  grid.geometry.ny = n[1];
  grid.geometry.nz = n[2];
  grid.geometry.cell_size_m = h;
  grid.geometry.size = n;
  grid.keyframe = true;
  grid.values.resize(static_cast<size_t>(n[0]) * n[1] * n[2]);
  size_t v = 0;
  for (int k = 0; k < n[2]; ++k) {
    for (int j = 0; j < n[1]; ++j) {
      for (int i = 0; i < n[0]; ++i) {
        grid.values[v++] = density(static_cast<float>((i + 0.5) * h),
                                   static_cast<float>((j + 0.5) * h),
                                   static_cast<float>((k + 0.5) * h));
      }
    }
  }
  return grid;
}

inline smoke::v1::Box MakeBox(float x0, float y0, float z0, float x1, float y1, float z1) {
  smoke::v1::Box box;
  box.mutable_min_m()->set_x(x0);
  box.mutable_min_m()->set_y(y0);
  box.mutable_min_m()->set_z(z0);
  box.mutable_max_m()->set_x(x1);
  box.mutable_max_m()->set_y(y1);
  box.mutable_max_m()->set_z(z1);
  return box;
}

// A building of two spaces as GetRoom describes it: 4 x 2 x 2 m on 16 x 8 x 8 cells of 0.25 m,
// "west" x in [0, 1.75] and "east" x in [2, 4] with the wall cells x in [1.75, 2] between them;
// a door in that wall (y [0, 1.5], z [0.75, 1.25]), a window to the outside in the x = 4 wall
// (the hull cells x [4, 4.25], y [0.5, 1.5], z [0.5, 1.5]) and a 0.5 m cube of a solid on the
// east floor (x [2.5, 3], z [0.25, 0.75]).
inline constexpr std::array<float, 3> kTwoSpaceRoom = {4.0f, 2.0f, 2.0f};
inline constexpr std::array<int, 3> kTwoSpaceCells = {16, 8, 8};
inline constexpr double kTwoSpaceCell = 0.25;

inline smoke::v1::RoomInfo TwoSpaceRoomInfo(bool door_open, bool window_open) {
  smoke::v1::RoomInfo info;
  info.set_room_id("two");
  info.mutable_size_m()->set_x(4.0);
  info.mutable_size_m()->set_y(2.0);
  info.mutable_size_m()->set_z(2.0);
  info.set_cell_size_m(kTwoSpaceCell);
  info.set_nx(16);
  info.set_ny(8);
  info.set_nz(8);
  smoke::v1::RoomGeometry* g = info.mutable_geometry();
  smoke::v1::RoomGeometry::Space* west = g->add_spaces();
  west->set_name("west");
  *west->mutable_box_m() = MakeBox(0.0f, 0.0f, 0.0f, 1.75f, 2.0f, 2.0f);
  smoke::v1::RoomGeometry::Space* east = g->add_spaces();
  east->set_name("east");
  *east->mutable_box_m() = MakeBox(2.0f, 0.0f, 0.0f, 4.0f, 2.0f, 2.0f);
  *g->add_solids() = MakeBox(2.5f, 0.0f, 0.25f, 3.0f, 0.5f, 0.75f);
  smoke::v1::RoomGeometry::Opening* door = g->add_openings();
  door->set_name("door");
  door->set_kind(smoke::v1::OPENING_KIND_DOOR);
  door->set_internal(true);
  *door->mutable_box_m() = MakeBox(1.75f, 0.0f, 0.75f, 2.0f, 1.5f, 1.25f);
  door->set_space_a("west");
  door->set_space_b("east");
  smoke::v1::RoomGeometry::Opening* window = g->add_openings();
  window->set_name("window");
  window->set_kind(smoke::v1::OPENING_KIND_WINDOW);
  *window->mutable_box_m() = MakeBox(4.0f, 0.5f, 0.5f, 4.25f, 1.5f, 1.5f);
  window->set_space_a("east");
  for (auto [name, open] : {std::pair{"door", door_open}, std::pair{"window", window_open}}) {
    smoke::v1::OpeningState* state = info.mutable_status()->add_openings();
    state->set_name(name);
    state->set_open(open);
  }
  return info;
}

struct TestParticle {
  std::array<float, 3> position_m;
  float heat;
};

inline codec::DecodedParticles MakeParticles(const std::array<float, 3>& room_size_m,
                                             const std::vector<TestParticle>& particles) {
  codec::DecodedParticles batch;
  batch.keyframe = true;
  batch.bounds.max_m = {room_size_m[0], room_size_m[1], room_size_m[2]};
  batch.alive = particles.size();
  for (const TestParticle& p : particles) {
    batch.x.push_back(p.position_m[0]);
    batch.y.push_back(p.position_m[1]);
    batch.z.push_back(p.position_m[2]);
    batch.heat.push_back(p.heat);
    batch.id.push_back(static_cast<uint32_t>(batch.id.size()));
  }
  return batch;
}

// A ball of `count` particles of one heat around `centre_m` (deterministic spiral).
inline std::vector<TestParticle> Cluster(const std::array<float, 3>& centre_m, float radius_m,
                                         int count, float heat) {
  std::vector<TestParticle> out;
  for (int i = 0; i < count; ++i) {
    const float t = (static_cast<float>(i) + 0.5f) / static_cast<float>(count);
    const float r = radius_m * std::cbrt(t);
    const float theta = 2.399963f * static_cast<float>(i);  // golden angle
    const float y = 1.0f - 2.0f * t;
    const float ring = std::sqrt(std::max(0.0f, 1.0f - y * y));
    out.push_back({{centre_m[0] + r * ring * std::cos(theta), centre_m[1] + r * y,
                    centre_m[2] + r * ring * std::sin(theta)},
                   heat});
  }
  return out;
}

struct Rgb {
  double r = 0.0;
  double g = 0.0;
  double b = 0.0;
  double luminance() const { return 0.2126 * r + 0.7152 * g + 0.0722 * b; }
  double warmth() const { return r - b; }  // > 0: orange-ish, about 0: grey
  double saturation() const { return std::max({r, g, b}) - std::min({r, g, b}); }
};

// A pixel rectangle [x0, x1) x [y0, y1).
struct Region {
  int x0 = 0;
  int y0 = 0;
  int x1 = 0;
  int y1 = 0;
  int pixels() const { return std::max(0, x1 - x0) * std::max(0, y1 - y0); }
};

// The bounding rectangle of the projections of `points`, shrunk by `margin` pixels on each side
// and clipped to the image; empty when a point is behind the camera.
inline Region RegionOf(const ViewTransform& view, std::initializer_list<Vec3> points,
                       int margin = 2) {
  float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
  for (const Vec3& p : points) {
    const std::optional<Pixel> px = view.Project(p);
    if (!px.has_value()) return {};
    x0 = std::min(x0, px->x);
    y0 = std::min(y0, px->y);
    x1 = std::max(x1, px->x);
    y1 = std::max(y1, px->y);
  }
  Region r;
  r.x0 = std::max(0, static_cast<int>(std::ceil(x0)) + margin);
  r.y0 = std::max(0, static_cast<int>(std::ceil(y0)) + margin);
  r.x1 = std::min(view.width(), static_cast<int>(std::floor(x1)) - margin);
  r.y1 = std::min(view.height(), static_cast<int>(std::floor(y1)) - margin);
  return r;
}

// A square of (2 half + 1)^2 pixels around where `point_m` projects.
inline Region RegionAround(const ViewTransform& view, const Vec3& point_m, int half) {
  const std::optional<Pixel> px = view.Project(point_m);
  if (!px.has_value()) return {};
  const int cx = static_cast<int>(px->x);
  const int cy = static_cast<int>(px->y);
  return {std::max(0, cx - half), std::max(0, cy - half), std::min(view.width(), cx + half + 1),
          std::min(view.height(), cy + half + 1)};
}

inline Rgb PixelAt(const Image& image, int x, int y) {
  const size_t i = (static_cast<size_t>(y) * static_cast<size_t>(image.width) +
                    static_cast<size_t>(x)) * 4;
  return {static_cast<double>(image.rgba[i]), static_cast<double>(image.rgba[i + 1]),
          static_cast<double>(image.rgba[i + 2])};
}

inline Rgb MeanOf(const Image& image, const Region& region) {
  Rgb sum;
  for (int y = region.y0; y < region.y1; ++y) {
    for (int x = region.x0; x < region.x1; ++x) {
      const Rgb p = PixelAt(image, x, y);
      sum.r += p.r;
      sum.g += p.g;
      sum.b += p.b;
    }
  }
  const double n = std::max(1, region.pixels());
  return {sum.r / n, sum.g / n, sum.b / n};
}

// Mean absolute difference per channel between two images of one size over `region`.
inline double MeanAbsDifference(const Image& a, const Image& b, const Region& region) {
  double sum = 0.0;
  for (int y = region.y0; y < region.y1; ++y) {
    for (int x = region.x0; x < region.x1; ++x) {
      const Rgb p = PixelAt(a, x, y);
      const Rgb q = PixelAt(b, x, y);
      sum += std::abs(p.r - q.r) + std::abs(p.g - q.g) + std::abs(p.b - q.b);
    }
  }
  return sum / (3.0 * std::max(1, region.pixels()));
}

inline Region WholeImage(const Image& image) { return {0, 0, image.width, image.height}; }

}  // namespace smoke::render::testing

#endif  // SMOKE_TESTS_RENDER_RENDER_TEST_UTIL_H_
