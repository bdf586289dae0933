// Particle subset: the stable choice of which particles to send when a room holds more than a
// client's particle budget.
//
//   ParticleSubset subset;
//   subset.Select(ids, /*budget=*/10000, &selected);   // indices into `ids`
//   double weight = double(ids.size()) / selected.size();   // particles each sent one stands for
//
// The subset is the `budget` particles whose SubsetHash(id) is smallest. The hash depends on the
// id alone, so the same particles are chosen frame after frame and a client can interpolate
// them: a particle leaves the subset only when it dies or when new particles with smaller
// hashes push it out (the room fills), and joins it only when particles with smaller hashes
// die (the room clears). Because the hash mixes the bits of the id, the subset is an unbiased sample of the
// room: no region or age is favoured.
//
// Thread-safety: thread-compatible; Select reuses the object's buffers, so that a steady budget
// allocates nothing after the first frames.
#ifndef SMOKE_CODEC_PARTICLE_SUBSET_H_
#define SMOKE_CODEC_PARTICLE_SUBSET_H_

#include <cstddef>
#include <cstdint>
#include <vector>

#include "absl/types/span.h"

namespace smoke::codec {

// A bijective mix of the 32 bits of `id` (the murmur3 finaliser): distinct ids, distinct hashes.
inline constexpr uint32_t SubsetHash(uint32_t id) {
  uint32_t h = id;
  h ^= h >> 16;
  h *= 0x85ebca6bu;
  h ^= h >> 13;
  h *= 0xc2b2ae35u;
  h ^= h >> 16;
  return h;
}

class ParticleSubset {
 public:
  // Replaces `*selected` with the indices (ascending) of the min(budget, ids.size()) particles
  // with the smallest SubsetHash(id); equal ids are ordered by index. budget == 0 selects all.
  // `ids.size()` must be below 2^32.
  void Select(absl::Span<const uint32_t> ids, size_t budget, std::vector<uint32_t>* selected);

 private:
  std::vector<uint64_t> keys_;
};

}  // namespace smoke::codec

#endif  // SMOKE_CODEC_PARTICLE_SUBSET_H_
