#include "safemanip/collision/voxel_distance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "local_shape.hpp"
#include "safemanip/core/error.hpp"

namespace safemanip {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::int32_t kInfSq = std::numeric_limits<std::int32_t>::max();

constexpr int kTile = 16;  // lines processed together in the strided passes

// One line of the Felzenszwalb-Huttenlocher lower envelope: out[q] = min_p in[p] + (q - p)^2 over
// the sites p (entries below kInfSq), with the minimising site's payload. Division-free: the
// breakpoint comparisons are cross-multiplied in exact 64-bit integers. `v` and `a` need n
// entries.
template <typename W>
void envelope1d(const W* in, int n, W* out, std::int32_t* v, std::int64_t* a) noexcept {
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (in[q].sq == kInfSq) continue;
    const std::int64_t aq = static_cast<std::int64_t>(in[q].sq) + static_cast<std::int64_t>(q) * q;
    // Pop v[k] while the new parabola's breakpoint with it lies left of v[k]'s own breakpoint:
    // s(q, v_k) <= s(v_k, v_{k-1}), with s(x, y) = (a_x - a_y) / (2 (x - y)).
    while (k >= 1 && (aq - a[k]) * (v[k] - v[k - 1]) <= (a[k] - a[k - 1]) * (q - v[k])) --k;
    ++k;
    v[k] = q;
    a[k] = aq;
  }
  if (k < 0) {
    for (int q = 0; q < n; ++q) out[q] = W{kInfSq, -1};
    return;
  }
  // Parabola j owns q from its left breakpoint on: q > s(v_j, v_{j-1}), i.e. q >= the first
  // integer above (a_j - a_{j-1}) / (2 (v_j - v_{j-1})) (exact floor division, numerator of
  // either sign), up to the next parabola's start.
  int q = 0;
  for (int j = 0; j <= k; ++j) {
    int end = n;
    if (j < k) {
      const std::int64_t num = a[j + 1] - a[j];
      const std::int64_t den = 2 * static_cast<std::int64_t>(v[j + 1] - v[j]);
      std::int64_t fl = num / den;
      if ((num % den != 0) && (num < 0)) --fl;  // floor for negative numerators
      end = static_cast<int>(std::clamp<std::int64_t>(fl + 1, 0, n));
    }
    const int p = v[j];
    const std::int32_t fp = in[p].sq;
    const std::int32_t site = in[p].site;
    for (; q < end; ++q) {
      out[q].sq = (q - p) * (q - p) + fp;
      out[q].site = site;
    }
  }
}

}  // namespace

// ---- VoxelDistanceField ------------------------------------------------------------------------

VoxelDistanceField::VoxelDistanceField(const VoxelGridSpec& grid) : capacity_(grid), grid_(grid) {
  grid_.validate();
  nc_ = grid_.size.array() + 1;
  const std::size_t corners = static_cast<std::size_t>(nc_.x()) *
                              static_cast<std::size_t>(nc_.y()) * static_cast<std::size_t>(nc_.z());
  SAFEMANIP_CHECK(corners < static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()),
                  InvalidArgumentError, "VoxelDistanceField: grid of size ", grid_.size.transpose(),
                  " has too many corners for 32-bit indices");
  distance_.assign(corners, std::numeric_limits<float>::infinity());
  nearest_.assign(corners, -1);
  work_.assign(corners, Work{kInfSq, -1});
  obstacle_.assign(grid_.numVoxels(), 0);
  const std::size_t longest = static_cast<std::size_t>(nc_.maxCoeff());
  tile_in_.assign(longest * kTile, Work{kInfSq, -1});
  tile_out_.assign(longest * kTile, Work{kInfSq, -1});
  env_v_.assign(longest, 0);
  env_a_.assign(longest, 0);
  row_or_.assign(static_cast<std::size_t>(grid_.size.x()), 0);
  row_site_.assign(longest, -1);
  slice_any_.assign(static_cast<std::size_t>(nc_.z()), 0);
}

bool VoxelDistanceField::voxelIsObstacle(int i, int j, int k) const noexcept {
  if (i < 0 || j < 0 || k < 0 || i >= grid_.size.x() || j >= grid_.size.y() ||
      k >= grid_.size.z()) {
    return outsideIsObstacle();
  }
  return obstacle_[static_cast<std::size_t>(i) +
                   static_cast<std::size_t>(grid_.size.x()) *
                       (static_cast<std::size_t>(j) + static_cast<std::size_t>(grid_.size.y()) *
                                                          static_cast<std::size_t>(k))] != 0;
}

Status VoxelDistanceField::build(const VoxelObstacleModel& model, UnknownSpace unknown) noexcept {
  return buildRange(model, unknown, Eigen::Vector3i::Zero(), model.grid().size,
                    unknown != UnknownSpace::kFreeLessConservative);
}

Status VoxelDistanceField::build(const VoxelObstacleModel& model, UnknownSpace unknown,
                                 const Eigen::AlignedBox3d& region) noexcept {
  built_ = false;
  num_sites_ = 0;
  const VoxelGridSpec& g = model.grid();
  if (!region.min().allFinite() || !region.max().allFinite() || region.isEmpty()) {
    return Status::kInvalidInput;
  }
  Eigen::Vector3i lo, hi;
  for (int a = 0; a < 3; ++a) {
    const double l = std::floor((region.min()[a] - g.origin[a]) / g.resolution);
    const double h = std::ceil((region.max()[a] - g.origin[a]) / g.resolution);
    lo[a] = static_cast<int>(std::clamp(l, 0.0, static_cast<double>(g.size[a])));
    hi[a] = static_cast<int>(std::clamp(h, 0.0, static_cast<double>(g.size[a])));
    if (hi[a] <= lo[a]) return Status::kInvalidInput;
  }
  return buildRange(model, unknown, lo, hi, true);
}

Status VoxelDistanceField::buildRange(const VoxelObstacleModel& model, UnknownSpace unknown,
                                      const Eigen::Vector3i& lo, const Eigen::Vector3i& hi,
                                      bool outside) noexcept {
  built_ = false;
  num_sites_ = 0;
  if (model.grid().size != capacity_.size || model.grid().resolution != capacity_.resolution) {
    return Status::kInvalidInput;
  }
  grid_ = model.grid();
  grid_.origin += grid_.resolution * lo.cast<double>();
  grid_.size = hi - lo;
  nc_ = grid_.size.array() + 1;
  unknown_ = unknown;
  outside_obstacle_ = outside;
  stamp_ = model.stamp();
  sequence_ = model.sequence();
  const int nx = grid_.size.x(), ny = grid_.size.y(), nz = grid_.size.z();
  const int cx = nc_.x(), cy = nc_.y(), cz = nc_.z();
  {
    const std::uint8_t* cells = model.rawCells();
    std::size_t v = 0;
    for (int k = 0; k < nz; ++k) {
      for (int j = 0; j < ny; ++j) {
        const std::uint8_t* row =
            cells + model.linearIndex(Eigen::Vector3i(lo.x(), lo.y() + j, lo.z() + k));
        for (int i = 0; i < nx; ++i, ++v) {
          obstacle_[v] = VoxelObstacleModel::cellIsObstacle(row[i], unknown) ? 1 : 0;
        }
      }
    }
  }

  // Pass 1 (x), fused with finding the sites: corner (X, Y, Z) is a site if one of the up to 8
  // voxels (X-1..X, Y-1..Y, Z-1..Z) is an obstacle (voxels outside the grid: `outside`).
  std::uint8_t* row_or = row_or_.data();
  std::int32_t* site_x = row_site_.data();
  const std::size_t nxs = static_cast<std::size_t>(nx);
  std::size_t sites = 0;
  for (int Z = 0; Z < cz; ++Z) {
    for (int Y = 0; Y < cy; ++Y) {
      bool any_outside_row = false;
      const std::uint8_t* rows[4];
      int num_rows = 0;
      for (int dz = -1; dz <= 0; ++dz) {
        for (int dy = -1; dy <= 0; ++dy) {
          const int j = Y + dy, k = Z + dz;
          if (j < 0 || k < 0 || j >= ny || k >= nz) {
            any_outside_row = true;
          } else {
            rows[num_rows++] = obstacle_.data() +
                               nxs * (static_cast<std::size_t>(j) +
                                      static_cast<std::size_t>(ny) * static_cast<std::size_t>(k));
          }
        }
      }
      const bool all_site = any_outside_row && outside;
      bool any = all_site || outside;  // the outside closes every row at both ends
      if (!all_site) {
        std::uint8_t acc = 0;
        for (int i = 0; i < nx; ++i) {
          std::uint8_t o = 0;
          for (int r = 0; r < num_rows; ++r) o |= rows[r][i];
          row_or[i] = o;
          acc |= o;
        }
        any = any || acc != 0;
      }
      Work* w = work_.data() + cornerIndex(0, Y, Z);
      if (Y == 0) slice_any_[static_cast<std::size_t>(Z)] = 0;
      if (any) slice_any_[static_cast<std::size_t>(Z)] = 1;
      if (!any) {
        for (int X = 0; X < cx; ++X) w[X] = Work{kInfSq, -1};
        continue;
      }
      const std::int32_t base = static_cast<std::int32_t>(cornerIndex(0, Y, Z));
      // Forward and backward sweeps for the squared x-distance to the nearest site.
      int last = -1;
      for (int X = 0; X < cx; ++X) {
        bool site;
        if (all_site) {
          site = true;
        } else {
          const bool left = X == 0 ? outside : row_or[X - 1] != 0;
          const bool right = X == nx ? outside : row_or[X] != 0;
          site = left || right;
        }
        if (site) {
          last = X;
          ++sites;
        }
        site_x[X] = last;
      }
      int next = -1;
      for (int X = cx - 1; X >= 0; --X) {
        if (site_x[X] == X) next = X;
        int best = site_x[X];
        if (next >= 0 && (best < 0 || next - X < X - best)) best = next;
        if (best < 0) {
          w[X] = Work{kInfSq, -1};
        } else {
          w[X] = Work{(X - best) * (X - best), base + best};
        }
      }
    }
  }
  num_sites_ = sites;
  const float res_f = static_cast<float>(grid_.resolution);
  if (sites == 0) {
    std::fill(distance_.begin(), distance_.end(), std::numeric_limits<float>::infinity());
    std::fill(nearest_.begin(), nearest_.end(), -1);
    built_ = true;
    return Status::kSuccess;
  }

  // Pass 2 (y) and pass 3 (z) on tiles of kTile neighbouring lines: each step of a line reads
  // kTile consecutive corners instead of one strided one. Pass 3 writes the final field.
  const std::size_t sx = static_cast<std::size_t>(cx);
  const std::size_t sxy = sx * static_cast<std::size_t>(cy);
  for (int pass = 0; pass < 2; ++pass) {
    const int n = pass == 0 ? cy : cz;
    const std::size_t stride = pass == 0 ? sx : sxy;
    const int outer = pass == 0 ? cz : cy;
    const std::size_t outer_stride = pass == 0 ? sxy : sx;
    const bool last_pass = pass == 1;
    for (int o = 0; o < outer; ++o) {
      // A z-slice without sites after pass 1 stays without sites in pass 2.
      if (pass == 0 && slice_any_[static_cast<std::size_t>(o)] == 0) continue;
      for (int x0 = 0; x0 < cx; x0 += kTile) {
        const int b = std::min(kTile, cx - x0);
        const std::size_t start =
            static_cast<std::size_t>(x0) + outer_stride * static_cast<std::size_t>(o);
        bool any[kTile] = {};
        std::size_t idx = start;
        for (int q = 0; q < n; ++q, idx += stride) {
          const Work* src = work_.data() + idx;
          for (int t = 0; t < b; ++t) {
            tile_in_[static_cast<std::size_t>(t) * static_cast<std::size_t>(n) +
                     static_cast<std::size_t>(q)] = src[t];
            any[t] = any[t] || src[t].sq != kInfSq;
          }
        }
        for (int t = 0; t < b; ++t) {
          Work* out = tile_out_.data() + static_cast<std::size_t>(t) * static_cast<std::size_t>(n);
          const Work* in =
              tile_in_.data() + static_cast<std::size_t>(t) * static_cast<std::size_t>(n);
          if (any[t]) {
            envelope1d(in, n, out, env_v_.data(), env_a_.data());
          } else {
            for (int q = 0; q < n; ++q) out[q] = Work{kInfSq, -1};
          }
        }
        idx = start;
        for (int q = 0; q < n; ++q, idx += stride) {
          if (last_pass) {
            float* dst = distance_.data() + idx;
            std::int32_t* site = nearest_.data() + idx;
            for (int t = 0; t < b; ++t) {
              const Work& r = tile_out_[static_cast<std::size_t>(t) * static_cast<std::size_t>(n) +
                                        static_cast<std::size_t>(q)];
              // Single precision: sqrt of an integer below 2^24 is exact to half an ulp.
              dst[t] = r.sq == kInfSq ? std::numeric_limits<float>::infinity()
                                      : res_f * std::sqrt(static_cast<float>(r.sq));
              site[t] = r.site;
            }
          } else {
            Work* dst = work_.data() + idx;
            for (int t = 0; t < b; ++t) {
              dst[t] = tile_out_[static_cast<std::size_t>(t) * static_cast<std::size_t>(n) +
                                 static_cast<std::size_t>(q)];
            }
          }
        }
      }
    }
  }
  built_ = true;
  return Status::kSuccess;
}

double VoxelDistanceField::cornerDistance(const Eigen::Vector3i& corner) const noexcept {
  if (!built_ || (corner.array() < 0).any() || (corner.array() >= nc_.array()).any()) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return static_cast<double>(distance_[cornerIndex(corner.x(), corner.y(), corner.z())]);
}

double VoxelDistanceField::lowerBoundLattice(const Eigen::Vector3d& u,
                                             Eigen::Vector3d* gradient) const noexcept {
  // u is inside [0, size] on every axis. Single precision: the stored distances are floats and
  // the 8 square roots vectorise; the rounding (< 1e-6 m at these scales) is taken off below.
  const int i = std::min(static_cast<int>(u.x()), grid_.size.x() - 1);
  const int j = std::min(static_cast<int>(u.y()), grid_.size.y() - 1);
  const int k = std::min(static_cast<int>(u.z()), grid_.size.z() - 1);
  const float fx = static_cast<float>(u.x() - i), fy = static_cast<float>(u.y() - j),
              fz = static_cast<float>(u.z() - k);
  const float gx = 1.0f - fx, gy = 1.0f - fy, gz = 1.0f - fz;
  const float* d = distance_.data() + cornerIndex(i, j, k);
  const std::size_t sx = static_cast<std::size_t>(nc_.x());
  const std::size_t sxy = sx * static_cast<std::size_t>(nc_.y());
  const float fv[8] = {d[0],   d[1],       d[sx],       d[sx + 1],
                       d[sxy], d[sxy + 1], d[sxy + sx], d[sxy + sx + 1]};
  const float dx2[2] = {fx * fx, gx * gx}, dy2[2] = {fy * fy, gy * gy}, dz2[2] = {fz * fz, gz * gz};
  float r2[8];
  for (int c = 0; c < 8; ++c) r2[c] = dx2[c & 1] + dy2[(c >> 1) & 1] + dz2[(c >> 2) & 1];
  const float res = static_cast<float>(grid_.resolution);
  float best = -std::numeric_limits<float>::infinity();
  for (int c = 0; c < 8; ++c) best = std::max(best, fv[c] - res * std::sqrt(r2[c]));
  if (gradient != nullptr) {
    // Derivatives of the trilinear interpolation of the corner values [m per lattice unit].
    const float wy[2] = {gy, fy}, wz[2] = {gz, fz}, wx[2] = {gx, fx};
    float ddx = 0.0f, ddy = 0.0f, ddz = 0.0f;
    for (int b = 0; b < 2; ++b) {
      for (int a = 0; a < 2; ++a) {
        // corner index = x + 2 y + 4 z
        ddx += wy[a] * wz[b] * (fv[1 + 2 * a + 4 * b] - fv[2 * a + 4 * b]);
        ddy += wx[a] * wz[b] * (fv[a + 2 + 4 * b] - fv[a + 4 * b]);
        ddz += wx[a] * wy[b] * (fv[a + 2 * b + 4] - fv[a + 2 * b]);
      }
    }
    *gradient = Eigen::Vector3d(ddx, ddy, ddz);
    if (!gradient->allFinite()) gradient->setZero();
  }
  const double b = static_cast<double>(best);
  return b - (1e-6 + 1e-6 * std::abs(b));
}

double VoxelDistanceField::distanceLowerBound(const Eigen::Vector3d& point_world) const noexcept {
  Eigen::Vector3d unused;
  return bound(point_world, nullptr, unused);
}

double VoxelDistanceField::distanceLowerBound(const Eigen::Vector3d& point_world,
                                              Eigen::Vector3d& toward_obstacle) const noexcept {
  return bound(point_world, &toward_obstacle, toward_obstacle);
}

double VoxelDistanceField::bound(const Eigen::Vector3d& point_world, Eigen::Vector3d* direction,
                                 Eigen::Vector3d& scratch) const noexcept {
  if (direction != nullptr) direction->setZero();
  if (!built_) return 0.0;  // nothing known: the only safe bound
  if (num_sites_ == 0) return kInf;
  const Eigen::Vector3d u = (point_world - grid_.origin) / grid_.resolution;
  const Eigen::Vector3d n = grid_.size.cast<double>();
  if ((u.array() >= 0.0).all() && (u.array() <= n.array()).all()) {
    const double lb =
        std::max(0.0, lowerBoundLattice(u, direction != nullptr ? &scratch : nullptr));
    if (direction != nullptr) {
      const double g = scratch.norm();
      if (g > 1e-9) {
        *direction = -scratch / g;
      } else {
        direction->setZero();
      }
    }
    return lb;
  }
  if (!u.allFinite()) return 0.0;
  if (outsideIsObstacle()) return 0.0;
  // q, the projection of p onto the grid box, satisfies (p - q).(o - q) <= 0 for every obstacle
  // point o in the box, so |p - o|^2 >= |p - q|^2 + |q - o|^2.
  const Eigen::Vector3d uc = u.cwiseMax(0.0).cwiseMin(n);
  const double gap = grid_.resolution * (u - uc).norm();
  const double at_box = std::max(0.0, lowerBoundLattice(uc, nullptr));
  return std::sqrt(gap * gap + at_box * at_box);
}

bool VoxelDistanceField::closestOnSiteCubes(std::int32_t site, const Eigen::Vector3d& p,
                                            Eigen::Vector3d& out) const noexcept {
  if (site < 0) return false;
  const std::size_t s = static_cast<std::size_t>(site);
  const std::size_t sx = static_cast<std::size_t>(nc_.x());
  const std::size_t sy = static_cast<std::size_t>(nc_.y());
  const int X = static_cast<int>(s % sx), Y = static_cast<int>((s / sx) % sy),
            Z = static_cast<int>(s / (sx * sy));
  double best = kInf;
  bool found = false;
  for (int c = 0; c < 8; ++c) {
    const int i = X - (c & 1), j = Y - ((c >> 1) & 1), k = Z - ((c >> 2) & 1);
    if (!voxelIsObstacle(i, j, k)) continue;
    const Eigen::Vector3d lo = grid_.origin + grid_.resolution * Eigen::Vector3d(i, j, k);
    const Eigen::Vector3d hi = lo.array() + grid_.resolution;
    const Eigen::Vector3d q = p.cwiseMax(lo).cwiseMin(hi);
    const double d = (q - p).squaredNorm();
    if (d < best) {
      best = d;
      out = q;
      found = true;
    }
  }
  return found;
}

bool VoxelDistanceField::nearestObstaclePoint(const Eigen::Vector3d& point_world,
                                              Eigen::Vector3d& point_on_obstacle) const noexcept {
  if (!built_ || num_sites_ == 0 || !point_world.allFinite()) return false;
  const Eigen::Vector3d u = (point_world - grid_.origin) / grid_.resolution;
  const Eigen::Vector3d n = grid_.size.cast<double>();
  const bool inside = (u.array() >= 0.0).all() && (u.array() <= n.array()).all();
  if (!inside && outsideIsObstacle()) {
    point_on_obstacle = point_world;
    return true;
  }
  const Eigen::Vector3d uc = u.cwiseMax(0.0).cwiseMin(n);
  const int i = std::min(static_cast<int>(uc.x()), grid_.size.x() - 1);
  const int j = std::min(static_cast<int>(uc.y()), grid_.size.y() - 1);
  const int k = std::min(static_cast<int>(uc.z()), grid_.size.z() - 1);
  // The corner whose site promises the smallest distance (its distance plus the way to it); its
  // site's obstacle cubes give the point. Other corners only if that site had none (never, as a
  // site is a corner of an obstacle cube).
  const Eigen::Vector3d f = uc - Eigen::Vector3d(i, j, k);
  int order[8];
  double key[8];
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d off(c & 1, (c >> 1) & 1, (c >> 2) & 1);
    const std::size_t corner = cornerIndex(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
    key[c] = static_cast<double>(distance_[corner]) + grid_.resolution * (f - off).norm();
    order[c] = c;
  }
  std::sort(order, order + 8, [&](int a, int b) { return key[a] < key[b]; });
  for (const int c : order) {
    const std::size_t corner = cornerIndex(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
    if (closestOnSiteCubes(nearest_[corner], point_world, point_on_obstacle)) return true;
  }
  return false;
}

// ---- RobotVoxelDistance -----------------------------------------------------------------------

namespace {

enum class ElementKind : std::uint8_t { kBall, kInterval, kCell };

struct Element {
  Eigen::Vector3d c;  // centre, shape frame
  Eigen::Vector3d h;  // half extents (cell), h.z() = half length (interval)
  double rho;         // radius of the enclosing ball [m]
  double lb;          // lower bound of the element's distance [m]
  double excess;      // how far the ball may reach beyond the padded shape [m]
  double far;         // lower bound of the field at the centre [m]
  Eigen::Vector3d u;  // shape frame: direction of steepest descent of the field, or 0
  ElementKind kind;
};

struct ShapeWork {
  detail::LocalShape local;
  Eigen::Isometry3d world_T_shape;
  int link;
  int attached;
  double root_lb;
};

// Branch-and-bound state of one link. The link's distance is min(value, pruned); `upper` is the
// distance of an actual pair of a robot point and an obstacle point (the nearest points).
struct LinkBest {
  double value = std::numeric_limits<double>::infinity();   // smallest leaf bound
  double pruned = std::numeric_limits<double>::infinity();  // smallest bound of an element
                                                            // dropped for reaching upper - tol
  double upper = std::numeric_limits<double>::infinity();
  int shape = -1;  // shape of the nearest pair (index into the query's shapes)
  Eigen::Vector3d on_robot = Eigen::Vector3d::Zero();
  Eigen::Vector3d on_obstacle = Eigen::Vector3d::Zero();

  double distance() const noexcept { return std::min(value, pruned); }
};

constexpr std::size_t kStackCapacity = 4096;

}  // namespace

struct RobotVoxelDistance::Impl {
  // Convex hulls of link meshes, by link and geometry index (nullptr: primitive).
  std::vector<std::vector<const detail::ConvexPolytope*>> link_polys;
  std::vector<std::unique_ptr<detail::ConvexPolytope>> polys;
  // Hulls of attached meshes, by mesh address.
  // Kept alive here, so that an address is never reused for another mesh.
  std::vector<std::pair<std::shared_ptr<const Mesh>, std::unique_ptr<detail::ConvexPolytope>>>
      attached_polys;

  std::vector<PlacedShape> placed;
  std::vector<ShapeWork> work;
  std::vector<int> order;
  std::vector<LinkBest> link_best;
  std::vector<Element> stack;
  std::size_t elements = 0;

  const detail::ConvexPolytope* attachedPoly(const Mesh* mesh) const noexcept {
    for (const auto& e : attached_polys) {
      if (e.first.get() == mesh) return e.second.get();
    }
    return nullptr;
  }

  // Fills `w` for one placed shape; false if the shape is unusable (mesh without vertices).
  bool prepareShape(const Shape& shape, const Eigen::Isometry3d& world_T_shape, double padding,
                    const detail::ConvexPolytope* poly, ShapeWork& w) const noexcept;
  // Branch and bound over one shape, updating the link's state `b`.
  void refineShape(const VoxelDistanceField& field, int shape_index, const ShapeWork& w,
                   double tolerance, double max_distance, LinkBest& b) noexcept;
};

bool RobotVoxelDistance::Impl::prepareShape(const Shape& shape,
                                            const Eigen::Isometry3d& world_T_shape, double padding,
                                            const detail::ConvexPolytope* poly,
                                            ShapeWork& w) const noexcept {
  w.world_T_shape = world_T_shape;
  if (shape.type == ShapeType::kMesh && poly == nullptr) {
    // Unprepared mesh: the box bounding its vertices in the mesh frame (conservative).
    if (!shape.mesh || shape.mesh->vertices.empty()) return false;
    Eigen::Vector3d lo = shape.mesh->vertices.front(), hi = lo;
    for (const Eigen::Vector3d& p : shape.mesh->vertices) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    Shape box;
    box.type = ShapeType::kBox;
    box.box_size = (hi - lo).cwiseMax(Eigen::Vector3d::Constant(1e-9));
    w.local = detail::makeLocalShape(box, padding, nullptr);
    w.world_T_shape = world_T_shape * Eigen::Translation3d(0.5 * (lo + hi));
    return true;
  }
  w.local = detail::makeLocalShape(shape, padding, shape.type == ShapeType::kMesh ? poly : nullptr);
  return true;
}

void RobotVoxelDistance::Impl::refineShape(const VoxelDistanceField& field, int shape_index,
                                           const ShapeWork& w, double tolerance,
                                           double max_distance, LinkBest& b) noexcept {
  // The elements cover the unpadded shape S; the padding comes off every bound, since
  // d(S + B(pad), O) = max(d(S, O) - pad, 0) for convex S. (Cells of the padded shape's box would
  // include its rounded-off edges and corners, which the padded shape does not.)
  const detail::LocalShape& padded = w.local;
  const double pad = padded.padding;
  detail::LocalShape s = padded;
  s.padding = 0.0;
  s.lo.array() += pad;
  s.hi.array() -= pad;
  s.bounding_radius -= pad;
  std::size_t top = 0;
  Element* st = stack.data();
  const Eigen::Isometry3d shape_T_world = w.world_T_shape.inverse();
  // An actual pair near the element: the obstacle point the field offers for its centre, the
  // padded shape's point nearest to that, and the obstacle point nearest to this one.
  auto improve_upper = [&](const Eigen::Vector3d& c_local) {
    Eigen::Vector3d o;
    if (!field.nearestObstaclePoint(w.world_T_shape * c_local, o)) return;
    const Eigen::Vector3d x =
        w.world_T_shape * detail::closestPointPadded(padded, shape_T_world * o);
    Eigen::Vector3d o2;
    if (!field.nearestObstaclePoint(x, o2)) o2 = o;
    const double d = std::min((x - o).norm(), (x - o2).norm());
    if (d < b.upper) {
      b.upper = d;
      b.shape = shape_index;
      b.on_robot = x;
      b.on_obstacle = (x - o).norm() <= (x - o2).norm() ? o : o2;
    }
  };
  // Whether an element still matters: below the smallest leaf bound (else it cannot lower the
  // result) and below upper - tolerance (else the result is within tolerance anyway; its bound
  // is kept in `pruned` so that the result stays a lower bound).
  auto keep = [&](const Element& e) -> bool {
    if (e.lb >= std::min(b.value, max_distance)) return false;
    if (e.lb >= b.upper - tolerance) {
      b.pruned = std::min(b.pruned, e.lb);
      return false;
    }
    return true;
  };
  auto leaf = [&](const Element& e) {
    b.value = std::min(b.value, e.lb);
    improve_upper(e.c);
  };
  // A full stack makes the element a leaf: its bound is valid, only less tight.
  auto push = [&](const Element& e) {
    if (top < kStackCapacity) {
      st[top++] = e;
    } else {
      leaf(e);
    }
  };
  // Enclosing radius and excess of a cell; false if the cell misses the shape.
  auto cell_ball = [&](const Eigen::Vector3d& c, const Eigen::Vector3d& h, double& rho,
                       double& excess) -> bool {
    rho = h.norm();
    if (s.kind == detail::LocalKind::kCylinder) {
      const double rxy =
          std::min(detail::norm2(h.x(), h.y()), detail::norm2(c.x(), c.y()) + s.radius);
      rho = std::min(rho, detail::norm2(rxy, h.z()));
    }
    const double sd = detail::signedDistance(s, c);
    if (sd > rho) return false;
    excess = rho + sd;
    return true;
  };
  auto make = [&](ElementKind kind, const Eigen::Vector3d& c, const Eigen::Vector3d& h,
                  Element& e) -> bool {
    e.kind = kind;
    e.c = c;
    e.h = h;
    if (kind == ElementKind::kBall) {
      e.rho = h.x();
      e.excess = 0.0;
    } else if (kind == ElementKind::kInterval) {
      e.rho = detail::norm2(s.radius, h.z());
      e.excess = e.rho - s.radius;
    } else if (!cell_ball(c, h, e.rho, e.excess)) {
      return false;
    }
    ++elements;
    Eigen::Vector3d toward;
    e.far = field.distanceLowerBound(w.world_T_shape * c, toward);
    e.lb = e.far - e.rho - pad;
    e.u = w.world_T_shape.linear().transpose() * toward;
    return keep(e);
  };
  // Boxes far from the obstacles (field at least kFar times the cell's radius): the obstacles
  // look like a plane across u, and the ball bound loses rho - h.|u| against the cell's own
  // extent in that direction, provided the cell's extreme point in that direction belongs to
  // the box. Cells then stay thick towards the obstacles, and a large face opposite a
  // wall needs few of them. (Near obstacles, and for curved shapes, only the generic excess
  // counts.)
  constexpr double kFar = 3.0;
  auto far_excess = [&](const Element& e) -> double {
    if (s.kind != detail::LocalKind::kBox || e.u.isZero() || e.far < kFar * e.rho) return kInf;
    const Eigen::Vector3d sign(e.u.x() >= 0 ? 1.0 : -1.0, e.u.y() >= 0 ? 1.0 : -1.0,
                               e.u.z() >= 0 ? 1.0 : -1.0);
    if (detail::signedDistance(s, e.c + e.h.cwiseProduct(sign)) > 1e-12) return kInf;
    return e.rho - e.h.dot(e.u.cwiseAbs());
  };
  // Roots, after a first pair from the shape's centre.
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  improve_upper(0.5 * (s.lo + s.hi));
  Element e{};
  switch (s.kind) {
    case detail::LocalKind::kSphere:
      if (make(ElementKind::kBall, zero, Eigen::Vector3d(s.radius, 0, 0), e)) push(e);
      break;
    case detail::LocalKind::kCapsule: {
      const Eigen::Vector3d r(s.radius, 0, 0);
      if (make(ElementKind::kBall, Eigen::Vector3d(0, 0, s.half_length), r, e)) push(e);
      if (s.half_length > 0.0) {
        if (make(ElementKind::kBall, Eigen::Vector3d(0, 0, -s.half_length), r, e)) push(e);
        if (make(ElementKind::kInterval, zero, Eigen::Vector3d(0, 0, s.half_length), e)) push(e);
      }
      break;
    }
    default:
      if (make(ElementKind::kCell, 0.5 * (s.lo + s.hi), 0.5 * (s.hi - s.lo), e)) push(e);
      break;
  }

  while (top > 0) {
    const Element cur = st[--top];
    if (!keep(cur)) continue;         // the bounds moved since it was pushed
    if (b.distance() <= 0.0) return;  // contact: nothing can be lower
    if (cur.excess <= tolerance || cur.rho <= 0.5 * tolerance || top + 2 > kStackCapacity ||
        far_excess(cur) <= 0.5 * tolerance) {
      leaf(cur);
      continue;
    }
    Element a{}, c{};
    bool ha = false, hc = false;
    if (cur.kind == ElementKind::kInterval) {
      const double hz = 0.5 * cur.h.z();
      const Eigen::Vector3d hh(0, 0, hz);
      ha = make(ElementKind::kInterval, cur.c - hh, hh, a);
      hc = make(ElementKind::kInterval, cur.c + hh, hh, c);
    } else {
      int axis;
      cur.h.maxCoeff(&axis);
      if (s.kind == detail::LocalKind::kBox && !cur.u.isZero() && cur.far >= kFar * cur.rho) {
        // In the far field: halve the axis that leaves the smallest directional loss, so that
        // cells stay long towards the obstacles and get thin across.
        const Eigen::Vector3d au = cur.u.cwiseAbs();
        double best_loss = kInf;
        for (int k = 0; k < 3; ++k) {
          Eigen::Vector3d h2 = cur.h;
          h2[k] *= 0.5;
          const double loss = h2.norm() - h2.dot(au);
          if (loss < best_loss - 1e-12) {
            best_loss = loss;
            axis = k;
          }
        }
      }
      Eigen::Vector3d hh = cur.h;
      hh[axis] *= 0.5;
      Eigen::Vector3d off = Eigen::Vector3d::Zero();
      off[axis] = hh[axis];
      ha = make(ElementKind::kCell, cur.c - off, hh, a);
      hc = make(ElementKind::kCell, cur.c + off, hh, c);
    }
    // Depth first, nearest first: the smaller bound goes on top.
    if (ha && hc) {
      if (a.lb < c.lb) std::swap(a, c);
      push(a);
      push(c);
    } else if (ha) {
      push(a);
    } else if (hc) {
      push(c);
    }
  }
}

RobotVoxelDistance::RobotVoxelDistance(const RobotModel& model)
    : model_(&model), impl_(std::make_unique<Impl>()) {
  const std::vector<LinkInfo>& links = model.links();
  impl_->link_polys.resize(links.size());
  std::size_t num_shapes = 0;
  for (std::size_t l = 0; l < links.size(); ++l) {
    const std::vector<CollisionGeometry>& geoms = links[l].collision;
    impl_->link_polys[l].assign(geoms.size(), nullptr);
    num_shapes += geoms.size();
    for (std::size_t g = 0; g < geoms.size(); ++g) {
      const Shape& shape = geoms[g].shape;
      if (shape.type != ShapeType::kMesh) continue;
      SAFEMANIP_CHECK(shape.mesh && !shape.mesh->vertices.empty(), ModelError, "link '",
                      links[l].name, "' collision geometry ", g,
                      (geoms[g].name.empty() ? "" : " ('" + geoms[g].name + "')"),
                      ": mesh without vertices");
      impl_->polys.push_back(std::make_unique<detail::ConvexPolytope>(detail::convexHull(
          shape.mesh->vertices, "link '" + links[l].name + "' mesh " + shape.mesh->source)));
      impl_->link_polys[l][g] = impl_->polys.back().get();
    }
  }
  const std::size_t room = num_shapes + 16;  // a few attached objects without allocation
  impl_->placed.reserve(room);
  impl_->work.resize(room);
  impl_->order.reserve(room);
  impl_->link_best.resize(links.size());
  impl_->stack.resize(kStackCapacity);
}

RobotVoxelDistance::~RobotVoxelDistance() = default;
RobotVoxelDistance::RobotVoxelDistance(RobotVoxelDistance&&) noexcept = default;
RobotVoxelDistance& RobotVoxelDistance::operator=(RobotVoxelDistance&&) noexcept = default;

void RobotVoxelDistance::prepare(const AttachedObjects& attached) {
  for (const AttachedObject& o : attached.objects()) {
    if (o.shape.type != ShapeType::kMesh) continue;
    SAFEMANIP_CHECK(o.shape.mesh && !o.shape.mesh->vertices.empty(), ModelError,
                    "attached object '", o.name, "': mesh without vertices");
    if (impl_->attachedPoly(o.shape.mesh.get()) != nullptr) continue;
    impl_->attached_polys.emplace_back(
        o.shape.mesh, std::make_unique<detail::ConvexPolytope>(detail::convexHull(
                          o.shape.mesh->vertices, "attached object '" + o.name + "'")));
  }
  const std::size_t room = impl_->placed.capacity() + attached.objects().size();
  impl_->placed.reserve(room);
  if (impl_->work.size() < room) impl_->work.resize(room);
  impl_->order.reserve(room);
}

void RobotVoxelDistance::prepare(const std::shared_ptr<const Mesh>& mesh) {
  SAFEMANIP_CHECK(mesh && !mesh->vertices.empty(), ModelError, "mesh '",
                  (mesh ? mesh->source : std::string("null")), "': mesh without vertices");
  if (impl_->attachedPoly(mesh.get()) != nullptr) return;
  impl_->attached_polys.emplace_back(
      mesh, std::make_unique<detail::ConvexPolytope>(
                detail::convexHull(mesh->vertices, "mesh '" + mesh->source + "'")));
}

Eigen::AlignedBox3d RobotVoxelDistance::robotBounds(const KinematicsData& data,
                                                    const AttachedObjects* attached) noexcept {
  Eigen::AlignedBox3d box;  // empty
  if (data.world_T_link.size() != static_cast<std::size_t>(model_->numLinks())) return box;
  Impl& im = *impl_;
  placeRobotShapes(*model_, data, attached, im.placed);
  if (im.work.size() < im.placed.size()) im.work.resize(im.placed.size());
  for (std::size_t i = 0; i < im.placed.size(); ++i) {
    const PlacedShape& p = im.placed[i];
    const detail::ConvexPolytope* poly = nullptr;
    if (p.shape->type == ShapeType::kMesh) {
      poly = p.attached >= 0 ? im.attachedPoly(p.shape->mesh.get())
                             : im.link_polys[static_cast<std::size_t>(p.link)]
                                            [static_cast<std::size_t>(p.geometry)];
    }
    ShapeWork& w = im.work[i];
    if (!im.prepareShape(*p.shape, p.world_T_shape, p.padding, poly, w)) continue;
    const Eigen::Vector3d c = w.world_T_shape.translation();
    box.extend(Eigen::Vector3d(c.array() - w.local.bounding_radius));
    box.extend(Eigen::Vector3d(c.array() + w.local.bounding_radius));
  }
  return box;
}

std::size_t RobotVoxelDistance::lastElementCount() const noexcept { return impl_->elements; }

Status RobotVoxelDistance::computeDistance(const VoxelDistanceField& field,
                                           const KinematicsData& data,
                                           const AttachedObjects* attached,
                                           const VoxelDistanceRequest& request,
                                           RobotDistanceResult& result) noexcept {
  const RobotModel& model = *model_;
  const int num_links = model.numLinks();
  if (!field.built() || std::isnan(request.max_distance) || std::isnan(request.tolerance) ||
      data.world_T_link.size() != static_cast<std::size_t>(num_links)) {
    return Status::kInvalidInput;
  }
  for (const Eigen::Isometry3d& T : data.world_T_link) {
    if (!T.matrix().allFinite()) return Status::kInvalidInput;
  }
  Impl& im = *impl_;
  im.elements = 0;
  placeRobotShapes(model, data, attached, im.placed);
  const std::size_t n = im.placed.size();
  if (im.work.size() < n) im.work.resize(n);  // only with more attached objects than prepared
  const double tol = request.tolerance > 0.0 ? request.tolerance : 0.25 * field.grid().resolution;
  const double max_d = request.max_distance;

  im.order.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const PlacedShape& p = im.placed[i];
    ShapeWork& w = im.work[i];
    const detail::ConvexPolytope* poly = nullptr;
    if (p.shape->type == ShapeType::kMesh) {
      poly = p.attached >= 0 ? im.attachedPoly(p.shape->mesh.get())
                             : im.link_polys[static_cast<std::size_t>(p.link)]
                                            [static_cast<std::size_t>(p.geometry)];
    }
    if (!im.prepareShape(*p.shape, p.world_T_shape, p.padding, poly, w))
      return Status::kInvalidInput;
    w.link = p.link;
    w.attached = p.attached;
    w.root_lb = field.distanceLowerBound(w.world_T_shape.translation()) - w.local.bounding_radius;
    im.order.push_back(static_cast<int>(i));
  }
  std::sort(im.order.begin(), im.order.end(), [&](int a, int b) {
    return im.work[static_cast<std::size_t>(a)].root_lb <
           im.work[static_cast<std::size_t>(b)].root_lb;
  });
  for (LinkBest& b : im.link_best) b = LinkBest{};
  for (const int i : im.order) {
    const ShapeWork& w = im.work[static_cast<std::size_t>(i)];
    LinkBest& b = im.link_best[static_cast<std::size_t>(w.link)];
    if (w.root_lb >= std::min(b.value, max_d)) continue;
    if (w.root_lb >= b.upper - tol) {
      b.pruned = std::min(b.pruned, w.root_lb);
      continue;
    }
    im.refineShape(field, i, w, tol, max_d, b);
  }

  result.reset(num_links);
  for (int l = 0; l < num_links; ++l) {
    const LinkBest& b = im.link_best[static_cast<std::size_t>(l)];
    const double dist = b.distance();
    if (b.shape < 0 || !(dist < max_d)) continue;
    LinkDistance d;
    d.link = l;
    d.distance = std::max(0.0, dist);
    d.source = ObstacleSource::kVoxelModel;
    d.index = -1;
    d.attached = im.work[static_cast<std::size_t>(b.shape)].attached;
    d.point_on_robot = b.on_robot;
    d.point_on_obstacle = b.on_obstacle;
    result.offer(d);
  }
  result.finalize(model);
  return Status::kSuccess;
}

Status RobotVoxelDistance::shapeDistance(const VoxelDistanceField& field, const Shape& shape,
                                         const Eigen::Isometry3d& world_T_shape, double padding,
                                         const VoxelDistanceRequest& request,
                                         LinkDistance& out) noexcept {
  out = LinkDistance{};
  if (!field.built() || !world_T_shape.matrix().allFinite() || std::isnan(request.max_distance) ||
      std::isnan(request.tolerance) || !(padding >= 0.0)) {
    return Status::kInvalidInput;
  }
  if (shape.type == ShapeType::kMesh && (!shape.mesh || shape.mesh->vertices.empty())) {
    return Status::kInvalidInput;
  }
  Impl& im = *impl_;
  im.elements = 0;
  if (im.work.empty()) im.work.resize(1);
  ShapeWork& w = im.work[0];
  const detail::ConvexPolytope* poly =
      shape.type == ShapeType::kMesh ? im.attachedPoly(shape.mesh.get()) : nullptr;
  if (!im.prepareShape(shape, world_T_shape, padding, poly, w)) return Status::kInvalidInput;
  w.link = -1;
  w.attached = -1;
  const double tol = request.tolerance > 0.0 ? request.tolerance : 0.25 * field.grid().resolution;
  LinkBest b;
  im.refineShape(field, 0, w, tol, request.max_distance, b);
  out.link = -1;
  const double dist = b.distance();
  if (b.shape < 0 || !(dist < request.max_distance)) return Status::kSuccess;
  out.distance = std::max(0.0, dist);
  out.source = ObstacleSource::kVoxelModel;
  out.point_on_robot = b.on_robot;
  out.point_on_obstacle = b.on_obstacle;
  return Status::kSuccess;
}

}  // namespace safemanip
