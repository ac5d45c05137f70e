# One test executable for the tracking module.
if(NOT TARGET safemanip::tracking)
  return()
endif()
safemanip_add_test(test_tracking
  SOURCES
    allocation_counter.cpp
    test_assignment.cpp
    test_kalman.cpp
    test_metrics.cpp
    test_obstacle_grid.cpp
    test_tracker.cpp
  LIBS safemanip::tracking)
