// RgbImage: an 8-bit RGB raster (row-major, top row first, 3 bytes per pixel) with the few
// drawing primitives the plots of server/report and bench/ need. Drawing clips to the image, so
// callers need no bounds checks. A plain value type; not thread-safe.
#ifndef SMOKE_IMAGE_RGB_IMAGE_H_
#define SMOKE_IMAGE_RGB_IMAGE_H_

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace smoke::image {

struct Rgb {
  uint8_t r = 0;
  uint8_t g = 0;
  uint8_t b = 0;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};

class RgbImage {
 public:
  // A width x height image filled with `background`; both extents must be > 0.
  RgbImage(int width, int height, Rgb background)
      : width_(width), height_(height), pixels_(static_cast<size_t>(width) * height * 3) {
    FillRect(0, 0, width, height, background);
  }

  int width() const { return width_; }
  int height() const { return height_; }
  // width * height * 3 bytes: R, G, B of each pixel, rows top to bottom.
  const std::vector<uint8_t>& pixels() const { return pixels_; }

  Rgb At(int x, int y) const {
    const size_t p = Offset(x, y);
    return {pixels_[p], pixels_[p + 1], pixels_[p + 2]};
  }
  void Set(int x, int y, Rgb c) {
    if (x < 0 || y < 0 || x >= width_ || y >= height_) return;
    const size_t p = Offset(x, y);
    pixels_[p] = c.r;
    pixels_[p + 1] = c.g;
    pixels_[p + 2] = c.b;
  }
  // The pixels [x, x + w) x [y, y + h).
  void FillRect(int x, int y, int w, int h, Rgb c) {
    const int x0 = std::max(x, 0), x1 = std::min(x + w, width_);
    const int y0 = std::max(y, 0), y1 = std::min(y + h, height_);
    for (int yy = y0; yy < y1; ++yy) {
      for (int xx = x0; xx < x1; ++xx) Set(xx, yy, c);
    }
  }

 private:
  size_t Offset(int x, int y) const {
    return (static_cast<size_t>(y) * static_cast<size_t>(width_) + static_cast<size_t>(x)) * 3;
  }

  int width_;
  int height_;
  std::vector<uint8_t> pixels_;
};

}  // namespace smoke::image

#endif  // SMOKE_IMAGE_RGB_IMAGE_H_
