// Declarations shared by the render shaders (after render_bindings.h, which sets the float
// precision): sampler precision, the scene uniform block, and the conversions between window
// depth and points along a pixel's view ray.
precision highp sampler2D;
precision highp sampler3D;

layout(std140, binding = SMOKE_RENDER_UBO_SCENE) uniform SceneBlock { SceneUniforms u; };

// Normalised device x and y of a window position (pixel centres at + 0.5).
vec2 NdcOf(vec2 frag_xy) { return frag_xy * u.viewport.zw * 2.0 - 1.0; }

// The room-frame point at window depth `depth` (0 near, 1 far) under pixel `ndc`.
vec3 WorldAt(vec2 ndc, float depth) {
  vec4 p = u.inverse_view_projection * vec4(ndc, depth * 2.0 - 1.0, 1.0);
  return p.xyz / p.w;
}

// Unit direction of the view ray through `ndc`.
vec3 RayDirection(vec2 ndc) { return normalize(WorldAt(ndc, 1.0) - u.eye_m.xyz); }
