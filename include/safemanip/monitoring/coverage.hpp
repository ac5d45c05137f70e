#pragma once
/// @file
/// Sensor-placement coverage: how much of the monitored volume a set of sensors sees over a set
/// of robot configurations (Frese, Zube and Frey chose their sensor poses "by a 3D simulation of
/// the covered space"; this is that simulation's bookkeeping).
///
/// For every configuration the caller computes each sensor's voxel sets (SensorVoxelSets, e.g.
/// SensorProcessor::process of a frame rendered for that configuration) and adds them together;
/// the accumulator classifies every voxel of the monitoring grid for that configuration as
///  - seen: in some sensor's F_i (certified free),
///  - robot-occluded: in no F_i but in some R_i (the robot, or what it carries, hides it),
///  - obstacle-occluded: in no F_i or R_i but in some O_i (a scene object hides it),
///  - never seen: in none of them (outside every field of view or range, or behind invalid rays),
/// and counts the classes per voxel over the configurations. Fractions, per-voxel counts, an SVG
/// picture with one slice per height and an OctoMap .bt export come out.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "safemanip/collision/voxel_obstacle_model.hpp"  // VoxelGridSpec
#include "safemanip/core/status.hpp"
#include "safemanip/monitoring/sensor_sets.hpp"

namespace octomap {
class OcTree;
}  // namespace octomap

namespace safemanip {

/// What one voxel was in one configuration (see the file comment), in order of precedence.
enum class CoverageClass : std::uint8_t {
  kSeen = 0,
  kRobotOccluded = 1,
  kObstacleOccluded = 2,
  kNeverSeen = 3,
};
/// Number of CoverageClass values.
constexpr std::size_t kNumCoverageClasses = 4;

/// Name of a class, e.g. "robot_occluded".
const char* toString(CoverageClass c) noexcept;

/// Coverage figures over a set of voxels (the whole grid or a region of interest).
struct CoverageFractions {
  std::size_t num_voxels = 0;          ///< Voxels in the region.
  std::size_t num_configurations = 0;  ///< Configurations added.
  /// Mean over configurations of the fraction of the region's voxels in each class (indexed by
  /// CoverageClass; the four sum to 1 when the region and the set of configurations are not
  /// empty, and are 0 otherwise).
  double mean[kNumCoverageClasses] = {0.0, 0.0, 0.0, 0.0};
  /// Fraction of the region's voxels seen in every configuration.
  double seen_always = 0.0;
  /// Fraction of the region's voxels seen in no configuration.
  double seen_never = 0.0;

  double seen() const noexcept { return mean[0]; }
  double robotOccluded() const noexcept { return mean[1]; }
  double obstacleOccluded() const noexcept { return mean[2]; }
  double neverSeen() const noexcept { return mean[3]; }
};

/// Options of the SVG slice picture.
struct CoverageSvgOptions {
  /// Heights of the slices, grid frame [m]: each slice is the layer of voxels containing it
  /// (heights outside the grid are rejected).
  std::vector<double> heights;
  double cell_pixels = 6.0;  ///< Edge of one voxel in the picture [px], > 0.
  std::string title;         ///< Written above the slices (escaped).
};

/// Accumulates coverage per voxel over robot configurations.
///
/// Colours of the SVG slices: each cell shows the voxel's most frequent class (ties go to the
/// less covered class: never seen over obstacle-occluded over robot-occluded over seen) in
/// green (seen), rose (robot-occluded), orange (obstacle-occluded) or dark grey (never seen),
/// with an opacity of that class's share of the configurations.
///
/// Encoding of the .bt export (toOcTree, writeBinary): a binary OctoMap keeps only occupied and
/// free leaves, so a voxel seen in at least `min_seen_fraction` of the configurations (and in at
/// least one) becomes a free leaf and every other voxel of the grid an occupied leaf: in octovis
/// the occupied voxels are the space the sensors do not cover reliably (never seen, or occluded by
/// the robot or by obstacles). Each leaf sits at its voxel's centre; with a grid origin that is a
/// multiple of the resolution (VoxelGridSpec::around) the OctoMap voxels are exactly the grid's
/// voxels.
class CoverageAccumulator {
 public:
  /// @throws InvalidArgumentError (see VoxelGridSpec::validate).
  explicit CoverageAccumulator(const VoxelGridSpec& grid);

  const VoxelGridSpec& grid() const noexcept { return grid_; }
  std::size_t numVoxels() const noexcept { return grid_.numVoxels(); }
  std::size_t numConfigurations() const noexcept { return num_configurations_; }

  /// Adds one configuration as seen by `sensors` (one entry per sensor, nullptr entries are
  /// skipped; a sensor whose sets have contributes_free_space == false contributes no F).
  /// Does not allocate.
  /// @return kInvalidInput (and adds nothing) if some sets are on another grid; kSuccess.
  Status addConfiguration(const std::vector<const SensorVoxelSets*>& sensors) noexcept;

  /// Forgets every configuration.
  void clear() noexcept;

  /// How often voxel `linear` (linear index of the grid) was in class `c`; 0 outside the grid.
  std::uint32_t count(CoverageClass c, std::size_t linear) const noexcept;
  /// The counts of class `c` for every voxel, by linear index.
  const std::vector<std::uint32_t>& counts(CoverageClass c) const noexcept {
    return counts_[static_cast<std::size_t>(c)];
  }

  /// Figures over the whole grid.
  CoverageFractions fractions() const noexcept;
  /// Figures over the voxels whose centres lie in `box` (grid frame [m]).
  CoverageFractions fractionsInBox(const Eigen::AlignedBox3d& box) const noexcept;
  /// Figures over the voxels whose centres lie within `radius` [m] of `center` (grid frame [m]),
  /// e.g. the arm's reach around its shoulder.
  CoverageFractions fractionsInSphere(const Eigen::Vector3d& center, double radius) const noexcept;
  /// Figures over the voxels with mask[linear] != 0 (mask.size() must be numVoxels(); an empty
  /// region otherwise).
  CoverageFractions fractionsInMask(const std::vector<std::uint8_t>& mask) const noexcept;

  /// The voxel's most frequent class over the configurations (ties to the less covered class,
  /// see the class comment);
  /// kNeverSeen before the first configuration and outside the grid.
  CoverageClass dominantClass(std::size_t linear) const noexcept;

  /// Writes an SVG picture with one slice (top view, x right, y up) per height.
  /// Each slice has one `<rect class="cell" .../>` per voxel of its layer.
  /// @throws InvalidArgumentError naming the value for no heights, a height outside the grid or a
  /// non-positive cell size; FileError naming the file if it cannot be written.
  void writeSvgSlices(const std::string& path, const CoverageSvgOptions& options) const;

  /// The coverage as an OctoMap octree of the grid's resolution (encoding: see the class
  /// comment). `min_seen_fraction` in [0, 1]; 1 (the default) frees only the voxels seen in every
  /// configuration.
  /// @throws InvalidArgumentError for a fraction outside [0, 1].
  std::unique_ptr<octomap::OcTree> toOcTree(double min_seen_fraction = 1.0) const;
  /// Writes toOcTree() as an OctoMap binary file (.bt).
  /// @throws InvalidArgumentError as toOcTree; FileError naming the file if it cannot be written.
  void writeBinary(const std::string& path, double min_seen_fraction = 1.0) const;

 private:
  VoxelGridSpec grid_;
  std::size_t num_configurations_ = 0;
  std::vector<std::uint32_t> counts_[kNumCoverageClasses];
};

}  // namespace safemanip
