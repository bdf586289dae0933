// libFuzzer target: a scenario from untrusted bytes, both ways it reaches the server.
//   1. The bytes as textproto text through ParseScenarioText (a scenario file); then
//   2. the bytes as a binary smoke.v1.Scenario (the CreateRoom RPC's wire form).
// Each scenario that parses goes through ValidateScenario, and the validator's promises are
// checked (scenario_validator.h): an accepted scenario's room grids and its settings convert,
// and a small accepted one runs a few steps of the cpu backend with every invariant of
// tests/support/simulation_invariants.h holding. Every error must be InvalidArgument, and a
// parse error must name its source. Any broken promise traps (a crash for libFuzzer).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/string_view.h"
#include "server/scenario/scenario_loader.h"
#include "server/scenario/scenario_validator.h"
#include "server/sim/cell_map.h"
#include "server/sim/model_params.h"
#include "server/sim/simulation.h"
#include "tests/support/simulation_invariants.h"

namespace {

// A valid scenario this small (grid cells, particle budget, steps) also runs: big enough to
// reach the emitter, the plumes and the openings, small enough for thousands of runs a second.
constexpr int64_t kRunMaxCells = 2'048;
constexpr int64_t kRunMaxParticles = 1'000;
constexpr int kRunSteps = 3;

void Require(bool promise) {
  if (!promise) __builtin_trap();
}

void CheckValidated(const smoke::v1::Scenario& scenario) {
  const absl::Status valid = smoke::scenario::ValidateScenario(scenario);
  if (!valid.ok()) {
    Require(valid.code() == absl::StatusCode::kInvalidArgument);
    return;
  }
  absl::StatusOr<smoke::sim::CellMap> cells = smoke::sim::CellMap::Build(scenario.room());
  Require(cells.ok());
  absl::StatusOr<smoke::sim::ModelParams> params =
      smoke::sim::ModelParams::FromSettings(scenario.settings());
  Require(params.ok());
  if (cells->interior_cells() > kRunMaxCells) return;

  // Run it on the cpu backend (the GPU one is the GPU suite's business), one thread, with the
  // particle budget capped so that a step stays cheap.
  smoke::v1::Scenario small = scenario;
  small.mutable_settings()->set_backend(smoke::v1::BACKEND_CPU);
  if (params->particle_budget > kRunMaxParticles) {
    small.mutable_settings()->set_particle_budget(kRunMaxParticles);
  }
  absl::StatusOr<std::unique_ptr<smoke::sim::Simulation>> sim =
      smoke::sim::Simulation::Create(small, smoke::sim::SolverOptions(1));
  Require(sim.ok());
  smoke::testing::SimulationInvariants invariants(small, **sim);
  Require(invariants.Check(**sim).ok());
  Require(invariants.StepAndCheck(**sim, kRunSteps).ok());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const absl::string_view bytes(reinterpret_cast<const char*>(data), size);

  absl::StatusOr<smoke::v1::Scenario> text = smoke::scenario::ParseScenarioText(bytes, "<fuzz>");
  if (text.ok()) {
    CheckValidated(*text);
  } else {
    Require(text.status().code() == absl::StatusCode::kInvalidArgument);
    Require(absl::StartsWith(text.status().message(), "<fuzz>:"));
  }

  smoke::v1::Scenario binary;
  if (binary.ParseFromArray(data, static_cast<int>(size))) CheckValidated(binary);
  return 0;
}
