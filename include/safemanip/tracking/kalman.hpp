#pragma once
/// @file
/// Constant-velocity Kalman filter on the ground plane: state (x, y, vx, vy) in the world frame,
/// white-acceleration process noise, position measurements.

#include <Eigen/Core>

#include "safemanip/core/status.hpp"

namespace safemanip {

/// State of a constant-velocity filter at one time.
struct CvState {
  double stamp = 0.0;                                      ///< Time of the estimate [s]
  Eigen::Vector4d x = Eigen::Vector4d::Zero();             ///< (x [m], y [m], vx [m/s], vy [m/s])
  Eigen::Matrix4d P = Eigen::Matrix4d::Identity();         ///< Covariance [m^2, m^2/s, m^2/s^2]

  Eigen::Vector2d position() const noexcept { return x.head<2>(); }
  Eigen::Vector2d velocity() const noexcept { return x.tail<2>(); }
  Eigen::Matrix2d positionCovariance() const noexcept { return P.topLeftCorner<2, 2>(); }
  Eigen::Matrix2d velocityCovariance() const noexcept { return P.bottomRightCorner<2, 2>(); }
};

/// Innovation of a position measurement against a predicted state.
struct CvInnovation {
  Eigen::Vector2d y = Eigen::Vector2d::Zero();  ///< z - H x [m]
  Eigen::Matrix2d S = Eigen::Matrix2d::Identity();  ///< H P H^T + R [m^2]
  double mahalanobis2 = 0.0;  ///< y^T S^-1 y (chi-square with 2 degrees of freedom under H0)
};

/// The constant-velocity model with continuous white-noise acceleration of power spectral
/// density q [m^2/s^3] per axis (Bar-Shalom, Li and Kirubarajan, "Estimation with Applications
/// to Tracking and Navigation", Sec. 6.2.2): over a step dt, per axis
///   F = [1 dt; 0 1],  Q = q [dt^3/3  dt^2/2; dt^2/2  dt].
/// Measurements are the position, z = H x + w with H = [I 0] and w ~ N(0, R).
/// All functions are noexcept, allocation-free, and return kInvalidInput (state unchanged) for
/// non-finite input.
class ConstantVelocityKalman {
 public:
  /// @param q acceleration noise density [m^2/s^3], >= 0 (a person's: about 0.5 to 2).
  explicit ConstantVelocityKalman(double q = 1.0) noexcept : q_(q) {}

  double accelerationNoise() const noexcept { return q_; }
  void setAccelerationNoise(double q) noexcept { q_ = q; }

  /// A state at `stamp` at position `z` with position covariance R and velocity covariance
  /// sigma_v^2 I (velocity zero).
  static CvState initialize(double stamp, const Eigen::Vector2d& z, const Eigen::Matrix2d& R,
                            double sigma_v) noexcept;

  /// Predicts `in` to time `stamp` into `out` (in and out may alias). A negative step (stamp
  /// before in.stamp) moves the mean backwards along the velocity and leaves the covariance
  /// unchanged (retrodiction is not covariance-consistent; the tracker uses it only to explain
  /// late hypotheses, never to update).
  Status predict(const CvState& in, double stamp, CvState& out) const noexcept;

  /// Innovation of measurement z with noise R against `predicted`.
  static Status innovation(const CvState& predicted, const Eigen::Vector2d& z,
                           const Eigen::Matrix2d& R, CvInnovation& out) noexcept;

  /// Kalman update of `state` (already predicted to the measurement time) with z, R; the
  /// covariance in Joseph form (stays symmetric positive semi-definite).
  static Status update(CvState& state, const Eigen::Vector2d& z, const Eigen::Matrix2d& R) noexcept;

  /// Process noise of one step dt >= 0 [s].
  Eigen::Matrix4d processNoise(double dt) const noexcept;
  /// Transition of one step dt [s].
  static Eigen::Matrix4d transition(double dt) noexcept;

  /// Moving test on a state: the statistic T = v^T P_vv^-1 v, chi-square with 2 degrees of
  /// freedom if the true velocity is zero. NaN for a singular velocity covariance.
  static double velocityStatistic(const CvState& state) noexcept;

 private:
  double q_;
};

/// Quantile of the chi-square distribution with 2 degrees of freedom: -2 ln(1 - p), p in [0, 1).
double chiSquare2Quantile(double p) noexcept;

}  // namespace safemanip
