#pragma once
/// @file
/// Umbrella header of the safemanip tracking module: the 2.5D multi-sensor obstacle grid and its
/// hypotheses, constant-velocity Kalman tracks with predictions, optimal assignment for data
/// association and the tracking metrics (CLEAR MOT, IDF1, HOTA).

#include "safemanip/tracking/assignment.hpp"
#include "safemanip/tracking/footprint_area.hpp"
#include "safemanip/tracking/hypotheses.hpp"
#include "safemanip/tracking/imm.hpp"
#include "safemanip/tracking/kalman.hpp"
#include "safemanip/tracking/metrics.hpp"
#include "safemanip/tracking/obstacle_grid.hpp"
#include "safemanip/tracking/tracker.hpp"
