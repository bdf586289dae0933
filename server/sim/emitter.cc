#include "server/sim/emitter.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"

namespace smoke::sim {

Emitter::Emitter(const CellMap& cells, uint64_t seed,
                 const google::protobuf::RepeatedPtrField<smoke::v1::Fire>& fires)
    : cells_(cells), seed_(seed) {
  for (const smoke::v1::Fire& fire : fires) {
    sources_.push_back(Source{fire.name(), static_cast<float>(fire.position_m().x()),
                              static_cast<float>(fire.position_m().y()),
                              static_cast<float>(fire.position_m().z()),
                              static_cast<float>(0.5 * std::sqrt(fire.area_m2())),
                              fire.emission_particles_per_s(), fire.ignited()});
  }
}

void Emitter::Plan(uint64_t step, double dt_s, int64_t room_left, EmissionPlan* out) {
  out->seed = seed_;
  out->step = step;
  out->bursts.clear();
  const float h = cells_.cell_size_m();
  for (size_t f = 0; f < sources_.size(); ++f) {
    Source& src = sources_[f];
    if (!src.burning) continue;
    src.carry += src.rate_per_s * dt_s;
    const int64_t owed = static_cast<int64_t>(std::floor(src.carry));
    src.carry -= static_cast<double>(owed);
    const int64_t n = std::clamp<int64_t>(room_left, 0, owed);
    refused_ += owed - n;
    room_left -= n;
    if (n == 0) continue;
    EmissionPlan::Burst burst;
    burst.fire = static_cast<uint32_t>(f);
    burst.x_m = src.x_m;
    burst.z_m = src.z_m;
    burst.half_side_m = src.half_side_m;
    // The bottom of the cell layer the burner stands on (CellMap's rule, as the Simulation's).
    const float burner_cell_m = static_cast<float>(cells_.AxisCell(src.y_m, cells_.ny())) * h;
    const BirthSpread& spread = src.spread;
    // The plume column's share, as the difference of floor(fraction * serial) at both ends of
    // this step's serials: exact over time without a carry to keep, never more than n.
    int64_t in_plume = 0;
    if (spread.plume_fraction > 0.0 && spread.column_base_m >= static_cast<double>(h)) {
      const double share = std::min(spread.plume_fraction, 1.0);
      in_plume = static_cast<int64_t>(std::floor(share * static_cast<double>(emitted_ + n))) -
                 static_cast<int64_t>(std::floor(share * static_cast<double>(emitted_)));
      in_plume = std::clamp<int64_t>(in_plume, 0, n);
    }
    if (in_plume > 0) {
      EmissionPlan::Burst plume = burst;
      plume.stream = burst.fire | kPlumeStreamBit;
      plume.base_y_m = burner_cell_m;
      plume.column_m = static_cast<float>(spread.column_base_m) - 0.5f * h;
      plume.count = static_cast<uint32_t>(in_plume);
      plume.first_id = static_cast<uint32_t>(emitted_);
      out->bursts.push_back(plume);
      emitted_ += in_plume;
    }
    if (n > in_plume) {
      burst.stream = burst.fire;
      burst.base_y_m = burner_cell_m + static_cast<float>(spread.column_base_m);
      burst.column_m = static_cast<float>(spread.column_m);
      burst.count = static_cast<uint32_t>(n - in_plume);
      burst.first_id = static_cast<uint32_t>(emitted_);
      out->bursts.push_back(burst);
      emitted_ += n - in_plume;
    }
  }
}

void Emitter::Emit(uint64_t step, double dt_s, int64_t room_left, ParticleSet* out) {
  Plan(step, dt_s, room_left, &plan_);
  out->clear();
  AppendBirths(plan_, cells_, out);
}

absl::StatusOr<Emitter::Source*> Emitter::Find(absl::string_view name) {
  for (Source& src : sources_) {
    if (src.name == name) return &src;
  }
  return absl::NotFoundError(absl::StrCat("no fire named \"", name, "\""));
}

absl::Status Emitter::Ignite(absl::string_view fire) {
  absl::StatusOr<Source*> src = Find(fire);
  if (!src.ok()) return src.status();
  (*src)->burning = true;
  return absl::OkStatus();
}

absl::Status Emitter::Extinguish(absl::string_view fire) {
  absl::StatusOr<Source*> src = Find(fire);
  if (!src.ok()) return src.status();
  (*src)->burning = false;
  (*src)->carry = 0.0;
  return absl::OkStatus();
}

absl::Status Emitter::SetRate(absl::string_view fire, double particles_per_s) {
  if (!std::isfinite(particles_per_s) || particles_per_s < 0.0 || particles_per_s > kMaxRatePerS) {
    return absl::InvalidArgumentError(absl::StrCat("emission_particles_per_s: must be in [0, ",
                                                   kMaxRatePerS, "], got ", particles_per_s));
  }
  absl::StatusOr<Source*> src = Find(fire);
  if (!src.ok()) return src.status();
  (*src)->rate_per_s = particles_per_s;
  return absl::OkStatus();
}

void Emitter::SetSource(size_t fire, double particles_per_s, bool burning,
                        const BirthSpread& spread) {
  Source& src = sources_[fire];
  src.rate_per_s = std::min(particles_per_s, kMaxRatePerS);
  src.spread = spread;
  if (src.burning && !burning) src.carry = 0.0;
  src.burning = burning;
}

bool Emitter::any_burning() const {
  return std::any_of(sources_.begin(), sources_.end(),
                     [](const Source& s) { return s.burning && s.rate_per_s > 0.0; });
}

Emitter::State Emitter::state() const {
  State out;
  out.sources.reserve(sources_.size());
  for (const Source& src : sources_) out.sources.push_back({src.rate_per_s, src.burning, src.carry});
  out.emitted = emitted_;
  out.refused = refused_;
  return out;
}

absl::Status Emitter::Restore(const State& state) {
  if (state.sources.size() != sources_.size()) {
    return absl::InvalidArgumentError(absl::StrCat("emitter.sources: ", state.sources.size(),
                                                   " sources for ", sources_.size(), " fires"));
  }
  for (size_t f = 0; f < state.sources.size(); ++f) {
    const SourceState& src = state.sources[f];
    if (!std::isfinite(src.rate_per_s) || src.rate_per_s < 0.0) {
      return absl::InvalidArgumentError(absl::StrCat(
          "emitter.sources[", f, "].rate_per_s: must be finite and >= 0, got ", src.rate_per_s));
    }
    if (!(src.carry >= 0.0 && src.carry < 1.0)) {
      return absl::InvalidArgumentError(absl::StrCat(
          "emitter.sources[", f, "].carry: must be in [0, 1), got ", src.carry));
    }
  }
  if (state.emitted < 0 || state.refused < 0) {
    return absl::InvalidArgumentError(absl::StrCat("emitter: negative counters (emitted ",
                                                   state.emitted, ", refused ", state.refused,
                                                   ")"));
  }
  for (size_t f = 0; f < sources_.size(); ++f) {
    sources_[f].rate_per_s = state.sources[f].rate_per_s;
    sources_[f].burning = state.sources[f].burning;
    sources_[f].carry = state.sources[f].carry;
  }
  emitted_ = state.emitted;
  refused_ = state.refused;
  return absl::OkStatus();
}

}  // namespace smoke::sim
