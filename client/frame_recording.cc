#include "client/frame_recording.h"

#include <sys/stat.h>
#include <zlib.h>

#include <cerrno>
#include <cstring>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace smoke::client {
namespace {

void PutU32(uint32_t value, std::string* out) {
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<char>((value >> (8 * i)) & 0xFFu));
}
void PutI64(int64_t value, std::string* out) {
  const auto bits = static_cast<uint64_t>(value);
  for (int i = 0; i < 8; ++i) out->push_back(static_cast<char>((bits >> (8 * i)) & 0xFFu));
}
uint32_t GetU32(const char* p) {
  uint32_t value = 0;
  for (int i = 0; i < 4; ++i) value |= uint32_t{static_cast<unsigned char>(p[i])} << (8 * i);
  return value;
}
int64_t GetI64(const char* p) {
  uint64_t value = 0;
  for (int i = 0; i < 8; ++i) value |= uint64_t{static_cast<unsigned char>(p[i])} << (8 * i);
  return static_cast<int64_t>(value);
}

absl::Status OpenError(const std::string& path, int error) {
  const std::string message = absl::StrCat(path, ": ", std::strerror(error));
  if (error == EACCES || error == EPERM) return absl::PermissionDeniedError(message);
  if (error == ENOENT || error == ENOTDIR) return absl::NotFoundError(message);
  return absl::InternalError(message);
}

}  // namespace

uint32_t Crc32(absl::string_view bytes, uint32_t crc) {
  return static_cast<uint32_t>(
      crc32_z(crc, reinterpret_cast<const Bytef*>(bytes.data()), bytes.size()));
}

// --- Writer ---

absl::StatusOr<std::unique_ptr<FrameRecordingWriter>> FrameRecordingWriter::Create(
    const std::string& path, const smoke::v1::RoomInfo& room_info) {
  const std::string info = room_info.SerializeAsString();
  if (info.size() > kMaxRecordedRoomInfoBytes) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": room info of ", info.size(),
                                                   " bytes exceeds ", kMaxRecordedRoomInfoBytes));
  }
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) return OpenError(path, errno);
  std::unique_ptr<FrameRecordingWriter> writer(new FrameRecordingWriter(path, file));
  std::string header(kRecordingMagic, sizeof(kRecordingMagic));
  PutU32(kRecordingVersion, &header);
  PutU32(static_cast<uint32_t>(info.size()), &header);
  header += info;
  if (absl::Status status = writer->Write(header); !status.ok()) return status;
  return writer;
}

FrameRecordingWriter::~FrameRecordingWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

absl::Status FrameRecordingWriter::Write(absl::string_view bytes) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    return absl::InternalError(absl::StrCat(path_, ": write failed at byte ", bytes_, ": ",
                                            std::strerror(errno)));
  }
  bytes_ += bytes.size();
  return absl::OkStatus();
}

absl::Status FrameRecordingWriter::Append(const smoke::v1::Frame& frame,
                                          int64_t receive_time_unix_us,
                                          int64_t tick_time_unix_us) {
  if (file_ == nullptr) {
    return absl::FailedPreconditionError(absl::StrCat(path_, ": Append after Close"));
  }
  const size_t frame_bytes = frame.ByteSizeLong();
  if (frame_bytes > kMaxRecordedFrameBytes) {
    return absl::InvalidArgumentError(absl::StrCat(path_, ": frame at tick ", frame.tick(), " of ",
                                                   frame_bytes, " bytes exceeds ",
                                                   kMaxRecordedFrameBytes));
  }
  buffer_.clear();
  PutU32(static_cast<uint32_t>(frame_bytes), &buffer_);
  PutU32(0, &buffer_);  // the checksum, below
  PutI64(receive_time_unix_us, &buffer_);
  PutI64(tick_time_unix_us, &buffer_);
  if (!frame.AppendToString(&buffer_)) {
    return absl::InternalError(absl::StrCat(path_, ": frame at tick ", frame.tick(),
                                            " does not serialize"));
  }
  const uint32_t crc = Crc32(absl::string_view(buffer_).substr(8));
  for (int i = 0; i < 4; ++i) buffer_[4 + i] = static_cast<char>((crc >> (8 * i)) & 0xFFu);
  if (absl::Status status = Write(buffer_); !status.ok()) return status;
  ++frames_;
  return absl::OkStatus();
}

absl::Status FrameRecordingWriter::Close() {
  if (file_ == nullptr) return absl::OkStatus();
  std::FILE* file = std::exchange(file_, nullptr);
  const bool flushed = std::fflush(file) == 0;
  const int flush_error = errno;
  const bool closed = std::fclose(file) == 0;
  if (!flushed || !closed) {
    return absl::InternalError(absl::StrCat(path_, ": close failed: ",
                                            std::strerror(flushed ? errno : flush_error)));
  }
  return absl::OkStatus();
}

// --- Reader ---

absl::StatusOr<std::unique_ptr<FrameRecordingReader>> FrameRecordingReader::Open(
    const std::string& path, const RecordingReaderLimits& limits) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) return OpenError(path, errno);
  struct stat info {};
  if (::fstat(::fileno(file), &info) != 0 || !S_ISREG(info.st_mode)) {
    std::fclose(file);
    return absl::InvalidArgumentError(absl::StrCat(path, ": not a regular file"));
  }
  std::unique_ptr<FrameRecordingReader> reader(
      new FrameRecordingReader(path, file, static_cast<uint64_t>(info.st_size), limits));
  if (absl::Status status = reader->ReadHeader(); !status.ok()) return status;
  return reader;
}

FrameRecordingReader::~FrameRecordingReader() { std::fclose(file_); }

absl::Status FrameRecordingReader::ReadHeader() {
  char header[kRecordingHeaderBytes];
  if (file_bytes_ < kRecordingHeaderBytes ||
      std::fread(header, 1, sizeof(header), file_) != sizeof(header)) {
    return absl::DataLossError(absl::StrCat(path_, ": truncated file header: ", file_bytes_,
                                            " bytes, the header takes ", kRecordingHeaderBytes));
  }
  if (std::memcmp(header, kRecordingMagic, sizeof(kRecordingMagic)) != 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(path_, ": not a smoke recording (the first 8 bytes are not \"SMOKEREC\")"));
  }
  const uint32_t version = GetU32(header + 8);
  if (version != kRecordingVersion) {
    return absl::UnimplementedError(absl::StrCat(path_, ": recording format version ", version,
                                                 "; this reader reads version ",
                                                 kRecordingVersion));
  }
  const uint32_t info_bytes = GetU32(header + 12);
  if (info_bytes > limits_.max_room_info_bytes) {
    return absl::ResourceExhaustedError(absl::StrCat(path_, ": room info length ", info_bytes,
                                                     " at byte 12 exceeds the limit of ",
                                                     limits_.max_room_info_bytes));
  }
  if (info_bytes > file_bytes_ - kRecordingHeaderBytes) {
    return absl::DataLossError(absl::StrCat(path_, ": truncated room info: ", info_bytes,
                                            " bytes stated, ",
                                            file_bytes_ - kRecordingHeaderBytes, " left"));
  }
  buffer_.resize(info_bytes);
  if (std::fread(buffer_.data(), 1, info_bytes, file_) != info_bytes) {
    return absl::DataLossError(absl::StrCat(path_, ": read failed in the room info"));
  }
  if (!room_info_.ParseFromString(buffer_)) {
    return absl::DataLossError(absl::StrCat(path_, ": room info (bytes 16..", 16 + info_bytes,
                                            ") does not parse as smoke.v1.RoomInfo"));
  }
  offset_ = kRecordingHeaderBytes + info_bytes;
  return absl::OkStatus();
}

absl::Status FrameRecordingReader::RecordError(absl::StatusCode code,
                                               absl::string_view what) const {
  return absl::Status(code, absl::StrCat(path_, ": frame ", index_, " at byte ", offset_, ": ",
                                         what));
}

absl::StatusOr<bool> FrameRecordingReader::Next(RecordedFrame* out) {
  if (!error_.ok()) return error_;
  if (offset_ == file_bytes_) return false;
  const uint64_t left = file_bytes_ - offset_;
  char header[kRecordHeaderBytes];
  if (left < kRecordHeaderBytes) {
    error_ = RecordError(absl::StatusCode::kDataLoss,
                         absl::StrCat("truncated record header: ", left, " of ",
                                      kRecordHeaderBytes, " bytes"));
    return error_;
  }
  if (std::fread(header, 1, sizeof(header), file_) != sizeof(header)) {
    error_ = RecordError(absl::StatusCode::kDataLoss, "read failed in the record header");
    return error_;
  }
  const uint32_t length = GetU32(header);
  if (length > limits_.max_frame_bytes) {
    error_ = RecordError(absl::StatusCode::kResourceExhausted,
                         absl::StrCat("frame length ", length, " exceeds the limit of ",
                                      limits_.max_frame_bytes));
    return error_;
  }
  if (length > left - kRecordHeaderBytes) {
    error_ = RecordError(absl::StatusCode::kDataLoss,
                         absl::StrCat("truncated frame: ", length, " bytes stated, ",
                                      left - kRecordHeaderBytes, " left"));
    return error_;
  }
  buffer_.assign(header + 8, kRecordHeaderBytes - 8);
  buffer_.resize(kRecordHeaderBytes - 8 + length);
  if (std::fread(buffer_.data() + (kRecordHeaderBytes - 8), 1, length, file_) != length) {
    error_ = RecordError(absl::StatusCode::kDataLoss, "read failed in the frame");
    return error_;
  }
  const uint32_t stored = GetU32(header + 4);
  const uint32_t computed = Crc32(buffer_);
  if (stored != computed) {
    error_ = RecordError(absl::StatusCode::kDataLoss,
                         absl::StrFormat("checksum mismatch (stored 0x%08x, computed 0x%08x)",
                                         stored, computed));
    return error_;
  }
  if (!out->frame.ParseFromArray(buffer_.data() + (kRecordHeaderBytes - 8),
                                 static_cast<int>(length))) {
    error_ = RecordError(absl::StatusCode::kDataLoss,
                         "the frame does not parse as smoke.v1.Frame");
    return error_;
  }
  out->index = index_;
  out->offset = offset_;
  out->receive_time_unix_us = GetI64(header + 8);
  out->tick_time_unix_us = GetI64(header + 16);
  out->frame_bytes = length;
  offset_ += kRecordHeaderBytes + length;
  ++index_;
  return true;
}

}  // namespace smoke::client
