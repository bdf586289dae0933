// ToGrpcStatus: the service edge's one conversion from absl::Status (used everywhere inside) to
// grpc::Status. The codes map one to one (absl::StatusCode mirrors grpc::StatusCode).
#ifndef SMOKE_SERVER_SERVICE_GRPC_STATUS_H_
#define SMOKE_SERVER_SERVICE_GRPC_STATUS_H_

#include "absl/status/status.h"
#include "grpcpp/support/status.h"

namespace smoke::service {

grpc::Status ToGrpcStatus(const absl::Status& status);

}  // namespace smoke::service

#endif  // SMOKE_SERVER_SERVICE_GRPC_STATUS_H_
