#include "safemanip/collision/voxel_obstacle_model.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>

#include "safemanip/core/error.hpp"

namespace safemanip {

namespace {

constexpr std::size_t kMaxVoxels = std::size_t{1} << 31;

bool finite(const Eigen::Vector3d& v) noexcept { return v.allFinite(); }

// Label severity for the export of straddling voxels: obstacle > unknown > free.
enum class Severity : int { kFree = 0, kUnknown = 1, kObstacle = 2 };

Severity severityOf(std::uint8_t cell) noexcept {
  if ((cell & VoxelObstacleModel::kRobotFlag) != 0) return Severity::kFree;
  switch (VoxelObstacleModel::decodeLabel(cell)) {
    case VoxelLabel::kFree:
      return Severity::kFree;
    case VoxelLabel::kUnknown:
      return Severity::kUnknown;
    case VoxelLabel::kOccupied:
    case VoxelLabel::kOccluded:
      return Severity::kObstacle;
  }
  return Severity::kUnknown;
}

}  // namespace

// ---- VoxelGridSpec ------------------------------------------------------------------------------

VoxelGridSpec VoxelGridSpec::around(const Eigen::Vector3d& center, const Eigen::Vector3d& extent,
                                    double resolution) {
  SAFEMANIP_CHECK(std::isfinite(resolution) && resolution > 0.0, InvalidArgumentError,
                  "VoxelGridSpec::around: resolution must be positive and finite, got ",
                  resolution);
  SAFEMANIP_CHECK(finite(center), InvalidArgumentError,
                  "VoxelGridSpec::around: centre must be finite, got (", center.transpose(), ")");
  SAFEMANIP_CHECK(finite(extent) && (extent.array() > 0.0).all(), InvalidArgumentError,
                  "VoxelGridSpec::around: extent must be positive and finite, got (",
                  extent.transpose(), ")");
  VoxelGridSpec spec;
  spec.resolution = resolution;
  const Eigen::Vector3d lo = center - 0.5 * extent;
  const Eigen::Vector3d hi = center + 0.5 * extent;
  for (int a = 0; a < 3; ++a) {
    const double k_lo = std::floor(lo[a] / resolution);
    const double k_hi = std::ceil(hi[a] / resolution);
    spec.origin[a] = k_lo * resolution;
    spec.size[a] = static_cast<int>(std::max(1.0, k_hi - k_lo));
  }
  spec.validate();
  return spec;
}

void VoxelGridSpec::validate() const {
  SAFEMANIP_CHECK(std::isfinite(resolution) && resolution > 0.0, InvalidArgumentError,
                  "voxel grid: resolution must be positive and finite, got ", resolution, " m");
  SAFEMANIP_CHECK(finite(origin), InvalidArgumentError, "voxel grid: origin must be finite, got (",
                  origin.transpose(), ") m");
  SAFEMANIP_CHECK((size.array() > 0).all(), InvalidArgumentError,
                  "voxel grid: size must be positive along x, y and z, got (", size.x(), ", ",
                  size.y(), ", ", size.z(), ") voxels");
  SAFEMANIP_CHECK(numVoxels() <= kMaxVoxels, InvalidArgumentError, "voxel grid: ", numVoxels(),
                  " voxels (size ", size.x(), " x ", size.y(), " x ", size.z(),
                  ") exceed the limit of 2^31");
  SAFEMANIP_CHECK(finite(maxCorner()), InvalidArgumentError,
                  "voxel grid: maximum corner is not finite (origin ", origin.transpose(),
                  ", resolution ", resolution, ")");
}

const char* toString(VoxelLabel label) noexcept {
  switch (label) {
    case VoxelLabel::kUnknown:
      return "unknown";
    case VoxelLabel::kFree:
      return "free";
    case VoxelLabel::kOccupied:
      return "occupied";
    case VoxelLabel::kOccluded:
      return "occluded";
  }
  return "invalid";
}

// ---- VoxelObstacleModel -------------------------------------------------------------------------

VoxelObstacleModel::VoxelObstacleModel(const VoxelGridSpec& grid) : grid_(grid) {
  grid_.validate();
  cells_.assign(grid_.numVoxels(), static_cast<std::uint8_t>(VoxelLabel::kUnknown));
}

bool VoxelObstacleModel::voxelIndex(const Eigen::Vector3d& point_world,
                                    Eigen::Vector3i& index) const noexcept {
  const Eigen::Vector3d u = (point_world - grid_.origin) / grid_.resolution;
  Eigen::Vector3i idx;
  for (int a = 0; a < 3; ++a) {
    // The comparison is false for NaN, which is rejected with the out-of-range values.
    if (!(u[a] >= 0.0 && u[a] < static_cast<double>(grid_.size[a]))) return false;
    idx[a] = std::min(static_cast<int>(u[a]), grid_.size[a] - 1);
  }
  index = idx;
  return true;
}

Eigen::Vector3i VoxelObstacleModel::voxelIndex(std::size_t linear) const noexcept {
  const std::size_t nx = static_cast<std::size_t>(grid_.size.x());
  const std::size_t ny = static_cast<std::size_t>(grid_.size.y());
  return {static_cast<int>(linear % nx), static_cast<int>((linear / nx) % ny),
          static_cast<int>(linear / (nx * ny))};
}

VoxelLabel VoxelObstacleModel::labelAt(const Eigen::Vector3d& point_world) const noexcept {
  Eigen::Vector3i idx;
  return voxelIndex(point_world, idx) ? label(idx) : VoxelLabel::kUnknown;
}

bool VoxelObstacleModel::isObstacleAt(const Eigen::Vector3d& point_world,
                                      UnknownSpace unknown) const noexcept {
  Eigen::Vector3i idx;
  if (!voxelIndex(point_world, idx)) return safemanip::isObstacle(VoxelLabel::kUnknown, unknown);
  return isObstacle(idx, unknown);
}

std::size_t VoxelObstacleModel::count(VoxelLabel label) const noexcept {
  const auto code = static_cast<std::uint8_t>(label);
  return static_cast<std::size_t>(std::count_if(
      cells_.begin(), cells_.end(), [code](std::uint8_t c) { return (c & kLabelMask) == code; }));
}

std::size_t VoxelObstacleModel::countRobot() const noexcept {
  return static_cast<std::size_t>(std::count_if(
      cells_.begin(), cells_.end(), [](std::uint8_t c) { return (c & kRobotFlag) != 0; }));
}

std::size_t VoxelObstacleModel::countObstacles(UnknownSpace unknown) const noexcept {
  return static_cast<std::size_t>(
      std::count_if(cells_.begin(), cells_.end(),
                    [unknown](std::uint8_t c) { return cellIsObstacle(c, unknown); }));
}

Status VoxelObstacleModel::setLabel(const Eigen::Vector3i& index, VoxelLabel label) noexcept {
  if (!contains(index)) return Status::kInvalidInput;
  return setLabel(linearIndex(index), label);
}

Status VoxelObstacleModel::setLabel(std::size_t linear, VoxelLabel label) noexcept {
  if (linear >= cells_.size() || static_cast<std::uint8_t>(label) > kLabelMask) {
    return Status::kInvalidInput;
  }
  std::uint8_t& c = cells_[linear];
  c = static_cast<std::uint8_t>((c & ~kLabelMask) | static_cast<std::uint8_t>(label));
  return Status::kSuccess;
}

Status VoxelObstacleModel::setLabelAt(const Eigen::Vector3d& point_world,
                                      VoxelLabel label) noexcept {
  Eigen::Vector3i idx;
  if (!voxelIndex(point_world, idx)) return Status::kInvalidInput;
  return setLabel(idx, label);
}

Status VoxelObstacleModel::setRobot(const Eigen::Vector3i& index, bool robot) noexcept {
  if (!contains(index)) return Status::kInvalidInput;
  return setRobot(linearIndex(index), robot);
}

Status VoxelObstacleModel::setRobot(std::size_t linear, bool robot) noexcept {
  if (linear >= cells_.size()) return Status::kInvalidInput;
  std::uint8_t& c = cells_[linear];
  c = robot ? static_cast<std::uint8_t>(c | kRobotFlag)
            : static_cast<std::uint8_t>(c & ~kRobotFlag);
  return Status::kSuccess;
}

void VoxelObstacleModel::fill(VoxelLabel label) noexcept {
  std::memset(cells_.data(), static_cast<int>(static_cast<std::uint8_t>(label) & kLabelMask),
              cells_.size());
}

void VoxelObstacleModel::clearRobot() noexcept {
  for (std::uint8_t& c : cells_) c = static_cast<std::uint8_t>(c & ~kRobotFlag);
}

Status VoxelObstacleModel::setOrigin(const Eigen::Vector3d& origin) noexcept {
  if (!finite(origin) || !finite(origin + grid_.resolution * grid_.size.cast<double>())) {
    return Status::kInvalidInput;
  }
  grid_.origin = origin;
  fill(VoxelLabel::kUnknown);
  return Status::kSuccess;
}

std::unique_ptr<octomap::OcTree> VoxelObstacleModel::toOcTree() const {
  const double res = grid_.resolution;
  auto tree = std::make_unique<octomap::OcTree>(res);
  const float occupied_log = tree->getClampingThresMaxLog();
  const float free_log = tree->getClampingThresMinLog();

  // OctoMap voxel m along an axis spans [m * res, (m + 1) * res) in world coordinates (key =
  // m + 2^15). For each OctoMap voxel overlapping the grid, the model voxels it overlaps are
  // [first, last]; tolerance `eps` keeps aligned grids one to one despite rounding.
  const double eps = 1e-6;
  Eigen::Vector3i m_lo, m_hi;
  std::vector<int> first[3], last[3];
  std::vector<char> partial[3];  // the OctoMap voxel reaches outside the grid
  for (int a = 0; a < 3; ++a) {
    const double g_lo = grid_.origin[a] / res;
    const double g_hi = g_lo + grid_.size[a];
    m_lo[a] = static_cast<int>(std::floor(g_lo + eps));
    m_hi[a] = static_cast<int>(std::ceil(g_hi - eps)) - 1;
    const int n = m_hi[a] - m_lo[a] + 1;
    first[a].resize(static_cast<std::size_t>(n));
    last[a].resize(static_cast<std::size_t>(n));
    partial[a].resize(static_cast<std::size_t>(n));
    for (int m = m_lo[a]; m <= m_hi[a]; ++m) {
      const double lo = static_cast<double>(m) - g_lo;  // in model voxel units
      const double hi = lo + 1.0;
      const int f = std::max(0, static_cast<int>(std::floor(lo + eps)));
      const int l = std::min(grid_.size[a] - 1, static_cast<int>(std::ceil(hi - eps)) - 1);
      const auto i = static_cast<std::size_t>(m - m_lo[a]);
      first[a][i] = f;
      last[a][i] = l;
      partial[a][i] = (lo < -eps || hi > grid_.size[a] + eps) ? 1 : 0;
    }
  }
  constexpr int kKeyOffset = 1 << 15;
  for (int mz = m_lo.z(); mz <= m_hi.z(); ++mz) {
    const auto iz = static_cast<std::size_t>(mz - m_lo.z());
    for (int my = m_lo.y(); my <= m_hi.y(); ++my) {
      const auto iy = static_cast<std::size_t>(my - m_lo.y());
      for (int mx = m_lo.x(); mx <= m_hi.x(); ++mx) {
        const auto ix = static_cast<std::size_t>(mx - m_lo.x());
        Severity worst = (partial[0][ix] || partial[1][iy] || partial[2][iz]) ? Severity::kUnknown
                                                                              : Severity::kFree;
        for (int k = first[2][iz]; k <= last[2][iz] && worst != Severity::kObstacle; ++k) {
          for (int j = first[1][iy]; j <= last[1][iy] && worst != Severity::kObstacle; ++j) {
            for (int i = first[0][ix]; i <= last[0][ix]; ++i) {
              const Severity s = severityOf(cells_[linearIndex({i, j, k})]);
              if (static_cast<int>(s) > static_cast<int>(worst)) worst = s;
              if (worst == Severity::kObstacle) break;
            }
          }
        }
        if (worst == Severity::kUnknown) continue;
        const int kx = mx + kKeyOffset, ky = my + kKeyOffset, kz = mz + kKeyOffset;
        if (kx < 0 || ky < 0 || kz < 0 || kx > 0xFFFF || ky > 0xFFFF || kz > 0xFFFF) continue;
        const octomap::OcTreeKey key(static_cast<octomap::key_type>(kx),
                                     static_cast<octomap::key_type>(ky),
                                     static_cast<octomap::key_type>(kz));
        tree->setNodeValue(key, worst == Severity::kObstacle ? occupied_log : free_log, true);
      }
    }
  }
  tree->updateInnerOccupancy();
  return tree;
}

void VoxelObstacleModel::writeBinary(const std::string& path) const {
  // The stream is opened here (not by OctoMap, which would print its own error message).
  std::ofstream out(path, std::ios_base::out | std::ios_base::binary | std::ios_base::trunc);
  SAFEMANIP_CHECK(out.is_open(), FileError, path,
                  "cannot open the file to write the voxel obstacle model (.bt)");
  std::unique_ptr<octomap::OcTree> tree = toOcTree();
  const bool written = tree->writeBinary(out);
  out.close();
  SAFEMANIP_CHECK(written && !out.fail(), FileError, path,
                  "cannot write the voxel obstacle model as an OctoMap binary file");
}

// ---- VoxelModelPool -----------------------------------------------------------------------------

namespace {
// Scoped spin lock on an atomic_flag: acquire() holds it for one scan of a few slots.
class SpinGuard {
 public:
  explicit SpinGuard(std::atomic_flag& flag) noexcept : flag_(flag) {
    while (flag_.test_and_set(std::memory_order_acquire)) {
    }
  }
  ~SpinGuard() { flag_.clear(std::memory_order_release); }
  SpinGuard(const SpinGuard&) = delete;
  SpinGuard& operator=(const SpinGuard&) = delete;

 private:
  std::atomic_flag& flag_;
};
}  // namespace

VoxelModelPool::VoxelModelPool(const VoxelGridSpec& grid, std::size_t num_buffers) : grid_(grid) {
  grid_.validate();
  SAFEMANIP_CHECK(num_buffers > 0, InvalidArgumentError,
                  "VoxelModelPool: the number of buffers must be positive, got ", num_buffers);
  slots_.reserve(num_buffers);
  for (std::size_t i = 0; i < num_buffers; ++i) {
    slots_.push_back(std::make_shared<VoxelObstacleModel>(grid_));
  }
}

Status VoxelModelPool::acquire(VoxelModelWriter& writer, bool reset) noexcept {
  writer.release();
  std::shared_ptr<VoxelObstacleModel> found;
  Eigen::Vector3d origin;
  {
    SpinGuard guard(lock_);
    for (const std::shared_ptr<VoxelObstacleModel>& slot : slots_) {
      // Only the pool holds the buffer: nobody else can take a new reference to it, so the
      // count stays 1 until we copy it here (under the lock, against other acquirers).
      if (slot.use_count() == 1) {
        found = slot;
        break;
      }
    }
    origin = grid_.origin;
  }
  if (!found) return Status::kNoSolution;
  // Pairs with the release in the last reader's reference drop: its reads of the buffer happen
  // before our writes.
  std::atomic_thread_fence(std::memory_order_acquire);
  if (reset) {
    if (found->grid().origin != origin) {
      found->setOrigin(origin);  // resets the contents too
    } else {
      found->fill(VoxelLabel::kUnknown);
    }
    found->setStamp(std::numeric_limits<double>::quiet_NaN(), 0);
  }
  writer.model_ = std::move(found);
  return Status::kSuccess;
}

Status VoxelModelPool::setOrigin(const Eigen::Vector3d& origin) noexcept {
  if (!finite(origin) || !finite(origin + grid_.resolution * grid_.size.cast<double>())) {
    return Status::kInvalidInput;
  }
  SpinGuard guard(lock_);
  grid_.origin = origin;
  return Status::kSuccess;
}

std::size_t VoxelModelPool::available() const noexcept {
  SpinGuard guard(lock_);
  std::size_t n = 0;
  for (const std::shared_ptr<VoxelObstacleModel>& slot : slots_) {
    if (slot.use_count() == 1) ++n;
  }
  return n;
}

}  // namespace safemanip
