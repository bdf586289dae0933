// TokenStore: bearer tokens and their roles, from the server's token file, and the check every
// RPC makes.
//
// Token file: one token per line, "<token> <role> [<name>]", role "instructor" or "observer";
// blank lines and lines starting with '#' are ignored. Tokens are printable ASCII without
// spaces, at least kMinTokenChars characters. The file must be a regular file (a link to one is
// fine) that others cannot read or write and its group cannot write (mode & 027 == 0: 600, 640
// and 440 are fine), at most kMaxTokenFileBytes.
//
//   absl::StatusOr<TokenStore> tokens = TokenStore::LoadFile("/etc/smoke/tokens");
//   absl::StatusOr<Caller> caller =
//       tokens->Authorize(authorization_header_value, Role::kInstructor);
//
// Roles are ordered: an instructor may do everything an observer may.
// Thread-safety: immutable after loading; Authorize may be called concurrently.
#ifndef SMOKE_SERVER_SERVICE_TOKEN_STORE_H_
#define SMOKE_SERVER_SERVICE_TOKEN_STORE_H_

#include <cstdint>
#include <optional>
#include <string>

#include "absl/container/flat_hash_map.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace smoke::service {

enum class Role { kObserver = 0, kInstructor = 1 };

inline constexpr size_t kMinTokenChars = 16;
inline constexpr int kForbiddenTokenFileModeBits = 027;  // S_IWGRP | S_IRWXO
inline constexpr int64_t kMaxTokenFileBytes = 1 << 20;

absl::string_view RoleName(Role role);

struct Caller {
  std::string name;  // from the token file, or "anonymous"
  Role role = Role::kObserver;
};

class TokenStore {
 public:
  // Every caller is an anonymous instructor (only for --insecure local development).
  static TokenStore AllowAll();
  // Errors: those of reading the file (NotFound, PermissionDenied), InvalidArgument "<path>: ..."
  // for a file that is not regular, has a mode others can read (or its group write) or is too
  // large, and "<path>:<line>: ..." for a malformed line, an unknown role, a short, unprintable
  // or repeated token.
  static absl::StatusOr<TokenStore> LoadFile(const std::string& path);
  static absl::StatusOr<TokenStore> Parse(absl::string_view text, absl::string_view source);

  // `authorization` is the call's "authorization" metadata value, or nullopt when absent.
  // Unauthenticated when it is absent, not "Bearer <token>", or the token is unknown;
  // PermissionDenied when the token's role is below `required`.
  absl::StatusOr<Caller> Authorize(std::optional<absl::string_view> authorization,
                                   Role required) const;

  bool allow_all() const { return allow_all_; }
  size_t size() const { return tokens_.size(); }

 private:
  bool allow_all_ = false;
  absl::flat_hash_map<std::string, Caller> tokens_;
};

}  // namespace smoke::service

#endif  // SMOKE_SERVER_SERVICE_TOKEN_STORE_H_
