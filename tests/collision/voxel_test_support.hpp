#pragma once
// Independent reference computations for the voxel distance and point classifier tests: exact
// distances between padded convex shapes and axis-aligned cubes (alternating projections for an
// upper bound, a separating plane for a lower bound), brute force over every obstacle voxel.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "common/allocation_counter.hpp"
#include "safemanip/collision/voxel_obstacle_model.hpp"
#include "safemanip/core/geometry.hpp"

namespace safemanip::test {

/// A padded convex shape in the world, for the reference computations. kind: 0 sphere, 1 box,
/// 2 cylinder, 3 capsule, 4 octahedron {|x| + |y| + |z| <= radius}.
struct RefShape {
  int kind = 0;
  double radius = 0.0;
  double half_length = 0.0;
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
  double padding = 0.0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();

  static RefShape of(const Shape& s, const Eigen::Isometry3d& pose, double padding) {
    RefShape r;
    r.pose = pose;
    r.padding = padding;
    switch (s.type) {
      case ShapeType::kSphere:
        r.kind = 0;
        r.radius = s.radius;
        break;
      case ShapeType::kBox:
        r.kind = 1;
        r.half = 0.5 * s.box_size;
        break;
      case ShapeType::kCylinder:
        r.kind = 2;
        r.radius = s.radius;
        r.half_length = 0.5 * s.length;
        break;
      case ShapeType::kCapsule:
        r.kind = 3;
        r.radius = s.radius;
        r.half_length = 0.5 * s.length;
        break;
      case ShapeType::kMesh:
        r.kind = 4;
        break;
    }
    return r;
  }

  // Projection of a local point onto the unpadded shape.
  Eigen::Vector3d projectLocal(const Eigen::Vector3d& p) const {
    switch (kind) {
      case 0: {
        const double n = p.norm();
        return n <= radius ? p : Eigen::Vector3d(p * (radius / n));
      }
      case 1:
        return p.cwiseMax(-half).cwiseMin(half);
      case 2: {
        Eigen::Vector3d q = p;
        const double r = std::hypot(p.x(), p.y());
        if (r > radius) {
          q.x() *= radius / r;
          q.y() *= radius / r;
        }
        q.z() = std::clamp(p.z(), -half_length, half_length);
        return q;
      }
      case 3: {
        const Eigen::Vector3d a(0, 0, std::clamp(p.z(), -half_length, half_length));
        const Eigen::Vector3d d = p - a;
        const double n = d.norm();
        return n <= radius ? p : Eigen::Vector3d(a + d * (radius / n));
      }
      default: {
        // Projection onto the L1 ball (Duchi et al. 2008: sort |p|, find the threshold).
        if (p.cwiseAbs().sum() <= radius) return p;
        double u[3] = {std::abs(p.x()), std::abs(p.y()), std::abs(p.z())};
        std::sort(u, u + 3, [](double a, double b) { return a > b; });
        double cum = 0.0, theta = 0.0;
        for (int j = 0; j < 3; ++j) {
          cum += u[j];
          const double t = (cum - radius) / (j + 1);
          if (u[j] - t > 0.0) theta = t;
        }
        Eigen::Vector3d q;
        for (int a = 0; a < 3; ++a) {
          q[a] = std::copysign(std::max(std::abs(p[a]) - theta, 0.0), p[a]);
        }
        return q;
      }
    }
  }
  // Support function of the unpadded shape for a local direction.
  double supportLocal(const Eigen::Vector3d& n) const {
    switch (kind) {
      case 0:
        return radius * n.norm();
      case 1:
        return half.dot(n.cwiseAbs());
      case 2:
        return half_length * std::abs(n.z()) + radius * std::hypot(n.x(), n.y());
      case 3:
        return half_length * std::abs(n.z()) + radius * n.norm();
      default:
        return radius * n.cwiseAbs().maxCoeff();
    }
  }
  /// Projection of a world point onto the padded shape.
  Eigen::Vector3d project(const Eigen::Vector3d& x) const {
    const Eigen::Vector3d p = pose.inverse() * x;
    const Eigen::Vector3d q = projectLocal(p);
    const Eigen::Vector3d d = p - q;
    const double n = d.norm();
    return pose * (n <= padding ? p : Eigen::Vector3d(q + d * (padding / n)));
  }
  /// max over the padded shape of n . x (world direction n).
  double support(const Eigen::Vector3d& n) const {
    return n.dot(pose.translation()) + supportLocal(pose.linear().transpose() * n) +
           padding * n.norm();
  }
  /// True if the world point is in the padded shape.
  bool contains(const Eigen::Vector3d& x) const { return (project(x) - x).norm() <= 1e-12; }
  /// Signed-distance-free membership with a margin: +1 inside by more than `m`, -1 outside by
  /// more than `m`, 0 in between (the test then does not judge the point).
  int classify(const Eigen::Vector3d& x, double m) const {
    const Eigen::Vector3d p = pose.inverse() * x;
    const double d_out = (project(x) - x).norm();
    if (d_out > m) return -1;
    // Inside by more than m: every point within m is inside (test 6 axis points and 8 diagonals).
    for (int k = 0; k < 14; ++k) {
      Eigen::Vector3d dir = Eigen::Vector3d::Zero();
      if (k < 6) {
        dir[k / 2] = (k % 2) ? 1.0 : -1.0;
      } else {
        dir = Eigen::Vector3d((k & 1) ? 1 : -1, (k & 2) ? 1 : -1, (k & 4) ? 1 : -1).normalized();
      }
      if ((project(pose * (p + m * dir)) - pose * (p + m * dir)).norm() > 1e-12) return 0;
    }
    return 1;
  }
};

/// Bracket [lo, hi] of the distance between a padded shape and the cube [c - a, c + a].
inline void shapeCubeDistance(const RefShape& s, const Eigen::Vector3d& c, double a, double& lo,
                              double& hi) {
  Eigen::Vector3d x = s.pose.translation();
  lo = 0.0;
  hi = std::numeric_limits<double>::infinity();
  for (int it = 0; it < 4000; ++it) {
    const Eigen::Vector3d y =
        x.cwiseMax((c.array() - a).matrix()).cwiseMin((c.array() + a).matrix());
    x = s.project(y);
    const Eigen::Vector3d y2 =
        x.cwiseMax((c.array() - a).matrix()).cwiseMin((c.array() + a).matrix());
    const double d = (x - y2).norm();
    hi = std::min(hi, d);
    if (d < 1e-13) {
      lo = 0.0;
      hi = 0.0;
      return;
    }
    const Eigen::Vector3d n = (x - y2) / d;  // from the cube towards the shape
    // min over the shape of n.x minus max over the cube of n.y.
    const double sep = -s.support(-n) - (n.dot(c) + a * n.cwiseAbs().sum());
    lo = std::max(lo, sep);
    if (hi - lo < 1e-11) return;
  }
}

/// Obstacle cubes of a model (with a one-voxel shell around the grid when the outside counts
/// as obstacle): centres and half edge.
inline std::vector<Eigen::Vector3d> obstacleCubes(const VoxelObstacleModel& m, UnknownSpace u) {
  std::vector<Eigen::Vector3d> cubes;
  const Eigen::Vector3i n = m.grid().size;
  const bool outside = u == UnknownSpace::kObstacle;
  for (int k = -1; k <= n.z(); ++k) {
    for (int j = -1; j <= n.y(); ++j) {
      for (int i = -1; i <= n.x(); ++i) {
        const Eigen::Vector3i v(i, j, k);
        const bool in = m.contains(v);
        if ((in && m.isObstacle(v, u)) || (!in && outside)) cubes.push_back(m.voxelCenter(v));
      }
    }
  }
  return cubes;
}

/// Bracket of the distance between a padded shape and the union of cubes.
inline void shapeCubesDistance(const RefShape& s, const std::vector<Eigen::Vector3d>& cubes,
                               double a, double& lo, double& hi) {
  lo = hi = std::numeric_limits<double>::infinity();
  // A bound on the shape's extent about its origin, to skip far cubes.
  double extent = 0.0;
  for (int k = 0; k < 26; ++k) {
    Eigen::Vector3d dir((k % 3) - 1.0, ((k / 3) % 3) - 1.0, (k / 9) - 1.0);
    if (dir.isZero()) continue;
    dir.normalize();
    extent = std::max(extent, s.support(dir) - dir.dot(s.pose.translation()));
  }
  extent *= std::sqrt(3.0);  // the support in 26 directions bounds the extent within sqrt(3)
  for (const Eigen::Vector3d& c : cubes) {
    const double coarse = (c - s.pose.translation()).norm() - extent - a * std::sqrt(3.0);
    if (coarse > hi) continue;
    double l, h;
    shapeCubeDistance(s, c, a, l, h);
    lo = std::min(lo, l);
    hi = std::min(hi, h);
  }
}

/// Exact distance from a point to the union of cubes.
inline double pointCubesDistance(const Eigen::Vector3d& p,
                                 const std::vector<Eigen::Vector3d>& cubes, double a) {
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& c : cubes) {
    const Eigen::Vector3d q =
        p.cwiseMax((c.array() - a).matrix()).cwiseMin((c.array() + a).matrix());
    best = std::min(best, (q - p).norm());
  }
  return best;
}

}  // namespace safemanip::test
