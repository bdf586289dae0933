// libFuzzer target: FrameDecoder::Decode on arbitrary bytes, exactly as a client receives them
// (protobuf parse, then zstd, then the part decoders). A fresh decoder primed with the fixed
// stream's keyframe decodes each input. It must return a frame or a Status for every input.
#include <cstddef>
#include <cstdint>
#include <string>

#include "absl/strings/string_view.h"
#include "codec/frame_codec.h"
#include "tests/fuzz/fuzz_streams.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string* key = new std::string(smoke::codec::fuzz::FrameStream()[0]);
  smoke::codec::FrameDecoder decoder(smoke::codec::fuzz::FuzzFrameLimits());
  smoke::codec::DecodedFrame frame;
  if (!decoder.Decode(*key, &frame).ok()) __builtin_trap();
  const absl::string_view bytes(reinterpret_cast<const char*>(data), size);
  if (!decoder.Decode(bytes, &frame).ok()) return 0;
  if (frame.has_grid &&
      static_cast<int64_t>(frame.grid.values.size()) != frame.grid.geometry.coded_cells()) {
    __builtin_trap();
  }
  if (frame.has_particles && frame.particles.id.size() != frame.particles.size()) __builtin_trap();
  return 0;
}
