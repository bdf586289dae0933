// CompressionFlow: the gas is incompressible, so smoke packed beyond the target density is
// pushed out of the packed region as a whole, at once, instead of only as far as the
// multi-sampling term's samples reach.
//
// A particle stands for h^3 / rho0 of smoky gas, so a cell holding n > rho0 particles is
// over-full by the volume (n / rho0 - 1) h^3, and cells below rho0 are partly clear air that
// the smoke may displace. The full region is where the count averaged over the free cells of
// a cell's 3 x 3 x 3 neighbourhood is at least rho0: at a few particles per cell the raw counts
// scatter by +-sqrt(rho0), and a packed layer read cell by cell is riddled with cells "with
// room" that would take its excess locally instead of letting it drain through the layer's
// boundary. The flow that removes the excess over tau = `relaxation_s` is a potential flow
// u = -grad(p) with, in every full cell c,
//
//   sum over its free and open neighbours nb of (p_c - p_nb) = (n_c / rho0 - 1) h^2 / tau
//
// (the outward volume flux h sum (p_c - p_nb) equals the cell's own excess volume over tau; a
// full cell below rho0 takes in, so the region's net outflow is exactly its particles'
// excess), p = 0 in the other free cells and in open cells (the outside), no flux through solid
// cells. A packed layer under a ceiling then drains its excess through its lower boundary at
// the rate the excess arrives, whatever its depth in cells: the time the local term needs to
// even out a region grows as (size / h)^2, this one does not. A full region that touches no
// cell with room (a sealed room full of smoke) only evens out: its right-hand side is taken
// less its mean, the Neumann problem's solvability condition.
//
// The potential is solved by conjugate gradients from the previous solve's potential (warm
// start; the potential is part of a saved room, so a restored room solves the same). Each free
// cell's velocity is the mean of its two face velocities per axis, as the vent flow's
// (CellMap::SetVentFlux).
//
// Not thread-safe; one owner (the Simulation).
#ifndef SMOKE_SERVER_SIM_COMPRESSION_FLOW_H_
#define SMOKE_SERVER_SIM_COMPRESSION_FLOW_H_

#include <cstdint>
#include <vector>

#include "server/sim/cell_map.h"

namespace smoke::sim {

class CompressionFlow {
 public:
  // Conjugate-gradient stopping rule: |r| <= kRelativeTolerance |b|, or kMaxIterations.
  static constexpr double kRelativeTolerance = 1e-3;
  static constexpr int kMaxIterations = 400;

  // `cells` is borrowed and must outlive this object.
  explicit CompressionFlow(const CellMap& cells);

  // Solves the potential for `counts` (the interior particle counts, Solver::ReadDensity's
  // order), target density `rho0` (particles per cell) and relaxation time `relaxation_s`
  // (> 0). Returns the conjugate-gradient iterations taken.
  int Solve(const std::vector<uint32_t>& counts, double rho0, double relaxation_s);
  // Zeroes the potential (no particles, or the flow turned off).
  void Clear();

  // The velocity of every padded cell, 3 floats per cell (x, y, z, m/s), 0 outside the free
  // cells; resized to 3 * padded_cells().
  void Velocity(std::vector<float>* velocity) const;

  // The potential per interior cell (m^2/s, ReadDensity's order), for saving a room, and its
  // restore. SetPotential fails (returns false) for a vector of the wrong length or a
  // non-finite value, leaving the potential unchanged.
  const std::vector<double>& potential() const { return potential_; }
  bool SetPotential(const std::vector<double>& potential);

  // Whether the potential is zero everywhere (nothing over-full since the last Clear).
  bool empty() const { return empty_; }

 private:
  int64_t Interior(int i, int j, int k) const {
    return i + static_cast<int64_t>(cells_.nx()) * (j + static_cast<int64_t>(cells_.ny()) * k);
  }

  const CellMap& cells_;
  std::vector<double> potential_;  // per interior cell
  bool empty_ = true;
};

}  // namespace smoke::sim

#endif  // SMOKE_SERVER_SIM_COMPRESSION_FLOW_H_
