# smoke_rng: header-only counter-based random numbers and the turbulent kick, shared by the
# simulation (server/sim) and the wire codec (codec/), which predicts the kick in particle deltas.
add_library(smoke_rng INTERFACE)
target_include_directories(smoke_rng INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_features(smoke_rng INTERFACE cxx_std_20)
