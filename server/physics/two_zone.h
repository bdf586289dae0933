// Two-zone reduction of a vertical temperature profile (Janssens and Tran, "Data reduction
// procedures for air flow and temperature profiles in compartment fires", 1992), the method
// behind FDS's LAYER HEIGHT, UPPER TEMPERATURE and LOWER TEMPERATURE devices:
//
//   I1 = integral of T dz, I2 = integral of 1/T dz over 0..H, T_l = the lowest cell's T,
//   z_int = T_l (I1 I2 - H^2) / (I1 + I2 T_l^2 - 2 T_l H),
//   T_upper = the mean of T over z_int..H, T_lower the mean over 0..z_int.
//
// As in FDS, a profile whose upper mean is less than 1 K above T_l has no layer (z_int = H),
// and z_int is clamped to [0, H]. Cells are piecewise constant over their height.
//
// Pure; thread-safe.
#ifndef SMOKE_SERVER_PHYSICS_TWO_ZONE_H_
#define SMOKE_SERVER_PHYSICS_TWO_ZONE_H_

#include <vector>

namespace smoke::physics {

struct TwoZone {
  double interface_m = 0.0;  // z_int above the floor
  double upper_k = 0.0;      // mean temperature above the interface
  double lower_k = 0.0;      // mean temperature below it (T_l when the interface is at 0)
};

// `temperature_k`: one value per cell layer, bottom first, each > 0; `cell_size_m` > 0. An
// empty profile gives all zeros.
TwoZone JanssensTranTwoZone(const std::vector<double>& temperature_k, double cell_size_m);

}  // namespace smoke::physics

#endif  // SMOKE_SERVER_PHYSICS_TWO_ZONE_H_
