#include "server/service/state_store.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"

namespace smoke::service {
namespace {

constexpr char kMagic[8] = {'S', 'M', 'O', 'K', 'E', 'S', 'T', '\n'};
constexpr char kPrefix[] = "room-";
constexpr char kSuffix[] = ".smokestate";

constexpr std::array<uint32_t, 256> MakeCrcTable() {
  std::array<uint32_t, 256> table{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) != 0 ? 0x82f63b78u ^ (c >> 1) : c >> 1;
    table[i] = c;
  }
  return table;
}
constexpr std::array<uint32_t, 256> kCrcTable = MakeCrcTable();

void PutU32(uint32_t v, char* out) {
  for (int b = 0; b < 4; ++b) out[b] = static_cast<char>((v >> (8 * b)) & 0xffu);
}

uint32_t GetU32(const char* in) {
  uint32_t v = 0;
  for (int b = 0; b < 4; ++b) v |= uint32_t{static_cast<unsigned char>(in[b])} << (8 * b);
  return v;
}

absl::Status Errno(absl::string_view what, const std::string& path) {
  return absl::InternalError(absl::StrCat(what, " \"", path, "\": ", std::strerror(errno)));
}

// Closes a file descriptor on every path out.
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  int release() { return std::exchange(fd_, -1); }

 private:
  int fd_;
};

absl::Status WriteAll(int fd, absl::string_view data, const std::string& path) {
  while (!data.empty()) {
    const ssize_t n = ::write(fd, data.data(), data.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return Errno("cannot write", path);
    }
    data.remove_prefix(static_cast<size_t>(n));
  }
  return absl::OkStatus();
}

// What a file that is not a regular one is, for the log.
const char* FileTypeName(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISLNK(mode)) return "a symbolic link";
  return "not a regular file";
}

// The room id of a state file's name, or empty when it is not one.
std::string RoomIdOfName(absl::string_view name) {
  if (!absl::StartsWith(name, kPrefix) || !absl::EndsWith(name, kSuffix)) return "";
  name.remove_prefix(sizeof(kPrefix) - 1);
  name.remove_suffix(sizeof(kSuffix) - 1);
  return std::string(name);
}

}  // namespace

uint32_t Crc32c(absl::string_view data) {
  uint32_t c = 0xffffffffu;
  for (const char ch : data) {
    c = kCrcTable[(c ^ static_cast<unsigned char>(ch)) & 0xffu] ^ (c >> 8);
  }
  return c ^ 0xffffffffu;
}

absl::StatusOr<std::string> EncodeStateFile(const smoke::v1::RoomStateFile& state) {
  const size_t payload_bytes = state.ByteSizeLong();
  if (payload_bytes > kMaxStatePayloadBytes) {
    return absl::ResourceExhaustedError(absl::StrCat("room \"", state.room_id(), "\": state of ",
                                                     payload_bytes, " bytes exceeds the limit of ",
                                                     kMaxStatePayloadBytes));
  }
  std::string out(kStateHeaderBytes + payload_bytes, '\0');
  if (!state.SerializeToArray(out.data() + kStateHeaderBytes, static_cast<int>(payload_bytes))) {
    return absl::InternalError(
        absl::StrCat("room \"", state.room_id(), "\": state does not serialize"));
  }
  std::memcpy(out.data(), kMagic, sizeof(kMagic));
  PutU32(kStateFormatVersion, out.data() + 8);
  PutU32(static_cast<uint32_t>(payload_bytes), out.data() + 12);
  PutU32(Crc32c(absl::string_view(out).substr(kStateHeaderBytes)), out.data() + 16);
  return out;
}

absl::StatusOr<smoke::v1::RoomStateFile> DecodeStateFile(absl::string_view bytes) {
  if (bytes.size() < kStateHeaderBytes) {
    return absl::DataLossError(absl::StrCat("truncated: ", bytes.size(),
                                            " bytes, shorter than the ", kStateHeaderBytes,
                                            "-byte header"));
  }
  if (std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) {
    return absl::DataLossError("not a smoke state file (bad magic)");
  }
  const uint32_t version = GetU32(bytes.data() + 8);
  if (version != kStateFormatVersion) {
    return absl::FailedPreconditionError(absl::StrCat(
        "format version ", version, "; this server reads version ", kStateFormatVersion));
  }
  const uint32_t length = GetU32(bytes.data() + 12);
  if (length > kMaxStatePayloadBytes) {
    return absl::ResourceExhaustedError(absl::StrCat("oversized: the header states ", length,
                                                     " payload bytes, over the limit of ",
                                                     kMaxStatePayloadBytes));
  }
  const size_t have = bytes.size() - kStateHeaderBytes;
  if (have < length) {
    return absl::DataLossError(absl::StrCat("truncated: the header states ", length,
                                            " payload bytes, the file has ", have));
  }
  if (have > length) {
    return absl::DataLossError(absl::StrCat("trailing bytes: the header states ", length,
                                            " payload bytes, the file has ", have));
  }
  const absl::string_view payload = bytes.substr(kStateHeaderBytes);
  const uint32_t crc = Crc32c(payload);
  if (crc != GetU32(bytes.data() + 16)) {
    return absl::DataLossError(absl::StrCat("checksum mismatch: CRC-32C of the payload is ", crc,
                                            ", the header says ", GetU32(bytes.data() + 16)));
  }
  smoke::v1::RoomStateFile state;
  if (!state.ParseFromArray(payload.data(), static_cast<int>(payload.size()))) {
    return absl::DataLossError("payload is not a smoke.v1.RoomStateFile");
  }
  return state;
}

absl::StatusOr<std::unique_ptr<StateStore>> StateStore::Open(const std::string& dir) {
  if (dir.empty()) return absl::InvalidArgumentError("--state_dir: empty path");
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0) {
    if (errno != ENOENT || ::mkdir(dir.c_str(), 0750) != 0) {
      return absl::FailedPreconditionError(absl::StrCat(
          "--state_dir: cannot create \"", dir, "\": ", std::strerror(errno)));
    }
  } else if (!S_ISDIR(st.st_mode)) {
    return absl::FailedPreconditionError(
        absl::StrCat("--state_dir: \"", dir, "\" is not a directory"));
  }
  if (::access(dir.c_str(), W_OK | X_OK) != 0) {
    return absl::FailedPreconditionError(absl::StrCat("--state_dir: \"", dir,
                                                      "\" is not writable: ",
                                                      std::strerror(errno)));
  }
  return std::unique_ptr<StateStore>(new StateStore(dir));
}

std::string StateStore::PathOf(absl::string_view room_id) const {
  return absl::StrCat(dir_, "/", kPrefix, room_id, kSuffix);
}

absl::Status StateStore::SyncDir() const {
  Fd fd(::open(dir_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (fd.get() < 0) return Errno("cannot open directory", dir_);
  if (::fsync(fd.get()) != 0) return Errno("cannot fsync directory", dir_);
  return absl::OkStatus();
}

absl::Status StateStore::Save(const smoke::v1::RoomStateFile& state) {
  absl::StatusOr<std::string> bytes = EncodeStateFile(state);
  if (!bytes.ok()) return bytes.status();
  const std::string path = PathOf(state.room_id());
  const std::string tmp = absl::StrCat(path, ".tmp");
  absl::MutexLock lock(&mu_);
  {
    // A fresh file, never one planted at the name (a link would redirect the write).
    if (::unlink(tmp.c_str()) != 0 && errno != ENOENT) return Errno("cannot remove", tmp);
    Fd fd(::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0640));
    if (fd.get() < 0) return Errno("cannot create", tmp);
    if (absl::Status s = WriteAll(fd.get(), *bytes, tmp); !s.ok()) {
      ::unlink(tmp.c_str());
      return s;
    }
    if (::fsync(fd.get()) != 0) {
      absl::Status s = Errno("cannot fsync", tmp);
      ::unlink(tmp.c_str());
      return s;
    }
    if (::close(fd.release()) != 0) {
      absl::Status s = Errno("cannot close", tmp);
      ::unlink(tmp.c_str());
      return s;
    }
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    absl::Status s = Errno("cannot rename into", path);
    ::unlink(tmp.c_str());
    return s;
  }
  return SyncDir();
}

absl::Status StateStore::Remove(absl::string_view room_id) {
  const std::string path = PathOf(room_id);
  absl::MutexLock lock(&mu_);
  if (::unlink(path.c_str()) != 0 && errno != ENOENT) return Errno("cannot remove", path);
  return SyncDir();
}

absl::StatusOr<smoke::v1::RoomStateFile> StateStore::Load(const std::string& path) const {
  // Without following a link, and without blocking: opening a FIFO for reading waits for a
  // writer (a FIFO named like a state file hung start-up), with O_NONBLOCK it returns at once
  // and fstat tells what it is.
  Fd fd(::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC));
  if (fd.get() < 0) {
    if (errno == ENOENT) return absl::NotFoundError(absl::StrCat("no file \"", path, "\""));
    if (errno == ELOOP) {
      return absl::FailedPreconditionError("a symbolic link, not a state file (links are not "
                                           "followed)");
    }
    return Errno("cannot open", path);
  }
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) return Errno("cannot stat", path);
  if (!S_ISREG(st.st_mode)) {
    return absl::FailedPreconditionError(
        absl::StrCat("not a regular file (", FileTypeName(st.st_mode), ")"));
  }
  // Bound the read before allocating: the header is checked again by DecodeStateFile.
  const auto size = static_cast<uint64_t>(st.st_size);
  if (size > uint64_t{kStateHeaderBytes} + kMaxStatePayloadBytes) {
    return absl::ResourceExhaustedError(absl::StrCat("oversized: ", size,
                                                     " bytes, over the limit of ",
                                                     kStateHeaderBytes + kMaxStatePayloadBytes));
  }
  std::string bytes(static_cast<size_t>(size), '\0');
  size_t got = 0;
  while (got < bytes.size()) {
    const ssize_t n = ::read(fd.get(), bytes.data() + got, bytes.size() - got);
    if (n < 0) {
      if (errno == EINTR) continue;
      return Errno("cannot read", path);
    }
    if (n == 0) break;  // shrank under us: decode reports the truncation
    got += static_cast<size_t>(n);
  }
  bytes.resize(got);
  absl::StatusOr<smoke::v1::RoomStateFile> state = DecodeStateFile(bytes);
  if (!state.ok()) return state;
  const std::string name = path.substr(path.rfind('/') + 1);
  const std::string id = RoomIdOfName(name);
  if (id != state->room_id()) {
    return absl::InvalidArgumentError(absl::StrCat("room_id: the file holds room \"",
                                                   state->room_id().substr(0, 80),
                                                   "\", its name says \"", id, "\""));
  }
  return state;
}

absl::Status StateStore::MoveAside(const std::string& path) {
  absl::MutexLock lock(&mu_);
  const std::string aside = absl::StrCat(path, ".corrupt");
  if (::rename(path.c_str(), aside.c_str()) != 0) return Errno("cannot move aside", path);
  return SyncDir();
}

StateStore::Loaded StateStore::LoadAll(const std::atomic<bool>* stop) {
  Loaded loaded;
  std::vector<std::string> names;
  {
    DIR* dir = ::opendir(dir_.c_str());
    if (dir == nullptr) {
      loaded.problems.push_back(
          absl::StrCat("cannot list \"", dir_, "\": ", std::strerror(errno)));
      return loaded;
    }
    while (const dirent* entry = ::readdir(dir)) names.emplace_back(entry->d_name);
    ::closedir(dir);
  }
  std::sort(names.begin(), names.end());
  for (const std::string& name : names) {
    if (stop != nullptr && stop->load()) break;
    const std::string path = absl::StrCat(dir_, "/", name);
    if (absl::StartsWith(name, kPrefix) && absl::EndsWith(name, absl::StrCat(kSuffix, ".tmp"))) {
      ::unlink(path.c_str());  // an interrupted save: the file it would replace is intact
      continue;
    }
    if (RoomIdOfName(name).empty()) continue;
    absl::StatusOr<smoke::v1::RoomStateFile> state = Load(path);
    if (state.ok()) {
      loaded.rooms.push_back(*std::move(state));
      continue;
    }
    std::string problem = absl::StrCat("\"", path, "\": ", state.status().ToString());
    if (absl::Status moved = MoveAside(path); moved.ok()) {
      absl::StrAppend(&problem, "; moved aside to \"", path, ".corrupt\"");
    } else {
      absl::StrAppend(&problem, "; ", moved.message());
    }
    loaded.problems.push_back(std::move(problem));
  }
  return loaded;
}

}  // namespace smoke::service
