#include "codec/zstd_block.h"

#include <zstd.h>

#include <string>

#include "gtest/gtest.h"
#include "tests/support/status_matchers.h"

namespace smoke::codec {
namespace {

using ::smoke::testing::IsOk;
using ::smoke::testing::StatusIs;

std::string Sample() {
  std::string s;
  for (int i = 0; i < 5000; ++i) s.push_back(static_cast<char>((i * 7) % 23));
  return s;
}

std::string Compressed() {
  ZstdCompressor c;
  std::string z;
  EXPECT_THAT(c.Compress(Sample(), &z), IsOk());
  return z;
}

TEST(ZstdBlockTest, RoundTripsAndIsDeterministic) {
  ZstdCompressor c;
  std::string a, b, back;
  ASSERT_THAT(c.Compress(Sample(), &a), IsOk());
  ASSERT_THAT(c.Compress(Sample(), &b), IsOk());
  EXPECT_EQ(a, b);
  EXPECT_LT(a.size(), Sample().size());
  ZstdDecompressor d;
  ASSERT_THAT(d.Decompress(a, Sample().size(), &back), IsOk());
  EXPECT_EQ(back, Sample());
  ASSERT_THAT(c.Compress("", &a), IsOk());
  ASSERT_THAT(d.Decompress(a, 0, &back), IsOk());
  EXPECT_TRUE(back.empty());
}

TEST(ZstdBlockTest, RejectsContentAboveTheLimit) {
  ZstdDecompressor d;
  std::string back;
  EXPECT_THAT(d.Decompress(Compressed(), Sample().size() - 1, &back),
              StatusIs(absl::StatusCode::kResourceExhausted, "exceeds the limit of 4999"));
}

TEST(ZstdBlockTest, RejectsFramesWithoutContentSize) {
  // A streamed frame whose size was never pledged does not state it.
  ZSTD_CCtx* cctx = ZSTD_createCCtx();
  ASSERT_NE(cctx, nullptr);
  ZSTD_CCtx_setParameter(cctx, ZSTD_c_contentSizeFlag, 0);
  std::string z(ZSTD_compressBound(Sample().size()), '\0');
  const size_t n = ZSTD_compress2(cctx, z.data(), z.size(), Sample().data(), Sample().size());
  ZSTD_freeCCtx(cctx);
  ASSERT_FALSE(ZSTD_isError(n));
  z.resize(n);
  ZstdDecompressor d;
  std::string back;
  EXPECT_THAT(d.Decompress(z, 1 << 20, &back),
              StatusIs(absl::StatusCode::kDataLoss, "does not state its content size"));
}

TEST(ZstdBlockTest, RejectsEmptyGarbageTruncatedAndTrailingInput) {
  ZstdDecompressor d;
  std::string back;
  EXPECT_THAT(d.Decompress("", 100, &back), StatusIs(absl::StatusCode::kDataLoss, "empty"));
  EXPECT_THAT(d.Decompress("not zstd at all", 100, &back),
              StatusIs(absl::StatusCode::kDataLoss, "not a complete zstd frame"));
  const std::string z = Compressed();
  EXPECT_THAT(d.Decompress(z.substr(0, z.size() - 1), 1 << 20, &back),
              StatusIs(absl::StatusCode::kDataLoss, "not a complete zstd frame"));
  EXPECT_THAT(d.Decompress(z + "x", 1 << 20, &back),
              StatusIs(absl::StatusCode::kDataLoss, "1 bytes after the zstd frame"));
  EXPECT_THAT(d.Decompress(z + z, 1 << 20, &back),
              StatusIs(absl::StatusCode::kDataLoss, "after the zstd frame"));
}

TEST(ZstdBlockTest, FlippedBytesNeverGiveOtherContent) {
  const std::string z = Compressed();
  ZstdDecompressor d;
  std::string back;
  for (size_t i = 0; i < z.size(); ++i) {
    std::string bad = z;
    bad[i] = static_cast<char>(bad[i] ^ 0x5a);
    const absl::Status s = d.Decompress(bad, 1 << 20, &back);
    // Either an error (a stated size beyond the limit, a broken structure, a failed checksum)
    // or, for a flip that changes nothing decoded (the window size), the original content:
    // never different content.
    if (s.ok()) {
      EXPECT_EQ(back, Sample()) << i;
    } else {
      EXPECT_TRUE(absl::IsDataLoss(s) || absl::IsResourceExhausted(s)) << i << ": " << s;
    }
  }
}

}  // namespace
}  // namespace smoke::codec
