#pragma once
/// @file
/// Umbrella header of the safemanip tracking module: optimal assignment for data association
/// and the tracking metrics (CLEAR MOT, IDF1, HOTA).

#include "safemanip/tracking/assignment.hpp"
#include "safemanip/tracking/metrics.hpp"
