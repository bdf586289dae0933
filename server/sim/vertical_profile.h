// Vertical profile and layer height: what an observer of the room cares about, reduced from the
// density grid.
//
// The profile is the mean particle count per free cell of each horizontal cell layer (one value
// per y layer, bottom first).
//
// The layer height is the smoke interface: scanning the profile down from the ceiling, the
// height where it first falls below a threshold after having reached it, linear between cell
// centres. It is the room height while no layer reaches the threshold, and 0 once every layer
// from the floor up is above it. Layers under the ceiling that are thinner than the threshold
// (the row right under a ceiling jet, say) are skipped, so they do not hide the layer below.
//
// The model's own interface uses half the target density, kLayerThresholdOfTarget * rho0: a
// cell at rho0 is full of smoke, so this is where the cells are half full. The fire-physics
// interface (the FDS reference's z_soot50_mean_profile_m) is the same scan at a fraction of the
// profile's own maximum: FractionOfMaxHeight.
#ifndef SMOKE_SERVER_SIM_VERTICAL_PROFILE_H_
#define SMOKE_SERVER_SIM_VERTICAL_PROFILE_H_

#include <cstdint>
#include <vector>

#include "server/sim/cell_map.h"

namespace smoke::sim {

inline constexpr double kLayerThresholdOfTarget = 0.5;

// `counts` as Solver::ReadDensity returns them. One value per y layer.
std::vector<double> VerticalProfile(const CellMap& cells, const std::vector<uint32_t>& counts);
// The profile of one space (CellMap::spaces()): over its free cells, one value per cell layer it
// spans, from its lowest (CellMap::Space::j_min) up; `space` -1 is the whole room, as above.
std::vector<double> VerticalProfile(const CellMap& cells, const std::vector<uint32_t>& counts,
                                    int space);

// Height in metres (0 .. room height) where `profile` falls below `threshold`; see above.
double LayerHeight(const std::vector<double>& profile, double cell_size_m, double threshold);

// LayerHeight at `fraction` of the profile's maximum; the room height while that maximum is
// below `min_maximum` (no smoke worth a layer yet).
double FractionOfMaxHeight(const std::vector<double>& profile, double cell_size_m,
                           double fraction, double min_maximum);

}  // namespace smoke::sim

#endif  // SMOKE_SERVER_SIM_VERTICAL_PROFILE_H_
