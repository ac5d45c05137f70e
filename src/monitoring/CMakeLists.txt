safemanip_add_module(monitoring
  SOURCES
    joint_state_history.cpp
    sensor_processor.cpp
    depth_image_sets.cpp
    laser_scan_sets.cpp
    fusion.cpp
    workspace_monitor.cpp
    calibration.cpp
    coverage.cpp
  MODULES core collision
  PUBLIC_LIBS octomap
  FIND_DEPENDENCIES "octomap")
