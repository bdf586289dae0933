// Frame recordings: a room's frame stream saved to a file (smoke-client record) and read back
// (smoke-client replay, tests, offline analysis). The frames are stored as the server encoded
// them, so a replay decodes exactly what a live client decoded.
//
// File format, version 1 (little-endian; docs/client.md, "Recording files"):
//
//   offset  size  file header
//   0       8     magic "SMOKEREC"
//   8       4     format version, uint32 = 1
//   12      4     room-info length N, uint32, <= 1 MiB
//   16      N     serialized smoke.v1.RoomInfo of the recorded room (may be empty)
//
//   then records until the end of the file, each:
//   0       4     frame length L, uint32, <= 64 MiB
//   4       4     CRC-32 (IEEE 802.3) of bytes [8, 24 + L) of this record
//   8       8     receive time, Unix microseconds, int64
//   16      8     server tick time (SubscribeResponse.tick_time_unix_us), int64
//   24      L     serialized smoke.v1.Frame
//
//   absl::StatusOr<std::unique_ptr<FrameRecordingWriter>> writer =
//       FrameRecordingWriter::Create("kitchen.smkrec", room_info);
//   RETURN_IF_ERROR((*writer)->Append(response.frame(), received_us, response.tick_time_unix_us()));
//   RETURN_IF_ERROR((*writer)->Close());
//
//   absl::StatusOr<std::unique_ptr<FrameRecordingReader>> reader =
//       FrameRecordingReader::Open("kitchen.smkrec");
//   RecordedFrame recorded;
//   while (true) {
//     absl::StatusOr<bool> more = (*reader)->Next(&recorded);
//     if (!more.ok()) return more.status();         // "kitchen.smkrec: frame 12 at byte ...: ..."
//     if (!*more) break;                            // the clean end of the file
//   }
//
// Errors. Writer: NotFound / PermissionDenied / Internal naming the path when the file cannot
// be created or written; InvalidArgument for a frame over the size limit; FailedPrecondition
// after Close(). Reader, for untrusted files (any byte string gives a frame or a Status, never
// a crash, never an allocation past the limits): NotFound / PermissionDenied for an unreadable
// path; InvalidArgument when the magic is wrong (not a recording); Unimplemented for another
// format version; ResourceExhausted for a length over the reader's limits; DataLoss for a
// truncated header or record, a checksum mismatch or bytes that do not parse. Every message
// starts with the path, and record errors name the frame index (0-based) and its byte offset.
//
// Thread-safety: thread-compatible (one thread at a time per object).
#ifndef SMOKE_CLIENT_FRAME_RECORDING_H_
#define SMOKE_CLIENT_FRAME_RECORDING_H_

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "smoke/v1/frame.pb.h"
#include "smoke/v1/service.pb.h"

namespace smoke::client {

inline constexpr char kRecordingMagic[8] = {'S', 'M', 'O', 'K', 'E', 'R', 'E', 'C'};
inline constexpr uint32_t kRecordingVersion = 1;
inline constexpr size_t kRecordingHeaderBytes = 16;
inline constexpr size_t kRecordHeaderBytes = 24;
inline constexpr size_t kMaxRecordedFrameBytes = size_t{64} << 20;
inline constexpr size_t kMaxRecordedRoomInfoBytes = size_t{1} << 20;

// CRC-32 (IEEE 802.3, reflected 0xEDB88320), as zlib's crc32().
uint32_t Crc32(absl::string_view bytes, uint32_t crc = 0);

struct RecordedFrame {
  uint64_t index = 0;  // 0-based position in the file
  uint64_t offset = 0;  // byte offset of its record
  int64_t receive_time_unix_us = 0;
  int64_t tick_time_unix_us = 0;
  size_t frame_bytes = 0;  // serialized size of `frame`
  smoke::v1::Frame frame;
};

class FrameRecordingWriter {
 public:
  // Creates (or truncates) `path` and writes the header with `room_info`.
  static absl::StatusOr<std::unique_ptr<FrameRecordingWriter>> Create(
      const std::string& path, const smoke::v1::RoomInfo& room_info);
  ~FrameRecordingWriter();  // closes the file (errors are lost: call Close() to see them)
  FrameRecordingWriter(const FrameRecordingWriter&) = delete;
  FrameRecordingWriter& operator=(const FrameRecordingWriter&) = delete;

  absl::Status Append(const smoke::v1::Frame& frame, int64_t receive_time_unix_us,
                      int64_t tick_time_unix_us);
  // Flushes and closes; the file is complete when this returns OK.
  absl::Status Close();

  uint64_t frames() const { return frames_; }
  uint64_t bytes() const { return bytes_; }  // written so far, header included

 private:
  FrameRecordingWriter(std::string path, std::FILE* file) : path_(std::move(path)), file_(file) {}
  absl::Status Write(absl::string_view bytes);

  std::string path_;
  std::FILE* file_;
  uint64_t frames_ = 0;
  uint64_t bytes_ = 0;
  std::string buffer_;  // one record, reused
};

struct RecordingReaderLimits {
  size_t max_frame_bytes = kMaxRecordedFrameBytes;
  size_t max_room_info_bytes = kMaxRecordedRoomInfoBytes;
};

class FrameRecordingReader {
 public:
  // Opens `path` and reads the file header.
  static absl::StatusOr<std::unique_ptr<FrameRecordingReader>> Open(
      const std::string& path, const RecordingReaderLimits& limits = {});
  ~FrameRecordingReader();
  FrameRecordingReader(const FrameRecordingReader&) = delete;
  FrameRecordingReader& operator=(const FrameRecordingReader&) = delete;

  const smoke::v1::RoomInfo& room_info() const { return room_info_; }
  uint64_t file_bytes() const { return file_bytes_; }

  // Reads the next record into `*out`: true, or false at the clean end of the file. After an
  // error every further call returns the same error.
  absl::StatusOr<bool> Next(RecordedFrame* out);

 private:
  FrameRecordingReader(std::string path, std::FILE* file, uint64_t file_bytes,
                       const RecordingReaderLimits& limits)
      : path_(std::move(path)), file_(file), file_bytes_(file_bytes), limits_(limits) {}
  absl::Status ReadHeader();
  absl::Status RecordError(absl::StatusCode code, absl::string_view what) const;

  std::string path_;
  std::FILE* file_;
  uint64_t file_bytes_;
  RecordingReaderLimits limits_;
  smoke::v1::RoomInfo room_info_;
  uint64_t offset_ = 0;  // of the next record
  uint64_t index_ = 0;  // of the next record
  absl::Status error_;  // sticky
  std::string buffer_;
};

}  // namespace smoke::client

#endif  // SMOKE_CLIENT_FRAME_RECORDING_H_
