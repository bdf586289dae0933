// ExposedFaces: the surfaces of a BuildingMask that the renderer draws, as axis-aligned quads.
//
//   std::vector<BuildingQuad> quads = ExposedFaces(mask);
//
// A face of a solid cell is drawn when the cell beside it is air or outside (kAir, kOutside),
// and the top face of every solid cell under the ceiling layer is drawn too (the wall tops that
// a cut-away view from above shows). Faces on the outside of the hull (towards the padded box's
// edge) are never drawn: the renderer culls back faces, so from outside the near hull walls, and
// from above the ceiling, face away and drop out, while every face turned towards the eye shows.
// Coplanar neighbouring faces of one material are merged (greedy, slice by slice), so a wall is a
// few quads, not one per cell.
//
// Pure function of the mask; thread-safe.
#ifndef SMOKE_CLIENT_RENDER_BUILDING_MESH_H_
#define SMOKE_CLIENT_RENDER_BUILDING_MESH_H_

#include <array>
#include <vector>

#include "client/render/building_mask.h"

namespace smoke::render {

// Outward normals of a quad: the side the air (and a seeing eye) is on.
enum class Face : int { kMinusX = 0, kPlusX, kMinusY, kPlusY, kMinusZ, kPlusZ };

struct BuildingQuad {
  CellKind kind = CellKind::kWall;  // the solid's
  Face face = Face::kPlusY;
  std::array<float, 3> min_m{};  // min == max on the normal's axis
  std::array<float, 3> max_m{};
};

std::vector<BuildingQuad> ExposedFaces(const BuildingMask& mask);

}  // namespace smoke::render

#endif  // SMOKE_CLIENT_RENDER_BUILDING_MESH_H_
