#version 310 es
// A soft round sprite tinted by heat: cool particles grey, hot ones warm orange. Fragments
// behind the room's surfaces are dropped (the room depth is sampled, not attached, so the pass
// can also write the particles' own depth). Two variants:
//   colour (default): premultiplied RGBA for back-to-front "over" blending;
//   SMOKE_PARTICLE_DEPTH_ONLY: writes only depth, and only where the sprite is substantial, so
//   the depth buffer ends up holding the nearest particle of each pixel.
#include "render_bindings.h"
#include "render_common.glsl"

layout(binding = SMOKE_RENDER_TEX_ROOM_DEPTH) uniform sampler2D room_depth;

in vec2 v_offset;
in float v_heat;
layout(location = 0) out vec4 out_color;

void main() {
  float r2 = dot(v_offset, v_offset);
  if (r2 >= 1.0) discard;
  if (gl_FragCoord.z > texelFetch(room_depth, ivec2(gl_FragCoord.xy), 0).r) discard;
  float falloff = (1.0 - r2) * (1.0 - r2);
  float alpha = u.camera_up.w * falloff;
#ifdef SMOKE_PARTICLE_DEPTH_ONLY
  if (alpha < 0.25 * u.camera_up.w) discard;
  out_color = vec4(0.0);
#else
  vec3 cool = vec3(0.58, 0.58, 0.60);
  vec3 hot = vec3(1.00, 0.52, 0.14);
  vec3 color = mix(cool, hot, v_heat);
  out_color = vec4(color * alpha, alpha);
#endif
}
