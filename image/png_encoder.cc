#include "image/png_encoder.h"

#include <spng.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "absl/strings/str_cat.h"

namespace smoke::image {
namespace {

struct SpngCtxDeleter {
  void operator()(spng_ctx* ctx) const { spng_ctx_free(ctx); }
};
struct FreeDeleter {
  void operator()(void* p) const { std::free(p); }
};
struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

absl::Status SpngError(const char* call, int error) {
  return absl::InternalError(absl::StrCat("PNG encoding: ", call, ": ", spng_strerror(error)));
}

absl::Status WriteFile(const std::vector<uint8_t>& png, const std::string& path) {
  errno = 0;
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "wb"));
  if (file == nullptr) return absl::ErrnoToStatus(errno, absl::StrCat(path, ": cannot create"));
  const auto fail = [&path](int error) {
    std::remove(path.c_str());
    return absl::ErrnoToStatus(error != 0 ? error : EIO, absl::StrCat(path, ": write failed"));
  };
  errno = 0;
  if (std::fwrite(png.data(), 1, png.size(), file.get()) != png.size()) return fail(errno);
  errno = 0;
  if (std::fflush(file.get()) != 0) return fail(errno);
  errno = 0;
  if (std::fclose(file.release()) != 0) return fail(errno);
  return absl::OkStatus();
}

PixelView ViewOf(const RgbImage& image) {
  return {image.width(), image.height(), PixelFormat::kRgb, image.pixels()};
}

}  // namespace

absl::StatusOr<std::vector<uint8_t>> EncodePng(const PixelView& view) {
  const int channels = view.format == PixelFormat::kRgba ? 4 : 3;
  if (view.width <= 0 || view.height <= 0) {
    return absl::InvalidArgumentError(absl::StrCat("PNG encoding: image size ", view.width, "x",
                                                   view.height, " is not positive"));
  }
  const uint64_t expected = uint64_t{static_cast<uint32_t>(view.width)} *
                            static_cast<uint32_t>(view.height) * static_cast<uint32_t>(channels);
  if (expected != view.bytes.size()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "PNG encoding: ", view.width, "x", view.height, "x", channels, " image needs ", expected,
        " bytes, got ", view.bytes.size()));
  }
  std::unique_ptr<spng_ctx, SpngCtxDeleter> ctx(spng_ctx_new(SPNG_CTX_ENCODER));
  if (ctx == nullptr) return absl::ResourceExhaustedError("PNG encoding: spng_ctx_new failed");
  if (int e = spng_set_option(ctx.get(), SPNG_ENCODE_TO_BUFFER, 1); e != 0) {
    return SpngError("spng_set_option(SPNG_ENCODE_TO_BUFFER)", e);
  }
  spng_ihdr ihdr = {};
  ihdr.width = static_cast<uint32_t>(view.width);
  ihdr.height = static_cast<uint32_t>(view.height);
  ihdr.bit_depth = 8;
  ihdr.color_type = view.format == PixelFormat::kRgba ? SPNG_COLOR_TYPE_TRUECOLOR_ALPHA
                                                      : SPNG_COLOR_TYPE_TRUECOLOR;
  if (int e = spng_set_ihdr(ctx.get(), &ihdr); e != 0) return SpngError("spng_set_ihdr", e);
  // libspng takes a non-const pointer but only reads the image when encoding.
  void* pixels = const_cast<uint8_t*>(view.bytes.data());
  if (int e = spng_encode_image(ctx.get(), pixels, view.bytes.size(), SPNG_FMT_PNG,
                                SPNG_ENCODE_FINALIZE);
      e != 0) {
    return SpngError("spng_encode_image", e);
  }
  size_t size = 0;
  int error = 0;
  std::unique_ptr<void, FreeDeleter> png(spng_get_png_buffer(ctx.get(), &size, &error));
  if (png == nullptr) return SpngError("spng_get_png_buffer", error);
  const auto* bytes = static_cast<const uint8_t*>(png.get());
  return std::vector<uint8_t>(bytes, bytes + size);
}

absl::StatusOr<std::vector<uint8_t>> EncodePng(const RgbImage& image) {
  return EncodePng(ViewOf(image));
}

absl::Status WritePngFile(const PixelView& view, const std::string& path) {
  absl::StatusOr<std::vector<uint8_t>> png = EncodePng(view);
  if (!png.ok()) return png.status();
  return WriteFile(*png, path);
}

absl::Status WritePngFile(const RgbImage& image, const std::string& path) {
  return WritePngFile(ViewOf(image), path);
}

}  // namespace smoke::image
