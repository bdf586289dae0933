#version 310 es
// The final image: ray-marches the density grid front to back from the eye to the room's
// surface, compositing the particle layer where the ray passes the pixel's nearest particle,
// then the room behind what light is left.
//
// Smoke: extinction sigma = extinction_per_m * density / full_density (the texture's r holds
// density / full_density), so a step of length ds keeps exp(-sigma ds) of the light and adds
// the smoke's own colour: light grey where the soot is thin, near black where it is dense
// (blackness 1 - exp(-darkening * r)), lit by ambient light plus the scene light that reaches
// the sample through the smoke above (the texture's g, client/render/smoke_lighting.h), so a
// thick layer's underside is darker than its top. The march stops once less than 0.4 % of the
// light is left.
#include "render_bindings.h"
#include "render_common.glsl"

layout(binding = SMOKE_RENDER_TEX_ROOM_COLOR) uniform sampler2D room_color;
layout(binding = SMOKE_RENDER_TEX_ROOM_DEPTH) uniform sampler2D room_depth;
layout(binding = SMOKE_RENDER_TEX_PARTICLE_COLOR) uniform sampler2D particle_color;
layout(binding = SMOKE_RENDER_TEX_PARTICLE_DEPTH) uniform sampler2D particle_depth;
layout(binding = SMOKE_RENDER_TEX_DENSITY) uniform sampler3D density;

layout(location = 0) out vec4 out_color;

const float kFar = 1e30;

// Distance along the unit ray `dir` from the eye to the point at window depth `depth`.
float DistanceAt(vec2 ndc, float depth, vec3 dir) {
  return dot(WorldAt(ndc, depth) - u.eye_m.xyz, dir);
}

vec3 SmokeColor(float rho, float light) {
  float blackness = 1.0 - exp(-u.thin_smoke.w * rho);
  float ambient = u.dense_smoke.w;
  return mix(u.thin_smoke.rgb, u.dense_smoke.rgb, blackness) *
         (ambient + (1.0 - ambient) * clamp(light, 0.0, 1.0));
}

void main() {
  ivec2 px = ivec2(gl_FragCoord.xy);
  vec2 ndc = NdcOf(gl_FragCoord.xy);
  vec3 eye = u.eye_m.xyz;
  vec3 dir = RayDirection(ndc);

  vec3 room = texelFetch(room_color, px, 0).rgb;
  float room_d = texelFetch(room_depth, px, 0).r;
  float room_t = room_d < 1.0 ? DistanceAt(ndc, room_d, dir) : kFar;

  vec4 particles = u.particle_flags.x > 0.5 ? texelFetch(particle_color, px, 0) : vec4(0.0);
  float particle_d = texelFetch(particle_depth, px, 0).r;
  float particle_t = particle_d < 1.0 ? DistanceAt(ndc, particle_d, dir) : kFar;
  bool particles_pending = particles.a > 0.0;

  vec3 color = vec3(0.0);
  float transmittance = 1.0;
  if (u.volume_texture_min_m.w > 0.5) {
    // The ray's stretch inside the grid's box (slab test), in front of the room's surface.
    vec3 inv = 1.0 / dir;
    vec3 t_a = (u.volume_clip_min_m.xyz - eye) * inv;
    vec3 t_b = (u.volume_clip_max_m.xyz - eye) * inv;
    vec3 t_lo = min(t_a, t_b);
    vec3 t_hi = max(t_a, t_b);
    float t0 = max(max(max(t_lo.x, t_lo.y), t_lo.z), 0.0);
    float t1 = min(min(min(t_hi.x, t_hi.y), t_hi.z), room_t);
    if (t0 < t1) {
      float steps = min(ceil((t1 - t0) / u.volume_clip_min_m.w), float(SMOKE_RENDER_MAX_STEPS));
      float ds = (t1 - t0) / steps;
      float sigma_scale = u.volume_clip_max_m.w * ds;
      int n = int(steps);
      for (int i = 0; i < n; ++i) {
        float t = t0 + (float(i) + 0.5) * ds;
        if (particles_pending && t > particle_t) {
          color += transmittance * particles.rgb;
          transmittance *= 1.0 - particles.a;
          particles_pending = false;
        }
        vec3 p = eye + dir * t;
        vec3 uvw = (p - u.volume_texture_min_m.xyz) / u.volume_texture_size_m.xyz;
        vec2 cell = texture(density, uvw).rg;
        float rho = max(cell.r, 0.0);
        float keep = exp(-rho * sigma_scale);
        color += transmittance * (1.0 - keep) * SmokeColor(rho, cell.g);
        transmittance *= keep;
        if (transmittance < 0.004) break;
      }
    }
  }
  if (particles_pending) {
    color += transmittance * particles.rgb;
    transmittance *= 1.0 - particles.a;
  }
  color += transmittance * room;
  out_color = vec4(color, 1.0);
}
