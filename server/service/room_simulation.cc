// The one file of the service that includes server/sim/simulation.h (and the room observer):
// everything the rooms read from or do to a simulation is here.
#include "server/service/room_simulation.h"

#include "server/service/room_geometry.h"

#include <deque>
#include <functional>
#include <thread>
#include <utility>

#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"

#include "absl/strings/str_cat.h"
#include "server/backends/backend_factory.h"
#include "server/scenario/scenario_validator.h"
#include "server/sim/room_observer.h"
#include "server/sim/simulation.h"
#include "server/sim/simulation_state.h"
#include "server/sim/vertical_profile.h"

namespace smoke::service {
namespace {

// A GPU solver's EGL context stays current on the thread that last used it, and EGL refuses a
// context that is current on another thread (EGL_BAD_ACCESS). So every call that may touch a
// GPU solver runs on this one thread, whichever thread (scheduler, gRPC) asks; that also makes
// the GPU rooms share the GPU in turn. Process-wide and never destroyed.
class GpuThread {
 public:
  static GpuThread& Get() {
    static GpuThread* const thread = new GpuThread;
    return *thread;
  }

  // Runs `job` on the GPU thread and waits for it.
  void Run(const std::function<void()>& job) {
    absl::Notification done;
    {
      absl::MutexLock lock(&mu_);
      jobs_.push_back([&job, &done] {
        job();
        done.Notify();
      });
    }
    done.WaitForNotification();
  }

 private:
  GpuThread() {
    std::thread([this] { Loop(); }).detach();
  }

  void Loop() {
    while (true) {
      std::function<void()> job;
      {
        absl::MutexLock lock(&mu_);
        mu_.Await(absl::Condition(
            +[](std::deque<std::function<void()>>* jobs) { return !jobs->empty(); }, &jobs_));
        job = std::move(jobs_.front());
        jobs_.pop_front();
      }
      job();
    }
  }

  absl::Mutex mu_;
  std::deque<std::function<void()>> jobs_ ABSL_GUARDED_BY(mu_);
};

}  // namespace

template <typename Call>
absl::Status RoomSimulation::OnSolverThread(Call&& call) const {
  if (!gpu_) return call();
  absl::Status status;
  GpuThread::Get().Run([&] { status = call(); });
  return status;
}

RoomSimulation::RoomSimulation(const smoke::v1::Scenario& scenario,
                               const RoomSimulationOptions& options)
    : scenario_(scenario), options_(options) {
  if (scenario_.settings().backend() == smoke::v1::BACKEND_UNSPECIFIED) {
    scenario_.mutable_settings()->set_backend(options_.default_backend);
  }
}

RoomSimulation::~RoomSimulation() {
  // GPU resources are released with the context current, on the GPU thread.
  (void)OnSolverThread([this] {
    observer_.reset();
    sim_.reset();
    return absl::OkStatus();
  });
}

absl::StatusOr<std::unique_ptr<RoomSimulation>> RoomSimulation::Create(
    const smoke::v1::Scenario& scenario, const RoomSimulationOptions& options) {
  std::unique_ptr<RoomSimulation> room(new RoomSimulation(scenario, options));
  if (absl::Status s = room->Build(); !s.ok()) return s;
  return room;
}

int64_t RoomSimulation::CellsOf(const smoke::v1::Room& room) {
  const double h = room.cell_size_m();
  const double cells = sim::CellMap::CellsAlong(room.size_m().x(), h) *
                       sim::CellMap::CellsAlong(room.size_m().y(), h) *
                       sim::CellMap::CellsAlong(room.size_m().z(), h);
  // Saturates (a finite room with a tiny cell can count past int64) rather than overflow.
  constexpr double kMost = 9.0e18;
  return !(cells < kMost) ? static_cast<int64_t>(kMost) : static_cast<int64_t>(cells);
}

absl::StatusOr<std::unique_ptr<RoomSimulation>> RoomSimulation::Restore(
    const smoke::v1::Scenario& scenario, const smoke::v1::SavedSimulation& saved,
    const RoomSimulationOptions& options) {
  std::unique_ptr<RoomSimulation> room(new RoomSimulation(scenario, options));
  if (absl::Status s = room->Build(&saved); !s.ok()) return s;
  return room;
}

absl::StatusOr<RoomSimulation::SavedCapture> RoomSimulation::CaptureState() const {
  SavedCapture capture;
  absl::StatusOr<sim::SimulationState> state = absl::UnknownError("not saved");
  if (absl::Status s = OnSolverThread([&] {
        state = sim_->SaveState();
        return state.status();
      });
      !s.ok()) {
    return s;
  }
  capture.state = *std::move(state);
  capture.detectors = observer_->detector_activations();
  return capture;
}

void RoomSimulation::WriteSavedState(const SavedCapture& capture,
                                     smoke::v1::SavedSimulation* out) {
  sim::StateToProto(capture.state, out);
  for (const std::optional<double>& activated : capture.detectors) {
    smoke::v1::SavedDetector* detector = out->add_detectors();
    detector->set_activated(activated.has_value());
    detector->set_activated_s(activated.value_or(0.0));
  }
}

absl::Status RoomSimulation::Build(const smoke::v1::SavedSimulation* saved) {
  // Before the first build a GPU or auto backend may make a GPU solver: build it there.
  const smoke::v1::Backend backend = scenario_.settings().backend();
  if (sim_ == nullptr) gpu_ = backend == smoke::v1::BACKEND_GPU || backend == smoke::v1::BACKEND_AUTO;
  absl::Status status = OnSolverThread([this, saved]() -> absl::Status {
    sim::SolverOptions solver_options(options_.solver_threads);
    solver_options.factory = backends::AnySolverFactory();
    absl::StatusOr<std::unique_ptr<sim::Simulation>> sim = absl::UnknownError("not built");
    std::vector<std::optional<double>> detectors;
    if (saved == nullptr) {
      sim = sim::Simulation::Create(scenario_, solver_options);
    } else {
      // Only a bound on what is read: Restore checks the particles against the real budget.
      const int64_t budget = scenario_.settings().particle_budget();
      absl::StatusOr<sim::SimulationState> state =
          sim::StateFromProto(*saved, budget > 0 ? budget : int64_t{1} << 30);
      if (!state.ok()) return state.status();
      for (const smoke::v1::SavedDetector& detector : saved->detectors()) {
        detectors.push_back(detector.activated() ? std::optional<double>(detector.activated_s())
                                                 : std::nullopt);
      }
      sim = sim::Simulation::Restore(scenario_, *state, solver_options);
    }
    if (!sim.ok()) return sim.status();
    auto observer = std::make_unique<sim::RoomObserver>(scenario_.probes(), (*sim)->cells());
    if (saved != nullptr) {
      if (absl::Status s = observer->RestoreDetectorActivations(detectors); !s.ok()) return s;
    }
    observer_.reset();
    sim_ = *std::move(sim);
    observer_ = std::move(observer);
    geometry_ = DescribeGeometry(scenario_, sim_->cells());
    warnings_ = scenario::ScenarioWarnings(scenario_);
    return absl::OkStatus();
  });
  if (sim_ != nullptr) gpu_ = sim_->solver().name() == "gpu";
  return status;
}

absl::Status RoomSimulation::Reset() { return Build(); }

absl::Status RoomSimulation::Step() {
  return OnSolverThread([this] { return sim_->Step(); });
}

double RoomSimulation::time_s() const { return sim_->time_s(); }
uint64_t RoomSimulation::tick() const { return sim_->step_index(); }
double RoomSimulation::dt_s() const { return sim_->params().dt_s; }
int RoomSimulation::nx() const { return sim_->cells().nx(); }
int RoomSimulation::ny() const { return sim_->cells().ny(); }
int RoomSimulation::nz() const { return sim_->cells().nz(); }
double RoomSimulation::cell_size_m() const { return sim_->cells().cell_size_m(); }
int64_t RoomSimulation::particle_budget() const { return sim_->params().particle_budget; }
double RoomSimulation::target_particles_per_cell() const {
  return sim_->params().target_particles_per_cell;
}
bool RoomSimulation::particle_budget_short() const { return sim_->budget_short(); }
absl::string_view RoomSimulation::backend_name() const { return sim_->solver().name(); }

codec::AxisBox RoomSimulation::bounds() const {
  const smoke::v1::Vec3& size = scenario_.room().size_m();
  codec::AxisBox box;
  box.max_m = {size.x(), size.y(), size.z()};
  return box;
}

absl::Status RoomSimulation::IgniteFire(absl::string_view fire) { return sim_->IgniteFire(fire); }

absl::Status RoomSimulation::ExtinguishFire(absl::string_view fire) {
  return sim_->ExtinguishFire(fire);
}

absl::Status RoomSimulation::SetFireRate(absl::string_view fire, double particles_per_s) {
  return sim_->SetFireRate(fire, particles_per_s);
}

absl::Status RoomSimulation::SetFireHrr(absl::string_view fire, double hrr_kw) {
  return sim_->SetFireHrr(fire, hrr_kw);
}

absl::Status RoomSimulation::SetOpening(absl::string_view opening, bool open) {
  return sim_->SetOpening(opening, open);
}

absl::StatusOr<bool> RoomSimulation::IsOpen(absl::string_view opening) const {
  return sim_->cells().IsOpen(opening);
}

absl::Status RoomSimulation::ReadDensity(std::vector<uint32_t>* counts) const {
  return OnSolverThread([&] { return sim_->solver().ReadDensity(counts); });
}

absl::Status RoomSimulation::ReadParticles(sim::ParticleSet* out) const {
  return OnSolverThread([&] { return sim_->solver().ReadParticles(out); });
}

absl::Status RoomSimulation::ReadParticles(sim::ParticleSet* out,
                                           codec::ParticleInput::Kick* kick) const {
  return OnSolverThread([&] {
    kick->seed = sim_->params().seed;
    // As the solvers apply it: the float amplitude (particle_motion.h).
    kick->amplitude_m = static_cast<double>(sim_->params().TurbulentKickFloatM());
    kick->moves = sim_->solver().counters().moves;
    return sim_->solver().ReadParticles(out);
  });
}

void RoomSimulation::FillCounts(smoke::v1::ParticleCounts* out) const {
  sim::SimCounters counters;
  (void)OnSolverThread([&] {
    counters = sim_->counters();
    return absl::OkStatus();
  });
  out->set_alive(counters.alive);
  out->set_emitted(counters.emitted);
  out->set_exited(counters.exited);
  out->set_refused(counters.refused);
}

absl::Status RoomSimulation::ReadCellFields(std::vector<float>* soot_kg_m3,
                                            std::vector<float>* temperature_c) {
  return OnSolverThread([&] {
    absl::StatusOr<sim::RoomObservation> seen = observer_->Observe(*sim_);
    if (!seen.ok()) return seen.status();
    return observer_->CellFields(soot_kg_m3, temperature_c);
  });
}

absl::Status RoomSimulation::FillMetrics(smoke::v1::FrameMetrics* out) {
  out->Clear();
  absl::StatusOr<sim::RoomObservation> seen = absl::UnknownError("not observed");
  if (absl::Status s = OnSolverThread([&] {
        seen = observer_->Observe(*sim_);
        return seen.status();
      });
      !s.ok()) {
    return s;
  }
  if (seen->soot.in_room_kg > 0.0) {
    out->set_layer_height_m(seen->layer_height_m);
  } else {
    // No soot (bare model sources): the model's own interface, half the target density.
    std::vector<double> profile;
    profile.reserve(seen->profile.size());
    for (const sim::ProfileLayer& layer : seen->profile) profile.push_back(layer.particles_per_cell);
    out->set_layer_height_m(sim::LayerHeight(
        profile, sim_->cells().cell_size_m(),
        sim::kLayerThresholdOfTarget * sim_->params().target_particles_per_cell));
  }
  for (const sim::SpaceObservation& space : seen->spaces) {
    smoke::v1::SpaceReading* reading = out->add_spaces();
    reading->set_name(space.name);
    reading->set_layer_height_m(space.layer_height_m);
    reading->set_layer_height_thermal_m(space.layer_height_thermal_m);
    reading->set_upper_temperature_c(space.upper_temperature_c);
    reading->set_lower_temperature_c(space.lower_temperature_c);
    reading->set_soot_kg(space.soot_kg);
  }
  for (const sim::OpeningFlow& flow : seen->openings) {
    smoke::v1::OpeningReading* reading = out->add_openings();
    reading->set_name(flow.name);
    reading->set_smoke_out_kg_per_s(flow.out_kg_per_s);
    reading->set_smoke_in_kg_per_s(flow.in_kg_per_s);
  }
  for (const sim::ProbeObservation& probe : seen->probes) {
    smoke::v1::ProbeReading* reading = out->add_probes();
    reading->set_name(probe.name);
    reading->set_particles_per_cell(probe.particles_per_cell);
    reading->set_visibility_m(probe.visibility_m);
    reading->set_soot_kg_m3(probe.soot_kg_m3);
    auto value = [reading](const char* name, double v) {
      smoke::v1::NamedValue* named = reading->add_values();
      named->set_name(name);
      named->set_value(v);
    };
    value("temperature_c", probe.temperature_c);
    value("optical_density_per_m", probe.optical_density_per_m);
    value("obscuration_percent_per_m", probe.obscuration_percent_per_m);
    value("detector_activated", probe.detector_activated ? 1.0 : 0.0);
  }
  for (const sim::FireReading& fire : seen->fires) {
    smoke::v1::FireReading* reading = out->add_fires();
    reading->set_name(fire.name);
    reading->set_burning(fire.burning);
    reading->set_hrr_kw(fire.hrr_kw);
    reading->set_emission_particles_per_s(fire.emission_particles_per_s);
  }
  FillCounts(out->mutable_particles());
  return absl::OkStatus();
}

}  // namespace smoke::service
