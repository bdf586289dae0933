// The deterministic encoded streams the fuzzers start from: each fuzzer primes a fresh decoder
// with the stream's keyframe and then decodes its input, so that mutated deltas reach the delta
// paths; make_fuzz_seeds writes the streams' messages as the seed corpora. Built from the
// synthetic inputs of the codec tests (tests/codec/codec_test_data.h) through the real encoders,
// so every seed is a frame the codec really produces.
//
// Seed formats (what each fuzzer parses its input as):
//   grid       a serialized smoke.v1.EncodedGrid whose payload is the *raw* (uncompressed)
//              payload; the fuzzer decodes it as given and again with the payload zstd-compressed,
//              so mutations reach the payload parser instead of stopping at zstd's checksum;
//   particles  the same for smoke.v1.EncodedParticles;
//   frame      a serialized smoke.v1.Frame exactly as sent (zstd payloads).
#ifndef SMOKE_TESTS_FUZZ_FUZZ_STREAMS_H_
#define SMOKE_TESTS_FUZZ_FUZZ_STREAMS_H_

#include <cstdlib>
#include <string>
#include <vector>

#include "codec/field_codec.h"
#include "codec/frame_codec.h"
#include "codec/grid_codec.h"
#include "codec/particle_codec.h"
#include "codec/zstd_block.h"
#include "tests/codec/codec_test_data.h"

namespace smoke::codec::fuzz {

// Limits the fuzzers decode with: small enough that no input makes a decode slow.
inline GridDecoderLimits FuzzGridLimits() {
  GridDecoderLimits l;
  l.max_grid_cells = int64_t{1} << 18;
  return l;
}
inline ParticleDecoderLimits FuzzParticleLimits() {
  ParticleDecoderLimits l;
  l.max_particles = int64_t{1} << 14;
  return l;
}
inline FrameDecoderLimits FuzzFrameLimits() {
  FrameDecoderLimits l;
  l.max_frame_bytes = size_t{1} << 20;
  l.grid = FuzzGridLimits();
  l.particles = FuzzParticleLimits();
  return l;
}

inline void Check(const absl::Status& s) {
  if (!s.ok()) std::abort();  // the fixed streams must encode
}

// Encoded grids: [0] the keyframe the grid fuzzer primes with, [1..] its deltas, then keyframes
// at other settings (levels of detail, region of interest, exact).
inline std::vector<smoke::v1::EncodedGrid> GridStream() {
  std::vector<smoke::v1::EncodedGrid> out;
  auto run = [&](GridEncoderOptions options, int frames) {
    absl::StatusOr<GridEncoder> e = GridEncoder::Create(options);
    Check(e.status());
    for (int t = 0; t < frames; ++t) {
      const testing::SyntheticGrid g = testing::MakeGrid(19, 13, 21, t, 1 + static_cast<uint64_t>(t));
      out.emplace_back();
      Check(e->Encode(g.input(), 5 + static_cast<uint64_t>(t), t == 0, &out.back()));
    }
  };
  run({}, 4);
  GridEncoderOptions o;
  o.lod = 1;
  run(o, 2);
  o.lod = 2;
  run(o, 1);
  o = {};
  o.roi_m = AxisBox{{0.3, 0.9, 0.0}, {1.6, 1.6, 1.1}};
  run(o, 2);
  o = {};
  o.max_error_fraction = 0.05;
  run(o, 2);
  return out;
}

// Encoded particle batches: [0] the keyframe the particle fuzzer primes with, [1..] its deltas
// (with births and deaths), then keyframes and deltas at other settings.
// The keyframes of ParticleStream() that the particle fuzzer primes its decoders with: the
// 10-bit stream's and the 1 cm lattice stream's, so that the deltas of both reach the parser.
inline constexpr size_t kParticleKeyframes[] = {0, 4};

inline std::vector<smoke::v1::EncodedParticles> ParticleStream() {
  std::vector<smoke::v1::EncodedParticles> out;
  auto run = [&](ParticleEncoderOptions options, bool soot, int frames) {
    absl::StatusOr<ParticleEncoder> e = ParticleEncoder::Create(options);
    Check(e.status());
    testing::SyntheticParticles p = testing::MakeParticles(200, 3);
    for (int t = 0; t < frames; ++t) {
      out.emplace_back();
      Check(e->Encode(p.input(soot), 7 + static_cast<uint64_t>(t), t == 0, &out.back()));
      testing::Advance(&p, 0.03, 6, 4, static_cast<uint64_t>(t));
    }
  };
  ParticleEncoderOptions o;
  o.position_bits = 10;
  run(o, /*soot=*/true, 4);
  // [4..7]: the 1 cm lattice and 5-bit heat (format 2 fields), with soot.
  ParticleEncoderOptions lattice;
  lattice.max_position_error_m = 0.01;
  lattice.heat_bits = 5;
  run(lattice, /*soot=*/true, 4);
  o.position_bits = 16;
  o.budget = 120;
  run(o, false, 2);
  o.position_bits = 4;
  o.budget = 0;
  o.include_ids = false;
  run(o, false, 2);
  return out;
}

// Serialized frames: [0] the keyframe the frame fuzzer primes with, [1..] its deltas.
inline std::vector<std::string> FrameStream() {
  FrameEncoderOptions options;
  options.keyframe_interval = 100;
  options.particles.max_position_error_m = 0.01;  // the bench_codec setting
  options.particles.heat_bits = 5;
  options.particles.budget = 150;
  absl::StatusOr<FrameEncoder> e = FrameEncoder::Create(options);
  Check(e.status());
  testing::SyntheticParticles p = testing::MakeParticles(300, 5);
  smoke::v1::FrameMetrics metrics;
  metrics.set_layer_height_m(1.25);
  metrics.add_probes()->set_name("head");
  std::vector<std::string> out;
  for (int t = 0; t < 4; ++t) {
    const testing::SyntheticGrid g = testing::MakeGrid(12, 9, 10, t, 2);
    const GridInput gi = g.input();
    ParticleInput pi = p.input();
    pi.kick = {7, 0.05, 40 + static_cast<uint64_t>(t)};  // deltas carry the kick's prediction
    // The soot and temperature fields (field_codec.h) from the grid's counts.
    std::vector<float> soot(g.counts.size()), temperature(g.counts.size());
    for (size_t c = 0; c < g.counts.size(); ++c) {
      soot[c] = 1e-5f * static_cast<float>(g.counts[c]);
      temperature[c] = 20.0f + 0.5f * static_cast<float>(g.counts[c]);
    }
    const FieldInput soot_in{g.nx, g.ny, g.nz, g.cell_size_m, soot};
    const FieldInput temperature_in{g.nx, g.ny, g.nz, g.cell_size_m, temperature};
    FrameInput in;
    in.room_id = "fuzz";
    in.tick = 100 + 2 * static_cast<uint64_t>(t);
    in.time_s = 0.1 * t;
    in.grid = &gi;
    in.particles = &pi;
    in.metrics = &metrics;
    in.soot_kg_m3 = &soot_in;
    in.temperature_c = t % 2 == 0 ? &temperature_in : nullptr;
    smoke::v1::Frame frame;
    Check(e->Encode(in, &frame));
    out.push_back(frame.SerializeAsString());
    testing::Advance(&p, 0.02, 5, 5, static_cast<uint64_t>(t));
  }
  return out;
}

// `msg` with its payload decompressed (the seed form of the grid and particle fuzzers).
template <typename Msg>
Msg WithRawPayload(Msg msg) {
  ZstdDecompressor d;
  std::string raw;
  Check(d.Decompress(msg.payload(), size_t{1} << 26, &raw));
  msg.set_payload(raw);
  return msg;
}

}  // namespace smoke::codec::fuzz

#endif  // SMOKE_TESTS_FUZZ_FUZZ_STREAMS_H_
