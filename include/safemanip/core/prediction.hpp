#pragma once
/// @file
/// Predicted obstacle footprints over time: what tracking publishes and safety and planning read.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace safemanip {

/// Fastest a person is assumed to walk [m/s]: the approach speed of ISO 13855 that ISO/TS 15066
/// uses for speed and separation monitoring. Free space shrinks, and predicted footprints grow
/// beyond their horizon, at this speed.
constexpr double kMaxHumanSpeed = 1.6;

/// The area a moving obstacle may occupy at one future time, on the floor plane (world x-y).
struct FootprintAt {
  double time = 0.0;                          ///< Absolute time [s]
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< [m]
  /// Position covariance [m^2] of the centre.
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  /// Radius of a disc about `center` that contains the obstacle at this time, the covariance
  /// enlargement included [m]: for consumers that want discs; it encloses the tighter area below.
  double radius = 0.0;
  /// The tighter area, if the producer sets it: the Minkowski sum of the disc of `body_radius`
  /// and the ellipse about `center` with semi-axes `semi_axes` (major, minor; >= 0) [m], the
  /// major axis at `orientation` [rad] from world x. Its area is pi a b + perimeter(a, b) r +
  /// pi r^2 (r = body_radius). A tracker sets semi_axes = k sqrt(eigenvalues of `covariance`),
  /// so that radius = body_radius + semi_axes[0]. All zero (a producer that sets only `radius`):
  /// the area is the disc of `radius`.
  double body_radius = 0.0;
  Eigen::Vector2d semi_axes = Eigen::Vector2d::Zero();
  double orientation = 0.0;
  double height = 0.0;  ///< Height above the floor of the obstacle's top [m].
};

/// One tracked obstacle and its predicted footprints, ordered by time.
struct ObstaclePrediction {
  std::uint64_t track_id = 0;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< Current estimate [m]
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  ///< [m/s]
  std::vector<FootprintAt> footprints;
};

/// Every tracked obstacle at one time.
struct ObstaclePredictions {
  double stamp = 0.0;  ///< Time of the estimate [s]
  std::vector<ObstaclePrediction> obstacles;
};

}  // namespace safemanip
