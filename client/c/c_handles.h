// The C API's opaque handles (smoke_client.h) as C++ structs: what each owns. Internal to
// libsmoke_client; nothing here is exported.
//
// smoke_connection owns a Connection (which shares its gRPC channel with every subscription
// started from it). smoke_room owns the RoomInfo of one GetRoom. smoke_subscription owns a
// RoomReplica (its network thread) and the sequence of the last frame taken. smoke_frame holds
// a reference to one immutable RoomSnapshot plus the arrays derived from it at take time, so a
// frame is immutable once made and outlives its subscription.
#ifndef SMOKE_CLIENT_C_C_HANDLES_H_
#define SMOKE_CLIENT_C_C_HANDLES_H_

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "client/connection.h"
#include "client/room_replica.h"
#include "smoke/v1/service.pb.h"

struct smoke_connection {
  smoke_connection(smoke::client::Connection c, absl::Duration timeout)
      : connection(std::move(c)), rpc_timeout(timeout) {}
  const smoke::client::Connection connection;
  const absl::Duration rpc_timeout;  // of each unary call
};

struct smoke_room {
  smoke::v1::RoomInfo info;
};

struct smoke_subscription {
  std::unique_ptr<smoke::client::RoomReplica> replica;
  absl::Mutex mu;  // held only to compare and advance last_taken, never across I/O
  uint64_t last_taken ABSL_GUARDED_BY(mu) = 0;  // sequence of the newest frame taken; 0: none
};

struct smoke_frame {
  std::shared_ptr<const smoke::client::RoomSnapshot> snapshot;
  std::vector<float> density;        // particles per room grid cell, the order of grid.values
  std::vector<float> positions_xyz;  // x, y, z per particle
};

#endif  // SMOKE_CLIENT_C_C_HANDLES_H_
