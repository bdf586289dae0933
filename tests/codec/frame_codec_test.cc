#include "codec/frame_codec.h"

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "smoke/v1/service.pb.h"
#include "tests/codec/codec_test_data.h"
#include "tests/support/status_matchers.h"

namespace smoke::codec {
namespace {

using ::smoke::codec::testing::Advance;
using ::smoke::codec::testing::AsFloats;
using ::smoke::codec::testing::MakeGrid;
using ::smoke::codec::testing::MakeParticles;
using ::smoke::codec::testing::SyntheticGrid;
using ::smoke::codec::testing::SyntheticParticles;
using ::smoke::testing::IsOk;
using ::smoke::testing::StatusIs;

smoke::v1::FrameMetrics Metrics(double layer) {
  smoke::v1::FrameMetrics m;
  m.set_layer_height_m(layer);
  smoke::v1::ProbeReading* probe = m.add_probes();
  probe->set_name("head_loc1");
  probe->set_particles_per_cell(3.5);
  probe->set_visibility_m(4.25);
  probe->set_soot_kg_m3(1e-4);
  smoke::v1::FireReading* fire = m.add_fires();
  fire->set_name("burner");
  fire->set_burning(true);
  fire->set_hrr_kw(100.0);
  m.mutable_particles()->set_alive(1234);
  return m;
}

// (GCC 12 warns about designated initializers that leave members out, so inputs are built here.)
FrameInput Input(uint64_t tick, const GridInput* grid, const ParticleInput* particles = nullptr,
                 const smoke::v1::FrameMetrics* metrics = nullptr, absl::string_view room = "") {
  FrameInput in;
  in.room_id = room;
  in.tick = tick;
  in.time_s = 0.05 * static_cast<double>(tick);
  in.grid = grid;
  in.particles = particles;
  in.metrics = metrics;
  return in;
}

FrameEncoderOptions Options(int keyframe_interval) {
  FrameEncoderOptions o;
  o.keyframe_interval = keyframe_interval;
  return o;
}

// Encodes `n` frames, a step apart, and returns their serialized bytes.
std::vector<std::string> EncodeFrames(FrameEncoder* encoder, int n, std::vector<int> force = {}) {
  std::vector<std::string> out;
  SyntheticParticles p = MakeParticles(800, 1);
  for (int t = 0; t < n; ++t) {
    for (int f : force) {
      if (f == t) encoder->ForceKeyframe();
    }
    const SyntheticGrid g = MakeGrid(17, 12, 9, t, 3);
    const GridInput gi = g.input();
    const ParticleInput pi = p.input();
    const smoke::v1::FrameMetrics m = Metrics(1.0 + t);
    smoke::v1::Frame frame;
    EXPECT_THAT(encoder->Encode(Input(10 * static_cast<uint64_t>(t), &gi, &pi, &m, "room-a"), &frame),
                IsOk());
    out.push_back(frame.SerializeAsString());
    Advance(&p, 0.01, 5, 5, static_cast<uint64_t>(t));
  }
  return out;
}

FrameEncoder MakeEncoder(const FrameEncoderOptions& options) {
  absl::StatusOr<FrameEncoder> e = FrameEncoder::Create(options);
  EXPECT_THAT(e, IsOk());
  return std::move(*e);
}

TEST(FrameCodecTest, KeyframeScheduleAndRoundTrip) {
  FrameEncoder encoder = MakeEncoder(Options(4));
  const std::vector<std::string> frames = EncodeFrames(&encoder, 10, {6});
  FrameDecoder decoder;
  DecodedFrame d;
  const std::vector<bool> keyframes = {true, false, false, false, true, false, true, false, false, false};
  for (size_t t = 0; t < frames.size(); ++t) {
    ASSERT_THAT(decoder.Decode(frames[t], &d), IsOk()) << t;
    EXPECT_EQ(d.keyframe, keyframes[t]) << t;
    EXPECT_EQ(d.room_id, "room-a");
    EXPECT_EQ(d.tick, 10 * t);
    EXPECT_DOUBLE_EQ(d.time_s, 0.5 * static_cast<double>(t));  // tick 10 t, 0.05 s each
    ASSERT_TRUE(d.has_grid);
    ASSERT_TRUE(d.has_particles);
    EXPECT_EQ(d.grid.values, AsFloats(MakeGrid(17, 12, 9, static_cast<int>(t), 3).counts));  // max < 255
    EXPECT_EQ(d.particles.size(), 800u);
    EXPECT_DOUBLE_EQ(d.metrics.layer_height_m(), 1.0 + static_cast<double>(t));
    ASSERT_EQ(d.metrics.probes_size(), 1);
    EXPECT_EQ(d.metrics.probes(0).visibility_m(), 4.25);
    EXPECT_EQ(d.metrics.fires(0).hrr_kw(), 100.0);
  }
}

TEST(FrameCodecTest, AClientJoiningMidStreamWaitsForTheNextKeyframe) {
  FrameEncoder encoder = MakeEncoder(Options(5));
  const std::vector<std::string> frames = EncodeFrames(&encoder, 7);
  FrameDecoder late;
  DecodedFrame d;
  EXPECT_THAT(late.Decode(frames[2], &d),
              StatusIs(absl::StatusCode::kFailedPrecondition, "grid: the delta needs the keyframe of tick 0"));
  ASSERT_THAT(late.Decode(frames[5], &d), IsOk());
  EXPECT_TRUE(d.keyframe);
  ASSERT_THAT(late.Decode(frames[6], &d), IsOk());
}

TEST(FrameCodecTest, PartsAreOptional) {
  FrameEncoder encoder = MakeEncoder(Options(10));
  smoke::v1::Frame frame;
  ASSERT_THAT(encoder.Encode(Input(1, nullptr), &frame), IsOk());
  FrameDecoder decoder;
  DecodedFrame d;
  ASSERT_THAT(decoder.Decode(frame.SerializeAsString(), &d), IsOk());
  EXPECT_FALSE(d.has_grid);
  EXPECT_FALSE(d.has_particles);
}

TEST(FrameCodecTest, FailedEncodeMakesTheNextFrameAKeyframe) {
  FrameEncoder encoder = MakeEncoder(Options(100));
  const SyntheticGrid g = MakeGrid(8, 8, 8, 0, 1);
  GridInput gi = g.input();
  smoke::v1::Frame frame;
  ASSERT_THAT(encoder.Encode(Input(0, &gi), &frame), IsOk());
  ASSERT_THAT(encoder.Encode(Input(1, &gi), &frame), IsOk());
  EXPECT_FALSE(frame.keyframe());
  GridInput bad = gi;
  bad.counts = bad.counts.subspan(3);
  EXPECT_THAT(encoder.Encode(Input(2, &bad), &frame), StatusIs(absl::StatusCode::kInvalidArgument, "grid.counts"));
  ASSERT_THAT(encoder.Encode(Input(3, &gi), &frame), IsOk());
  EXPECT_TRUE(frame.keyframe());
}

TEST(FrameCodecTest, RejectsBadOptionsAndBytes) {
  EXPECT_THAT(FrameEncoder::Create(Options(0)),
              StatusIs(absl::StatusCode::kInvalidArgument, "keyframe_interval"));
  FrameEncoderOptions bad_lod;
  bad_lod.grid.lod = 9;
  EXPECT_THAT(FrameEncoder::Create(bad_lod), StatusIs(absl::StatusCode::kInvalidArgument, "lod"));
  FrameDecoder decoder;
  DecodedFrame d;
  EXPECT_THAT(decoder.Decode(std::string("\xff\xff\xff", 3), &d),
              StatusIs(absl::StatusCode::kDataLoss, "do not parse as a smoke.v1.Frame"));
  FrameDecoderLimits limits;
  limits.max_frame_bytes = 16;
  FrameDecoder tiny(limits);
  EXPECT_THAT(tiny.Decode(std::string(17, '\0'), &d),
              StatusIs(absl::StatusCode::kResourceExhausted, "17 bytes exceed this decoder's limit of 16"));
  FrameEncoder encoder = MakeEncoder(Options(10));
  const std::vector<std::string> frames = EncodeFrames(&encoder, 1);
  smoke::v1::Frame frame;
  ASSERT_TRUE(frame.ParseFromString(frames[0]));
  frame.set_keyframe(false);
  EXPECT_THAT(decoder.Decode(frame, &d),
              StatusIs(absl::StatusCode::kDataLoss, "frame.keyframe: false but grid.keyframe is true"));
  frame.set_keyframe(true);
  frame.mutable_particles()->set_keyframe(false);
  EXPECT_THAT(decoder.Decode(frame, &d),
              StatusIs(absl::StatusCode::kDataLoss, "but particles.keyframe is false"));
}

TEST(FrameCodecTest, TruncatedFramesNeverCrash) {
  FrameEncoder encoder = MakeEncoder(Options(10));
  const std::vector<std::string> frames = EncodeFrames(&encoder, 2);
  for (size_t n = 0; n < frames[0].size(); n += 7) {
    FrameDecoder decoder;
    DecodedFrame d;
    const absl::Status s = decoder.Decode(frames[0].substr(0, n), &d);
    // A prefix can parse (proto fields are optional) but then a part fails or is absent.
    if (s.ok()) {
      EXPECT_TRUE(!d.has_grid || !d.has_particles || d.particles.size() == 800u);
    } else {
      EXPECT_TRUE(absl::IsDataLoss(s) || absl::IsUnimplemented(s) || absl::IsResourceExhausted(s) ||
                  absl::IsFailedPrecondition(s)) << n << ": " << s;
    }
  }
}

TEST(FrameCodecTest, SubscribeEnvelopeIsTheSubscribeResponseOfService) {
  // Real frames (kilobytes: a multi-byte length), an empty one and a tiny one.
  FrameEncoder encoder = MakeEncoder(Options(10));
  std::vector<std::string> frames = EncodeFrames(&encoder, 2);
  frames.push_back("");
  smoke::v1::Frame small;
  small.set_room_id("r");
  small.set_tick(7);
  frames.push_back(small.SerializeAsString());
  const int64_t kTimes[] = {0, 1, 1766347200123456, std::numeric_limits<int64_t>::max(), -5};
  const uint64_t kDropped[] = {0, 1, 127, 128, std::numeric_limits<uint64_t>::max()};
  for (const std::string& bytes : frames) {
    for (int64_t time_us : kTimes) {
      for (uint64_t dropped : kDropped) {
        const SubscribeEnvelope e = EncodeSubscribeEnvelope(bytes.size(), time_us, dropped);
        const std::string wire = e.header + bytes + e.trailer;
        // What protobuf makes of it (service.proto's SubscribeResponse)...
        smoke::v1::SubscribeResponse parsed;
        ASSERT_TRUE(parsed.ParseFromString(wire)) << bytes.size() << " " << time_us;
        EXPECT_TRUE(parsed.has_frame());
        EXPECT_EQ(parsed.frame().SerializeAsString(), bytes);
        EXPECT_EQ(parsed.tick_time_unix_us(), time_us);
        EXPECT_EQ(parsed.dropped_frames(), dropped);
        // ... and what it writes for the same message, byte for byte.
        smoke::v1::SubscribeResponse expected;
        ASSERT_TRUE(expected.mutable_frame()->ParseFromString(bytes));
        expected.set_tick_time_unix_us(time_us);
        expected.set_dropped_frames(dropped);
        EXPECT_EQ(wire, expected.SerializeAsString()) << bytes.size() << " " << time_us;
      }
    }
  }
}

}  // namespace
}  // namespace smoke::codec
