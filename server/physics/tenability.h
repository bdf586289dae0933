// Tenability: what a smoke-logged room does to the people in it and to its detectors, from the
// soot mass density (kg/m^3) alone. Pure functions; thread-safe.
//
//   double s_m = VisibilityM(3.8e-4);            // 0.907 m: an exit sign 1 m away is lost
//   bool alarm = SmokeDetectorActivated(5e-6);    // true: 4.3 %/m > 3.24 %/m
//
// Light extinction follows Beer-Lambert with the mass-specific extinction coefficient K_m:
// I / I_0 = exp(-K_m rho_s L). K_m = 8700 m^2/kg is the value for flaming hydrocarbon soot that
// FDS uses (Mulholland and Croarkin, Fire and Materials 24, 2000; FDS User's Guide, "Visibility").
// Visibility is Jin's S = C / K with K = K_m rho_s (Jin, SFPE Handbook, "Visibility and Human
// Behavior in Fire Smoke"): C = 3 for a light-reflecting sign, 8 for a light-emitting one. Jin's
// data cover irritant-free smoke and K up to a few 1/m; as in FDS the result is capped at 30 m.
//
// Inputs: soot <= 0 is clean air (visibility 30 m, density 0, no obscuration); NaN propagates.
#ifndef SMOKE_SERVER_PHYSICS_TENABILITY_H_
#define SMOKE_SERVER_PHYSICS_TENABILITY_H_

namespace smoke::physics {

inline constexpr double kSootMassExtinctionM2PerKg = 8700.0;
inline constexpr double kMaxVisibilityM = 30.0;

// Jin's visibility factor C by the kind of thing one tries to see.
enum class SignKind { kLightReflecting, kLightEmitting };
double VisibilityFactor(SignKind sign);  // 3 or 8

// Extinction coefficient K = K_m rho_s (1/m).
double ExtinctionCoefficientPerM(double soot_kg_per_m3,
                                 double mass_extinction_m2_per_kg = kSootMassExtinctionM2PerKg);

// Visibility S = min(C / K, 30 m) (m).
double VisibilityM(double soot_kg_per_m3, SignKind sign = SignKind::kLightReflecting,
                   double mass_extinction_m2_per_kg = kSootMassExtinctionM2PerKg);

// Optical density per metre D = log10(I_0 / I) / L = K / ln(10) (1/m).
double OpticalDensityPerM(double soot_kg_per_m3,
                          double mass_extinction_m2_per_kg = kSootMassExtinctionM2PerKg);

// Obscuration of a 1 m path, 100 (1 - exp(-K * 1 m)) (%/m), the quantity a detector's
// sensitivity is rated in.
double ObscurationPercentPerM(double soot_kg_per_m3,
                              double mass_extinction_m2_per_kg = kSootMassExtinctionM2PerKg);

// 1 %/ft, the middle of UL 268's allowed sensitivity range (0.5 to 4 %/ft) and FDS's default
// ACTIVATION_OBSCURATION: 100 (1 - 0.99^(1/0.3048)) = 3.24 %/m. (The often quoted 3.28 %/m is
// the linear conversion 1 %/ft * 3.28 ft/m.)
inline constexpr double kUl268ObscurationPercentPerM = 3.2436;

// Whether a photoelectric spot detector in smoke of `soot_kg_per_m3` has activated: the
// obscuration at the detector is at least `threshold_percent_per_m`. Instantaneous: the
// entry lag of a real detector (FDS's Cleary model) is not modelled; the caller samples the
// soot density at the detector's position (just below the ceiling). With the default threshold
// and K_m, activation is at rho_s >= 3.79e-6 kg/m^3.
bool SmokeDetectorActivated(double soot_kg_per_m3,
                            double threshold_percent_per_m = kUl268ObscurationPercentPerM,
                            double mass_extinction_m2_per_kg = kSootMassExtinctionM2PerKg);

}  // namespace smoke::physics

#endif  // SMOKE_SERVER_PHYSICS_TENABILITY_H_
