// Byte I/O for the codec's raw payloads: a ByteWriter that appends to a reused buffer and a
// ByteReader that never reads past the end of its input.
//
//   std::string buffer;
//   ByteWriter w(&buffer);          // clears `buffer`, keeps its capacity
//   w.PutVarint(300);
//   ByteReader r(buffer);
//   uint64_t v;
//   if (!r.ReadVarint(&v)) return absl::DataLossError("...: truncated");
//
// Readers report failure with `false` rather than a Status: they run once per value on the hot
// decode path, and the caller knows which field it was reading and names it in its error.
// Varints are LEB128 (7 bits per byte, low groups first); a varint longer than 10 bytes, or a
// 10th byte above 1, is malformed. Zigzag maps signed to unsigned so that small magnitudes of
// either sign give small codes: 0, -1, 1, -2 ... -> 0, 1, 2, 3 ...
//
// Thread-safety: a writer or reader is used by one thread; the bytes it wraps must outlive it.
#ifndef SMOKE_CODEC_BYTE_IO_H_
#define SMOKE_CODEC_BYTE_IO_H_

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "absl/strings/string_view.h"
#include "absl/types/span.h"

namespace smoke::codec {

inline constexpr uint64_t ZigZagEncode(int64_t v) {
  return (static_cast<uint64_t>(v) << 1) ^ static_cast<uint64_t>(v >> 63);
}
inline constexpr int64_t ZigZagDecode(uint64_t u) {
  return static_cast<int64_t>(u >> 1) ^ -static_cast<int64_t>(u & 1);
}

// Bytes needed to hold `v` (0 for 0, up to 8).
inline constexpr int ByteWidth(uint64_t v) {
  int w = 0;
  while (v != 0) {
    ++w;
    v >>= 8;
  }
  return w;
}

class ByteWriter {
 public:
  // Clears `*buffer` (keeping its capacity) and appends to it; `buffer` must outlive the writer.
  explicit ByteWriter(std::string* buffer) : buffer_(buffer) { buffer_->clear(); }

  size_t size() const { return buffer_->size(); }

  void PutU8(uint8_t v) { buffer_->push_back(static_cast<char>(v)); }
  void PutVarint(uint64_t v) {
    while (v >= 0x80) {
      PutU8(static_cast<uint8_t>(v | 0x80));
      v >>= 7;
    }
    PutU8(static_cast<uint8_t>(v));
  }
  void PutBytes(absl::Span<const uint8_t> bytes) {
    buffer_->append(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  }
  // Appends `n` zero bytes and returns a pointer to them, valid until the next Put or Extend.
  uint8_t* Extend(size_t n) {
    const size_t at = buffer_->size();
    buffer_->resize(at + n);
    return reinterpret_cast<uint8_t*>(buffer_->data()) + at;
  }

 private:
  std::string* buffer_;
};

class ByteReader {
 public:
  explicit ByteReader(absl::Span<const uint8_t> bytes) : data_(bytes.data()), size_(bytes.size()) {}
  explicit ByteReader(absl::string_view bytes)
      : data_(reinterpret_cast<const uint8_t*>(bytes.data())), size_(bytes.size()) {}

  size_t remaining() const { return size_ - pos_; }
  size_t position() const { return pos_; }

  bool ReadU8(uint8_t* v) {
    if (pos_ >= size_) return false;
    *v = data_[pos_++];
    return true;
  }
  bool ReadVarint(uint64_t* v) {
    uint64_t result = 0;
    for (int i = 0; i < 10; ++i) {
      if (pos_ >= size_) return false;
      const uint8_t b = data_[pos_++];
      if (i == 9 && b > 1) return false;  // more than 64 bits
      result |= static_cast<uint64_t>(b & 0x7f) << (7 * i);
      if ((b & 0x80) == 0) {
        *v = result;
        return true;
      }
    }
    return false;
  }
  // Sets `*out` to the next `n` bytes (which stay owned by the input) and skips them.
  bool ReadSpan(size_t n, absl::Span<const uint8_t>* out) {
    if (n > remaining()) return false;
    *out = absl::Span<const uint8_t>(data_ + pos_, n);
    pos_ += n;
    return true;
  }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
};

// Byte planes: `n` values of `width` bytes each stored as `width` runs of n bytes, the low
// bytes of every value first. Splitting the bytes of a value apart lets zstd's entropy stage
// model each byte position on its own (high bytes are mostly zero and nearly vanish).
//
// Writes values[i] for i in [0, n) into `planes` (width * n bytes).
template <typename T>
void WritePlanes(const T* values, size_t n, int width, uint8_t* planes) {
  for (int p = 0; p < width; ++p) {
    uint8_t* plane = planes + static_cast<size_t>(p) * n;
    const int shift = 8 * p;
    for (size_t i = 0; i < n; ++i) plane[i] = static_cast<uint8_t>(static_cast<uint64_t>(values[i]) >> shift);
  }
}

// Reads value i of `n` from `planes` written by WritePlanes (width * n bytes, width <= 8).
inline uint64_t ReadPlaneValue(const uint8_t* planes, size_t n, int width, size_t i) {
  uint64_t v = 0;
  for (int p = 0; p < width; ++p) v |= static_cast<uint64_t>(planes[static_cast<size_t>(p) * n + i]) << (8 * p);
  return v;
}

// Pair bytes, for streams of small codes whose entropy is near or below a bit: zstd's Huffman
// stage spends at least a bit per byte, so two codes share one. `n` codes are stored as
// ceil(n / 2) bytes a + 15 b (a, b the codes of a pair, both below 15; the last pair of an odd
// count has b = 0), or kPairEscape for a pair with a code of 15 or more, whose two codes (each
// < 256) then follow, in order, in the escape run after all pair bytes.
inline constexpr uint32_t kPairBase = 15;
inline constexpr uint8_t kPairEscape = 255;

// Appends the pair bytes of codes[0, n) (each < 256) and then the escape run to `w`, and the end
// of each of the two runs to `ends` (zstd block boundaries, zstd_block.h).
template <typename T>
void WritePairs(const T* codes, size_t n, ByteWriter* w, std::vector<size_t>* ends) {
  size_t escapes = 0;
  for (size_t i = 0; i < n; i += 2) {
    const uint32_t a = static_cast<uint32_t>(codes[i]);
    const uint32_t b = i + 1 < n ? static_cast<uint32_t>(codes[i + 1]) : 0;
    if (a < kPairBase && b < kPairBase) {
      w->PutU8(static_cast<uint8_t>(a + kPairBase * b));
    } else {
      w->PutU8(kPairEscape);
      ++escapes;
    }
  }
  ends->push_back(w->size());
  for (size_t i = 0; i < n && escapes > 0; i += 2) {
    const uint32_t a = static_cast<uint32_t>(codes[i]);
    const uint32_t b = i + 1 < n ? static_cast<uint32_t>(codes[i + 1]) : 0;
    if (a < kPairBase && b < kPairBase) continue;
    w->PutU8(static_cast<uint8_t>(a));
    w->PutU8(static_cast<uint8_t>(b));
  }
  ends->push_back(w->size());
}

// Reads the `n` codes written by WritePairs into out[0, n). False when the bytes are truncated
// or a pair byte is neither below 225 nor kPairEscape.
inline bool ReadPairs(ByteReader* r, size_t n, uint8_t* out) {
  absl::Span<const uint8_t> pairs;
  if (!r->ReadSpan((n + 1) / 2, &pairs)) return false;
  size_t escapes = 0;
  for (uint8_t p : pairs) {
    if (p == kPairEscape) {
      ++escapes;
    } else if (p >= kPairBase * kPairBase) {
      return false;
    }
  }
  absl::Span<const uint8_t> escaped;
  if (!r->ReadSpan(2 * escapes, &escaped)) return false;
  size_t e = 0;
  for (size_t k = 0; k < pairs.size(); ++k) {
    uint8_t a;
    uint8_t b;
    if (pairs[k] == kPairEscape) {
      a = escaped[e++];
      b = escaped[e++];
    } else {
      a = static_cast<uint8_t>(pairs[k] % kPairBase);
      b = static_cast<uint8_t>(pairs[k] / kPairBase);
    }
    out[2 * k] = a;
    if (2 * k + 1 < n) out[2 * k + 1] = b;
  }
  return true;
}

}  // namespace smoke::codec

#endif  // SMOKE_CODEC_BYTE_IO_H_
