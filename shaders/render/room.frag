#version 310 es
// The building's surfaces, opaque and lit by one directional light plus ambient (the scene
// uniforms carry both and every material's colour, client/render/scene_style.h): each face is
// flat, so the faces of a wall or an obstacle read in 3D by their shade. The floor carries a 1 m
// grid (a 0.5 m one fainter) to judge distances. With SMOKE_ROOM_LINES: the open openings'
// outlines, unlit. Which faces exist and which are culled (the cut-away) is the mesh's and the
// rasteriser's business (back faces culled), not this shader's.
#include "render_bindings.h"
#include "render_common.glsl"

in vec3 v_world_m;
flat in int v_material;
flat in int v_face;
layout(location = 0) out vec4 out_color;

// 1 on a line of the grid of period `period_m` along the coordinates `c` (about a pixel wide,
// anti-aliased), 0 away from it; lines fade out where they would crowd closer than ~6 pixels.
float GridLine(vec2 c, float period_m) {
  vec2 d = abs(fract(c / period_m + 0.5) - 0.5) * period_m;  // metres to the nearest line
  vec2 w = max(fwidth(c), vec2(1e-6));  // metres per pixel
  vec2 on = 1.0 - smoothstep(0.5 * w, 1.5 * w, d);
  on *= clamp(1.0 - (w / period_m - 0.08) * 6.0, 0.0, 1.0);
  return max(on.x, on.y);
}

void main() {
  vec3 albedo = u.materials[v_material].rgb;
#ifdef SMOKE_ROOM_LINES
  out_color = vec4(albedo, 1.0);
#else
  const vec3 kNormal[6] = vec3[6](vec3(-1.0, 0.0, 0.0), vec3(1.0, 0.0, 0.0), vec3(0.0, -1.0, 0.0),
                                  vec3(0.0, 1.0, 0.0), vec3(0.0, 0.0, -1.0), vec3(0.0, 0.0, 1.0));
  float ambient = u.light_toward.w;
  float lit = max(dot(kNormal[v_face], u.light_toward.xyz), 0.0);
  vec3 color = albedo * (ambient + (1.0 - ambient) * lit);
  if (v_material == SMOKE_RENDER_MATERIAL_FLOOR && v_face == 3) {
    float line = max(GridLine(v_world_m.xz, 1.0), 0.4 * GridLine(v_world_m.xz, 0.5));
    color = mix(color, color * 0.62, line);
  }
  out_color = vec4(color, 1.0);
#endif
}
