#version 310 es
// The building pass's vertices: the quads of client/render/building_mesh.h (the exposed faces
// of walls, obstacles, floor, ceiling and closed openings), or, with SMOKE_ROOM_LINES, the edges
// of the open openings' boxes, each vertex carrying its material and face (render_bindings.h).
#include "render_bindings.h"
#include "render_common.glsl"

layout(location = SMOKE_RENDER_ATTR_BUILDING) in vec4 a_vertex;
out vec3 v_world_m;
flat out int v_material;
flat out int v_face;

void main() {
  int code = int(a_vertex.w + 0.5);
  v_material = code / 8;
  v_face = code - 8 * (code / 8);
  v_world_m = a_vertex.xyz;
  gl_Position = u.view_projection * vec4(a_vertex.xyz, 1.0);
#ifdef SMOKE_ROOM_LINES
  // An outline lies on the faces of the jambs round it: drawn a hair in front of them.
  gl_Position.z -= 2e-4 * gl_Position.w;
#endif
}
