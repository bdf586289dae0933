#include "client/frame_recording.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"
#include "tests/server/test_server.h"
#include "tests/support/status_matchers.h"

namespace smoke::client {
namespace {

using ::smoke::testing::StatusIs;

smoke::v1::Frame TestFrame(uint64_t tick) {
  smoke::v1::Frame frame;
  frame.set_room_id("kitchen");
  frame.set_tick(tick);
  frame.set_time_s(0.05 * static_cast<double>(tick));
  frame.set_keyframe(tick % 10 == 0);
  frame.mutable_grid()->set_nx(8);
  frame.mutable_grid()->set_payload(std::string(100 + tick, static_cast<char>(tick)));
  frame.mutable_metrics()->set_layer_height_m(2.0 - 0.01 * static_cast<double>(tick));
  smoke::v1::ProbeReading* probe = frame.mutable_metrics()->add_probes();
  probe->set_name("p1");
  probe->set_visibility_m(30.0 - static_cast<double>(tick));
  return frame;
}

smoke::v1::RoomInfo TestInfo() {
  smoke::v1::RoomInfo info;
  info.set_room_id("kitchen");
  info.set_scenario_name("small");
  info.mutable_size_m()->set_x(4.0);
  info.mutable_size_m()->set_y(2.5);
  info.mutable_size_m()->set_z(3.0);
  return info;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void WriteAll(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

// Writes frames 0..count-1 to `path`; returns the record offsets.
std::vector<uint64_t> WriteRecording(const std::string& path, int count) {
  absl::StatusOr<std::unique_ptr<FrameRecordingWriter>> writer =
      FrameRecordingWriter::Create(path, TestInfo());
  EXPECT_TRUE(writer.ok()) << writer.status();
  std::vector<uint64_t> offsets;
  for (int i = 0; i < count; ++i) {
    offsets.push_back((*writer)->bytes());
    EXPECT_TRUE((*writer)->Append(TestFrame(static_cast<uint64_t>(i)), 1'000'000 + i * 50'000,
                                  999'000 + i * 50'000)
                    .ok());
  }
  EXPECT_TRUE((*writer)->Close().ok());
  return offsets;
}

// Reads `path` to its end; the first error, or OK. `*frames` counts the good frames.
absl::Status ReadToEnd(const std::string& path, int* frames,
                       const RecordingReaderLimits& limits = {}) {
  *frames = 0;
  absl::StatusOr<std::unique_ptr<FrameRecordingReader>> reader =
      FrameRecordingReader::Open(path, limits);
  if (!reader.ok()) return reader.status();
  RecordedFrame recorded;
  while (true) {
    absl::StatusOr<bool> more = (*reader)->Next(&recorded);
    if (!more.ok()) return more.status();
    if (!*more) return absl::OkStatus();
    ++*frames;
  }
}

TEST(ClientFrameRecordingTest, Crc32IsTheIeeeChecksum) {
  EXPECT_EQ(Crc32("123456789"), 0xCBF43926u);  // the standard check value
  EXPECT_EQ(Crc32(""), 0u);
  EXPECT_EQ(Crc32("6789", Crc32("12345")), 0xCBF43926u);
}

TEST(ClientFrameRecordingTest, RoundTripKeepsFramesTimesAndRoomInfo) {
  testing::TempDir dir;
  const std::string path = dir.path() + "/r.smkrec";
  const std::vector<uint64_t> offsets = WriteRecording(path, 12);
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<FrameRecordingReader> reader,
                             FrameRecordingReader::Open(path));
  EXPECT_EQ(reader->room_info().SerializeAsString(), TestInfo().SerializeAsString());
  EXPECT_EQ(reader->file_bytes(), std::filesystem::file_size(path));
  RecordedFrame recorded;
  for (int i = 0; i < 12; ++i) {
    SMOKE_ASSERT_OK_AND_ASSIGN(bool more, reader->Next(&recorded));
    ASSERT_TRUE(more) << i;
    EXPECT_EQ(recorded.index, static_cast<uint64_t>(i));
    EXPECT_EQ(recorded.offset, offsets[static_cast<size_t>(i)]);
    EXPECT_EQ(recorded.receive_time_unix_us, 1'000'000 + i * 50'000);
    EXPECT_EQ(recorded.tick_time_unix_us, 999'000 + i * 50'000);
    EXPECT_EQ(recorded.frame.SerializeAsString(),
              TestFrame(static_cast<uint64_t>(i)).SerializeAsString());
    EXPECT_EQ(recorded.frame_bytes, TestFrame(static_cast<uint64_t>(i)).ByteSizeLong());
  }
  SMOKE_ASSERT_OK_AND_ASSIGN(bool more, reader->Next(&recorded));
  EXPECT_FALSE(more);
}

TEST(ClientFrameRecordingTest, CorruptAndTruncatedFilesNameTheFrameAndOffset) {
  testing::TempDir dir;
  const std::string good_path = dir.path() + "/good.smkrec";
  const std::vector<uint64_t> offsets = WriteRecording(good_path, 3);
  const std::string good = ReadAll(good_path);
  const size_t info_bytes = TestInfo().ByteSizeLong();
  ASSERT_EQ(offsets[0], kRecordingHeaderBytes + info_bytes);

  auto with = [&good](size_t at, std::string bytes) {
    std::string out = good;
    out.replace(at, bytes.size(), bytes);
    return out;
  };
  auto le32 = [](uint32_t v) {
    std::string out;
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFFu));
    return out;
  };
  // A record whose checksum is right but whose bytes are not a Frame.
  std::string garbage_record = le32(3) + le32(0) + std::string(16, '\0') + "\xff\xff\xff";
  const uint32_t crc = Crc32(absl::string_view(garbage_record).substr(8));
  garbage_record.replace(4, 4, le32(crc));

  struct Case {
    std::string name;
    std::string bytes;
    absl::StatusCode code;
    std::string message;
    int good_frames;
  };
  const uint64_t f1 = offsets[1];
  const uint64_t f2 = offsets[2];
  const std::vector<Case> cases = {
      {"empty", "", absl::StatusCode::kDataLoss, "truncated file header: 0 bytes", 0},
      {"short header", good.substr(0, 10), absl::StatusCode::kDataLoss,
       "truncated file header: 10 bytes", 0},
      {"wrong magic", with(0, "SMOKEREX"), absl::StatusCode::kInvalidArgument,
       "not a smoke recording", 0},
      {"future version", with(8, le32(2)), absl::StatusCode::kUnimplemented,
       "recording format version 2", 0},
      {"room info too long", with(12, le32(2u << 20)), absl::StatusCode::kResourceExhausted,
       "room info length 2097152 at byte 12", 0},
      {"room info truncated", good.substr(0, kRecordingHeaderBytes + 5),
       absl::StatusCode::kDataLoss, "truncated room info", 0},
      {"room info corrupt", with(kRecordingHeaderBytes, "\xff\xff"), absl::StatusCode::kDataLoss,
       "does not parse as smoke.v1.RoomInfo", 0},
      {"record header truncated", good.substr(0, f1 + 10), absl::StatusCode::kDataLoss,
       absl::StrCat("frame 1 at byte ", f1, ": truncated record header: 10 of 24 bytes"), 1},
      {"frame truncated", good.substr(0, f2 + 30), absl::StatusCode::kDataLoss,
       absl::StrCat("frame 2 at byte ", f2, ": truncated frame"), 2},
      {"payload bit flip", with(f1 + kRecordHeaderBytes + 20, "\x5a"), absl::StatusCode::kDataLoss,
       absl::StrCat("frame 1 at byte ", f1, ": checksum mismatch"), 1},
      {"receive time changed", with(f2 + 8, "\x01"), absl::StatusCode::kDataLoss,
       absl::StrCat("frame 2 at byte ", f2, ": checksum mismatch"), 2},
      {"length over the limit", with(offsets[0], le32(0xFFFFFFF0u)),
       absl::StatusCode::kResourceExhausted,
       absl::StrCat("frame 0 at byte ", offsets[0], ": frame length 4294967280 exceeds"), 0},
      {"not a frame", good.substr(0, f1) + garbage_record, absl::StatusCode::kDataLoss,
       absl::StrCat("frame 1 at byte ", f1, ": the frame does not parse"), 1},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string path = dir.path() + "/case.smkrec";
    WriteAll(path, c.bytes);
    int frames = -1;
    EXPECT_THAT(ReadToEnd(path, &frames), StatusIs(c.code, c.message));
    EXPECT_EQ(frames, c.good_frames);
    EXPECT_THAT(ReadToEnd(path, &frames), StatusIs(c.code, path));  // messages start with it
  }
  int frames = 0;
  EXPECT_THAT(ReadToEnd(dir.path() + "/missing.smkrec", &frames),
              StatusIs(absl::StatusCode::kNotFound, "missing.smkrec"));
  EXPECT_THAT(ReadToEnd(dir.path(), &frames), StatusIs(absl::StatusCode::kInvalidArgument, ""));
  // A reader's smaller limit applies to the record lengths.
  RecordingReaderLimits small;
  small.max_frame_bytes = 64;
  EXPECT_THAT(ReadToEnd(good_path, &frames, small),
              StatusIs(absl::StatusCode::kResourceExhausted, "exceeds the limit of 64"));
}

TEST(ClientFrameRecordingTest, EveryTruncationIsAnErrorOrACleanEnd) {
  testing::TempDir dir;
  const std::string good_path = dir.path() + "/good.smkrec";
  const std::vector<uint64_t> offsets = WriteRecording(good_path, 4);
  const std::string good = ReadAll(good_path);
  const std::string path = dir.path() + "/cut.smkrec";
  for (size_t length = 0; length <= good.size(); ++length) {
    WriteAll(path, good.substr(0, length));
    int frames = 0;
    const absl::Status status = ReadToEnd(path, &frames);
    // Clean ends only where a record ends; every other cut is DataLoss.
    int complete = 0;
    bool at_boundary = length == offsets[0];
    for (size_t i = 0; i < offsets.size(); ++i) {
      const uint64_t end = i + 1 < offsets.size() ? offsets[i + 1] : good.size();
      if (length >= end) complete = static_cast<int>(i) + 1;
      if (length == end) at_boundary = true;
    }
    if (at_boundary) {
      EXPECT_TRUE(status.ok()) << length << ": " << status;
    } else {
      EXPECT_EQ(status.code(), absl::StatusCode::kDataLoss) << length << ": " << status;
    }
    EXPECT_EQ(frames, complete) << length;
  }
}

TEST(ClientFrameRecordingTest, WriterReportsUnwritablePathsAndUseAfterClose) {
  testing::TempDir dir;
  EXPECT_THAT(FrameRecordingWriter::Create(dir.path() + "/no/such/dir/r.smkrec", TestInfo()),
              StatusIs(absl::StatusCode::kNotFound, "no/such/dir/r.smkrec"));
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<FrameRecordingWriter> writer,
                             FrameRecordingWriter::Create(dir.path() + "/r.smkrec", TestInfo()));
  ASSERT_TRUE(writer->Close().ok());
  EXPECT_THAT(writer->Append(TestFrame(0), 0, 0),
              StatusIs(absl::StatusCode::kFailedPrecondition, "Append after Close"));
}

}  // namespace
}  // namespace smoke::client
