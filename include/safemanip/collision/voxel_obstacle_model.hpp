#pragma once
/// @file
/// The labelled voxel obstacle model: the fused result of one monitoring cycle (Frese, Zube and
/// Frey, Sec. "3D workspace monitoring", eqs. (1)-(3)), handed out as an immutable snapshot from a
/// fixed pool of preallocated buffers.
///
/// A bounded grid in the world (model root) frame; every voxel is labelled free, occupied (in P),
/// occluded by an obstacle (in O but not in P) or unknown (seen free by no sensor and not in O),
/// and flagged when it lies inside the padded robot, which is never an obstacle.

#include <Eigen/Core>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "safemanip/collision/collision_world.hpp"  // UnknownSpace
#include "safemanip/core/status.hpp"

namespace octomap {
class OcTree;
}  // namespace octomap

namespace safemanip {

/// Geometry of a bounded, axis-aligned voxel grid in the world (model root) frame.
///
/// Voxel (i, j, k) is the cube [origin + (i, j, k) * resolution, origin + (i+1, j+1, k+1) *
/// resolution); its linear index is i + size.x() * (j + size.y() * k).
struct VoxelGridSpec {
  /// Minimum corner of voxel (0, 0, 0), world frame [m].
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  /// Edge length of every voxel [m], > 0.
  double resolution = 0.05;
  /// Number of voxels along x, y and z, each > 0.
  Eigen::Vector3i size = Eigen::Vector3i::Zero();

  /// Number of voxels.
  std::size_t numVoxels() const noexcept {
    return static_cast<std::size_t>(size.x()) * static_cast<std::size_t>(size.y()) *
           static_cast<std::size_t>(size.z());
  }
  /// Maximum corner of the grid, world frame [m].
  Eigen::Vector3d maxCorner() const noexcept { return origin + resolution * size.cast<double>(); }

  /// The grid of `resolution` [m] whose box covers the box centred at `center` (world frame [m])
  /// with edge lengths `extent` [m]; the origin is snapped to a multiple of `resolution`, so that
  /// the voxels coincide with OctoMap's voxels of the same resolution.
  /// @throws InvalidArgumentError naming the value if an argument is not finite or positive.
  static VoxelGridSpec around(const Eigen::Vector3d& center, const Eigen::Vector3d& extent,
                              double resolution);

  /// @throws InvalidArgumentError naming the value if the resolution is not positive and finite,
  /// the origin is not finite, a size is not positive, or the grid has more than 2^31 voxels.
  void validate() const;
};

/// Label of one voxel.
enum class VoxelLabel : std::uint8_t {
  kUnknown = 0,   ///< Seen free by no sensor and not occupied or occluded by an obstacle.
  kFree = 1,      ///< Seen free by at least one sensor.
  kOccupied = 2,  ///< Holds a measured obstacle point (the paper's P).
  kOccluded = 3,  ///< Occluded by an obstacle and seen free by no other sensor (O \ P).
};

/// Name of a label, e.g. "occluded".
const char* toString(VoxelLabel label) noexcept;

/// True if a voxel with this label counts as obstacle under `unknown`: occupied and occluded
/// always, unknown unless the consumer chose UnknownSpace::kFreeLessConservative.
/// Unknown voxels under kObstacleOutsideRobotShadow count here as obstacle (a bare label carries
/// no shadow mark; see VoxelObstacleModel::cellIsObstacle).
constexpr bool isObstacle(VoxelLabel label,
                          UnknownSpace unknown = UnknownSpace::kObstacle) noexcept {
  return label == VoxelLabel::kOccupied || label == VoxelLabel::kOccluded ||
         (label == VoxelLabel::kUnknown && unknown != UnknownSpace::kFreeLessConservative);
}

/// The labelled voxel grid of one monitoring cycle.
///
/// Writers fill it through the noexcept setters (out-of-grid indices are ignored and reported as
/// kInvalidInput); readers get it as std::shared_ptr<const VoxelObstacleModel> from
/// VoxelModelPool, after which it does not change. Space outside the grid is unknown.
class VoxelObstacleModel {
 public:
  /// Cell encoding of rawCells(): the label in the low two bits, the robot flag in bit 2, the
  /// robot-shadow flag in bit 3.
  static constexpr std::uint8_t kLabelMask = 0x03;
  static constexpr std::uint8_t kRobotFlag = 0x04;
  /// Set on unknown voxels that some sensor could not see only because the robot (or what it
  /// carries or is about to grasp) hides them: the paper's R_i outside every F_j and O.
  static constexpr std::uint8_t kRobotShadowFlag = 0x08;

  /// A grid with every voxel unknown and no robot voxel.
  /// @throws InvalidArgumentError (see VoxelGridSpec::validate).
  explicit VoxelObstacleModel(const VoxelGridSpec& grid);

  // ---- geometry -------------------------------------------------------------------------------
  const VoxelGridSpec& grid() const noexcept { return grid_; }
  double resolution() const noexcept { return grid_.resolution; }
  std::size_t numVoxels() const noexcept { return cells_.size(); }
  /// True if (i, j, k) is a voxel of the grid.
  bool contains(const Eigen::Vector3i& index) const noexcept {
    return (index.array() >= 0).all() && (index.array() < grid_.size.array()).all();
  }
  /// The voxel holding `point_world` (world frame [m]); false (and `index` unchanged) if the point
  /// is outside the grid or not finite.
  bool voxelIndex(const Eigen::Vector3d& point_world, Eigen::Vector3i& index) const noexcept;
  /// Linear index of a voxel of the grid (not checked).
  std::size_t linearIndex(const Eigen::Vector3i& index) const noexcept {
    return static_cast<std::size_t>(index.x()) +
           static_cast<std::size_t>(grid_.size.x()) *
               (static_cast<std::size_t>(index.y()) +
                static_cast<std::size_t>(grid_.size.y()) * static_cast<std::size_t>(index.z()));
  }
  /// (i, j, k) of a linear index below numVoxels() (not checked).
  Eigen::Vector3i voxelIndex(std::size_t linear) const noexcept;
  /// Centre of voxel `index`, world frame [m].
  Eigen::Vector3d voxelCenter(const Eigen::Vector3i& index) const noexcept {
    return grid_.origin + grid_.resolution * (index.cast<double>().array() + 0.5).matrix();
  }

  // ---- reading --------------------------------------------------------------------------------
  /// Label of a voxel; kUnknown outside the grid.
  VoxelLabel label(const Eigen::Vector3i& index) const noexcept {
    return contains(index) ? decodeLabel(cells_[linearIndex(index)]) : VoxelLabel::kUnknown;
  }
  VoxelLabel label(std::size_t linear) const noexcept {
    return linear < cells_.size() ? decodeLabel(cells_[linear]) : VoxelLabel::kUnknown;
  }
  /// Label of the voxel holding `point_world` (world frame [m]); kUnknown outside the grid.
  VoxelLabel labelAt(const Eigen::Vector3d& point_world) const noexcept;
  /// True if the voxel lies inside the padded robot (false outside the grid).
  bool isRobot(const Eigen::Vector3i& index) const noexcept {
    return contains(index) && (cells_[linearIndex(index)] & kRobotFlag) != 0;
  }
  /// True if the voxel counts as obstacle under `unknown`: never for robot voxels; outside the
  /// grid as unknown space.
  bool isObstacle(const Eigen::Vector3i& index,
                  UnknownSpace unknown = UnknownSpace::kObstacle) const noexcept {
    if (!contains(index)) return safemanip::isObstacle(VoxelLabel::kUnknown, unknown);
    return cellIsObstacle(cells_[linearIndex(index)], unknown);
  }
  /// As isObstacle for the voxel holding `point_world` (world frame [m]).
  bool isObstacleAt(const Eigen::Vector3d& point_world,
                    UnknownSpace unknown = UnknownSpace::kObstacle) const noexcept;
  /// Whether an encoded cell (see rawCells()) counts as obstacle under `unknown`.
  static constexpr bool cellIsObstacle(std::uint8_t cell, UnknownSpace unknown) noexcept {
    if ((cell & kRobotFlag) != 0) return false;
    if (unknown == UnknownSpace::kObstacleOutsideRobotShadow &&
        decodeLabel(cell) == VoxelLabel::kUnknown && (cell & kRobotShadowFlag) != 0) {
      return false;
    }
    return safemanip::isObstacle(decodeLabel(cell), unknown);
  }
  /// True if the voxel is an unknown voxel in the robot's own shadow (false outside the grid).
  bool inRobotShadow(const Eigen::Vector3i& index) const noexcept {
    return contains(index) && (cells_[linearIndex(index)] & kRobotShadowFlag) != 0;
  }
  static constexpr VoxelLabel decodeLabel(std::uint8_t cell) noexcept {
    return static_cast<VoxelLabel>(cell & kLabelMask);
  }
  /// Number of voxels with `label` (robot voxels included).
  std::size_t count(VoxelLabel label) const noexcept;
  /// Number of robot voxels.
  std::size_t countRobot() const noexcept;
  /// Number of voxels that count as obstacle under `unknown`.
  std::size_t countObstacles(UnknownSpace unknown = UnknownSpace::kObstacle) const noexcept;
  /// The encoded cells, numVoxels() of them, by linear index.
  const std::uint8_t* rawCells() const noexcept { return cells_.data(); }

  /// Capture time of the newest frame fused into the model [s] (NaN until set).
  double stamp() const noexcept { return stamp_; }
  /// Monitoring cycle counter.
  std::uint64_t sequence() const noexcept { return sequence_; }

  // ---- writing (real time: noexcept, no allocation) -------------------------------------------
  /// Sets the label of a voxel. @return kInvalidInput (and changes nothing) outside the grid.
  Status setLabel(const Eigen::Vector3i& index, VoxelLabel label) noexcept;
  Status setLabel(std::size_t linear, VoxelLabel label) noexcept;
  /// Labels the voxel holding `point_world`. @return kInvalidInput outside the grid or for a
  /// non-finite point.
  Status setLabelAt(const Eigen::Vector3d& point_world, VoxelLabel label) noexcept;
  /// Flags a voxel as inside (or not inside) the padded robot. @return kInvalidInput outside.
  Status setRobot(const Eigen::Vector3i& index, bool robot = true) noexcept;
  Status setRobot(std::size_t linear, bool robot = true) noexcept;
  /// Marks an unknown voxel as lying in the robot's own shadow (see kRobotShadowFlag).
  /// @return kInvalidInput outside the grid.
  Status setRobotShadow(std::size_t linear, bool shadow = true) noexcept {
    if (linear >= cells_.size()) return Status::kInvalidInput;
    std::uint8_t& c = cells_[linear];
    c = shadow ? static_cast<std::uint8_t>(c | kRobotShadowFlag)
               : static_cast<std::uint8_t>(c & ~kRobotShadowFlag);
    return Status::kSuccess;
  }
  /// Sets every voxel to `label` and clears every robot and shadow flag.
  void fill(VoxelLabel label) noexcept;
  /// Clears every robot flag.
  void clearRobot() noexcept;
  /// Moves the grid to a new origin (world frame [m]), keeping size and resolution; the contents
  /// are reset to unknown. @return kInvalidInput (and changes nothing) for a non-finite origin.
  Status setOrigin(const Eigen::Vector3d& origin) noexcept;
  void setStamp(double stamp, std::uint64_t sequence) noexcept {
    stamp_ = stamp;
    sequence_ = sequence;
  }
  /// The encoded cells for bulk writing (see kLabelMask, kRobotFlag).
  std::uint8_t* rawCells() noexcept { return cells_.data(); }

  // ---- export (not real time) -----------------------------------------------------------------
  /// The model as an OctoMap octree of the same resolution: occupied and occluded voxels become
  /// occupied leaves, free voxels and robot voxels free leaves (the robot is never an obstacle),
  /// unknown voxels are left out. If the origin is not a multiple of the resolution the OctoMap
  /// voxels straddle the model's; each then takes the most dangerous label it overlaps
  /// (obstacle over unknown over free, space outside the grid unknown), so the export stays
  /// conservative. Leaves carry the clamping log-odds (the tree is at maximum likelihood).
  std::unique_ptr<octomap::OcTree> toOcTree() const;
  /// Writes toOcTree() as an OctoMap binary file (.bt).
  /// @throws FileError naming the file if it cannot be written.
  void writeBinary(const std::string& path) const;

 private:
  VoxelGridSpec grid_;
  std::vector<std::uint8_t> cells_;
  double stamp_ = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t sequence_ = 0;
};

class VoxelModelPool;

/// A writable buffer of a VoxelModelPool (move-only). Fill model(), then publish() it; a writer
/// destroyed without publishing gives its buffer back.
class VoxelModelWriter {
 public:
  VoxelModelWriter() noexcept = default;
  VoxelModelWriter(VoxelModelWriter&&) noexcept = default;
  VoxelModelWriter& operator=(VoxelModelWriter&&) noexcept = default;
  VoxelModelWriter(const VoxelModelWriter&) = delete;
  VoxelModelWriter& operator=(const VoxelModelWriter&) = delete;

  /// True while the writer holds a buffer.
  explicit operator bool() const noexcept { return model_ != nullptr; }
  /// The buffer (the writer must hold one).
  VoxelObstacleModel& model() noexcept { return *model_; }
  VoxelObstacleModel* operator->() noexcept { return model_.get(); }

  /// Freezes the buffer and hands it out; the writer is empty afterwards. The buffer returns to
  /// its pool when the last copy of the returned pointer is dropped. Does not allocate.
  /// @return nullptr if the writer holds no buffer.
  std::shared_ptr<const VoxelObstacleModel> publish() noexcept { return std::move(model_); }
  /// Gives the buffer back unpublished.
  void release() noexcept { model_.reset(); }

 private:
  friend class VoxelModelPool;
  std::shared_ptr<VoxelObstacleModel> model_;
};

/// A fixed pool of preallocated VoxelObstacleModel buffers of one grid.
///
/// acquire() never allocates: the pool keeps one reference to each buffer and a buffer is free
/// again when the pool's is the only one left (no writer, no reader). Buffers outlive the pool
/// while readers hold them. acquire() is thread-safe; it may run concurrently with readers
/// dropping snapshots.
class VoxelModelPool {
 public:
  /// Preallocates `num_buffers` buffers of `grid`.
  /// @throws InvalidArgumentError for num_buffers == 0 or an invalid grid (naming the value).
  VoxelModelPool(const VoxelGridSpec& grid, std::size_t num_buffers);

  /// Hands out a free buffer in `writer`, reset to unknown (unless `reset` is false: then it holds
  /// whatever snapshot it held before), with the pool's current origin.
  /// @return kNoSolution (and leaves `writer` empty) if every buffer is in use by a writer or a
  /// reader; kSuccess otherwise. A writer that already holds a buffer gives it back first.
  Status acquire(VoxelModelWriter& writer, bool reset = true) noexcept;

  /// Sets the origin that acquire() gives reset buffers (the grid follows the robot).
  /// @return kInvalidInput for a non-finite origin.
  Status setOrigin(const Eigen::Vector3d& origin) noexcept;

  /// Buffers neither being written nor held by a reader (a snapshot of a changing number).
  std::size_t available() const noexcept;
  std::size_t capacity() const noexcept { return slots_.size(); }
  const VoxelGridSpec& grid() const noexcept { return grid_; }

 private:
  VoxelGridSpec grid_;
  std::vector<std::shared_ptr<VoxelObstacleModel>> slots_;
  mutable std::atomic_flag lock_ = ATOMIC_FLAG_INIT;
};

}  // namespace safemanip
