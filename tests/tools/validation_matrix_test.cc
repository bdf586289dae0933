// The validation matrix reader that bench_fidelity and bench_pareto share.
#include "bench/fidelity/validation_matrix.h"

#include <filesystem>
#include <fstream>
#include <string>

#include "gtest/gtest.h"

namespace smoke::bench {
namespace {

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = (std::filesystem::path(::testing::TempDir()) / name).string();
  std::ofstream(path) << text;
  return path;
}

TEST(ValidationMatrixTest, ResolvesSharedAndRepositoryPaths) {
  const std::string path = WriteFile("matrix_ok.csv",
                                     "# a comment\n"
                                     "case,split,reference,scenario,duration_s\n"
                                     "door,train,shared/door,scenarios/fds-door.textproto,180\n"
                                     "\n"
                                     "hall,test,validation/fds/hall,scenarios/fds-hall.textproto,90.5\n");
  absl::StatusOr<std::vector<MatrixCase>> m = ReadMatrix(path, "/ref", "/repo");
  ASSERT_TRUE(m.ok()) << m.status();
  ASSERT_EQ(m->size(), 2u);
  EXPECT_EQ((*m)[0].name, "door");
  EXPECT_EQ((*m)[0].split, "train");
  EXPECT_EQ((*m)[0].reference_dir, "/ref/door");
  EXPECT_EQ((*m)[0].scenario_path, "/repo/scenarios/fds-door.textproto");
  EXPECT_EQ((*m)[1].reference_dir, "/repo/validation/fds/hall");
  EXPECT_DOUBLE_EQ((*m)[1].duration_s, 90.5);

  absl::StatusOr<MatrixCase> hall = FindCase(*m, "hall");
  ASSERT_TRUE(hall.ok());
  EXPECT_EQ(hall->split, "test");
  EXPECT_TRUE(absl::IsNotFound(FindCase(*m, "atrium").status()));
}

TEST(ValidationMatrixTest, BadLinesNameTheirLine) {
  const char* bad[] = {
      "door,validate,shared/door,s.textproto,180\n",  // neither train nor test
      "door,train,shared/door,s.textproto,0\n",        // duration not > 0
      "door,train,shared/door,s.textproto\n",          // a field short
      "door,train,shared/door,s.textproto,long\n",     // not a number
  };
  for (const char* line : bad) {
    const std::string path =
        WriteFile("matrix_bad.csv", std::string("case,split,reference,scenario,duration_s\n") + line);
    absl::StatusOr<std::vector<MatrixCase>> m = ReadMatrix(path, "/ref", "/repo");
    ASSERT_FALSE(m.ok()) << line;
    EXPECT_TRUE(absl::IsInvalidArgument(m.status())) << line;
    EXPECT_NE(m.status().message().find("matrix_bad.csv:2:"), std::string::npos) << m.status();
  }
  EXPECT_TRUE(absl::IsNotFound(ReadMatrix("/nonexistent/matrix.csv", "/ref", "/repo").status()));
}

}  // namespace
}  // namespace smoke::bench
