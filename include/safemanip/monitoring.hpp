#pragma once
/// @file
/// Umbrella header of the safemanip monitoring module: the joint-state history, per-sensor voxel
/// sets and their fusion, the workspace monitor, extrinsic calibration against the robot model
/// and sensor-placement coverage.

#include "safemanip/monitoring/joint_state_history.hpp"
#include "safemanip/monitoring/sensor_sets.hpp"
#include "safemanip/monitoring/workspace_monitor.hpp"
#include "safemanip/monitoring/calibration.hpp"
#include "safemanip/monitoring/coverage.hpp"
