# One test executable for the tracking module.
if(NOT TARGET safemanip::tracking)
  return()
endif()
safemanip_add_test(test_tracking
  SOURCES
    allocation_counter.cpp
    test_assignment.cpp
    test_metrics.cpp
  LIBS safemanip::tracking)
