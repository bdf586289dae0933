#include "server/service/token_store.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"

namespace smoke::service {

absl::string_view RoleName(Role role) {
  return role == Role::kInstructor ? "instructor" : "observer";
}

TokenStore TokenStore::AllowAll() {
  TokenStore store;
  store.allow_all_ = true;
  return store;
}

absl::StatusOr<TokenStore> TokenStore::LoadFile(const std::string& path) {
  // Links are followed (a Kubernetes secret is one); the checks are on the file opened.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int error = errno;
    if (error == EACCES) {
      return absl::PermissionDeniedError(
          absl::StrCat(path, ": cannot read the token file: ", std::strerror(error)));
    }
    return absl::NotFoundError(
        absl::StrCat(path, ": cannot open the token file: ", std::strerror(error)));
  }
  struct stat st {};
  std::string text;
  absl::Status status;
  if (::fstat(fd, &st) != 0) {
    status = absl::InternalError(absl::StrCat(path, ": cannot stat: ", std::strerror(errno)));
  } else if (!S_ISREG(st.st_mode)) {
    status =
        absl::InvalidArgumentError(absl::StrCat(path, ": the token file is not a regular file"));
  } else if ((st.st_mode & kForbiddenTokenFileModeBits) != 0) {
    status = absl::InvalidArgumentError(absl::StrFormat(
        "%s: the token file has mode %04o; others must have no access and its group no write "
        "(chmod 600, or 640/440 for a group such as a Kubernetes fsGroup)",
        path, st.st_mode & 07777));
  } else if (st.st_size > kMaxTokenFileBytes) {
    status = absl::InvalidArgumentError(absl::StrCat(path, ": the token file is over ",
                                                     kMaxTokenFileBytes, " bytes"));
  } else {
    text.resize(static_cast<size_t>(st.st_size));
    size_t got = 0;
    while (got < text.size()) {
      const ssize_t n = ::read(fd, text.data() + got, text.size() - got);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      got += static_cast<size_t>(n);
    }
    text.resize(got);
  }
  ::close(fd);
  if (!status.ok()) return status;
  return Parse(text, path);
}

absl::StatusOr<TokenStore> TokenStore::Parse(absl::string_view text, absl::string_view source) {
  TokenStore store;
  int line_no = 0;
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    ++line_no;
    line = absl::StripAsciiWhitespace(line);
    if (line.empty() || line[0] == '#') continue;
    std::vector<absl::string_view> parts = absl::StrSplit(line, ' ', absl::SkipWhitespace());
    auto error = [&](absl::string_view why) {
      return absl::InvalidArgumentError(absl::StrCat(source, ":", line_no, ": ", why));
    };
    if (parts.size() < 2 || parts.size() > 3) {
      return error("expected \"<token> <role> [<name>]\"");
    }
    if (parts[0].size() < kMinTokenChars) {
      return error(absl::StrCat("token shorter than ", kMinTokenChars, " characters (",
                                parts[0].size(), ")"));
    }
    for (const char c : parts[0]) {
      if (c < '!' || c > '~') return error("a token is printable ASCII without spaces");
    }
    Caller caller;
    if (parts[1] == "instructor") {
      caller.role = Role::kInstructor;
    } else if (parts[1] == "observer") {
      caller.role = Role::kObserver;
    } else {
      return error(absl::StrCat("role must be instructor or observer, got \"", parts[1], "\""));
    }
    caller.name = parts.size() == 3 ? std::string(parts[2]) : absl::StrCat("line", line_no);
    if (!store.tokens_.emplace(std::string(parts[0]), caller).second) {
      return error("token repeated");
    }
  }
  return store;
}

absl::StatusOr<Caller> TokenStore::Authorize(std::optional<absl::string_view> authorization,
                                             Role required) const {
  if (allow_all_) return Caller{"anonymous", Role::kInstructor};
  if (!authorization.has_value()) {
    return absl::UnauthenticatedError("missing \"authorization: Bearer <token>\" metadata");
  }
  absl::string_view value = *authorization;
  if (!absl::ConsumePrefix(&value, "Bearer ")) {
    return absl::UnauthenticatedError("authorization metadata is not \"Bearer <token>\"");
  }
  auto it = tokens_.find(value);
  if (it == tokens_.end()) return absl::UnauthenticatedError("unknown bearer token");
  if (it->second.role < required) {
    return absl::PermissionDeniedError(absl::StrCat("caller \"", it->second.name, "\" has role ",
                                                    RoleName(it->second.role), "; this call needs ",
                                                    RoleName(required)));
  }
  return it->second;
}

}  // namespace smoke::service
