// The voxel sets of one depth image: P from the obstacle pixels, and O, R, V, F per voxel from the
// minimum of the measured depths (minus the noise bound) over the voxel's whole footprint, read
// from min-pyramids of the image.

#include <algorithm>
#include <cmath>
#include <limits>

#include "sensor_kernels.hpp"

namespace safemanip::detail {

// ---- MinPyramid ---------------------------------------------------------------------------------

void MinPyramid::resize(int width, int height) {
  width_ = std::max(width, 0);
  height_ = std::max(height, 0);
  widths_.clear();
  heights_.clear();
  offset_.clear();
  std::size_t total = 0;
  int w = std::max(width_, 1), h = std::max(height_, 1);
  for (;;) {
    widths_.push_back(w);
    heights_.push_back(h);
    offset_.push_back(total);
    total += static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    if (w == 1 && h == 1) break;
    w = (w + 1) / 2;
    h = (h + 1) / 2;
  }
  if (data_.size() < total) data_.resize(total);
}

void MinPyramid::build() noexcept {
  for (std::size_t l = 1; l < offset_.size(); ++l) {
    const int wf = widths_[l - 1], hf = heights_[l - 1];
    const int w = widths_[l], h = heights_[l];
    const float* fine = data_.data() + offset_[l - 1];
    float* coarse = data_.data() + offset_[l];
    for (int y = 0; y < h; ++y) {
      const float* r0 = fine + static_cast<std::size_t>(2 * y) * static_cast<std::size_t>(wf);
      const float* r1 = 2 * y + 1 < hf ? r0 + wf : r0;
      float* out = coarse + static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
      const int pairs = wf / 2;
      for (int x = 0; x < pairs; ++x) {
        out[x] = std::min(std::min(r0[2 * x], r0[2 * x + 1]), std::min(r1[2 * x], r1[2 * x + 1]));
      }
      if (pairs < w) out[pairs] = std::min(r0[2 * pairs], r1[2 * pairs]);
    }
  }
}

bool MinPyramid::descend(int level, int stop, int cx, int cy, int u0, int v0, int u1, int v1,
                         float threshold) const noexcept {
  const std::size_t l = static_cast<std::size_t>(level);
  const float m = data_[offset_[l] + static_cast<std::size_t>(cy) * static_cast<std::size_t>(widths_[l]) +
                        static_cast<std::size_t>(cx)];
  if (!(m <= threshold)) return false;
  if (level == 0) return true;  // a pixel that meets the rectangle lies in it
  const int px0 = cx << level, py0 = cy << level;
  const int px1 = std::min(((cx + 1) << level) - 1, width_ - 1);
  const int py1 = std::min(((cy + 1) << level) - 1, height_ - 1);
  if (px0 >= u0 && px1 <= u1 && py0 >= v0 && py1 <= v1) return true;  // wholly inside
  if (level <= stop) return true;  // straddles the border: the superset answers (conservative)
  const int cl = level - 1;
  const int wc = widths_[l - 1], hc = heights_[l - 1];
  for (int dy = 0; dy < 2; ++dy) {
    const int ccy = 2 * cy + dy;
    if (ccy >= hc) break;
    if ((ccy << cl) > v1 || (((ccy + 1) << cl) - 1) < v0) continue;
    for (int dx = 0; dx < 2; ++dx) {
      const int ccx = 2 * cx + dx;
      if (ccx >= wc) break;
      if ((ccx << cl) > u1 || (((ccx + 1) << cl) - 1) < u0) continue;
      if (descend(cl, stop, ccx, ccy, u0, v0, u1, v1, threshold)) return true;
    }
  }
  return false;
}

bool MinPyramid::anyAtMost(int u0, int v0, int u1, int v1, float threshold) const noexcept {
  u0 = std::max(u0, 0);
  v0 = std::max(v0, 0);
  u1 = std::min(u1, width_ - 1);
  v1 = std::min(v1, height_ - 1);
  if (u0 > u1 || v0 > v1) return false;
  if (!(globalMin() <= threshold)) return false;
  // A pixel of the rectangle at or below the threshold makes the descent below answer yes (the
  // cells holding it are never dropped): its centre pixel decides at once behind surfaces.
  const int um = (u0 + u1) / 2, vm = (v0 + v1) / 2;
  if (data_[static_cast<std::size_t>(vm) * static_cast<std::size_t>(width_) +
            static_cast<std::size_t>(um)] <= threshold) {
    return true;
  }
  int level = 0;
  while ((u1 >> level) - (u0 >> level) > 1 || (v1 >> level) - (v0 >> level) > 1) ++level;
  const int stop = std::max(level - kRefineLevels, 0);
  for (int cy = v0 >> level; cy <= v1 >> level; ++cy) {
    for (int cx = u0 >> level; cx <= u1 >> level; ++cx) {
      if (descend(level, stop, cx, cy, u0, v0, u1, v1, threshold)) return true;
    }
  }
  return false;
}

// ---- depth images -------------------------------------------------------------------------------

namespace {

// Voxels whose nearest corner is closer to the camera plane than this are treated as reaching
// behind the camera [m]: no V, no F, and their O / R query covers the whole image (a superset of
// their footprint).
constexpr float kMinDepth = 1e-3f;

// Narrows [lo, hi] (voxel indices i along a row) to the voxels whose cube reaches the half-space
// n.q >= c, where max over the cube of voxel i of n.q = a + i b (exact: the maximum of a linear
// function over a box is at a corner, and it is linear in i). Rounded outwards by one voxel.
inline void narrowToHalfSpace(double a, double b, double c, int n, int& lo, int& hi) noexcept {
  if (b == 0.0) {
    if (!(a >= c)) hi = lo - 1;
    return;
  }
  const double t = std::min(std::max((c - a) / b, -2.0), static_cast<double>(n) + 1.0);
  if (b > 0.0) {
    lo = std::max(lo, static_cast<int>(std::ceil(t)) - 1);
  } else {
    hi = std::min(hi, static_cast<int>(std::floor(t)) + 1);
  }
}

// floor(x) for |x| < 2^31 (truncation corrected for negative non-integers): the same value as
// std::floor, without its general-range code path.
inline int floorSmall(float x) noexcept {
  const int t = static_cast<int>(x);
  return t - (x < static_cast<float>(t) ? 1 : 0);
}

// A half-space n.q >= c of the camera frame and the maximum of n.q over the cube of voxel
// (i, j, k) written as a0 + i b + j by + k bz.
struct RowHalfSpace {
  double a0 = 0.0, b = 0.0, by = 0.0, bz = 0.0, c = 0.0;
  RowHalfSpace() = default;
  RowHalfSpace(const Eigen::Vector3d& n, double c_in, const Eigen::Vector3d& q0,
               const Eigen::Vector3d& ex, const Eigen::Vector3d& ey, const Eigen::Vector3d& ez)
      : a0(n.dot(q0) + std::max(0.0, n.dot(ex)) + std::max(0.0, n.dot(ey)) +
           std::max(0.0, n.dot(ez))),
        b(n.dot(ex)),
        by(n.dot(ey)),
        bz(n.dot(ez)),
        c(c_in) {}
  void narrow(int j, int k, int n, int& lo, int& hi) const noexcept {
    narrowToHalfSpace(a0 + static_cast<double>(j) * by + static_cast<double>(k) * bz, b, c, n, lo,
                      hi);
  }
};

}  // namespace

void depthImageSets(const DepthImage& image, const RangeNoiseBound& noise,
                    const Eigen::Isometry3d& grid_T_sensor, SetScratch& s,
                    SensorVoxelSets& out) noexcept {
  const CameraIntrinsics& K = image.intrinsics;
  const int W = K.width, H = K.height;
  const VoxelGridSpec& g = out.grid();
  std::uint8_t* bits = out.bits();
  const double range_max = image.range_max;
  const float inf = std::numeric_limits<float>::infinity();

  // 1. Level 0 of the three pyramids (branch-free selects), then P (with O) from the obstacle
  // pixels.
  float* all = s.all.base();
  float* obs = s.obstacle.base();
  float* rob = s.robot.base();
  const float no_return_value = static_cast<float>(range_max - noise.at(range_max));
  const std::size_t num_pixels = static_cast<std::size_t>(W) * static_cast<std::size_t>(H);
  const float* depth = image.depth.data();
  const RayClass* classes = s.classes.data();
  for (std::size_t idx = 0; idx < num_pixels; ++idx) {
    const RayClass c = classes[idx];
    const double d = static_cast<double>(depth[idx]);
    const float measured = static_cast<float>(d - noise.at(d));  // NaN / inf only if unused
    const float value = c == RayClass::kInvalid    ? -inf
                        : c == RayClass::kNoReturn ? no_return_value
                                                   : measured;
    all[idx] = value;
    obs[idx] = c == RayClass::kObstacle ? value : inf;
    rob[idx] = c == RayClass::kRobot ? value : inf;
  }
  // P: the voxel index of p = t + d (ray_row + u ray_u) is floor((p - origin) / resolution)
  // (markPoint). The fractional voxel coordinate is evaluated as the equivalent affine map
  // f = a + d (b_row + u b_u), which differs from markPoint's by rounding only (< 1e-9 voxels
  // here); a point that lands within kGuard of a voxel border is handed to markPoint itself, so
  // that P is exactly markPoint's.
  const Eigen::Matrix3d R = grid_T_sensor.linear();
  const Eigen::Vector3d t = grid_T_sensor.translation();
  const Eigen::Vector3d ray0 = R * Eigen::Vector3d(-K.cx / K.fx, -K.cy / K.fy, 1.0);
  const Eigen::Vector3d ray_u = R.col(0) / K.fx, ray_v = R.col(1) / K.fy;
  {
    constexpr double kGuard = 1e-6;
    const double inv_res = 1.0 / g.resolution;
    const Eigen::Vector3d a = (t - g.origin) * inv_res;
    const Eigen::Vector3d b_u = ray_u * inv_res;
    const double nxd = static_cast<double>(g.size.x()), nyd = static_cast<double>(g.size.y());
    const double nzd = static_cast<double>(g.size.z());
    const std::size_t sx = static_cast<std::size_t>(g.size.x());
    const std::size_t sxy = sx * static_cast<std::size_t>(g.size.y());
    // Inside (kGuard, n - kGuard) with the fraction at least kGuard from 0 and 1.
    const auto clear_of_borders = [](double f, double n) noexcept {
      if (!(f > kGuard && f < n - kGuard)) return false;
      const double fr = f - static_cast<double>(static_cast<int>(f));
      return fr > kGuard && fr < 1.0 - kGuard;
    };
    for (int v = 0; v < H; ++v) {
      const std::size_t row = static_cast<std::size_t>(v) * static_cast<std::size_t>(W);
      const Eigen::Vector3d ray_row = ray0 + static_cast<double>(v) * ray_v;
      const Eigen::Vector3d b_row = ray_row * inv_res;
      for (int u = 0; u < W; ++u) {
        const std::size_t idx = row + static_cast<std::size_t>(u);
        if (classes[idx] != RayClass::kObstacle) continue;
        const double d = static_cast<double>(depth[idx]);
        const double ud = static_cast<double>(u);
        const double gx = a.x() + d * (b_row.x() + ud * b_u.x());
        const double gy = a.y() + d * (b_row.y() + ud * b_u.y());
        const double gz = a.z() + d * (b_row.z() + ud * b_u.z());
        if (gx < -kGuard || gy < -kGuard || gz < -kGuard || gx > nxd + kGuard ||
            gy > nyd + kGuard || gz > nzd + kGuard) {
          continue;  // clearly outside the grid
        }
        if (clear_of_borders(gx, nxd) && clear_of_borders(gy, nyd) && clear_of_borders(gz, nzd)) {
          const std::size_t vi = static_cast<std::size_t>(gx) +
                                 sx * static_cast<std::size_t>(gy) +
                                 sxy * static_cast<std::size_t>(gz);
          bits[vi] |= static_cast<std::uint8_t>(kSetP | kSetO);
        } else {
          markPoint(g, t + d * (ray_row + ud * ray_u), bits);
        }
      }
    }
  }
  s.all.build();
  s.obstacle.build();
  s.robot.build();
  const float obs_min = s.obstacle.globalMin(), rob_min = s.robot.globalMin();

  // 2. The corner lattice in the camera frame: q(i, j, k) = q0 + i ex + j ey + k ez.
  const Eigen::Isometry3d sensor_T_grid = grid_T_sensor.inverse();
  const Eigen::Vector3d q0 = sensor_T_grid * g.origin;
  const Eigen::Vector3d ex = sensor_T_grid.linear().col(0) * g.resolution;
  const Eigen::Vector3d ey = sensor_T_grid.linear().col(1) * g.resolution;
  const Eigen::Vector3d ez = sensor_T_grid.linear().col(2) * g.resolution;
  const int nx = g.size.x(), ny = g.size.y(), nz = g.size.z();
  const int cxn = nx + 1, cyn = ny + 1;
  const double fx = K.fx, fy = K.fy, cx = K.cx, cy = K.cy;
  const float u_lo_img = -0.5f, u_hi_img = static_cast<float>(W) - 0.5f;
  const float v_lo_img = -0.5f, v_hi_img = static_cast<float>(H) - 0.5f;
  const float zmax_view = static_cast<float>(range_max);

  // 3. Culling per voxel row (j, k): the voxels i that can get a bit form at most two intervals,
  // processed as their hull. A voxel gets no bit unless
  //  (a) its cube reaches z >= kMinDepth (the loop below skips voxels with all corners at
  //      z <= kMinDepth), and
  //  (b) either it lies wholly in front (all corners at z > kMinDepth) and its cube reaches each
  //      of the four half-spaces u >= -1/2, u <= W - 1/2, v >= -1/2, v <= H - 1/2 (for z > 0
  //      the plane through the camera centre and an image border; a cube wholly on the outer
  //      side has every corner projected beyond that border, so the loop finds umax < -1/2,
  //      umin > W - 1/2, ... and skips it), or it reaches z <= kMinDepth and its far side
  //      z_max + kDepthSlack reaches the smallest obstacle or robot value (a voxel reaching
  //      behind the camera gets O or R only from those global minima, nothing else).
  // Each condition is a half-space n.q >= c whose cube test is linear in i (RowHalfSpace). The
  // tests are made with a margin of a quarter voxel (c - margin): the loop's float comparisons
  // err by less than 1e-6 m, so no voxel that the loop would give a bit is skipped.
  const double margin = 0.25 * g.resolution;
  const RowHalfSpace near_side(Eigen::Vector3d::UnitZ(),
                               static_cast<double>(kMinDepth) - margin, q0, ex, ey, ez);
  const RowHalfSpace behind_side(-Eigen::Vector3d::UnitZ(),
                                 -(static_cast<double>(kMinDepth) + margin), q0, ex, ey, ez);
  const double global_min = static_cast<double>(std::min(obs_min, rob_min));
  const bool behind_can_hit = global_min < 1e30;  // some obstacle or robot pixel
  const RowHalfSpace behind_reach(Eigen::Vector3d::UnitZ(),
                                  behind_can_hit ? global_min - static_cast<double>(kDepthSlack) -
                                                       margin
                                                 : 0.0,
                                  q0, ex, ey, ez);
  RowHalfSpace sides[4];
  {
    const Eigen::Vector3d n[4] = {Eigen::Vector3d(fx, 0.0, cx + 0.5),
                                  Eigen::Vector3d(-fx, 0.0, static_cast<double>(W) - 0.5 - cx),
                                  Eigen::Vector3d(0.0, fy, cy + 0.5),
                                  Eigen::Vector3d(0.0, -fy, static_cast<double>(H) - 0.5 - cy)};
    for (int p = 0; p < 4; ++p) {
      sides[p] = RowHalfSpace(n[p].normalized(), -margin, q0, ex, ey, ez);
    }
  }
  int* row_lo = s.row_lo.data();
  int* row_hi = s.row_hi.data();
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      int lo = 0, hi = nx - 1;
      near_side.narrow(j, k, nx, lo, hi);
      int flo = lo, fhi = hi;  // wholly in front and in the frustum
      for (const RowHalfSpace& h : sides) h.narrow(j, k, nx, flo, fhi);
      int blo = lo, bhi = behind_can_hit ? hi : lo - 1;  // reaching behind, reached by a minimum
      behind_side.narrow(j, k, nx, blo, bhi);
      behind_reach.narrow(j, k, nx, blo, bhi);
      if (flo > fhi) {
        flo = blo;
        fhi = bhi;
      } else if (blo <= bhi) {
        flo = std::min(flo, blo);
        fhi = std::max(fhi, bhi);
      }
      const std::size_t r = static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) *
                                                              static_cast<std::size_t>(k);
      row_lo[r] = std::max(flo, 0);
      row_hi[r] = std::min(fhi, nx - 1);
    }
  }
  // The corners a layer kc needs in row jc: those of the voxel rows (jc - 1 .. jc, kc - 1 .. kc).
  auto corner_range = [&](int jc, int kc, int& lo, int& hi) noexcept {
    lo = cxn;
    hi = -1;
    for (int kv = kc - 1; kv <= kc; ++kv) {
      if (kv < 0 || kv >= nz) continue;
      for (int jv = jc - 1; jv <= jc; ++jv) {
        if (jv < 0 || jv >= ny) continue;
        const std::size_t r = static_cast<std::size_t>(jv) + static_cast<std::size_t>(ny) *
                                                                 static_cast<std::size_t>(kv);
        if (row_lo[r] > row_hi[r]) continue;
        lo = std::min(lo, row_lo[r]);
        hi = std::max(hi, row_hi[r] + 1);
      }
    }
  };

  auto project_layer = [&](int k, int slot) {
    float* lu = s.layer[slot][0].data();
    float* lv = s.layer[slot][1].data();
    float* lz = s.layer[slot][2].data();
    for (int j = 0; j < cyn; ++j) {
      int i0, i1;
      corner_range(j, k, i0, i1);
      const Eigen::Vector3d row = q0 + static_cast<double>(j) * ey + static_cast<double>(k) * ez;
      for (int i = i0; i <= i1; ++i) {
        const Eigen::Vector3d q = row + static_cast<double>(i) * ex;
        const std::size_t idx = static_cast<std::size_t>(j) * static_cast<std::size_t>(cxn) +
                                static_cast<std::size_t>(i);
        lz[idx] = static_cast<float>(q.z());
        if (q.z() > static_cast<double>(kMinDepth)) {
          const double iz = 1.0 / q.z();
          lu[idx] = static_cast<float>(fx * q.x() * iz + cx);
          lv[idx] = static_cast<float>(fy * q.y() * iz + cy);
        } else {
          lu[idx] = 0.0f;  // unused: such corners make the voxel reach behind the camera
          lv[idx] = 0.0f;
        }
      }
    }
  };

  project_layer(0, 0);
  for (int k = 0; k < nz; ++k) {
    const int a = k & 1, b = a ^ 1;
    project_layer(k + 1, b);
    const float* ua = s.layer[a][0].data();
    const float* va = s.layer[a][1].data();
    const float* za = s.layer[a][2].data();
    const float* ub = s.layer[b][0].data();
    const float* vb = s.layer[b][1].data();
    const float* zb = s.layer[b][2].data();
    for (int j = 0; j < ny; ++j) {
      const std::size_t r = static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) *
                                                              static_cast<std::size_t>(k);
      const int i_begin = row_lo[r], i_end = row_hi[r];
      if (i_begin > i_end) continue;
      const std::size_t r0 = static_cast<std::size_t>(j) * static_cast<std::size_t>(cxn);
      const std::size_t r1 = r0 + static_cast<std::size_t>(cxn);
      std::uint8_t* vbits =
          bits + static_cast<std::size_t>(nx) *
                     (static_cast<std::size_t>(j) +
                      static_cast<std::size_t>(ny) * static_cast<std::size_t>(k));
      // Minima and maxima over the four corners of column c (rows j, j + 1; layers k, k + 1);
      // a voxel's are those of its two columns i and i + 1.
      struct Column {
        float zlo, zhi, ulo, uhi, vlo, vhi;
      };
      auto column = [&](int c) noexcept {
        const std::size_t c0 = r0 + static_cast<std::size_t>(c);
        const std::size_t c1 = r1 + static_cast<std::size_t>(c);
        Column col;
        col.zlo = std::min(std::min(za[c0], zb[c0]), std::min(za[c1], zb[c1]));
        col.zhi = std::max(std::max(za[c0], zb[c0]), std::max(za[c1], zb[c1]));
        col.ulo = std::min(std::min(ua[c0], ub[c0]), std::min(ua[c1], ub[c1]));
        col.uhi = std::max(std::max(ua[c0], ub[c0]), std::max(ua[c1], ub[c1]));
        col.vlo = std::min(std::min(va[c0], vb[c0]), std::min(va[c1], vb[c1]));
        col.vhi = std::max(std::max(va[c0], vb[c0]), std::max(va[c1], vb[c1]));
        return col;
      };
      Column left = column(i_begin);
      for (int i = i_begin; i <= i_end; ++i) {
        const Column right = column(i + 1);
        const float zhi = std::max(left.zhi, right.zhi);
        const float zlo = std::min(left.zlo, right.zlo);
        const float umin = std::min(left.ulo, right.ulo), umax = std::max(left.uhi, right.uhi);
        const float vmin = std::min(left.vlo, right.vlo), vmax = std::max(left.vhi, right.vhi);
        left = right;
        if (zhi <= kMinDepth) continue;  // wholly behind the camera
        const float threshold = zhi + kDepthSlack;
        std::uint8_t set = 0;
        if (zlo <= kMinDepth) {
          // Reaches behind the camera: its projection is unbounded, so test the whole image.
          if (obs_min <= threshold) set |= kSetO;
          if (rob_min <= threshold) set |= kSetR;
          vbits[i] |= set;
          continue;
        }
        if (umax < u_lo_img || umin > u_hi_img) continue;
        if (vmax < v_lo_img || vmin > v_hi_img) continue;
        // Footprint: every pixel whose area [u - 1/2, u + 1/2) x [v - 1/2, v + 1/2) meets the
        // bounding rectangle of the projected corners (a superset of the pixels whose ray
        // passes through the cube).
        // (The arguments lie in [-1/2, W + 1] and [-1/2, H + 1] after the checks above.)
        const int u0 = floorSmall(std::max(umin, -1.0f) + 0.5f);
        const int u1 = floorSmall(std::min(umax, u_hi_img + 1.0f) + 0.5f);
        const int v0 = floorSmall(std::max(vmin, -1.0f) + 0.5f);
        const int v1 = floorSmall(std::min(vmax, v_hi_img + 1.0f) + 0.5f);
        const bool in_view = zhi <= zmax_view && umin >= u_lo_img && umax <= u_hi_img &&
                             vmin >= v_lo_img && vmax <= v_hi_img;
        if (in_view) set |= kSetV;
        if (!s.all.anyAtMost(u0, v0, u1, v1, threshold)) {
          // Every footprint pixel is valid and lies beyond the far side minus its noise bound
          // (robot and obstacle pixels included, as their values are at least this minimum).
          if (in_view && (vbits[i] & kSetO) == 0) set |= kSetF;
        } else {
          if (s.obstacle.anyAtMost(u0, v0, u1, v1, threshold)) set |= kSetO;
          if (s.robot.anyAtMost(u0, v0, u1, v1, threshold)) set |= kSetR;
        }
        vbits[i] |= set;
      }
    }
  }
}

}  // namespace safemanip::detail
