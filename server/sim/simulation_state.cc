// Simulation::SaveState and Simulation::Restore (declared in simulation.h; the state type is
// simulation_state.h).
#include "server/sim/simulation_state.h"

#include <cmath>
#include <limits>
#include <utility>

#include "absl/strings/str_cat.h"

namespace smoke::sim {
namespace {

absl::Status CheckFinite(absl::string_view field, double value, bool non_negative) {
  if (!std::isfinite(value) || (non_negative && value < 0.0)) {
    return absl::InvalidArgumentError(absl::StrCat(
        field, ": must be finite", non_negative ? " and >= 0" : "", ", got ", value));
  }
  return absl::OkStatus();
}

absl::Status CheckProduction(absl::string_view field, const physics::SmokeProduction& p) {
  const std::pair<const char*, double> values[] = {
      {"hrr_kw", p.hrr_kw},
      {"convective_kw", p.convective_kw},
      {"mass_flow_kg_per_s", p.mass_flow_kg_per_s},
      {"temperature_rise_k", p.temperature_rise_k},
      {"volume_flow_m3_per_s", p.volume_flow_m3_per_s},
      {"soot_kg_per_s", p.soot_kg_per_s},
  };
  for (const auto& [name, value] : values) {
    if (absl::Status st = CheckFinite(absl::StrCat(field, ".", name), value, true); !st.ok()) {
      return st;
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<SimulationState> Simulation::SaveState() const {
  SimulationState state;
  state.step = step_;
  state.next_event = next_event_;
  state.interfaces_m = interfaces_m_;
  state.soot = soot_;
  state.births = ledger_.entry_list();
  state.emitter = emitter_->state();
  state.fires.reserve(fires_.size());
  for (const FireState& fire : fires_) {
    FireSnapshot snap;
    snap.name = fire.name;
    snap.spec_curve = fire.spec_recipe;
    snap.curve = fire.curve_recipe;
    snap.origin_s = fire.origin_s;
    snap.hrr_kw = fire.hrr_kw;
    snap.rate_per_s = fire.rate_per_s;
    snap.production = fire.production;
    state.fires.push_back(std::move(snap));
  }
  const std::vector<CellMap::OpeningGeometry>& openings = cells_->openings();
  state.openings.reserve(openings.size());
  for (size_t o = 0; o < openings.size(); ++o) {
    state.openings.push_back({openings[o].name, openings[o].open, neutral_planes_m_[o]});
  }
  state.vent_upper_over_ambient = vent_upper_over_ambient_;
  if (compression_ != nullptr && !compression_->empty()) {
    state.compression_potential = compression_->potential();
  }
  if (absl::Status st = solver_->ReadParticles(&state.particles); !st.ok()) return st;
  state.solver = solver_->counters();
  return state;
}

absl::StatusOr<std::unique_ptr<Simulation>> Simulation::Restore(
    const smoke::v1::Scenario& scenario, const SimulationState& state,
    const SolverOptions& options) {
  absl::StatusOr<std::unique_ptr<Simulation>> created = Create(scenario, options);
  if (!created.ok()) return created.status();
  std::unique_ptr<Simulation> sim = *std::move(created);

  // Time and playback. 2^40 steps is 1,700 years at dt = 0.05 s: anything beyond is corrupt.
  if (state.step > (uint64_t{1} << 40)) {
    return absl::InvalidArgumentError(absl::StrCat("step: ", state.step, " is out of range"));
  }
  if (state.next_event > sim->events_.size()) {
    return absl::InvalidArgumentError(absl::StrCat("next_event: ", state.next_event,
                                                   " is past the scenario's ",
                                                   sim->events_.size(), " events"));
  }
  if (state.interfaces_m.size() != sim->interfaces_m_.size()) {
    return absl::InvalidArgumentError(absl::StrCat("interfaces_m: ", state.interfaces_m.size(),
                                                   " saved for ", sim->interfaces_m_.size(),
                                                   " spaces in the scenario"));
  }
  for (size_t s = 0; s < state.interfaces_m.size(); ++s) {
    const std::string field = absl::StrCat("interfaces_m[", s, "]");
    if (absl::Status st = CheckFinite(field, state.interfaces_m[s], true); !st.ok()) return st;
    const double ceiling_m = sim->CeilingM(static_cast<int>(s));
    if (state.interfaces_m[s] > ceiling_m + 1e-6) {
      return absl::InvalidArgumentError(absl::StrCat(field, ": ", state.interfaces_m[s],
                                                     " is above the space's ceiling at ",
                                                     ceiling_m, " m"));
    }
  }
  for (const auto& [name, value] : {std::pair{"soot.produced_kg", state.soot.produced_kg},
                                    std::pair{"soot.in_room_kg", state.soot.in_room_kg},
                                    std::pair{"soot.exited_kg", state.soot.exited_kg}}) {
    if (absl::Status st = CheckFinite(name, value, true); !st.ok()) return st;
  }

  // Fires: the same ones, with curves that build.
  if (state.fires.size() != sim->fires_.size()) {
    return absl::InvalidArgumentError(absl::StrCat("fires: ", state.fires.size(),
                                                   " saved for ", sim->fires_.size(),
                                                   " in the scenario"));
  }
  for (size_t f = 0; f < state.fires.size(); ++f) {
    const FireSnapshot& snap = state.fires[f];
    FireState& fire = sim->fires_[f];
    const std::string field = absl::StrCat("fires[", f, "]");
    if (snap.name != fire.name) {
      return absl::InvalidArgumentError(absl::StrCat(field, ".name: saved \"", snap.name,
                                                     "\", the scenario has \"", fire.name, "\""));
    }
    for (const auto& [name, value] : {std::pair{"origin_s", snap.origin_s},
                                      std::pair{"hrr_kw", snap.hrr_kw},
                                      std::pair{"rate_per_s", snap.rate_per_s}}) {
      if (absl::Status st = CheckFinite(absl::StrCat(field, ".", name), value, true); !st.ok()) {
        return st;
      }
    }
    if (absl::Status st = CheckProduction(absl::StrCat(field, ".production"), snap.production);
        !st.ok()) {
      return st;
    }
    if (!fire.spec.has_value()) {
      if (snap.curve.has_value()) {
        return absl::InvalidArgumentError(
            absl::StrCat(field, ".curve: a bare model source has no hrr curve"));
      }
      continue;
    }
    absl::StatusOr<physics::HrrCurve> spec_curve = BuildCurve(snap.spec_curve);
    if (!spec_curve.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ".spec_curve.", spec_curve.status().message()));
    }
    fire.spec->curve = *std::move(spec_curve);
    fire.spec_recipe = snap.spec_curve;
    fire.curve.reset();
    fire.curve_recipe.reset();
    if (snap.curve.has_value()) {
      absl::StatusOr<physics::HrrCurve> curve = BuildCurve(*snap.curve);
      if (!curve.ok()) {
        return absl::InvalidArgumentError(
            absl::StrCat(field, ".curve.", curve.status().message()));
      }
      fire.curve = *std::move(curve);
      fire.curve_recipe = snap.curve;
    }
    fire.origin_s = snap.origin_s;
    fire.hrr_kw = snap.hrr_kw;
    fire.rate_per_s = snap.rate_per_s;
    fire.production = snap.production;
  }
  if (absl::Status st = sim->emitter_->Restore(state.emitter); !st.ok()) return st;
  if (absl::Status st = sim->ledger_.Restore(state.births); !st.ok()) return st;

  // Openings: open or closed, and where their neutral plane was.
  const std::vector<CellMap::OpeningGeometry>& openings = sim->cells_->openings();
  if (state.openings.size() != openings.size()) {
    return absl::InvalidArgumentError(absl::StrCat("openings: ", state.openings.size(),
                                                   " saved for ", openings.size(),
                                                   " in the scenario"));
  }
  for (size_t o = 0; o < openings.size(); ++o) {
    const OpeningSnapshot& snap = state.openings[o];
    if (snap.name != openings[o].name) {
      return absl::InvalidArgumentError(absl::StrCat("openings[", o, "].name: saved \"",
                                                     snap.name, "\", the scenario has \"",
                                                     openings[o].name, "\""));
    }
    const double plane = snap.neutral_plane_m;
    if (std::isnan(plane) || plane == std::numeric_limits<double>::infinity()) {
      return absl::InvalidArgumentError(absl::StrCat(
          "openings[", o, "].neutral_plane_m: must be finite or -infinity, got ", plane));
    }
  }
  if (absl::Status st =
          CheckFinite("vent_upper_over_ambient", state.vent_upper_over_ambient, true);
      !st.ok()) {
    return st;
  }
  sim->vent_upper_over_ambient_ = state.vent_upper_over_ambient;
  for (size_t o = 0; o < openings.size(); ++o) {
    const OpeningSnapshot& snap = state.openings[o];
    if (absl::Status st = sim->cells_->SetOpening(snap.name, snap.open); !st.ok()) return st;
    sim->neutral_planes_m_[o] = snap.neutral_plane_m;
    sim->cells_->SetNeutralPlane(o, snap.neutral_plane_m);
  }

  // The ceiling jets from the fires' last HRR, as the saved room last set them.
  sim->SetCeilingJets();

  // Particles and the solver's counters.
  if (static_cast<int64_t>(state.particles.size()) > sim->params_.particle_budget) {
    return absl::InvalidArgumentError(absl::StrCat("particles: ", state.particles.size(),
                                                   " exceed the particle budget of ",
                                                   sim->params_.particle_budget));
  }
  if (state.solver.exited < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("solver.exited: must be >= 0, got ", state.solver.exited));
  }
  if (absl::Status st = sim->solver_->RestoreParticles(state.particles, state.solver); !st.ok()) {
    return absl::Status(st.code(), absl::StrCat("particles: ", st.message()));
  }
  sim->step_ = state.step;
  sim->next_event_ = state.next_event;
  sim->interfaces_m_ = state.interfaces_m;
  sim->soot_ = state.soot;
  // The vent flow from the fires' last heat and the interface, as the saved room last set it.
  sim->SetVentFlow();
  // The compression flow from its saved potential.
  if (!state.compression_potential.empty()) {
    if (sim->compression_ == nullptr ||
        !sim->compression_->SetPotential(state.compression_potential)) {
      return absl::InvalidArgumentError(absl::StrCat(
          "compression_potential: ", state.compression_potential.size(),
          " values do not fit the room's ", sim->cells_->interior_cells(),
          " cells with the compression flow on, or one is not finite"));
    }
    sim->ApplyCompressionFlow();
  }
  return sim;
}

namespace {

void CurveToProto(const CurveRecipe& recipe, smoke::v1::SavedCurve* out) {
  *out->mutable_base() = recipe.base;
  for (const CurveEvent& event : recipe.events) {
    smoke::v1::SavedCurveEvent* e = out->add_events();
    e->set_extinguish(event.extinguish);
    e->set_t_s(event.t_s);
    e->set_decay_s(event.decay_s);
  }
}

CurveRecipe CurveFromProto(const smoke::v1::SavedCurve& proto) {
  CurveRecipe recipe;
  recipe.base = proto.base();
  recipe.events.reserve(static_cast<size_t>(proto.events_size()));
  for (const smoke::v1::SavedCurveEvent& e : proto.events()) {
    recipe.events.push_back({e.extinguish(), e.t_s(), e.decay_s()});
  }
  return recipe;
}

template <typename T>
void Assign(const std::vector<T>& from, google::protobuf::RepeatedField<T>* to) {
  to->Clear();
  to->Add(from.begin(), from.end());
}

template <typename T>
void Assign(const google::protobuf::RepeatedField<T>& from, std::vector<T>* to) {
  to->assign(from.begin(), from.end());
}

// A curve's events alternate extinguish / re-ignite; a fire is switched at most a few times a
// minute, so this many events means a corrupt file, not a long training session.
constexpr int kMaxCurveEvents = 100'000;

}  // namespace

void StateToProto(const SimulationState& state, smoke::v1::SavedSimulation* out) {
  out->Clear();
  out->set_step(state.step);
  out->set_next_event(state.next_event);
  if (!state.interfaces_m.empty()) out->set_interface_m(state.interfaces_m.front());
  if (state.interfaces_m.size() > 1) {
    out->mutable_space_interface_m()->Add(state.interfaces_m.begin(), state.interfaces_m.end());
  }
  out->set_soot_produced_kg(state.soot.produced_kg);
  out->set_soot_in_room_kg(state.soot.in_room_kg);
  out->set_soot_exited_kg(state.soot.exited_kg);
  out->mutable_birth_first_serial()->Reserve(static_cast<int>(state.births.size()));
  for (const BirthLedger::Entry& e : state.births) {
    out->add_birth_first_serial(e.first_serial);
    out->add_birth_count(e.count);
    out->add_birth_rise_k(e.value);
  }
  for (const Emitter::SourceState& src : state.emitter.sources) {
    smoke::v1::SavedSource* s = out->add_sources();
    s->set_rate_per_s(src.rate_per_s);
    s->set_burning(src.burning);
    s->set_carry(src.carry);
  }
  out->set_emitted(state.emitter.emitted);
  out->set_refused(state.emitter.refused);
  for (const FireSnapshot& fire : state.fires) {
    smoke::v1::SavedFire* f = out->add_fires();
    f->set_name(fire.name);
    CurveToProto(fire.spec_curve, f->mutable_spec_curve());
    if (fire.curve.has_value()) CurveToProto(*fire.curve, f->mutable_curve());
    f->set_origin_s(fire.origin_s);
    f->set_hrr_kw(fire.hrr_kw);
    f->set_rate_per_s(fire.rate_per_s);
    f->set_production_hrr_kw(fire.production.hrr_kw);
    f->set_production_convective_kw(fire.production.convective_kw);
    f->set_production_mass_flow_kg_per_s(fire.production.mass_flow_kg_per_s);
    f->set_production_temperature_rise_k(fire.production.temperature_rise_k);
    f->set_production_volume_flow_m3_per_s(fire.production.volume_flow_m3_per_s);
    f->set_production_soot_kg_per_s(fire.production.soot_kg_per_s);
  }
  for (const OpeningSnapshot& opening : state.openings) {
    smoke::v1::SavedOpening* o = out->add_openings();
    o->set_name(opening.name);
    o->set_open(opening.open);
    o->set_neutral_plane_m(opening.neutral_plane_m);
  }
  smoke::v1::SavedParticles* p = out->mutable_particles();
  Assign(state.particles.x, p->mutable_x_m());
  Assign(state.particles.y, p->mutable_y_m());
  Assign(state.particles.z, p->mutable_z_m());
  Assign(state.particles.heat, p->mutable_heat());
  Assign(state.particles.id, p->mutable_id());
  out->set_vent_upper_over_ambient(state.vent_upper_over_ambient);
  out->mutable_compression_potential()->Assign(state.compression_potential.begin(),
                                               state.compression_potential.end());
  out->set_solver_exited(state.solver.exited);
  out->set_solver_moves(state.solver.moves);
}

absl::StatusOr<SimulationState> StateFromProto(const smoke::v1::SavedSimulation& proto,
                                               int64_t max_particles) {
  const smoke::v1::SavedParticles& p = proto.particles();
  const int n = p.x_m_size();
  if (p.y_m_size() != n || p.z_m_size() != n || p.heat_size() != n || p.id_size() != n) {
    return absl::InvalidArgumentError(absl::StrCat(
        "particles: arrays differ in length (x_m ", n, ", y_m ", p.y_m_size(), ", z_m ",
        p.z_m_size(), ", heat ", p.heat_size(), ", id ", p.id_size(), ")"));
  }
  if (n > max_particles) {
    return absl::InvalidArgumentError(absl::StrCat("particles: ", n, " exceed the limit of ",
                                                   max_particles));
  }
  const int births = proto.birth_first_serial_size();
  if (proto.birth_count_size() != births || proto.birth_rise_k_size() != births) {
    return absl::InvalidArgumentError(absl::StrCat(
        "births: arrays differ in length (birth_first_serial ", births, ", birth_count ",
        proto.birth_count_size(), ", birth_rise_k ", proto.birth_rise_k_size(), ")"));
  }
  // Every entry covers at least one particle emitted, so there are never more than that.
  if (proto.emitted() < 0 || births > proto.emitted()) {
    return absl::InvalidArgumentError(absl::StrCat("births: ", births, " entries for ",
                                                   proto.emitted(), " particles emitted"));
  }
  SimulationState state;
  state.step = proto.step();
  state.next_event = static_cast<size_t>(proto.next_event());
  // One space: interface_m alone (as every save before spaces); several: all of them.
  if (proto.space_interface_m_size() > 0) {
    state.interfaces_m.assign(proto.space_interface_m().begin(), proto.space_interface_m().end());
  } else {
    state.interfaces_m = {proto.interface_m()};
  }
  state.soot = {proto.soot_produced_kg(), proto.soot_in_room_kg(), proto.soot_exited_kg()};
  state.births.reserve(static_cast<size_t>(births));
  for (int b = 0; b < births; ++b) {
    state.births.push_back(
        {proto.birth_first_serial(b), proto.birth_count(b), proto.birth_rise_k(b)});
  }
  for (const smoke::v1::SavedSource& src : proto.sources()) {
    state.emitter.sources.push_back({src.rate_per_s(), src.burning(), src.carry()});
  }
  state.emitter.emitted = proto.emitted();
  state.emitter.refused = proto.refused();
  for (int f = 0; f < proto.fires_size(); ++f) {
    const smoke::v1::SavedFire& fire = proto.fires(f);
    if (fire.spec_curve().events_size() > kMaxCurveEvents ||
        fire.curve().events_size() > kMaxCurveEvents) {
      return absl::InvalidArgumentError(absl::StrCat("fires[", f, "].curve: more than ",
                                                     kMaxCurveEvents, " events"));
    }
    FireSnapshot snap;
    snap.name = fire.name();
    snap.spec_curve = CurveFromProto(fire.spec_curve());
    if (fire.has_curve()) snap.curve = CurveFromProto(fire.curve());
    snap.origin_s = fire.origin_s();
    snap.hrr_kw = fire.hrr_kw();
    snap.rate_per_s = fire.rate_per_s();
    snap.production = {fire.production_hrr_kw(),
                       fire.production_convective_kw(),
                       fire.production_mass_flow_kg_per_s(),
                       fire.production_temperature_rise_k(),
                       fire.production_volume_flow_m3_per_s(),
                       fire.production_soot_kg_per_s()};
    state.fires.push_back(std::move(snap));
  }
  for (const smoke::v1::SavedOpening& opening : proto.openings()) {
    state.openings.push_back({opening.name(), opening.open(), opening.neutral_plane_m()});
  }
  Assign(p.x_m(), &state.particles.x);
  Assign(p.y_m(), &state.particles.y);
  Assign(p.z_m(), &state.particles.z);
  Assign(p.heat(), &state.particles.heat);
  Assign(p.id(), &state.particles.id);
  if (proto.solver_exited() < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("solver_exited: must be >= 0, got ", proto.solver_exited()));
  }
  state.solver = {proto.solver_exited(), proto.solver_moves()};
  state.vent_upper_over_ambient = proto.vent_upper_over_ambient();
  state.compression_potential.assign(proto.compression_potential().begin(),
                                     proto.compression_potential().end());
  return state;
}

}  // namespace smoke::sim
