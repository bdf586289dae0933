#include "server/sim/compression_flow.h"

#include <cmath>
#include <cstddef>

namespace smoke::sim {
namespace {

// The over-full cells as a compact system: per unknown its interior index, the count of its
// faces that pass flux (free or open neighbours: the diagonal) and its over-full neighbours.
struct PackedSystem {
  std::vector<int64_t> interior;   // per unknown
  std::vector<int32_t> diagonal;   // per unknown
  std::vector<int32_t> neighbour;  // 6 per unknown, -1 where the face has no unknown behind it
  std::vector<double> rhs;         // per unknown, m^2/s
};

constexpr int kAxisSteps[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};

// Whether the cell at interior coordinates (i, j, k) (halo allowed) passes flux: free or open.
bool PassesFlux(const CellMap& cells, int i, int j, int k) {
  return cells.Type(cells.Index(i, j, k)) != CellType::kSolid;
}

bool Inside(const CellMap& cells, int i, int j, int k) {
  return i >= 0 && j >= 0 && k >= 0 && i < cells.nx() && j < cells.ny() && k < cells.nz();
}

// Subtracts its mean right-hand side from every connected group of unknowns that no face of
// theirs joins to a cell with room (p = 0): without it that group's system has no solution.
void BalanceSealedGroups(PackedSystem* s) {
  const size_t n = s->interior.size();
  std::vector<int32_t> group(n, -1);
  std::vector<size_t> members;
  for (size_t seed = 0; seed < n; ++seed) {
    if (group[seed] >= 0) continue;
    members.clear();
    members.push_back(seed);
    group[seed] = static_cast<int32_t>(seed);
    bool sealed = true;
    for (size_t m = 0; m < members.size(); ++m) {
      const size_t u = members[m];
      int unknown_faces = 0;
      for (int f = 0; f < 6; ++f) {
        const int32_t nb = s->neighbour[6 * u + static_cast<size_t>(f)];
        if (nb < 0) continue;
        ++unknown_faces;
        if (group[static_cast<size_t>(nb)] < 0) {
          group[static_cast<size_t>(nb)] = static_cast<int32_t>(seed);
          members.push_back(static_cast<size_t>(nb));
        }
      }
      if (s->diagonal[u] > unknown_faces) sealed = false;
    }
    if (!sealed) continue;
    double mean = 0.0;
    for (size_t u : members) mean += s->rhs[u];
    mean /= static_cast<double>(members.size());
    for (size_t u : members) s->rhs[u] -= mean;
  }
}

// The particle count of every interior cell averaged over the free cells of its 3 x 3 x 3
// neighbourhood (separable: three passes of a 3-cell box along x, y and z, each over the free
// cells only, so that a wall does not dilute the cells beside it).
std::vector<double> SmoothedCounts(const CellMap& cells, const std::vector<uint32_t>& counts) {
  const int n[3] = {cells.nx(), cells.ny(), cells.nz()};
  const int64_t stride[3] = {1, n[0], static_cast<int64_t>(n[0]) * n[1]};
  const size_t total = counts.size();
  std::vector<double> sum(total), weight(total), next_sum(total), next_weight(total);
  size_t at = 0;
  for (int k = 0; k < n[2]; ++k) {
    for (int j = 0; j < n[1]; ++j) {
      for (int i = 0; i < n[0]; ++i, ++at) {
        const bool free = cells.Type(cells.Index(i, j, k)) == CellType::kFree;
        sum[at] = free ? static_cast<double>(counts[at]) : 0.0;
        weight[at] = free ? 1.0 : 0.0;
      }
    }
  }
  for (int axis = 0; axis < 3; ++axis) {
    at = 0;
    for (int k = 0; k < n[2]; ++k) {
      for (int j = 0; j < n[1]; ++j) {
        for (int i = 0; i < n[0]; ++i, ++at) {
          const int c = axis == 0 ? i : axis == 1 ? j : k;
          double s = sum[at], w = weight[at];
          if (c > 0) {
            s += sum[at - static_cast<size_t>(stride[axis])];
            w += weight[at - static_cast<size_t>(stride[axis])];
          }
          if (c + 1 < n[axis]) {
            s += sum[at + static_cast<size_t>(stride[axis])];
            w += weight[at + static_cast<size_t>(stride[axis])];
          }
          next_sum[at] = s;
          next_weight[at] = w;
        }
      }
    }
    sum.swap(next_sum);
    weight.swap(next_weight);
  }
  for (size_t c = 0; c < total; ++c) sum[c] = weight[c] > 0.0 ? sum[c] / weight[c] : 0.0;
  return sum;
}

}  // namespace

CompressionFlow::CompressionFlow(const CellMap& cells)
    : cells_(cells), potential_(static_cast<size_t>(cells.interior_cells()), 0.0) {}

void CompressionFlow::Clear() {
  if (empty_) return;
  std::fill(potential_.begin(), potential_.end(), 0.0);
  empty_ = true;
}

bool CompressionFlow::SetPotential(const std::vector<double>& potential) {
  if (potential.size() != potential_.size()) return false;
  bool any = false;
  for (double p : potential) {
    if (!std::isfinite(p)) return false;
    any = any || p != 0.0;
  }
  potential_ = potential;
  empty_ = !any;
  return true;
}

int CompressionFlow::Solve(const std::vector<uint32_t>& counts, double rho0,
                           double relaxation_s) {
  const double h = cells_.cell_size_m();
  const double scale = h * h / relaxation_s;
  PackedSystem s;
  const std::vector<double> smoothed = SmoothedCounts(cells_, counts);
  std::vector<int32_t> unknown_of(potential_.size(), -1);
  for (int k = 0; k < cells_.nz(); ++k) {
    for (int j = 0; j < cells_.ny(); ++j) {
      for (int i = 0; i < cells_.nx(); ++i) {
        const int64_t at = Interior(i, j, k);
        // The region by the smoothed density, its volume balance by the cell's own count.
        if (!(smoothed[static_cast<size_t>(at)] >= rho0) ||
            cells_.Type(cells_.Index(i, j, k)) != CellType::kFree) {
          continue;
        }
        const double excess = static_cast<double>(counts[static_cast<size_t>(at)]) / rho0 - 1.0;
        unknown_of[static_cast<size_t>(at)] = static_cast<int32_t>(s.interior.size());
        s.interior.push_back(at);
        s.rhs.push_back(excess * scale);
      }
    }
  }
  const size_t n = s.interior.size();
  if (n == 0) {
    Clear();
    return 0;
  }
  s.diagonal.assign(n, 0);
  s.neighbour.assign(6 * n, -1);
  for (size_t u = 0; u < n; ++u) {
    const int64_t at = s.interior[u];
    const int i = static_cast<int>(at % cells_.nx());
    const int j = static_cast<int>((at / cells_.nx()) % cells_.ny());
    const int k = static_cast<int>(at / (static_cast<int64_t>(cells_.nx()) * cells_.ny()));
    for (int f = 0; f < 6; ++f) {
      const int ni = i + kAxisSteps[f][0], nj = j + kAxisSteps[f][1], nk = k + kAxisSteps[f][2];
      if (!PassesFlux(cells_, ni, nj, nk)) continue;
      ++s.diagonal[u];
      if (Inside(cells_, ni, nj, nk)) {
        s.neighbour[6 * u + static_cast<size_t>(f)] =
            unknown_of[static_cast<size_t>(Interior(ni, nj, nk))];
      }
    }
  }
  BalanceSealedGroups(&s);

  // Conjugate gradients on A p = b, from the previous potential.
  std::vector<double> p(n), r(n), d(n), ad(n);
  const auto apply = [&](const std::vector<double>& x, std::vector<double>* out) {
    for (size_t u = 0; u < n; ++u) {
      double sum = s.diagonal[u] * x[u];
      for (int f = 0; f < 6; ++f) {
        const int32_t nb = s.neighbour[6 * u + static_cast<size_t>(f)];
        if (nb >= 0) sum -= x[static_cast<size_t>(nb)];
      }
      (*out)[u] = sum;
    }
  };
  double bb = 0.0;
  for (size_t u = 0; u < n; ++u) {
    p[u] = potential_[static_cast<size_t>(s.interior[u])];
    bb += s.rhs[u] * s.rhs[u];
  }
  apply(p, &ad);
  double rr = 0.0;
  for (size_t u = 0; u < n; ++u) {
    r[u] = s.rhs[u] - ad[u];
    d[u] = r[u];
    rr += r[u] * r[u];
  }
  const double tolerance = kRelativeTolerance * kRelativeTolerance * bb;
  int iterations = 0;
  for (; iterations < kMaxIterations && rr > tolerance; ++iterations) {
    apply(d, &ad);
    double dad = 0.0;
    for (size_t u = 0; u < n; ++u) dad += d[u] * ad[u];
    if (!(dad > 0.0)) break;  // only a group whose balanced right-hand side is 0 gets here
    const double alpha = rr / dad;
    double next = 0.0;
    for (size_t u = 0; u < n; ++u) {
      p[u] += alpha * d[u];
      r[u] -= alpha * ad[u];
      next += r[u] * r[u];
    }
    const double beta = next / rr;
    rr = next;
    for (size_t u = 0; u < n; ++u) d[u] = r[u] + beta * d[u];
  }
  std::fill(potential_.begin(), potential_.end(), 0.0);
  for (size_t u = 0; u < n; ++u) potential_[static_cast<size_t>(s.interior[u])] = p[u];
  empty_ = false;
  return iterations;
}

void CompressionFlow::Velocity(std::vector<float>* velocity) const {
  velocity->assign(3 * static_cast<size_t>(cells_.padded_cells()), 0.0f);
  if (empty_) return;
  const double inv_2h = 0.5 / static_cast<double>(cells_.cell_size_m());
  // The potential of a cell that passes flux (0 outside the interior: the outside, p = 0).
  const auto potential = [&](int i, int j, int k) {
    return Inside(cells_, i, j, k) ? potential_[static_cast<size_t>(Interior(i, j, k))] : 0.0;
  };
  for (int k = 0; k < cells_.nz(); ++k) {
    for (int j = 0; j < cells_.ny(); ++j) {
      for (int i = 0; i < cells_.nx(); ++i) {
        if (cells_.Type(cells_.Index(i, j, k)) != CellType::kFree) continue;
        const double here = potential(i, j, k);
        float* v = velocity->data() + 3 * static_cast<size_t>(cells_.Index(i, j, k));
        for (int axis = 0; axis < 3; ++axis) {
          // Face velocities along +axis through the + and - faces; none through a solid one.
          const int* up = kAxisSteps[2 * axis];
          const int* down = kAxisSteps[2 * axis + 1];
          const double plus = PassesFlux(cells_, i + up[0], j + up[1], k + up[2])
                                  ? here - potential(i + up[0], j + up[1], k + up[2])
                                  : 0.0;
          const double minus = PassesFlux(cells_, i + down[0], j + down[1], k + down[2])
                                   ? potential(i + down[0], j + down[1], k + down[2]) - here
                                   : 0.0;
          v[axis] = static_cast<float>((plus + minus) * inv_2h);
        }
      }
    }
  }
}

}  // namespace smoke::sim
