// smoke-client replay: decodes a recording (client/frame_recording.h) as a live client would and
// prints what it held: frames, simulated and wall duration, kbit/s, decode failures, and a table
// of layer height, particles and each probe's visibility over simulated time; with a render
// directory it also renders frames to PNG (render_frames.h) over the building the recording's
// header describes, its openings as they stood when the recording began.
//
// Errors: the reader's (NotFound, InvalidArgument for a file that is not a recording,
// Unimplemented, ResourceExhausted, DataLoss with the frame index and byte offset), and the
// renderer's when rendering. Frames that do not decode are counted and reported, not fatal.
// Thread-safety: RunReplay blocks the calling thread.
#ifndef SMOKE_CLIENT_TOOLS_REPLAY_COMMAND_H_
#define SMOKE_CLIENT_TOOLS_REPLAY_COMMAND_H_

#include <cstdint>
#include <cstdio>
#include <string>

#include "absl/status/status.h"
#include "client/render/camera.h"
#include "client/render/scene_renderer.h"

namespace smoke::client {

struct ReplayOptions {
  std::string path;
  double table_every_s = 1.0;  // simulated seconds between table rows, > 0
  std::string render_dir;  // empty: no rendering
  render::RenderSettings render_settings;
  render::CameraChoice camera;  // unset parts: render::DefaultCamera
  uint64_t render_every = 1;  // render every Nth decoded frame, >= 1
  uint64_t render_frames = 0;  // most PNGs; 0: no limit
};

absl::Status RunReplay(const ReplayOptions& options, std::FILE* out);

}  // namespace smoke::client

#endif  // SMOKE_CLIENT_TOOLS_REPLAY_COMMAND_H_
