// bench_codec: rate and distortion of the wire codec on frames recorded from the example
// scenarios (scenarios/closed-room.textproto, scenarios/door-room.textproto).
//
//   bench_codec [--warmup_s 30] [--frames 60] [--repeat 3] [--csv FILE] [--png FILE]
//               [--budget_csv FILE] [--budget_only]
//
// Each scenario runs for warmup_s of simulated time, then `frames` frames are recorded at 10 Hz
// (the density grid and every particle). Each setting then encodes the recorded frames in order
// with one FrameEncoder (as the server's frame hub does) into serialized smoke.v1.Frame bytes and
// decodes them `repeat` times with fresh FrameDecoders (as each client does). Printed per
// scenario and setting:
//   bytes/frame   mean serialized Frame size over all frames (keyframes and deltas), and the
//                 means of the keyframes and the deltas alone;
//   kbit/s        bytes/frame at 10 Hz, the bandwidth per client;
//   enc, dec MB/s the decoded size (coded cells x 4 B + sent particles x 20 B: x, y, z, heat, id)
//                 over the encode (Encode + serialize) or decode (parse + decode) time;
//   dec ms        decode time per frame;
//   dens err      max over frames and coded cells of |decoded - true density| / the frame's
//                 largest true density (at the setting's level of detail);
//   pos err       max over frames, sent particles and axes of |decoded - true position|, cm;
//   heat err      max over frames and sent particles of |decoded - true heat| (heat in [0, 1]).
// Targets (docs/codec.md): grid + 10k particles at 10 Hz <= 1000 kbit/s, dens err <= 1/255
// (0.0039), pos err <= 1 cm, decode <= 1 ms per frame.
//
// --csv FILE writes one row per scenario and setting:
//   scenario,setting,family,frames,bytes_per_frame,keyframe_bytes,delta_bytes,kbit_s,
//   encode_mb_s,decode_mb_s,decode_ms,density_error_rel,position_error_cm,heat_error,
//   sent_particles
// (errors empty where the setting sends no grid or no particles).
// The bandwidth budget (codec/stream_level.h): for closed-room, door-room and flat, the full
// setting (grid 1/255 at lod 0, 10k particles on the 0.99 cm lattice, 5-bit heat, K10) is
// encoded as the frame hub does for a subscriber at each budget of 250, 500, 1000, 2000 and
// 4000 kbit/s (a StreamLevelController picking the level from the room, then from the bytes it
// encodes), and once without a budget ("full"). Printed per scenario and budget: the rate
// measured from the encoded bytes (the mean, and the largest 10-frame window), the levels
// used, the density error (mean over full-resolution cells of |decoded - true density|, over
// the largest true density: what the level of detail costs included), particles sent per frame
// and the largest position error. --budget_csv FILE writes them:
//   scenario,budget_kbit_s,kbit_s,max_window_kbit_s,first_level,last_level,last_lod,
//   density_error_mean_rel,particles_sent,position_error_cm
// (budget_kbit_s 0: the full setting as asked). Then the soot and temperature fields (RoomObserver::
// CellFields, 16 bits, whole in every frame): bytes per frame of a frame carrying only them, at
// lod 0 and 1, and their largest errors. --budget_only skips the settings table.
// --png FILE draws the rate-distortion plot: rate (kbit/s, log scale) across, error up; left
// panel density error / max (grid settings), right panel position error in cm (particle
// settings); closed-room in blue, door-room in orange, filled squares for whole frames; dashed
// lines at the targets.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "codec/frame_codec.h"
#include "codec/stream_level.h"
#include "image/png_encoder.h"
#include "image/rgb_image.h"
#include "server/report/csv_writer.h"
#include "server/report/pixel_font.h"
#include "server/scenario/scenario_loader.h"
#include "server/sim/particle_set.h"
#include "server/sim/room_observer.h"
#include "server/sim/simulation.h"
#include "smoke/v1/frame.pb.h"

ABSL_FLAG(double, warmup_s, 30.0, "simulated seconds before the recording starts");
ABSL_FLAG(int, frames, 60, "frames recorded at 10 Hz per scenario");
ABSL_FLAG(int, repeat, 3, "times each setting's frames are decoded (the decode time is the mean)");
ABSL_FLAG(std::string, csv, "", "write one row per scenario and setting to this CSV file");
ABSL_FLAG(std::string, png, "", "write the rate-distortion plot to this PNG file");
ABSL_FLAG(std::string, budget_csv, "", "write the quality-versus-budget rows to this CSV file");
ABSL_FLAG(bool, budget_only, false, "only the bandwidth-budget curve, not the settings table");

namespace {

using smoke::codec::AxisBox;
using smoke::codec::DecodedFrame;
using smoke::codec::FrameDecoder;
using smoke::codec::FrameEncoder;
using smoke::codec::FrameEncoderOptions;

constexpr double kFrameRateHz = 10.0;

struct Flags {
  double warmup_s = 30.0;
  int frames = 60;
  int repeat = 3;
  std::string csv;
  std::string png;
  std::string budget_csv;
  bool budget_only = false;
};

struct RecordedFrame {
  uint64_t tick = 0;
  double time_s = 0.0;
  std::vector<uint32_t> counts;
  smoke::sim::ParticleSet particles;
  smoke::codec::ParticleInput::Kick kick;  // as the server sends it (frame_hub.cc)
  std::vector<float> soot_kg_m3;  // per cell, as RoomObserver::CellFields gives them
  std::vector<float> temperature_c;
};

struct Recording {
  std::string scenario;
  int nx = 0, ny = 0, nz = 0;
  double cell_size_m = 0.0;
  AxisBox bounds;
  std::vector<RecordedFrame> frames;
};

absl::StatusOr<Recording> Record(const std::string& name, const Flags& flags) {
  const std::string path = absl::StrCat(SMOKE_SOURCE_DIR, "/scenarios/", name, ".textproto");
  absl::StatusOr<smoke::v1::Scenario> scenario = smoke::scenario::LoadScenarioFile(path);
  if (!scenario.ok()) return scenario.status();
  absl::StatusOr<std::unique_ptr<smoke::sim::Simulation>> sim_or =
      smoke::sim::Simulation::Create(*scenario);
  if (!sim_or.ok()) return sim_or.status();
  smoke::sim::Simulation& sim = **sim_or;
  absl::Status s = sim.RunUntil(flags.warmup_s);
  if (!s.ok()) return s;
  Recording rec;
  rec.scenario = name;
  rec.nx = sim.cells().nx();
  rec.ny = sim.cells().ny();
  rec.nz = sim.cells().nz();
  rec.cell_size_m = sim.cells().cell_size_m();
  const smoke::v1::Vec3& size = scenario->room().size_m();
  rec.bounds = AxisBox{{0.0, 0.0, 0.0}, {size.x(), size.y(), size.z()}};
  const int steps = std::max(1, static_cast<int>(std::lround(1.0 / (kFrameRateHz * sim.params().dt_s))));
  smoke::sim::RoomObserver observer(scenario->probes(), sim.cells());
  for (int f = 0; f < flags.frames; ++f) {
    for (int i = 0; i < steps; ++i) {
      s = sim.Step();
      if (!s.ok()) return s;
    }
    RecordedFrame frame;
    frame.tick = sim.step_index();
    frame.time_s = sim.time_s();
    s = sim.solver().ReadDensity(&frame.counts);
    if (s.ok()) s = sim.solver().ReadParticles(&frame.particles);
    frame.kick.seed = sim.params().seed;
    frame.kick.amplitude_m = static_cast<double>(sim.params().TurbulentKickFloatM());
    frame.kick.moves = sim.solver().counters().moves;
    if (s.ok()) s = observer.Observe(sim).status();
    if (s.ok()) s = observer.CellFields(&frame.soot_kg_m3, &frame.temperature_c);
    if (!s.ok()) return s;
    rec.frames.push_back(std::move(frame));
  }
  return rec;
}

enum class Family { kGrid, kParticles, kFrame };

struct Setting {
  std::string name;
  Family family;
  FrameEncoderOptions options;
  bool kick = true;  // pass the kick, so deltas code each move less it
};

std::vector<Setting> Settings(const Recording& rec) {
  std::vector<Setting> out;
  auto grid = [&](const std::string& name, int k, double fraction, int lod, bool roi) {
    Setting s{name, Family::kGrid, {}, true};
    s.options.keyframe_interval = k;
    s.options.grid.max_error_fraction = fraction;
    s.options.grid.lod = lod;
    if (roi) {  // the upper half of the room, where the smoke layer is
      AxisBox box = rec.bounds;
      box.min_m[1] = 0.5 * rec.bounds.max_m[1];
      s.options.grid.roi_m = box;
    }
    out.push_back(s);
  };
  // A particle setting: `bits` > 0 quantises with 2^bits - 1 steps per axis, `bits` == 0 ("1cm")
  // with the fewest steps for a 0.99 cm bound (max_position_error_m; the 0.01 cm margin keeps the
  // float rounding of decoded positions inside the 1 cm target); heat with `heat_bits`.
  auto particles = [&](const std::string& name, Family family, int k, int bits, int heat_bits,
                       size_t budget, bool ids) {
    Setting s{name, family, {}, true};
    s.options.keyframe_interval = k;
    if (bits > 0) {
      s.options.particles.position_bits = bits;
    } else {
      s.options.particles.max_position_error_m = 0.0099;
    }
    s.options.particles.heat_bits = heat_bits;
    s.options.particles.budget = budget;
    s.options.particles.include_ids = ids;
    out.push_back(s);
  };
  grid("grid exact K10", 10, 0.0, 0, false);
  grid("grid 1/255 K1", 1, 1.0 / 255.0, 0, false);
  grid("grid 1/255 K10", 10, 1.0 / 255.0, 0, false);
  grid("grid 1/255 K30", 30, 1.0 / 255.0, 0, false);
  grid("grid 1/64 K10", 10, 1.0 / 64.0, 0, false);
  grid("grid 1/255 lod1 K10", 10, 1.0 / 255.0, 1, false);
  grid("grid 1/255 lod2 K10", 10, 1.0 / 255.0, 2, false);
  grid("grid 1/255 roi K10", 10, 1.0 / 255.0, 0, true);
  particles("10k p16 K10", Family::kParticles, 10, 16, 8, 10000, true);
  particles("10k p10 K10", Family::kParticles, 10, 10, 8, 10000, true);
  particles("10k p8 K1", Family::kParticles, 1, 8, 8, 10000, true);
  particles("10k p8 K10", Family::kParticles, 10, 8, 8, 10000, true);
  particles("10k 1cm K10", Family::kParticles, 10, 0, 8, 10000, true);
  particles("10k 1cm h6 K10", Family::kParticles, 10, 0, 6, 10000, true);
  particles("10k 1cm h5 K10", Family::kParticles, 10, 0, 5, 10000, true);
  particles("10k 1cm h4 K10", Family::kParticles, 10, 0, 4, 10000, true);
  particles("10k 1cm h5 K5", Family::kParticles, 5, 0, 5, 10000, true);
  particles("10k 1cm h5 K20", Family::kParticles, 20, 0, 5, 10000, true);
  particles("10k 1cm h5 noid K10", Family::kParticles, 10, 0, 5, 10000, false);
  particles("10k 1cm h5 nokick K10", Family::kParticles, 10, 0, 5, 10000, true);
  out.back().kick = false;
  particles("all 1cm h5 K10", Family::kParticles, 10, 0, 5, 0, true);
  auto frame = [&](const std::string& name, int k, int lod, int bits, int heat_bits,
                   size_t budget, bool ids) {
    particles(name, Family::kFrame, k, bits, heat_bits, budget, ids);
    out.back().options.grid.lod = lod;
  };
  frame("target: grid+10k 1cm h5 K10", 10, 0, 0, 5, 10000, true);
  frame("grid+10k 1cm h5 nokick K10", 10, 0, 0, 5, 10000, true);
  out.back().kick = false;
  frame("grid+10k p8 h8 K10", 10, 0, 8, 8, 10000, true);
  frame("grid+10k 1cm h5 K5", 5, 0, 0, 5, 10000, true);
  frame("grid+10k 1cm h5 K20", 20, 0, 0, 5, 10000, true);
  frame("grid+10k 1cm h5 noid K10", 10, 0, 0, 5, 10000, false);
  frame("lod1+10k 1cm h5 K10", 10, 1, 0, 5, 10000, true);
  frame("lod1+10k 1cm h5 noid K10", 10, 1, 0, 5, 10000, false);
  frame("grid+5k 1cm h5 K10", 10, 0, 0, 5, 5000, true);
  frame("lod1+5k 1cm h5 K10", 10, 1, 0, 5, 5000, true);
  return out;
}

struct Result {
  std::string scenario;
  std::string setting;
  Family family;
  int frames = 0;
  double bytes_per_frame = 0.0;
  double keyframe_bytes = 0.0;
  double delta_bytes = 0.0;
  double kbit_s = 0.0;
  double encode_mb_s = 0.0;
  double decode_mb_s = 0.0;
  double decode_ms = 0.0;
  std::optional<double> density_error_rel;
  std::optional<double> position_error_cm;
  std::optional<double> heat_error;
  double sent_particles = 0.0;
};

double Seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

// The largest |decoded - true| density over the coded cells, over the frame's largest density.
double DensityError(const DecodedFrame& d, const Recording& rec, const RecordedFrame& truth) {
  const smoke::codec::GridGeometry& g = d.grid.geometry;
  const int f = g.factor();
  double max_err = 0.0;
  double max_density = 0.0;
  size_t idx = 0;
  for (int k = 0; k < g.size[2]; ++k) {
    for (int j = 0; j < g.size[1]; ++j) {
      for (int i = 0; i < g.size[0]; ++i, ++idx) {
        double sum = 0.0;
        int cells = 0;
        for (int z = (g.origin[2] + k) * f; z < std::min((g.origin[2] + k + 1) * f, rec.nz); ++z) {
          for (int y = (g.origin[1] + j) * f; y < std::min((g.origin[1] + j + 1) * f, rec.ny); ++y) {
            for (int x = (g.origin[0] + i) * f; x < std::min((g.origin[0] + i + 1) * f, rec.nx); ++x) {
              sum += truth.counts[static_cast<size_t>((z * rec.ny + y) * rec.nx + x)];
              ++cells;
            }
          }
        }
        const double density = sum / cells;
        max_density = std::max(max_density, density);
        max_err = std::max(max_err, std::abs(static_cast<double>(d.grid.Density(i, j, k)) - density));
      }
    }
  }
  return max_density > 0.0 ? max_err / max_density : 0.0;
}

struct ParticleErrors {
  double position_m = 0.0;  // max over particles and axes
  double heat = 0.0;  // max |decoded - true heat|
};

ParticleErrors ParticleErrorsOf(const DecodedFrame& d, const RecordedFrame& truth,
                                std::unordered_map<uint32_t, size_t>* index) {
  index->clear();
  const smoke::sim::ParticleSet& p = truth.particles;
  for (size_t i = 0; i < p.size(); ++i) (*index)[p.id[i]] = i;
  ParticleErrors e;
  for (size_t i = 0; i < d.particles.size(); ++i) {
    auto it = index->find(d.particles.id[i]);
    if (it == index->end()) {
      const double inf = std::numeric_limits<double>::infinity();
      return {inf, inf};
    }
    const size_t s = it->second;
    e.position_m = std::max({e.position_m, std::abs(static_cast<double>(d.particles.x[i] - p.x[s])),
                             std::abs(static_cast<double>(d.particles.y[i] - p.y[s])),
                             std::abs(static_cast<double>(d.particles.z[i] - p.z[s]))});
    const double truth_heat = std::clamp(static_cast<double>(p.heat[s]), 0.0, 1.0);
    e.heat = std::max(e.heat, std::abs(static_cast<double>(d.particles.heat[i]) - truth_heat));
  }
  return e;
}

// What every frame carries besides the parts.
smoke::v1::FrameMetrics BenchMetrics() {
  smoke::v1::FrameMetrics metrics;
  metrics.set_layer_height_m(1.5);
  for (const char* probe : {"head_loc1", "head_loc2"}) {
    smoke::v1::ProbeReading* r = metrics.add_probes();
    r->set_name(probe);
    r->set_particles_per_cell(8.0);
    r->set_visibility_m(3.0);
  }
  metrics.add_fires()->set_name("burner");
  return metrics;
}

// Encodes every recorded frame with `setting` into serialized frames; `keyframe` gets the
// frames' keyframe flags.
absl::Status EncodeAll(const Recording& rec, const Setting& setting, std::vector<std::string>* bytes,
                       std::vector<bool>* keyframe) {
  absl::StatusOr<FrameEncoder> encoder = FrameEncoder::Create(setting.options);
  if (!encoder.ok()) return encoder.status();
  const bool with_grid = setting.family != Family::kParticles;
  const bool with_particles = setting.family != Family::kGrid;
  const smoke::v1::FrameMetrics metrics = BenchMetrics();

  bytes->resize(rec.frames.size());
  keyframe->resize(rec.frames.size());
  smoke::v1::Frame frame;
  for (size_t f = 0; f < rec.frames.size(); ++f) {
    const RecordedFrame& in = rec.frames[f];
    const smoke::codec::GridInput grid{rec.nx, rec.ny, rec.nz, rec.cell_size_m, in.counts};
    smoke::codec::ParticleInput particles;
    particles.bounds = rec.bounds;
    particles.x = in.particles.x;
    particles.y = in.particles.y;
    particles.z = in.particles.z;
    particles.heat = in.particles.heat;
    particles.id = in.particles.id;
    if (setting.kick) particles.kick = in.kick;
    smoke::codec::FrameInput input;
    input.room_id = rec.scenario;
    input.tick = in.tick;
    input.time_s = in.time_s;
    input.grid = with_grid ? &grid : nullptr;
    input.particles = with_particles ? &particles : nullptr;
    input.metrics = &metrics;
    absl::Status s = encoder->Encode(input, &frame);
    if (!s.ok()) return s;
    frame.SerializeToString(&(*bytes)[f]);
    (*keyframe)[f] = frame.keyframe();
  }
  return absl::OkStatus();
}

// The particle ids of every frame of `setting`'s stream, decoded.
absl::StatusOr<std::vector<std::vector<uint32_t>>> DecodedIds(const Recording& rec,
                                                              const Setting& setting) {
  std::vector<std::string> bytes;
  std::vector<bool> keyframe;
  absl::Status s = EncodeAll(rec, setting, &bytes, &keyframe);
  if (!s.ok()) return s;
  std::vector<std::vector<uint32_t>> ids;
  FrameDecoder decoder;
  DecodedFrame d;
  for (const std::string& b : bytes) {
    s = decoder.Decode(b, &d);
    if (!s.ok()) return s;
    ids.push_back(d.particles.id);
  }
  return ids;
}

absl::StatusOr<Result> Run(const Recording& rec, const Setting& setting, int repeat) {
  const bool with_grid = setting.family != Family::kParticles;
  const bool with_particles = setting.family != Family::kGrid;
  std::vector<std::string> bytes;
  std::vector<bool> keyframe;
  const auto encode_start = std::chrono::steady_clock::now();
  absl::Status status = EncodeAll(rec, setting, &bytes, &keyframe);
  if (!status.ok()) return status;
  const double encode_s = Seconds(std::chrono::steady_clock::now() - encode_start);

  // Without ids the decoded particles come in the same order as with them (only the ids
  // differ), so a shadow stream with ids tells which particle each one is.
  std::vector<std::vector<uint32_t>> shadow_ids;
  if (with_particles && !setting.options.particles.include_ids) {
    FrameEncoderOptions with_ids = setting.options;
    with_ids.particles.include_ids = true;
    Setting shadow{setting.name, setting.family, with_ids};
    absl::StatusOr<std::vector<std::vector<uint32_t>>> ids = DecodedIds(rec, shadow);
    if (!ids.ok()) return ids.status();
    shadow_ids = std::move(*ids);
  }

  // Errors and sizes, from one untimed decode.
  Result r;
  r.scenario = rec.scenario;
  r.setting = setting.name;
  r.family = setting.family;
  r.frames = static_cast<int>(rec.frames.size());
  double decoded_bytes = 0.0;
  {
    FrameDecoder decoder;
    DecodedFrame d;
    std::unordered_map<uint32_t, size_t> index;
    double total = 0.0, key_total = 0.0, delta_total = 0.0;
    int keys = 0;
    double dens = 0.0, pos = 0.0, heat = 0.0, sent = 0.0;
    for (size_t f = 0; f < rec.frames.size(); ++f) {
      absl::Status s = decoder.Decode(bytes[f], &d);
      if (!s.ok()) return s;
      total += static_cast<double>(bytes[f].size());
      (keyframe[f] ? key_total : delta_total) += static_cast<double>(bytes[f].size());
      keys += keyframe[f] ? 1 : 0;
      if (with_grid) {
        dens = std::max(dens, DensityError(d, rec, rec.frames[f]));
        decoded_bytes += 4.0 * static_cast<double>(d.grid.values.size());
      }
      if (with_particles) {
        if (!shadow_ids.empty()) {
          if (shadow_ids[f].size() != d.particles.size()) return absl::InternalError("shadow stream differs");
          d.particles.id = shadow_ids[f];
        }
        const ParticleErrors e = ParticleErrorsOf(d, rec.frames[f], &index);
        pos = std::max(pos, e.position_m);
        heat = std::max(heat, e.heat);
        sent += static_cast<double>(d.particles.size());
        decoded_bytes += 20.0 * static_cast<double>(d.particles.size());
      }
    }
    const double n = static_cast<double>(rec.frames.size());
    r.bytes_per_frame = total / n;
    r.keyframe_bytes = keys > 0 ? key_total / keys : 0.0;
    r.delta_bytes = keys < r.frames ? delta_total / (r.frames - keys) : 0.0;
    r.kbit_s = r.bytes_per_frame * 8.0 * kFrameRateHz / 1000.0;
    if (with_grid) r.density_error_rel = dens;
    if (with_particles) r.position_error_cm = 100.0 * pos;
    if (with_particles) r.heat_error = heat;
    r.sent_particles = sent / n;
  }
  const auto decode_start = std::chrono::steady_clock::now();
  for (int rep = 0; rep < repeat; ++rep) {
    FrameDecoder decoder;
    DecodedFrame d;
    for (const std::string& b : bytes) {
      absl::Status s = decoder.Decode(b, &d);
      if (!s.ok()) return s;
    }
  }
  const double decode_s = Seconds(std::chrono::steady_clock::now() - decode_start) / repeat;
  r.encode_mb_s = decoded_bytes / encode_s / 1e6;
  r.decode_mb_s = decoded_bytes / decode_s / 1e6;
  r.decode_ms = 1000.0 * decode_s / static_cast<double>(rec.frames.size());
  return r;
}


// ---------------------------------------------------------------------------------------------
// The bandwidth budget: the full setting fitted to a budget as the frame hub does.

struct BudgetResult {
  std::string scenario;
  uint32_t budget_kbit_s = 0;  // 0: the full setting as asked
  double kbit_s = 0.0;  // mean over the run, from the encoded bytes
  double max_window_kbit_s = 0.0;  // the largest rate over 10 consecutive frames
  int first_level = 0;
  int last_level = 0;
  int last_lod = 0;
  double density_error_mean_rel = 0.0;
  double particles_sent = 0.0;  // per frame, frames without particles included
  double position_error_cm = 0.0;
};

FrameEncoderOptions FullSetting() {
  FrameEncoderOptions o;
  o.keyframe_interval = 10;
  o.grid.max_error_fraction = 1.0 / 255.0;
  o.particles.budget = 10000;
  o.particles.max_position_error_m = 0.0099;
  o.particles.heat_bits = 5;
  return o;
}

// Mean over the full-resolution cells of |decoded - true density|, over the largest true one.
double DensityErrorMean(const DecodedFrame& d, const Recording& rec, const RecordedFrame& truth) {
  const smoke::codec::GridGeometry& g = d.grid.geometry;
  const int f = g.factor();
  double max_density = 0.0, sum = 0.0;
  for (uint32_t c : truth.counts) max_density = std::max(max_density, static_cast<double>(c));
  for (int z = 0; z < rec.nz; ++z) {
    for (int y = 0; y < rec.ny; ++y) {
      for (int x = 0; x < rec.nx; ++x) {
        const double t = truth.counts[static_cast<size_t>((z * rec.ny + y) * rec.nx + x)];
        sum += std::abs(static_cast<double>(d.grid.Density(x / f, y / f, z / f)) - t);
      }
    }
  }
  const double cells = static_cast<double>(rec.nx) * rec.ny * rec.nz;
  return max_density > 0.0 ? sum / cells / max_density : 0.0;
}

smoke::codec::ParticleInput ParticlesOf(const Recording& rec, const RecordedFrame& in) {
  smoke::codec::ParticleInput p;
  p.bounds = rec.bounds;
  p.x = in.particles.x;
  p.y = in.particles.y;
  p.z = in.particles.z;
  p.heat = in.particles.heat;
  p.id = in.particles.id;
  p.kick = in.kick;
  return p;
}

// Adds the decoded frame's errors and counts to `r` (sums, divided by the caller).
void ScoreFrame(const DecodedFrame& d, const Recording& rec, const RecordedFrame& truth,
                BudgetResult* r, double* density_sum) {
  *density_sum += DensityErrorMean(d, rec, truth);
  if (!d.has_particles) return;
  std::unordered_map<uint32_t, size_t> index;
  r->position_error_cm = std::max(r->position_error_cm,
                                  100.0 * ParticleErrorsOf(d, truth, &index).position_m);
  r->particles_sent += static_cast<double>(d.particles.size());
}

// budget 0: the full setting at its top level throughout.
absl::StatusOr<BudgetResult> RunBudget(const Recording& rec, uint32_t budget_kbit_s) {
  using smoke::codec::StreamLevelController;
  const FrameEncoderOptions requested = FullSetting();
  StreamLevelController controller(budget_kbit_s == 0 ? 1 : budget_kbit_s);
  smoke::codec::EstimateInputs inputs;
  inputs.nx = rec.nx;
  inputs.ny = rec.ny;
  inputs.nz = rec.nz;
  inputs.bounds = rec.bounds;
  inputs.alive = rec.frames.front().particles.size();
  inputs.rate_hz = kFrameRateHz;
  controller.Start(requested, inputs);
  auto level = [&] { return budget_kbit_s == 0 ? smoke::codec::kTopLevel : controller.level(); };
  BudgetResult r;
  r.scenario = rec.scenario;
  r.budget_kbit_s = budget_kbit_s;
  r.first_level = level();
  const smoke::v1::FrameMetrics metrics = BenchMetrics();
  std::optional<FrameEncoder> encoder;
  int encoder_level = -1;
  FrameDecoder decoder;
  DecodedFrame d;
  smoke::v1::Frame frame;
  std::string bytes;
  std::vector<double> sizes;
  double density_sum = 0.0;
  for (const RecordedFrame& in : rec.frames) {
    if (level() != encoder_level) {
      absl::StatusOr<FrameEncoder> e =
          FrameEncoder::Create(smoke::codec::ApplyLevel(requested, level(), rec.bounds));
      if (!e.ok()) return e.status();
      encoder.emplace(*std::move(e));
      encoder_level = level();
      r.last_lod = smoke::codec::ApplyLevel(requested, level(), rec.bounds).grid.lod;
    }
    const smoke::codec::GridInput grid{rec.nx, rec.ny, rec.nz, rec.cell_size_m, in.counts};
    const smoke::codec::ParticleInput particles = ParticlesOf(rec, in);
    smoke::codec::FrameInput input;
    input.room_id = rec.scenario;
    input.tick = in.tick;
    input.time_s = in.time_s;
    input.grid = &grid;
    input.particles = &particles;
    input.metrics = &metrics;
    if (absl::Status s = encoder->Encode(input, &frame); !s.ok()) return s;
    frame.SerializeToString(&bytes);
    sizes.push_back(static_cast<double>(bytes.size()));
    if (budget_kbit_s != 0) controller.Observe(bytes.size(), 1.0 / kFrameRateHz);
    if (absl::Status s = decoder.Decode(bytes, &d); !s.ok()) return s;
    ScoreFrame(d, rec, in, &r, &density_sum);
  }
  const double n = static_cast<double>(sizes.size());
  const double to_kbit_s = 8.0 * kFrameRateHz / 1000.0;
  double total = 0.0;
  for (size_t i = 0; i < sizes.size(); ++i) {
    total += sizes[i];
    if (i + 1 >= 10) {
      double window = 0.0;
      for (size_t j = i + 1 - 10; j <= i; ++j) window += sizes[j];
      r.max_window_kbit_s = std::max(r.max_window_kbit_s, window / 10.0 * to_kbit_s);
    }
  }
  r.kbit_s = total / n * to_kbit_s;
  r.last_level = level();
  r.density_error_mean_rel = density_sum / n;
  r.particles_sent /= n;
  return r;
}

absl::Status WriteBudgetCsv(const std::vector<BudgetResult>& results, const std::string& path) {
  absl::StatusOr<smoke::report::CsvWriter> csv = smoke::report::CsvWriter::Open(
      path, {"scenario", "budget_kbit_s", "kbit_s", "max_window_kbit_s", "first_level",
             "last_level", "last_lod", "density_error_mean_rel", "particles_sent",
             "position_error_cm"});
  if (!csv.ok()) return csv.status();
  for (const BudgetResult& r : results) {
    absl::Status s = csv->WriteRow(
        {r.scenario, absl::StrCat(r.budget_kbit_s), absl::StrFormat("%.2f", r.kbit_s),
         absl::StrFormat("%.2f", r.max_window_kbit_s), absl::StrCat(r.first_level),
         absl::StrCat(r.last_level), absl::StrCat(r.last_lod),
         absl::StrFormat("%.6f", r.density_error_mean_rel), absl::StrFormat("%.0f", r.particles_sent),
         absl::StrFormat("%.4f", r.position_error_cm)});
    if (!s.ok()) return s;
  }
  return csv->Close();
}

// The soot and temperature fields as the server sends them (16 bits, whole in every frame):
// bytes per frame of a frame carrying only them, at lod 0 and 1, and the largest error.
absl::Status FieldCost(const Recording& rec) {
  for (int lod : {0, 1}) {
    FrameEncoderOptions options;
    options.grid.lod = lod;
    absl::StatusOr<FrameEncoder> encoder = FrameEncoder::Create(options);
    if (!encoder.ok()) return encoder.status();
    FrameDecoder decoder;
    DecodedFrame d;
    smoke::v1::Frame frame;
    std::string bytes;
    double total = 0.0, soot_err = 0.0, temperature_err = 0.0;
    for (const RecordedFrame& in : rec.frames) {
      const smoke::codec::FieldInput soot{rec.nx, rec.ny, rec.nz, rec.cell_size_m, in.soot_kg_m3};
      const smoke::codec::FieldInput t{rec.nx, rec.ny, rec.nz, rec.cell_size_m, in.temperature_c};
      smoke::codec::FrameInput input;
      input.tick = in.tick;
      input.soot_kg_m3 = &soot;
      input.temperature_c = &t;
      if (absl::Status s = encoder->Encode(input, &frame); !s.ok()) return s;
      frame.SerializeToString(&bytes);
      total += static_cast<double>(bytes.size());
      if (absl::Status s = decoder.Decode(bytes, &d); !s.ok()) return s;
      if (lod != 0) continue;
      for (size_t c = 0; c < in.soot_kg_m3.size(); ++c) {
        soot_err = std::max(soot_err, std::abs(static_cast<double>(d.soot_kg_m3.values[c] - in.soot_kg_m3[c])));
        temperature_err = std::max(
            temperature_err, std::abs(static_cast<double>(d.temperature_c.values[c] - in.temperature_c[c])));
      }
    }
    const double per_frame = total / static_cast<double>(rec.frames.size());
    std::printf("  soot + temperature fields, lod %d: %.0f B/frame, %.1f kbit/s", lod, per_frame,
                per_frame * 8.0 * kFrameRateHz / 1000.0);
    if (lod == 0) std::printf(" (max error %.2g kg/m^3, %.3f C)", soot_err, temperature_err);
    std::printf("\n");
  }
  return absl::OkStatus();
}

// The budget curve of `rec`, printed, appended to `out`.
absl::Status BudgetCurve(const Recording& rec, std::vector<BudgetResult>* out) {
  std::printf("  %-12s %9s %11s %7s %5s %11s %9s %7s\n", "budget", "kbit/s", "max 10 fr",
              "levels", "lod", "dens err", "sent/fr", "pos cm");
  for (uint32_t budget : {250u, 500u, 1000u, 2000u, 4000u, 0u}) {
    absl::StatusOr<BudgetResult> r = RunBudget(rec, budget);
    if (!r.ok()) return r.status();
    const std::string name = budget == 0 ? "full" : absl::StrCat(budget, " kbit/s");
    std::printf("  %-12s %9.1f %11.1f %3d->%-3d %5d %11.5f %9.0f %7.3f\n", name.c_str(), r->kbit_s,
                r->max_window_kbit_s, r->first_level, r->last_level, r->last_lod,
                r->density_error_mean_rel, r->particles_sent, r->position_error_cm);
    out->push_back(*r);
  }
  std::fflush(stdout);
  return absl::OkStatus();
}

std::string Opt(const std::optional<double>& v, const char* fmt) {
  return v.has_value() ? absl::StrFormat(fmt, *v) : std::string("-");
}

// ---------------------------------------------------------------------------------------------
// The rate-distortion plot.

using smoke::image::Rgb;
using smoke::image::RgbImage;

constexpr Rgb kWhite{255, 255, 255};
constexpr Rgb kBlack{0, 0, 0};
constexpr Rgb kGrey{170, 170, 170};
constexpr Rgb kRed{200, 40, 40};
constexpr Rgb kBlue{31, 119, 180};
constexpr Rgb kOrange{255, 127, 14};

struct Panel {
  int x0, y0, w, h;  // plot area in the image
  double log_x_min, log_x_max;  // log10(kbit/s)
  double y_max;

  int X(double kbit_s) const {
    const double t = (std::log10(std::max(kbit_s, 1e-9)) - log_x_min) / (log_x_max - log_x_min);
    return x0 + static_cast<int>(std::lround(t * w));
  }
  int Y(double v) const { return y0 + h - static_cast<int>(std::lround(std::min(v / y_max, 1.05) * h)); }
};

void DrawPanel(RgbImage* img, const Panel& p, const std::vector<Result>& results, bool density,
               double target) {
  img->FillRect(p.x0, p.y0 + p.h, p.w + 1, 1, kBlack);  // axes
  img->FillRect(p.x0, p.y0, 1, p.h + 1, kBlack);
  for (int e = static_cast<int>(std::ceil(p.log_x_min)); e <= static_cast<int>(p.log_x_max); ++e) {
    const double v = std::pow(10.0, e);
    const int x = p.X(v);
    img->FillRect(x, p.y0 + p.h, 1, 6, kBlack);
    const std::string label = absl::StrCat(static_cast<int64_t>(v));
    smoke::report::DrawText(img, x - smoke::report::TextWidth(label, 2) / 2, p.y0 + p.h + 10, label, 2, kBlack);
    for (int m = 2; m < 10; ++m) {  // minor ticks
      const int xm = p.X(v * m);
      if (xm <= p.x0 + p.w) img->FillRect(xm, p.y0 + p.h, 1, 3, kBlack);
    }
  }
  for (int t = 0; t <= 4; ++t) {
    const double v = p.y_max * t / 4.0;
    const int y = p.Y(v);
    img->FillRect(p.x0 - 6, y, 6, 1, kBlack);
    const std::string label = absl::StrFormat(density ? "%.4f" : "%.2f", v);
    smoke::report::DrawText(img, p.x0 - 10 - smoke::report::TextWidth(label, 2), y - 5, label, 2, kBlack);
  }
  // Targets: 1000 kbit/s, and the error bound.
  for (int y = p.y0; y < p.y0 + p.h; y += 6) img->FillRect(p.X(1000.0), y, 1, 3, kRed);
  for (int x = p.x0; x < p.x0 + p.w; x += 6) img->FillRect(x, p.Y(target), 3, 1, kRed);
  for (const Result& r : results) {
    const std::optional<double>& v = density ? r.density_error_rel : r.position_error_cm;
    if (!v.has_value()) continue;
    const Rgb c = r.scenario == "closed-room" ? kBlue : kOrange;
    const int x = p.X(r.kbit_s);
    const int y = p.Y(*v);
    if (r.family == Family::kFrame) {
      img->FillRect(x - 4, y - 4, 9, 9, c);
    } else {
      img->FillRect(x - 4, y - 4, 9, 2, c);
      img->FillRect(x - 4, y + 3, 9, 2, c);
      img->FillRect(x - 4, y - 4, 2, 9, c);
      img->FillRect(x + 3, y - 4, 2, 9, c);
    }
  }
  (void)kGrey;
}

absl::Status WritePlot(const std::vector<Result>& results, const std::string& path) {
  double min_rate = 1e9, max_rate = 1.0, max_dens = 1.0 / 255.0, max_pos = 1.0;
  for (const Result& r : results) {
    min_rate = std::min(min_rate, r.kbit_s);
    max_rate = std::max(max_rate, r.kbit_s);
    if (r.density_error_rel) max_dens = std::max(max_dens, *r.density_error_rel);
    if (r.position_error_cm) max_pos = std::max(max_pos, *r.position_error_cm);
  }
  const double lo = std::floor(std::log10(std::max(min_rate, 1.0)));
  const double hi = std::ceil(std::log10(std::max(max_rate, 1000.0)));
  RgbImage img(1400, 560, kWhite);
  const Panel left{130, 40, 520, 440, lo, hi, max_dens * 1.1};
  const Panel right{830, 40, 520, 440, lo, hi, max_pos * 1.1};
  DrawPanel(&img, left, results, /*density=*/true, 1.0 / 255.0);
  DrawPanel(&img, right, results, /*density=*/false, 1.0);
  return smoke::image::WritePngFile(img, path);
}

absl::StatusOr<Flags> ParseFlags(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "Rate and distortion of the wire codec on frames recorded from the example scenarios.\n"
      "  bench_codec [--warmup_s 30] [--frames 60] [--repeat 3] [--csv FILE] [--png FILE]\n"
      "              [--budget_csv FILE] [--budget_only]");
  const std::vector<char*> positional = absl::ParseCommandLine(argc, argv);
  if (positional.size() > 1) {
    return absl::InvalidArgumentError(absl::StrCat("unexpected argument ", positional[1]));
  }
  Flags flags;
  flags.warmup_s = absl::GetFlag(FLAGS_warmup_s);
  flags.frames = absl::GetFlag(FLAGS_frames);
  flags.repeat = absl::GetFlag(FLAGS_repeat);
  flags.csv = absl::GetFlag(FLAGS_csv);
  flags.png = absl::GetFlag(FLAGS_png);
  flags.budget_csv = absl::GetFlag(FLAGS_budget_csv);
  flags.budget_only = absl::GetFlag(FLAGS_budget_only);
  if (!(flags.warmup_s >= 0.0) || flags.frames < 1 || flags.repeat < 1) {
    return absl::InvalidArgumentError("--warmup_s must be >= 0, --frames and --repeat >= 1");
  }
  return flags;
}

int Fail(const absl::Status& s) {
  std::fprintf(stderr, "bench_codec: %s\n", s.ToString().c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  absl::StatusOr<Flags> flags = ParseFlags(argc, argv);
  if (!flags.ok()) {
    std::fprintf(stderr, "bench_codec: %s (--help for the flags)\n",
                 std::string(flags.status().message()).c_str());
    return 2;
  }
  std::vector<Result> results;
  std::vector<BudgetResult> budget_results;
  for (const char* name : {"closed-room", "door-room", "flat"}) {
    absl::StatusOr<Recording> rec = Record(name, *flags);
    if (!rec.ok()) return Fail(rec.status());
    const bool table = !flags->budget_only && std::string(name) != "flat";
    size_t alive = 0;
    for (const RecordedFrame& f : rec->frames) alive += f.particles.size();
    std::printf("%s: %d x %d x %d cells, %d frames at 10 Hz from t = %.1f s, %.0f particles alive on average\n",
                name, rec->nx, rec->ny, rec->nz, flags->frames, flags->warmup_s,
                static_cast<double>(alive) / static_cast<double>(rec->frames.size()));
    std::printf("bandwidth budget, full setting (grid 1/255, 10k 1cm h5 K10) fitted as the frame hub does:\n");
    if (absl::Status s = BudgetCurve(*rec, &budget_results); !s.ok()) return Fail(s);
    if (absl::Status s = FieldCost(*rec); !s.ok()) return Fail(s);
    if (!table) continue;
    std::printf("  %-30s %9s %9s %9s %8s %8s %8s %7s %9s %7s %8s\n", "setting", "bytes/fr", "key B",
                "delta B", "kbit/s", "enc MB/s", "dec MB/s", "dec ms", "dens err", "pos cm",
                "heat err");
    for (const Setting& setting : Settings(*rec)) {
      absl::StatusOr<Result> r = Run(*rec, setting, flags->repeat);
      if (!r.ok()) return Fail(r.status());
      std::printf("  %-30s %9.0f %9.0f %9.0f %8.1f %8.1f %8.1f %7.3f %9s %7s %8s\n", r->setting.c_str(),
                  r->bytes_per_frame, r->keyframe_bytes, r->delta_bytes, r->kbit_s, r->encode_mb_s,
                  r->decode_mb_s, r->decode_ms, Opt(r->density_error_rel, "%.5f").c_str(),
                  Opt(r->position_error_cm, "%.3f").c_str(), Opt(r->heat_error, "%.4f").c_str());
      results.push_back(*r);
    }
    std::fflush(stdout);
  }
  if (!flags->csv.empty()) {
    absl::StatusOr<smoke::report::CsvWriter> csv = smoke::report::CsvWriter::Open(
        flags->csv, {"scenario", "setting", "family", "frames", "bytes_per_frame", "keyframe_bytes",
                     "delta_bytes", "kbit_s", "encode_mb_s", "decode_mb_s", "decode_ms",
                     "density_error_rel", "position_error_cm", "heat_error", "sent_particles"});
    if (!csv.ok()) return Fail(csv.status());
    for (const Result& r : results) {
      const char* family = r.family == Family::kGrid ? "grid" : r.family == Family::kParticles ? "particles" : "frame";
      absl::Status s = csv->WriteRow(
          {r.scenario, r.setting, family, absl::StrCat(r.frames), absl::StrFormat("%.1f", r.bytes_per_frame),
           absl::StrFormat("%.1f", r.keyframe_bytes), absl::StrFormat("%.1f", r.delta_bytes),
           absl::StrFormat("%.2f", r.kbit_s), absl::StrFormat("%.2f", r.encode_mb_s),
           absl::StrFormat("%.2f", r.decode_mb_s), absl::StrFormat("%.4f", r.decode_ms),
           r.density_error_rel ? absl::StrFormat("%.6f", *r.density_error_rel) : "",
           r.position_error_cm ? absl::StrFormat("%.4f", *r.position_error_cm) : "",
           r.heat_error ? absl::StrFormat("%.5f", *r.heat_error) : "",
           absl::StrFormat("%.0f", r.sent_particles)});
      if (!s.ok()) return Fail(s);
    }
    absl::Status s = csv->Close();
    if (!s.ok()) return Fail(s);
  }
  if (!flags->budget_csv.empty()) {
    absl::Status s = WriteBudgetCsv(budget_results, flags->budget_csv);
    if (!s.ok()) return Fail(s);
  }
  if (!flags->png.empty()) {
    absl::Status s = WritePlot(results, flags->png);
    if (!s.ok()) return Fail(s);
  }
  return 0;
}
