#pragma once
// Shared helpers of the collision tests: a small mobile manipulator, independent point-to-shape
// signed distances (the oracle for nearest points), and a global allocation counter.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstddef>

#include "common/allocation_counter.hpp"
#include "safemanip/core/geometry.hpp"
#include "safemanip/core/kinematic_tree.hpp"

namespace safemanip::test {

/// A 6-DoF mobile manipulator: planar base (x, y prismatic, yaw continuous) carrying a box
/// platform 0.6 x 0.4 x 0.3 m (floor to deck), a vertical capsule column (link1, revolute about
/// z), and two horizontal capsule arms (link2, link3, revolute about y), with a sphere tool on a
/// fixed joint. All capsules r = 0.05 m.
///
/// Zero configuration: column from (0.2, 0, 0.3) to (0.2, 0, 0.6); link2 from (0.2, 0, 0.6) along
/// +x to (0.6, 0, 0.6); link3 from (0.6, 0, 0.6) to (0.9, 0, 0.6); tool sphere r 0.04 at
/// (0.9, 0, 0.6).
inline KinematicTreeDescription mobileArm(double padding = 0.0) {
  using Kind = KinematicTreeDescription::JointKind;
  KinematicTreeDescription d;
  d.name = "mobile_arm";
  d.source = "mobile-arm";
  KinematicTreeDescription::Link world;
  world.name = "world";
  d.links.push_back(world);

  KinematicTreeDescription::Link bx;
  bx.name = "base_x_link";
  bx.parent = "world";
  bx.joint_name = "base_x";
  bx.joint = Kind::kPrismatic;
  bx.axis = Eigen::Vector3d::UnitX();
  bx.lower = -5.0;
  bx.upper = 5.0;
  bx.max_velocity = 1.0;
  bx.max_acceleration = 1.0;
  bx.planar_base = true;
  d.links.push_back(bx);

  KinematicTreeDescription::Link by = bx;
  by.name = "base_y_link";
  by.parent = "base_x_link";
  by.joint_name = "base_y";
  by.axis = Eigen::Vector3d::UnitY();
  d.links.push_back(by);

  KinematicTreeDescription::Link base;
  base.name = "base";
  base.parent = "base_y_link";
  base.joint_name = "base_yaw";
  base.joint = Kind::kContinuous;
  base.axis = Eigen::Vector3d::UnitZ();
  base.max_velocity = 1.0;
  base.max_acceleration = 1.0;
  base.planar_base = true;
  CollisionGeometry body;
  body.shape = Shape::box(0.6, 0.4, 0.3);
  body.link_T_shape.translation() = Eigen::Vector3d(0, 0, 0.15);
  body.name = "body";
  base.collision.push_back(body);
  base.padding = padding;
  d.links.push_back(base);

  KinematicTreeDescription::Link l1;
  l1.name = "link1";
  l1.parent = "base";
  l1.joint_name = "joint1";
  l1.joint = Kind::kRevolute;
  l1.parent_T_joint.translation() = Eigen::Vector3d(0.2, 0, 0.3);
  l1.axis = Eigen::Vector3d::UnitZ();
  l1.lower = -3.0;
  l1.upper = 3.0;
  l1.max_velocity = 1.5;
  l1.max_acceleration = 3.0;
  CollisionGeometry column;
  column.shape = Shape::capsule(0.05, 0.3);
  column.link_T_shape.translation() = Eigen::Vector3d(0, 0, 0.15);
  l1.collision.push_back(column);
  l1.padding = padding;
  d.links.push_back(l1);

  KinematicTreeDescription::Link l2 = l1;
  l2.name = "link2";
  l2.parent = "link1";
  l2.joint_name = "joint2";
  l2.parent_T_joint = Eigen::Isometry3d::Identity();
  l2.parent_T_joint.translation() = Eigen::Vector3d(0, 0, 0.3);
  l2.axis = Eigen::Vector3d::UnitY();
  l2.lower = -2.5;
  l2.upper = 2.5;
  CollisionGeometry arm2;
  arm2.shape = Shape::capsule(0.05, 0.4);
  arm2.link_T_shape = Eigen::Translation3d(0.2, 0, 0) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY());
  l2.collision.assign(1, arm2);
  d.links.push_back(l2);

  KinematicTreeDescription::Link l3 = l2;
  l3.name = "link3";
  l3.parent = "link2";
  l3.joint_name = "joint3";
  l3.parent_T_joint = Eigen::Isometry3d::Identity();
  l3.parent_T_joint.translation() = Eigen::Vector3d(0.4, 0, 0);
  l3.lower = -2.8;
  l3.upper = 2.8;
  CollisionGeometry arm3;
  arm3.shape = Shape::capsule(0.05, 0.3);
  arm3.link_T_shape = Eigen::Translation3d(0.15, 0, 0) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY());
  l3.collision.assign(1, arm3);
  d.links.push_back(l3);

  KinematicTreeDescription::Link tool;
  tool.name = "tool";
  tool.parent = "link3";
  tool.joint_name = "tool_mount";
  tool.joint = Kind::kFixed;
  tool.parent_T_joint.translation() = Eigen::Vector3d(0.3, 0, 0);
  CollisionGeometry ball;
  ball.shape = Shape::sphere(0.04);
  tool.collision.push_back(ball);
  tool.padding = padding;
  d.links.push_back(tool);
  d.tip_link = "tool";
  return d;
}

/// Signed distance of point p to a shape placed at world_T_shape (negative inside) [m]; written
/// independently of the library's kernels.
inline double pointShapeDistance(const Shape& s, const Eigen::Isometry3d& world_T_shape,
                                 const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = world_T_shape.inverse() * p;
  switch (s.type) {
    case ShapeType::kSphere:
      return q.norm() - s.radius;
    case ShapeType::kCapsule: {
      const double z = std::clamp(q.z(), -0.5 * s.length, 0.5 * s.length);
      return (q - Eigen::Vector3d(0, 0, z)).norm() - s.radius;
    }
    case ShapeType::kBox: {
      const Eigen::Vector3d d = q.cwiseAbs() - 0.5 * s.box_size;
      return d.cwiseMax(0.0).norm() + std::min(d.maxCoeff(), 0.0);
    }
    case ShapeType::kCylinder: {
      const double dr = std::hypot(q.x(), q.y()) - s.radius;
      const double dz = std::abs(q.z()) - 0.5 * s.length;
      return std::hypot(std::max(dr, 0.0), std::max(dz, 0.0)) + std::min(std::max(dr, dz), 0.0);
    }
    case ShapeType::kMesh:
      break;
  }
  return std::nan("");
}

/// A convex mesh: the regular octahedron with vertices at +-r on each axis.
inline std::shared_ptr<const Mesh> octahedron(double r) {
  auto m = std::make_shared<Mesh>();
  m->vertices = {{r, 0, 0}, {-r, 0, 0}, {0, r, 0}, {0, -r, 0}, {0, 0, r}, {0, 0, -r}};
  m->triangles = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                  {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  m->convex = true;
  m->source = "octahedron";
  return m;
}

/// Signed distance of p to the octahedron |x| + |y| + |z| <= r placed at world_T_shape: exact
/// outside via the closest point on the triangles; inside, minus the distance to the faces.
inline double pointOctahedronDistance(double r, const Eigen::Isometry3d& world_T_shape,
                                      const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = world_T_shape.inverse() * p;
  const double l1 = q.cwiseAbs().sum();
  if (l1 <= r) return (l1 - r) / std::sqrt(3.0);
  // Outside: project onto the face of the octant, then clamp to the triangle by brute force over
  // the triangle's barycentric grid boundaries (edges and vertices).
  const Eigen::Vector3d s(q.x() >= 0 ? 1 : -1, q.y() >= 0 ? 1 : -1, q.z() >= 0 ? 1 : -1);
  const Eigen::Vector3d a = s.x() * r * Eigen::Vector3d::UnitX();
  const Eigen::Vector3d b = s.y() * r * Eigen::Vector3d::UnitY();
  const Eigen::Vector3d c = s.z() * r * Eigen::Vector3d::UnitZ();
  auto segment = [](const Eigen::Vector3d& x, const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
    const Eigen::Vector3d d = v - u;
    const double t = std::clamp((x - u).dot(d) / d.squaredNorm(), 0.0, 1.0);
    return (x - (u + t * d)).norm();
  };
  const Eigen::Vector3d n = s / std::sqrt(3.0);
  const Eigen::Vector3d proj = q - (q.dot(n) - r / std::sqrt(3.0)) * n;
  const bool in_face = (proj.cwiseProduct(s).array() >= 0.0).all();
  double best = in_face ? (q - proj).norm() : 1e300;
  best = std::min({best, segment(q, a, b), segment(q, b, c), segment(q, c, a)});
  return best;
}

}  // namespace safemanip::test
