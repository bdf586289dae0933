// smoke_client_example: the smallest program on the client library. Subscribes to a room's
// grid, particles and metrics and, standing in for a game's render loop, takes a snapshot ten
// times a second for a few seconds and prints what a renderer would draw.
//
//   smoke_client_example 127.0.0.1:50051 kitchen [seconds]      (plaintext, loopback server)
//
// A real game would use TLS and a token (ConnectionOptions), and call Snapshot() every frame.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>

#include "client/connection.h"
#include "client/room_replica.h"

namespace {

int Usage() {
  std::fprintf(stderr,
               "usage: smoke_client_example HOST:PORT ROOM [SECONDS]\n"
               "  subscribes to ROOM on a plaintext loopback smoke-server and prints a line per\n"
               "  0.1 s: tick, simulated time, particles drawn, grid cells, layer height.\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4 || std::string(argv[1]) == "--help") return Usage();
  const double seconds = argc == 4 ? std::atof(argv[3]) : 3.0;
  if (!(seconds > 0.0)) return Usage();

  smoke::client::ConnectionOptions connection_options;
  connection_options.address = argv[1];
  connection_options.insecure = true;
  absl::StatusOr<smoke::client::Connection> connection =
      smoke::client::Connection::Open(connection_options);
  if (!connection.ok()) {
    std::fprintf(stderr, "smoke_client_example: %s\n", connection.status().ToString().c_str());
    return 1;
  }

  smoke::client::RoomReplicaOptions options;
  smoke::v1::SubscribeRequest& request = options.subscription.request;
  request.set_room_id(argv[2]);
  request.add_channels(smoke::v1::CHANNEL_GRID);
  request.add_channels(smoke::v1::CHANNEL_PARTICLES);
  request.add_channels(smoke::v1::CHANNEL_METRICS);
  request.set_rate_hz(10.0);
  request.set_particle_budget(5000);
  absl::StatusOr<std::unique_ptr<smoke::client::RoomReplica>> replica =
      smoke::client::RoomReplica::Start(*connection, options);
  if (!replica.ok()) {
    std::fprintf(stderr, "smoke_client_example: %s\n", replica.status().ToString().c_str());
    return 1;
  }

  const int loops = static_cast<int>(seconds * 10.0);
  for (int i = 0; i < loops; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the game's frame
    // A permanent error (unknown room, bad token) ends the replica: report it.
    if (absl::Status stopped = (*replica)->Wait(absl::ZeroDuration());
        !absl::IsDeadlineExceeded(stopped)) {
      std::fprintf(stderr, "smoke_client_example: %s\n", stopped.ToString().c_str());
      return 1;
    }
    std::shared_ptr<const smoke::client::RoomSnapshot> snapshot = (*replica)->Snapshot();
    if (snapshot == nullptr) continue;  // nothing decoded yet
    const smoke::codec::DecodedFrame& frame = snapshot->frame;
    std::printf("tick %6llu  t %7.2f s  particles %6zu  grid cells %7lld  layer %.2f m\n",
                static_cast<unsigned long long>(frame.tick), frame.time_s,
                frame.particles.size(),
                static_cast<long long>(frame.grid.geometry.coded_cells()),
                frame.metrics.layer_height_m());
  }
  const smoke::client::ReplicaStats stats = (*replica)->Stats();
  std::printf("%llu frames, %.1f kbit/s, %llu reconnects, state %s\n",
              static_cast<unsigned long long>(stats.stream.frames), stats.stream.kbit_per_s,
              static_cast<unsigned long long>(stats.stream.reconnects),
              smoke::client::ConnectionStateName(stats.stream.state));
  return 0;
}
