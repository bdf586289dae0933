#include "codec/field_codec.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "codec/frame_codec.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/support/status_matchers.h"

namespace smoke::codec {
namespace {

using ::smoke::testing::IsOk;
using ::smoke::testing::StatusIs;

// A warm ceiling layer over cool air: temperature in C, rising with height, with a plume.
std::vector<float> Temperatures(int nx, int ny, int nz) {
  std::vector<float> v;
  for (int z = 0; z < nz; ++z) {
    for (int y = 0; y < ny; ++y) {
      for (int x = 0; x < nx; ++x) {
        const double plume = (x == nx / 2 && z == nz / 2) ? 300.0 : 0.0;
        v.push_back(static_cast<float>(20.0 + 80.0 * y / ny + plume + 0.01 * x));
      }
    }
  }
  return v;
}

smoke::v1::EncodedField Encode(const FieldEncoderOptions& options, const FieldInput& in) {
  absl::StatusOr<FieldEncoder> encoder = FieldEncoder::Create(options);
  EXPECT_THAT(encoder.status(), IsOk());
  smoke::v1::EncodedField out;
  EXPECT_THAT(encoder->Encode(in, &out), IsOk());
  return out;
}

TEST(FieldCodecTest, RoundTripWithinTheStatedBound) {
  const std::vector<float> t = Temperatures(12, 8, 10);
  const FieldInput in{12, 8, 10, 0.25, t};
  for (int bits : {8, 16}) {
    FieldEncoderOptions options = TemperatureFieldOptions(0);
    options.bits = bits;
    const smoke::v1::EncodedField message = Encode(options, in);
    EXPECT_EQ(message.bits(), static_cast<uint32_t>(bits));
    EXPECT_NEAR(message.max_abs_error(), 1200.0 / (2.0 * (std::ldexp(1.0, bits) - 1.0)), 1e-12);
    FieldDecoder decoder;
    DecodedField out;
    ASSERT_THAT(decoder.Decode(message, "temperature_c", &out), IsOk());
    ASSERT_EQ(out.values.size(), t.size());
    EXPECT_EQ(out.size, (std::array<int, 3>{12, 8, 10}));
    EXPECT_EQ(out.cell_size_m, 0.25);
    for (size_t i = 0; i < t.size(); ++i) {
      // The bound, plus the float rounding of the decoded value.
      EXPECT_NEAR(out.values[i], t[i], message.max_abs_error() + 1e-4) << bits << " bits, " << i;
    }
  }
}

TEST(FieldCodecTest, LodAveragesAndOutOfBoundsValuesClamp) {
  std::vector<float> soot(3 * 2 * 2, 0.01f);
  soot[1] = 0.03f;                                       // cell (1, 0, 0)
  soot[2] = 1.0f;                                        // (2, 0, 0): over the bound
  soot[3] = std::numeric_limits<float>::quiet_NaN();     // (0, 1, 0): NaN counts as 0
  const smoke::v1::EncodedField message = Encode(SootFieldOptions(1), {3, 2, 2, 0.25, soot});
  FieldDecoder decoder;
  DecodedField out;
  ASSERT_THAT(decoder.Decode(message, "soot_kg_m3", &out), IsOk());
  EXPECT_EQ(out.size, (std::array<int, 3>{2, 1, 1}));
  // Coded cell 0 covers x 0..1, y 0..1, z 0..1: six 0.01 values, one 0.03 and one NaN (0).
  EXPECT_NEAR(out.values[0], (6 * 0.01 + 0.03) / 8.0, message.max_abs_error() + 1e-7);
  // Coded cell 1 covers x = 2 only: 1.0 and three 0.01, mean 0.2575, clamped to the bound.
  EXPECT_NEAR(out.values[1], kSootMaxKgM3, 1e-7);
}

TEST(FieldCodecTest, BadOptionsAndInputsAreInvalidArgument) {
  FieldEncoderOptions o = SootFieldOptions(0);
  o.bits = 12;
  EXPECT_THAT(FieldEncoder::Create(o).status(),
              StatusIs(absl::StatusCode::kInvalidArgument, "bits: 12"));
  o = SootFieldOptions(3);
  EXPECT_THAT(FieldEncoder::Create(o).status(),
              StatusIs(absl::StatusCode::kInvalidArgument, "lod: 3"));
  o = SootFieldOptions(0);
  o.max = o.min;
  EXPECT_THAT(FieldEncoder::Create(o).status(),
              StatusIs(absl::StatusCode::kInvalidArgument, "min < max"));
  absl::StatusOr<FieldEncoder> encoder = FieldEncoder::Create(SootFieldOptions(0));
  ASSERT_THAT(encoder.status(), IsOk());
  const std::vector<float> values(5, 0.0f);
  smoke::v1::EncodedField out;
  EXPECT_THAT(encoder->Encode({2, 2, 2, 0.25, values}, &out),
              StatusIs(absl::StatusCode::kInvalidArgument, "5 values for 2 x 2 x 2 cells"));
}

TEST(FieldCodecTest, MalformedMessagesAreRefusedPrecisely) {
  const std::vector<float> t = Temperatures(6, 5, 4);
  const smoke::v1::EncodedField good = Encode(TemperatureFieldOptions(0), {6, 5, 4, 0.25, t});
  FieldDecoder decoder;
  DecodedField out;
  auto with = [&](auto change) {
    smoke::v1::EncodedField m = good;
    change(&m);
    return decoder.Decode(m, "temperature_c", &out);
  };
  EXPECT_THAT(with([](auto* m) { m->set_format_version(2); }),
              StatusIs(absl::StatusCode::kUnimplemented, "temperature_c.format_version: 2"));
  EXPECT_THAT(with([](auto* m) { m->set_bits(4); }),
              StatusIs(absl::StatusCode::kDataLoss, "temperature_c.bits: 4"));
  EXPECT_THAT(with([](auto* m) { m->set_cell_size_m(-1.0); }),
              StatusIs(absl::StatusCode::kDataLoss, "temperature_c.cell_size_m"));
  EXPECT_THAT(with([](auto* m) { m->set_lod(5); }),
              StatusIs(absl::StatusCode::kDataLoss, "temperature_c.lod: 5"));
  EXPECT_THAT(with([](auto* m) { m->set_nx(0); }),
              StatusIs(absl::StatusCode::kDataLoss, "dimension 0"));
  EXPECT_THAT(with([](auto* m) { m->set_max_value(std::nan("")); }),
              StatusIs(absl::StatusCode::kDataLoss, "bounds"));
  EXPECT_THAT(with([](auto* m) { m->set_nx(4096); m->set_ny(4096); m->set_nz(4096); }),
              StatusIs(absl::StatusCode::kResourceExhausted, "limit"));
  // Another shape than the payload was written for: the content size is over the bound, or
  // the payload is short.
  EXPECT_THAT(with([](auto* m) { m->set_nx(3); }), StatusIs(absl::StatusCode::kResourceExhausted, ""));
  EXPECT_THAT(with([](auto* m) { m->set_nx(7); }), StatusIs(absl::StatusCode::kDataLoss, "payload"));
  // Every truncation and every single-byte flip of the payload: a Status, never a crash.
  for (size_t n = 0; n < good.payload().size(); ++n) {
    EXPECT_FALSE(with([&](auto* m) { m->set_payload(good.payload().substr(0, n)); }).ok()) << n;
  }
  for (size_t i = 0; i < good.payload().size(); ++i) {
    std::string flipped = good.payload();
    flipped[i] = static_cast<char>(flipped[i] ^ 0x5a);
    (void)with([&](auto* m) { m->set_payload(flipped); });
  }
  EXPECT_THAT(decoder.Decode(good, "temperature_c", &out), IsOk());
}

TEST(FieldCodecTest, FramesCarryTheFieldsInEveryFrame) {
  absl::StatusOr<FrameEncoder> encoder = FrameEncoder::Create(FrameEncoderOptions{});
  ASSERT_THAT(encoder.status(), IsOk());
  const std::vector<float> t = Temperatures(8, 8, 8);
  const std::vector<float> soot(512, 0.002f);
  const FieldInput temperature{8, 8, 8, 0.125, t};
  const FieldInput soot_in{8, 8, 8, 0.125, soot};
  FrameDecoder decoder;
  DecodedFrame decoded;
  for (uint64_t tick = 0; tick < 3; ++tick) {
    FrameInput in;
    in.tick = tick;
    in.soot_kg_m3 = &soot_in;
    in.temperature_c = tick == 1 ? nullptr : &temperature;
    smoke::v1::Frame frame;
    ASSERT_THAT(encoder->Encode(in, &frame), IsOk());
    ASSERT_THAT(decoder.Decode(frame.SerializeAsString(), &decoded), IsOk());
    EXPECT_TRUE(decoded.has_soot);
    EXPECT_EQ(decoded.has_temperature, tick != 1);
    EXPECT_NEAR(decoded.soot_kg_m3.values[100], 0.002, decoded.soot_kg_m3.max_abs_error + 1e-7);
    if (decoded.has_temperature) {
      EXPECT_NEAR(decoded.temperature_c.values[7], t[7], decoded.temperature_c.max_abs_error + 1e-4);
    }
  }
}

}  // namespace
}  // namespace smoke::codec
