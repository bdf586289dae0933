// NFPA 92 (2021), section 5.5.1: the height of the first indication of smoke above the floor
// in a large space filling with smoke, from the empirical correlations of Milke and Mowrer
// (uniform cross-section, plume away from walls, no venting):
//
//   steady fire:      z / H = 1.11 - 0.28 ln(t Q^(1/3) H^(-4/3) / (A / H^2))
//   t-squared fire:   z / H = 0.91 (t tg^(-2/5) H^(-4/5) (A / H^2)^(-3/5))^(-1.45)
//
// with t in s, Q in kW, H the ceiling height and A the floor area in m, m^2, and tg the growth
// time (s to 1055 kW: tg = sqrt(1055 / alpha)). Both hold for A / H^2 in [0.9, 14] and
// z / H >= 0.2 (NFPA 92's range; in the t-squared form z / H >= 0.2 as well); above z / H = 1
// the smoke has not yet formed a layer and the height is H. ValidUntilS gives the time z / H
// reaches 0.2, past which the correlation does not apply.
//
// Pure; thread-safe.
#ifndef SMOKE_SERVER_PHYSICS_NFPA92_FILLING_H_
#define SMOKE_SERVER_PHYSICS_NFPA92_FILLING_H_

namespace smoke::physics {

struct FillingSpace {
  double height_m = 0.0;      // H, > 0
  double floor_area_m2 = 0.0;  // A, > 0
};

// The steady-fire correlation's layer height at t (s) for `hrr_kw`, clamped to [0.2 H, H].
double Nfpa92SteadyLayerHeightM(const FillingSpace& space, double hrr_kw, double t_s);
// The time (s) the steady correlation reaches z / H = 0.2.
double Nfpa92SteadyValidUntilS(const FillingSpace& space, double hrr_kw);

// The t-squared correlation (Q = alpha t^2, alpha in kW/s^2), clamped to [0.2 H, H].
double Nfpa92TSquaredLayerHeightM(const FillingSpace& space, double alpha_kw_per_s2, double t_s);
double Nfpa92TSquaredValidUntilS(const FillingSpace& space, double alpha_kw_per_s2);

// NFPA 92's range for A / H^2.
inline constexpr double kNfpa92MinAspect = 0.9;
inline constexpr double kNfpa92MaxAspect = 14.0;

}  // namespace smoke::physics

#endif  // SMOKE_SERVER_PHYSICS_NFPA92_FILLING_H_
