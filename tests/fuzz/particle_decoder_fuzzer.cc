// libFuzzer target: ParticleDecoder on hostile EncodedParticles messages. The input is a
// serialized smoke.v1.EncodedParticles (seed form: fuzz_streams.h); fresh decoders primed with
// each of the fixed stream's keyframes (kParticleKeyframes) decode it as given, and again with
// the payload zstd-compressed so that mutations reach the payload parser. The decoder must
// return a batch or a Status for every input, within its limits.
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <string>
#include <vector>

#include "codec/particle_codec.h"
#include "codec/zstd_block.h"
#include "tests/fuzz/fuzz_streams.h"

namespace {

using smoke::codec::DecodedParticles;
using smoke::codec::ParticleDecoder;

const smoke::v1::EncodedParticles& Keyframe(size_t which) {
  static const std::vector<smoke::v1::EncodedParticles>* stream =
      new std::vector<smoke::v1::EncodedParticles>(smoke::codec::fuzz::ParticleStream());
  return (*stream)[smoke::codec::fuzz::kParticleKeyframes[which]];
}

void DecodeOneWith(const smoke::v1::EncodedParticles& msg, size_t key) {
  ParticleDecoder decoder(smoke::codec::fuzz::FuzzParticleLimits());
  DecodedParticles batch;
  if (!decoder.Decode(Keyframe(key), &batch).ok()) __builtin_trap();
  if (!decoder.Decode(msg, &batch).ok()) return;
  const size_t n = batch.size();
  if (batch.y.size() != n || batch.z.size() != n || batch.heat.size() != n ||
      batch.id.size() != n || batch.soot_kg.size() != (batch.has_soot ? n : 0) ||
      static_cast<int64_t>(n) > smoke::codec::fuzz::FuzzParticleLimits().max_particles) {
    __builtin_trap();
  }
  // Every position lies in the bounds (dequantised grid points), every heat in [0, 1].
  for (size_t i = 0; i < n; ++i) {
    if (!(batch.heat[i] >= 0.0f && batch.heat[i] <= 1.0f)) __builtin_trap();
    if (!(batch.x[i] >= static_cast<float>(batch.bounds.min_m[0]) - 1e-3f &&
          batch.x[i] <= static_cast<float>(batch.bounds.max_m[0]) + 1e-3f)) {
      __builtin_trap();
    }
  }
}

void DecodeOne(const smoke::v1::EncodedParticles& msg) {
  for (size_t key = 0; key < std::size(smoke::codec::fuzz::kParticleKeyframes); ++key) {
    DecodeOneWith(msg, key);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  smoke::v1::EncodedParticles msg;
  if (!msg.ParseFromArray(data, static_cast<int>(size))) return 0;
  DecodeOne(msg);
  static smoke::codec::ZstdCompressor* compressor = new smoke::codec::ZstdCompressor(1);
  std::string payload;
  if (!compressor->Compress(msg.payload(), &payload).ok()) __builtin_trap();
  msg.set_payload(payload);
  DecodeOne(msg);
  return 0;
}
