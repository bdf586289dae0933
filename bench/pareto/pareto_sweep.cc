#include "bench/pareto/pareto_sweep.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "google/protobuf/text_format.h"
#include "server/scenario/scenario_validator.h"
#include "server/sim/cell_map.h"
#include "server/sim/model_params.h"

namespace smoke::bench {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// Above the converged run's peak (about 1.5 M at 0.083 m, rho0 16, 90 s).
constexpr int64_t kParticleBudget = 20'000'000;

std::string Num(double v) { return absl::StrFormat("%g", v); }

// 64-bit FNV-1a: a stable content key for the cache file name (absl::Hash is not stable).
uint64_t Fnv1a(const std::string& s) {
  uint64_t h = 14695981039346656037ull;
  for (const char c : s) {
    h ^= static_cast<uint8_t>(c);
    h *= 1099511628211ull;
  }
  return h;
}

// |ours - ref| / ref for the vis10 times; NaN means "never below 10 m".
double Vis10Error(double ours, double ref) {
  if (std::isnan(ours) && std::isnan(ref)) return 0.0;
  if (std::isnan(ours) || std::isnan(ref)) return 1.0;
  return std::abs(ours - ref) / ref;
}

double Vis10Part(const double ours[2], const double ref[2]) {
  return 0.5 * (Vis10Error(ours[0], ref[0]) + Vis10Error(ours[1], ref[1]));
}

}  // namespace

std::string SweepConfig::Label() const {
  return absl::StrFormat("h=%g dt=%g rho0=%g L%d %s", cell_size_m, dt_s, rho0, sample_levels,
                         BackendName(backend));
}

std::string SweepConfig::Key() const {
  return absl::StrCat("h", Num(cell_size_m), "_dt", Num(dt_s), "_rho", Num(rho0), "_L",
                      sample_levels);
}

bool SweepConfig::SameModel(const SweepConfig& other) const {
  return cell_size_m == other.cell_size_m && dt_s == other.dt_s && rho0 == other.rho0 &&
         sample_levels == other.sample_levels;
}

SweepConfig DefaultSweepConfig() {
  const sim::ModelParams model;
  SweepConfig c;
  c.dt_s = model.dt_s;
  c.rho0 = model.target_particles_per_cell;
  c.sample_levels = model.sample_levels;
  return c;
}

const char* BackendName(smoke::v1::Backend backend) {
  switch (backend) {
    case smoke::v1::BACKEND_REFERENCE:
      return "reference";
    case smoke::v1::BACKEND_CPU:
      return "cpu";
    case smoke::v1::BACKEND_GPU:
      return "gpu";
    default:
      return "auto";
  }
}

absl::StatusOr<smoke::v1::Scenario> ApplySweepConfig(const smoke::v1::Scenario& base,
                                                     const SweepConfig& config) {
  smoke::v1::Scenario s = base;
  const double h = config.cell_size_m;
  const double base_h = base.room().cell_size_m();
  const smoke::v1::Vec3& size = s.room().size_m();
  for (const double extent : {size.x(), size.y(), size.z()}) {
    const double cells = sim::CellMap::CellsAlong(extent, h);
    // The scenario's own grid may fall short of an extent (CellMap's rule: whole cells); the
    // sweep's may fall short by as much, or by half a cell.
    const double own_shortfall = extent - sim::CellMap::CellsAlong(extent, base_h) * base_h;
    if (std::abs(cells * h - extent) > std::max(0.5 * h, own_shortfall) + 1e-6 * extent) {
      return absl::InvalidArgumentError(absl::StrCat(
          "cell size ", h, " m does not fit the room extent ", extent, " m (the grid of ",
          cells, " cells would cover ", cells * h, " m: further off than half a cell or the ",
          "scenario's own grid)"));
    }
  }
  s.mutable_room()->set_cell_size_m(h);
  smoke::v1::SimSettings* settings = s.mutable_settings();
  settings->set_dt_s(config.dt_s);
  settings->set_target_particles_per_cell(config.rho0);
  settings->set_sample_levels(config.sample_levels);
  settings->set_backend(config.backend);
  // The budget is a cap, not a model setting: raise it so that fine runs never pause emission.
  settings->set_particle_budget(std::max<int64_t>(settings->particle_budget(), kParticleBudget));
  if (absl::Status st = scenario::ValidateScenario(s); !st.ok()) {
    return absl::Status(st.code(), absl::StrCat(config.Label(), ": ", st.message()));
  }
  return s;
}

RunCurves CurvesOf(const FidelityResult& run) {
  RunCurves c;
  for (const FidelitySample& s : run.samples) {
    for (Series* series :
         {&c.layer_m, &c.soot_head_kg_m3, &c.visibility_m[0], &c.visibility_m[1]}) {
      series->t_s.push_back(s.t_s);
    }
    c.layer_m.value.push_back(s.layer_m);
    c.soot_head_kg_m3.value.push_back(0.5 * (s.soot_head_kg_m3[0] + s.soot_head_kg_m3[1]));
    c.visibility_m[0].value.push_back(s.visibility_m[0]);
    c.visibility_m[1].value.push_back(s.visibility_m[1]);
  }
  return c;
}

RunCurves CurvesOf(const FdsReference& fds) {
  RunCurves c;
  c.layer_m = fds.soot50_m;
  c.soot_head_kg_m3 = fds.soot_head_kg_m3[0];
  for (size_t i = 0; i < c.soot_head_kg_m3.t_s.size(); ++i) {
    c.soot_head_kg_m3.value[i] =
        0.5 * (fds.soot_head_kg_m3[0].value[i] +
               fds.soot_head_kg_m3[1].At(c.soot_head_kg_m3.t_s[i]));
  }
  c.visibility_m[0] = fds.visibility_m[0];
  c.visibility_m[1] = fds.visibility_m[1];
  return c;
}

ErrorParts ErrorAgainst(const FidelityResult& run, const RunCurves& ref) {
  double layer_sq = 0.0, soot_sq = 0.0, soot_ref_sq = 0.0;
  int n = 0;
  for (const FidelitySample& s : run.samples) {
    if (s.t_s < 1.0) continue;
    layer_sq += std::pow(s.layer_m - ref.layer_m.At(s.t_s), 2.0);
    const double soot = 0.5 * (s.soot_head_kg_m3[0] + s.soot_head_kg_m3[1]);
    const double ref_soot = ref.soot_head_kg_m3.At(s.t_s);
    soot_sq += std::pow(soot - ref_soot, 2.0);
    soot_ref_sq += ref_soot * ref_soot;
    ++n;
  }
  ErrorParts e;
  if (n == 0) return e;
  e.layer = std::sqrt(layer_sq / n) / run.room_height_m;
  e.soot = soot_ref_sq > 0.0 ? std::sqrt(soot_sq / soot_ref_sq) : kNan;
  const double ref_vis10[2] = {ref.visibility_m[0].FirstBelowFor(kVisibilityLimitM, kVisibilityHoldS),
                               ref.visibility_m[1].FirstBelowFor(kVisibilityLimitM, kVisibilityHoldS)};
  e.vis10 = Vis10Part(run.ours_vis10_s, ref_vis10);
  return e;
}

double EndSootError(const FidelityResult& run) {
  return std::abs(run.ours_end_soot_kg_m3 - run.fds_end_soot_kg_m3) / run.fds_end_soot_kg_m3;
}

std::string ConvergedCachePath(const std::string& dir, const std::string& case_name,
                               const smoke::v1::Scenario& scenario, const SweepConfig& config,
                               double duration_s) {
  std::string text;
  google::protobuf::TextFormat::PrintToString(scenario, &text);
  return absl::StrFormat("%s/converged-%s-%s-%gs-%016x.csv", dir, case_name, config.Key(),
                         duration_s, Fnv1a(text));
}

absl::StatusOr<RunCurves> ReadCurves(const std::string& path) {
  absl::StatusOr<NumericCsv> csv = NumericCsv::Read(path);
  if (!csv.ok()) return csv.status();
  RunCurves c;
  const struct {
    const char* column;
    Series* series;
  } columns[] = {{"layer_m", &c.layer_m},
                 {"soot_head_kg_m3", &c.soot_head_kg_m3},
                 {"vis1_m", &c.visibility_m[0]},
                 {"vis2_m", &c.visibility_m[1]}};
  absl::StatusOr<std::vector<double>> t = csv->Column("t_s");
  if (!t.ok()) return absl::DataLossError(absl::StrCat(path, ": ", t.status().message()));
  if (t->size() < 2) return absl::DataLossError(absl::StrCat(path, ": fewer than 2 rows"));
  for (const auto& [column, series] : columns) {
    absl::StatusOr<std::vector<double>> v = csv->Column(column);
    if (!v.ok()) return absl::DataLossError(absl::StrCat(path, ": ", v.status().message()));
    series->t_s = *t;
    series->value = *std::move(v);
  }
  return c;
}

absl::Status WriteCurves(const RunCurves& curves, const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path(), ec);
  if (ec) return absl::ErrnoToStatus(ec.value(), absl::StrCat(path, ": cannot create its folder"));
  std::ofstream out(path);
  out << "t_s,layer_m,soot_head_kg_m3,vis1_m,vis2_m\n";
  for (size_t i = 0; i < curves.layer_m.t_s.size(); ++i) {
    out << absl::StrFormat("%.6g,%.9g,%.9g,%.9g,%.9g\n", curves.layer_m.t_s[i],
                           curves.layer_m.value[i], curves.soot_head_kg_m3.value[i],
                           curves.visibility_m[0].value[i], curves.visibility_m[1].value[i]);
  }
  out.close();
  if (!out) return absl::DataLossError(absl::StrCat(path, ": write failed"));
  return absl::OkStatus();
}

std::vector<int> Dominators(const std::vector<CostError>& points, int i) {
  std::vector<int> out;
  const CostError& p = points[static_cast<size_t>(i)];
  for (size_t j = 0; j < points.size(); ++j) {
    if (static_cast<int>(j) == i) continue;
    const CostError& q = points[j];
    if (!(std::isfinite(q.cost) && std::isfinite(q.error))) continue;
    const bool no_worse = q.cost <= p.cost && q.error <= p.error;
    const bool better = q.cost < p.cost || q.error < p.error;
    if (no_worse && better) out.push_back(static_cast<int>(j));
  }
  return out;
}

}  // namespace smoke::bench
