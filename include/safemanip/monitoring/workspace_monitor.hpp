#pragma once
/// @file
/// Multi-sensor workspace monitoring (Frese, Zube and Frey, Sec. "3D workspace monitoring"):
/// timestamped frames of several sensors in, an immutable, labelled obstacle model of the robot's
/// surroundings out, with per-sensor health and the minimum robot-obstacle distance.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "safemanip/collision/distance_result.hpp"
#include "safemanip/collision/voxel_distance.hpp"
#include "safemanip/collision/voxel_obstacle_model.hpp"
#include "safemanip/core/robot_model.hpp"
#include "safemanip/core/sensor_frames.hpp"
#include "safemanip/core/status.hpp"
#include "safemanip/monitoring/joint_state_history.hpp"
#include "safemanip/monitoring/sensor_sets.hpp"

namespace safemanip {

/// One sensor the monitor fuses.
struct MonitoredSensor {
  std::string id;  ///< Must match SensorHeader::sensor_id of its frames.
  SensorProcessingOptions processing;
  /// A sensor whose newest frame is older than this at fusion time is stale: it contributes no
  /// free space [s] (its obstacles still count), > 0.
  double staleness_limit = 0.1;
};

/// Parameters of the monitor.
struct WorkspaceMonitorOptions {
  /// The monitored volume: a box in the platform's base frame (the model root for a robot
  /// without a planar base) [m]. By default 4 m x 4 m x 2.5 m from 5 cm above the floor: the
  /// floor the platform stands on is not an obstacle, and obstacles lower than that are left to
  /// the 2D laser scanners' protective fields and to tracking.
  Eigen::Vector3d volume_center = Eigen::Vector3d(0.0, 0.0, 1.30);
  Eigen::Vector3d volume_extent = Eigen::Vector3d(4.0, 4.0, 2.5);
  double resolution = 0.05;  ///< Voxel edge [m]
  FusionOptions fusion;
  /// Snapshot buffers in the pool (readers may hold num_buffers - 1 snapshots while the next
  /// update runs), >= 2.
  std::size_t num_buffers = 4;
  std::size_t history_capacity = 512;  ///< Joint-state samples kept
  double history_tolerance = 1e-3;     ///< See JointStateHistory [s]
  /// Threads for the per-sensor processing (1: the calling thread only), >= 1.
  int threads = 1;
  /// Distances are exact up to this far from the robot's bounding box [m] (the distance fields
  /// are built over that box only), > 0.
  double distance_range = 1.5;
};

/// Health of one sensor in one snapshot.
struct SensorHealth {
  std::string id;
  bool used = false;     ///< A frame of this sensor was fused.
  bool stale = false;    ///< Its newest frame exceeded the staleness limit (no free space).
  bool corrupt = false;  ///< Its newest frame was rejected (no free space until a good one).
  double stamp = 0.0;    ///< Capture time of the fused frame [s] (NaN if none).
  Status last_status = Status::kSuccess;  ///< Of the newest addFrame() for this sensor.
  std::uint64_t frames_accepted = 0;
  std::uint64_t frames_rejected = 0;
  SensorFrameStats stats;  ///< Of the fused frame.
};

/// The result of one monitoring cycle.
struct MonitorSnapshot {
  /// The labelled voxels; the grid's frame is the platform's base frame at `stamp`.
  std::shared_ptr<const VoxelObstacleModel> model;
  /// The base's pose in the world (odometry) frame at `stamp`.
  Eigen::Isometry3d world_T_base = Eigen::Isometry3d::Identity();
  /// The robot's configuration at `stamp` (the newest fused frame's capture time).
  Eigen::VectorXd configuration;
  double stamp = 0.0;
  std::uint64_t sequence = 0;
  std::vector<SensorHealth> sensors;  ///< One per configured sensor, in configuration order.
  double unknown_fraction = 0.0;       ///< Unknown voxels / all voxels.
  double robot_shadow_fraction = 0.0;  ///< Unknown voxels in the robot's own shadow / all voxels.
  Status status = Status::kNoSolution;
};

/// Distances from the robot to a snapshot, per link with nearest points (base frame of the
/// snapshot). Both are lower bounds of the true distances (see RobotVoxelDistance) and exact
/// only within WorkspaceMonitorOptions::distance_range of the robot (beyond it they are at most
/// that range).
struct MonitorDistance {
  /// To the obstacle voxels: occupied and occluded (UnknownSpace::kFreeLessConservative; space
  /// outside the monitored volume does not count).
  RobotDistanceResult obstacles;
  /// To obstacle voxels and unknown space outside the robot's own shadow, the space outside
  /// the monitored volume included (UnknownSpace::kObstacleOutsideRobotShadow): the speed
  /// supervisor bounds how close this may come.
  RobotDistanceResult including_unknown;
  std::uint64_t sequence = 0;  ///< Of the snapshot the distances are for.
};

/// Fuses the frames of several sensors into labelled voxel obstacle models.
///
/// Per cycle: pushJointState() as joint states arrive, addFrame() as frames arrive (it checks
/// and stores the frame; nothing heavy), update() to fuse the newest frame of every sensor at
/// the newest frame's capture time. The real-time calls are noexcept, report a Status and do
/// not allocate after the first frames of each size.
class WorkspaceMonitor {
 public:
  /// @throws InvalidArgumentError naming the value for an empty or duplicate sensor id, invalid
  /// options or grid.
  WorkspaceMonitor(std::shared_ptr<const RobotModel> model, std::vector<MonitoredSensor> sensors,
                   const WorkspaceMonitorOptions& options = {});
  ~WorkspaceMonitor();
  WorkspaceMonitor(const WorkspaceMonitor&) = delete;
  WorkspaceMonitor& operator=(const WorkspaceMonitor&) = delete;

  const RobotModel& model() const noexcept;
  /// The monitoring grid in the base frame.
  const VoxelGridSpec& grid() const noexcept;
  const std::vector<MonitoredSensor>& sensors() const noexcept;

  /// Appends a joint-state sample (full configuration, planar base from odometry included).
  /// @return see JointStateHistory::push.
  Status pushJointState(double stamp, const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;

  /// The objects the robot carries from now on (they count as robot). Not real time.
  void setAttachedObjects(const AttachedObjects& attached);
  /// Objects about to be grasped (world frame): their points are not obstacles. Not real time.
  void setGraspTargets(const std::vector<GraspTarget>& targets);

  /// Checks and stores a frame as its sensor's newest.
  /// @return kInvalidInput for an unknown sensor id or a frame checkFrame() rejects (the sensor
  ///         is marked corrupt); kStaleInput for a frame not newer than the sensor's newest or
  ///         outside the joint-state history (nothing stored); kSuccess.
  Status addFrame(const SensorFrame& frame) noexcept;

  /// Fuses the newest frame of every sensor at the newest frame's capture time into a snapshot
  /// from the pool. `out` is reused across calls (its vectors keep their capacity).
  /// @return kNoSolution if no frame has been stored yet or every pool buffer is held by readers;
  ///         kStaleInput if the joint state at the fusion time is not in the history; kSuccess.
  Status update(MonitorSnapshot& out) noexcept;

  /// Distances of the robot at `snapshot`'s configuration (with the attached objects) to it.
  /// The distance fields are built once per snapshot; later calls for the same snapshot only
  /// query them. update() and distance() may run concurrently in two threads; neither may run
  /// concurrently with itself.
  /// @return kInvalidInput for a snapshot without a model or configuration; kSuccess.
  Status distance(const MonitorSnapshot& snapshot, MonitorDistance& out) noexcept;

  /// The class of every ray of each sensor's last fused frame (for pictures and tests).
  const std::vector<RayClass>& lastRayClasses(std::size_t sensor) const;

  /// The sets each sensor contributed to the last update (for pictures, coverage and tests).
  const SensorVoxelSets& lastSensorSets(std::size_t sensor) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// The configuration `q` with the planar-base joints set to zero: the robot in its base frame.
Eigen::VectorXd baseFrameConfiguration(const RobotModel& model,
                                       const Eigen::Ref<const Eigen::VectorXd>& q);

/// The base's pose in the world frame for configuration `q` (identity without a planar base).
Eigen::Isometry3d worldTBase(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q);

}  // namespace safemanip
