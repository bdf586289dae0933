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

}  // namespace smoke::codec

#endif  // SMOKE_CODEC_BYTE_IO_H_
