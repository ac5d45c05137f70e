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

  // 1. Level 0 of the three pyramids; P (with O) from the obstacle pixels.
  float* all = s.all.base();
  float* obs = s.obstacle.base();
  float* rob = s.robot.base();
  const Eigen::Matrix3d R = grid_T_sensor.linear();
  const Eigen::Vector3d t = grid_T_sensor.translation();
  const Eigen::Vector3d ray0 = R * Eigen::Vector3d(-K.cx / K.fx, -K.cy / K.fy, 1.0);
  const Eigen::Vector3d ray_u = R.col(0) / K.fx, ray_v = R.col(1) / K.fy;
  const float no_return_value = static_cast<float>(range_max - noise.at(range_max));
  for (int v = 0; v < H; ++v) {
    const std::size_t row = static_cast<std::size_t>(v) * static_cast<std::size_t>(W);
    const Eigen::Vector3d ray_row = ray0 + static_cast<double>(v) * ray_v;
    for (int u = 0; u < W; ++u) {
      const std::size_t idx = row + static_cast<std::size_t>(u);
      const RayClass c = s.classes[idx];
      float value;
      if (c == RayClass::kInvalid) {
        value = -inf;
      } else if (c == RayClass::kNoReturn) {
        value = no_return_value;
      } else {
        const double d = image.depth[idx];
        value = static_cast<float>(d - noise.at(d));
        if (c == RayClass::kObstacle) {
          markPoint(g, t + d * (ray_row + static_cast<double>(u) * ray_u), bits);
        }
      }
      all[idx] = value;
      obs[idx] = c == RayClass::kObstacle ? value : inf;
      rob[idx] = c == RayClass::kRobot ? value : inf;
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
  const std::size_t corners = static_cast<std::size_t>(cxn) * static_cast<std::size_t>(cyn);
  const double fx = K.fx, fy = K.fy, cx = K.cx, cy = K.cy;
  const float u_lo_img = -0.5f, u_hi_img = static_cast<float>(W) - 0.5f;
  const float v_lo_img = -0.5f, v_hi_img = static_cast<float>(H) - 0.5f;
  const float zmax_view = static_cast<float>(range_max);

  auto project_layer = [&](int k, int slot) {
    float* lu = s.layer[slot][0].data();
    float* lv = s.layer[slot][1].data();
    float* lz = s.layer[slot][2].data();
    for (int j = 0; j < cyn; ++j) {
      const Eigen::Vector3d row = q0 + static_cast<double>(j) * ey + static_cast<double>(k) * ez;
      for (int i = 0; i < cxn; ++i) {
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
    // Per (i, j): minimum and maximum over the corner pair of layers k and k + 1.
    for (int c = 0; c < 3; ++c) {
      const float* la = s.layer[a][c].data();
      const float* lb = s.layer[b][c].data();
      float* lo = s.pair_lo[c].data();
      float* hi = s.pair_hi[c].data();
      for (std::size_t idx = 0; idx < corners; ++idx) {
        lo[idx] = std::min(la[idx], lb[idx]);
        hi[idx] = std::max(la[idx], lb[idx]);
      }
    }
    const float* zlo_p = s.pair_lo[2].data();
    const float* zhi_p = s.pair_hi[2].data();
    const float* ulo_p = s.pair_lo[0].data();
    const float* uhi_p = s.pair_hi[0].data();
    const float* vlo_p = s.pair_lo[1].data();
    const float* vhi_p = s.pair_hi[1].data();
    for (int j = 0; j < ny; ++j) {
      const std::size_t r0 = static_cast<std::size_t>(j) * static_cast<std::size_t>(cxn);
      const std::size_t r1 = r0 + static_cast<std::size_t>(cxn);
      std::uint8_t* vbits =
          bits + static_cast<std::size_t>(nx) *
                     (static_cast<std::size_t>(j) +
                      static_cast<std::size_t>(ny) * static_cast<std::size_t>(k));
      for (int i = 0; i < nx; ++i) {
        const std::size_t c00 = r0 + static_cast<std::size_t>(i), c10 = c00 + 1;
        const std::size_t c01 = r1 + static_cast<std::size_t>(i), c11 = c01 + 1;
        const float zhi = std::max(std::max(zhi_p[c00], zhi_p[c10]), std::max(zhi_p[c01], zhi_p[c11]));
        if (zhi <= kMinDepth) continue;  // wholly behind the camera
        const float zlo = std::min(std::min(zlo_p[c00], zlo_p[c10]), std::min(zlo_p[c01], zlo_p[c11]));
        const float threshold = zhi + kDepthSlack;
        std::uint8_t set = 0;
        if (zlo <= kMinDepth) {
          // Reaches behind the camera: its projection is unbounded, so test the whole image.
          if (obs_min <= threshold) set |= kSetO;
          if (rob_min <= threshold) set |= kSetR;
          vbits[i] |= set;
          continue;
        }
        const float umin = std::min(std::min(ulo_p[c00], ulo_p[c10]), std::min(ulo_p[c01], ulo_p[c11]));
        const float umax = std::max(std::max(uhi_p[c00], uhi_p[c10]), std::max(uhi_p[c01], uhi_p[c11]));
        if (umax < u_lo_img || umin > u_hi_img) continue;
        const float vmin = std::min(std::min(vlo_p[c00], vlo_p[c10]), std::min(vlo_p[c01], vlo_p[c11]));
        const float vmax = std::max(std::max(vhi_p[c00], vhi_p[c10]), std::max(vhi_p[c01], vhi_p[c11]));
        if (vmax < v_lo_img || vmin > v_hi_img) continue;
        // Footprint: every pixel whose area [u - 1/2, u + 1/2) x [v - 1/2, v + 1/2) meets the
        // bounding rectangle of the projected corners (a superset of the pixels whose ray
        // passes through the cube).
        const int u0 = static_cast<int>(std::floor(std::max(umin, -1.0f) + 0.5f));
        const int u1 = static_cast<int>(std::floor(std::min(umax, u_hi_img + 1.0f) + 0.5f));
        const int v0 = static_cast<int>(std::floor(std::max(vmin, -1.0f) + 0.5f));
        const int v1 = static_cast<int>(std::floor(std::min(vmax, v_hi_img + 1.0f) + 0.5f));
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
