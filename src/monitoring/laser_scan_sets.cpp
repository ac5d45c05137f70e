// The voxel sets of one planar laser scan: P from the obstacle beams, and O, R, V (and, in the
// less conservative slice mode, F) for the voxels the scan plane cuts, from the minimum of the
// measured ranges (minus the noise bound) over the beams the voxel covers.

#include <algorithm>
#include <cmath>
#include <limits>

#include "sensor_kernels.hpp"

namespace safemanip::detail {

namespace {

constexpr double kTwoPi = 2.0 * M_PI;
// Bound on the error of fastAtan [rad] with a wide margin (the approximation's own error is
// below 1e-5 rad); every angular span is widened by it.
constexpr double kAtanTolerance = 1e-4;

// x - 2 pi floor(x / (2 pi)), i.e. x reduced into [0, 2 pi), as that expression evaluates; for
// x in [0, 0.999 * 2 pi) the floor is exactly 0 (x / (2 pi) < 0.999 after rounding), so the
// division is skipped there without changing the result.
inline double wrapTwoPi(double x) noexcept {
  if (x >= 0.0 && x < 0.999 * kTwoPi) return x;
  return x - kTwoPi * std::floor(x / kTwoPi);
}

// atan(x) for any finite x, error below 1e-5 rad (minimax polynomial on [-1, 1], reflected).
inline double fastAtan(double x) noexcept {
  const bool inv = std::abs(x) > 1.0;
  const double z = inv ? 1.0 / x : x;
  const double z2 = z * z;
  const double p =
      z * (0.99997726 +
           z2 * (-0.33262347 + z2 * (0.19354346 + z2 * (-0.11643287 + z2 * (0.05265332 +
                                                                          z2 * -0.01172120)))));
  if (!inv) return p;
  return (x > 0.0 ? 0.5 * M_PI : -0.5 * M_PI) - p;
}

// atan2(y, x) with the error of fastAtan.
inline double fastAtan2(double y, double x) noexcept {
  if (x > 0.0) return fastAtan(y / x);
  if (x < 0.0) return fastAtan(y / x) + (y >= 0.0 ? M_PI : -M_PI);
  return y > 0.0 ? 0.5 * M_PI : (y < 0.0 ? -0.5 * M_PI : 0.0);
}

}  // namespace

void laserScanSets(const LaserScan& scan, const RangeNoiseBound& noise,
                   const Eigen::Isometry3d& grid_T_sensor, bool slice_free, SetScratch& s,
                   SensorVoxelSets& out) noexcept {
  const int n = static_cast<int>(scan.ranges.size());
  const VoxelGridSpec& g = out.grid();
  std::uint8_t* bits = out.bits();
  const double range_max = scan.range_max;
  const float inf = std::numeric_limits<float>::infinity();

  // Beam angles as angle_min + b * inc with inc > 0: a negative increment is mirrored (every
  // angle negated), which keeps the beam order.
  const bool mirror = scan.angle_increment < 0.0;
  const double inc = std::abs(scan.angle_increment);
  const double angle0 = mirror ? -scan.angle_min : scan.angle_min;
  const double span_all = static_cast<double>(n - 1) * inc;

  // 1. Beam values; P (with O) from obstacle beams.
  float* all = s.all.base();
  float* obs = s.obstacle.base();
  float* rob = s.robot.base();
  for (int b = 0; b < n; ++b) {
    const std::size_t idx = static_cast<std::size_t>(b);
    const RayClass c = s.classes[idx];
    const double r = scan.ranges[idx];
    const float value = rayValue(c, r, range_max, noise);
    all[idx] = value;
    obs[idx] = c == RayClass::kObstacle ? value : inf;
    rob[idx] = c == RayClass::kRobot ? value : inf;
    if (c == RayClass::kObstacle) {
      const double a = scan.angle_min + static_cast<double>(b) * scan.angle_increment;
      markPoint(g, grid_T_sensor * Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.0), bits);
    }
  }
  s.all.build();
  s.obstacle.build();
  s.robot.build();

  // 2. Voxels the plane z = 0 of the sensor frame cuts.
  const Eigen::Isometry3d sensor_T_grid = grid_T_sensor.inverse();
  const Eigen::Vector3d q0 = sensor_T_grid * g.origin;
  const Eigen::Vector3d ex = sensor_T_grid.linear().col(0) * g.resolution;
  const Eigen::Vector3d ey = sensor_T_grid.linear().col(1) * g.resolution;
  const Eigen::Vector3d ez = sensor_T_grid.linear().col(2) * g.resolution;
  const double zmin_off = std::min(0.0, ex.z()) + std::min(0.0, ey.z()) + std::min(0.0, ez.z());
  const double zmax_off = std::max(0.0, ex.z()) + std::max(0.0, ey.z()) + std::max(0.0, ez.z());
  const double eps = 1e-9;
  // Every corner lies within this distance of the voxel centre, so within it in the plane too.
  const double corner_radius = 0.5 * std::sqrt(3.0) * g.resolution;
  const int nx = g.size.x(), ny = g.size.y(), nz = g.size.z();
  const double dz = ez.z();

  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const double base = q0.z() + static_cast<double>(i) * ex.z() + static_cast<double>(j) * ey.z();
      // k with base + k dz + zmin_off <= eps and base + k dz + zmax_off >= -eps.
      int k0 = 0, k1 = nz - 1;
      if (std::abs(dz) < 1e-12) {
        if (!(base + zmin_off <= eps && base + zmax_off >= -eps)) continue;
      } else {
        const double ka = (eps - zmin_off - base) / dz;   // bound from the lower side
        const double kb = (-eps - zmax_off - base) / dz;  // bound from the upper side
        const double lo = std::min(ka, kb), hi = std::max(ka, kb);
        if (hi < -1.0 || lo > static_cast<double>(nz)) continue;
        k0 = std::max(0, static_cast<int>(std::floor(lo)) - 1);
        k1 = std::min(nz - 1, static_cast<int>(std::ceil(hi)) + 1);
      }
      for (int k = k0; k <= k1; ++k) {
        const double zb = base + static_cast<double>(k) * dz;
        if (!(zb + zmin_off <= eps && zb + zmax_off >= -eps)) continue;
        const Eigen::Vector3d q = q0 + static_cast<double>(i) * ex + static_cast<double>(j) * ey +
                                  static_cast<double>(k) * ez;
        const Eigen::Vector2d c = (q + 0.5 * (ex + ey + ez)).head<2>();
        double r_far2 = 0.0;
        Eigen::Vector2d corner[8];
        for (int m = 0; m < 8; ++m) {
          const Eigen::Vector3d p = q + ((m & 1) ? ex : Eigen::Vector3d::Zero()) +
                                    ((m & 2) ? ey : Eigen::Vector3d::Zero()) +
                                    ((m & 4) ? ez : Eigen::Vector3d::Zero());
          corner[m] = p.head<2>();
          r_far2 = std::max(r_far2, corner[m].squaredNorm());
        }
        const double r_far = std::sqrt(r_far2);
        const float threshold = static_cast<float>(r_far) + kDepthSlack;
        const std::size_t vidx =
            static_cast<std::size_t>(i) +
            static_cast<std::size_t>(nx) *
                (static_cast<std::size_t>(j) +
                 static_cast<std::size_t>(ny) * static_cast<std::size_t>(k));
        std::uint8_t set = 0;
        const double dc = c.norm();
        if (dc <= corner_radius + 1e-9) {
          // The sensor's origin is in or next to the voxel: every beam may pass through it.
          if (s.obstacle.anyAtMost(0, 0, n - 1, 0, threshold)) set |= kSetO;
          if (s.robot.anyAtMost(0, 0, n - 1, 0, threshold)) set |= kSetR;
          bits[vidx] |= set;
          continue;
        }
        // The corners lie in the disc of radius corner_radius < dc about c, so within less than
        // 90 deg of c's direction: tan of the relative angle is monotone there (dot > 0).
        double tmin = std::numeric_limits<double>::infinity(), tmax = -tmin;
        for (int m = 0; m < 8; ++m) {
          const Eigen::Vector2d& p = corner[m];
          const double tr = (c.x() * p.y() - c.y() * p.x()) / c.dot(p);
          tmin = std::min(tmin, tr);
          tmax = std::max(tmax, tr);
        }
        const double ref = fastAtan2(c.y(), c.x());
        double a_lo = ref + fastAtan(tmin) - kAtanTolerance;
        double a_hi = ref + fastAtan(tmax) + kAtanTolerance;
        if (mirror) {
          const double t = a_lo;
          a_lo = -a_hi;
          a_hi = -t;
        }
        // V: the span lies within the beam angles [angle0, angle0 + span_all] (mod 2 pi).
        double su = a_lo - angle0;
        su = wrapTwoPi(su);
        const double len = a_hi - a_lo;
        const bool in_fov = su + len <= span_all || (su + kTwoPi >= 0.0 && su + kTwoPi + len <= span_all);
        const bool in_view = in_fov && r_far <= range_max;
        if (in_view) set |= kSetV;
        // Footprint: the beams whose angular cell [a - inc/2, a + inc/2] meets the span, as up to
        // a few index ranges (the span may wrap round the scan's start).
        double sw = a_lo - 0.5 * inc - angle0;
        sw = wrapTwoPi(sw);
        const double lenw = len + inc;
        bool any_all = false, any_obs = false, any_rob = false;
        for (double lo = sw - kTwoPi; lo <= span_all; lo += kTwoPi) {
          const double hi = lo + lenw;
          if (hi < 0.0) continue;
          const int b0 = std::max(0, static_cast<int>(std::ceil(lo / inc)));
          const int b1 = std::min(n - 1, static_cast<int>(std::floor(hi / inc)));
          if (b0 > b1) continue;
          if (s.all.anyAtMost(b0, 0, b1, 0, threshold)) {
            any_all = true;
            any_obs = any_obs || s.obstacle.anyAtMost(b0, 0, b1, 0, threshold);
            any_rob = any_rob || s.robot.anyAtMost(b0, 0, b1, 0, threshold);
          }
        }
        if (any_obs) set |= kSetO;
        if (any_rob) set |= kSetR;
        if (slice_free && in_view && !any_all && (bits[vidx] & kSetO) == 0) set |= kSetF;
        bits[vidx] |= set;
      }
    }
  }
}

}  // namespace safemanip::detail
