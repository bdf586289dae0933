// AxisBox: an axis-aligned box in the room frame, metres (y up), as the codec takes it: the room
// bounds that particle positions are quantised over, and a grid's region of interest. A plain
// value, so that the codec's inputs stay free of simulation and proto types.
#ifndef SMOKE_CODEC_AXIS_BOX_H_
#define SMOKE_CODEC_AXIS_BOX_H_

#include <array>

namespace smoke::codec {

struct AxisBox {
  std::array<double, 3> min_m = {0.0, 0.0, 0.0};
  std::array<double, 3> max_m = {0.0, 0.0, 0.0};
  friend bool operator==(const AxisBox&, const AxisBox&) = default;
};

}  // namespace smoke::codec

#endif  // SMOKE_CODEC_AXIS_BOX_H_
