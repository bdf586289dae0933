#include "server/sim/vertical_profile.h"

#include <algorithm>

namespace smoke::sim {

std::vector<double> VerticalProfile(const CellMap& cells, const std::vector<uint32_t>& counts) {
  return VerticalProfile(cells, counts, -1);
}

std::vector<double> VerticalProfile(const CellMap& cells, const std::vector<uint32_t>& counts,
                                    int space) {
  const int j_min = space < 0 ? 0 : cells.spaces()[static_cast<size_t>(space)].j_min;
  const int j_max = space < 0 ? cells.ny() : cells.spaces()[static_cast<size_t>(space)].j_max;
  std::vector<double> sum(static_cast<size_t>(j_max - j_min), 0.0);
  std::vector<int64_t> free_cells(sum.size(), 0);
  for (int k = 0; k < cells.nz(); ++k) {
    for (int j = j_min; j < j_max; ++j) {
      size_t n = static_cast<size_t>(cells.nx()) * (static_cast<size_t>(j) +
                                                    static_cast<size_t>(cells.ny()) * k);
      for (int i = 0; i < cells.nx(); ++i, ++n) {
        const int64_t at = cells.Index(i, j, k);
        if (cells.Type(at) != CellType::kFree) continue;
        if (space >= 0 && cells.SpaceOf(at) != space) continue;
        sum[static_cast<size_t>(j - j_min)] += counts[n];
        ++free_cells[static_cast<size_t>(j - j_min)];
      }
    }
  }
  for (size_t j = 0; j < sum.size(); ++j) {
    if (free_cells[j] > 0) sum[j] /= static_cast<double>(free_cells[j]);
  }
  return sum;
}

double LayerHeight(const std::vector<double>& profile, double cell_size_m, double threshold) {
  const double height = cell_size_m * static_cast<double>(profile.size());
  // Skip the thin layers right under the ceiling; no layer at the threshold: no smoke layer.
  int j = static_cast<int>(profile.size()) - 1;
  while (j >= 0 && profile[static_cast<size_t>(j)] < threshold) --j;
  if (j < 0) return height;
  for (; j > 0; --j) {
    const double above = profile[static_cast<size_t>(j)];
    const double below = profile[static_cast<size_t>(j - 1)];
    if (below < threshold) {
      // Linear between the centres of layers j - 1 and j.
      const double t = (above - threshold) / (above - below);
      return cell_size_m * (static_cast<double>(j) + 0.5 - t);
    }
  }
  return 0.0;
}

double FractionOfMaxHeight(const std::vector<double>& profile, double cell_size_m,
                           double fraction, double min_maximum) {
  double maximum = 0.0;
  for (const double v : profile) maximum = std::max(maximum, v);
  if (profile.empty() || !(maximum >= min_maximum) || !(maximum > 0.0)) {
    return cell_size_m * static_cast<double>(profile.size());
  }
  return LayerHeight(profile, cell_size_m, fraction * maximum);
}

}  // namespace smoke::sim
