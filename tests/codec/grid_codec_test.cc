#include "codec/grid_codec.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "absl/strings/str_cat.h"
#include "codec/byte_io.h"
#include "codec/zstd_block.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/codec/codec_test_data.h"
#include "tests/support/status_matchers.h"

namespace smoke::codec {
namespace {

using ::smoke::codec::testing::AsFloats;
using ::smoke::codec::testing::MakeGrid;
using ::smoke::codec::testing::SyntheticGrid;
using ::smoke::testing::IsOk;
using ::smoke::testing::StatusIs;

// Dimensions that are not multiples of 8 (partial bricks) nor of 4 (partial LOD cells).
constexpr int kNx = 19;
constexpr int kNy = 13;
constexpr int kNz = 21;

// The true density (particles per grid cell) of every coded cell of `g`.
std::vector<double> TrueDensity(const SyntheticGrid& grid, const GridGeometry& g) {
  std::vector<double> out;
  const int f = g.factor();
  for (int k = 0; k < g.size[2]; ++k) {
    for (int j = 0; j < g.size[1]; ++j) {
      for (int i = 0; i < g.size[0]; ++i) {
        double sum = 0.0;
        int cells = 0;
        for (int z = (g.origin[2] + k) * f; z < std::min((g.origin[2] + k + 1) * f, grid.nz); ++z) {
          for (int y = (g.origin[1] + j) * f; y < std::min((g.origin[1] + j + 1) * f, grid.ny); ++y) {
            for (int x = (g.origin[0] + i) * f; x < std::min((g.origin[0] + i + 1) * f, grid.nx); ++x) {
              sum += grid.counts[static_cast<size_t>((z * grid.ny + y) * grid.nx + x)];
              ++cells;
            }
          }
        }
        out.push_back(sum / cells);
      }
    }
  }
  return out;
}

// The particles in every coded cell of `g` (what a lossless grid decodes to).
std::vector<uint32_t> TrueSums(const SyntheticGrid& grid, const GridGeometry& g) {
  std::vector<uint32_t> out;
  const std::vector<double> density = TrueDensity(grid, g);
  size_t idx = 0;
  for (int k = 0; k < g.size[2]; ++k) {
    for (int j = 0; j < g.size[1]; ++j) {
      for (int i = 0; i < g.size[0]; ++i, ++idx) {
        out.push_back(static_cast<uint32_t>(std::lround(density[idx] * g.CellsCovered(i, j, k))));
      }
    }
  }
  return out;
}

double MaxError(const DecodedGrid& d, const std::vector<double>& truth) {
  std::vector<float> density;
  d.FillDensity(&density);
  EXPECT_EQ(density.size(), truth.size());
  double e = 0.0;
  for (size_t i = 0; i < std::min(density.size(), truth.size()); ++i) {
    e = std::max(e, std::abs(static_cast<double>(density[i]) - truth[i]));
  }
  return e;
}

double MaxOf(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

// (GCC 12 warns about designated initializers that leave members out, so options are built here.)
GridEncoderOptions Options(int lod, double fraction = 1.0 / 255.0, double absolute = 0.0,
                           std::optional<AxisBox> roi = std::nullopt) {
  GridEncoderOptions o;
  o.lod = lod;
  o.max_error_fraction = fraction;
  o.max_abs_error = absolute;
  o.roi_m = roi;
  return o;
}

GridEncoder MakeEncoder(const GridEncoderOptions& options) {
  absl::StatusOr<GridEncoder> e = GridEncoder::Create(options);
  EXPECT_THAT(e, IsOk());
  return std::move(*e);
}

// A copy of `msg` whose payload is `raw` compressed, with coded_bricks set to `bricks`.
smoke::v1::EncodedGrid WithRaw(smoke::v1::EncodedGrid msg, const std::string& raw, uint32_t bricks) {
  ZstdCompressor c;
  EXPECT_THAT(c.Compress(raw, msg.mutable_payload()), IsOk());
  msg.set_coded_bricks(bricks);
  return msg;
}

// ---------------------------------------------------------------------------------------------
// Round trips at every setting: lod x error bound x region of interest.

struct ErrorSetting {
  double fraction;
  double absolute;
};

class GridRoundTripTest
    : public ::testing::TestWithParam<std::tuple<int, ErrorSetting, bool>> {};

TEST_P(GridRoundTripTest, EveryFrameOfADeltaChainIsWithinTheStatedBound) {
  const auto [lod, error, use_roi] = GetParam();
  GridEncoderOptions options;
  options.lod = lod;
  options.max_error_fraction = error.fraction;
  options.max_abs_error = error.absolute;
  if (use_roi) options.roi_m = AxisBox{{0.3, 0.9, 0.0}, {1.6, 1.6, 1.1}};
  GridEncoder encoder = MakeEncoder(options);
  GridDecoder decoder;
  DecodedGrid decoded;
  smoke::v1::EncodedGrid msg;
  for (int t = 0; t < 7; ++t) {
    const SyntheticGrid grid = MakeGrid(kNx, kNy, kNz, t, 100 + static_cast<uint64_t>(t));
    ASSERT_THAT(encoder.Encode(grid.input(), 10 * static_cast<uint64_t>(t), t % 3 == 0, &msg), IsOk());
    EXPECT_EQ(msg.keyframe(), t % 3 == 0);
    ASSERT_THAT(decoder.Decode(msg, &decoded), IsOk());
    const std::vector<double> truth = TrueDensity(grid, decoded.geometry);
    const double bound = std::max(error.absolute, error.fraction * MaxOf(truth));
    EXPECT_LE(msg.max_abs_error(), bound + 1e-12) << "t=" << t;
    EXPECT_LE(MaxError(decoded, truth), msg.max_abs_error() + 1e-6) << "t=" << t;
    if (bound == 0.0) {
      EXPECT_EQ(decoded.values, AsFloats(TrueSums(grid, decoded.geometry)));
    }
    if (use_roi) {
      // The box [0.3, 1.6) x [0.9, 1.6) x [0, 1.1) m holds grid cells 2..12 x 7..12 x 0..8.
      const int f = 1 << lod;
      EXPECT_EQ(decoded.geometry.origin[0], 2 / f);
      EXPECT_EQ(decoded.geometry.origin[1] + decoded.geometry.size[1], (13 + f - 1) / f);
      EXPECT_EQ(decoded.geometry.size[2], (9 + f - 1) / f);
    } else {
      EXPECT_EQ(decoded.geometry.size[0], (kNx + (1 << lod) - 1) >> lod);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllSettings, GridRoundTripTest,
    ::testing::Combine(::testing::Values(0, 1, 2),
                       ::testing::Values(ErrorSetting{0.0, 0.0}, ErrorSetting{1.0 / 255.0, 0.0},
                                         ErrorSetting{0.05, 0.0}, ErrorSetting{0.0, 2.0}),
                       ::testing::Bool()));

TEST(GridCodecTest, LosslessGridIsExact) {
  GridEncoder encoder = MakeEncoder(Options(0, 0.0));
  const SyntheticGrid grid = MakeGrid(kNx, kNy, kNz, 0, 1);
  smoke::v1::EncodedGrid msg;
  ASSERT_THAT(encoder.Encode(grid.input(), 0, true, &msg), IsOk());
  EXPECT_EQ(msg.max_abs_error(), 0.0);
  GridDecoder decoder;
  DecodedGrid decoded;
  ASSERT_THAT(decoder.Decode(msg, &decoded), IsOk());
  EXPECT_EQ(decoded.values, AsFloats(grid.counts));
  EXPECT_LT(msg.payload().size(), grid.counts.size());  // well under a byte per cell
}

TEST(GridCodecTest, DefaultBoundIsOneIn255OfTheMaximum) {
  GridEncoder encoder = MakeEncoder({});
  SyntheticGrid grid = MakeGrid(kNx, kNy, kNz, 0, 1);
  for (uint32_t& c : grid.counts) c *= 20;  // max in the thousands: quantisation kicks in
  smoke::v1::EncodedGrid msg;
  ASSERT_THAT(encoder.Encode(grid.input(), 0, true, &msg), IsOk());
  const double max = *std::max_element(grid.counts.begin(), grid.counts.end());
  EXPECT_GT(msg.max_abs_error(), 1.0);
  EXPECT_LE(msg.max_abs_error(), max / 255.0);
  GridDecoder decoder;
  DecodedGrid decoded;
  ASSERT_THAT(decoder.Decode(msg, &decoded), IsOk());
  for (size_t i = 0; i < grid.counts.size(); ++i) {
    ASSERT_LE(std::abs(static_cast<double>(decoded.values[i]) - grid.counts[i]), max / 255.0) << i;
  }
}

TEST(GridCodecTest, EmptyGridSkipsEveryBrick) {
  GridEncoder encoder = MakeEncoder({});
  SyntheticGrid grid = MakeGrid(kNx, kNy, kNz, 0, 1);
  std::fill(grid.counts.begin(), grid.counts.end(), 0u);
  smoke::v1::EncodedGrid msg;
  ASSERT_THAT(encoder.Encode(grid.input(), 0, true, &msg), IsOk());
  EXPECT_EQ(msg.coded_bricks(), 0u);
  EXPECT_LT(msg.payload().size(), 32u);
  GridDecoder decoder;
  DecodedGrid decoded;
  ASSERT_THAT(decoder.Decode(msg, &decoded), IsOk());
  EXPECT_EQ(decoded.values, AsFloats(grid.counts));
}

TEST(GridCodecTest, UnchangedGridGivesAnEmptyDelta) {
  GridEncoder encoder = MakeEncoder({});
  const SyntheticGrid grid = MakeGrid(kNx, kNy, kNz, 3, 1);
  smoke::v1::EncodedGrid key, delta;
  ASSERT_THAT(encoder.Encode(grid.input(), 0, true, &key), IsOk());
  ASSERT_THAT(encoder.Encode(grid.input(), 1, false, &delta), IsOk());
  EXPECT_FALSE(delta.keyframe());
  EXPECT_EQ(delta.keyframe_tick(), 0u);
  EXPECT_EQ(delta.coded_bricks(), 0u);
  EXPECT_GT(key.coded_bricks(), 0u);
}

TEST(GridCodecTest, DeltaChainAcrossKeyframesAndMissedFrames) {
  GridEncoder encoder = MakeEncoder(Options(0, 0.0));
  std::vector<smoke::v1::EncodedGrid> msgs;
  std::vector<SyntheticGrid> grids;
  for (int t = 0; t < 12; ++t) {
    grids.push_back(MakeGrid(kNx, kNy, kNz, t, 7));  // same noise seed: slow change
    msgs.emplace_back();
    ASSERT_THAT(encoder.Encode(grids.back().input(), 100 + static_cast<uint64_t>(t), t % 5 == 0,
                               &msgs.back()), IsOk());
  }
  for (int t = 0; t < 12; ++t) {
    EXPECT_EQ(msgs[static_cast<size_t>(t)].keyframe(), t % 5 == 0);
    EXPECT_EQ(msgs[static_cast<size_t>(t)].keyframe_tick(), 100u + static_cast<uint64_t>(t - t % 5));
    if (t % 5 != 0) {
      EXPECT_LT(msgs[static_cast<size_t>(t)].payload().size(), msgs[0].payload().size());
    }
  }
  // A client that sees every frame and one that misses all but keyframes and frame 8 and 11.
  GridDecoder all, sparse;
  DecodedGrid d;
  for (int t = 0; t < 12; ++t) {
    ASSERT_THAT(all.Decode(msgs[static_cast<size_t>(t)], &d), IsOk());
    EXPECT_EQ(d.values, AsFloats(grids[static_cast<size_t>(t)].counts)) << t;
    if (t % 5 == 0 || t == 8 || t == 11) {
      ASSERT_THAT(sparse.Decode(msgs[static_cast<size_t>(t)], &d), IsOk());
      EXPECT_EQ(d.values, AsFloats(grids[static_cast<size_t>(t)].counts)) << t;
    }
  }
}

TEST(GridCodecTest, DeltaWithoutItsKeyframeIsFailedPrecondition) {
  GridEncoder encoder = MakeEncoder({});
  smoke::v1::EncodedGrid k100, d101, k200, d201;
  ASSERT_THAT(encoder.Encode(MakeGrid(kNx, kNy, kNz, 0, 1).input(), 100, true, &k100), IsOk());
  ASSERT_THAT(encoder.Encode(MakeGrid(kNx, kNy, kNz, 1, 1).input(), 101, false, &d101), IsOk());
  ASSERT_THAT(encoder.Encode(MakeGrid(kNx, kNy, kNz, 2, 1).input(), 200, true, &k200), IsOk());
  ASSERT_THAT(encoder.Encode(MakeGrid(kNx, kNy, kNz, 3, 1).input(), 201, false, &d201), IsOk());
  GridDecoder decoder;
  DecodedGrid d;
  EXPECT_THAT(decoder.Decode(d101, &d),
              StatusIs(absl::StatusCode::kFailedPrecondition,
                       "needs the keyframe of tick 100; this decoder holds no keyframe"));
  ASSERT_THAT(decoder.Decode(k200, &d), IsOk());
  EXPECT_THAT(decoder.Decode(d101, &d),
              StatusIs(absl::StatusCode::kFailedPrecondition, "holds the keyframe of tick 200"));
  EXPECT_THAT(decoder.Decode(d201, &d), IsOk());
  EXPECT_TRUE(decoder.has_keyframe());
  EXPECT_EQ(decoder.keyframe_tick(), 200u);
}

TEST(GridCodecTest, GeometryChangeForcesAKeyframe) {
  GridEncoder encoder = MakeEncoder({});
  smoke::v1::EncodedGrid msg;
  const SyntheticGrid a = MakeGrid(kNx, kNy, kNz, 0, 1);
  const SyntheticGrid b = MakeGrid(kNx + 1, kNy, kNz, 0, 1);
  EXPECT_TRUE(encoder.NeedsKeyframe(a.input()));
  ASSERT_THAT(encoder.Encode(a.input(), 1, false, &msg), IsOk());
  EXPECT_TRUE(msg.keyframe());  // the first frame always is
  EXPECT_FALSE(encoder.NeedsKeyframe(a.input()));
  EXPECT_TRUE(encoder.NeedsKeyframe(b.input()));
  ASSERT_THAT(encoder.Encode(b.input(), 2, false, &msg), IsOk());
  EXPECT_TRUE(msg.keyframe());
  encoder.Reset();
  ASSERT_THAT(encoder.Encode(b.input(), 3, false, &msg), IsOk());
  EXPECT_TRUE(msg.keyframe());
}

TEST(GridCodecTest, OutputIsDeterministic) {
  for (int lod = 0; lod <= kMaxLod; ++lod) {
    GridEncoder a = MakeEncoder(Options(lod));
    GridEncoder b = MakeEncoder(Options(lod));
    for (int t = 0; t < 4; ++t) {
      const SyntheticGrid g = MakeGrid(kNx, kNy, kNz, t, static_cast<uint64_t>(t));
      smoke::v1::EncodedGrid ma, mb;
      ASSERT_THAT(a.Encode(g.input(), static_cast<uint64_t>(t), t == 0, &ma), IsOk());
      ASSERT_THAT(b.Encode(g.input(), static_cast<uint64_t>(t), t == 0, &mb), IsOk());
      EXPECT_EQ(ma.SerializeAsString(), mb.SerializeAsString());
    }
  }
}

TEST(GridCodecTest, DensityAccountsForPartialCellsAtTheFarWalls) {
  GridEncoder encoder = MakeEncoder(Options(2, 0.0));
  SyntheticGrid g = MakeGrid(kNx, kNy, kNz, 0, 1);
  std::fill(g.counts.begin(), g.counts.end(), 3u);
  smoke::v1::EncodedGrid msg;
  ASSERT_THAT(encoder.Encode(g.input(), 0, true, &msg), IsOk());
  GridDecoder decoder;
  DecodedGrid d;
  ASSERT_THAT(decoder.Decode(msg, &d), IsOk());
  // 19 = 4 * 4 + 3: the last coded cell on x covers 3 x 4 x 4 grid cells (144 particles).
  EXPECT_EQ(d.values[4], 144.0f);
  EXPECT_EQ(d.geometry.CellsCovered(4, 0, 0), 48);
  EXPECT_FLOAT_EQ(d.Density(4, 0, 0), 3.0f);
  EXPECT_FLOAT_EQ(d.Density(0, 0, 0), 3.0f);
}

// ---------------------------------------------------------------------------------------------
// Hostile input.

TEST(GridCodecTest, EncoderRejectsBadInputAndOptions) {
  EXPECT_THAT(GridEncoder::Create(Options(3)), StatusIs(absl::StatusCode::kInvalidArgument, "lod"));
  EXPECT_THAT(GridEncoder::Create(Options(0, -1.0)),
              StatusIs(absl::StatusCode::kInvalidArgument, "max_error_fraction"));
  EXPECT_THAT(GridEncoder::Create(Options(0, 0.0, NAN)),
              StatusIs(absl::StatusCode::kInvalidArgument, "max_abs_error"));
  EXPECT_THAT(GridEncoder::Create(Options(0, 0.0, 0.0, AxisBox{{1, 1, 1}, {0, 2, 2}})),
              StatusIs(absl::StatusCode::kInvalidArgument, "roi_m: axis 0"));
  GridEncoder encoder = MakeEncoder({});
  smoke::v1::EncodedGrid msg;
  SyntheticGrid g = MakeGrid(kNx, kNy, kNz, 0, 1);
  GridInput in = g.input();
  in.counts = in.counts.subspan(1);
  EXPECT_THAT(encoder.Encode(in, 0, true, &msg), StatusIs(absl::StatusCode::kInvalidArgument, "grid.counts"));
  in = g.input();
  in.ny = 0;
  EXPECT_THAT(encoder.Encode(in, 0, true, &msg), StatusIs(absl::StatusCode::kInvalidArgument, "grid.ny"));
  in = g.input();
  in.cell_size_m = -1.0;
  EXPECT_THAT(encoder.Encode(in, 0, true, &msg), StatusIs(absl::StatusCode::kInvalidArgument, "cell_size_m"));
  GridEncoder outside = MakeEncoder(Options(0, 0.0, 0.0, AxisBox{{10, 10, 10}, {11, 11, 11}}));
  EXPECT_THAT(outside.Encode(g.input(), 0, true, &msg),
              StatusIs(absl::StatusCode::kInvalidArgument, "covers no cell"));
  GridEncoder lod2 = MakeEncoder(Options(2));
  std::fill(g.counts.begin(), g.counts.end(), 0x10000000u);  // 64 of them overflow 32 bits
  EXPECT_THAT(lod2.Encode(g.input(), 0, true, &msg),
              StatusIs(absl::StatusCode::kInvalidArgument, "more than 2^32 - 1"));
}

smoke::v1::EncodedGrid AKeyframe() {
  GridEncoder encoder = MakeEncoder({});
  smoke::v1::EncodedGrid msg;
  EXPECT_THAT(encoder.Encode(MakeGrid(kNx, kNy, kNz, 0, 1).input(), 5, true, &msg), IsOk());
  return msg;
}

TEST(GridCodecTest, RejectsBadFields) {
  struct Case {
    std::function<void(smoke::v1::EncodedGrid*)> mutate;
    absl::StatusCode code;
    const char* message;
  };
  const std::vector<Case> cases = {
      {[](auto* m) { m->set_format_version(3); }, absl::StatusCode::kUnimplemented, "format_version: 3"},
      {[](auto* m) { m->set_nx(0); }, absl::StatusCode::kDataLoss, "grid.nx: 0"},
      {[](auto* m) { m->set_nz(5000); }, absl::StatusCode::kDataLoss, "grid.nz: 5000"},
      {[](auto* m) { m->set_nx(4096); m->set_ny(4096); }, absl::StatusCode::kResourceExhausted, "limit"},
      {[](auto* m) { m->set_cell_size_m(NAN); }, absl::StatusCode::kDataLoss, "cell_size_m"},
      {[](auto* m) { m->set_lod(3); }, absl::StatusCode::kDataLoss, "grid.lod: 3"},
      {[](auto* m) { m->set_brick_size(4); }, absl::StatusCode::kDataLoss, "brick_size: 4"},
      {[](auto* m) { m->set_max_abs_error(-1); }, absl::StatusCode::kDataLoss, "max_abs_error"},
      {[](auto* m) { m->mutable_roi()->set_size_x(0); }, absl::StatusCode::kDataLoss, "grid.roi: axis 0"},
      {[](auto* m) { m->mutable_roi()->set_origin_y(1); }, absl::StatusCode::kDataLoss, "grid.roi: axis 1"},
      {[](auto* m) { m->mutable_roi()->set_origin_z(4000000000u); }, absl::StatusCode::kDataLoss, "grid.roi: axis 2"},
      {[](auto* m) { m->set_coded_bricks(1000); }, absl::StatusCode::kDataLoss, "coded_bricks: 1000"},
      {[](auto* m) { m->set_coded_bricks(m->coded_bricks() - 1); }, absl::StatusCode::kDataLoss, ""},
      {[](auto* m) { m->clear_payload(); }, absl::StatusCode::kDataLoss, "grid payload: zstd: empty"},
      {[](auto* m) { m->set_payload(m->payload().substr(0, 20)); }, absl::StatusCode::kDataLoss, "grid payload: zstd"},
      {[](auto* m) { m->set_payload(m->payload() + "x"); }, absl::StatusCode::kDataLoss, "after the zstd frame"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    smoke::v1::EncodedGrid msg = AKeyframe();
    cases[i].mutate(&msg);
    GridDecoder decoder;
    DecodedGrid d;
    EXPECT_THAT(decoder.Decode(msg, &d), StatusIs(cases[i].code, cases[i].message)) << "case " << i;
    EXPECT_FALSE(decoder.has_keyframe());
  }
}

TEST(GridCodecTest, RejectsBadRawPayloads) {
  // A 19 x 13 x 21 grid has 3 x 2 x 3 = 18 bricks: a 3-byte mask. Two-byte values (the planes;
  // one-byte values are pair bytes: RejectsBadPairBytes).
  const smoke::v1::EncodedGrid base = AKeyframe();
  struct Case {
    std::string raw;
    uint32_t bricks;
    const char* message;
  };
  auto header = [](uint8_t mode_width, uint64_t step, std::optional<uint64_t> lo) {
    std::string s;
    ByteWriter w(&s);
    w.PutU8(mode_width);
    w.PutVarint(step);
    if (lo) w.PutVarint(*lo);
    return s;
  };
  const std::string one_brick_mask("\x01\x00\x00", 3);
  const std::string values = std::string(512, '\x01') + std::string(512, '\x00');
  const std::vector<Case> cases = {
      {"", 0, "truncated in the brick mask"},
      {std::string("\x00\x00\x04", 3), 1, "bits set beyond the last brick"},
      {one_brick_mask, 0, "brick mask marks 1 bricks, grid.coded_bricks says 0"},
      {one_brick_mask, 1, "brick 0: truncated header"},
      {one_brick_mask + header(0x12, 1, std::nullopt) + values, 1, "mode 1 (residual) in a keyframe"},
      {one_brick_mask + header(0x22, 1, 0) + values, 1, "mode 2 is unknown"},
      {one_brick_mask + header(0x06, 1, 0) + values, 1, "value width 6"},
      {one_brick_mask + header(0x02, 0, 0) + values, 1, "step 0"},
      {one_brick_mask + header(0x02, uint64_t{1} << 32, 0) + values, 1, "step 4294967296"},
      {one_brick_mask + header(0x02, 1, uint64_t{1} << 32) + values, 1, "offset 4294967296"},
      {one_brick_mask + header(0x02, 1, std::nullopt), 1, "brick 0: truncated header"},
      {one_brick_mask + header(0x02, 1, 0) + values.substr(1), 1, "truncated: 1023 value bytes for 1024"},
      {one_brick_mask + header(0x02, 1, 0) + values + "z", 1, "trailing bytes: 1025"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    GridDecoder decoder;
    DecodedGrid d;
    EXPECT_THAT(decoder.Decode(WithRaw(base, cases[i].raw, cases[i].bricks), &d),
                StatusIs(absl::StatusCode::kDataLoss, cases[i].message)) << "case " << i;
  }
  // And a hand-written valid one: brick 0 all ones, the rest skipped.
  GridDecoder decoder;
  DecodedGrid d;
  const std::string valid = one_brick_mask + header(0x02, 1, 0) + values;
  ASSERT_THAT(decoder.Decode(WithRaw(base, valid, 1), &d), IsOk());
  EXPECT_EQ(d.values[0], 1.0f);
  EXPECT_EQ(d.values[8], 0.0f);
}

TEST(GridCodecTest, RejectsBadPairBytes) {
  // Format 2: brick 0 (512 cells, one byte each) as 256 pair bytes, then the escape run.
  const smoke::v1::EncodedGrid base = AKeyframe();
  ASSERT_EQ(base.format_version(), 2u);
  const std::string head = std::string("\x01\x00\x00", 3) + std::string("\x01\x01\x00", 3);  // intra, width 1, step 1, lo 0
  const std::string ones(256, static_cast<char>(1 + 15 * 1));  // every pair (1, 1)
  std::string escaped = ones;
  escaped[3] = static_cast<char>(255);  // pair 3 escaped: cells 6 and 7 follow
  const std::vector<std::pair<std::string, const char*>> cases = {
      {head + ones.substr(1), "truncated or bad in the pair bytes of 512 values"},
      {head + std::string(255, '\x10') + "\xe1", "truncated or bad in the pair bytes"},  // 225
      {head + escaped + "\x07", "truncated or bad in the pair bytes"},
      {head + ones + "z", "trailing bytes: 1"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    GridDecoder decoder;
    DecodedGrid d;
    EXPECT_THAT(decoder.Decode(WithRaw(base, cases[i].first, 1), &d),
                StatusIs(absl::StatusCode::kDataLoss, cases[i].second)) << "case " << i;
  }
  GridDecoder decoder;
  DecodedGrid d;
  ASSERT_THAT(decoder.Decode(WithRaw(base, head + escaped + "\x07\xff", 1), &d), IsOk());
  EXPECT_EQ(d.values[0], 1.0f);
  EXPECT_EQ(d.values[6], 7.0f);
  EXPECT_EQ(d.values[7], 255.0f);
  EXPECT_EQ(d.values[19], 1.0f);  // cell (0, 1, 0): brick 0's ninth
  EXPECT_EQ(d.values[8], 0.0f);  // brick 1, skipped
}

TEST(GridCodecTest, HalfParticleBoundPairsCountsAndDecodesToTheirCentre) {
  // Densest cell 200: the default bound is 200 / 255 = 0.78 particles, so pairs of counts
  // share a value (decoded at n + 1/2, error 1/2).
  SyntheticGrid grid = MakeGrid(kNx, kNy, kNz, 0, 1);
  for (size_t i = 0; i < grid.counts.size(); ++i) grid.counts[i] = static_cast<uint32_t>((i * 7919) % 201);
  smoke::v1::EncodedGrid paired, exact;
  ASSERT_THAT(MakeEncoder({}).Encode(grid.input(), 0, true, &paired), IsOk());
  ASSERT_THAT(MakeEncoder(Options(0, 0.0)).Encode(grid.input(), 0, true, &exact), IsOk());
  EXPECT_EQ(paired.format_version(), 2u);
  EXPECT_EQ(paired.max_abs_error(), 0.5);
  EXPECT_EQ(exact.max_abs_error(), 0.0);
  EXPECT_LT(paired.payload().size(), exact.payload().size());
  GridDecoder decoder;
  DecodedGrid d;
  ASSERT_THAT(decoder.Decode(paired, &d), IsOk());
  size_t halves = 0;
  for (size_t i = 0; i < grid.counts.size(); ++i) {
    ASSERT_LE(std::abs(static_cast<double>(d.values[i]) - grid.counts[i]), 0.5) << i;
    halves += d.values[i] != std::floor(d.values[i]) ? 1 : 0;
  }
  EXPECT_GT(halves, grid.counts.size() / 2);
  // A delta of a changed grid against that keyframe (half-integer references) keeps the bound.
  for (size_t i = 0; i < grid.counts.size(); i += 3) grid.counts[i] = (grid.counts[i] + 5) % 201;
  GridEncoder encoder = MakeEncoder({});
  SyntheticGrid first = MakeGrid(kNx, kNy, kNz, 0, 1);
  for (size_t i = 0; i < first.counts.size(); ++i) first.counts[i] = static_cast<uint32_t>((i * 7919) % 201);
  smoke::v1::EncodedGrid key, delta;
  ASSERT_THAT(encoder.Encode(first.input(), 0, true, &key), IsOk());
  ASSERT_THAT(encoder.Encode(grid.input(), 1, false, &delta), IsOk());
  GridDecoder client;
  ASSERT_THAT(client.Decode(key, &d), IsOk());
  ASSERT_THAT(client.Decode(delta, &d), IsOk());
  for (size_t i = 0; i < grid.counts.size(); ++i) {
    ASSERT_LE(std::abs(static_cast<double>(d.values[i]) - grid.counts[i]), delta.max_abs_error()) << i;
  }
}

TEST(GridCodecTest, BinsDecodeToTheirCentre) {
  // Intra, step 3, lo 2, every q = 1: the bin [5, 7] decodes to its centre, 6.
  smoke::v1::EncodedGrid base = AKeyframe();
  std::string hdr;
  ByteWriter w(&hdr);
  w.PutU8(0x01);
  w.PutVarint(3);
  w.PutVarint(2);
  const std::string mask("\x01\x00\x00", 3);
  GridDecoder decoder;
  DecodedGrid d;
  ASSERT_THAT(decoder.Decode(WithRaw(base, mask + hdr + std::string(256, '\x10'), 1), &d), IsOk());
  EXPECT_EQ(d.values[0], 6.0f);
  EXPECT_EQ(d.values[8], 0.0f);
  // A residual brick steps in half particles: +1 step of 3 halves from the keyframe's 6.
  base.set_keyframe(false);
  std::string delta_hdr;
  ByteWriter dw(&delta_hdr);
  dw.PutU8(0x11);
  dw.PutVarint(3);
  const std::string delta = mask + delta_hdr + std::string(256, '\x20');  // pairs (2, 2): zigzag(1)
  ASSERT_THAT(decoder.Decode(WithRaw(base, delta, 1), &d), IsOk());
  EXPECT_EQ(d.values[0], 7.5f);
}

TEST(GridCodecTest, OtherFormatsAreUnimplemented) {
  for (uint32_t version : {0u, 1u, 3u}) {
    smoke::v1::EncodedGrid msg = AKeyframe();
    msg.set_format_version(version);
    GridDecoder decoder;
    DecodedGrid d;
    EXPECT_THAT(decoder.Decode(msg, &d),
                StatusIs(absl::StatusCode::kUnimplemented,
                         absl::StrCat("grid.format_version: ", version,
                                      " is not supported (this decoder reads 2)")));
    EXPECT_FALSE(decoder.has_keyframe());
  }
}

TEST(GridCodecTest, ExtremeQuantisedValuesSaturateInsteadOfOverflowing) {
  smoke::v1::EncodedGrid base = AKeyframe();
  std::string raw("\x01\x00\x00", 3);
  std::string hdr;
  ByteWriter h(&hdr);
  h.PutU8(0x05);  // intra, 5-byte values
  h.PutVarint((uint64_t{1} << 32) - 1);  // largest step
  h.PutVarint((uint64_t{1} << 32) - 1);  // largest offset
  raw += hdr + std::string(512 * 5, '\xff');
  GridDecoder decoder;
  DecodedGrid d;
  ASSERT_THAT(decoder.Decode(WithRaw(base, raw, 1), &d), IsOk());
  EXPECT_EQ(d.values[0], static_cast<float>(0xffffffffu));
}

TEST(GridCodecTest, CorruptedOrTruncatedPayloadsNeverDecodeToGarbage) {
  GridEncoder encoder = MakeEncoder({});
  smoke::v1::EncodedGrid key, delta;
  ASSERT_THAT(encoder.Encode(MakeGrid(kNx, kNy, kNz, 0, 1).input(), 0, true, &key), IsOk());
  ASSERT_THAT(encoder.Encode(MakeGrid(kNx, kNy, kNz, 1, 2).input(), 1, false, &delta), IsOk());
  GridDecoder decoder;
  DecodedGrid good, d;
  ASSERT_THAT(decoder.Decode(key, &good), IsOk());
  ASSERT_THAT(decoder.Decode(delta, &good), IsOk());
  for (size_t i = 0; i < delta.payload().size(); ++i) {
    smoke::v1::EncodedGrid bad = delta;
    (*bad.mutable_payload())[i] = static_cast<char>(bad.payload()[i] ^ 0x21);
    const absl::Status s = decoder.Decode(bad, &d);
    if (s.ok()) {
      EXPECT_EQ(d.values, good.values) << i;  // a flip zstd ignores (window size)
    } else {
      EXPECT_TRUE(absl::IsDataLoss(s) || absl::IsResourceExhausted(s)) << i << ": " << s;
    }
    smoke::v1::EncodedGrid cut = delta;
    cut.mutable_payload()->resize(i);
    EXPECT_THAT(decoder.Decode(cut, &d), StatusIs(absl::StatusCode::kDataLoss, "grid payload")) << i;
  }
  // The decoder still holds its keyframe: the intact delta decodes as before.
  ASSERT_THAT(decoder.Decode(delta, &d), IsOk());
  EXPECT_EQ(d.values, good.values);
}

TEST(GridCodecTest, DecoderLimitsBoundTheGridSize) {
  GridDecoderLimits limits;
  limits.max_grid_cells = 1000;
  GridDecoder small(limits);
  DecodedGrid d;
  EXPECT_THAT(small.Decode(AKeyframe(), &d),
              StatusIs(absl::StatusCode::kResourceExhausted, "5187 cells exceed this decoder's limit of 1000"));
}

}  // namespace
}  // namespace smoke::codec
