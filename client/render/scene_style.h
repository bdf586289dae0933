// SceneStyle: the renderer's fixed look, declared once in C++ and handed to the shaders through
// the scene uniforms: the light (one directional light plus ambient), each material's colour,
// the smoke's colours and the particles' greys. Tests use it to know which colour a lit face
// must have.
//
//   std::array<float, 3> rgb = ShadedColor(CellKind::kWall, Face::kPlusX);  // in [0, 1]
//
// Constants and pure functions; thread-safe.
#ifndef SMOKE_CLIENT_RENDER_SCENE_STYLE_H_
#define SMOKE_CLIENT_RENDER_SCENE_STYLE_H_

#include <array>

#include "client/render/building_mask.h"
#include "client/render/building_mesh.h"

namespace smoke::render {

using Rgb3 = std::array<float, 3>;

// Unit vector towards the light: from above, behind a camera at the (x = 0, z = 0) corner.
const std::array<float, 3>& LightToward();
// Light every face gets; a face square to the light gets 1.
inline constexpr float kAmbient = 0.55f;

// The colour of a material in full light (kAir and kOutside have none: black).
Rgb3 MaterialAlbedo(CellKind kind);
// The outline drawn round an open opening (unlit).
inline constexpr Rgb3 kOpenOutline = {0.30f, 0.86f, 0.42f};
// A face of `kind` turned to `face`, lit: albedo * (kAmbient + (1 - kAmbient) max(0, n.l)).
// (The floor's grid lines darken it further along every metre.)
Rgb3 ShadedColor(CellKind kind, Face face);

// Smoke: thin soot is light grey, dense soot near black; the blackness is
// 1 - exp(-kSootDarkening density / full_density). Smoke is lit by kSmokeAmbient plus the rest
// times the light that reaches it through the smoke above (smoke_lighting.h).
inline constexpr Rgb3 kThinSmoke = {0.50f, 0.50f, 0.51f};
inline constexpr Rgb3 kDenseSmoke = {0.04f, 0.04f, 0.04f};
inline constexpr float kSootDarkening = 1.6f;
inline constexpr float kSmokeAmbient = 0.45f;
// Particles: grey puffs, kPuffCoolGrey without a volume (the smoke's colour at the puff with
// one), times up to kPuffHotGrey / kPuffCoolGrey as heat goes to 1: brightened, never tinted.
inline constexpr float kPuffCoolGrey = 0.38f;
inline constexpr float kPuffHotGrey = 0.54f;

}  // namespace smoke::render

#endif  // SMOKE_CLIENT_RENDER_SCENE_STYLE_H_
