// PNG encoding with libspng (8-bit RGB or RGBA, no interlacing), shared by the server's reports
// (server/report plots, benchmark figures) and the client's renderer (client/render). libspng
// stays behind this header: callers never include spng.h.
//
//   absl::Status status = WritePngFile(image, "out/profile.png");          // RgbImage
//   PixelView view{width, height, PixelFormat::kRgba, rgba};               // any raster
//   absl::Status status = WritePngFile(view, "frame.png");
//
// Errors: InvalidArgument when a view's width or height is not positive or
// its byte count is not width * height * channels; Internal with libspng's spng_strerror text
// when encoding fails; for the file, the errno-derived code (absl::ErrnoToStatus) with the path
// and the errno text. A file that failed to write completely is removed. Ownership: views borrow
// the pixels for the call. Thread-safe: no shared state.
#ifndef SMOKE_IMAGE_PNG_ENCODER_H_
#define SMOKE_IMAGE_PNG_ENCODER_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "image/rgb_image.h"

namespace smoke::image {

enum class PixelFormat { kRgb, kRgba };  // 3 or 4 bytes per pixel, 8 bits each

// A borrowed raster: rows top to bottom, pixels left to right, no padding between rows.
struct PixelView {
  int width = 0;
  int height = 0;
  PixelFormat format = PixelFormat::kRgb;
  absl::Span<const uint8_t> bytes;
};

// The PNG file's bytes.
absl::StatusOr<std::vector<uint8_t>> EncodePng(const PixelView& view);
absl::StatusOr<std::vector<uint8_t>> EncodePng(const RgbImage& image);

// Encodes the pixels and writes them to `path` (created or truncated).
absl::Status WritePngFile(const PixelView& view, const std::string& path);
absl::Status WritePngFile(const RgbImage& image, const std::string& path);

}  // namespace smoke::image

#endif  // SMOKE_IMAGE_PNG_ENCODER_H_
