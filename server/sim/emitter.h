// Emitter: turns the room's fires into new particles, step by step, deterministically.
//
// Each burning fire accrues rate * dt particles per step (the fraction carries over). Plan
// decides how many particles each fire emits in a step and their ids (an EmissionPlan, a few
// words per fire); where the k-th of them lands is PlaceBirth (emission_plan.h), a pure function
// of (seed, step, fire index, k): uniform over the square burner of the fire's area, in the
// bottom half of the cell layer the burner sits on. So every backend, which realises the plan in
// its Solver::Step (the GPU in a shader), and a room restored from a save, emits exactly the
// same particles. At the particle budget emission pauses and the particles it would have made
// are counted as refused.
//
// Not thread-safe.
#ifndef SMOKE_SERVER_SIM_EMITTER_H_
#define SMOKE_SERVER_SIM_EMITTER_H_

#include <cstdint>
#include <string>
#include "absl/strings/string_view.h"
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/sim/cell_map.h"
#include "server/sim/emission_plan.h"
#include "server/sim/particle_set.h"
#include "smoke/v1/scenario.pb.h"

namespace smoke::sim {

// Where a source's births go. The main burst spreads uniformly over
// [b + column_base_m, b + column_base_m + h / 2 + column_m] above the bottom b of the burner's
// cell layer (all zeros: on the burner); with plume_fraction > 0 and column_base_m >= h, that
// share of the births goes to a second burst over the plume column below it,
// [b, b + column_base_m). Every value finite and >= 0, column_base_m a multiple of h,
// plume_fraction <= 1. A fire driven by its plume emits the smoke its plume delivers into the
// layer: born in the layer above the interface, and partly in the column that carries it there.
struct BirthSpread {
  double column_m = 0.0;
  double column_base_m = 0.0;
  double plume_fraction = 0.0;
};

class Emitter {
 public:
  // The largest rate a source may have, particles/s: far above any budget's fill rate (1e8
  // particles in one 0.1 s step), and small enough that a step's births fit any integer.
  static constexpr double kMaxRatePerS = 1e9;

  // `fires` must have passed scenario validation (inside the room, on a free cell). `cells` is
  // borrowed and must outlive the emitter.
  Emitter(const CellMap& cells, uint64_t seed,
          const google::protobuf::RepeatedPtrField<smoke::v1::Fire>& fires);

  // Plans the births of step `step` (dt seconds) into `out` (replaced): at most `room_left`
  // particles over all fires; ids continue from the last one emitted. Counts them as emitted
  // (and the ones over `room_left` as refused): realise every plan, in order.
  void Plan(uint64_t step, double dt_s, int64_t room_left, EmissionPlan* out);

  // Plan, realised on the host: the particles of step `step` into `out` (cleared first), as
  // AppendBirths places them.
  void Emit(uint64_t step, double dt_s, int64_t room_left, ParticleSet* out);

  // Fire control by name; NotFound for an unknown fire, InvalidArgument for a rate that is not
  // in [0, kMaxRatePerS].
  absl::Status Ignite(absl::string_view fire);
  absl::Status Extinguish(absl::string_view fire);
  absl::Status SetRate(absl::string_view fire, double particles_per_s);
  // The same by the fire's index in the scenario, for a driver that sets every fire's rate each
  // step (fire physics): `particles_per_s` finite and >= 0, `fire` < the number of fires.
  // A rate above kMaxRatePerS is taken as kMaxRatePerS (a plume's volume flow in tiny cells can
  // exceed it; the budget caps the room long before). `spread` places the births (BirthSpread).
  void SetSource(size_t fire, double particles_per_s, bool burning,
                 const BirthSpread& spread = {});

  bool any_burning() const;
  // Fire `fire` (scenario index) is emitting, and at what rate (particles/s) when it does.
  bool burning(size_t fire) const { return sources_[fire].burning; }
  double rate(size_t fire) const { return sources_[fire].rate_per_s; }
  // Particles emitted so far; also the id serial the next one gets (ids are its low 32 bits).
  int64_t emitted() const { return emitted_; }
  int64_t refused() const { return refused_; }

  // The emitter's whole mutable state, for saving a room: per fire (scenario order) its rate,
  // whether it burns and the fractional particle it owes, and the two counters.
  struct SourceState {
    double rate_per_s = 0.0;
    bool burning = false;
    double carry = 0.0;
  };
  struct State {
    std::vector<SourceState> sources;
    int64_t emitted = 0;
    int64_t refused = 0;
  };
  State state() const;
  // Puts back a state() of an emitter built from the same fires. InvalidArgument (naming the
  // field) for a different number of fires, a negative or non-finite rate, a carry outside
  // [0, 1) or negative counters; the emitter is unchanged then.
  absl::Status Restore(const State& state);

 private:
  struct Source {
    std::string name;
    float x_m, y_m, z_m;  // burner centre, base height
    float half_side_m;    // half the side of the square burner
    double rate_per_s;
    bool burning;
    double carry = 0.0;  // fractional particles owed
    BirthSpread spread = {};  // SetSource
  };
  absl::StatusOr<Source*> Find(absl::string_view name);

  const CellMap& cells_;
  uint64_t seed_;
  EmissionPlan plan_;  // Emit's scratch
  std::vector<Source> sources_;
  int64_t emitted_ = 0;
  int64_t refused_ = 0;
};

}  // namespace smoke::sim

#endif  // SMOKE_SERVER_SIM_EMITTER_H_
