#include "server/sim/simulation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "absl/strings/str_cat.h"
#include "server/physics/plume.h"
#include "server/physics/vent_flow.h"
#include "server/sim/vertical_profile.h"

namespace smoke::sim {
namespace {

// The cells per step that the step-length budget (ModelParams::CheckStepLength: sub-steps are
// capped at kMaxStepCells, so a longer move could cross a one-cell wall) leaves after the
// model's own moves: the ceiling jet takes up to one of them (SetCeilingJets), a door's outflow
// the rest (Create).
double SpareStepCells(const ModelParams& params, double cell_size_m) {
  return std::max(0.0, ModelParams::kMaxStepCells - params.MaxStepCells(cell_size_m));
}

}  // namespace

absl::StatusOr<std::unique_ptr<Simulation>> Simulation::Create(
    const smoke::v1::Scenario& scenario, const SolverOptions& options) {
  absl::StatusOr<ModelParams> params = ModelParams::FromSettings(scenario.settings());
  if (!params.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("settings.", params.status().message()));
  }
  absl::StatusOr<CellMap> cells = CellMap::Build(scenario.room());
  if (!cells.ok()) return cells.status();
  if (absl::Status st = params->CheckStepLength(scenario.room().cell_size_m()); !st.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("settings.", st.message()));
  }
  std::unique_ptr<Simulation> sim(new Simulation());
  for (int f = 0; f < scenario.fires_size(); ++f) {
    const smoke::v1::Fire& fire = scenario.fires(f);
    absl::StatusOr<std::optional<physics::FireSpec>> spec = physics::FireSpecFromProto(fire);
    if (!spec.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat("fires[", f, "].", spec.status().message()));
    }
    FireState state;
    state.name = fire.name();
    state.base_y_m = fire.position_m().y();
    state.x_m = fire.position_m().x();
    state.z_m = fire.position_m().z();
    state.spec = *std::move(spec);
    if (state.spec.has_value()) state.spec_recipe.base = fire.hrr();
    if (state.spec.has_value() && fire.ignited()) {
      state.curve = state.spec->curve;
      state.curve_recipe = state.spec_recipe;
    }
    sim->fires_.push_back(std::move(state));
  }
  sim->params_ = *params;
  sim->cells_ = std::make_unique<CellMap>(*std::move(cells));
  sim->FitDensityToBudget();
  for (FireState& fire : sim->fires_) {
    fire.space = std::max(0, sim->cells_->SpaceAt(static_cast<float>(fire.x_m),
                                                  static_cast<float>(fire.base_y_m),
                                                  static_cast<float>(fire.z_m)));
    fire.plume_reaches_ceiling = sim->PlumeReachesCeiling(fire);
  }
  // A door's outflow gets the step budget the model and the ceiling jet's cell leave.
  const double h = sim->cells_->cell_size_m();
  sim->cells_->SetOutflowSpeedCap(std::max(0.0, SpareStepCells(sim->params_, h) - 1.0) * h /
                                  sim->params_.dt_s);
  // A physical fire's plume spreads under the ceiling as a jet (SetCeilingJets); the field is
  // laid out before the solver, which sizes its buffers for it.
  for (const FireState& fire : sim->fires_) {
    if (fire.spec.has_value() && sim->params_.fire_flows) sim->cells_->EnableCeilingJets();
  }
  // Smoke packed beyond rho0 drains as a potential flow (compression_flow.h), laid out before
  // the solver as well.
  if (sim->params_.compression_relaxation_s > 0.0) {
    sim->cells_->EnableCompressionFlow();
    sim->compression_ = std::make_unique<CompressionFlow>(*sim->cells_);
  }
  sim->emitter_ = std::make_unique<Emitter>(*sim->cells_, sim->params_.seed, scenario.fires());
  const SolverFactory& factory = options.factory ? options.factory : SolverFactory(CreateSolver);
  absl::StatusOr<std::unique_ptr<Solver>> solver =
      factory(sim->params_.backend, *sim->cells_, sim->params_, options);
  if (!solver.ok()) return solver.status();
  sim->solver_ = *std::move(solver);
  sim->events_.assign(scenario.events().begin(), scenario.events().end());
  sim->interface_every_steps_ = std::max<uint64_t>(
      1, static_cast<uint64_t>(std::llround(kInterfaceEvery_s / sim->params_.dt_s)));
  sim->interfaces_m_.clear();
  sim->surfaces_ = SpaceSurfaces(*sim->cells_);
  for (size_t s = 0; s < sim->cells_->spaces().size(); ++s) {
    sim->interfaces_m_.push_back(sim->CeilingM(static_cast<int>(s)));
  }
  sim->neutral_planes_m_.assign(sim->cells_->openings().size(),
                                -std::numeric_limits<double>::infinity());
  sim->prune_every_steps_ = std::max<uint64_t>(
      1, static_cast<uint64_t>(std::llround(kLedgerPruneEvery_s / sim->params_.dt_s)));
  return sim;
}

absl::StatusOr<Simulation::FireState*> Simulation::FindPhysical(absl::string_view fire,
                                                                absl::string_view control) {
  for (FireState& state : fires_) {
    if (state.name != fire) continue;
    if (!state.spec.has_value()) {
      return absl::FailedPreconditionError(absl::StrCat(
          control, ": fire \"", fire, "\" is a bare model source without an hrr curve"));
    }
    return &state;
  }
  return absl::NotFoundError(absl::StrCat("no fire named \"", fire, "\""));
}

absl::Status Simulation::IgniteFire(absl::string_view fire) {
  absl::StatusOr<FireState*> state = FindPhysical(fire, "ignite");
  if (absl::IsFailedPrecondition(state.status())) return emitter_->Ignite(fire);
  if (!state.ok()) return state.status();
  FireState& f = **state;
  if (!f.curve.has_value()) {
    f.curve = f.spec->curve;
    f.curve_recipe = f.spec_recipe;
    f.origin_s = time_s();
    return absl::OkStatus();
  }
  if (!f.curve->extinguished()) return absl::OkStatus();
  absl::StatusOr<physics::HrrCurve> relit = f.curve->Reignite(time_s() - f.origin_s);
  if (!relit.ok()) return relit.status();
  f.curve = *std::move(relit);
  f.curve_recipe->events.push_back({false, time_s() - f.origin_s, 0.0});
  return absl::OkStatus();
}

absl::Status Simulation::ExtinguishFire(absl::string_view fire, std::optional<double> decay_s) {
  if (decay_s.has_value() && !(std::isfinite(*decay_s) && *decay_s >= 0.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("decay_s: must be finite and >= 0, got ", *decay_s));
  }
  absl::StatusOr<FireState*> state = FindPhysical(fire, "extinguish");
  if (absl::IsFailedPrecondition(state.status())) return emitter_->Extinguish(fire);
  if (!state.ok()) return state.status();
  FireState& f = **state;
  if (!f.curve.has_value() || f.curve->extinguished()) return absl::OkStatus();
  const double out_decay_s = decay_s.value_or(f.spec->extinguish_decay_s);
  absl::StatusOr<physics::HrrCurve> out = f.curve->Extinguish(time_s() - f.origin_s, out_decay_s);
  if (!out.ok()) return out.status();
  f.curve = *std::move(out);
  f.curve_recipe->events.push_back({true, time_s() - f.origin_s, out_decay_s});
  return absl::OkStatus();
}

absl::Status Simulation::SetFireHrr(absl::string_view fire, double hrr_kw) {
  absl::StatusOr<FireState*> state = FindPhysical(fire, "hrr_kw");
  if (!state.ok()) return state.status();
  if (absl::Status st = physics::CheckHrrKw("hrr_kw", hrr_kw); !st.ok()) return st;
  absl::StatusOr<physics::HrrCurve> steady = physics::HrrCurve::Steady(hrr_kw);
  if (!steady.ok()) return steady.status();
  FireState& f = **state;
  // The new HRR is the fire's curve from now on: at once while it burns, from its next
  // ignition while it is out.
  f.spec->curve = *steady;
  f.spec_recipe = SteadyRecipe(hrr_kw);
  if (f.curve.has_value()) {
    f.curve_recipe = f.spec_recipe;
    if (f.curve->extinguished()) {
      absl::StatusOr<physics::HrrCurve> out = steady->Extinguish(0.0, 0.0);
      if (!out.ok()) return out.status();
      f.curve = *std::move(out);
      f.curve_recipe->events.push_back({true, 0.0, 0.0});
    } else {
      f.curve = *std::move(steady);
    }
    f.origin_s = time_s();
  }
  return absl::OkStatus();
}

absl::Status Simulation::SetFireRate(absl::string_view fire, double particles_per_s) {
  for (const FireState& state : fires_) {
    if (state.name == fire && state.spec.has_value()) {
      return absl::FailedPreconditionError(
          absl::StrCat("emission_particles_per_s: fire \"", fire,
                       "\" has an hrr curve; its emission follows from the plume"));
    }
  }
  return emitter_->SetRate(fire, particles_per_s);
}

absl::Status Simulation::ApplyEvent(const smoke::v1::Event& event) {
  switch (event.action_case()) {
    case smoke::v1::Event::kIgniteFire:
      return IgniteFire(event.ignite_fire().fire());
    case smoke::v1::Event::kChangeFire: {
      const smoke::v1::ChangeFire& change = event.change_fire();
      if (change.has_hrr_kw()) return SetFireHrr(change.fire(), change.hrr_kw());
      return SetFireRate(change.fire(), change.emission_particles_per_s());
    }
    case smoke::v1::Event::kExtinguishFire: {
      const smoke::v1::ExtinguishFire& out = event.extinguish_fire();
      return ExtinguishFire(out.fire(),
                            out.has_decay_s() ? std::optional<double>(out.decay_s()) : std::nullopt);
    }
    case smoke::v1::Event::kSetOpening:
      return SetOpening(event.set_opening().opening(), event.set_opening().open());
    case smoke::v1::Event::ACTION_NOT_SET:
      break;
  }
  return absl::InvalidArgumentError("event without an action");
}

double Simulation::DriveFires() {
  const double t_mid = time_s() + 0.5 * params_.dt_s;
  const double h = cells_->cell_size_m();
  const double particles_per_m3 = params_.target_particles_per_cell / (h * h * h);
  for (FireState& fire : fires_) {
    if (!fire.spec.has_value()) continue;
    fire.hrr_kw = fire.curve.has_value() ? fire.curve->HrrKw(t_mid - fire.origin_s) : 0.0;
    fire.production = physics::PlumeSmokeProduction(
        fire.hrr_kw, fire.spec->fuel, interfaces_m_[static_cast<size_t>(fire.space)] - fire.base_y_m);
  }
  const std::vector<double> convective_kw = ConvectiveKwBySpace();
  // A layer that reaches an open door or window to the outside passes what the vent flow draws
  // out of it; what the plumes do not deliver is air mixed in across the interface, so the smoke
  // the fires of that space produce is at least that throughput, shared by their convective
  // heat (physics::LayerVentThroughput).
  std::vector<physics::VentThroughput> vents(interfaces_m_.size());
  for (size_t s = 0; s < vents.size(); ++s) {
    if (params_.fire_flows && convective_kw[s] > 0.0) {
      vents[s] = VentThroughput(static_cast<int>(s), convective_kw[s]);
    }
  }
  double soot_kg = 0.0;
  for (size_t f = 0; f < fires_.size(); ++f) {
    FireState& fire = fires_[f];
    if (!fire.spec.has_value()) continue;
    physics::SmokeProduction& p = fire.production;
    const auto space = static_cast<size_t>(fire.space);
    const physics::VentThroughput& vent = vents[space];
    const double share = p.convective_kw > 0.0 ? p.convective_kw / convective_kw[space] : 0.0;
    if (share * vent.volume_flow_m3_per_s > p.volume_flow_m3_per_s) {
      p.mass_flow_kg_per_s = share * vent.mass_flow_kg_per_s;
      p.volume_flow_m3_per_s = share * vent.volume_flow_m3_per_s;
      p.temperature_rise_k = vent.temperature_rise_k;
    }
    fire.rate_per_s = fire.production.volume_flow_m3_per_s * particles_per_m3;
    emitter_->SetSource(f, fire.rate_per_s, fire.hrr_kw > 0.0, PlumeBirths(fire));
    soot_kg += fire.production.soot_kg_per_s * params_.dt_s;
  }
  SetCeilingJets();
  return soot_kg;
}

std::vector<double> Simulation::ConvectiveKwBySpace() const {
  std::vector<double> convective_kw(interfaces_m_.size(), 0.0);
  for (const FireState& fire : fires_) {
    convective_kw[static_cast<size_t>(fire.space)] += fire.production.convective_kw;
  }
  return convective_kw;
}

physics::VentThroughput Simulation::VentThroughput(int space, double convective_kw) const {
  std::vector<physics::VentOpening> vents;
  for (const CellMap::OpeningGeometry& g : cells_->openings()) {
    const bool of_space = g.space_a == space || (g.internal && g.space_b == space);
    if ((g.side_wall || g.internal) && g.open && of_space) {
      vents.push_back({g.sill_m, g.head_m, g.width_m});
    }
  }
  // The layer loses heat to the ceiling and the walls above its interface.
  const double interface_m = interfaces_m_[static_cast<size_t>(space)];
  const double wall_m2 = surfaces_[static_cast<size_t>(space)].AreaAboveM2(interface_m);
  return physics::LayerVentThroughput(vents, convective_kw, interface_m,
                                      physics::WallLossKwPerK(wall_m2),
                                      physics::kMaxSmokeTemperatureRiseK);
}

double Simulation::BurnerCellM(const FireState& fire) const {
  const int j = cells_->AxisCell(static_cast<float>(fire.base_y_m), cells_->ny());
  return static_cast<double>(cells_->cell_size_m()) * j;
}

double Simulation::CeilingM(int space) const {
  return cells_->cell_size_m() * cells_->spaces()[static_cast<size_t>(space)].j_max;
}

void Simulation::SetCeilingJets() {
  if (!cells_->has_ceiling_jet()) return;
  const double h = cells_->cell_size_m();
  jet_sources_.clear();
  for (const FireState& fire : fires_) {
    if (!fire.spec.has_value() || !(fire.hrr_kw > 0.0) || !fire.plume_reaches_ceiling) continue;
    // The field follows the HRR in steps of 1/16 octave (4.4 %; the jet's speed, which goes as
    // Q^(1/3), in steps of 1.5 %), so that a growing fire rebuilds it every few percent rather
    // than every step; a function of the HRR alone, so that a restored room sets the same field.
    const double q_kw = std::exp2(std::round(std::log2(fire.hrr_kw) * 16.0) / 16.0);
    jet_sources_.push_back({fire.x_m, fire.z_m, q_kw, CeilingM(fire.space) - fire.base_y_m,
                            fire.space});
  }
  // At most a cell per step (the model cannot carry smoke further in one step), and no more
  // than the step budget leaves.
  const double jet_cells = std::min(SpareStepCells(params_, h), 1.0);
  cells_->SetCeilingJets(jet_sources_, jet_cells * h / params_.dt_s);
}

bool Simulation::PlumeReachesCeiling(const FireState& fire) const {
  const double h = cells_->cell_size_m();
  const double ceiling_m = CeilingM(fire.space);
  for (double y = BurnerCellM(fire) + 0.5 * h; y < ceiling_m; y += h) {
    if (cells_->TypeAt(static_cast<float>(fire.x_m), static_cast<float>(y),
                       static_cast<float>(fire.z_m)) != CellType::kFree) {
      return false;
    }
  }
  return true;
}

BirthSpread Simulation::PlumeBirths(const FireState& fire) const {
  const double h = cells_->cell_size_m();
  const double ceiling_m = CeilingM(fire.space);
  const double burner_cell_m = BurnerCellM(fire);
  const double bottom_m = std::max(burner_cell_m, ceiling_m - h);
  // Under an obstacle (a table over a fire) the smoke is born on the burner and finds its own
  // way round; so it is in the paper's model.
  if (!fire.plume_reaches_ceiling || !params_.fire_flows) return {};
  BirthSpread spread;
  // Births in the top cell layer (its lower half): the plume rises through the layer it feeds
  // (it is hotter than the layer) and spreads under the ceiling, and the gas it delivers there
  // displaces the layer downwards, which the compression flow carries out at once. (Before the
  // compression flow the births were spread from the interface up, since born at the top they
  // packed the ceiling rows; spread so, the hottest gas sat at the bottom of the layer.) Born on
  // the burner, smoke pooled round the fire.
  spread.column_base_m = bottom_m - burner_cell_m;  // column_m stays 0: the top cell layer only
  // The column below it holds the smoke in transit, which the plume carries up at
  // its centreline velocity u0 (several m/s) while the model's particles rise at about the
  // speed scale: a particle born there stays u0 / u times longer than the gas it stands for,
  // so the column gets that much smaller a share of the births (0.16 for 100 kW under a 3 m
  // ceiling) and holds as much smoke as the real plume. Without it no smoke rose from the fire.
  const double mid_m = std::max(0.5 * h, 0.5 * spread.column_base_m);
  const double u0 = physics::PlumeCentrelineVelocityMPerS(fire.production.convective_kw, mid_m);
  if (u0 > 0.0) spread.plume_fraction = std::min(1.0, params_.speed_scale_m_per_s / u0);
  return spread;
}

void Simulation::FitDensityToBudget() {
  scenario_rho0_ = params_.target_particles_per_cell;
  const int64_t free_cells = cells_->FreeCells();
  if (free_cells == 0) return;
  const double fit = static_cast<double>(params_.particle_budget) / static_cast<double>(free_cells);
  if (fit >= params_.target_particles_per_cell) return;
  params_.target_particles_per_cell = std::max(1.0, fit);
  budget_short_ = fit < 1.0;
}

void Simulation::UpdateCompressionFlow(bool any_particles) {
  if (compression_ == nullptr) return;
  if (!any_particles) {
    if (compression_->empty()) return;
    compression_->Clear();
  } else {
    // The flow holds until the next re-read, so it may remove no more than all of the excess
    // in that time: a shorter relaxation would overshoot.
    const double interval_s = static_cast<double>(interface_every_steps_) * params_.dt_s;
    compression_iterations_ =
        compression_->Solve(counts_, params_.target_particles_per_cell,
                            std::max(params_.compression_relaxation_s, interval_s));
  }
  ApplyCompressionFlow();
}

void Simulation::ApplyCompressionFlow() {
  compression_->Velocity(&compression_velocity_);
  cells_->SetCompressionFlow(compression_velocity_);
}

absl::Status Simulation::RefreshInterface() {
  const int64_t alive = solver_->alive();
  if (alive == 0) {
    for (size_t s = 0; s < interfaces_m_.size(); ++s) interfaces_m_[s] = CeilingM(static_cast<int>(s));
    UpdateCompressionFlow(false);
    return absl::OkStatus();
  }
  if (absl::Status st = solver_->ReadDensity(&counts_); !st.ok()) return st;
  UpdateCompressionFlow(true);
  // The spaces a fire burns in (the others' interfaces feed no plume).
  std::vector<bool> with_fire(interfaces_m_.size(), false);
  for (const FireState& fire : fires_) with_fire[static_cast<size_t>(fire.space)] = true;
  for (size_t s = 0; s < interfaces_m_.size(); ++s) {
    if (with_fire[s]) interfaces_m_[s] = SpaceInterfaceM(static_cast<int>(s));
  }
  SetNeutralPlanes();
  return absl::OkStatus();
}

double Simulation::SpaceInterfaceM(int space) const {
  // The smoke's own extent: a cell with rho0 particles is full of smoke, so the region the
  // plume has filled ends where the cells fall below half full.
  const std::vector<double> profile = VerticalProfile(*cells_, counts_, space);
  const double threshold = kLayerThresholdOfTarget * params_.target_particles_per_cell;
  // Only a layer that hangs from the ceiling (its top row, or the row under a thin ceiling row,
  // at the threshold) is an interface. LayerHeight alone would take smoke pooled round a burner
  // before any layer forms for one at the floor: the plume would stop entraining and the
  // emission would swing ~10x from one re-read to the next.
  const size_t n = profile.size();
  const bool hanging =
      n > 0 && (profile[n - 1] >= threshold || (n > 1 && profile[n - 2] >= threshold));
  const double floor_m = cells_->cell_size_m() * cells_->spaces()[static_cast<size_t>(space)].j_min;
  return hanging ? floor_m + LayerHeight(profile, cells_->cell_size_m(), threshold)
                 : CeilingM(space);
}

absl::Status Simulation::SetOpening(absl::string_view opening, bool open) {
  if (absl::Status st = cells_->SetOpening(opening, open); !st.ok()) return st;
  if (open) return absl::OkStatus();
  const std::vector<CellMap::OpeningGeometry>& openings = cells_->openings();
  for (size_t o = 0; o < openings.size(); ++o) {
    if (openings[o].name == opening && openings[o].internal) return EvacuateOpening(o);
  }
  return absl::OkStatus();
}

absl::Status Simulation::EvacuateOpening(size_t index) {
  if (solver_->alive() == 0) return absl::OkStatus();
  const CellMap::OpeningGeometry& g = cells_->openings()[index];
  const auto inside = [&g](const CellCoord& c) {
    return c.i >= g.first_cell.i && c.i <= g.last_cell.i && c.j >= g.first_cell.j &&
           c.j <= g.last_cell.j && c.k >= g.first_cell.k && c.k <= g.last_cell.k;
  };
  if (absl::Status st = solver_->ReadParticles(&alive_); !st.ok()) return st;
  const float h = cells_->cell_size_m();
  bool moved = false;
  for (size_t p = 0; p < alive_.size(); ++p) {
    float* pos[3] = {&alive_.x[p], &alive_.y[p], &alive_.z[p]};
    const CellCoord c = cells_->CellOf(*pos[0], *pos[1], *pos[2]);
    if (!inside(c) || cells_->Type(cells_->Index(c)) == CellType::kFree) continue;
    // The nearest free cell of a space along one axis (x, z, then y; the lower side first):
    // the particle goes a quarter cell inside it, keeping its other two coordinates.
    bool placed = false;
    const int reach = std::max({cells_->nx(), cells_->ny(), cells_->nz()});
    for (int d = 1; d <= reach && !placed; ++d) {
      for (int axis : {0, 2, 1}) {
        for (int side : {-1, 1}) {
          int at[3] = {c.i, c.j, c.k};
          at[axis] += side * d;
          const int n = axis == 0 ? cells_->nx() : axis == 1 ? cells_->ny() : cells_->nz();
          if (at[axis] < 0 || at[axis] >= n) continue;
          const int64_t index_nb = cells_->Index(at[0], at[1], at[2]);
          if (cells_->Type(index_nb) != CellType::kFree || cells_->SpaceOf(index_nb) < 0) continue;
          *pos[axis] = (static_cast<float>(at[axis]) + (side < 0 ? 0.75f : 0.25f)) * h;
          placed = true;
          break;
        }
        if (placed) break;
      }
    }
    moved = moved || placed;
  }
  if (!moved) return absl::OkStatus();
  return solver_->RestoreParticles(alive_, solver_->counters());
}

absl::Status Simulation::PruneBirths() {
  if (absl::Status st = solver_->ReadParticles(&alive_); !st.ok()) return st;
  int64_t oldest = next_serial();
  for (const uint32_t id : alive_.id) {
    oldest = std::min(oldest, BirthLedger::Serial(id, next_serial()));
  }
  ledger_.Prune(oldest);
  return absl::OkStatus();
}

void Simulation::SetNeutralPlanes() {
  if (!params_.fire_flows) return;  // the paper's openings are open whole, with no vent flow
  // The smoke's temperature: what the hottest burning plume delivers (ambient without a fire).
  double rise_k = 0.0;
  for (const FireState& fire : fires_) {
    if (fire.hrr_kw > 0.0) rise_k = std::max(rise_k, fire.production.temperature_rise_k);
  }
  const double ratio = 1.0 + rise_k / physics::kAmbientTemperatureK;
  vent_upper_over_ambient_ = ratio;
  const double h = cells_->cell_size_m();
  const std::vector<CellMap::OpeningGeometry>& openings = cells_->openings();
  for (size_t o = 0; o < openings.size(); ++o) {
    const CellMap::OpeningGeometry& g = openings[o];
    if (!g.side_wall) continue;
    // A well-mixed hot room venting through one opening (Emmons, SFPE Handbook "Vent flows"):
    // equal mass in and out puts the neutral plane at (head - N) / (N - sill) = (Tu/Ta)^(1/3).
    const double plane = physics::NeutralPlaneM({g.sill_m, g.head_m, g.width_m}, ratio);
    // Keep the top cell row open, so that even a one-row vent passes the outflow.
    neutral_planes_m_[o] = std::min(plane, g.head_m - h);
    cells_->SetNeutralPlane(o, neutral_planes_m_[o]);
  }
  SetVentFlow();
}

void Simulation::SetVentFlow() {
  std::vector<bool> sources(cells_->spaces().size(), false);
  for (const FireState& fire : fires_) {
    if (fire.production.convective_kw > 0.0) sources[static_cast<size_t>(fire.space)] = true;
  }
  cells_->SetVentSourceSpaces(sources);
  cells_->SetVentFlux(VentFluxM3PerS());
}

double Simulation::VentFluxM3PerS() const {
  if (!params_.fire_flows) return 0.0;
  const std::vector<double> convective_kw = ConvectiveKwBySpace();
  double flux = 0.0;
  for (size_t s = 0; s < convective_kw.size(); ++s) {
    if (convective_kw[s] > 0.0) {
      flux += VentThroughput(static_cast<int>(s), convective_kw[s]).volume_flow_m3_per_s;
    }
  }
  if (!(flux > 0.0)) return 0.0;
  // In steps of 1/16 octave (4.4 %), so that the field is rescaled every few percent of a
  // changing fire rather than at every re-read; a function of the saved state alone, so that a
  // restored room sets the same field.
  return std::exp2(std::round(std::log2(flux) * 16.0) / 16.0);
}

absl::Status Simulation::Step() {
  // Half a step of slack, so that an event at t lands on the step that starts nearest t.
  const double due = time_s() + 0.5 * params_.dt_s;
  while (next_event_ < events_.size() && events_[next_event_].time_s() < due) {
    const smoke::v1::Event& event = events_[next_event_];
    if (absl::Status st = ApplyEvent(event); !st.ok()) {
      return absl::Status(st.code(),
                          absl::StrCat("events[", next_event_, "] at ", event.time_s(), " s: ",
                                       st.message()));
    }
    ++next_event_;
  }
  if (step_ % interface_every_steps_ == 0) {
    if (absl::Status st = RefreshInterface(); !st.ok()) return st;
  }
  if (step_ % prune_every_steps_ == 0 && ledger_.entries() > kLedgerPruneEntries) {
    if (absl::Status st = PruneBirths(); !st.ok()) return st;
  }
  const double soot_kg = DriveFires();
  if (solver_->alive() > 0 || emitter_->any_burning()) {
    const int64_t alive_before = solver_->alive();
    const int64_t exited_before = solver_->exited();
    emitter_->Plan(step_, params_.dt_s, params_.particle_budget - alive_before, &births_);
    const int64_t born = births_.total();
    if (absl::Status st = solver_->Step(births_); !st.ok()) return st;
    for (const EmissionPlan::Burst& burst : births_.bursts) {
      const FireState& fire = fires_[burst.fire];
      // first_id is the serial's low 32 bits; the bursts of a step are numbered after the
      // serials emitted before it.
      const int64_t first_serial =
          emitter_->emitted() - born +
          static_cast<int64_t>(burst.first_id - static_cast<uint32_t>(emitter_->emitted() - born));
      // Quarter-kelvin steps: far finer than the estimate is good for, and a slowly changing
      // fire's bursts then merge into one ledger entry instead of one per step.
      ledger_.Add(first_serial, burst.count,
                  static_cast<float>(std::round(4.0 * fire.production.temperature_rise_k) / 4.0));
    }
    soot_.produced_kg += soot_kg;
    soot_.in_room_kg += soot_kg;
    const int64_t left = solver_->exited() - exited_before;
    const int64_t present = alive_before + born;
    if (left > 0 && present > 0) {
      const double out_kg = soot_.in_room_kg * static_cast<double>(left) /
                            static_cast<double>(present);
      soot_.in_room_kg -= out_kg;
      soot_.exited_kg += out_kg;
    }
  } else {
    soot_.produced_kg += soot_kg;
    soot_.in_room_kg += soot_kg;
  }
  ++step_;
  return absl::OkStatus();
}

absl::Status Simulation::RunUntil(double t_s) {
  while (time_s() < t_s - 1e-9) {
    if (absl::Status st = Step(); !st.ok()) return st;
  }
  return absl::OkStatus();
}

SimCounters Simulation::counters() const {
  return {emitter_->emitted(), solver_->alive(), solver_->exited(), emitter_->refused()};
}

double Simulation::soot_per_particle_kg() const {
  const int64_t alive = solver_->alive();
  return alive > 0 ? soot_.in_room_kg / static_cast<double>(alive) : 0.0;
}

std::vector<FireReading> Simulation::fires() const {
  std::vector<FireReading> out;
  out.reserve(fires_.size());
  for (size_t f = 0; f < fires_.size(); ++f) {
    const FireState& fire = fires_[f];
    FireReading r;
    r.name = fire.name;
    r.physical = fire.spec.has_value();
    if (r.physical) {
      r.hrr_kw = fire.hrr_kw;
      r.burning = fire.hrr_kw > 0.0;
      r.emission_particles_per_s = fire.rate_per_s;
      r.production = fire.production;
    } else {
      r.burning = emitter_->burning(f);
      r.emission_particles_per_s = r.burning ? emitter_->rate(f) : 0.0;
    }
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace smoke::sim
