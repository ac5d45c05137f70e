// Tests of the configuration-space planners (RRT-Connect, RRT*) and the two-stage baseline:
// known solutions in free space (the straight segment, with the weighted metric and yaw wrap),
// the wall problem re-checked densely, RRT* improvement, determinism, IK seeding, bad input.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "common/test_helpers.hpp"
#include "planning/planner_test_util.hpp"
#include "safemanip/core/error.hpp"
#include "safemanip/planning.hpp"

namespace safemanip {
namespace {

using test::plannerLwr4;
using test::WallScene;

TEST(ConfigurationSpacePlanner, FreeSpaceGivesTheStraightSegmentWithTheWeightedWrappedLength) {
  const auto model = test::plannerOmnirob();
  const CollisionWorld world;
  MotionValidator validator(*model, world, AllowedCollisionMatrix(*model));
  Eigen::VectorXd start = model->neutralConfiguration(), goal = start;
  start.head(3) << 0.0, 0.0, 3.0;
  goal.head(3) << 0.6, -0.8, -3.0;  // yaw: 3.0 -> -3.0 is 2 pi - 6 = 0.2832 rad the short way
  goal[4] = 0.5;
  ConfigurationPlannerOptions options;
  options.configuration_metric.translation_weight = 2.0;
  ConfigurationSpacePlanner planner(*model, validator, options);
  PlanningResult result;
  ASSERT_EQ(planner.plan(start, goal, TerminationCondition::after(1.0), result), Status::kSuccess);
  ASSERT_EQ(result.path.size(), 2u);
  // Hand computation: translation 1.0 m weighs 2 rad/m; yaw 0.2832 rad; joint 0.5 rad.
  const double yaw = 2.0 * M_PI - 6.0;
  EXPECT_NEAR(result.length, std::sqrt(2.0 * 2.0 + yaw * yaw + 0.25), 1e-12);
  EXPECT_EQ(result.goal_distance, 0.0);
  test::expectValidPath(*model, world, start, result, options.configuration_metric);
}

struct ConfigurationWallProblem : ::testing::Test {
  std::shared_ptr<const UrdfRobotModel> model = plannerLwr4();
  WallScene scene;
  MotionValidator validator{*model, scene.world, AllowedCollisionMatrix(*model)};
};

TEST_F(ConfigurationWallProblem, RrtConnectFindsACertifiedPathAndIsDeterministic) {
  ConfigurationPlannerOptions options;
  options.seed = 7;
  ConfigurationSpacePlanner planner(*model, validator, options);
  PlanningResult a, b;
  ASSERT_EQ(planner.plan(scene.start, scene.goal, TerminationCondition::after(3.0), a), Status::kSuccess);
  test::expectValidPath(*model, scene.world, scene.start, a);
  EXPECT_EQ(a.path.waypoints.back(), scene.goal);
  EXPECT_GT(a.length, (scene.goal - scene.start).norm());  // the straight segment is blocked
  EXPECT_GT(a.stats.motion_checks, 0);
  EXPECT_GE(a.stats.vertices, static_cast<int>(a.path.size()));
  ASSERT_EQ(planner.plan(scene.start, scene.goal, TerminationCondition::after(3.0), b), Status::kSuccess);
  ASSERT_EQ(a.path.size(), b.path.size());
  for (std::size_t i = 0; i < a.path.size(); ++i) EXPECT_EQ(a.path.waypoints[i], b.path.waypoints[i]);
  std::printf("rrt-connect: %zu waypoints, %.3f rad, %d vertices, %.4f s\n", a.path.size(), a.length,
              a.stats.vertices, a.stats.seconds);
}

TEST_F(ConfigurationWallProblem, RrtStarCostDecreasesWithIterations) {
  ConfigurationPlannerOptions options;
  options.algorithm = ConfigurationPlannerAlgorithm::kRrtStar;
  options.seed = 5;
  options.goal_bias = 0.3;
  options.optimization_time = 1e9;
  double previous = std::numeric_limits<double>::infinity();
  for (const long iterations : {300L, 600L}) {
    options.max_iterations = iterations;
    ConfigurationSpacePlanner planner(*model, validator, options);
    PlanningResult r;
    ASSERT_EQ(planner.plan(scene.start, scene.goal, TerminationCondition::after(5.0), r), Status::kSuccess)
        << iterations;
    test::expectValidPath(*model, scene.world, scene.start, r);
    EXPECT_LE((r.path.waypoints.back() - scene.goal).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LE(r.length, previous + 1e-12);
    EXPECT_GT(r.length, (scene.goal - scene.start).norm());
    previous = r.length;
    std::printf("rrt* %ld iterations: %.3f rad\n", iterations, r.length);
  }
}

TEST_F(ConfigurationWallProblem, TwoStageFromRandomSeedsAndFromTheStart) {
  CartesianGoal goal;
  goal.world_T_goal = test::tipPose(*model, scene.goal);
  for (const IkSeeding seeding : {IkSeeding::kRandom, IkSeeding::kFromStart}) {
    SCOPED_TRACE(seeding == IkSeeding::kRandom ? "random seeds" : "from the start");
    TwoStagePlannerOptions options;
    options.seeding = seeding;
    TwoStagePlanner planner(*model, validator, options);
    PlanningResult r;
    ASSERT_EQ(planner.plan(scene.start, goal, TerminationCondition::after(3.0), r), Status::kSuccess)
        << toString(r.status);
    test::expectReachesGoal(*model, scene.world, scene.start, goal, r);
    EXPECT_GE(r.stats.ik_solves, 1);
    EXPECT_GT(r.stats.ik_seconds, 0.0);
    EXPECT_LE(r.stats.ik_seconds, r.stats.time_to_first_solution);
    EXPECT_LE(r.stats.time_to_first_solution, r.stats.seconds);
    std::printf("two-stage: ik %d solves %.4f s, %.3f rad\n", r.stats.ik_solves, r.stats.ik_seconds, r.length);
  }
  // Unreachable (2 m beyond the reach): refused before any IK.
  CartesianGoal far;
  far.world_T_goal = test::translation(2.0 + 1.35, 0.0, 0.3);
  TwoStagePlanner planner(*model, validator, {});
  PlanningResult r;
  EXPECT_EQ(planner.plan(scene.start, far, TerminationCondition::after(0.5), r), Status::kNoSolution);
  EXPECT_EQ(r.stats.ik_solves, 0);
  // Reachable but inside the wall: no collision-free IK solution before the deadline.
  CartesianGoal inside;
  inside.world_T_goal = test::translation(-0.55, 0.0, 0.25);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(planner.plan(scene.start, inside, TerminationCondition::after(0.2), r), Status::kTimeout);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 0.2 + 0.05);
  TwoStagePlannerOptions limited;
  limited.max_ik_solves = 2;
  TwoStagePlanner limited_planner(*model, validator, limited);
  EXPECT_EQ(limited_planner.plan(scene.start, inside, TerminationCondition::after(2.0), r), Status::kInvalidGoal);
  EXPECT_EQ(r.stats.ik_solves, 2);
}

TEST_F(ConfigurationWallProblem, BadInputGetsTheRightStatus) {
  for (const auto algorithm : {ConfigurationPlannerAlgorithm::kRrtConnect, ConfigurationPlannerAlgorithm::kRrtStar}) {
    ConfigurationPlannerOptions options;
    options.algorithm = algorithm;
    ConfigurationSpacePlanner planner(*model, validator, options);
    PlanningResult r;
    const auto tc = TerminationCondition::after(0.5);
    const Eigen::VectorXd in_wall = test::lwr4Config(0.0, 0.6, 0.0, -1.4, 0.0, 0.9, 0.0);
    Eigen::VectorXd beyond = scene.start;
    beyond[3] = model->lowerLimits()[3] - 0.01;
    EXPECT_EQ(planner.plan(in_wall, scene.goal, tc, r), Status::kInvalidStart);
    EXPECT_EQ(planner.plan(beyond, scene.goal, tc, r), Status::kInvalidStart);
    EXPECT_EQ(planner.plan(Eigen::VectorXd::Zero(3), scene.goal, tc, r), Status::kInvalidStart);
    EXPECT_EQ(planner.plan(scene.start, in_wall, tc, r), Status::kInvalidGoal);
    EXPECT_EQ(planner.plan(scene.start, beyond, tc, r), Status::kInvalidGoal);
    Eigen::VectorXd nan_goal = scene.goal;
    nan_goal[0] = std::nan("");
    EXPECT_EQ(planner.plan(scene.start, nan_goal, tc, r), Status::kInvalidGoal);
    EXPECT_TRUE(r.path.empty());
  }
  TwoStagePlanner two(*model, validator, {});
  PlanningResult r;
  CartesianGoal nan_goal;
  nan_goal.world_T_goal.translation().y() = std::nan("");
  EXPECT_EQ(two.plan(scene.start, nan_goal, TerminationCondition::after(0.5), r), Status::kInvalidGoal);
  CartesianGoal skew;
  skew.world_T_goal.linear() = Eigen::Vector3d(1.0, 1.0, 2.0).asDiagonal();
  EXPECT_EQ(two.plan(scene.start, skew, TerminationCondition::after(0.5), r), Status::kInvalidGoal);
  EXPECT_EQ(two.plan(Eigen::VectorXd::Zero(2), nan_goal, TerminationCondition::after(0.5), r), Status::kInvalidStart);

  ConfigurationPlannerOptions bad;
  bad.goal_bias = -0.1;
  EXPECT_THROW_WITH(ConfigurationSpacePlanner(*model, validator, bad), InvalidArgumentError, "goal_bias", "-0.1");
  TwoStagePlannerOptions bad2;
  bad2.max_ik_solves = -3;
  EXPECT_THROW_WITH(TwoStagePlanner(*model, validator, bad2), InvalidArgumentError, "max_ik_solves", "-3");
  bad = {};
  bad.sample_lower = model->lowerLimits();
  bad.sample_upper = model->upperLimits();
  bad.sample_upper[0] = 5.0;
  EXPECT_THROW_WITH(ConfigurationSpacePlanner(*model, validator, bad), InvalidArgumentError, "lwr_joint_1", "5");
}

}  // namespace
}  // namespace safemanip
