# smoke_shaders: the GLSL ES sources under sim/ (GPU solver) and render/ (client renderer),
# embedded into the binary at build time so that nothing reads shader files at run time. Each
# file is kept byte for byte under its path relative to this folder ("sim/particle_update.comp");
# see embedded_shaders.h.
set(SMOKE_SHADER_FILES
  sim/sim_bindings.h
  sim/sim_common.glsl
  sim/counter_rng.glsl
  sim/grid_clear.comp
  sim/grid_splat.comp
  sim/particle_update.comp
  sim/compact_scan.comp
  sim/compact_block_sums.comp
  sim/compact_scatter.comp
  sim/density_gather.comp
  sim/rng_hash.comp
  sim/emit.comp
  render/render_bindings.h
  render/render_common.glsl
  render/room.vert
  render/room.frag
  render/particle.vert
  render/particle.frag
  render/composite.vert
  render/composite.frag
)
set(_inputs "")
foreach(f IN LISTS SMOKE_SHADER_FILES)
  list(APPEND _inputs "${CMAKE_CURRENT_SOURCE_DIR}/${f}")
endforeach()
set(_generated "${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders_data.cc")
add_custom_command(
  OUTPUT "${_generated}"
  COMMAND ${CMAKE_COMMAND} "-DROOT=${CMAKE_CURRENT_SOURCE_DIR}" "-DFILES=${SMOKE_SHADER_FILES}"
          "-DOUTPUT=${_generated}" -P "${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_files.cmake"
  DEPENDS ${_inputs} "${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_files.cmake"
  COMMENT "Embedding shaders"
  VERBATIM)

add_library(smoke_shaders STATIC embedded_shaders.cc "${_generated}")
target_include_directories(smoke_shaders PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(smoke_shaders PUBLIC absl::strings absl::status absl::statusor absl::span
  PRIVATE smoke_warnings)
