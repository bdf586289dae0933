// The state files of smoke-server --state_dir (server/service/state_store.h): round trip, atomic
// replacement, and every kind of bad file refused with its own status, then moved aside.
#include "server/service/state_store.h"

#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/server/test_server.h"
#include "tests/support/status_matchers.h"

namespace smoke::service {
namespace {

using ::smoke::testing::IsOk;
using ::smoke::testing::StatusIs;
using ::smoke::testing::TempDir;

smoke::v1::RoomStateFile SampleState(const std::string& id) {
  smoke::v1::RoomStateFile state;
  state.set_room_id(id);
  *state.mutable_scenario() = smoke::testing::SmallScenario();
  state.set_time_scale(2.0);
  state.set_paused(true);
  smoke::v1::SavedSimulation* sim = state.mutable_simulation();
  sim->set_step(1234);
  for (int i = 0; i < 1000; ++i) {
    sim->mutable_particles()->add_x_m(0.001f * static_cast<float>(i));
    sim->mutable_particles()->add_id(static_cast<uint32_t>(i));
  }
  return state;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

void WriteAll(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

bool Exists(const std::string& path) { return ::access(path.c_str(), F_OK) == 0; }

void PutU32(uint32_t v, std::string* bytes, size_t at) {
  for (int b = 0; b < 4; ++b) (*bytes)[at + static_cast<size_t>(b)] = static_cast<char>(v >> (8 * b));
}

TEST(PersistenceStateFileTest, RoundTripsEveryField) {
  const smoke::v1::RoomStateFile state = SampleState("room-1");
  absl::StatusOr<std::string> bytes = EncodeStateFile(state);
  ASSERT_THAT(bytes.status(), IsOk());
  EXPECT_EQ(bytes->substr(0, 8), "SMOKEST\n");
  EXPECT_EQ(bytes->size(), kStateHeaderBytes + state.ByteSizeLong());
  absl::StatusOr<smoke::v1::RoomStateFile> back = DecodeStateFile(*bytes);
  ASSERT_THAT(back.status(), IsOk());
  EXPECT_EQ(back->SerializeAsString(), state.SerializeAsString());
}

TEST(PersistenceStateFileTest, Crc32cMatchesTheStandardCheckValue) {
  EXPECT_EQ(Crc32c("123456789"), 0xe3069283u);  // RFC 3720 / the CRC catalogue's check value
  EXPECT_EQ(Crc32c(""), 0u);
}

TEST(PersistenceStateFileTest, RejectsTruncatedFiles) {
  const std::string bytes = *EncodeStateFile(SampleState("r"));
  EXPECT_THAT(DecodeStateFile(bytes.substr(0, 11)).status(),
              StatusIs(absl::StatusCode::kDataLoss,
                       "truncated: 11 bytes, shorter than the 20-byte header"));
  const size_t payload = bytes.size() - kStateHeaderBytes;
  EXPECT_THAT(DecodeStateFile(bytes.substr(0, bytes.size() - 7)).status(),
              StatusIs(absl::StatusCode::kDataLoss,
                       absl::StrCat("truncated: the header states ", payload,
                                    " payload bytes, the file has ", payload - 7)));
  EXPECT_THAT(DecodeStateFile(bytes + "xyz").status(),
              StatusIs(absl::StatusCode::kDataLoss, "trailing bytes"));
}

TEST(PersistenceStateFileTest, RejectsCorruptFiles) {
  const std::string bytes = *EncodeStateFile(SampleState("r"));
  std::string magic = bytes;
  magic[0] = 'X';
  EXPECT_THAT(DecodeStateFile(magic).status(),
              StatusIs(absl::StatusCode::kDataLoss, "not a smoke state file (bad magic)"));
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x10;
  EXPECT_THAT(DecodeStateFile(flipped).status(),
              StatusIs(absl::StatusCode::kDataLoss, "checksum mismatch"));
  // A payload that is not a RoomStateFile, with a correct checksum: field 1 as a varint of a
  // length-delimited field's tag is a wire-type error.
  std::string garbage = bytes.substr(0, kStateHeaderBytes) + std::string("\x0a\xff\xff\xff\x0f", 5);
  PutU32(5, &garbage, 12);
  PutU32(Crc32c(garbage.substr(kStateHeaderBytes)), &garbage, 16);
  EXPECT_THAT(DecodeStateFile(garbage).status(),
              StatusIs(absl::StatusCode::kDataLoss, "payload is not a smoke.v1.RoomStateFile"));
}

TEST(PersistenceStateFileTest, RejectsOtherVersionsAndOversizedFiles) {
  std::string bytes = *EncodeStateFile(SampleState("r"));
  std::string version = bytes;
  PutU32(2, &version, 8);
  EXPECT_THAT(DecodeStateFile(version).status(),
              StatusIs(absl::StatusCode::kFailedPrecondition,
                       "format version 2; this server reads version 1"));
  std::string oversized = bytes;
  PutU32(0xfffffff0u, &oversized, 12);
  EXPECT_THAT(DecodeStateFile(oversized).status(),
              StatusIs(absl::StatusCode::kResourceExhausted,
                       "oversized: the header states 4294967280 payload bytes"));
}

TEST(PersistenceStateStoreTest, SavesAtomicallyAndLoadsBack) {
  TempDir dir;
  absl::StatusOr<std::unique_ptr<StateStore>> store = StateStore::Open(dir.path() + "/state");
  ASSERT_THAT(store.status(), IsOk());
  const smoke::v1::RoomStateFile state = SampleState("a.b-c_1");
  ASSERT_THAT((*store)->Save(state), IsOk());
  const std::string path = (*store)->PathOf("a.b-c_1");
  EXPECT_EQ(path, dir.path() + "/state/room-a.b-c_1.smokestate");
  EXPECT_FALSE(Exists(path + ".tmp"));
  absl::StatusOr<smoke::v1::RoomStateFile> back = (*store)->Load(path);
  ASSERT_THAT(back.status(), IsOk());
  EXPECT_EQ(back->simulation().step(), 1234u);
  // A second save replaces the first.
  smoke::v1::RoomStateFile later = state;
  later.mutable_simulation()->set_step(2000);
  ASSERT_THAT((*store)->Save(later), IsOk());
  EXPECT_EQ((*store)->Load(path)->simulation().step(), 2000u);
  ASSERT_THAT((*store)->Remove("a.b-c_1"), IsOk());
  EXPECT_FALSE(Exists(path));
  EXPECT_THAT((*store)->Remove("a.b-c_1"), IsOk());
  EXPECT_THAT((*store)->Load(path).status(), StatusIs(absl::StatusCode::kNotFound, path));
}

TEST(PersistenceStateStoreTest, LoadAllSkipsAndMovesAsideBadFiles) {
  TempDir dir;
  absl::StatusOr<std::unique_ptr<StateStore>> store = StateStore::Open(dir.path());
  ASSERT_THAT(store.status(), IsOk());
  ASSERT_THAT((*store)->Save(SampleState("good")), IsOk());
  ASSERT_THAT((*store)->Save(SampleState("cut")), IsOk());
  const std::string cut = (*store)->PathOf("cut");
  const std::string cut_bytes = ReadAll(cut);
  WriteAll(cut, cut_bytes.substr(0, cut_bytes.size() / 2));
  // A file whose content names another room than its name.
  WriteAll((*store)->PathOf("renamed"), *EncodeStateFile(SampleState("other")));
  // An interrupted save and a file that is not a room's.
  WriteAll((*store)->PathOf("good") + ".tmp", "partial");
  WriteAll(dir.path() + "/notes.txt", "not a state file");

  StateStore::Loaded loaded = (*store)->LoadAll();
  ASSERT_EQ(loaded.rooms.size(), 1u);
  EXPECT_EQ(loaded.rooms[0].room_id(), "good");
  ASSERT_EQ(loaded.problems.size(), 2u);
  EXPECT_THAT(loaded.problems[0], ::testing::HasSubstr("DATA_LOSS: truncated"));
  EXPECT_THAT(loaded.problems[0], ::testing::HasSubstr("moved aside"));
  EXPECT_THAT(loaded.problems[1],
              ::testing::HasSubstr("the file holds room \"other\", its name says \"renamed\""));
  EXPECT_TRUE(Exists(cut + ".corrupt"));
  EXPECT_FALSE(Exists(cut));
  EXPECT_FALSE(Exists((*store)->PathOf("good") + ".tmp"));
  EXPECT_TRUE(Exists(dir.path() + "/notes.txt"));
  // The next start sees only the good room, and nothing to complain about.
  StateStore::Loaded again = (*store)->LoadAll();
  EXPECT_EQ(again.rooms.size(), 1u);
  EXPECT_TRUE(again.problems.empty());
}

TEST(PersistenceStateStoreTest, OpenRefusesWhatIsNotAWritableDirectory) {
  TempDir dir;
  const std::string file = dir.Write("plain", "x");
  EXPECT_THAT(StateStore::Open(file).status(),
              StatusIs(absl::StatusCode::kFailedPrecondition, "is not a directory"));
  EXPECT_THAT(StateStore::Open("").status(),
              StatusIs(absl::StatusCode::kInvalidArgument, "--state_dir: empty path"));
  EXPECT_THAT(StateStore::Open(dir.path() + "/no/such/parent").status(),
              StatusIs(absl::StatusCode::kFailedPrecondition, "cannot create"));
}

}  // namespace
}  // namespace smoke::service
