#include "client/tools/render_frames.h"

#include <filesystem>
#include <optional>
#include <system_error>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/room_replica.h"

namespace smoke::client {

absl::StatusOr<std::array<float, 3>> RoomSizeOf(const smoke::v1::RoomInfo& info,
                                                const codec::DecodedFrame& frame) {
  if (info.has_size_m() && info.size_m().x() > 0.0 && info.size_m().y() > 0.0 &&
      info.size_m().z() > 0.0) {
    return std::array<float, 3>{static_cast<float>(info.size_m().x()),
                                static_cast<float>(info.size_m().y()),
                                static_cast<float>(info.size_m().z())};
  }
  if (frame.has_grid) {
    const codec::GridGeometry& g = frame.grid.geometry;
    return std::array<float, 3>{static_cast<float>(g.nx * g.cell_size_m),
                                static_cast<float>(g.ny * g.cell_size_m),
                                static_cast<float>(g.nz * g.cell_size_m)};
  }
  return absl::InvalidArgumentError(
      "room size unknown: no room info and no grid in the frame (subscribe to the grid channel)");
}

namespace {

bool SameOpenings(const smoke::v1::RoomStatus& a, const smoke::v1::RoomStatus& b) {
  if (a.openings_size() != b.openings_size()) return false;
  for (int i = 0; i < a.openings_size(); ++i) {
    if (a.openings(i).name() != b.openings(i).name() ||
        a.openings(i).open() != b.openings(i).open()) {
      return false;
    }
  }
  return true;
}

// The room's opening states now; nullopt when the server does not answer (the last states stay).
std::optional<smoke::v1::RoomStatus> FetchStatus(const Connection& connection,
                                                 const std::string& room_id) {
  smoke::v1::GetRoomStatusRequest request;
  request.set_room_id(room_id);
  smoke::v1::RoomStatus status;
  const grpc::Status got = connection.Stub()->GetRoomStatus(
      connection.NewContext(absl::Seconds(2)).get(), request, &status);
  if (!got.ok()) return std::nullopt;
  return status;
}

}  // namespace

absl::StatusOr<std::unique_ptr<FramePngWriter>> FramePngWriter::Create(
    const render::RenderSettings& settings, const std::string& dir,
    const render::CameraChoice& camera) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) {
    return absl::Status(error == std::errc::permission_denied ? absl::StatusCode::kPermissionDenied
                                                              : absl::StatusCode::kInternal,
                        absl::StrCat(dir, ": cannot create the directory: ", error.message()));
  }
  absl::StatusOr<std::unique_ptr<render::SceneRenderer>> renderer =
      render::SceneRenderer::Create(settings);
  if (!renderer.ok()) return renderer.status();
  return std::unique_ptr<FramePngWriter>(new FramePngWriter(*std::move(renderer), dir, camera));
}

absl::Status FramePngWriter::SetRoom(const smoke::v1::RoomInfo& info) {
  room_ = info;
  building_.reset();
  if (info.nx() == 0 || info.ny() == 0 || info.nz() == 0) return absl::OkStatus();
  absl::StatusOr<render::BuildingMask> mask = render::BuildingMask::FromRoomInfo(info);
  if (!mask.ok()) return mask.status();
  building_ = *std::move(mask);
  return absl::OkStatus();
}

absl::Status FramePngWriter::SetOpenings(const smoke::v1::RoomStatus& status) {
  if (SameOpenings(status, room_.status())) return absl::OkStatus();
  smoke::v1::RoomInfo info = room_;
  *info.mutable_status()->mutable_openings() = status.openings();
  return SetRoom(info);
}

absl::StatusOr<std::string> FramePngWriter::Write(const codec::DecodedFrame& frame,
                                                  const std::array<float, 3>& room_size_m) {
  render::SceneInput scene;
  scene.room_size_m = room_size_m;
  scene.grid = frame.has_grid ? &frame.grid : nullptr;
  scene.particles = frame.has_particles ? &frame.particles : nullptr;
  scene.building = building_.has_value() ? &*building_ : nullptr;
  const render::RenderSettings& settings = renderer_->settings();
  const float aspect = static_cast<float>(settings.width) / static_cast<float>(settings.height);
  absl::StatusOr<render::Image> image =
      renderer_->Render(scene, render::ResolveCamera(camera_, room_size_m, aspect));
  if (!image.ok()) return image.status();
  const std::string path =
      (std::filesystem::path(dir_) /
       absl::StrFormat("frame_%08u.png", static_cast<unsigned long long>(frame.tick)))
          .string();
  if (absl::Status status = render::WritePng(*image, path); !status.ok()) return status;
  return path;
}

absl::Status RunRender(const Connection& connection, const LiveRenderOptions& options,
                       const std::atomic<bool>& interrupted, std::FILE* out) {
  smoke::v1::GetRoomRequest get;
  get.set_room_id(options.request.room_id());
  smoke::v1::RoomInfo info;
  if (grpc::Status got = connection.Stub()->GetRoom(connection.NewContext(absl::Seconds(10)).get(),
                                                     get, &info);
      !got.ok()) {
    return FromGrpcStatus(got, "GetRoom");
  }
  absl::StatusOr<std::unique_ptr<FramePngWriter>> png =
      FramePngWriter::Create(options.settings, options.out_dir, options.camera);
  if (!png.ok()) return png.status();
  if (absl::Status status = (*png)->SetRoom(info); !status.ok()) return status;

  RoomReplicaOptions replica_options;
  replica_options.subscription.request = options.request;
  replica_options.subscription.reconnect = options.reconnect;
  absl::StatusOr<std::unique_ptr<RoomReplica>> replica =
      RoomReplica::Start(connection, replica_options);
  if (!replica.ok()) return replica.status();

  const absl::Time start = absl::Now();
  const absl::Time end = options.duration > absl::ZeroDuration() ? start + options.duration
                                                                  : absl::InfiniteFuture();
  uint64_t written = 0;
  uint64_t last_sequence = 0;
  absl::Status status;
  while (written < options.frames && !interrupted.load() && absl::Now() < end) {
    // Rendering takes longer than a frame on a software GPU: take the newest snapshot each time
    // (latest wins), but at least `every` frames after the last one drawn.
    const uint64_t want = written == 0 ? 0 : last_sequence + options.every - 1;
    std::shared_ptr<const RoomSnapshot> snapshot =
        (*replica)->WaitForSnapshot(want, absl::Milliseconds(100));
    if (snapshot == nullptr) {
      if (absl::Status stopped = (*replica)->Wait(absl::ZeroDuration());
          !absl::IsDeadlineExceeded(stopped)) {
        status = stopped;
        break;
      }
      continue;
    }
    absl::StatusOr<std::array<float, 3>> size = RoomSizeOf(info, snapshot->frame);
    if (!size.ok()) {
      status = size.status();
      break;
    }
    if (std::optional<smoke::v1::RoomStatus> now =
            FetchStatus(connection, options.request.room_id());
        now.has_value()) {
      if (status = (*png)->SetOpenings(*now); !status.ok()) break;
    }
    absl::StatusOr<std::string> path = (*png)->Write(snapshot->frame, *size);
    if (!path.ok()) {
      status = path.status();
      break;
    }
    last_sequence = snapshot->sequence;
    ++written;
    std::fprintf(out, "%s  tick %llu  t %.2f s  layer %.2f m\n", path->c_str(),
                 static_cast<unsigned long long>(snapshot->frame.tick), snapshot->frame.time_s,
                 snapshot->frame.metrics.layer_height_m());
    std::fflush(out);
  }
  (*replica)->Stop();
  std::fprintf(out, "rendered %llu frames of room %s to %s\n",
               static_cast<unsigned long long>(written), options.request.room_id().c_str(),
               options.out_dir.c_str());
  return status;
}

}  // namespace smoke::client
