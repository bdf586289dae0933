#version 310 es
// The room's six interior faces, generated from gl_VertexID (SMOKE_RENDER_ROOM_VERTICES
// vertices, no vertex buffer): face f = id / 6 is 0 floor, 1 ceiling, 2 x = 0, 3 x = max,
// 4 z = 0, 5 z = max.
#include "render_bindings.h"
#include "render_common.glsl"

out vec3 v_world_m;
flat out int v_face;

void main() {
  int face = gl_VertexID / 6;
  int corner = gl_VertexID % 6;
  // Two triangles over the unit square: (0,0) (1,0) (1,1), (0,0) (1,1) (0,1).
  vec2 s = vec2(corner == 1 || corner == 2 || corner == 4 ? 1.0 : 0.0,
                corner == 2 || corner == 4 || corner == 5 ? 1.0 : 0.0);
  vec3 p;
  if (face == 0) {
    p = vec3(s.x, 0.0, s.y);
  } else if (face == 1) {
    p = vec3(s.x, 1.0, s.y);
  } else if (face == 2) {
    p = vec3(0.0, s.x, s.y);
  } else if (face == 3) {
    p = vec3(1.0, s.x, s.y);
  } else if (face == 4) {
    p = vec3(s.x, s.y, 0.0);
  } else {
    p = vec3(s.x, s.y, 1.0);
  }
  v_world_m = p * u.room_size_m.xyz;
  v_face = face;
  gl_Position = u.view_projection * vec4(v_world_m, 1.0);
}
