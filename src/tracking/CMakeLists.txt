safemanip_add_module(tracking
  SOURCES
    assignment.cpp
    metrics.cpp
  MODULES core collision)
