#version 310 es
// A small soft grey puff in the colour particle.vert gave it (the smoke's own where the volume
// is drawn, brightened by heat). Fragments behind the building's surfaces are dropped (the room
// depth is sampled, not attached, so the pass can also write the particles' own depth). Two
// variants:
//   colour (default): premultiplied RGBA for back-to-front "over" blending;
//   SMOKE_PARTICLE_DEPTH_ONLY: writes only depth, and only where the puff is substantial, so
//   the depth buffer ends up holding the nearest particle of each pixel.
#include "render_bindings.h"
#include "render_common.glsl"

layout(binding = SMOKE_RENDER_TEX_ROOM_DEPTH) uniform sampler2D room_depth;

in vec2 v_offset;
in vec3 v_color;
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
  out_color = vec4(v_color * alpha, alpha);
#endif
}
