#include "codec/particle_subset.h"

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <set>
#include <vector>

#include "gtest/gtest.h"

namespace smoke::codec {
namespace {

std::vector<uint32_t> Ids(uint32_t first, uint32_t n) {
  std::vector<uint32_t> ids(n);
  std::iota(ids.begin(), ids.end(), first);
  return ids;
}

std::set<uint32_t> SelectedIds(const std::vector<uint32_t>& ids, size_t budget) {
  ParticleSubset subset;
  std::vector<uint32_t> selected;
  subset.Select(ids, budget, &selected);
  std::set<uint32_t> out;
  for (uint32_t i : selected) out.insert(ids[i]);
  return out;
}

TEST(ParticleSubsetTest, NoBudgetOrEnoughBudgetSelectsAll) {
  ParticleSubset subset;
  std::vector<uint32_t> selected;
  const std::vector<uint32_t> ids = Ids(10, 100);
  subset.Select(ids, 0, &selected);
  EXPECT_EQ(selected, Ids(0, 100));
  subset.Select(ids, 100, &selected);
  EXPECT_EQ(selected, Ids(0, 100));
  subset.Select({}, 5, &selected);
  EXPECT_TRUE(selected.empty());
}

TEST(ParticleSubsetTest, SelectsExactlyTheBudgetWithTheSmallestHashes) {
  const std::vector<uint32_t> ids = Ids(1000, 5000);
  ParticleSubset subset;
  std::vector<uint32_t> selected;
  subset.Select(ids, 700, &selected);
  ASSERT_EQ(selected.size(), 700u);
  EXPECT_TRUE(std::is_sorted(selected.begin(), selected.end()));
  uint32_t worst_selected = 0;
  std::vector<bool> in(ids.size(), false);
  for (uint32_t i : selected) {
    in[i] = true;
    worst_selected = std::max(worst_selected, SubsetHash(ids[i]));
  }
  for (size_t i = 0; i < ids.size(); ++i) {
    if (!in[i]) {
      EXPECT_GT(SubsetHash(ids[i]), worst_selected);
    }
  }
}

TEST(ParticleSubsetTest, DependsOnIdsNotOnOrder) {
  std::vector<uint32_t> ids = Ids(0, 3000);
  const std::set<uint32_t> a = SelectedIds(ids, 300);
  std::reverse(ids.begin(), ids.end());
  std::rotate(ids.begin(), ids.begin() + 1234, ids.end());
  EXPECT_EQ(SelectedIds(ids, 300), a);
}

TEST(ParticleSubsetTest, IsStableAsTheRoomFills) {
  // 10k alive, 1k sent; 100 more particles arrive: at most ~100 * 1k / 10k (about 10) leave.
  const std::set<uint32_t> before = SelectedIds(Ids(0, 10000), 1000);
  const std::set<uint32_t> after = SelectedIds(Ids(0, 10100), 1000);
  size_t kept = 0;
  for (uint32_t id : before) kept += after.count(id);
  EXPECT_GE(kept, 975u);
  // Particles that die leave, the others stay (plus replacements).
  std::vector<uint32_t> survivors;
  for (uint32_t id = 0; id < 10000; ++id) {
    if (id % 10 != 0) survivors.push_back(id);
  }
  const std::set<uint32_t> later = SelectedIds(survivors, 1000);
  for (uint32_t id : before) {
    if (id % 10 != 0) {
      EXPECT_EQ(later.count(id), 1u) << id;
    }
  }
}

TEST(ParticleSubsetTest, IsAnUnbiasedSampleOfIds) {
  // Ids are emission serial numbers: old and young particles must be sampled alike.
  const std::set<uint32_t> s = SelectedIds(Ids(0, 100000), 10000);
  size_t old_half = 0;
  for (uint32_t id : s) old_half += id < 50000 ? 1 : 0;
  EXPECT_NEAR(static_cast<double>(old_half), 5000.0, 300.0);
}

}  // namespace
}  // namespace smoke::codec
