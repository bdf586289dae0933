#include "server/sim/birth_ledger.h"

#include <algorithm>
#include <utility>

#include "absl/strings/str_cat.h"

namespace smoke::sim {

void BirthLedger::Add(int64_t first_serial, uint32_t count, float value) {
  if (count == 0) return;
  // Merge with the previous burst when it continues it with the same value (a steady fire).
  if (!entries_.empty()) {
    Entry& last = entries_.back();
    if (last.value == value && last.first_serial + last.count == first_serial &&
        last.count <= UINT32_MAX - count) {
      last.count += count;
      return;
    }
  }
  entries_.push_back({first_serial, count, value});
}

int64_t BirthLedger::Serial(uint32_t id, int64_t next_serial) {
  const uint32_t back = static_cast<uint32_t>(next_serial) - id;  // mod 2^32
  return next_serial - static_cast<int64_t>(back == 0 ? (uint64_t{1} << 32) : back);
}

float BirthLedger::Lookup(uint32_t id, int64_t next_serial) const {
  const int64_t serial = Serial(id, next_serial);
  auto it = std::upper_bound(entries_.begin(), entries_.end(), serial,
                             [](int64_t s, const Entry& e) { return s < e.first_serial; });
  if (it == entries_.begin()) return 0.0f;
  --it;
  return serial < it->first_serial + it->count ? it->value : 0.0f;
}

void BirthLedger::Prune(int64_t oldest_alive_serial) {
  auto keep = std::find_if(entries_.begin(), entries_.end(), [&](const Entry& e) {
    return e.first_serial + e.count > oldest_alive_serial;
  });
  entries_.erase(entries_.begin(), keep);
}

absl::Status BirthLedger::Restore(std::vector<Entry> entries) {
  int64_t end = 0;
  for (size_t i = 0; i < entries.size(); ++i) {
    const Entry& e = entries[i];
    if (e.count == 0 || e.first_serial < end) {
      return absl::InvalidArgumentError(absl::StrCat(
          "births[", i, "]: entries must have count > 0 and ascending, disjoint serials (first ",
          e.first_serial, ", count ", e.count, ", previous end ", end, ")"));
    }
    end = e.first_serial + e.count;
  }
  entries_ = std::move(entries);
  return absl::OkStatus();
}

}  // namespace smoke::sim
