// PNG encoding of an RgbImage with libspng (8-bit truecolour, no interlacing). libspng stays
// behind this header: callers never include spng.h.
//
//   absl::Status status = WritePngFile(image, "out/profile.png");
//
// Errors: Internal with libspng's spng_strerror text when encoding fails; for the file, the
// errno-derived code (absl::ErrnoToStatus) with the path and the errno text. A file that failed
// to write completely is removed. Thread-safe: no shared state.
#ifndef SMOKE_SERVER_REPORT_PNG_ENCODER_H_
#define SMOKE_SERVER_REPORT_PNG_ENCODER_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/report/rgb_image.h"

namespace smoke::report {

// The PNG file's bytes.
absl::StatusOr<std::vector<uint8_t>> EncodePng(const RgbImage& image);

// Encodes `image` and writes it to `path` (created or truncated).
absl::Status WritePngFile(const RgbImage& image, const std::string& path);

}  // namespace smoke::report

#endif  // SMOKE_SERVER_REPORT_PNG_ENCODER_H_
