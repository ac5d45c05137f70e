safemanip_add_module(tracking
  SOURCES
    assignment.cpp
    footprint_area.cpp
    imm.cpp
    kalman.cpp
    metrics.cpp
    obstacle_grid.cpp
    tracker.cpp
  MODULES core collision)
