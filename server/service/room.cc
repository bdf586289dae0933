#include "server/service/room.h"

#include <algorithm>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "server/service/room_scheduler.h"
#include "server/service/service_log.h"

namespace smoke::service {

absl::StatusOr<std::shared_ptr<Room>> Room::Create(std::string id,
                                                   const smoke::v1::Scenario& scenario,
                                                   const RoomClockOptions& clock,
                                                   const RoomSimulationOptions& sim_options,
                                                   RoomScheduler* scheduler,
                                                   ServerMetrics* metrics) {
  absl::StatusOr<std::unique_ptr<RoomSimulation>> sim =
      RoomSimulation::Create(scenario, sim_options);
  if (!sim.ok()) return sim.status();
  return std::shared_ptr<Room>(
      new Room(std::move(id), *std::move(sim), clock, scheduler, metrics));
}

absl::StatusOr<std::shared_ptr<Room>> Room::Restore(const smoke::v1::RoomStateFile& saved,
                                                    const RoomSimulationOptions& sim_options,
                                                    RoomScheduler* scheduler,
                                                    ServerMetrics* metrics) {
  absl::StatusOr<std::unique_ptr<RoomSimulation>> sim =
      RoomSimulation::Restore(saved.scenario(), saved.simulation(), sim_options);
  if (!sim.ok()) return sim.status();
  RoomClockOptions clock;
  clock.time_scale = saved.time_scale();
  clock.start_paused = saved.paused();
  return std::shared_ptr<Room>(new Room(saved.room_id(), *std::move(sim), clock, scheduler, metrics));
}

absl::Status Room::Snapshot(smoke::v1::RoomStateFile* out, absl::Duration* locked_for) const {
  out->Clear();
  out->set_room_id(id_);
  absl::StatusOr<RoomSimulation::SavedCapture> capture;
  {
    absl::MutexLock lock(&mu_);
    const absl::Time locked = clock_->Now();
    *out->mutable_scenario() = sim_->scenario();
    out->set_paused(paused_);
    out->set_time_scale(time_scale_);
    out->set_saved_unix_us(absl::ToUnixMicros(absl::Now()));  // a wall-clock stamp for the file
    capture = sim_->CaptureState();
    if (locked_for != nullptr) *locked_for = clock_->Now() - locked;
  }
  if (!capture.ok()) return capture.status();
  RoomSimulation::WriteSavedState(*capture, out->mutable_simulation());
  return absl::OkStatus();
}

Room::Room(std::string id, std::unique_ptr<RoomSimulation> sim, const RoomClockOptions& clock,
           RoomScheduler* scheduler, ServerMetrics* metrics)
    : id_(std::move(id)),
      scheduler_(scheduler),
      clock_(scheduler->clock()),
      metrics_(metrics),
      hub_(id_, metrics) {
  cells_ = int64_t{sim->nx()} * sim->ny() * sim->nz();
  particle_budget_ = sim->particle_budget();
  dt_s_ = sim->dt_s();
  bounds_ = sim->bounds();
  absl::MutexLock lock(&mu_);
  sim_ = std::move(sim);
  paused_ = clock.start_paused;
  time_scale_ = clock.time_scale;
  AnchorLocked();
}

void Room::AnchorLocked() {
  anchor_wall_ = clock_->Now();
  anchor_sim_s_ = sim_->time_s();
  lag_s_ = 0.0;
}

Room::Wake Room::ArmLocked(absl::Time due) { return {due, ++wake_seq_}; }

absl::Time Room::NextDueLocked() const {
  const double wall_s = (sim_->time_s() + dt_s_ - anchor_sim_s_) / time_scale_;
  // Bounded, whatever the time scale (validation keeps it >= kMinTimeScale; a day is far beyond
  // any step). Rounded up to whole nanoseconds so that at the due time the clock has reached
  // the step's end: a clock that stands still there (a fake one) then steps instead of
  // re-arming the same instant.
  return anchor_wall_ +
         absl::Ceil(absl::Seconds(std::clamp(wall_s, 0.0, 86400.0)), absl::Nanoseconds(1));
}

double Room::TargetSimSLocked(absl::Time now) const {
  return anchor_sim_s_ + absl::ToDoubleSeconds(now - anchor_wall_) * time_scale_;
}

void Room::Start() {
  Wake wake;
  {
    absl::MutexLock lock(&mu_);
    if (paused_ || closed_) return;
    AnchorLocked();
    wake = ArmLocked(NextDueLocked());
  }
  scheduler_->Wake(weak_from_this(), wake.seq, wake.due);
}

void Room::Close(const absl::Status& status) {
  absl::MutexLock lock(&mu_);
  closed_ = true;
  ++wake_seq_;
  hub_.CloseAll(status);
}

absl::Status Room::Control(const std::function<absl::Status(RoomSimulation&)>& control) {
  absl::MutexLock lock(&mu_);
  if (closed_) return absl::NotFoundError(absl::StrCat("room_id: room \"", id_, "\" was deleted"));
  return control(*sim_);
}

void Room::Pause() {
  absl::MutexLock lock(&mu_);
  paused_ = true;
  ++wake_seq_;  // the pending wake-up goes stale
}

void Room::Resume() {
  Wake wake;
  {
    absl::MutexLock lock(&mu_);
    if (!paused_ || closed_) return;
    paused_ = false;
    AnchorLocked();
    wake = ArmLocked(NextDueLocked());
  }
  scheduler_->Wake(weak_from_this(), wake.seq, wake.due);
}

void Room::SetTimeScale(double time_scale) {
  Wake wake;
  {
    absl::MutexLock lock(&mu_);
    time_scale_ = time_scale;
    AnchorLocked();
    if (paused_ || closed_) return;
    wake = ArmLocked(NextDueLocked());
  }
  scheduler_->Wake(weak_from_this(), wake.seq, wake.due);
}

absl::Status Room::Reset() {
  Wake wake;
  {
    absl::MutexLock lock(&mu_);
    if (absl::Status s = sim_->Reset(); !s.ok()) return s;
    hub_.ForceKeyframes();
    AnchorLocked();
    if (paused_ || closed_) return absl::OkStatus();
    wake = ArmLocked(NextDueLocked());
  }
  scheduler_->Wake(weak_from_this(), wake.seq, wake.due);
  return absl::OkStatus();
}

bool Room::paused() const {
  absl::MutexLock lock(&mu_);
  return paused_;
}

std::optional<Room::Wake> Room::Tick(uint64_t seq) {
  absl::MutexLock lock(&mu_);
  if (seq != wake_seq_ || paused_ || closed_) return std::nullopt;
  for (int steps = 0; steps < kMaxStepsPerTick; ++steps) {
    const absl::Time now = clock_->Now();
    const double target_s = TargetSimSLocked(now);
    // A step covering [t, t + dt] runs once the clock has reached t + dt.
    if (sim_->time_s() + dt_s_ > target_s + 1e-9) break;
    absl::Status status = sim_->Step();
    const double cost_s = absl::ToDoubleSeconds(clock_->Now() - now);
    step_cost_ms_ = step_cost_ms_ == 0.0 ? cost_s * 1e3 : 0.9 * step_cost_ms_ + 0.1 * cost_s * 1e3;
    metrics_->steps.fetch_add(1, std::memory_order_relaxed);
    metrics_->step_seconds.Observe(cost_s);
    if (status.ok()) status = hub_.Publish(*sim_, absl::ToUnixMicros(absl::Now()));
    if (!status.ok()) {
      // A solver or encoder failure: stop stepping rather than stream a broken room.
      paused_ = true;
      LogEvent(absl::StrCat("room ", id_, " paused after an error at t = ", sim_->time_s(),
                            " s: ", status.ToString()));
      return std::nullopt;
    }
  }
  lag_s_ = std::max(0.0, TargetSimSLocked(clock_->Now()) - sim_->time_s() - dt_s_);
  if (lag_s_ > kMaxLagS) {
    // Cannot keep up: drop the lost time rather than spiral.
    anchor_wall_ = clock_->Now();
    anchor_sim_s_ = sim_->time_s();
  }
  return ArmLocked(NextDueLocked());
}

absl::StatusOr<std::shared_ptr<FrameStream>> Room::Subscribe(const FrameSetting& setting,
                                                             FrameSink* sink,
                                                             int max_subscribers) {
  absl::MutexLock lock(&mu_);
  if (closed_) return absl::NotFoundError(absl::StrCat("room_id: room \"", id_, "\" was deleted"));
  if (hub_.subscribers() >= static_cast<size_t>(max_subscribers)) {
    return absl::ResourceExhaustedError(
        absl::StrCat("room_id: room \"", id_, "\" has its limit of ", max_subscribers,
                     " subscribers (--max_subscribers_per_room)"));
  }
  return hub_.Add(setting, sink);
}

void Room::Unsubscribe(FrameStream* stream, FrameSink* sink) {
  absl::MutexLock lock(&mu_);
  hub_.Remove(stream, sink);
}

void Room::CountDelivery(uint64_t sent, uint64_t dropped) {
  frames_sent_.fetch_add(sent, std::memory_order_relaxed);
  frames_dropped_.fetch_add(dropped, std::memory_order_relaxed);
}

absl::Status Room::FillStatusLocked(smoke::v1::RoomStatus* out) const {
  out->set_room_id(id_);
  out->set_sim_time_s(sim_->time_s());
  out->set_tick(sim_->tick());
  out->set_paused(paused_);
  out->set_time_scale(time_scale_);
  smoke::v1::FrameMetrics metrics;
  if (absl::Status s = sim_->FillMetrics(&metrics); !s.ok()) return s;
  *out->mutable_particles() = metrics.particles();
  out->set_layer_height_m(metrics.layer_height_m());
  *out->mutable_spaces() = metrics.spaces();
  *out->mutable_probes() = metrics.probes();
  *out->mutable_fires() = metrics.fires();
  for (const smoke::v1::Opening& opening : sim_->scenario().room().openings()) {
    smoke::v1::OpeningState* state = out->add_openings();
    state->set_name(opening.name());
    absl::StatusOr<bool> open = sim_->IsOpen(opening.name());
    state->set_open(open.ok() && *open);
    for (const smoke::v1::OpeningReading& flow : metrics.openings()) {
      if (flow.name() != opening.name()) continue;
      state->set_smoke_out_kg_per_s(flow.smoke_out_kg_per_s());
      state->set_smoke_in_kg_per_s(flow.smoke_in_kg_per_s());
    }
  }
  out->set_step_cost_ms(step_cost_ms_);
  out->set_lag_s(paused_ ? 0.0 : lag_s_);
  out->set_subscribers(static_cast<uint32_t>(hub_.subscribers()));
  out->set_frames_sent(frames_sent_.load(std::memory_order_relaxed));
  out->set_frames_dropped(frames_dropped_.load(std::memory_order_relaxed));
  out->set_target_particles_per_cell(sim_->target_particles_per_cell());
  out->set_particle_budget_short(sim_->particle_budget_short());
  return absl::OkStatus();
}

absl::StatusOr<smoke::v1::RoomStatus> Room::Status() const {
  absl::MutexLock lock(&mu_);
  smoke::v1::RoomStatus status;
  if (absl::Status s = FillStatusLocked(&status); !s.ok()) return s;
  return status;
}

absl::StatusOr<smoke::v1::RoomInfo> Room::Info() const {
  absl::MutexLock lock(&mu_);
  smoke::v1::RoomInfo info;
  const smoke::v1::Scenario& scenario = sim_->scenario();
  info.set_room_id(id_);
  info.set_scenario_name(scenario.name());
  *info.mutable_size_m() = scenario.room().size_m();
  info.set_cell_size_m(sim_->cell_size_m());
  info.set_nx(static_cast<uint32_t>(sim_->nx()));
  info.set_ny(static_cast<uint32_t>(sim_->ny()));
  info.set_nz(static_cast<uint32_t>(sim_->nz()));
  info.set_backend(std::string(sim_->backend_name()));
  info.set_dt_s(dt_s_);
  info.set_particle_budget(particle_budget_);
  for (const smoke::v1::Fire& fire : scenario.fires()) info.add_fires(fire.name());
  for (const smoke::v1::Opening& opening : scenario.room().openings()) {
    info.add_openings(opening.name());
  }
  for (const smoke::v1::Probe& probe : scenario.probes()) info.add_probes(probe.name());
  *info.mutable_geometry() = sim_->geometry();
  for (const std::string& warning : sim_->warnings()) info.add_warnings(warning);
  if (absl::Status s = FillStatusLocked(info.mutable_status()); !s.ok()) return s;
  return info;
}

}  // namespace smoke::service
