# smoke_clock: the one source of time for components that wait or stamp (server/clock/clock.h).
# Depends on Abseil only, so the service and the client libraries may both link it.
add_library(smoke_clock STATIC clock.cc)
target_include_directories(smoke_clock PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(smoke_clock PUBLIC absl::synchronization absl::time PRIVATE smoke_warnings)
