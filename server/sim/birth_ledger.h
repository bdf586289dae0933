// BirthLedger: a per-birth attribute of the particles, kept by id range instead of in the
// particles themselves. Every burst of births (one fire, one step) gets one entry: the serial
// of its first particle, how many, and the value they were born with (here the temperature
// rise of the smoke the plume delivered). A particle's value is then found from its id alone,
// so no backend (CPU or GPU) has to carry, sort or compact another array for it.
//
// Ids are the low 32 bits of the emission serial (Emitter::emitted()); Lookup unwraps an id
// against the newest serial, so the ledger works across the 2^32 wrap as long as no particle
// alive is more than 2^32 births old. Entries whose particles are all gone are dropped by
// Prune.
//
// Not thread-safe.
#ifndef SMOKE_SERVER_SIM_BIRTH_LEDGER_H_
#define SMOKE_SERVER_SIM_BIRTH_LEDGER_H_

#include <cstddef>
#include <cstdint>
#include <vector>

#include "absl/status/status.h"

namespace smoke::sim {

class BirthLedger {
 public:
  // Records `count` (> 0) births from serial `first_serial` on, born with `value`. Serials must
  // increase from one call to the next (they do: the emitter numbers its particles in order).
  void Add(int64_t first_serial, uint32_t count, float value);
  // The value particle `id` was born with; `next_serial` is the serial the next birth will get
  // (Emitter::emitted()). 0 for an id the ledger has no entry for (a particle restored from a
  // save, or one of a bare model source).
  float Lookup(uint32_t id, int64_t next_serial) const;
  // The serial of particle `id`, given the next serial to be issued.
  static int64_t Serial(uint32_t id, int64_t next_serial);
  // Drops the entries that end before `oldest_alive_serial`.
  void Prune(int64_t oldest_alive_serial);
  size_t entries() const { return entries_.size(); }
  void Clear() { entries_.clear(); }

  // The entries themselves, for saving a room.
  struct Entry {
    int64_t first_serial;
    uint32_t count;
    float value;
  };
  const std::vector<Entry>& entry_list() const { return entries_; }
  // Replaces the entries by a saved entry_list(). InvalidArgument when they are not what Add
  // makes (counts > 0, serials >= 0, ranges ascending and disjoint); unchanged then.
  absl::Status Restore(std::vector<Entry> entries);

 private:
  std::vector<Entry> entries_;  // first_serial ascending, ranges disjoint
};

}  // namespace smoke::sim

#endif  // SMOKE_SERVER_SIM_BIRTH_LEDGER_H_
