smoke_add_test(codec_test
  SOURCES
    byte_io_test.cc
    field_codec_test.cc
    frame_codec_test.cc
    grid_codec_test.cc
    particle_codec_test.cc
    particle_kick_test.cc
    particle_subset_test.cc
    stream_level_test.cc
    zstd_block_test.cc
  LIBS smoke_codec smoke_rng PkgConfig::ZSTD)
