# The TSan build's check of tests/sanitizers/tsan_absl_annotations.cc (ctest label `tsan`, run by
# scripts/sanitize.sh tsan): absl primitives on two threads report nothing, a real race does.
if(TARGET smoke_tsan_absl_annotations)
  smoke_add_test(tsan_absl_annotations_test
    SOURCES tsan_absl_annotations_test.cc
    LIBS absl::synchronization absl::time
    LABELS tsan)
endif()
