// Fusion of the per-sensor sets (O = u_i (P_i u (O_i \ u_{j != i} F_j)), free space eroded by
// its age) and the robot's own voxels.

#include <algorithm>
#include <cmath>
#include <cstring>

#include "safemanip/monitoring/sensor_sets.hpp"
#include "sensor_kernels.hpp"

namespace safemanip {

namespace {

// Bits of FusionWorkspace::combined.
constexpr std::uint8_t kAnyP = 0x01;
constexpr std::uint8_t kAnyO = 0x02;
constexpr std::uint8_t kAnyF = 0x04;  // in some (eroded) F_j
constexpr std::uint8_t kAnyR = 0x08;

bool sameGrid(const VoxelGridSpec& a, const VoxelGridSpec& b) noexcept {
  return a.origin == b.origin && a.resolution == b.resolution && a.size == b.size;
}

// One separable pass of the erosion of a 0/1 volume by a box of half-width h along one axis:
// dst[v] = 1 iff src is 1 at every voxel within h steps of v along the axis (voxels outside the
// grid count as 0). The volume is `outer` blocks of `len` lines, each line element `block`
// bytes apart (block = 1: x; block = nx: y; block = nx ny: z); the inner loop runs over `block`
// contiguous lines at once, with run-length counters.
void erodeAxis(const std::uint8_t* src, std::uint8_t* dst, std::size_t outer, std::size_t len,
               std::size_t block, int h, std::uint16_t* run) noexcept {
  const std::uint16_t need = static_cast<std::uint16_t>(h + 1);
  for (std::size_t o = 0; o < outer; ++o) {
    const std::uint8_t* s = src + o * len * block;
    std::uint8_t* d = dst + o * len * block;
    // Forward: run of ones ending at t.
    std::fill(run, run + block, std::uint16_t{0});
    for (std::size_t t = 0; t < len; ++t) {
      const std::uint8_t* st = s + t * block;
      std::uint8_t* dt = d + t * block;
      for (std::size_t b = 0; b < block; ++b) {
        const std::uint16_t r = st[b] != 0 ? static_cast<std::uint16_t>(std::min<int>(run[b] + 1, need)) : 0;
        run[b] = r;
        dt[b] = r >= need ? 1 : 0;
      }
    }
    // Backward: run of ones starting at t.
    std::fill(run, run + block, std::uint16_t{0});
    for (std::size_t t = len; t-- > 0;) {
      const std::uint8_t* st = s + t * block;
      std::uint8_t* dt = d + t * block;
      for (std::size_t b = 0; b < block; ++b) {
        const std::uint16_t r = st[b] != 0 ? static_cast<std::uint16_t>(std::min<int>(run[b] + 1, need)) : 0;
        run[b] = r;
        dt[b] = (dt[b] != 0 && r >= need) ? 1 : 0;
      }
    }
  }
}

// The same erosion as erodeAxis for a small half-width, as 2h + 1 ANDs of shifted lines: dst at
// t is the AND of src over t - h .. t + h, and 0 within h of the line's ends (voxels outside the
// grid count as 0). Each pass is a contiguous byte loop the compiler vectorizes.
void erodeAxisDirect(const std::uint8_t* src, std::uint8_t* dst, std::size_t outer,
                     std::size_t len, std::size_t block, int h) noexcept {
  const std::size_t hw = static_cast<std::size_t>(h);
  for (std::size_t o = 0; o < outer; ++o) {
    const std::uint8_t* s = src + o * len * block;
    std::uint8_t* d = dst + o * len * block;
    if (len <= 2 * hw) {
      std::memset(d, 0, len * block);
      continue;
    }
    std::memset(d, 0, hw * block);
    std::memset(d + (len - hw) * block, 0, hw * block);
    // Lines t in [h, len - h): elements [h block, (len - h) block) of d.
    const std::size_t begin = hw * block, count = (len - 2 * hw) * block;
    std::memcpy(d + begin, s, count);  // shift -h
    for (std::size_t k = 1; k <= 2 * hw; ++k) {
      const std::uint8_t* sk = s + k * block;
      std::uint8_t* dd = d + begin;
      for (std::size_t e = 0; e < count; ++e) dd[e] = static_cast<std::uint8_t>(dd[e] & sk[e]);
    }
  }
}

// Half-widths up to this use erodeAxisDirect (cost 2h + 1 per voxel), wider ones the run lengths.
constexpr int kDirectErosionMax = 4;

}  // namespace

FusionWorkspace::FusionWorkspace(const VoxelGridSpec& grid) {
  grid.validate();
  const std::size_t n = grid.numVoxels();
  combined.assign(n, 0);
  eroded.assign(n, 0);
  scratch.assign(n, 0);
  run.assign(static_cast<std::size_t>(grid.size.x()) * static_cast<std::size_t>(grid.size.y()), 0);
}

int erosionHalfWidth(double age, double person_speed, double resolution) noexcept {
  const double r = person_speed * age;
  if (!(r > 0.0)) return 0;
  const double w = std::floor(r / resolution) + 1.0;
  return w >= 30000.0 ? 30000 : static_cast<int>(w);
}

Status fuse(const std::vector<FusionInput>& inputs, const FusionOptions& options,
            FusionWorkspace& workspace, VoxelObstacleModel& out) noexcept {
  const VoxelGridSpec& grid = out.grid();
  const std::size_t n = grid.numVoxels();
  if (!(options.person_speed >= 0.0) || !std::isfinite(options.person_speed)) {
    return Status::kInvalidInput;
  }
  if (workspace.combined.size() != n || workspace.eroded.size() != n ||
      workspace.scratch.size() != n ||
      workspace.run.size() <
          static_cast<std::size_t>(grid.size.x()) * static_cast<std::size_t>(grid.size.y())) {
    return Status::kInvalidInput;
  }
  for (const FusionInput& in : inputs) {
    if (in.sets == nullptr) continue;
    if (!sameGrid(in.sets->grid(), grid) || !(in.age >= 0.0)) return Status::kInvalidInput;
  }
  std::uint8_t* comb = workspace.combined.data();
  std::memset(comb, 0, n);
  const std::size_t nx = static_cast<std::size_t>(grid.size.x());
  const std::size_t ny = static_cast<std::size_t>(grid.size.y());
  const std::size_t nz = static_cast<std::size_t>(grid.size.z());
  // Byte-wise passes without branches (the compiler vectorizes them): P and O keep their bit
  // positions in `combined` (kAnyP = kSetP, kAnyO = kSetO), R moves from 0x04 to kAnyR = 0x08
  // and F from 0x10 to kAnyF = 0x04.
  static_assert(kAnyP == kSetP && kAnyO == kSetO && (kSetR << 1) == kAnyR && (kSetF >> 2) == kAnyF,
                "bit moves of the fusion");
  for (const FusionInput& in : inputs) {
    if (in.sets == nullptr) continue;
    const std::uint8_t* b = in.sets->bits();
    const int h = in.sets->contributes_free_space
                      ? erosionHalfWidth(in.age, options.person_speed, grid.resolution)
                      : 0;
    // Free space of age 0 counts as it is; older free space only after its erosion below.
    const std::uint8_t free_mask = in.sets->contributes_free_space && h == 0 ? kAnyF : 0;
    for (std::size_t v = 0; v < n; ++v) {
      const std::uint8_t x = b[v];
      comb[v] = static_cast<std::uint8_t>(comb[v] | (x & (kSetP | kSetO)) | ((x & kSetR) << 1) |
                                          ((x >> 2) & free_mask));
    }
    if (!in.sets->contributes_free_space || h == 0) continue;
    if (static_cast<std::size_t>(2 * h + 1) > std::min(nx, std::min(ny, nz))) {
      continue;  // the box does not fit into the grid: nothing stays free
    }
    std::uint8_t* e = workspace.eroded.data();
    std::uint8_t* s = workspace.scratch.data();
    for (std::size_t v = 0; v < n; ++v) e[v] = static_cast<std::uint8_t>((b[v] >> 4) & 1);
    std::uint16_t* run = workspace.run.data();
    if (h <= kDirectErosionMax) {
      erodeAxisDirect(e, s, ny * nz, nx, 1, h);  // x
      erodeAxisDirect(s, e, nz, ny, nx, h);      // y
      erodeAxisDirect(e, s, 1, nz, nx * ny, h);  // z
    } else {
      erodeAxis(e, s, ny * nz, nx, 1, h, run);  // x
      erodeAxis(s, e, nz, ny, nx, h, run);      // y
      erodeAxis(e, s, 1, nz, nx * ny, h, run);  // z
    }
    for (std::size_t v = 0; v < n; ++v) {
      comb[v] = static_cast<std::uint8_t>(comb[v] | ((s[v] & 1) << 2));  // s is 0 or 1
    }
  }
  // Labels: occupied if P; else occluded if O and not F; else free if F; else unknown, with the
  // shadow flag if R. Written with masks (label encoding: free 1, occupied 2, occluded 3).
  static_assert(static_cast<int>(VoxelLabel::kFree) == 1 &&
                    static_cast<int>(VoxelLabel::kOccupied) == 2 &&
                    static_cast<int>(VoxelLabel::kOccluded) == 3 &&
                    VoxelObstacleModel::kRobotShadowFlag == 0x08,
                "cell encoding of the fusion");
  std::uint8_t* cells = out.rawCells();
  for (std::size_t v = 0; v < n; ++v) {
    const unsigned c = comb[v];
    const unsigned p = c & 1u, o = (c >> 1) & 1u, f = (c >> 2) & 1u, r = (c >> 3) & 1u;
    const unsigned np = p ^ 1u;
    const unsigned occluded = np & o & (f ^ 1u);
    const unsigned free = np & f;
    const unsigned shadow = np & (o ^ 1u) & (f ^ 1u) & r;
    const unsigned cell = (p << 1) | (occluded * 3u) | free | (shadow << 3);
    cells[v] = static_cast<std::uint8_t>((cells[v] & VoxelObstacleModel::kRobotFlag) | cell);
  }
  return Status::kSuccess;
}

Status markRobotVoxels(const RobotPointClassifier& classifier, VoxelObstacleModel& out) noexcept {
  Eigen::Vector3d lo, hi;
  if (!classifier.robotBounds(lo, hi)) return Status::kInvalidInput;
  out.clearRobot();
  const VoxelGridSpec& g = out.grid();
  // Voxels whose centre origin + (i + 1/2) resolution lies in [lo, hi].
  Eigen::Vector3i i0, i1;
  for (int a = 0; a < 3; ++a) {
    const double f0 = std::ceil((lo[a] - g.origin[a]) / g.resolution - 0.5);
    const double f1 = std::floor((hi[a] - g.origin[a]) / g.resolution - 0.5);
    i0[a] = static_cast<int>(std::max(0.0, std::min(f0, static_cast<double>(g.size[a]))));
    i1[a] = static_cast<int>(std::max(-1.0, std::min(f1, static_cast<double>(g.size[a] - 1))));
  }
  for (int k = i0.z(); k <= i1.z(); ++k) {
    for (int j = i0.y(); j <= i1.y(); ++j) {
      for (int i = i0.x(); i <= i1.x(); ++i) {
        const Eigen::Vector3i idx(i, j, k);
        const PointLabel l = classifier.classifyPoint(out.voxelCenter(idx));
        if (l == PointLabel::kRobotLink || l == PointLabel::kAttachedObject) out.setRobot(idx);
      }
    }
  }
  return Status::kSuccess;
}

namespace detail {

namespace {

// Radius of a ball about the shape frame's origin that holds the shape, and for meshes also the
// box bounding the vertices and their hull (what the classifier tests for them) [m].
double shapeBallRadius(const Shape& shape) noexcept {
  switch (shape.type) {
    case ShapeType::kSphere: return shape.radius;
    case ShapeType::kBox: return 0.5 * shape.box_size.norm();
    case ShapeType::kCylinder: return std::hypot(shape.radius, 0.5 * shape.length);
    case ShapeType::kCapsule: return shape.radius + 0.5 * shape.length;
    case ShapeType::kMesh: {
      Eigen::Vector3d m = Eigen::Vector3d::Zero();
      if (shape.mesh) {
        for (const Eigen::Vector3d& v : shape.mesh->vertices) m = m.cwiseMax(v.cwiseAbs());
      }
      return m.norm();
    }
  }
  return 0.0;
}

// Indices i with origin + (i + 1/2) resolution in [lo, hi], cut to [0, n - 1] (empty: i0 > i1).
inline void centreRange(double lo, double hi, double origin, double res, int n, int& i0,
                        int& i1) noexcept {
  const double f0 = std::ceil((lo - origin) / res - 0.5);
  const double f1 = std::floor((hi - origin) / res - 0.5);
  i0 = static_cast<int>(std::max(0.0, std::min(f0, static_cast<double>(n))));
  i1 = static_cast<int>(std::max(-1.0, std::min(f1, static_cast<double>(n - 1))));
}

}  // namespace

Status markRobotVoxelsNear(const RobotPointClassifier& classifier, const RobotModel& model,
                           const KinematicsData& data, const AttachedObjects* attached,
                           double extra_padding, std::vector<PlacedShape>& placed,
                           VoxelObstacleModel& out) noexcept {
  Eigen::Vector3d lo, hi;
  if (!classifier.robotBounds(lo, hi)) return Status::kInvalidInput;
  if (!std::isfinite(extra_padding) || extra_padding < 0.0 ||
      data.world_T_link.size() != static_cast<std::size_t>(model.numLinks())) {
    return Status::kInvalidInput;
  }
  placeRobotShapes(model, data, attached, placed);
  out.clearRobot();
  const VoxelGridSpec& g = out.grid();
  const double res = g.resolution;
  for (const PlacedShape& p : placed) {
    // A robot-labelled centre lies in the padded shape, hence in this sphere (slack: rounding).
    const double r = (shapeBallRadius(*p.shape) + p.padding + extra_padding) * 1.001 + 1e-4;
    const Eigen::Vector3d c = p.world_T_shape.translation();
    if (!c.allFinite() || !std::isfinite(r)) continue;
    // Boxes, cylinders and capsules: also the box (shape frame, half extents `half`, slack
    // included) that holds the padded shape; per row its slabs cut the sphere's interval.
    const Shape& shape = *p.shape;
    const bool has_box = shape.type == ShapeType::kBox || shape.type == ShapeType::kCylinder ||
                         shape.type == ShapeType::kCapsule;
    Eigen::Vector3d half = Eigen::Vector3d::Zero();
    if (has_box) {
      const double pad = p.padding + extra_padding;
      if (shape.type == ShapeType::kBox) {
        half = 0.5 * shape.box_size + Eigen::Vector3d::Constant(pad);
      } else {
        const double cap = shape.type == ShapeType::kCapsule ? shape.radius : 0.0;
        half = Eigen::Vector3d(shape.radius + pad, shape.radius + pad, 0.5 * shape.length + cap + pad);
      }
      half = half * 1.001 + Eigen::Vector3d::Constant(1e-4);
    }
    const Eigen::Matrix3d Rt = p.world_T_shape.linear().transpose();  // world -> shape
    const Eigen::Vector3d ex = Rt.col(0);  // shape-frame direction of the grid's x axis
    int k0, k1;
    centreRange(c.z() - r, c.z() + r, g.origin.z(), res, g.size.z(), k0, k1);
    for (int k = k0; k <= k1; ++k) {
      const double dz = g.origin.z() + (k + 0.5) * res - c.z();
      const double rz2 = r * r - dz * dz;
      if (rz2 < 0.0) continue;
      const double ry = std::sqrt(rz2);
      int j0, j1;
      centreRange(c.y() - ry, c.y() + ry, g.origin.y(), res, g.size.y(), j0, j1);
      for (int j = j0; j <= j1; ++j) {
        const double dy = g.origin.y() + (j + 0.5) * res - c.y();
        const double ryz2 = rz2 - dy * dy;
        if (ryz2 < 0.0) continue;
        const double rx = std::sqrt(ryz2);
        double xlo = c.x() - rx, xhi = c.x() + rx;
        if (has_box) {
          // Points (c.x + t, y, z): shape-frame q = q0 + t ex, each |q_a| <= half_a a t-slab.
          const Eigen::Vector3d q0 = Rt * Eigen::Vector3d(0.0, dy, dz);
          double tlo = -rx, thi = rx;
          for (int a = 0; a < 3; ++a) {
            if (std::abs(ex[a]) < 1e-9) {
              if (std::abs(q0[a]) > half[a]) tlo = 1.0, thi = -1.0;  // the row misses the slab
              continue;
            }
            const double t0 = (-half[a] - q0[a]) / ex[a], t1 = (half[a] - q0[a]) / ex[a];
            tlo = std::max(tlo, std::min(t0, t1));
            thi = std::min(thi, std::max(t0, t1));
          }
          if (tlo > thi) continue;
          // Widened by a thousandth of a voxel (rounding of the slab ends).
          xlo = c.x() + tlo - 1e-3 * res;
          xhi = c.x() + thi + 1e-3 * res;
        }
        int i0, i1;
        centreRange(xlo, xhi, g.origin.x(), res, g.size.x(), i0, i1);
        for (int i = i0; i <= i1; ++i) {
          const Eigen::Vector3i idx(i, j, k);
          if (out.isRobot(idx)) continue;
          const PointLabel l = classifier.classifyPoint(out.voxelCenter(idx));
          if (l == PointLabel::kRobotLink || l == PointLabel::kAttachedObject) out.setRobot(idx);
        }
      }
    }
  }
  return Status::kSuccess;
}

}  // namespace detail

}  // namespace safemanip
