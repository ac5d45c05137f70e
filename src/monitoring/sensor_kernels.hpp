#pragma once
// Private kernels of the per-sensor voxel sets (not installed): the min-pyramid footprint query,
// the depth-image and laser-scan set computations and their scratch buffers.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "safemanip/core/robot_geometry.hpp"
#include "safemanip/core/sensor_frames.hpp"
#include "safemanip/monitoring/sensor_sets.hpp"

namespace safemanip::detail {

/// Slack of the per-voxel depth comparisons [m]: O and R test value <= far + kDepthSlack and F
/// tests value > far + kDepthSlack, so float rounding can only enlarge O and R and shrink F.
constexpr float kDepthSlack = 1e-5f;

/// A hierarchical min image (a hierarchical z-buffer): level 0 holds one value per pixel, every
/// coarser level the minimum of (up to) 2 x 2 cells of the level below. Works for 1-row images
/// (laser scans) as well.
class MinPyramid {
 public:
  /// Sizes the levels for a width x height image (allocates only when the image grows).
  void resize(int width, int height);
  int width() const noexcept { return width_; }
  int height() const noexcept { return height_; }
  /// Level 0, row-major, width() x height() values; fill it, then call build().
  float* base() noexcept { return data_.data(); }
  const float* base() const noexcept { return data_.data(); }
  /// Computes the coarser levels from level 0.
  void build() noexcept;
  /// Minimum of the whole image.
  float globalMin() const noexcept { return data_[offset_.back()]; }

  /// True if some pixel of the inclusive rectangle [u0, u1] x [v0, v1] (clipped to the image)
  /// holds a value <= threshold, or (conservatively) if some pixel near the rectangle does.
  /// The query starts at the coarsest level on which the rectangle spans at most 2 x 2 cells and
  /// descends at most kRefineLevels levels, only into cells whose minimum is <= threshold and
  /// that straddle the rectangle's border (a cell wholly inside with a minimum <= threshold
  /// answers at once). A straddling cell at the last level answers "yes": its minimum covers a
  /// superset of the rectangle's pixels in it, which only makes O and R larger and F smaller
  /// (conservative). The superset reaches at most 2^(top - kRefineLevels) pixels beyond the
  /// rectangle, i.e. about a quarter of its size; small rectangles (top level <= kRefineLevels)
  /// are answered exactly. The cost is at most 4 + 4 * 4 * kRefineLevels lookups, and near 4
  /// away from depth discontinuities.
  bool anyAtMost(int u0, int v0, int u1, int v1, float threshold) const noexcept;
  static constexpr int kRefineLevels = 2;

 private:
  bool descend(int level, int stop, int cx, int cy, int u0, int v0, int u1, int v1,
               float threshold) const noexcept;
  int width_ = 0, height_ = 0;
  std::vector<float> data_;
  std::vector<std::size_t> offset_;  // start of each level in data_
  std::vector<int> widths_, heights_;
};

/// Scratch of one sensor's set computation (grown on the first frame of each size).
struct SetScratch {
  std::vector<RayClass> classes;     // per ray
  std::vector<std::uint8_t> tested;  // per ray: already run through the self-filter
  MinPyramid all;       // per ray: d - noise(d), range_max - noise(range_max), -inf (invalid)
  MinPyramid obstacle;  // per ray: d - noise(d) for obstacle rays, +inf otherwise
  MinPyramid robot;     // per ray: d - noise(d) for robot rays, +inf otherwise
  // Depth images: projected corner lattice of two z-layers (u, v [pixels], z [m]).
  std::vector<float> layer[2][3];
  // Depth images: per voxel row (j, k), row j + ny k, the range [row_lo, row_hi] of i that the
  // frustum culling keeps (empty if row_lo > row_hi).
  std::vector<int> row_lo, row_hi;
};

/// The value of a ray of class `c` with measurement `d` [m] in the `all` pyramid.
inline float rayValue(RayClass c, double d, double range_max, const RangeNoiseBound& noise) noexcept {
  switch (c) {
    case RayClass::kInvalid:
      return -std::numeric_limits<float>::infinity();
    case RayClass::kNoReturn:
      return static_cast<float>(range_max - noise.at(range_max));
    default:
      return static_cast<float>(d - noise.at(d));
  }
}

/// The voxel sets of a depth image whose pixels are classified in scratch.classes. `out` must be
/// cleared; P bits (with O) of obstacle pixels, O, R, V and F of every voxel are set.
/// @param grid_T_sensor the camera's optical frame in the grid frame.
void depthImageSets(const DepthImage& image, const RangeNoiseBound& noise,
                    const Eigen::Isometry3d& grid_T_sensor, SetScratch& scratch,
                    SensorVoxelSets& out) noexcept;

/// The voxel sets of a laser scan whose beams are classified in scratch.classes: P, O, R, V and,
/// if `slice_free`, F (see PlanarScanFreeSpace). `out` must be cleared.
void laserScanSets(const LaserScan& scan, const RangeNoiseBound& noise,
                   const Eigen::Isometry3d& grid_T_sensor, bool slice_free, SetScratch& scratch,
                   SensorVoxelSets& out) noexcept;

/// Sets P and O of the voxel holding `p_grid` (grid frame [m]), if any.
inline void markPoint(const VoxelGridSpec& grid, const Eigen::Vector3d& p_grid,
                      std::uint8_t* bits) noexcept {
  const Eigen::Vector3d f = (p_grid - grid.origin) / grid.resolution;
  if (!(f.x() >= 0.0 && f.y() >= 0.0 && f.z() >= 0.0)) return;  // also rejects NaN
  const double ix = std::floor(f.x()), iy = std::floor(f.y()), iz = std::floor(f.z());
  if (ix >= grid.size.x() || iy >= grid.size.y() || iz >= grid.size.z()) return;
  const std::size_t idx =
      static_cast<std::size_t>(ix) +
      static_cast<std::size_t>(grid.size.x()) *
          (static_cast<std::size_t>(iy) +
           static_cast<std::size_t>(grid.size.y()) * static_cast<std::size_t>(iz));
  bits[idx] |= static_cast<std::uint8_t>(kSetP | kSetO);
}

/// markRobotVoxels (same flags) visiting only the voxels whose centres lie in the bounding
/// sphere of some padded shape (shape padding + `extra_padding`) of the robot placed by `data`
/// and `attached`. `classifier` must have been configured (setConfiguration) with the same
/// `data` and `attached` and built with extra_padding `extra_padding` [m]; `placed` is scratch
/// (allocates only while the number of shapes grows).
/// @return kInvalidInput (and `out` unchanged) if the classifier has no valid configuration,
///         `data` is not sized for `model` or `extra_padding` is negative or not finite.
Status markRobotVoxelsNear(const RobotPointClassifier& classifier, const RobotModel& model,
                           const KinematicsData& data, const AttachedObjects* attached,
                           double extra_padding, std::vector<PlacedShape>& placed,
                           VoxelObstacleModel& out) noexcept;

}  // namespace safemanip::detail
