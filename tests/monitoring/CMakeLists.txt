# One test executable for the monitoring module; the simulator provides frames with ground truth.
if(NOT TARGET safemanip::monitoring)
  return()
endif()
safemanip_add_test(test_monitoring
  SOURCES
    test_joint_state_history.cpp
    test_sensor_sets.cpp
    test_fusion.cpp
    test_workspace_monitor.cpp
    test_calibration.cpp
    test_coverage.cpp
    test_conservative.cpp
  LIBS safemanip::monitoring safemanip::sim octomap)
