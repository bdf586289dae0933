# smoke_render: the client's offscreen renderer (SceneRenderer): room, ray-marched density grid
# and particle billboards on a headless EGL + GLES 3.1 context (smoke_gl), shaders from
# shaders/render/ (smoke_shaders), PNG output through smoke_image. See docs/render.md.
add_library(smoke_render STATIC
  gl_object.cc
  render_program.cc
  scene_renderer.cc
  view_transform.cc
)
target_include_directories(smoke_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(smoke_render
  PUBLIC smoke_codec absl::status absl::statusor
  PRIVATE smoke_gl smoke_image smoke_shaders absl::strings absl::str_format smoke_warnings)
