// zstd_block: one-shot zstd compression of a codec payload, and decompression that is bounded
// before it allocates.
//
//   ZstdCompressor compressor;                      // level 1
//   RETURN_IF_ERROR(compressor.Compress(raw, &payload));
//   ZstdDecompressor decompressor;
//   RETURN_IF_ERROR(decompressor.Decompress(payload, /*max_content_bytes=*/bound, &raw));
//
// A compressed block is exactly one zstd frame that states its content size in its header and
// carries a content checksum. Decompress checks, in this order and before allocating anything:
//   * the input is one complete zstd frame and nothing else   -> DataLoss otherwise;
//   * its header states the content size                       -> DataLoss when it does not;
//   * that size is <= max_content_bytes                         -> ResourceExhausted otherwise;
// then decodes into a buffer of exactly that size; a frame whose data is corrupt, whose checksum
// fails or whose content does not match the stated size gives DataLoss. So the memory a hostile
// input can make a decoder take is the caller's bound, which the codec derives from the
// parameters it has already checked (grid dimensions, particle counts).
//
// Output is deterministic: the same input and level give the same bytes on every run.
// Thread-safety: each object owns a zstd context and is used by one thread at a time; objects
// are movable, not copyable.
#ifndef SMOKE_CODEC_ZSTD_BLOCK_H_
#define SMOKE_CODEC_ZSTD_BLOCK_H_

#include <cstddef>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "absl/types/span.h"

namespace smoke::codec {

class ZstdCompressor {
 public:
  // `level`: zstd compression level, clamped to [1, ZSTD_maxCLevel()] (1 is fastest).
  explicit ZstdCompressor(int level = 1);
  ~ZstdCompressor();
  ZstdCompressor(ZstdCompressor&&) noexcept;
  ZstdCompressor& operator=(ZstdCompressor&&) noexcept;

  // Replaces `*out` with the zstd frame of `in`. Errors: ResourceExhausted when zstd cannot get
  // memory for its context; Internal for any other zstd failure (a bug).
  //
  // `stream_ends`: offsets (increasing, <= in.size()) where one stream of `in` ends and the
  // next begins. zstd ends a block there, so each stream gets entropy tables of its own (a plane
  // of high bytes and a plane of random low bytes compress better apart); the output is still
  // one frame, and matches may still reach back across streams.
  absl::Status Compress(absl::string_view in, std::string* out,
                        absl::Span<const size_t> stream_ends = {});

 private:
  struct Context;
  std::unique_ptr<Context> ctx_;
  int level_;
};

class ZstdDecompressor {
 public:
  ZstdDecompressor();
  ~ZstdDecompressor();
  ZstdDecompressor(ZstdDecompressor&&) noexcept;
  ZstdDecompressor& operator=(ZstdDecompressor&&) noexcept;

  // Replaces `*out` with the content of the zstd frame `in` (see the checks above). On error
  // `*out` is unspecified.
  absl::Status Decompress(absl::string_view in, size_t max_content_bytes, std::string* out);

 private:
  struct Context;
  std::unique_ptr<Context> ctx_;
};

}  // namespace smoke::codec

#endif  // SMOKE_CODEC_ZSTD_BLOCK_H_
