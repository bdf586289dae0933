#include "codec/particle_subset.h"

#include <algorithm>

namespace smoke::codec {

void ParticleSubset::Select(absl::Span<const uint32_t> ids, size_t budget,
                            std::vector<uint32_t>* selected) {
  const size_t n = ids.size();
  selected->clear();
  if (budget == 0 || budget >= n) {
    selected->resize(n);
    for (size_t i = 0; i < n; ++i) (*selected)[i] = static_cast<uint32_t>(i);
    return;
  }
  // (hash, index) in one word: unique keys, so the choice never depends on the algorithm.
  keys_.resize(n);
  for (size_t i = 0; i < n; ++i) keys_[i] = uint64_t{SubsetHash(ids[i])} << 32 | i;
  std::nth_element(keys_.begin(), keys_.begin() + static_cast<std::ptrdiff_t>(budget), keys_.end());
  selected->resize(budget);
  for (size_t i = 0; i < budget; ++i) (*selected)[i] = static_cast<uint32_t>(keys_[i]);
  std::sort(selected->begin(), selected->end());
}

}  // namespace smoke::codec
