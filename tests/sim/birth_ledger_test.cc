#include "server/sim/birth_ledger.h"

#include <cstdint>

#include "gtest/gtest.h"

namespace smoke::sim {
namespace {

constexpr int64_t kWrap = int64_t{1} << 32;

uint32_t IdOf(int64_t serial) { return static_cast<uint32_t>(serial); }

TEST(BirthLedgerTest, LooksUpTheValueOfTheBurstAParticleWasBornIn) {
  BirthLedger ledger;
  ledger.Add(100, 10, 5.0f);  // serials 100..109
  ledger.Add(110, 5, 7.0f);   // 110..114
  const int64_t next = 115;
  EXPECT_EQ(ledger.entries(), 2u);
  EXPECT_EQ(ledger.Lookup(100, next), 5.0f);
  EXPECT_EQ(ledger.Lookup(109, next), 5.0f);
  EXPECT_EQ(ledger.Lookup(110, next), 7.0f);
  EXPECT_EQ(ledger.Lookup(114, next), 7.0f);
  // No entry: before the first burst (a bare source's or a restored particle).
  EXPECT_EQ(ledger.Lookup(99, next), 0.0f);
  EXPECT_EQ(ledger.Lookup(0, next), 0.0f);
}

TEST(BirthLedgerTest, GapsBetweenBurstsHaveNoValue) {
  BirthLedger ledger;
  ledger.Add(0, 4, 1.0f);
  ledger.Add(10, 4, 2.0f);  // 4..9 were born without an entry (a bare source)
  EXPECT_EQ(ledger.entries(), 2u);
  EXPECT_EQ(ledger.Lookup(3, 14), 1.0f);
  EXPECT_EQ(ledger.Lookup(4, 14), 0.0f);
  EXPECT_EQ(ledger.Lookup(9, 14), 0.0f);
  EXPECT_EQ(ledger.Lookup(10, 14), 2.0f);
  EXPECT_EQ(ledger.Lookup(13, 14), 2.0f);
}

TEST(BirthLedgerTest, ContiguousBurstsWithTheSameValueMerge) {
  BirthLedger ledger;
  ledger.Add(0, 10, 3.0f);
  ledger.Add(10, 10, 3.0f);  // continues it with the same value: merged
  EXPECT_EQ(ledger.entries(), 1u);
  ledger.Add(20, 10, 4.0f);  // another value
  EXPECT_EQ(ledger.entries(), 2u);
  ledger.Add(35, 5, 4.0f);  // the same value after a gap
  EXPECT_EQ(ledger.entries(), 3u);
  ledger.Add(40, 0, 9.0f);  // nothing born: nothing recorded
  EXPECT_EQ(ledger.entries(), 3u);
  for (int64_t s = 0; s < 20; ++s) EXPECT_EQ(ledger.Lookup(IdOf(s), 40), 3.0f) << s;
  for (int64_t s = 20; s < 30; ++s) EXPECT_EQ(ledger.Lookup(IdOf(s), 40), 4.0f) << s;
  EXPECT_EQ(ledger.Lookup(32, 40), 0.0f);
  EXPECT_EQ(ledger.Lookup(39, 40), 4.0f);
}

TEST(BirthLedgerTest, MergeNeverOverflowsTheCount) {
  BirthLedger ledger;
  ledger.Add(0, UINT32_MAX, 1.0f);
  ledger.Add(UINT32_MAX, 2, 1.0f);  // would overflow a merged count: a second entry
  EXPECT_EQ(ledger.entries(), 2u);
  const int64_t next = int64_t{UINT32_MAX} + 2;
  EXPECT_EQ(ledger.Lookup(IdOf(next - 1), next), 1.0f);
  EXPECT_EQ(ledger.Lookup(IdOf(next - 2), next), 1.0f);
  EXPECT_EQ(ledger.Lookup(IdOf(next - 3), next), 1.0f);
}

TEST(BirthLedgerTest, PruneDropsTheEntriesOfParticlesAllGone) {
  BirthLedger ledger;
  ledger.Add(0, 10, 1.0f);   // 0..9
  ledger.Add(10, 10, 2.0f);  // 10..19
  ledger.Add(20, 10, 3.0f);  // 20..29
  ledger.Prune(10);  // the first entry ends before 10
  EXPECT_EQ(ledger.entries(), 2u);
  EXPECT_EQ(ledger.Lookup(5, 30), 0.0f);
  EXPECT_EQ(ledger.Lookup(10, 30), 2.0f);
  ledger.Prune(15);  // 15..19 still alive: the entry stays
  EXPECT_EQ(ledger.entries(), 2u);
  EXPECT_EQ(ledger.Lookup(19, 30), 2.0f);
  ledger.Prune(30);
  EXPECT_EQ(ledger.entries(), 0u);
  EXPECT_EQ(ledger.Lookup(25, 30), 0.0f);
  ledger.Add(30, 1, 4.0f);
  ledger.Clear();
  EXPECT_EQ(ledger.entries(), 0u);
}

TEST(BirthLedgerTest, SerialUnwrapsAnIdAgainstTheNextSerial) {
  EXPECT_EQ(BirthLedger::Serial(5, 10), 5);
  EXPECT_EQ(BirthLedger::Serial(9, 10), 9);
  // The id the next birth will take belongs to the particle 2^32 births older.
  EXPECT_EQ(BirthLedger::Serial(10, 10 + kWrap), 10);
  // Past the wrap: low ids are new, high ids from before the wrap.
  const int64_t next = kWrap + 5;
  EXPECT_EQ(BirthLedger::Serial(3, next), kWrap + 3);
  EXPECT_EQ(BirthLedger::Serial(0, next), kWrap);
  EXPECT_EQ(BirthLedger::Serial(UINT32_MAX, next), kWrap - 1);
  EXPECT_EQ(BirthLedger::Serial(UINT32_MAX - 10, next), kWrap - 11);
  // Several wraps in.
  EXPECT_EQ(BirthLedger::Serial(7, 3 * kWrap + 8), 3 * kWrap + 7);
}

TEST(BirthLedgerTest, LookupWorksAcrossThe32BitIdWrap) {
  BirthLedger ledger;
  ledger.Add(kWrap - 6, 4, 10.0f);  // 2^32-6 .. 2^32-3
  ledger.Add(kWrap - 2, 6, 20.0f);  // 2^32-2 .. 2^32+3: straddles the wrap
  ledger.Add(kWrap + 4, 3, 30.0f);  // 2^32+4 .. 2^32+6
  const int64_t next = kWrap + 7;
  EXPECT_EQ(ledger.Lookup(IdOf(kWrap - 6), next), 10.0f);
  EXPECT_EQ(ledger.Lookup(IdOf(kWrap - 3), next), 10.0f);
  EXPECT_EQ(ledger.Lookup(UINT32_MAX - 1, next), 20.0f);  // serial 2^32-2
  EXPECT_EQ(ledger.Lookup(UINT32_MAX, next), 20.0f);      // 2^32-1
  EXPECT_EQ(ledger.Lookup(0, next), 20.0f);               // 2^32
  EXPECT_EQ(ledger.Lookup(3, next), 20.0f);               // 2^32+3
  EXPECT_EQ(ledger.Lookup(4, next), 30.0f);
  EXPECT_EQ(ledger.Lookup(6, next), 30.0f);
  EXPECT_EQ(ledger.Lookup(IdOf(kWrap - 7), next), 0.0f);  // before the first entry
  // Pruning across the wrap keeps the straddling entry while any of it is alive.
  ledger.Prune(kWrap + 1);
  EXPECT_EQ(ledger.entries(), 2u);
  EXPECT_EQ(ledger.Lookup(IdOf(kWrap - 3), next), 0.0f);
  EXPECT_EQ(ledger.Lookup(1, next), 20.0f);
  EXPECT_EQ(ledger.Lookup(5, next), 30.0f);
}

}  // namespace
}  // namespace smoke::sim
