#pragma once
/// @file
/// Extrinsic calibration of a sensor against the robot model (Frese, Zube and Frey, Sec.
/// "Demonstrator": "The extrinsic sensor calibration is performed by registering the acquired
/// 3D point cloud of the manipulator to the robot model").
///
/// The sensor sees parts of the robot at several known configurations. Every measured point,
/// mapped into the mount frame with the current estimate of mount_T_sensor, is associated with
/// the closest point on the surface of the robot's unpadded collision shapes (and attached
/// objects) at that observation's configuration; a robust Gauss-Newton iteration on SE(3)
/// minimises the point-to-surface distances of the points within a gate that shrinks over the
/// iterations. Points off the robot (room, furniture, people) fall outside the gate. Several
/// configurations make the problem well-posed: a single view of a sphere, a plane or a cylinder
/// leaves directions unconstrained, which the result reports.
///
/// Offline: not real time; it allocates and throws on malformed input.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "safemanip/core/geometry.hpp"
#include "safemanip/core/robot_model.hpp"
#include "safemanip/core/sensor_frames.hpp"
#include "safemanip/core/status.hpp"

namespace safemanip {

/// One view of the robot for calibration.
struct CalibrationObservation {
  /// A depth image, point cloud or laser scan in the sensor frame. Its header's mount and
  /// world_T_sensor are ignored (the calibration estimates them).
  SensorFrame frame;
  /// The robot's configuration at the frame's capture time, in the model's joint order.
  Eigen::VectorXd q;
  /// What the robot carried at capture time; it counts as robot surface.
  AttachedObjects attached;
};

/// Robust loss of the point-to-surface residuals.
enum class CalibrationLoss : std::uint8_t {
  kHuber,   ///< Weight 1 within robust_scale, robust_scale / |r| beyond.
  kCauchy,  ///< Weight 1 / (1 + (r / robust_scale)^2).
};

/// Parameters of calibrateSensorExtrinsics. Defaults suit a Kinect-class depth camera that sees
/// the robot at 1 m to 2 m with an initial guess within a few centimetres and degrees.
struct CalibrationOptions {
  /// Decimation: every k-th pixel along u and along v of a depth image, every k-th point of a
  /// cloud, every k-th beam of a scan (>= 1).
  int stride = 4;
  /// At most this many candidate points per observation (a seeded random subset of the points
  /// near the robot at the initial guess); 0: no limit.
  std::size_t max_points_per_observation = 20000;
  /// Seed of that random subset.
  std::uint64_t seed = 1;
  /// Gate of the first iteration [m]: a point counts only if it lies within this distance of
  /// the robot surface. It must exceed the displacement that the initial error causes at the
  /// points' range (translation error + rotation error x range). Points farther than twice this
  /// from the robot at the initial guess are dropped at the start. > 0.
  double initial_gate = 0.15;
  /// The gate shrinks to this [m]: a few times the sensor's noise at the robot's range.
  /// 0 < final_gate <= initial_gate.
  double final_gate = 0.02;
  /// Factor by which the gate shrinks per iteration, in (0, 1].
  double gate_shrink = 0.7;
  /// Robust loss and its scale [m] (> 0), about the noise sigma.
  CalibrationLoss loss = CalibrationLoss::kHuber;
  double robust_scale = 0.005;
  /// Iteration limit (>= 1).
  int max_iterations = 100;
  /// Converged when the final gate is reached and a step moves less than these (>= 0).
  double translation_tolerance = 1e-8;  ///< [m]
  double rotation_tolerance = 1e-8;     ///< [rad]
  /// Trust region: a step is scaled down to at most these (> 0).
  double max_step_translation = 0.05;  ///< [m]
  double max_step_rotation = 0.05;     ///< [rad]
  /// Fewer inliers than this give Status::kNoSolution (>= 6).
  std::size_t min_inliers = 100;
  /// A direction of the normal equations (rotations scaled by the points' spread, so that both
  /// kinds are in metres) whose eigenvalue is below this fraction of the largest counts as
  /// unconstrained: it is left at the initial guess and the result is kApproximate. In (0, 1).
  double degeneracy_threshold = 1e-6;
};

/// Outcome of a calibration.
struct CalibrationResult {
  /// kSuccess: converged and every direction constrained. kApproximate: a result, but an
  /// unconstrained direction (kept at the initial guess) or the iteration limit (see message).
  /// kNoSolution: too few inliers; mount_T_sensor is the initial guess.
  Status status = Status::kNoSolution;
  /// Why the status is not kSuccess (empty on success).
  std::string message;
  /// The estimate: the sensor's pose in its mount frame (the mount link, or the model root).
  Eigen::Isometry3d mount_T_sensor = Eigen::Isometry3d::Identity();
  /// RMS point-to-surface distance of the inliers at the estimate [m].
  double rms_residual = std::numeric_limits<double>::quiet_NaN();
  /// Valid points after decimation that were near the robot at the initial guess (candidates).
  std::size_t points_used = 0;
  /// Candidates within the final gate at the estimate.
  std::size_t inliers = 0;
  /// Inliers per observation, in observation order.
  std::vector<std::size_t> inliers_per_observation;
  /// Gauss-Newton iterations run.
  int iterations = 0;
  /// The correction from the initial guess to the estimate: translation [m] and rotation
  /// angle [rad].
  double correction_translation = 0.0;
  double correction_rotation = 0.0;
  /// Smallest over largest eigenvalue of the scaled normal equations at the estimate (1: all
  /// directions equally constrained, 0: a direction unconstrained). Measurement noise raises it
  /// above what the geometry alone gives (noise-free views of the demonstrator's arm that gave
  /// 1e-4 gave 7e-3 with Kinect noise), so a small but non-zero value is no proof of a good
  /// estimate: use views of the robot in several configurations.
  double conditioning = 0.0;
};

/// Closest point on the surface of a shape, in the shape's frame.
struct SurfacePoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   ///< On the surface [m].
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ(); ///< Unit outward normal there.
  /// Signed distance of the query point from the surface [m], negative inside (for meshes:
  /// behind the closest triangle's outward side).
  double signed_distance = 0.0;
};

/// The closest point on the surface of `shape` to `point` (both in the shape's frame): exact for
/// spheres, boxes, cylinders and capsules, brute force over the triangles for meshes. Where the
/// closest point is an edge or a vertex the normal is the direction from it to the query point.
/// An empty mesh gives an infinite distance.
SurfacePoint closestSurfacePoint(const Shape& shape, const Eigen::Vector3d& point) noexcept;

/// Estimates mount_T_sensor by registering the sensor's points on the robot to the robot model.
/// @param model the robot; its unpadded collision shapes are the surface.
/// @param initial the mount (link name, or empty for the model's root frame) and the initial
///   guess of mount_T_sensor.
/// @param observations one or more views at different configurations.
/// @throws InvalidArgumentError for invalid options (naming the option and value), no
///   observations, a configuration of the wrong size or with NaN (naming the observation and
///   joint), a malformed frame (checkFrame fails; naming the observation and the reason) or a
///   non-rigid initial guess; UnknownNameError for a mount link the model does not have.
CalibrationResult calibrateSensorExtrinsics(const RobotModel& model, const SensorMount& initial,
                                            const std::vector<CalibrationObservation>& observations,
                                            const CalibrationOptions& options = {});

}  // namespace safemanip
