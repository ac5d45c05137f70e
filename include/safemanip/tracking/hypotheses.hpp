#pragma once
/// @file
/// Object hypotheses of the 2.5D obstacle grid (Frese, Zube and Frey, Sec. "Obstacle tracking
/// and prediction": connected components of adjacent obstacle cells, annotated with per-sensor
/// point densities and the height above ground where a 3D sensor measured it).

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

namespace safemanip {

/// Most sensors one obstacle grid (and one tracker) can integrate; the per-sensor features are
/// fixed-size arrays so that hypotheses and tracks never allocate.
inline constexpr int kMaxTrackingSensors = 8;

/// What a tracking sensor measures. Laser scans are 2D (no height); depth images and point clouds
/// are 3D (they measure the obstacle's top, where they see it).
enum class TrackingSensorKind : std::uint8_t {
  kLaser2D = 0,       ///< A planar laser scanner (LaserScan frames).
  kDepthCamera = 1,   ///< A depth camera (DepthImage frames).
  kPointCloud3D = 2,  ///< A 3D scanner or any source of PointCloud frames.
};

/// Name of a sensor kind, e.g. "laser 2d".
const char* toString(TrackingSensorKind kind) noexcept;

/// True for the kinds that measure heights (depth cameras and 3D point clouds).
constexpr bool is3D(TrackingSensorKind kind) noexcept {
  return kind != TrackingSensorKind::kLaser2D;
}

/// Per-sensor features of a hypothesis or a track. NaN marks "not measured by this sensor".
struct SensorFeatures {
  /// Range-normalised point density of the sensor over the object's cells: the mean over the
  /// object's cells of sum_points (range / 1 m)^e, with e = 1 for 2D lasers (the beam spacing
  /// grows linearly with range) and e = 2 for 3D sensors (the pixel footprint grows with the
  /// square of the range) [points per cell at 1 m]. Independent of the distance to the sensor,
  /// so it describes the object's surface as that sensor sees it. NaN if not measured.
  std::array<float, kMaxTrackingSensors> density;

  SensorFeatures() noexcept { density.fill(std::numeric_limits<float>::quiet_NaN()); }

  bool measured(int sensor) const noexcept {
    return std::isfinite(density[static_cast<std::size_t>(sensor)]);
  }
};

/// One object hypothesis: a connected component of the obstacle cells that one sensor's frame
/// produced (world frame, ground plane).
struct Hypothesis {
  /// Mean of the component's obstacle points projected onto the floor, corrected for the
  /// sensor's surface bias (see TrackingSensor::centroid_offset) [m, world x-y].
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  /// Mean of the points before the bias correction [m, world x-y].
  Eigen::Vector2d raw_centroid = Eigen::Vector2d::Zero();
  /// Axis-aligned bounds of the component's cells [m, world x-y].
  Eigen::Vector2d min_corner = Eigen::Vector2d::Zero();
  Eigen::Vector2d max_corner = Eigen::Vector2d::Zero();
  /// Largest distance from `centroid` to a corner of any of the component's cells [m]: the
  /// disc about the centroid with this radius covers every cell.
  double radius = 0.0;
  int cells = 0;       ///< Obstacle cells of the producing sensor in the component.
  int points = 0;      ///< Obstacle points of the producing sensor in the component.
  int sensor = -1;     ///< Index of the producing sensor (grid / tracker order).
  double stamp = 0.0;  ///< Capture time of the producing frame [s].
  /// Per-sensor densities over the component's cells: the producing sensor's, and those of
  /// other sensors whose layers are recent (within ObstacleGridOptions::fusion_window).
  SensorFeatures features;
  /// Height of the highest obstacle point above the floor over the component's cells, from 3D
  /// sensors (the producing one or recent other layers) [m]; NaN if no 3D sensor measured it.
  double height = std::numeric_limits<double>::quiet_NaN();
  /// Clusters of the frame grouped into this person-level hypothesis (Tracker, see
  /// TrackerOptions::group_person_parts): 1 for a single component, 2 for a leg pair, more for
  /// a torso blob with the leg clusters it stands on.
  int parts = 1;

  bool hasHeight() const noexcept { return std::isfinite(height); }
};

}  // namespace safemanip
