// Plume: NFPA 92 axisymmetric fire-plume correlations and the ideal-gas smoke properties they
// need. Pure functions of SI inputs (kW, m, K, Pa); thread-safe.
//
//   double qc_kw = ConvectiveHrrKw(100.0);                  // 70 kW
//   double m_kg_per_s = PlumeMassFlowKgPerS(qc_kw, 2.0);   // 1.055 kg/s at 2 m
//   double v_m3_per_s = SmokeVolumeFlowM3PerS(m_kg_per_s, 293.15 + 66.0);
//
// Sources: NFPA 92, Standard for Smoke Control Systems (2012 and later), section 5.5.1.1,
// eqs. (a)-(c), from Heskestad's plume theory; the SFPE Handbook of Fire Protection
// Engineering, 5th ed., ch. 13 (Heskestad, "Fire Plumes, Flame Height, and Air Entrainment").
//
// Validity, common to the plume correlations: an axisymmetric plume in still air, far from walls
// (a fire against a wall or in a corner entrains less: NFPA 92 5.5.2), of a fire whose diameter
// is small beside the height z; z is measured from the fuel surface (or from the virtual
// origin, when the caller corrects for it) up to the smoke-layer interface. The correlations
// are fits for ambient-temperature surroundings (a plume rising through a hot lower layer
// entrains less) and are not meant for z below about a fire diameter.
//
// Inputs: Qc <= 0 or z <= 0 gives 0 (no fire, no plume); NaN propagates.
#ifndef SMOKE_SERVER_PHYSICS_PLUME_H_
#define SMOKE_SERVER_PHYSICS_PLUME_H_

namespace smoke::physics {

// Ambient air: 101,325 Pa, 20 C, dry air.
inline constexpr double kAmbientPressurePa = 101325.0;
inline constexpr double kAmbientTemperatureK = 293.15;
inline constexpr double kAirMolarMassKgPerMol = 0.0289647;
inline constexpr double kGasConstantJPerMolK = 8.314462618;
// cp of air (and of smoke, which is mostly air), as NFPA 92 takes it.
inline constexpr double kAirSpecificHeatKjPerKgK = 1.0;
inline constexpr double kGravityMPerS2 = 9.81;

// Ideal-gas density rho = p M / (R T) (kg/m^3) of air at `temperature_k` (> 0). 1.204 kg/m^3 at
// the ambient defaults.
double AirDensityKgPerM3(double temperature_k, double pressure_pa = kAmbientPressurePa);

// Mean flame height L = 0.166 Qc^(2/5) (m), NFPA 92 eq. 5.5.1.1a; Qc the convective HRR (kW).
// NFPA 92 uses it as the limiting elevation z_l that separates the two mass-flow branches
// below. It neglects the fire diameter; Heskestad's L = 0.235 Q^(2/5) - 1.02 D (SFPE Handbook)
// keeps it, and gives about the same height for a compact fire (100 kW, D = 0.5 m: 0.97 m).
double MeanFlameHeightM(double qc_kw);

// Plume mass flow (kg/s) through the height `z_m` (m above the fuel) of a fire of convective
// HRR `qc_kw` (kW), NFPA 92:
//   z >  L:  m = 0.071 Qc^(1/3) z^(5/3) + 0.0018 Qc    (eq. 5.5.1.1b)
//   z <= L:  m = 0.032 Qc^(3/5) z                      (eq. 5.5.1.1c)
// with L = MeanFlameHeightM(qc_kw). The two branches, as published, differ by about 0.9 % at
// z = L (0.00531 Qc below, 0.00536 Qc above); the function is not exactly continuous there.
double PlumeMassFlowKgPerS(double qc_kw, double z_m);

// Time-mean centreline velocity u0 = 3.4 (g / (cp rho_a T_a))^(1/3) Qc^(1/3) z^(-1/3) (m/s) of
// the plume above the flame (Heskestad, SFPE Handbook ch. 13, with ambient air: 1.03 Qc^(1/3)
// z^(-1/3); 3.7 m/s at 1.5 m for Qc = 70 kW). z from the fuel surface.
double PlumeCentrelineVelocityMPerS(double qc_kw, double z_m);

// Maximum velocity (m/s) of the ceiling jet a plume spreads as under an unconfined ceiling
// (Alpert, SFPE Handbook ch. 14), at radius r from the plume's axis under a ceiling H above the
// fuel, for a fire of total heat release rate Q (kW):
//   r > 0.15 H:  U = 0.195 Q^(1/3) H^(1/2) / r^(5/6)
//   r <= 0.15 H: the turning region, where the published U = 0.96 (Q / H)^(1/3) is the speed at
//                its edge; the radial component grows from 0 on the axis, so this returns that
//                speed times r / (0.15 H).
// 1.6 m/s at r = 1 m for 100 kW under 3 m. Zero for Q or H not > 0 or r < 0.
double CeilingJetVelocityMPerS(double q_kw, double ceiling_height_m, double r_m);
// The jet's thickness, to where its velocity has fallen off (about 0.1 H; Alpert, Motevalli and
// Marks), as a fraction of H.
inline constexpr double kCeilingJetThicknessOfHeight = 0.1;

// Volume flow V = m / rho(T) (m^3/s) of a smoke mass flow at `temperature_k` (ideal gas,
// molar mass of air, `pressure_pa`).
double SmokeVolumeFlowM3PerS(double mass_flow_kg_per_s, double temperature_k,
                             double pressure_pa = kAmbientPressurePa);

// Temperature rise of the plume gas above ambient, dT = Qc / (m cp) (K), once the plume has
// entrained `mass_flow_kg_per_s` (> 0): the steady-state temperature of the smoke that a plume
// delivers to the layer, with no heat lost to the walls (an upper bound: NFPA 92's plume
// temperature T_p = T_0 + K_c Qc / (m c_p) with K_c = 1). m <= 0 with Qc > 0 gives +infinity.
double PlumeTemperatureRiseK(double qc_kw, double mass_flow_kg_per_s,
                             double cp_kj_per_kg_k = kAirSpecificHeatKjPerKgK);

// Heskestad's virtual origin z0 = 0.083 Q^(2/5) - 1.02 D (m above the fuel surface; negative:
// below it), Q the total HRR (kW), D the fire's effective diameter (m). SFPE Handbook ch. 13;
// validated for pool and burner fires. Heights for the plume correlations are then z - z0.
double HeskestadVirtualOriginM(double hrr_kw, double diameter_m);

}  // namespace smoke::physics

#endif  // SMOKE_SERVER_PHYSICS_PLUME_H_
