// Bindings of the scene renderer's shaders (client/render), declared once for GLSL ES 3.10 and
// C++.
//
// GLSL: the render program loader (client/render/render_program.h) replaces
// `#include "render_bindings.h"` by this file, where GL_ES is defined. C++:
// `#include "shaders/render/render_bindings.h"`, where the structs live in
// smoke::render::bindings. Binding numbers are macros because GLSL ES takes only literals in
// layout qualifiers. SceneUniforms holds mat4, vec4 and vec4-array members only, so its std140
// layout is the C++ one (client/render/scene_renderer.cc static_asserts the size).
#ifndef SMOKE_SHADERS_RENDER_RENDER_BINDINGS_H_
#define SMOKE_SHADERS_RENDER_RENDER_BINDINGS_H_

// Uniform buffer bindings.
#define SMOKE_RENDER_UBO_SCENE 0
// Texture units (sampler bindings).
#define SMOKE_RENDER_TEX_ROOM_COLOR 0      // RGBA8: the room pass's colour
#define SMOKE_RENDER_TEX_ROOM_DEPTH 1      // DEPTH24: the room pass's depth
#define SMOKE_RENDER_TEX_PARTICLE_COLOR 2  // RGBA8: particles, premultiplied alpha
#define SMOKE_RENDER_TEX_PARTICLE_DEPTH 3  // DEPTH24: the nearest particle per pixel
// RG16F 3D, per coded cell: r density / full_density, g the light reaching it (smoke_lighting.h)
#define SMOKE_RENDER_TEX_DENSITY 4
// Vertex attributes.
#define SMOKE_RENDER_ATTR_PARTICLE 0  // per instance: vec4 (x, y, z in metres, heat in [0, 1])
// Per vertex of the building pass: vec4 (x, y, z in metres, material * 8 + face), the face
// 0..5 for -x, +x, -y, +y, -z, +z (client/render/building_mesh.h Face).
#define SMOKE_RENDER_ATTR_BUILDING 0
// Most ray-march steps per pixel; longer rays take longer steps.
#define SMOKE_RENDER_MAX_STEPS 1024
// Materials: the values of client/render/building_mask.h CellKind (0 and 1, air and outside,
// unused), then the open openings' outline.
#define SMOKE_RENDER_MATERIAL_FLOOR 4
#define SMOKE_RENDER_MATERIAL_OUTLINE 9
#define SMOKE_RENDER_MATERIALS 10

#ifdef GL_ES
// The struct below needs a float precision in both stages (fragment shaders have no default).
precision highp float;
precision highp int;
#else
namespace smoke::render::bindings {
struct vec4 {
  float x, y, z, w;
};
struct mat4 {
  float m[16];  // column-major, as GLSL
};
#endif

// Per-frame parameters (one uniform buffer, written before the first pass).
struct SceneUniforms {
  mat4 view_projection;          // room metres to clip space
  mat4 inverse_view_projection;  // clip space to room metres
  vec4 eye_m;                    // xyz: camera position
  vec4 room_size_m;              // xyz: interior extent
  vec4 camera_right;             // xyz: unit right vector; w: particle radius, metres
  vec4 camera_up;                // xyz: unit up vector; w: particle opacity at its centre
  vec4 volume_texture_min_m;     // xyz: where texture coordinate 0 lies; w: 1 volume, 0 none
  vec4 volume_texture_size_m;    // xyz: the texture's extent (coordinate 1 lies at min + size)
  vec4 volume_clip_min_m;        // xyz: the grid's box, clipped to the room; w: step, metres
  vec4 volume_clip_max_m;        // xyz; w: extinction per metre at density == full_density
  vec4 viewport;                 // width, height, 1 / width, 1 / height (pixels)
  vec4 particle_flags;           // x: 1 when particles were drawn; y, z: cool, hot puff grey
  vec4 light_toward;             // xyz: unit vector towards the light; w: ambient light
  vec4 thin_smoke;               // rgb: thin soot's colour; w: soot darkening per density
  vec4 dense_smoke;              // rgb: dense soot's colour; w: ambient light of the smoke
  vec4 materials[SMOKE_RENDER_MATERIALS];  // rgb: colour of each material in full light
};

#ifndef GL_ES
}  // namespace smoke::render::bindings
#endif

#endif  // SMOKE_SHADERS_RENDER_RENDER_BINDINGS_H_
