#include "server/service/token_store.h"

#include <fstream>
#include <sstream>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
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
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot open the token file"));
  std::stringstream text;
  text << in.rdbuf();
  return Parse(text.str(), path);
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
    if (parts[0].size() < 16) return error("token shorter than 16 characters");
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
