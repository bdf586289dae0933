smoke_add_test(render_test
  SOURCES
    building_mask_test.cc
    camera_test.cc
    render_program_test.cc
    scene_renderer_test.cc
    smoke_lighting_test.cc
    view_transform_test.cc
  LIBS smoke_render smoke_gl smoke_shaders smoke_codec smoke_proto PkgConfig::SPNG)
