#pragma once
/// @file
/// Classification of measured points against the robot's padded geometry: the self-filter of
/// monitoring and tracking (Frese, Zube and Frey, Sec. "3D workspace monitoring": sensor data is
/// filtered against the geometric robot model; attached objects count as robot, objects about to
/// be handled are not obstacles).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "safemanip/core/geometry.hpp"
#include "safemanip/core/robot_model.hpp"
#include "safemanip/core/status.hpp"

namespace safemanip {

/// What a point belongs to. When a point lies in several shapes the first of link, attached
/// object, grasp target wins.
enum class PointLabel : std::uint8_t {
  kOther = 0,           ///< Not the robot: an obstacle point or background.
  kRobotLink = 1,       ///< Inside a padded link shape.
  kAttachedObject = 2,  ///< Inside a padded attached object (a grasped box: part of the robot).
  kGraspTarget = 3,     ///< Inside a padded grasp target (an object about to be handled).
};

/// Name of a label, e.g. "grasp target".
const char* toString(PointLabel label) noexcept;

/// A shape the caller does not want counted as obstacle (the box about to be grasped).
struct GraspTarget {
  std::string name;
  Shape shape;
  Eigen::Isometry3d world_T_shape = Eigen::Isometry3d::Identity();  ///< World (root) frame.
  double padding = 0.0;                                             ///< [m]
};

/// Options of the classifier.
struct PointClassifierOptions {
  /// Added to the padding of every link shape and attached object [m] (the sensor noise margin
  /// of the self-filter); >= 0.
  double extra_padding = 0.0;
};

/// Classifies points (world / model root frame) as robot link, attached object, grasp target or
/// other, exactly against the padded shapes: spheres, boxes, cylinders, capsules and convex meshes
/// (half-spaces, with the padding shell tested against the hull triangles). A non-convex
/// triangle mesh is tested as its convex hull, a superset of the mesh: points in its
/// concavities count as robot (the filter may hide an obstacle point there, but never reports a
/// robot point as obstacle).
///
/// Per cycle: setConfiguration() places the shapes (noexcept; allocation only while the number
/// of shapes grows), then classify() labels points (noexcept, no allocation once the output
/// vectors are large enough; const and thread-safe). A point is tested against the robot's
/// bounding box, then the bounding sphere of each link, then the link's shapes.
class RobotPointClassifier {
 public:
  /// Prepares the shapes of `model` (convex hulls of meshes); the model must outlive this object.
  /// @throws InvalidArgumentError for a negative or NaN extra padding, ModelError for a mesh
  /// without vertices.
  explicit RobotPointClassifier(const RobotModel& model,
                                const PointClassifierOptions& options = {});
  ~RobotPointClassifier();
  RobotPointClassifier(RobotPointClassifier&&) noexcept;
  RobotPointClassifier& operator=(RobotPointClassifier&&) noexcept;
  RobotPointClassifier(const RobotPointClassifier&) = delete;
  RobotPointClassifier& operator=(const RobotPointClassifier&) = delete;

  /// Places the link shapes and attached objects for the configuration of `data` (filled by
  /// forwardKinematics). Mesh attached objects use the hull prepared by prepare(), else the box
  /// bounding their vertices.
  /// @return kInvalidInput if `data` is not sized for the model, holds non-finite poses or an
  /// attached object is invalid (link out of range, degenerate shape); the robot's shapes are
  /// then skipped (its points become kOther, grasp targets still count) until the next
  /// successful call, and classify() reports kInvalidInput.
  Status setConfiguration(const KinematicsData& data, const AttachedObjects* attached) noexcept;

  /// Prepares the hulls of mesh attached objects (not real time).
  void prepare(const AttachedObjects& attached);

  /// Replaces the grasp targets (not real time: may allocate).
  /// @throws InvalidArgumentError naming the target for a negative padding, a non-finite pose or
  /// a degenerate shape; ModelError for a mesh without vertices.
  void setGraspTargets(const std::vector<GraspTarget>& targets);
  void clearGraspTargets() noexcept;

  /// Labels `points_world` (world frame [m]); `labels` (and `links`, if given: the link of each
  /// robot point, the carrying link for attached objects, -1 otherwise) are resized to match.
  /// Non-finite points are kOther.
  /// @return kInvalidInput if no configuration has been set successfully (see above).
  Status classify(const std::vector<Eigen::Vector3f>& points_world, std::vector<PointLabel>& labels,
                  std::vector<int>* links = nullptr) const noexcept;

  /// As classify, for points given in a sensor frame placed at `world_T_points`.
  Status classify(const std::vector<Eigen::Vector3f>& points,
                  const Eigen::Isometry3d& world_T_points, std::vector<PointLabel>& labels,
                  std::vector<int>* links = nullptr) const noexcept;

  /// The axis-aligned box (world frame [m]) that holds every padded link shape and attached
  /// object (extra padding included) of the last successful setConfiguration().
  /// @return false (and `lo`, `hi` unchanged) if there is no valid configuration.
  bool robotBounds(Eigen::Vector3d& lo, Eigen::Vector3d& hi) const noexcept;

  /// One point (world frame [m]); `link` receives the link as in classify().
  PointLabel classifyPoint(const Eigen::Vector3d& point_world, int* link = nullptr) const noexcept;

  struct Impl;

 private:
  const RobotModel* model_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace safemanip
