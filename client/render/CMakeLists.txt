# smoke_render: the client's offscreen renderer (SceneRenderer): the building (BuildingMask from
# a room's geometry, its exposed faces lit), a ray-marched, self-shadowed density grid and grey
# particle puffs on a headless EGL + GLES 3.1 context (smoke_gl), shaders from shaders/render/
# (smoke_shaders), PNG output through smoke_image. See docs/render.md.
add_library(smoke_render STATIC
  building_mask.cc
  building_mesh.cc
  camera.cc
  gl_object.cc
  render_program.cc
  scene_renderer.cc
  scene_style.cc
  smoke_lighting.cc
  view_transform.cc
)
target_include_directories(smoke_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(smoke_render
  PUBLIC smoke_codec smoke_proto absl::status absl::statusor absl::strings
  PRIVATE smoke_gl smoke_image smoke_shaders absl::flat_hash_map absl::str_format smoke_warnings)
