// The particle codec's kick prediction (ParticleInput::kick, rng/turbulent_kick.h): deltas of
// particles that move by the simulation's turbulent kick code only what the kick leaves, decode
// within the stated bound whichever frames a client missed, and bad kick fields are refused.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "codec/particle_codec.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "rng/counter_rng.h"
#include "rng/turbulent_kick.h"
#include "tests/codec/codec_test_data.h"
#include "tests/codec/particle_matches.h"
#include "tests/support/status_matchers.h"

namespace smoke::codec {
namespace {

using ::smoke::codec::testing::ExpectMatches;
using ::smoke::codec::testing::MakeParticles;
using ::smoke::codec::testing::SyntheticParticles;
using ::smoke::testing::IsOk;
using ::smoke::testing::StatusIs;

constexpr uint64_t kSeed = 42;
constexpr double kAmplitudeM = 0.055;  // sqrt(3) sqrt(2 D dt) at D = 0.005 m^2/s, dt 0.1 s

ParticleEncoderOptions LatticeOptions(bool ids = true) {
  ParticleEncoderOptions o;
  o.max_position_error_m = 0.0099;
  o.heat_bits = 5;
  o.include_ids = ids;
  return o;
}

// One move as a solver makes it: the kick of (kSeed, move, id) as the float the solvers add, and
// a small drift common to the neighbourhood, clamped to the room.
void Move(SyntheticParticles* p, uint64_t move) {
  const float amplitude = static_cast<float>(kAmplitudeM);
  for (size_t i = 0; i < p->size(); ++i) {
    float* pos[3] = {&p->x[i], &p->y[i], &p->z[i]};
    for (uint32_t a = 0; a < 3; ++a) {
      const float u = rng::UnitFloat(rng::CounterHash(kSeed, static_cast<uint32_t>(move),
                                                      rng::kKickStream, 3u * p->id[i] + a));
      const float drift = a == 1 ? 0.004f : 0.002f * std::sin(*pos[0]);
      *pos[a] = std::clamp(*pos[a] + amplitude * (2.0f * u - 1.0f) + drift,
                           static_cast<float>(p->bounds.min_m[a]),
                           static_cast<float>(p->bounds.max_m[a]));
    }
  }
}

ParticleInput WithKick(const SyntheticParticles& p, uint64_t moves, bool kick = true) {
  ParticleInput in = p.input();
  if (kick) {
    in.kick.seed = kSeed;
    in.kick.amplitude_m = static_cast<double>(static_cast<float>(kAmplitudeM));
    in.kick.moves = moves;
  }
  return in;
}

TEST(ParticleKickTest, DeltasCodeWhatTheKickLeavesWithinTheBound) {
  absl::StatusOr<ParticleEncoder> with = ParticleEncoder::Create(LatticeOptions());
  absl::StatusOr<ParticleEncoder> without = ParticleEncoder::Create(LatticeOptions());
  ASSERT_THAT(with, IsOk());
  ASSERT_THAT(without, IsOk());
  SyntheticParticles p = MakeParticles(3000, 5);
  ParticleDecoder decoder;
  DecodedParticles d;
  size_t with_bytes = 0, without_bytes = 0;
  smoke::v1::EncodedParticles a, b;
  for (uint64_t move = 100; move < 110; ++move) {
    const bool key = move == 100;
    ASSERT_THAT(with->Encode(WithKick(p, move), move, key, &a), IsOk());
    ASSERT_THAT(without->Encode(WithKick(p, move, false), move, key, &b), IsOk());
    EXPECT_EQ(a.keyframe(), key);
    EXPECT_EQ(a.moves(), move);
    EXPECT_EQ(a.kick_seed(), kSeed);
    EXPECT_GT(a.kick_amplitude_m(), 0.0);
    EXPECT_EQ(b.kick_amplitude_m(), 0.0);
    ASSERT_THAT(decoder.Decode(a, &d), IsOk()) << "move " << move;
    EXPECT_EQ(d.moves, move);
    ExpectMatches(d, p, /*with_soot=*/false);
    if (!key) {
      with_bytes += a.payload().size();
      without_bytes += b.payload().size();
    }
    Move(&p, move);
  }
  // Nine deltas 1..9 moves from the keyframe: a kick of +-5.5 cm a move on a 1.98 cm lattice
  // against a drift of a few millimetres.
  EXPECT_LT(static_cast<double>(with_bytes), 0.5 * static_cast<double>(without_bytes))
      << with_bytes << " B with the kick, " << without_bytes << " B without";
}

TEST(ParticleKickTest, MissedFramesDecodeTheSamePositions) {
  absl::StatusOr<ParticleEncoder> encoder = ParticleEncoder::Create(LatticeOptions());
  ASSERT_THAT(encoder, IsOk());
  SyntheticParticles p = MakeParticles(800, 9);
  std::vector<smoke::v1::EncodedParticles> msgs(12);
  for (uint64_t t = 0; t < msgs.size(); ++t) {
    ASSERT_THAT(encoder->Encode(WithKick(p, 7 + t), t, t % 6 == 0, &msgs[t]), IsOk());
    Move(&p, 7 + t);
  }
  ParticleDecoder every, sparse;
  DecodedParticles e, s;
  for (size_t t = 0; t < msgs.size(); ++t) {
    ASSERT_THAT(every.Decode(msgs[t], &e), IsOk()) << t;
    if (t % 6 == 0 || t == 4 || t == 11) {
      ASSERT_THAT(sparse.Decode(msgs[t], &s), IsOk()) << t;
      EXPECT_EQ(s.x, e.x) << t;
      EXPECT_EQ(s.y, e.y) << t;
      EXPECT_EQ(s.z, e.z) << t;
    }
  }
}

TEST(ParticleKickTest, WithoutIdsThereIsNoPrediction) {
  absl::StatusOr<ParticleEncoder> encoder = ParticleEncoder::Create(LatticeOptions(false));
  ASSERT_THAT(encoder, IsOk());
  SyntheticParticles p = MakeParticles(200, 4);
  smoke::v1::EncodedParticles key, delta;
  ASSERT_THAT(encoder->Encode(WithKick(p, 1), 1, true, &key), IsOk());
  Move(&p, 1);
  ASSERT_THAT(encoder->Encode(WithKick(p, 2), 2, false, &delta), IsOk());
  EXPECT_EQ(delta.kick_amplitude_m(), 0.0);
  ParticleDecoder decoder;
  DecodedParticles d;
  ASSERT_THAT(decoder.Decode(key, &d), IsOk());
  ASSERT_THAT(decoder.Decode(delta, &d), IsOk());
}

TEST(ParticleKickTest, EncoderRefusesABadAmplitude) {
  absl::StatusOr<ParticleEncoder> encoder = ParticleEncoder::Create(LatticeOptions());
  ASSERT_THAT(encoder, IsOk());
  SyntheticParticles p = MakeParticles(10, 1);
  smoke::v1::EncodedParticles msg;
  for (double bad : {-0.01, 1.5, std::numeric_limits<double>::quiet_NaN()}) {
    ParticleInput in = WithKick(p, 3);
    in.kick.amplitude_m = bad;
    EXPECT_THAT(encoder->Encode(in, 3, true, &msg),
                StatusIs(absl::StatusCode::kInvalidArgument, "particles.kick.amplitude_m"))
        << bad;
  }
}

TEST(ParticleKickTest, DecoderRefusesBadKickFieldsAndKeepsItsKeyframe) {
  absl::StatusOr<ParticleEncoder> encoder = ParticleEncoder::Create(LatticeOptions());
  ASSERT_THAT(encoder, IsOk());
  SyntheticParticles p = MakeParticles(300, 2);
  smoke::v1::EncodedParticles key, delta;
  ASSERT_THAT(encoder->Encode(WithKick(p, 50), 1, true, &key), IsOk());
  Move(&p, 50);
  ASSERT_THAT(encoder->Encode(WithKick(p, 51), 2, false, &delta), IsOk());
  struct Case {
    double amplitude_m;
    uint64_t moves;
    const char* message;
  };
  const std::vector<Case> cases = {
      {-1.0, 51, "kick_amplitude_m: -1"},
      {2.0, 51, "kick_amplitude_m: 2"},
      {std::numeric_limits<double>::infinity(), 51, "kick_amplitude_m: inf"},
      {delta.kick_amplitude_m(), 49, "particles.moves: 49 from the keyframe's 50"},
      {delta.kick_amplitude_m(), uint64_t{1} << 40, "over 16777216 draws"},
  };
  for (const Case& c : cases) {
    ParticleDecoder decoder;
    DecodedParticles d;
    ASSERT_THAT(decoder.Decode(key, &d), IsOk());
    smoke::v1::EncodedParticles bad = delta;
    bad.set_kick_amplitude_m(c.amplitude_m);
    bad.set_moves(c.moves);
    EXPECT_THAT(decoder.Decode(bad, &d), StatusIs(absl::StatusCode::kDataLoss, c.message));
    ASSERT_THAT(decoder.Decode(delta, &d), IsOk()) << c.message;
    ExpectMatches(d, p, /*with_soot=*/false);
  }
  // A keyframe with a bad amplitude is refused too.
  ParticleDecoder decoder;
  DecodedParticles d;
  smoke::v1::EncodedParticles bad_key = key;
  bad_key.set_kick_amplitude_m(-3.0);
  EXPECT_THAT(decoder.Decode(bad_key, &d), StatusIs(absl::StatusCode::kDataLoss, "kick_amplitude_m"));
  EXPECT_FALSE(decoder.has_keyframe());
}

}  // namespace
}  // namespace smoke::codec
