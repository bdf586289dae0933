// The NFPA 92 filling correlations as an analytic family of validation cases
// (physics/nfpa92_filling.h): closed square spaces over A / H^2 1-14, H 2.5-12 m and fires of
// 50 kW to 5 MW, steady and t-squared, each with a floor-level leak, scored on the layer height
// up to the time the correlation stops applying (z / H = 0.2) or kMaxDurationS.
//
//   for (const Nfpa92Case& c : Nfpa92Family()) {
//     smoke::v1::Scenario s = Nfpa92Scenario(c);
//     FdsReference ref = Nfpa92Reference(c, s);  // soot50_m only: the correlation's height
//   }
//
// The correlation gives the height of the first indication of smoke; it is compared with the
// model's soot-50 % layer height, as the FDS cases are. Grids have kCellsUpTheHeight cells up
// the height, so every case is resolved alike.
#ifndef SMOKE_BENCH_FIDELITY_NFPA92_FAMILY_H_
#define SMOKE_BENCH_FIDELITY_NFPA92_FAMILY_H_

#include <string>
#include <vector>

#include "bench/fidelity/fds_reference.h"
#include "smoke/v1/scenario.pb.h"

namespace smoke::bench {

struct Nfpa92Case {
  std::string name;
  double height_m = 0.0;
  double aspect = 0.0;   // A / H^2
  double hrr_kw = 0.0;   // steady fires
  double alpha_kw_per_s2 = 0.0;  // t-squared fires (hrr_kw unused)
};

inline constexpr int kCellsUpTheHeight = 12;
inline constexpr double kMaxDurationS = 300.0;

const std::vector<Nfpa92Case>& Nfpa92Family();
// The scenario: the square space on its grid, the leak, the fire at the floor centre, two
// head-height probes (bench_fidelity's head_loc1 / head_loc2).
smoke::v1::Scenario Nfpa92Scenario(const Nfpa92Case& c);
// The correlation's layer height every second for the scenario's gridded floor area, up to
// Nfpa92DurationS.
FdsReference Nfpa92Reference(const Nfpa92Case& c, const smoke::v1::Scenario& scenario);
double Nfpa92DurationS(const Nfpa92Case& c, const smoke::v1::Scenario& scenario);

}  // namespace smoke::bench

#endif  // SMOKE_BENCH_FIDELITY_NFPA92_FAMILY_H_
