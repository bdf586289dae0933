#include "codec/particle_codec.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <set>
#include <string>
#include <tuple>
#include <unordered_map>
#include <vector>

#include "absl/strings/str_cat.h"
#include "codec/byte_io.h"
#include "codec/particle_subset.h"
#include "codec/zstd_block.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/codec/codec_test_data.h"
#include "tests/codec/particle_matches.h"
#include "tests/support/status_matchers.h"

namespace smoke::codec {
namespace {

using ::smoke::codec::testing::Advance;
using ::smoke::codec::testing::ExpectMatches;
using ::smoke::codec::testing::kFloatSlackM;
using ::smoke::codec::testing::MakeParticles;
using ::smoke::codec::testing::SyntheticParticles;
using ::smoke::testing::IsOk;
using ::smoke::testing::StatusIs;

// (GCC 12 warns about designated initializers that leave members out, so options are built here.)
ParticleEncoderOptions Options(int bits, size_t budget = 0, bool ids = true) {
  ParticleEncoderOptions o;
  o.position_bits = bits;
  o.budget = budget;
  o.include_ids = ids;
  return o;
}

ParticleEncoder MakeEncoder(const ParticleEncoderOptions& options) {
  absl::StatusOr<ParticleEncoder> e = ParticleEncoder::Create(options);
  EXPECT_THAT(e, IsOk());
  return std::move(*e);
}

// ---------------------------------------------------------------------------------------------
// Round trips at every setting, along delta chains with births and deaths.

class ParticleRoundTripTest : public ::testing::TestWithParam<std::tuple<int, bool>> {};

TEST_P(ParticleRoundTripTest, EveryFrameOfADeltaChainIsWithinTheStatedBound) {
  const auto [bits, with_soot] = GetParam();
  ParticleEncoder encoder = MakeEncoder(Options(bits));
  ParticleDecoder decoder;
  DecodedParticles d;
  smoke::v1::EncodedParticles msg;
  SyntheticParticles p = MakeParticles(2000, 1);
  for (int t = 0; t < 8; ++t) {
    ASSERT_THAT(encoder.Encode(p.input(with_soot), static_cast<uint64_t>(t), t % 4 == 0, &msg), IsOk());
    EXPECT_EQ(msg.keyframe(), t % 4 == 0);
    EXPECT_EQ(msg.keyframe_tick(), static_cast<uint64_t>(t - t % 4));
    EXPECT_EQ(msg.count(), p.size());
    EXPECT_EQ(msg.weight(), 1.0);
    // Half a step of the widest axis (4 m).
    EXPECT_DOUBLE_EQ(msg.max_position_error_m(), 4.0 / (2.0 * ((1 << bits) - 1)));
    ASSERT_THAT(decoder.Decode(msg, &d), IsOk());
    ExpectMatches(d, p, with_soot);
    Advance(&p, 0.02, 30, 20, 100 + static_cast<uint64_t>(t));
  }
}

INSTANTIATE_TEST_SUITE_P(AllSettings, ParticleRoundTripTest,
                         ::testing::Combine(::testing::Values(4, 8, 10, 12, 16, 20), ::testing::Bool()));

TEST(ParticleCodecTest, EightBitsMeetTheCentimetreTargetInAFourMetreRoom) {
  ParticleEncoder encoder = MakeEncoder(Options(8));
  smoke::v1::EncodedParticles msg;
  ASSERT_THAT(encoder.Encode(MakeParticles(10, 1).input(), 0, true, &msg), IsOk());
  EXPECT_LT(msg.max_position_error_m(), 0.01);
}

// The lattice chosen from an error bound, and fewer heat bits.
ParticleEncoderOptions LatticeOptions(double max_error_m, int heat_bits) {
  ParticleEncoderOptions o;
  o.max_position_error_m = max_error_m;
  o.heat_bits = heat_bits;
  return o;
}

TEST(ParticleCodecTest, ErrorBoundLatticeAndHeatBitsHoldAlongADeltaChain) {
  for (const auto& [max_error_m, heat_bits] : {std::pair{0.01, 5}, std::pair{0.003, 8}, std::pair{0.5, 1}}) {
    ParticleEncoder encoder = MakeEncoder(LatticeOptions(max_error_m, heat_bits));
    ParticleDecoder decoder;
    DecodedParticles d;
    smoke::v1::EncodedParticles msg;
    SyntheticParticles p = MakeParticles(1500, 7);  // in a 4 x 3 x 4 m room
    const uint32_t steps_xz = static_cast<uint32_t>(std::ceil(4.0 / (2.0 * max_error_m) - 1e-9));
    const double heat_bound = 1.0 / (2.0 * ((1 << heat_bits) - 1)) + 1e-6;
    for (int t = 0; t < 6; ++t) {
      ASSERT_THAT(encoder.Encode(p.input(true), static_cast<uint64_t>(t), t % 3 == 0, &msg), IsOk());
      EXPECT_EQ(msg.format_version(), 3u);
      EXPECT_EQ(msg.steps_x(), steps_xz);
      EXPECT_EQ(msg.steps_z(), steps_xz);
      EXPECT_LE(msg.max_position_error_m(), max_error_m);
      EXPECT_EQ(msg.heat_bits() == 0 ? 8u : msg.heat_bits(), static_cast<uint32_t>(heat_bits));
      ASSERT_THAT(decoder.Decode(msg, &d), IsOk());
      EXPECT_EQ(d.steps[0], steps_xz);
      EXPECT_EQ(d.heat_bits, heat_bits);
      std::unordered_map<uint32_t, size_t> index;
      for (size_t i = 0; i < p.size(); ++i) index[p.id[i]] = i;
      ASSERT_EQ(d.size(), p.size());
      for (size_t i = 0; i < d.size(); ++i) {
        const size_t s = index.at(d.id[i]);
        ASSERT_LE(std::abs(d.x[i] - p.x[s]), max_error_m + kFloatSlackM) << t;
        ASSERT_LE(std::abs(d.y[i] - p.y[s]), max_error_m + kFloatSlackM) << t;
        ASSERT_LE(std::abs(d.z[i] - p.z[s]), max_error_m + kFloatSlackM) << t;
        ASSERT_LE(std::abs(d.heat[i] - p.heat[s]), heat_bound) << t;
        ASSERT_EQ(d.soot_kg[i], p.soot_kg[s]);
      }
      Advance(&p, 0.02, 20, 10, 300 + static_cast<uint64_t>(t));
    }
  }
}

TEST(ParticleCodecTest, OneCentimetreLatticeIsSmallerThanEightBits) {
  SyntheticParticles p = MakeParticles(5000, 2);
  smoke::v1::EncodedParticles eight, lattice, lattice_heat;
  ASSERT_THAT(MakeEncoder(Options(8)).Encode(p.input(), 0, true, &eight), IsOk());
  ASSERT_THAT(MakeEncoder(LatticeOptions(0.01, 8)).Encode(p.input(), 0, true, &lattice), IsOk());
  ASSERT_THAT(MakeEncoder(LatticeOptions(0.01, 5)).Encode(p.input(), 0, true, &lattice_heat), IsOk());
  EXPECT_EQ(eight.steps_x(), 0u);  // 2^bits - 1 steps: not stated
  EXPECT_EQ(eight.heat_bits(), 0u);
  EXPECT_LT(lattice.payload().size(), eight.payload().size());
  EXPECT_LT(lattice_heat.payload().size(), lattice.payload().size());
  EXPECT_EQ(lattice.steps_x(), 200u);  // 4 m at 2 cm
  EXPECT_EQ(lattice.steps_y(), 150u);
  EXPECT_EQ(lattice.position_bits(), 8u);
}

TEST(ParticleCodecTest, RejectsBadLatticeAndHeatFields) {
  ParticleEncoder encoder = MakeEncoder(LatticeOptions(0.01, 5));
  smoke::v1::EncodedParticles key;
  SyntheticParticles p = MakeParticles(40, 3);
  ASSERT_THAT(encoder.Encode(p.input(), 3, true, &key), IsOk());
  struct Case {
    std::function<void(smoke::v1::EncodedParticles*)> mutate;
    absl::StatusCode code;
    const char* message;
  };
  const std::vector<Case> cases = {
      {[](auto* m) { m->set_steps_y(0); }, absl::StatusCode::kDataLoss, "steps: axis 1: 0"},
      {[](auto* m) { m->set_steps_x(256); }, absl::StatusCode::kDataLoss, "steps: axis 0: 256"},
      {[](auto* m) { m->set_heat_bits(9); }, absl::StatusCode::kDataLoss, "heat_bits: 9"},
      // Coarser steps than the payload's positions, fewer heat bits than its heat values.
      {[](auto* m) { m->set_steps_x(1); }, absl::StatusCode::kDataLoss, "beyond the quantisation steps"},
      {[](auto* m) { m->set_heat_bits(1); }, absl::StatusCode::kDataLoss, "exceeds 1"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    smoke::v1::EncodedParticles msg = key;
    cases[i].mutate(&msg);
    ParticleDecoder decoder;
    DecodedParticles d;
    EXPECT_THAT(decoder.Decode(msg, &d), StatusIs(cases[i].code, cases[i].message)) << "case " << i;
    EXPECT_FALSE(decoder.has_keyframe());
  }
  // A delta whose steps or heat bits differ from its keyframe's.
  smoke::v1::EncodedParticles delta;
  ASSERT_THAT(encoder.Encode(p.input(), 4, false, &delta), IsOk());
  for (int which = 0; which < 2; ++which) {
    ParticleDecoder decoder;
    DecodedParticles d;
    ASSERT_THAT(decoder.Decode(key, &d), IsOk());
    smoke::v1::EncodedParticles bad = delta;
    if (which == 0) bad.set_steps_z(bad.steps_z() + 1);
    if (which == 1) bad.set_heat_bits(6);
    EXPECT_THAT(decoder.Decode(bad, &d), StatusIs(absl::StatusCode::kDataLoss, "differ from its keyframe"));
    EXPECT_THAT(decoder.Decode(delta, &d), IsOk());
  }
  EXPECT_THAT(ParticleEncoder::Create(LatticeOptions(-1.0, 8)),
              StatusIs(absl::StatusCode::kInvalidArgument, "max_position_error_m"));
  EXPECT_THAT(ParticleEncoder::Create(LatticeOptions(0.01, 0)),
              StatusIs(absl::StatusCode::kInvalidArgument, "heat_bits: 0"));
  EXPECT_THAT(ParticleEncoder::Create(LatticeOptions(0.01, 9)),
              StatusIs(absl::StatusCode::kInvalidArgument, "heat_bits: 9"));
  ParticleEncoder fine = MakeEncoder(LatticeOptions(1e-7, 8));  // 2^25 steps over 4 m
  EXPECT_THAT(fine.Encode(p.input(), 0, true, &key),
              StatusIs(absl::StatusCode::kInvalidArgument, "needs more than 20 bits"));
}

TEST(ParticleCodecTest, WithoutIdsParticlesAreNumberedByKeyframeIndex) {
  ParticleEncoder with = MakeEncoder(Options(12));
  ParticleEncoder without = MakeEncoder(Options(12, 0, false));
  ParticleDecoder dw, dn;
  DecodedParticles a, b;
  SyntheticParticles p = MakeParticles(500, 3);
  size_t key_count = 0;
  for (int t = 0; t < 4; ++t) {
    smoke::v1::EncodedParticles mw, mn;
    ASSERT_THAT(with.Encode(p.input(), static_cast<uint64_t>(t), t == 0, &mw), IsOk());
    ASSERT_THAT(without.Encode(p.input(), static_cast<uint64_t>(t), t == 0, &mn), IsOk());
    EXPECT_FALSE(mn.has_ids());
    EXPECT_LT(mn.payload().size(), mw.payload().size());
    ASSERT_THAT(dw.Decode(mw, &a), IsOk());
    ASSERT_THAT(dn.Decode(mn, &b), IsOk());
    EXPECT_EQ(a.x, b.x);  // the same particles in the same order
    EXPECT_EQ(a.heat, b.heat);
    if (t == 0) key_count = b.size();
    // Kept ones carry their keyframe index (increasing), new ones follow from key_count.
    for (size_t i = 1; i < b.size(); ++i) EXPECT_LT(b.id[i - 1], b.id[i]);
    size_t kept = 0;
    while (kept < b.size() && b.id[kept] < key_count) ++kept;
    for (size_t i = kept; i < b.size(); ++i) EXPECT_EQ(b.id[i], key_count + (i - kept));
    if (t > 0) {  // births since the keyframe
      EXPECT_LT(kept, b.size());
    }
    Advance(&p, 0.01, 10, 5, static_cast<uint64_t>(t));
  }
}

TEST(ParticleCodecTest, BudgetSendsAStableWeightedSubset) {
  ParticleEncoder encoder = MakeEncoder(Options(10, 1000));
  ParticleDecoder decoder;
  DecodedParticles d;
  SyntheticParticles p = MakeParticles(5000, 9);
  std::set<uint32_t> previous;
  for (int t = 0; t < 6; ++t) {
    smoke::v1::EncodedParticles msg;
    ASSERT_THAT(encoder.Encode(p.input(), static_cast<uint64_t>(t), t % 3 == 0, &msg), IsOk());
    EXPECT_EQ(msg.count(), 1000u);
    EXPECT_EQ(msg.alive(), p.size());
    EXPECT_DOUBLE_EQ(msg.weight(), static_cast<double>(p.size()) / 1000.0);
    ASSERT_THAT(decoder.Decode(msg, &d), IsOk());
    // Exactly the 1000 smallest hashes.
    std::vector<std::pair<uint32_t, uint32_t>> by_hash;
    for (uint32_t id : p.id) by_hash.push_back({SubsetHash(id), id});
    std::sort(by_hash.begin(), by_hash.end());
    std::set<uint32_t> expected;
    for (size_t i = 0; i < 1000; ++i) expected.insert(by_hash[i].second);
    ExpectMatches(d, p, false, expected);
    if (!previous.empty()) {
      size_t stayed = 0;
      for (uint32_t id : expected) stayed += previous.count(id);
      EXPECT_GE(stayed, 960u) << "t=" << t;  // ~10 pushed out by births, ~8 die per frame
    }
    previous = expected;
    Advance(&p, 0.01, 50, 40, static_cast<uint64_t>(t));
  }
}

TEST(ParticleCodecTest, DeltasOfSlowParticlesAreMuchSmallerThanKeyframes) {
  ParticleEncoder encoder = MakeEncoder(Options(8));
  SyntheticParticles p = MakeParticles(10000, 5);
  smoke::v1::EncodedParticles key, delta;
  ASSERT_THAT(encoder.Encode(p.input(), 0, true, &key), IsOk());
  Advance(&p, 0.01, 20, 20, 1);
  ASSERT_THAT(encoder.Encode(p.input(), 1, false, &delta), IsOk());
  EXPECT_FALSE(delta.keyframe());
  EXPECT_EQ(delta.keyframe_count(), 10000u);
  EXPECT_LT(delta.payload().size() * 2, key.payload().size());
}

TEST(ParticleCodecTest, MissedFramesStillDecode) {
  ParticleEncoder encoder = MakeEncoder(Options(16, 700));
  SyntheticParticles p = MakeParticles(1500, 11);
  std::vector<smoke::v1::EncodedParticles> msgs;
  std::vector<SyntheticParticles> states;
  for (int t = 0; t < 10; ++t) {
    msgs.emplace_back();
    states.push_back(p);
    ASSERT_THAT(encoder.Encode(p.input(true), 1000 + static_cast<uint64_t>(t), t % 5 == 0, &msgs.back()), IsOk());
    Advance(&p, 0.05, 25, 15, static_cast<uint64_t>(t));
  }
  ParticleDecoder all, sparse;
  DecodedParticles a, s;
  for (size_t t = 0; t < msgs.size(); ++t) {
    ASSERT_THAT(all.Decode(msgs[t], &a), IsOk());
    if (t % 5 == 0 || t == 3 || t == 9) {
      ASSERT_THAT(sparse.Decode(msgs[t], &s), IsOk()) << t;
      EXPECT_EQ(s.x, a.x);
      EXPECT_EQ(s.id, a.id);
      EXPECT_EQ(s.soot_kg, a.soot_kg);
      EXPECT_EQ(s.weight, a.weight);
    }
  }
}

TEST(ParticleCodecTest, DeltaWithoutItsKeyframeIsFailedPrecondition) {
  ParticleEncoder encoder = MakeEncoder(Options(16));
  SyntheticParticles p = MakeParticles(100, 1);
  smoke::v1::EncodedParticles k7, d8, k9;
  ASSERT_THAT(encoder.Encode(p.input(), 7, true, &k7), IsOk());
  ASSERT_THAT(encoder.Encode(p.input(), 8, false, &d8), IsOk());
  ASSERT_THAT(encoder.Encode(p.input(), 9, true, &k9), IsOk());
  ParticleDecoder decoder;
  DecodedParticles d;
  EXPECT_THAT(decoder.Decode(d8, &d),
              StatusIs(absl::StatusCode::kFailedPrecondition,
                       "needs the keyframe of tick 7; this decoder holds no keyframe"));
  ASSERT_THAT(decoder.Decode(k9, &d), IsOk());
  EXPECT_THAT(decoder.Decode(d8, &d),
              StatusIs(absl::StatusCode::kFailedPrecondition, "holds the keyframe of tick 9"));
}

TEST(ParticleCodecTest, ChangedBoundsOrSootForceAKeyframe) {
  ParticleEncoder encoder = MakeEncoder(Options(16));
  SyntheticParticles p = MakeParticles(100, 1);
  smoke::v1::EncodedParticles msg;
  ASSERT_THAT(encoder.Encode(p.input(), 0, false, &msg), IsOk());
  EXPECT_TRUE(msg.keyframe());
  ASSERT_THAT(encoder.Encode(p.input(), 1, false, &msg), IsOk());
  EXPECT_FALSE(msg.keyframe());
  EXPECT_TRUE(encoder.NeedsKeyframe(p.input(true)));
  ASSERT_THAT(encoder.Encode(p.input(true), 2, false, &msg), IsOk());
  EXPECT_TRUE(msg.keyframe());
  p.bounds.max_m[1] = 3.5;
  ASSERT_THAT(encoder.Encode(p.input(true), 3, false, &msg), IsOk());
  EXPECT_TRUE(msg.keyframe());
}

TEST(ParticleCodecTest, PositionsOutsideTheBoundsAndNansAreClamped) {
  SyntheticParticles p = MakeParticles(4, 1);
  p.x = {-1.0f, 9.0f, std::numeric_limits<float>::quiet_NaN(), 2.0f};
  p.heat = {-0.5f, 2.0f, std::numeric_limits<float>::quiet_NaN(), 0.5f};
  ParticleEncoder encoder = MakeEncoder(Options(12));
  smoke::v1::EncodedParticles msg;
  ASSERT_THAT(encoder.Encode(p.input(), 0, true, &msg), IsOk());
  ParticleDecoder decoder;
  DecodedParticles d;
  ASSERT_THAT(decoder.Decode(msg, &d), IsOk());
  std::unordered_map<uint32_t, size_t> at;
  for (size_t i = 0; i < d.size(); ++i) at[d.id[i]] = i;
  EXPECT_EQ(d.x[at[p.id[0]]], 0.0f);
  EXPECT_EQ(d.x[at[p.id[1]]], 4.0f);
  EXPECT_EQ(d.x[at[p.id[2]]], 0.0f);
  EXPECT_EQ(d.heat[at[p.id[0]]], 0.0f);
  EXPECT_EQ(d.heat[at[p.id[1]]], 1.0f);
  EXPECT_EQ(d.heat[at[p.id[2]]], 0.0f);
  EXPECT_NEAR(d.heat[at[p.id[3]]], 0.5f, 1.0 / 510.0 + 1e-6);  // 127.5 rounds to 128
}

TEST(ParticleCodecTest, EmptyBatchesAndDuplicateIdsRoundTrip) {
  ParticleEncoder encoder = MakeEncoder(Options(16));
  ParticleDecoder decoder;
  DecodedParticles d;
  smoke::v1::EncodedParticles msg;
  SyntheticParticles none = MakeParticles(0, 1);
  ASSERT_THAT(encoder.Encode(none.input(), 0, true, &msg), IsOk());
  ASSERT_THAT(decoder.Decode(msg, &d), IsOk());
  EXPECT_EQ(d.size(), 0u);
  EXPECT_EQ(d.weight, 1.0);
  SyntheticParticles dup = MakeParticles(50, 2);
  for (uint32_t& id : dup.id) id %= 7;  // not what a simulation sends, but must not break
  ASSERT_THAT(encoder.Encode(dup.input(), 1, true, &msg), IsOk());
  ASSERT_THAT(decoder.Decode(msg, &d), IsOk());
  ASSERT_THAT(encoder.Encode(dup.input(), 2, false, &msg), IsOk());
  ASSERT_THAT(decoder.Decode(msg, &d), IsOk());
  EXPECT_EQ(d.size(), 50u);
  std::multiset<float> want(dup.heat.begin(), dup.heat.end()), got;
  for (float h : d.heat) got.insert(h);
  EXPECT_EQ(got.size(), want.size());
}

TEST(ParticleCodecTest, OutputIsDeterministic) {
  ParticleEncoder a = MakeEncoder(Options(10, 300));
  ParticleEncoder b = MakeEncoder(Options(10, 300));
  SyntheticParticles p = MakeParticles(1000, 4);
  for (int t = 0; t < 4; ++t) {
    smoke::v1::EncodedParticles ma, mb;
    ASSERT_THAT(a.Encode(p.input(true), static_cast<uint64_t>(t), t == 0, &ma), IsOk());
    ASSERT_THAT(b.Encode(p.input(true), static_cast<uint64_t>(t), t == 0, &mb), IsOk());
    EXPECT_EQ(ma.SerializeAsString(), mb.SerializeAsString());
    Advance(&p, 0.02, 5, 5, static_cast<uint64_t>(t));
  }
}

// ---------------------------------------------------------------------------------------------
// Hostile input.

TEST(ParticleCodecTest, EncoderRejectsBadInputAndOptions) {
  EXPECT_THAT(ParticleEncoder::Create(Options(3)),
              StatusIs(absl::StatusCode::kInvalidArgument, "position_bits: 3"));
  EXPECT_THAT(ParticleEncoder::Create(Options(21)),
              StatusIs(absl::StatusCode::kInvalidArgument, "position_bits: 21"));
  EXPECT_THAT(ParticleEncoder::Create(Options(16, size_t{1} << 30)),
              StatusIs(absl::StatusCode::kInvalidArgument, "budget"));
  ParticleEncoder encoder = MakeEncoder(Options(16));
  smoke::v1::EncodedParticles msg;
  SyntheticParticles p = MakeParticles(10, 1);
  ParticleInput in = p.input();
  in.heat = in.heat.subspan(1);
  EXPECT_THAT(encoder.Encode(in, 0, true, &msg),
              StatusIs(absl::StatusCode::kInvalidArgument, "arrays differ in length (x 10, y 10, z 10, heat 9"));
  in = p.input();
  in.bounds.max_m[2] = in.bounds.min_m[2];
  EXPECT_THAT(encoder.Encode(in, 0, true, &msg), StatusIs(absl::StatusCode::kInvalidArgument, "particles.bounds"));
  in = p.input();
  in.bounds.min_m[0] = -2e6;  // dequantised positions would leave float range before long
  EXPECT_THAT(encoder.Encode(in, 0, true, &msg), StatusIs(absl::StatusCode::kInvalidArgument, "particles.bounds"));
}

smoke::v1::EncodedParticles AKeyframe(int bits = 16) {
  ParticleEncoder encoder = MakeEncoder(Options(bits));
  smoke::v1::EncodedParticles msg;
  EXPECT_THAT(encoder.Encode(MakeParticles(20, 1).input(), 3, true, &msg), IsOk());
  return msg;
}

TEST(ParticleCodecTest, RejectsBadFields) {
  struct Case {
    std::function<void(smoke::v1::EncodedParticles*)> mutate;
    absl::StatusCode code;
    const char* message;
  };
  const std::vector<Case> cases = {
      {[](auto* m) { m->set_format_version(0); }, absl::StatusCode::kUnimplemented, "format_version: 0"},
      {[](auto* m) { m->clear_bounds(); }, absl::StatusCode::kDataLoss, "particles.bounds"},
      {[](auto* m) { m->mutable_bounds()->mutable_min_m()->set_y(INFINITY); }, absl::StatusCode::kDataLoss, "particles.bounds"},
      {[](auto* m) { m->mutable_bounds()->mutable_min_m()->set_x(-1e300); }, absl::StatusCode::kDataLoss, "within +-1e6 m"},
      {[](auto* m) { m->set_position_bits(3); }, absl::StatusCode::kDataLoss, "position_bits: 3"},
      {[](auto* m) { m->set_position_bits(64); }, absl::StatusCode::kDataLoss, "position_bits: 64"},
      {[](auto* m) { m->set_max_position_error_m(NAN); }, absl::StatusCode::kDataLoss, "max_position_error_m"},
      {[](auto* m) { m->set_weight(-1); }, absl::StatusCode::kDataLoss, "particles.weight"},
      {[](auto* m) { m->set_count(1u << 30); }, absl::StatusCode::kResourceExhausted, "particles.count"},
      {[](auto* m) { m->set_count(21); }, absl::StatusCode::kDataLoss, "particles payload"},
      {[](auto* m) { m->set_count(19); }, absl::StatusCode::kDataLoss, "particles payload"},
      {[](auto* m) { m->set_has_soot(true); }, absl::StatusCode::kDataLoss, "truncated in the soot"},
      {[](auto* m) { m->set_has_ids(false); }, absl::StatusCode::kDataLoss, "trailing bytes"},
      {[](auto* m) { m->set_position_bits(4); }, absl::StatusCode::kDataLoss, "Morton code beyond 12 bits"},
      {[](auto* m) { m->clear_payload(); }, absl::StatusCode::kDataLoss, "particles payload: zstd: empty"},
      {[](auto* m) { m->set_payload(m->payload() + "x"); }, absl::StatusCode::kDataLoss, "after the zstd frame"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    smoke::v1::EncodedParticles msg = AKeyframe();
    cases[i].mutate(&msg);
    ParticleDecoder decoder;
    DecodedParticles d;
    EXPECT_THAT(decoder.Decode(msg, &d), StatusIs(cases[i].code, cases[i].message)) << "case " << i;
    EXPECT_FALSE(decoder.has_keyframe());
  }
}

TEST(ParticleCodecTest, RejectsDeltasThatDisagreeWithTheirKeyframe) {
  ParticleEncoder encoder = MakeEncoder(Options(16));
  SyntheticParticles p = MakeParticles(20, 1);
  smoke::v1::EncodedParticles key, delta;
  ASSERT_THAT(encoder.Encode(p.input(), 3, true, &key), IsOk());
  ASSERT_THAT(encoder.Encode(p.input(), 4, false, &delta), IsOk());
  const std::vector<std::pair<std::function<void(smoke::v1::EncodedParticles*)>, const char*>> cases = {
      {[](auto* m) { m->set_keyframe_count(21); }, "keyframe_count: 21, the keyframe of tick 3 has 20"},
      {[](auto* m) { m->set_position_bits(8); }, "differ from its keyframe (tick 3)"},
      {[](auto* m) { m->set_has_ids(false); }, "differ from its keyframe"},
      {[](auto* m) { m->mutable_bounds()->mutable_max_m()->set_x(5); }, "differ from its keyframe"},
      {[](auto* m) { m->set_count(5); }, "kept mask marks 20 particles, the batch has 5"},
  };
  for (const auto& [mutate, message] : cases) {
    ParticleDecoder decoder;
    DecodedParticles d;
    ASSERT_THAT(decoder.Decode(key, &d), IsOk());
    smoke::v1::EncodedParticles bad = delta;
    mutate(&bad);
    EXPECT_THAT(decoder.Decode(bad, &d), StatusIs(absl::StatusCode::kDataLoss, message));
    EXPECT_THAT(decoder.Decode(delta, &d), IsOk());  // the keyframe survives
  }
}

smoke::v1::EncodedParticles WithRaw(smoke::v1::EncodedParticles msg, const std::string& raw) {
  ZstdCompressor c;
  EXPECT_THAT(c.Compress(raw, msg.mutable_payload()), IsOk());
  return msg;
}

TEST(ParticleCodecTest, RejectsBadRawPayloads) {
  // Keyframes of 2 particles with ids, 4 bits per axis (Morton codes below 2^12).
  smoke::v1::EncodedParticles base = AKeyframe(4);
  base.set_count(2);
  auto raw = [](std::initializer_list<int> bytes) {
    std::string s;
    for (int b : bytes) s.push_back(static_cast<char>(b));
    return s;
  };
  const std::vector<std::pair<std::string, const char*>> cases = {
      {"", "truncated before the gap width"},
      {raw({9}), "gap width 9 exceeds 8"},
      {raw({2, 1, 2, 0}), "truncated in the Morton gaps"},
      {raw({1, 1, 2}), "truncated in the heat bytes"},
      {raw({2, 0x00, 0x00, 0x10, 0x00, 0, 0, 0, 0}), "particle 0: Morton code beyond 12 bits"},
      {raw({2, 0xff, 0x01, 0x0f, 0x00, 0, 0, 0, 0}), "particle 1: Morton code beyond 12 bits"},
      {raw({1, 1, 2, 0, 0}), "truncated before the ids"},
      {raw({1, 1, 2, 0, 0, 0xff, 0xff, 0xff, 0xff, 0x7f, 0}), "id base 34359738367"},
      {raw({1, 1, 2, 0, 0, 0, 5}), "width 5 out of range"},
      {raw({1, 1, 2, 0, 0, 0, 1, 7}), "truncated in the ids"},
      {raw({1, 1, 2, 0, 0, 0xff, 0xff, 0xff, 0xff, 0x0f, 1, 0, 1}), "particle 1: id beyond 2^32 - 1"},
      {raw({1, 1, 2, 0, 0, 0, 1, 7, 8, 99}), "1 trailing bytes"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    ParticleDecoder decoder;
    DecodedParticles d;
    EXPECT_THAT(decoder.Decode(WithRaw(base, cases[i].first), &d),
                StatusIs(absl::StatusCode::kDataLoss, cases[i].second)) << "case " << i;
  }
  ParticleDecoder decoder;
  DecodedParticles d;
  ASSERT_THAT(decoder.Decode(WithRaw(base, raw({1, 1, 2, 0, 0, 40, 1, 7, 8})), &d), IsOk());
  EXPECT_EQ(d.id, (std::vector<uint32_t>{47, 48}));
  EXPECT_EQ(d.x[0], 4.0f / 15.0f);  // Morton 1: qx = 1
  EXPECT_EQ(d.y[1], 3.0f / 15.0f);  // Morton 3: qx = qy = 1
}

TEST(ParticleCodecTest, OtherFormatsAreUnimplemented) {
  ParticleEncoder encoder = MakeEncoder(LatticeOptions(0.01, 5));
  SyntheticParticles p = MakeParticles(40, 3);
  smoke::v1::EncodedParticles key;
  ASSERT_THAT(encoder.Encode(p.input(), 3, true, &key), IsOk());
  for (uint32_t version : {0u, 1u, 2u, 4u}) {
    smoke::v1::EncodedParticles msg = key;
    msg.set_format_version(version);
    ParticleDecoder decoder;
    DecodedParticles d;
    EXPECT_THAT(decoder.Decode(msg, &d),
                StatusIs(absl::StatusCode::kUnimplemented,
                         absl::StrCat("particles.format_version: ", version,
                                      " is not supported (this decoder reads 3)")));
    EXPECT_FALSE(decoder.has_keyframe());
  }
}

TEST(ParticleCodecTest, RejectsBadRawDeltas) {
  ParticleEncoder encoder = MakeEncoder(Options(4));
  SyntheticParticles p = MakeParticles(3, 1);
  smoke::v1::EncodedParticles key, delta;
  ASSERT_THAT(encoder.Encode(p.input(), 0, true, &key), IsOk());
  ASSERT_THAT(encoder.Encode(p.input(), 1, false, &delta), IsOk());
  ParticleDecoder probe;
  DecodedParticles d;
  ASSERT_THAT(probe.Decode(key, &d), IsOk());
  auto raw = [](std::initializer_list<int> bytes) {
    std::string s;
    for (int b : bytes) s.push_back(static_cast<char>(b));
    return s;
  };
  // Keyframe of 3 particles; the delta keeps particle 0 only (count 1): the kept mask, the
  // residual modes, a joint byte per kept particle, the escaped particles' codes in the planes,
  // the heat changes as pair bytes, then the new particles.
  delta.set_count(1);
  const std::vector<std::pair<std::string, const char*>> cases = {
      {"", "truncated in the kept mask"},
      {raw({0x09}), "bits set beyond the keyframe's particles"},
      {raw({0x03}), "kept mask marks 2 particles, the batch has 1"},
      {raw({0x01, 4, 0, 0}), "residual width 4 exceeds 3"},
      {raw({0x01, 0x21, 0, 0}), "residual mode 2 is unknown"},
      {raw({0x01, 1, 0}), "truncated before the residual widths"},
      {raw({0x01, 0, 0, 0}), "truncated in the joint residuals"},
      {raw({0x01, 0, 0, 0, 216, 0, 0, 0, 0}), "joint residual byte 216 is not a code"},
      {raw({0x01, 1, 0, 0, 255}), "truncated in the residuals"},
      {raw({0x01, 0, 0, 0, 255}), "truncated or bad in the heat changes"},
      {raw({0x01, 0, 0, 0, 0, 225}), "truncated or bad in the heat changes"},
      {raw({0x01, 0, 0, 0, 0, 255, 3}), "truncated or bad in the heat changes"},
      {raw({0x01, 1, 0, 0, 255, 0x1f, 0}), "keyframe particle 0: position outside 4 bits"},
      {raw({0x01, 0x11, 0, 0, 255, 0x1f, 0}), "keyframe particle 0: position outside 4 bits"},
      {raw({0x01, 0, 0, 0, 0, 0}), "truncated before the gap width"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    ParticleDecoder fresh;
    ASSERT_THAT(fresh.Decode(key, &d), IsOk());
    EXPECT_THAT(fresh.Decode(WithRaw(delta, cases[i].first), &d),
                StatusIs(absl::StatusCode::kDataLoss, cases[i].second)) << "case " << i;
  }
  ParticleDecoder decoder;
  ASSERT_THAT(decoder.Decode(key, &d), IsOk());
  const float x0 = d.x[0];
  ASSERT_THAT(decoder.Decode(WithRaw(delta, raw({0x01, 0, 0, 0, 0, 0, 0, 0, 0})), &d), IsOk());
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d.x[0], x0);
  ASSERT_THAT(decoder.Decode(key, &d), IsOk());
  // Joint byte 1 + 6 (2 + 6 * 0): zigzag codes x 1, y 2, z 0, i.e. -1, +1, 0 steps.
  ASSERT_THAT(decoder.Decode(WithRaw(delta, raw({0x01, 0, 0, 0, 13, 0, 0, 0, 0})), &d), IsOk());
  ASSERT_EQ(d.size(), 1u);
  EXPECT_FLOAT_EQ(d.x[0], x0 - 4.0f / 15.0f);
  const float heat0 = d.heat[0];
  // The heat change as an escaped pair (code 2: +1 level of 255), then (3 - 1) = nothing else.
  ASSERT_THAT(decoder.Decode(WithRaw(delta, raw({0x01, 0, 0, 0, 0, 255, 2, 0, 0, 0, 0})), &d), IsOk());
  EXPECT_FLOAT_EQ(d.heat[0], heat0 + 1.0f / 255.0f);
}

TEST(ParticleCodecTest, CorruptedOrTruncatedPayloadsNeverDecodeToGarbage) {
  ParticleEncoder encoder = MakeEncoder(Options(10));
  SyntheticParticles p = MakeParticles(300, 1);
  smoke::v1::EncodedParticles key, delta;
  ASSERT_THAT(encoder.Encode(p.input(true), 0, true, &key), IsOk());
  Advance(&p, 0.02, 10, 10, 1);
  ASSERT_THAT(encoder.Encode(p.input(true), 1, false, &delta), IsOk());
  ParticleDecoder decoder;
  DecodedParticles good, d;
  ASSERT_THAT(decoder.Decode(key, &good), IsOk());
  ASSERT_THAT(decoder.Decode(delta, &good), IsOk());
  for (size_t i = 0; i < delta.payload().size(); ++i) {
    smoke::v1::EncodedParticles bad = delta;
    (*bad.mutable_payload())[i] = static_cast<char>(bad.payload()[i] ^ 0x44);
    const absl::Status s = decoder.Decode(bad, &d);
    if (s.ok()) {
      EXPECT_EQ(d.x, good.x) << i;
    } else {
      EXPECT_TRUE(absl::IsDataLoss(s) || absl::IsResourceExhausted(s)) << i << ": " << s;
    }
    smoke::v1::EncodedParticles cut = delta;
    cut.mutable_payload()->resize(i);
    EXPECT_THAT(decoder.Decode(cut, &d), StatusIs(absl::StatusCode::kDataLoss, "particles payload")) << i;
  }
  ASSERT_THAT(decoder.Decode(delta, &d), IsOk());
  EXPECT_EQ(d.x, good.x);
}

}  // namespace
}  // namespace smoke::codec
