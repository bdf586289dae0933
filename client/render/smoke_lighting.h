// LightThroughSmoke: how much of the scene's light (scene_style.h LightToward) reaches each cell
// of a density grid through the smoke between it and the light: the self-shadowing that makes a
// layer's underside darker than its top.
//
//   std::vector<float> light;
//   LightThroughSmoke(relative_density, {sx, sy, sz}, coded_cell_m, LightToward(), 2.0f, &light);
//
// One sweep from the grid's top layer down: the light at a cell centre is the light at the point
// one layer up along the light's direction (bilinear in that layer; beyond the grid's sides the
// air is clear and the light full) times exp(-extinction_per_m * mean density * path), the path
// being one layer's height over the light's vertical component. Light enters through the grid's
// top unobstructed: walls, ceiling and smoke outside the grid cast no shadow. O(cells).
//
// Inputs: `density` holds density / full_density per cell (x fastest, then y, then z) of a
// size[0] x size[1] x size[2] grid of `cell_m`; `light_toward` a unit vector with a positive y
// (a smaller y than 0.1 is taken as 0.1). `out` is resized to the grid. Pure; thread-safe.
#ifndef SMOKE_CLIENT_RENDER_SMOKE_LIGHTING_H_
#define SMOKE_CLIENT_RENDER_SMOKE_LIGHTING_H_

#include <array>
#include <vector>

namespace smoke::render {

void LightThroughSmoke(const std::vector<float>& density, const std::array<int, 3>& size,
                       float cell_m, const std::array<float, 3>& light_toward,
                       float extinction_per_m, std::vector<float>* out);

}  // namespace smoke::render

#endif  // SMOKE_CLIENT_RENDER_SMOKE_LIGHTING_H_
