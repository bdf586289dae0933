#include "codec/zstd_block.h"

#include <zstd.h>

#include <algorithm>
#include <utility>

#include "absl/strings/str_cat.h"

namespace smoke::codec {

struct ZstdCompressor::Context {
  struct Free {
    void operator()(ZSTD_CCtx* c) const { ZSTD_freeCCtx(c); }
  };
  std::unique_ptr<ZSTD_CCtx, Free> cctx;
};

struct ZstdDecompressor::Context {
  struct Free {
    void operator()(ZSTD_DCtx* d) const { ZSTD_freeDCtx(d); }
  };
  std::unique_ptr<ZSTD_DCtx, Free> dctx;
};

ZstdCompressor::ZstdCompressor(int level)
    : ctx_(std::make_unique<Context>()),
      level_(std::clamp(level, 1, ZSTD_maxCLevel())) {}
ZstdCompressor::~ZstdCompressor() = default;
ZstdCompressor::ZstdCompressor(ZstdCompressor&&) noexcept = default;
ZstdCompressor& ZstdCompressor::operator=(ZstdCompressor&&) noexcept = default;

absl::Status ZstdCompressor::Compress(absl::string_view in, std::string* out,
                                      absl::Span<const size_t> stream_ends) {
  if (ctx_->cctx == nullptr) {
    ctx_->cctx.reset(ZSTD_createCCtx());
    if (ctx_->cctx == nullptr) return absl::ResourceExhaustedError("zstd: cannot create a context");
  }
  ZSTD_CCtx* cctx = ctx_->cctx.get();
  ZSTD_CCtx_reset(cctx, ZSTD_reset_session_and_parameters);
  size_t rc = ZSTD_CCtx_setParameter(cctx, ZSTD_c_compressionLevel, level_);
  if (!ZSTD_isError(rc)) rc = ZSTD_CCtx_setParameter(cctx, ZSTD_c_checksumFlag, 1);
  if (!ZSTD_isError(rc)) rc = ZSTD_CCtx_setParameter(cctx, ZSTD_c_contentSizeFlag, 1);
  if (!ZSTD_isError(rc)) rc = ZSTD_CCtx_setPledgedSrcSize(cctx, in.size());
  if (ZSTD_isError(rc)) return absl::InternalError(absl::StrCat("zstd: ", ZSTD_getErrorName(rc)));
  out->resize(ZSTD_compressBound(in.size()) + 64 * (stream_ends.size() + 1));
  ZSTD_outBuffer dst{out->data(), out->size(), 0};
  ZSTD_inBuffer src{in.data(), 0, 0};
  // Feed stream by stream: flush at each stream's end (ending the block), end the frame last.
  for (size_t i = 0; i <= stream_ends.size(); ++i) {
    const bool last = i == stream_ends.size();
    const size_t end = last ? in.size() : std::clamp(stream_ends[i], src.size, in.size());
    src.size = end;
    const ZSTD_EndDirective mode = last ? ZSTD_e_end : ZSTD_e_flush;
    size_t remaining = 0;
    do {
      remaining = ZSTD_compressStream2(cctx, &dst, &src, mode);
      if (ZSTD_isError(remaining)) {
        return absl::InternalError(absl::StrCat("zstd: ", ZSTD_getErrorName(remaining)));
      }
      if (remaining != 0 && dst.pos == dst.size) return absl::InternalError("zstd: output bound too small");
    } while (remaining != 0 || src.pos < src.size);
  }
  out->resize(dst.pos);
  return absl::OkStatus();
}

ZstdDecompressor::ZstdDecompressor() : ctx_(std::make_unique<Context>()) {}
ZstdDecompressor::~ZstdDecompressor() = default;
ZstdDecompressor::ZstdDecompressor(ZstdDecompressor&&) noexcept = default;
ZstdDecompressor& ZstdDecompressor::operator=(ZstdDecompressor&&) noexcept = default;

absl::Status ZstdDecompressor::Decompress(absl::string_view in, size_t max_content_bytes,
                                          std::string* out) {
  if (in.empty()) return absl::DataLossError("zstd: empty payload");
  const size_t frame_size = ZSTD_findFrameCompressedSize(in.data(), in.size());
  if (ZSTD_isError(frame_size)) {
    return absl::DataLossError(
        absl::StrCat("zstd: not a complete zstd frame (", ZSTD_getErrorName(frame_size), ")"));
  }
  if (frame_size != in.size()) {
    return absl::DataLossError(absl::StrCat("zstd: ", in.size() - frame_size,
                                            " bytes after the zstd frame"));
  }
  const unsigned long long content = ZSTD_getFrameContentSize(in.data(), in.size());
  if (content == ZSTD_CONTENTSIZE_ERROR) return absl::DataLossError("zstd: bad frame header");
  if (content == ZSTD_CONTENTSIZE_UNKNOWN) {
    return absl::DataLossError("zstd: the frame does not state its content size");
  }
  if (content > max_content_bytes) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "zstd: content size ", content, " exceeds the limit of ", max_content_bytes, " bytes"));
  }
  if (ctx_->dctx == nullptr) {
    ctx_->dctx.reset(ZSTD_createDCtx());
    if (ctx_->dctx == nullptr) return absl::ResourceExhaustedError("zstd: cannot create a context");
  }
  out->resize(static_cast<size_t>(content));
  const size_t n = ZSTD_decompressDCtx(ctx_->dctx.get(), out->data(), out->size(), in.data(), in.size());
  if (ZSTD_isError(n)) {
    return absl::DataLossError(absl::StrCat("zstd: ", ZSTD_getErrorName(n)));
  }
  if (n != content) {
    return absl::DataLossError(
        absl::StrCat("zstd: decoded ", n, " bytes, the header states ", content));
  }
  return absl::OkStatus();
}

}  // namespace smoke::codec
