// HrrCurve: the heat release rate (kW) of a design fire as a function of time (s).
//
// A curve is a growth shape (steady, t-squared, linear ramp or a time table) followed by any
// number of extinguish / re-ignite events. Every factory validates its arguments and returns
// InvalidArgument naming the offending field; a curve that exists is well formed, and HrrKw is
// then total: finite, >= 0, for every finite t (0 for t < 0).
//
//   absl::StatusOr<HrrCurve> fire = HrrCurve::TSquared(TSquaredClass::kFast, 1000.0);
//   fire = fire->Extinguish(/*t_s=*/300.0, /*decay_s=*/60.0);
//   double q_kw = fire->HrrKw(120.0);  // 0.0469 * 120^2 = 675.4 kW
//
// Also here: the fuel defaults the rest of the physics assumes (convective fraction, soot yield,
// heat of combustion) and the mass rates derived from an HRR.
//
// HrrCurve is a small value type: copyable, immutable after construction, safe to share
// between threads.
#ifndef SMOKE_SERVER_PHYSICS_HRR_CURVE_H_
#define SMOKE_SERVER_PHYSICS_HRR_CURVE_H_

#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace smoke::physics {

// Fuel defaults. 0.7 convective is the usual design value (NFPA 92 A.5.5.1, SFPE Handbook);
// the soot yield and heat of combustion are those of a sooty hydrocarbon (the closed-room FDS
// reference uses propane with soot yield 0.05; propane's heat of combustion is ~46,000 kJ/kg).
inline constexpr double kDefaultConvectiveFraction = 0.7;
inline constexpr double kDefaultSootYieldKgPerKg = 0.05;
inline constexpr double kDefaultHeatOfCombustionKjPerKg = 46000.0;

// The convective part of an HRR, Qc = chi_c * Q (kW), which drives the plume.
double ConvectiveHrrKw(double hrr_kw, double convective_fraction = kDefaultConvectiveFraction);

// Fuel mass burning rate m_f = Q / dHc (kg/s). Precondition: heat of combustion > 0.
double MassBurningRateKgPerS(double hrr_kw,
                             double heat_of_combustion_kj_per_kg = kDefaultHeatOfCombustionKjPerKg);

// Soot production rate y_s * Q / dHc (kg/s). Precondition: heat of combustion > 0.
double SootMassRateKgPerS(double hrr_kw, double soot_yield_kg_per_kg = kDefaultSootYieldKgPerKg,
                          double heat_of_combustion_kj_per_kg = kDefaultHeatOfCombustionKjPerKg);

// The t-squared growth classes of NFPA 72 / NFPA 92 (time to reach 1055 kW = 1000 Btu/s: 600,
// 300, 150, 75 s).
enum class TSquaredClass { kSlow, kMedium, kFast, kUltraFast };

// alpha (kW/s^2): 0.00293, 0.01172, 0.0469, 0.1876.
double TSquaredAlphaKwPerS2(TSquaredClass growth);

// One row of a time table.
struct HrrPoint {
  double t_s = 0.0;
  double hrr_kw = 0.0;
};

class HrrCurve {
 public:
  // Constant `hrr_kw` (>= 0), reached linearly from 0 over `ramp_s` (>= 0; 0: at full power
  // from t = 0).
  static absl::StatusOr<HrrCurve> Steady(double hrr_kw, double ramp_s = 0.0);

  // Q = alpha t^2 until it reaches `peak_kw` (>= 0), constant after. alpha > 0.
  static absl::StatusOr<HrrCurve> TSquared(double alpha_kw_per_s2, double peak_kw);
  static absl::StatusOr<HrrCurve> TSquared(TSquaredClass growth, double peak_kw);

  // Q = rate t until it reaches `peak_kw` (>= 0), constant after. rate > 0.
  static absl::StatusOr<HrrCurve> LinearRamp(double rate_kw_per_s, double peak_kw);

  // Piecewise linear through `points`: at least one, times >= 0 and strictly increasing,
  // values >= 0. Before the first time the first value holds, after the last the last one
  // (as an FDS RAMP does); a table that starts at t > 0 with a value > 0 steps up at t = 0.
  static absl::StatusOr<HrrCurve> Table(std::vector<HrrPoint> points);

  // This curve, extinguished at `t_s`: from there the HRR falls linearly from its value at t_s
  // to 0 over `decay_s` (0: at once). InvalidArgument for a non-finite or negative argument or
  // a t_s before the previous event (an equal time takes effect right after it);
  // FailedPrecondition if the curve is already extinguished (re-ignite it first).
  absl::StatusOr<HrrCurve> Extinguish(double t_s, double decay_s) const;

  // This extinguished curve, re-ignited at `t_s` (not before the extinguishment): the growth shape
  // restarts from its own time 0 at t_s. While the previous decay has not reached 0 the HRR is
  // the larger of the two, so a t-squared or ramped re-ignition is continuous.
  // InvalidArgument for a non-finite t_s or one before the extinguishment;
  // FailedPrecondition if the curve is burning.
  absl::StatusOr<HrrCurve> Reignite(double t_s) const;

  // Heat release rate at `t_s` (kW); 0 for t < 0; NaN for NaN.
  double HrrKw(double t_s) const;

  // Whether the curve ends extinguished (its last event is an extinguishment).
  bool extinguished() const { return !events_.empty() && events_.back().kind == Event::kOut; }

 private:
  enum class Shape { kSteady, kTSquared, kLinearRamp, kTable };
  struct Event {
    enum Kind { kOut, kReignite } kind;
    double t_s;
    double decay_s;  // kOut only
  };

  HrrCurve(Shape shape, double a, double b, std::vector<HrrPoint> table)
      : shape_(shape), a_(a), b_(b), table_(std::move(table)) {}

  // The growth shape alone, `t_s` from its own origin.
  double ShapeKw(double t_s) const;

  Shape shape_;
  // kSteady: a = hrr, b = ramp_s. kTSquared: a = alpha, b = peak. kLinearRamp: a = rate,
  // b = peak. kTable: unused.
  double a_;
  double b_;
  std::vector<HrrPoint> table_;
  std::vector<Event> events_;  // strictly increasing t_s, alternating kOut, kReignite
};

}  // namespace smoke::physics

#endif  // SMOKE_SERVER_PHYSICS_HRR_CURVE_H_
