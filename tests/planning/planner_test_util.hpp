#pragma once
// Shared helpers of the planner tests: the robots, a small LWR4 scene with a wall between start
// and goal, and an independent dense re-check of returned paths.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "common/dense_check.hpp"
#include "safemanip/collision/allowed_collision_matrix.hpp"
#include "safemanip/collision/collision_world.hpp"
#include "safemanip/collision/motion_validator.hpp"
#include "safemanip/core/resources.hpp"
#include "safemanip/core/urdf_model.hpp"
#include "safemanip/planning/planner.hpp"

namespace safemanip::test {

inline std::shared_ptr<const UrdfRobotModel> plannerLwr4() {
  static const auto model = UrdfRobotModel::fromFile(resourcePath("robots/lwr4.urdf"));
  return model;
}

inline std::shared_ptr<const UrdfRobotModel> plannerOmnirob() {
  static const auto model = [] {
    UrdfOptions options;
    options.planar_base = true;
    return UrdfRobotModel::fromFile(resourcePath("robots/omnirob_lwr4.urdf"), options);
  }();
  return model;
}

inline Eigen::Isometry3d translation(double x, double y, double z) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

inline Eigen::VectorXd lwr4Config(double a1, double a2, double e1, double a3, double a4, double a5, double a6) {
  return (Eigen::VectorXd(7) << a1, a2, e1, a3, a4, a5, a6).finished();
}

/// The LWR4 scene: a table top under the arm and a wall 0.5 m high across the workspace
/// between the start (hand at y = -0.5 m) and the goal (hand at y = +0.5 m), both at z = 0.24 m.
struct WallScene {
  Eigen::VectorXd start = lwr4Config(0.9, 0.6, 0.0, -1.4, 0.0, 0.9, 0.0);
  Eigen::VectorXd goal = lwr4Config(-0.9, 0.6, 0.0, -1.4, 0.0, 0.9, 0.0);
  CollisionWorld world;

  WallScene() {
    world.addObject("table", Shape::box(1.6, 1.6, 0.04), translation(-0.4, 0.0, -0.05));
    world.addObject("wall", Shape::box(0.7, 0.04, 0.5), translation(-0.55, 0.0, 0.25));
  }
};

/// The pose of the model's tip frame at q.
inline Eigen::Isometry3d tipPose(const RobotModel& model, const Eigen::VectorXd& q, int link = -1,
                                 const Eigen::Isometry3d& link_T_frame = Eigen::Isometry3d::Identity()) {
  KinematicsData data = model.makeData();
  EXPECT_EQ(model.forwardKinematics(q, data), Status::kSuccess);
  return model.framePose(data, link < 0 ? model.tipLink() : link, link_T_frame);
}

/// Independent dense re-check (common/dense_check.hpp) with the model's default matrix: the
/// number of colliding configurations; `checked` counts the configurations.
inline int denseCollisions(const RobotModel& model, const CollisionWorld& world, const Path& path,
                           long& checked, double step = 0.001) {
  const DenseCheck c = denseCheck(model, world, AllowedCollisionMatrix(model), path, step);
  EXPECT_FALSE(c.failed_query);
  checked = c.configurations;
  return static_cast<int>(c.colliding_configurations);
}

/// Weighted length of a path, recomputed from RobotModel::difference and the metric weights.
inline double weightedLength(const RobotModel& model, const ConfigurationMetric& metric, const Path& path) {
  const Eigen::VectorXd w = metric.weights(model);
  Eigen::VectorXd dq(model.numJoints());
  double s = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    model.difference(path.waypoints[i - 1], path.waypoints[i], dq);
    s += dq.cwiseProduct(w).norm();
  }
  return s;
}

/// Checks what every returned path must satisfy: starts at the start, is within the limits,
/// collision-free on the dense re-check, and its reported length is its weighted length.
inline void expectValidPath(const RobotModel& model, const CollisionWorld& world, const Eigen::VectorXd& start,
                            const PlanningResult& result, const ConfigurationMetric& metric = {}) {
  ASSERT_FALSE(result.path.empty());
  EXPECT_EQ((result.path.waypoints.front() - start).cwiseAbs().maxCoeff(), 0.0) << "the path must start at the start";
  for (const Eigen::VectorXd& q : result.path.waypoints) EXPECT_TRUE(model.withinLimits(q));
  long checked = 0;
  EXPECT_EQ(denseCollisions(model, world, result.path, checked), 0) << "of " << checked << " configurations";
  EXPECT_NEAR(result.length, weightedLength(model, metric, result.path), 1e-9);
}

/// Position error [m] and angle [rad] of the path's end frame to the goal, by forward kinematics.
inline void endError(const RobotModel& model, const PlanningResult& result, const CartesianGoal& goal,
                     double& position, double& angle) {
  const Eigen::Isometry3d end = tipPose(model, result.path.waypoints.back(), goal.link, goal.link_T_frame);
  position = (end.translation() - goal.world_T_goal.translation()).norm();
  angle = Eigen::AngleAxisd(end.linear().transpose() * goal.world_T_goal.linear()).angle();
}

/// A returned path that reaches a Cartesian goal: valid (expectValidPath), and its end frame
/// within the goal's position and orientation tolerances.
inline void expectReachesGoal(const RobotModel& model, const CollisionWorld& world,
                              const Eigen::VectorXd& start, const CartesianGoal& goal,
                              const PlanningResult& result) {
  expectValidPath(model, world, start, result);
  if (result.path.empty()) return;
  double p = 0.0, a = 0.0;
  endError(model, result, goal, p, a);
  EXPECT_LE(p, goal.position_tolerance);
  EXPECT_LE(a, goal.orientation_tolerance);
}

}  // namespace safemanip::test
