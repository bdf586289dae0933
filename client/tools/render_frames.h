// Render wiring of smoke-client: decoded frames to PNG files through the render library
// (client/render/scene_renderer.h), for `replay --render_dir` and the live `render` subcommand.
//
//   absl::StatusOr<std::unique_ptr<FramePngWriter>> png = FramePngWriter::Create(settings, dir);
//   absl::StatusOr<std::string> path = (*png)->Write(decoded_frame, room_size_m);
//   // DIR/frame_00001234.png (the frame's tick)
//
// The camera is render::DefaultCamera of the room (a corner view of the whole room). The room
// size comes from the room's RoomInfo (GetRoom, or a recording's header), else from the grid's
// dimensions times its cell size (RoomSizeOf).
//
// Errors: Create is InvalidArgument for bad settings, Unavailable without EGL / GLES 3.1, and
// Internal / PermissionDenied when the directory cannot be created. Write as SceneRenderer::Render
// and WritePng. RunRender as RoomReplica (permanent stream errors) plus the above.
// Thread-safety: thread-compatible; RunRender blocks the calling thread.
#ifndef SMOKE_CLIENT_TOOLS_RENDER_FRAMES_H_
#define SMOKE_CLIENT_TOOLS_RENDER_FRAMES_H_

#include <array>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "client/connection.h"
#include "client/reconnect_backoff.h"
#include "client/render/scene_renderer.h"
#include "codec/frame_codec.h"
#include "smoke/v1/service.pb.h"

namespace smoke::client {

// The room's interior size in metres: RoomInfo.size_m when set, else the frame's grid
// (nx, ny, nz times cell_size_m). InvalidArgument when neither is known.
absl::StatusOr<std::array<float, 3>> RoomSizeOf(const smoke::v1::RoomInfo& info,
                                                const codec::DecodedFrame& frame);

class FramePngWriter {
 public:
  static absl::StatusOr<std::unique_ptr<FramePngWriter>> Create(
      const render::RenderSettings& settings, const std::string& dir);

  // Renders `frame` (its grid and particles, whichever it has) and writes
  // DIR/frame_<tick, 8 digits>.png; returns the path.
  absl::StatusOr<std::string> Write(const codec::DecodedFrame& frame,
                                    const std::array<float, 3>& room_size_m);

 private:
  FramePngWriter(std::unique_ptr<render::SceneRenderer> renderer, std::string dir)
      : renderer_(std::move(renderer)), dir_(std::move(dir)) {}
  std::unique_ptr<render::SceneRenderer> renderer_;
  std::string dir_;
};

struct LiveRenderOptions {
  smoke::v1::SubscribeRequest request;
  ReconnectPolicy reconnect;
  std::string out_dir;
  render::RenderSettings settings;
  uint64_t frames = 10;  // PNGs to write, >= 1
  uint64_t every = 1;  // render a decoded frame when at least this many arrived since the last
  absl::Duration duration = absl::ZeroDuration();  // wall time limit; zero: none
};

absl::Status RunRender(const Connection& connection, const LiveRenderOptions& options,
                       const std::atomic<bool>& interrupted, std::FILE* out);

}  // namespace smoke::client

#endif  // SMOKE_CLIENT_TOOLS_RENDER_FRAMES_H_
