smoke_add_test(render_test
  SOURCES
    render_program_test.cc
    scene_renderer_test.cc
    view_transform_test.cc
  LIBS smoke_render smoke_gl smoke_shaders smoke_codec PkgConfig::SPNG)
