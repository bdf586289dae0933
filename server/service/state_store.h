// StateStore: the saved rooms of smoke-server --state-dir, one file per room in one directory.
//
//   absl::StatusOr<std::unique_ptr<StateStore>> store = StateStore::Open("/var/lib/smoke");
//   RETURN_IF_ERROR((*store)->Save(room_state));            // atomically replaces the room's file
//   StateStore::Loaded loaded = (*store)->LoadAll();         // at start-up
//   for (const std::string& problem : loaded.problems) log(problem);
//
// Files. Room "<id>" lives in "<dir>/room-<id>.smokestate" (ids are [A-Za-z0-9_.-]{1,64}, so the
// prefix keeps "." and ".." harmless). A file is a 20-byte header followed by the payload, a
// serialized smoke.v1.RoomStateFile (proto/smoke/v1/state.proto):
//   bytes 0-7   magic "SMOKEST\n"
//   bytes 8-11  format version, little-endian uint32 (kStateFormatVersion)
//   bytes 12-15 payload length, little-endian uint32 (at most kMaxStatePayloadBytes)
//   bytes 16-19 CRC-32C of the payload, little-endian uint32
// Save writes "<file>.tmp", fsyncs it, renames it over the file and fsyncs the directory, so a
// crash at any point leaves either the old file or the new one, never a mix.
//
// Errors of DecodeStateFile / Load, so that an operator can tell what happened:
//   DataLoss            truncated (shorter than its header or its stated length), bad magic,
//                       trailing bytes, checksum mismatch, payload that does not parse;
//   FailedPrecondition  a format version this server does not read;
//   ResourceExhausted   a stated or actual size over kMaxStatePayloadBytes (nothing is allocated
//                       for it);
//   InvalidArgument     a file whose room id does not match its name;
//   FailedPrecondition  also a name that is not a regular file: a symbolic link (never
//                       followed) or a FIFO, socket, device or directory (opened without
//                       blocking, so a FIFO cannot hang the start-up).
// LoadAll moves every file it cannot use aside to "<file>.corrupt" (replacing an older one) and
// reports it in `problems`; it never fails and never crashes on bad input. Save writes its
// temporary file fresh (O_EXCL, no link followed).
//
// Thread-safety: thread-safe; Save and Remove of one room are serialised.
#ifndef SMOKE_SERVER_SERVICE_STATE_STORE_H_
#define SMOKE_SERVER_SERVICE_STATE_STORE_H_

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "smoke/v1/state.pb.h"

namespace smoke::service {

inline constexpr uint32_t kStateFormatVersion = 1;
inline constexpr size_t kStateHeaderBytes = 20;
// 1 GiB: a room at the largest particle budget (1M particles, 20 bytes each) is ~25 MB.
inline constexpr uint32_t kMaxStatePayloadBytes = uint32_t{1} << 30;

// CRC-32C (Castagnoli) of `data`.
uint32_t Crc32c(absl::string_view data);

// The bytes of a state file for `state` (header and payload). ResourceExhausted when the
// payload would exceed kMaxStatePayloadBytes.
absl::StatusOr<std::string> EncodeStateFile(const smoke::v1::RoomStateFile& state);
// Parses the bytes of a state file; errors as listed above.
absl::StatusOr<smoke::v1::RoomStateFile> DecodeStateFile(absl::string_view bytes);

class StateStore {
 public:
  // Uses `dir`, creating it (one level) when missing. InvalidArgument for an empty path,
  // FailedPrecondition when it is not a directory or cannot be written.
  static absl::StatusOr<std::unique_ptr<StateStore>> Open(const std::string& dir);

  const std::string& dir() const { return dir_; }
  // "<dir>/room-<id>.smokestate".
  std::string PathOf(absl::string_view room_id) const;

  // Atomically replaces the file of state.room_id(). Errors: those of EncodeStateFile, and
  // Internal naming the path and errno for a failed write, fsync or rename.
  absl::Status Save(const smoke::v1::RoomStateFile& state) ABSL_LOCKS_EXCLUDED(mu_);
  // Removes the room's file (OK when there is none). Internal for a failed unlink.
  absl::Status Remove(absl::string_view room_id) ABSL_LOCKS_EXCLUDED(mu_);
  // Reads one file: NotFound when it does not exist, Internal when it cannot be read, else the
  // errors above (the id check needs the file's name).
  absl::StatusOr<smoke::v1::RoomStateFile> Load(const std::string& path) const;

  struct Loaded {
    std::vector<smoke::v1::RoomStateFile> rooms;  // by file name
    std::vector<std::string> problems;  // one line per file skipped (moved aside)
  };
  // Every room file in the directory; stale "*.tmp" files of an interrupted save are removed.
  // Stops early, with the rooms read so far, once `*stop` (when given) is set.
  Loaded LoadAll(const std::atomic<bool>* stop = nullptr) ABSL_LOCKS_EXCLUDED(mu_);
  // Moves a file aside to "<path>.corrupt"; Internal when that fails.
  absl::Status MoveAside(const std::string& path) ABSL_LOCKS_EXCLUDED(mu_);

 private:
  explicit StateStore(std::string dir) : dir_(std::move(dir)) {}
  absl::Status SyncDir() const;

  const std::string dir_;
  absl::Mutex mu_;  // serialises the file operations
};

}  // namespace smoke::service

#endif  // SMOKE_SERVER_SERVICE_STATE_STORE_H_
