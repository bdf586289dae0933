// Stream levels: fitting a frame stream to a bandwidth budget (docs/codec.md, "Bandwidth
// budget").
//
// A subscriber states a budget in kbit/s. The budget snaps to one of a few classes
// (BudgetClassKbitS), so that subscribers with nearby budgets share one stream and one encoder.
// Each stream is encoded at one of a small, fixed ladder of levels (kStreamLevels, cheapest
// first); a level caps the level of detail, the particle budget, the particle rate against the
// grid's (particles in every n-th frame), the heat bits and the position lattice of what the
// subscriber asked for; the ladder's last rung is the request itself. A StreamLevelController
// picks the level for a stream: a first guess from the room's size (EstimateKbitS), then the
// rate measured from the encoded bytes, one window of frames at a time: over the budget, one
// level down; far enough under it that the next level up is expected to fit, one level up (not
// back to a level that was over the budget in the last kHoldWindows windows).
//
//   StreamLevelController controller(/*budget_kbit_s=*/1000);
//   controller.Start(request, EstimateInputs{...});        // first frame: the first guess
//   FrameEncoderOptions options = ApplyLevel(request, controller.level(), bounds);
//   ... encode a frame of `bytes` bytes, `dt_s` after the previous one ...
//   if (controller.Observe(bytes, dt_s)) { /* level changed: new encoder from ApplyLevel */ }
//
// Rates are per second of simulated time (at a time scale of 1, per wall second).
//
// Thread-safety: the functions are thread-safe; a controller is thread-compatible.
#ifndef SMOKE_CODEC_STREAM_LEVEL_H_
#define SMOKE_CODEC_STREAM_LEVEL_H_

#include <array>
#include <cstddef>
#include <cstdint>

#include "codec/axis_box.h"
#include "codec/frame_codec.h"

namespace smoke::codec {

// The budget when a request states none (0).
inline constexpr uint32_t kDefaultBudgetKbitS = 1000;
// The classes a budget snaps down to (the lowest also takes every budget below it).
inline constexpr std::array<uint32_t, 7> kBudgetClassesKbitS = {250,  500,  1000, 2000,
                                                               4000, 8000, 16000};

// One rung of the ladder: the most a stream at this level sends. 0 / unset fields: no cap.
struct StreamLevel {
  int lod = 0;  // at least this level of detail
  uint32_t particle_budget = 0;  // at most this many particles per batch; 0: the request's
  int particle_every = 1;  // particles in every n-th frame at least
  int heat_bits = 8;  // at most
  double max_position_error_m = 0.0;  // at least this coarse a lattice; 0: the request's
};

// Cheapest first; the last level is the request as asked.
inline constexpr std::array<StreamLevel, 8> kStreamLevels = {{
    {2, 1000, 4, 3, 0.02},
    {2, 2000, 2, 4, 0.02},
    {1, 2500, 2, 4, 0.01},
    {1, 5000, 1, 5, 0.01},
    {0, 5000, 1, 5, 0.01},
    {0, 10000, 2, 5, 0.01},
    {0, 10000, 1, 5, 0.01},
    {0, 0, 1, 8, 0.0},
}};
inline constexpr int kTopLevel = static_cast<int>(kStreamLevels.size()) - 1;

// `requested_kbit_s` (0: kDefaultBudgetKbitS) snapped down to a class of kBudgetClassesKbitS
// (below the lowest: the lowest).
uint32_t BudgetClassKbitS(uint32_t requested_kbit_s);

// The encoder options of `requested` capped by level `level` (0..kTopLevel) for a room of
// `bounds` (the particle lattice); keyframe_interval and the grid's error bound are kept.
FrameEncoderOptions ApplyLevel(const FrameEncoderOptions& requested, int level,
                               const AxisBox& bounds);

// What the first guess knows about a stream: the room's grid, its particles, the frame rate.
struct EstimateInputs {
  int nx = 0, ny = 0, nz = 0;  // the room's grid, cells
  AxisBox bounds;  // the room's interior (the particle lattice)
  size_t alive = 0;  // particles in the room now
  double rate_hz = 10.0;  // frames per simulated second
  bool grid = true;  // the stream carries a grid
  int fields = 0;  // scalar fields it carries (soot, temperature: field_codec.h), 16 bits each
  bool particles = true;  // the stream carries particles
};

// The expected rate of `options` (as ApplyLevel gives them), kbit/s, from the per-cell and
// per-particle costs measured on the example rooms (docs/codec.md): a guess, not a bound.
double EstimateKbitS(const FrameEncoderOptions& options, const EstimateInputs& inputs);

class StreamLevelController {
 public:
  static constexpr int kWindowFrames = 10;  // frames per measurement
  static constexpr int kHoldWindows = 30;  // windows a level over budget is not retried

  explicit StreamLevelController(uint32_t budget_kbit_s) : budget_kbit_s_(budget_kbit_s) {}

  // The first guess: the highest level whose estimate is within 90 % of the budget (level 0
  // when none is). `requested` are the subscriber's options.
  void Start(const FrameEncoderOptions& requested, const EstimateInputs& inputs);
  // One encoded frame of `bytes`, `dt_s` simulated seconds after the previous one (<= 0: not
  // counted). True when the level changed (the caller re-creates its encoder).
  bool Observe(size_t bytes, double dt_s);

  int level() const { return level_; }
  uint32_t budget_kbit_s() const { return budget_kbit_s_; }
  // The rate of the last complete window, kbit/s; 0 before the first.
  double measured_kbit_s() const { return measured_kbit_s_; }

 private:
  bool EndWindow();

  uint32_t budget_kbit_s_;
  int level_ = kTopLevel;
  // Expected rate of each level relative to the others (EstimateKbitS at Start).
  std::array<double, kStreamLevels.size()> estimate_kbit_s_ = {};
  std::array<int, kStreamLevels.size()> over_budget_at_window_ = {};  // -1: never
  int windows_ = 0;
  int window_frames_ = 0;
  double window_bytes_ = 0.0;
  double window_s_ = 0.0;
  double measured_kbit_s_ = 0.0;
};

}  // namespace smoke::codec

#endif  // SMOKE_CODEC_STREAM_LEVEL_H_
