#version 310 es
// One camera-facing quad per particle (instanced, a 4-vertex strip per instance).
#include "render_bindings.h"
#include "render_common.glsl"

layout(location = SMOKE_RENDER_ATTR_PARTICLE) in vec4 a_particle;  // x, y, z (m), heat
out vec2 v_offset;  // -1..1 across the sprite
out float v_heat;

void main() {
  vec2 corner = vec2(float(gl_VertexID & 1), float(gl_VertexID >> 1)) * 2.0 - 1.0;
  float radius_m = u.camera_right.w;
  vec3 world = a_particle.xyz +
               (corner.x * u.camera_right.xyz + corner.y * u.camera_up.xyz) * radius_m;
  v_offset = corner;
  v_heat = clamp(a_particle.w, 0.0, 1.0);
  gl_Position = u.view_projection * vec4(world, 1.0);
}
