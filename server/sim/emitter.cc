#include "server/sim/emitter.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "server/sim/counter_rng.h"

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

void Emitter::Emit(uint64_t step, double dt_s, int64_t room_left, ParticleSet* out) {
  out->clear();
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
    // The bottom half of the cell layer the burner stands on.
    const float base_y = std::floor(src.y_m / h) * h;
    for (int64_t k = 0; k < n; ++k) {
      const uint32_t draw = static_cast<uint32_t>(3 * k);
      const auto stream = static_cast<uint32_t>(step);
      const auto fire = static_cast<uint32_t>(f);
      float x = src.x_m + src.half_side_m * (2.0f * UnitFloat(CounterHash(seed_, stream, fire, draw)) - 1.0f);
      float y = base_y + 0.5f * h * UnitFloat(CounterHash(seed_, stream, fire, draw + 1));
      float z = src.z_m + src.half_side_m * (2.0f * UnitFloat(CounterHash(seed_, stream, fire, draw + 2)) - 1.0f);
      // A burner that overhangs a wall or an obstacle emits from its centre instead.
      if (cells_.TypeAt(x, y, z) != CellType::kFree) {
        x = src.x_m;
        y = base_y + 0.25f * h;
        z = src.z_m;
      }
      out->push_back(x, y, z, 1.0f, static_cast<uint32_t>(emitted_));
      ++emitted_;
    }
  }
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
  if (!std::isfinite(particles_per_s) || particles_per_s < 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("emission_particles_per_s: must be finite and >= 0, got ", particles_per_s));
  }
  absl::StatusOr<Source*> src = Find(fire);
  if (!src.ok()) return src.status();
  (*src)->rate_per_s = particles_per_s;
  return absl::OkStatus();
}

bool Emitter::any_burning() const {
  return std::any_of(sources_.begin(), sources_.end(),
                     [](const Source& s) { return s.burning && s.rate_per_s > 0.0; });
}

}  // namespace smoke::sim
