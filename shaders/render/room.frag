#version 310 es
// The room's faces, lightly shaded for context: a beige floor with a 1 m grid (a 0.5 m one
// fainter), light grey walls with a line at every metre of height, a lighter ceiling. A face
// seen from outside the room is not drawn, so a camera outside looks in through the near walls
// (a cutaway), and one inside sees every wall.
#include "render_bindings.h"
#include "render_common.glsl"

in vec3 v_world_m;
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

float HeightLine(float y_m) {
  float d = abs(fract(y_m + 0.5) - 0.5);
  float w = max(fwidth(y_m), 1e-6);
  return (1.0 - smoothstep(0.5 * w, 1.5 * w, d)) * clamp(1.0 - (w - 0.08) * 6.0, 0.0, 1.0);
}

void main() {
  const vec3 kInward[6] = vec3[6](vec3(0.0, 1.0, 0.0), vec3(0.0, -1.0, 0.0), vec3(1.0, 0.0, 0.0),
                                  vec3(-1.0, 0.0, 0.0), vec3(0.0, 0.0, 1.0), vec3(0.0, 0.0, -1.0));
  vec3 inward = kInward[v_face];
  if (dot(u.eye_m.xyz - v_world_m, inward) < 0.0) discard;  // seen from outside
  vec3 color;
  if (v_face == 0) {
    vec3 floor_color = vec3(0.74, 0.71, 0.66);
    float line = max(GridLine(v_world_m.xz, 1.0), 0.4 * GridLine(v_world_m.xz, 0.5));
    color = mix(floor_color, vec3(0.46, 0.44, 0.41), line);
  } else if (v_face == 1) {
    color = vec3(0.86, 0.86, 0.86);
  } else {
    float shade = v_face < 4 ? 0.93 : 0.85;  // x walls and z walls told apart
    color = mix(vec3(0.80, 0.82, 0.85) * shade, vec3(0.58, 0.60, 0.63),
                0.7 * HeightLine(v_world_m.y));
  }
  out_color = vec4(color, 1.0);
}
