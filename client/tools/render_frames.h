// Render wiring of smoke-client: decoded frames to PNG files through the render library
// (client/render/scene_renderer.h), for `replay --render_dir` and the live `render` subcommand.
//
//   absl::StatusOr<std::unique_ptr<FramePngWriter>> png =
//       FramePngWriter::Create(settings, dir, camera_choice);
//   RETURN_IF_ERROR((*png)->SetRoom(room_info));      // the building under every frame
//   absl::StatusOr<std::string> path = (*png)->Write(decoded_frame, room_size_m);
//   // DIR/frame_00001234.png (the frame's tick)
//
// The building comes from the room's RoomInfo (GetRoom once at the start, or a recording's
// header): its geometry, grid and opening states (render::BuildingMask); a RoomInfo without
// geometry (an older server) draws the room's box. The live command refreshes the opening states
// from GetRoomStatus before each image (frames do not carry them); a replay draws them as the
// recording's header has them. The camera is render::ResolveCamera of the command's choice: what
// --camera_eye, --camera_target and --fov_deg say, the rest from render::DefaultCamera (the whole
// building from above its (0, 0) corner). The room size comes from RoomInfo, else from the
// grid's dimensions times its cell size (RoomSizeOf).
//
// Errors: Create is InvalidArgument for bad settings, Unavailable without EGL / GLES 3.1, and
// Internal / PermissionDenied when the directory cannot be created. SetRoom is InvalidArgument
// for a RoomInfo whose grid or geometry the renderer cannot take (BuildingMask::FromRoomInfo).
// Write as SceneRenderer::Render and WritePng. RunRender as RoomReplica (permanent stream
// errors), GetRoom and the above; a failed GetRoomStatus keeps the last opening states.
// Thread-safety: thread-compatible; RunRender blocks the calling thread.
#ifndef SMOKE_CLIENT_TOOLS_RENDER_FRAMES_H_
#define SMOKE_CLIENT_TOOLS_RENDER_FRAMES_H_

#include <array>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "client/connection.h"
#include "client/reconnect_backoff.h"
#include "client/render/building_mask.h"
#include "client/render/camera.h"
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
      const render::RenderSettings& settings, const std::string& dir,
      const render::CameraChoice& camera = {});

  // The building drawn under every frame from now on: `info`'s geometry on its grid, with its
  // status's opening states. A RoomInfo with no grid (nx, ny or nz 0) draws the room's box.
  absl::Status SetRoom(const smoke::v1::RoomInfo& info);
  // New opening states for the building set by SetRoom (GetRoomStatus's); a no-op when they are
  // the ones drawn.
  absl::Status SetOpenings(const smoke::v1::RoomStatus& status);

  // Renders `frame` (its grid and particles, whichever it has) over the building and writes
  // DIR/frame_<tick, 8 digits>.png; returns the path.
  absl::StatusOr<std::string> Write(const codec::DecodedFrame& frame,
                                    const std::array<float, 3>& room_size_m);

 private:
  FramePngWriter(std::unique_ptr<render::SceneRenderer> renderer, std::string dir,
                 const render::CameraChoice& camera)
      : renderer_(std::move(renderer)), dir_(std::move(dir)), camera_(camera) {}
  std::unique_ptr<render::SceneRenderer> renderer_;
  std::string dir_;
  render::CameraChoice camera_;
  smoke::v1::RoomInfo room_;  // what SetRoom was given, with the opening states drawn
  std::optional<render::BuildingMask> building_;
};

struct LiveRenderOptions {
  smoke::v1::SubscribeRequest request;
  ReconnectPolicy reconnect;
  std::string out_dir;
  render::RenderSettings settings;
  render::CameraChoice camera;
  uint64_t frames = 10;  // PNGs to write, >= 1
  uint64_t every = 1;  // render a decoded frame when at least this many arrived since the last
  absl::Duration duration = absl::ZeroDuration();  // wall time limit; zero: none
};

absl::Status RunRender(const Connection& connection, const LiveRenderOptions& options,
                       const std::atomic<bool>& interrupted, std::FILE* out);

}  // namespace smoke::client

#endif  // SMOKE_CLIENT_TOOLS_RENDER_FRAMES_H_
