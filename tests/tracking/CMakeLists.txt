# One test executable for the tracking module.
if(NOT TARGET safemanip::tracking)
  return()
endif()
safemanip_add_test(test_tracking
  SOURCES
    ../common/allocation_counter.cpp
    test_assignment.cpp
    test_footprint_area.cpp
    test_imm.cpp
    test_kalman.cpp
    test_metrics.cpp
    test_obstacle_grid.cpp
    test_tracker.cpp
    test_tracking_eval.cpp
    ${PROJECT_SOURCE_DIR}/benchmarks/tracking/tracking_eval.cpp
  LIBS safemanip::tracking safemanip::sim)
# The evaluation harness (benchmarks/tracking) is compiled in for its smoke test.
target_include_directories(test_tracking PRIVATE "${PROJECT_SOURCE_DIR}/benchmarks")
