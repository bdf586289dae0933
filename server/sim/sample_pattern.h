// SamplePattern: the 46 sample vectors of the multi-sampling model, in cell units.
//
//   level 1: the 26 neighbours (-1..1)^3 \ 0          -> samples [0, 26)
//   level 2: (+-2, 0, 0)... axes and (+-2, +-2, +-2)   -> samples [26, 40)
//   level 3: (+-3, 0, 0)... axes                      -> samples [40, 46)
//
// Vectors are integer cell offsets, so a particle in cell c samples cell c + s_j whatever its
// position inside c. Within each level the vectors come in +/- pairs, so the pattern is
// symmetric: sum_j s_j = 0 over any number of whole levels.
#ifndef SMOKE_SERVER_SIM_SAMPLE_PATTERN_H_
#define SMOKE_SERVER_SIM_SAMPLE_PATTERN_H_

#include <array>
#include <cstdint>

namespace smoke::sim {

struct SampleVector {
  int dx = 0;
  int dy = 0;
  int dz = 0;
  int level = 1;
  float up = 0.0f;    // max(0, s_y / |s|): how much the sample points up
  float down = 0.0f;  // max(0, -s_y / |s|)
};

inline constexpr int kSampleCount = 46;
inline constexpr int kMaxSampleLevels = 3;

// Samples used with `levels` levels: 26, 40 or 46 (levels clamped to [1, 3]).
int SampleCountForLevels(int levels);

// The pattern, ordered by level as above.
const std::array<SampleVector, kSampleCount>& SamplePattern();

}  // namespace smoke::sim

#endif  // SMOKE_SERVER_SIM_SAMPLE_PATTERN_H_
