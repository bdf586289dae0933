// Perceptual colour map for heat-map plots: viridis (van der Walt, Smith and Firing, CC0),
// tabulated at 33 evenly spaced points and interpolated linearly. Dark blue-violet at 0, yellow
// at 1; lightness rises monotonically, so it reads correctly in grey scale and for most colour-
// blind viewers. Pure functions; thread-safe.
#ifndef SMOKE_SERVER_REPORT_COLOR_MAP_H_
#define SMOKE_SERVER_REPORT_COLOR_MAP_H_

#include "image/rgb_image.h"

namespace smoke::report {

// The colour of `t` in [0, 1]; values outside are clamped, NaN maps to 0.
image::Rgb Viridis(double t);

}  // namespace smoke::report

#endif  // SMOKE_SERVER_REPORT_COLOR_MAP_H_
