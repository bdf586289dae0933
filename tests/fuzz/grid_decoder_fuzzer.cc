// libFuzzer target: GridDecoder on hostile EncodedGrid messages. The input is a serialized
// smoke.v1.EncodedGrid (seed form: fuzz_streams.h); a fresh decoder primed with the fixed
// stream's keyframe decodes it as given, and again with the payload zstd-compressed so that
// mutations reach the payload parser. Any crash, sanitizer report or broken invariant is a bug:
// the decoder must return a grid or a Status for every input.
#include <cstddef>
#include <cstdint>
#include <string>

#include "codec/grid_codec.h"
#include "codec/zstd_block.h"
#include "tests/fuzz/fuzz_streams.h"

namespace {

using smoke::codec::DecodedGrid;
using smoke::codec::GridDecoder;

const smoke::v1::EncodedGrid& Keyframe() {
  static const smoke::v1::EncodedGrid* key =
      new smoke::v1::EncodedGrid(smoke::codec::fuzz::GridStream()[0]);
  return *key;
}

void DecodeOne(const smoke::v1::EncodedGrid& msg) {
  GridDecoder decoder(smoke::codec::fuzz::FuzzGridLimits());
  DecodedGrid grid;
  if (!decoder.Decode(Keyframe(), &grid).ok()) __builtin_trap();
  if (!decoder.Decode(msg, &grid).ok()) return;
  // A decoded grid is consistent with its geometry and the limits.
  if (static_cast<int64_t>(grid.values.size()) != grid.geometry.coded_cells()) __builtin_trap();
  if (grid.geometry.coded_cells() > smoke::codec::fuzz::FuzzGridLimits().max_grid_cells) __builtin_trap();
  volatile float sink = grid.values.empty() ? 0.0f : grid.Density(0, 0, 0);
  (void)sink;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  smoke::v1::EncodedGrid msg;
  if (!msg.ParseFromArray(data, static_cast<int>(size))) return 0;
  DecodeOne(msg);
  static smoke::codec::ZstdCompressor* compressor = new smoke::codec::ZstdCompressor(1);
  std::string payload;
  if (!compressor->Compress(msg.payload(), &payload).ok()) __builtin_trap();
  msg.set_payload(payload);
  DecodeOne(msg);
  return 0;
}
