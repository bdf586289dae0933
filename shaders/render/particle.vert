#version 310 es
// One camera-facing quad per particle (instanced, a 4-vertex strip per instance), and its colour,
// once per particle: a grey puff, brightened (never tinted) by heat. Where the volume is drawn
// the puff takes the smoke's own colour at its place (density and light from the density
// texture, as composite.frag's SmokeColor), so puffs and volume agree; without it, the cool grey
// in full light.
#include "render_bindings.h"
#include "render_common.glsl"

layout(binding = SMOKE_RENDER_TEX_DENSITY) uniform sampler3D density;

layout(location = SMOKE_RENDER_ATTR_PARTICLE) in vec4 a_particle;  // x, y, z (m), heat
out vec2 v_offset;  // -1..1 across the sprite
out vec3 v_color;

void main() {
  vec2 corner = vec2(float(gl_VertexID & 1), float(gl_VertexID >> 1)) * 2.0 - 1.0;
  float radius_m = u.camera_right.w;
  vec3 world = a_particle.xyz +
               (corner.x * u.camera_right.xyz + corner.y * u.camera_up.xyz) * radius_m;
  v_offset = corner;
  float heat = clamp(a_particle.w, 0.0, 1.0);
  vec3 albedo = vec3(u.particle_flags.y);
  float light = 1.0;
  if (u.volume_texture_min_m.w > 0.5) {
    vec3 uvw = (a_particle.xyz - u.volume_texture_min_m.xyz) / u.volume_texture_size_m.xyz;
    vec2 cell = textureLod(density, uvw, 0.0).rg;
    float blackness = 1.0 - exp(-u.thin_smoke.w * max(cell.r, 0.0));
    albedo = mix(u.thin_smoke.rgb, u.dense_smoke.rgb, blackness);
    light = clamp(cell.g, 0.0, 1.0);
  }
  float ambient = u.dense_smoke.w;
  float hot_gain = u.particle_flags.z / u.particle_flags.y;
  v_color = albedo * mix(1.0, hot_gain, heat) * (ambient + (1.0 - ambient) * light);
  gl_Position = u.view_projection * vec4(world, 1.0);
}
