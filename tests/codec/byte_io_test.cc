#include "codec/byte_io.h"

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "gtest/gtest.h"

namespace smoke::codec {
namespace {

TEST(ByteIoTest, VarintRoundTripsEdgeValues) {
  const std::vector<uint64_t> values = {0, 1, 127, 128, 16383, 16384, uint64_t{1} << 35,
                                        std::numeric_limits<uint64_t>::max()};
  std::string buf;
  ByteWriter w(&buf);
  for (uint64_t v : values) w.PutVarint(v);
  ByteReader r(buf);
  for (uint64_t v : values) {
    uint64_t got = 0;
    ASSERT_TRUE(r.ReadVarint(&got));
    EXPECT_EQ(got, v);
  }
  EXPECT_EQ(r.remaining(), 0u);
  uint64_t extra = 0;
  EXPECT_FALSE(r.ReadVarint(&extra));
}

TEST(ByteIoTest, VarintRejectsTruncatedAndOverlongCodes) {
  uint64_t v = 0;
  const std::string truncated = "\x80\x80";
  ByteReader r1(truncated);
  EXPECT_FALSE(r1.ReadVarint(&v));
  const std::string eleven(11, '\x80');
  ByteReader r2(eleven);
  EXPECT_FALSE(r2.ReadVarint(&v));
  std::string over65(9, '\xff');
  over65.push_back('\x02');  // a 10th byte above 1: more than 64 bits
  ByteReader r3(over65);
  EXPECT_FALSE(r3.ReadVarint(&v));
}

TEST(ByteIoTest, ZigZagMapsSmallMagnitudesToSmallCodes) {
  EXPECT_EQ(ZigZagEncode(0), 0u);
  EXPECT_EQ(ZigZagEncode(-1), 1u);
  EXPECT_EQ(ZigZagEncode(1), 2u);
  EXPECT_EQ(ZigZagEncode(-2), 3u);
  for (int64_t v : {int64_t{0}, int64_t{-5}, int64_t{77}, std::numeric_limits<int64_t>::min(),
                    std::numeric_limits<int64_t>::max()}) {
    EXPECT_EQ(ZigZagDecode(ZigZagEncode(v)), v);
  }
}

TEST(ByteIoTest, ReadSpanNeverPassesTheEnd) {
  const std::string data = "abcd";
  ByteReader r(data);
  absl::Span<const uint8_t> s;
  EXPECT_FALSE(r.ReadSpan(5, &s));
  ASSERT_TRUE(r.ReadSpan(3, &s));
  EXPECT_EQ(s.size(), 3u);
  EXPECT_FALSE(r.ReadSpan(2, &s));
  uint8_t b = 0;
  ASSERT_TRUE(r.ReadU8(&b));
  EXPECT_EQ(b, 'd');
  EXPECT_FALSE(r.ReadU8(&b));
}

TEST(ByteIoTest, PlanesRoundTrip) {
  const std::vector<uint32_t> values = {0, 1, 0x1234, 0xabcdef, 0xffffffff};
  std::vector<uint8_t> planes(values.size() * 4);
  WritePlanes(values.data(), values.size(), 4, planes.data());
  for (size_t i = 0; i < values.size(); ++i) {
    EXPECT_EQ(ReadPlaneValue(planes.data(), values.size(), 4, i), values[i]);
  }
  EXPECT_EQ(planes[values.size() * 2 + 3], 0xab);  // plane 2 holds byte 2 of every value
  EXPECT_EQ(ByteWidth(0), 0);
  EXPECT_EQ(ByteWidth(255), 1);
  EXPECT_EQ(ByteWidth(256), 2);
}

}  // namespace
}  // namespace smoke::codec
