// Room: one training room on the server. Owns its RoomSimulation and its FrameHub, keeps the
// room's clock (simulated time runs at time_scale times the time of the scheduler's Clock from
// an anchor, or stands still while paused), and applies the instructor's controls between
// steps. Step costs and snapshot lock times are measured on that Clock too.
//
// Stepping happens in Tick, called by the RoomScheduler on one of its threads when the room's
// next step is due: it runs the steps whose simulated time the clock has reached (at most
// kMaxStepsPerTick; a room that cannot keep up falls behind, reports lag_s, and past
// kMaxLagS drops the lost time instead of catching up), publishes the due frames after each
// step, and arms the next wake-up. A paused room arms nothing and costs nothing.
//
// Thread-safety: thread-safe. One mutex guards the simulation, the hub and the clock; controls,
// status reads, subscriptions and ticks are serialised on it. Rooms are held by shared_ptr: the
// registry, the scheduler (weakly) and every subscriber (until its stream is done).
#ifndef SMOKE_SERVER_SERVICE_ROOM_H_
#define SMOKE_SERVER_SERVICE_ROOM_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "server/clock/clock.h"
#include "server/service/frame_hub.h"
#include "server/service/room_simulation.h"
#include "server/service/server_metrics.h"
#include "smoke/v1/scenario.pb.h"
#include "smoke/v1/service.pb.h"
#include "smoke/v1/state.pb.h"

namespace smoke::service {

class RoomScheduler;

struct RoomClockOptions {
  double time_scale = 1.0;
  bool start_paused = false;
};

class Room : public std::enable_shared_from_this<Room> {
 public:
  static constexpr int kMaxStepsPerTick = 8;
  static constexpr double kMaxLagS = 1.0;
  // The shortest time step a room accepts (CreateRoom answers INVALID_ARGUMENT below it). A
  // room's step budget is kMaxStepsPerTick steps per wake-up and at most kMaxLagS of lag before
  // it drops time; a step must make progress against both. At 1 ms a tick's budget covers 8 ms
  // of simulated time, a second of lag is 125 ticks, a 10 Hz frame comes every 100 steps, and
  // at time scale 1 a room asks for 1000 steps per wall second: about the most one scheduler
  // thread gives a room it shares with others. Far below it (dt_s 1e-9) a room is all steps
  // and no progress: each tick drops its lag, a frame needs 1e8 steps, and a core stays busy.
  static constexpr double kMinDtS = 1e-3;

  // Builds the simulation (errors: RoomSimulation::Create). `scheduler` and `metrics` are
  // borrowed and must outlive the room. Call Start() once the room is registered. The room
  // reads time from the scheduler's clock (RoomScheduler::clock()): its wake-ups are points on
  // that clock, so the two can never disagree.
  static absl::StatusOr<std::shared_ptr<Room>> Create(std::string id,
                                                      const smoke::v1::Scenario& scenario,
                                                      const RoomClockOptions& clock,
                                                      const RoomSimulationOptions& sim_options,
                                                      RoomScheduler* scheduler,
                                                      ServerMetrics* metrics);

  // A room saved by Snapshot (smoke-server --state-dir), continuing at its saved simulated
  // time, paused or not and at its time scale as saved. Errors: RoomSimulation::Restore's.
  static absl::StatusOr<std::shared_ptr<Room>> Restore(const smoke::v1::RoomStateFile& saved,
                                                       const RoomSimulationOptions& sim_options,
                                                       RoomScheduler* scheduler,
                                                       ServerMetrics* metrics);

  const std::string& id() const { return id_; }

  // Everything needed to bring the room back (Restore): the state is copied under the room's
  // lock between steps, then converted to the proto outside it (the room steps on meanwhile);
  // serialising and writing the file is the caller's. `*locked_for` (when given) gets how long
  // the lock was held. Errors: the solver's read-back.
  absl::Status Snapshot(smoke::v1::RoomStateFile* out, absl::Duration* locked_for = nullptr) const
      ABSL_LOCKS_EXCLUDED(mu_);

  // Arms the first wake-up (unless paused).
  void Start() ABSL_LOCKS_EXCLUDED(mu_);
  // Ends every subscription with `status` and stops stepping for good.
  void Close(const absl::Status& status) ABSL_LOCKS_EXCLUDED(mu_);

  // Runs `control` on the simulation between steps. Its error is returned and, by the
  // simulation's contract, leaves the room unchanged.
  absl::Status Control(const std::function<absl::Status(RoomSimulation&)>& control)
      ABSL_LOCKS_EXCLUDED(mu_);
  void Pause() ABSL_LOCKS_EXCLUDED(mu_);
  void Resume() ABSL_LOCKS_EXCLUDED(mu_);
  void SetTimeScale(double time_scale) ABSL_LOCKS_EXCLUDED(mu_);
  absl::Status Reset() ABSL_LOCKS_EXCLUDED(mu_);
  bool paused() const ABSL_LOCKS_EXCLUDED(mu_);

  // Status now (reads the solver back for the layer height and the probes).
  absl::StatusOr<smoke::v1::RoomStatus> Status() const ABSL_LOCKS_EXCLUDED(mu_);
  absl::StatusOr<smoke::v1::RoomInfo> Info() const ABSL_LOCKS_EXCLUDED(mu_);
  // Fixed at creation: cells and particle budget, for the registry's limits.
  int64_t cells() const { return cells_; }
  int64_t particle_budget() const { return particle_budget_; }
  double dt_s() const { return dt_s_; }
  codec::AxisBox bounds() const { return bounds_; }

  // Subscriptions. NotFound after Close, ResourceExhausted when the room already has
  // `max_subscribers`, and the errors of FrameHub::Add.
  absl::StatusOr<std::shared_ptr<FrameStream>> Subscribe(const FrameSetting& setting,
                                                         FrameSink* sink, int max_subscribers)
      ABSL_LOCKS_EXCLUDED(mu_);
  void Unsubscribe(FrameStream* stream, FrameSink* sink) ABSL_LOCKS_EXCLUDED(mu_);
  // Counts of every subscriber's outcome, for the room status.
  void CountDelivery(uint64_t sent, uint64_t dropped);

  struct Wake {
    absl::Time due;  // on the scheduler's clock
    uint64_t seq;
  };
  // The scheduler's entry point. Stale wake-ups (seq no longer current) do nothing.
  std::optional<Wake> Tick(uint64_t seq) ABSL_LOCKS_EXCLUDED(mu_);

 private:
  Room(std::string id, std::unique_ptr<RoomSimulation> sim, const RoomClockOptions& clock,
       RoomScheduler* scheduler, ServerMetrics* metrics);
  // Re-anchors the clock at now (keeps simulated time continuous across scale changes).
  void AnchorLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  Wake ArmLocked(absl::Time due) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  absl::Time NextDueLocked() const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // Simulated time the room's clock has reached at `now`.
  double TargetSimSLocked(absl::Time now) const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  absl::Status FillStatusLocked(smoke::v1::RoomStatus* out) const
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  const std::string id_;
  RoomScheduler* const scheduler_;
  Clock* const clock_;  // the scheduler's
  ServerMetrics* const metrics_;
  int64_t cells_ = 0;
  int64_t particle_budget_ = 0;
  double dt_s_ = 0.0;
  codec::AxisBox bounds_;

  mutable absl::Mutex mu_;
  std::unique_ptr<RoomSimulation> sim_ ABSL_GUARDED_BY(mu_);
  FrameHub hub_ ABSL_GUARDED_BY(mu_);
  bool paused_ ABSL_GUARDED_BY(mu_) = false;
  bool closed_ ABSL_GUARDED_BY(mu_) = false;
  double time_scale_ ABSL_GUARDED_BY(mu_) = 1.0;
  absl::Time anchor_wall_ ABSL_GUARDED_BY(mu_);
  double anchor_sim_s_ ABSL_GUARDED_BY(mu_) = 0.0;
  double lag_s_ ABSL_GUARDED_BY(mu_) = 0.0;
  double step_cost_ms_ ABSL_GUARDED_BY(mu_) = 0.0;  // exponential mean
  uint64_t wake_seq_ ABSL_GUARDED_BY(mu_) = 0;
  std::atomic<uint64_t> frames_sent_{0};
  std::atomic<uint64_t> frames_dropped_{0};
};

}  // namespace smoke::service

#endif  // SMOKE_SERVER_SERVICE_ROOM_H_
