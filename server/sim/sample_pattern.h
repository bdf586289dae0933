// SamplePattern: the 46 sample vectors of the multi-sampling model, in cell units.
//
//   level 1: the 26 neighbours (-1..1)^3 \ 0          -> samples [0, 26)
//   level 2: (+-2, 0, 0)... axes and (+-2, +-2, +-2)   -> samples [26, 40)
//   level 3: (+-3, 0, 0)... axes                      -> samples [40, 46)
//
// Vectors are integer cell offsets, so a particle in cell c samples cell c + s_j whatever its
// position inside c. Within each level the vectors come in +/- pairs, so the pattern is
// symmetric: sum_j s_j = 0 over any number of whole levels.
//
// Each sample's term carries a level weight (`weight`): 1 for levels 1 and 3, kLevelTwoWeight
// for level 2. A density ripple rho0 + eps cos(k y) along an axis makes the sampled gradient
// push particles by G(k) = sum_j w_j s_y sin(k s_y) per unit of f' eps: level 1 gives 18 sin k
// (18 samples at s_y = +-1), level 2 40 w2 sin k cos k (10 samples at s_y = +-2). Smoke spreads
// from dense to thin only while G(k) >= 0 at every wavelength; with equal weights G < 0 for
// cell-scale ripples (k > 2.04, wavelengths under 3.1 cells), which grow into stripes of
// alternating rows. w2 = 9/20 is the largest weight that keeps G >= 0 for every k: G = 18 sin k
// (1 + cos k), the level-1 response smoothed by a [1 2 1] filter; with level 3 (6 sin 3k) added
// G stays >= 8.6 sin k. See docs/model.md for what the stripes did to the layer height.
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
  float weight = 1.0f;  // the level weight of this sample's term (above)
};

inline constexpr int kSampleCount = 46;
inline constexpr int kMaxSampleLevels = 3;
// The level-2 weight that keeps the sampled gradient diffusive at every wavelength (above).
inline constexpr float kLevelTwoWeight = 9.0f / 20.0f;

// Samples used with `levels` levels: 26, 40 or 46 (levels clamped to [1, 3]).
int SampleCountForLevels(int levels);

// The pattern, ordered by level as above.
const std::array<SampleVector, kSampleCount>& SamplePattern();

}  // namespace smoke::sim

#endif  // SMOKE_SERVER_SIM_SAMPLE_PATTERN_H_
