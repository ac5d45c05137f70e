// Tests of the single-stage Cartesian-goal RRT / RRT*: solved problems re-checked densely and by
// forward kinematics, RRT* improvement, determinism, the reach bound, unreachable goals within
// the deadline, the 10-DoF mobile manipulator, and bad input.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "common/test_helpers.hpp"
#include "planning/planner_test_util.hpp"
#include "safemanip/core/error.hpp"
#include "safemanip/core/random.hpp"
#include "safemanip/planning.hpp"

namespace safemanip {
namespace {

using test::plannerLwr4;
using test::WallScene;

CartesianGoal goalAt(const RobotModel& model, const Eigen::VectorXd& q) {
  CartesianGoal goal;
  goal.world_T_goal = test::tipPose(model, q);
  return goal;
}

TEST(ReachBound, IsTheStretchedArmAndBoundsRandomConfigurations) {
  const auto model = plannerLwr4();
  Eigen::Vector3d anchor;
  double bound = 0.0;
  ASSERT_TRUE(reachBound(*model, -1, Eigen::Isometry3d::Identity(), anchor, bound));
  // The LWR4 at zero stands straight up: shoulder axis point at the base origin, and the tip at
  // the sum of the link offsets (FACTS: 0.3105 + 0.4 + 0.39 + 0.078 m to the flange, plus the
  // tool): the bound equals the stretched height exactly.
  const Eigen::Vector3d tip0 = test::tipPose(*model, Eigen::VectorXd::Zero(7)).translation();
  EXPECT_NEAR(bound, (tip0 - anchor).norm(), 1e-9);
  EXPECT_NEAR(anchor.norm(), 0.0, 1e-12);
  const std::uint64_t seed = 5;
  SCOPED_TRACE("seed " + std::to_string(seed));
  Rng rng(seed);
  Eigen::VectorXd q(7);
  double farthest = 0.0;
  for (int i = 0; i < 2000; ++i) {
    model->sampleUniform(rng, q);
    farthest = std::max(farthest, (test::tipPose(*model, q).translation() - anchor).norm());
  }
  EXPECT_LE(farthest, bound + 1e-12);
  EXPECT_GT(farthest, 0.9 * bound);
  // An offset frame 0.1 m along the tip's z: the bound grows by at most 0.1 m.
  double bound2 = 0.0;
  ASSERT_TRUE(reachBound(*model, -1, test::translation(0, 0, 0.1), anchor, bound2));
  EXPECT_LE(bound2, bound + 0.1 + 1e-12);
  EXPECT_GE(bound2, bound - 0.1 - 1e-12);
  EXPECT_FALSE(reachBound(*model, 999, Eigen::Isometry3d::Identity(), anchor, bound2));
}

struct CartesianWallProblem : ::testing::Test {
  std::shared_ptr<const UrdfRobotModel> model = plannerLwr4();
  WallScene scene;
  MotionValidator validator{*model, scene.world, AllowedCollisionMatrix(*model)};
  CartesianGoal goal = goalAt(*model, scene.goal);

  void SetUp() override {
    // The problem is not trivial: the straight segment crosses the wall.
    MotionCheckResult r;
    ASSERT_EQ(validator.checkMotion(scene.start, scene.goal, nullptr, r), Status::kSuccess);
    ASSERT_FALSE(r.valid);
    StateCheckResult s;
    ASSERT_EQ(validator.checkState(scene.start, nullptr, s), Status::kSuccess);
    ASSERT_TRUE(s.valid);
  }

  void expectSolved(const PlanningResult& result) {
    ASSERT_EQ(result.status, Status::kSuccess) << toString(result.status);
    test::expectReachesGoal(*model, scene.world, scene.start, goal, result);
    EXPECT_NEAR(result.goal_distance, CartesianMetric{}.distance(test::tipPose(*model, result.path.waypoints.back()),
                                                                 goal.world_T_goal),
                1e-12);
    EXPECT_GE(result.stats.approach_attempts, result.stats.approach_successes);
    EXPECT_GE(result.stats.solutions, 1);
    EXPECT_TRUE(std::isfinite(result.stats.time_to_first_solution));
    EXPECT_LE(result.stats.time_to_first_solution, result.stats.seconds);
    EXPECT_EQ(result.stats.vertices >= static_cast<int>(result.path.size()), true);
  }
};

TEST_F(CartesianWallProblem, RrtReachesTheCartesianGoalOverTheWall) {
  CartesianRrtOptions options;
  options.seed = 3;
  CartesianRrt planner(*model, validator, options);
  PlanningResult result;
  const Status st = planner.plan(scene.start, goal, TerminationCondition::after(3.0), result);
  EXPECT_EQ(st, result.status);
  expectSolved(result);
  // The goal is reached by an approach from the tree or by a goal configuration that an
  // approach found (the second tree of the bidirectional variant).
  EXPECT_GE(result.stats.approach_successes + result.stats.goal_roots, 1);
  // The hand has to climb over the wall (top at 0.5 m) from z = 0.24 m: some waypoint's hand is
  // above the wall or beside its end (x > -0.2 m or x < -0.9 m).
  bool passes = false;
  for (const auto& q : result.path.waypoints) {
    const Eigen::Vector3d p = test::tipPose(*model, q).translation();
    passes = passes || p.z() > 0.5 || p.x() > -0.2 || p.x() < -0.9;
  }
  EXPECT_TRUE(passes);
  std::printf("rrt: %zu waypoints, length %.3f rad, %d vertices, %ld motion checks, %.3f s\n", result.path.size(),
              result.length, result.stats.vertices, result.stats.motion_checks, result.stats.seconds);
}

TEST_F(CartesianWallProblem, SameSeedSameResult) {
  CartesianRrtOptions options;
  options.seed = 11;
  CartesianRrt a(*model, validator, options);
  CartesianRrt b(*model, validator, options);
  PlanningResult ra, rb, rc;
  a.plan(scene.start, goal, TerminationCondition::after(3.0), ra);
  b.plan(scene.start, goal, TerminationCondition::after(3.0), rb);
  a.plan(scene.start, goal, TerminationCondition::after(3.0), rc);  // the same planner again
  ASSERT_EQ(ra.status, Status::kSuccess);
  ASSERT_EQ(ra.path.size(), rb.path.size());
  ASSERT_EQ(ra.path.size(), rc.path.size());
  for (std::size_t i = 0; i < ra.path.size(); ++i) {
    EXPECT_EQ(ra.path.waypoints[i], rb.path.waypoints[i]);
    EXPECT_EQ(ra.path.waypoints[i], rc.path.waypoints[i]);
  }
  EXPECT_EQ(ra.stats.iterations, rb.stats.iterations);
  EXPECT_EQ(ra.stats.motion_checks, rb.stats.motion_checks);
}

TEST_F(CartesianWallProblem, RrtStarImprovesWithIterationsAndBeatsRrt) {
  // Bounded by iterations, not time, so that the runs are exact prefixes of each other.
  // (Seed, iteration budgets): few, to keep the test fast; quick_planners and eval_planning run
  // the long budgets. Seed 1 improves between its budgets (60 -> 100 iterations; with the same
  // seed the longer run continues the shorter one exactly): a strict decrease is expected there.
  struct Run {
    std::uint64_t seed;
    std::vector<long> budgets;
    bool strictly_decreasing;
  };
  for (const Run& run : {Run{1, {60, 100}, true}, Run{3, {60}, false}}) {
    const std::uint64_t seed = run.seed;
    SCOPED_TRACE("seed " + std::to_string(seed));
    // The paper's single tree, one step per sample, every approach step a vertex, RRT* from the
    // first vertex.
    CartesianRrtOptions rrt_options;
    rrt_options.seed = seed;
    rrt_options.greedy_extension = false;
    rrt_options.bidirectional = false;
    rrt_options.lazy_rewiring = false;
    rrt_options.lazy_approach_checks = false;
    CartesianRrt rrt(*model, validator, rrt_options);
    PlanningResult plain;
    rrt.plan(scene.start, goal, TerminationCondition::after(3.0), plain);
    ASSERT_EQ(plain.status, Status::kSuccess);

    CartesianRrtOptions star_options = rrt_options;
    star_options.optimize = true;
    star_options.optimization_time = 1e9;
    double previous = std::numeric_limits<double>::infinity(), first = previous;
    for (const long iterations : run.budgets) {
      star_options.max_iterations = iterations;
      CartesianRrt star(*model, validator, star_options);
      PlanningResult r;
      star.plan(scene.start, goal, TerminationCondition::after(5.0), r);
      ASSERT_EQ(r.status, Status::kSuccess) << iterations << " iterations";
      expectSolved(r);
      EXPECT_LE(r.length, previous + 1e-12) << iterations << " iterations";
      if (!std::isfinite(first)) first = r.length;
      previous = r.length;
      std::printf("seed %lu: rrt %.3f rad, rrt* %ld iterations %.3f rad (%d solutions)\n",
                  static_cast<unsigned long>(seed), plain.length, iterations, r.length, r.stats.solutions);
    }
    if (run.strictly_decreasing) {
      EXPECT_LT(previous, first - 0.01);
    }
    EXPECT_LE(previous, plain.length);
  }
}

TEST_F(CartesianWallProblem, BidirectionalVariantJoinsTheGoalTreeAndStaysCertified) {
  // Seeds 1..4 with the defaults (bidirectional, greedy extension): every one solved, every path
  // re-checked every 0.001 rad independently (expectSolved), and each goal root comes from a
  // failed approach (a collision or a stall). Without the variant no root is made.
  int through_goal_tree = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    CartesianRrtOptions options;
    options.seed = seed;
    ASSERT_TRUE(options.bidirectional);
    CartesianRrt planner(*model, validator, options);
    PlanningResult r;
    planner.plan(scene.start, goal, TerminationCondition::after(3.0), r);
    expectSolved(r);
    EXPECT_LE(r.stats.goal_roots, r.stats.approach_collisions + r.stats.approach_stalls);
    if (r.stats.approach_successes == 0) {
      // The end was not reached by an approach from the first tree: it is a goal root.
      EXPECT_GE(r.stats.goal_roots, 1);
      ++through_goal_tree;
    }
    options.bidirectional = false;
    CartesianRrt single(*model, validator, options);
    PlanningResult s;
    single.plan(scene.start, goal, TerminationCondition::after(3.0), s);
    expectSolved(s);
    EXPECT_EQ(s.stats.goal_roots, 0);
    EXPECT_GE(s.stats.approach_successes, 1);
    std::printf("seed %lu: bidirectional %.4f s (%d roots, %d approach successes), single tree %.4f s\n",
                static_cast<unsigned long>(seed), r.stats.time_to_first_solution, r.stats.goal_roots,
                r.stats.approach_successes, s.stats.time_to_first_solution);
  }
  // Over the wall, approaches from the start side collide: the second tree carries some solutions.
  EXPECT_GE(through_goal_tree, 1);
}

TEST_F(CartesianWallProblem, FixedGoalConfigurationModeEndsExactlyThere) {
  for (const bool optimize : {false, true}) {
    SCOPED_TRACE(optimize ? "rrt*" : "rrt");
    CartesianRrtOptions options;
    options.optimize = optimize;
    options.goal_bias = 0.3;
    options.max_iterations = optimize ? 400 : 0;
    options.optimization_time = optimize ? 1e9 : 0.0;
    CartesianRrt planner(*model, validator, options);
    PlanningResult result;
    planner.plan(scene.start, scene.goal, TerminationCondition::after(5.0), result);
    ASSERT_EQ(result.status, Status::kSuccess) << toString(result.status);
    test::expectValidPath(*model, scene.world, scene.start, result);
    EXPECT_LE((result.path.waypoints.back() - scene.goal).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_EQ(result.stats.approach_attempts, 0);
    // The straight segment is blocked, so the path is longer than the straight distance.
    EXPECT_GT(result.length, (scene.goal - scene.start).norm());
  }
}

TEST(CartesianRrt, EmptyWorldGoalNearTheStartIsReachedByAnApproach) {
  const auto model = plannerLwr4();
  const CollisionWorld world;
  MotionValidator validator(*model, world, AllowedCollisionMatrix(*model));
  const Eigen::VectorXd start = test::lwr4Config(0.3, 0.5, 0.2, -1.2, 0.1, 0.6, 0.0);
  CartesianGoal goal;
  goal.world_T_goal = test::tipPose(*model, start) * test::translation(0.05, -0.03, 0.08);
  CartesianRrtOptions options;
  options.approach_probability = 1.0;  // approach attempts only: the first one must succeed
  options.max_iterations = 1;
  CartesianRrt planner(*model, validator, options);
  PlanningResult result;
  ASSERT_EQ(planner.plan(start, goal, TerminationCondition::after(2.0), result), Status::kSuccess);
  EXPECT_EQ(result.stats.approach_attempts, 1);
  EXPECT_EQ(result.stats.approach_successes, 1);
  test::expectReachesGoal(*model, world, start, goal, result);
  // Every approach vertex's hand lies near the straight Cartesian line (0.1 m long, steps of
  // 0.05 m): within the coarse step tolerance of it.
  const Eigen::Vector3d p0 = test::tipPose(*model, start).translation();
  const Eigen::Vector3d p1 = goal.world_T_goal.translation();
  for (const auto& q : result.path.waypoints) {
    const Eigen::Vector3d x = test::tipPose(*model, q).translation();
    const double s = std::clamp((x - p0).dot(p1 - p0) / (p1 - p0).squaredNorm(), 0.0, 1.0);
    EXPECT_LT((x - (p0 + s * (p1 - p0))).norm(), 0.01);
  }
  // A goal already met at the start: the path is the start alone.
  CartesianGoal here;
  here.world_T_goal = test::tipPose(*model, start);
  ASSERT_EQ(planner.plan(start, here, TerminationCondition::after(1.0), result), Status::kSuccess);
  EXPECT_EQ(result.path.size(), 1u);
  EXPECT_EQ(result.length, 0.0);
}

TEST(CartesianRrt, LazyApproachChecksCertifyTheChainInFewerSegments) {
  // Empty world, a goal 0.13 m from the start: the first iteration is an approach from the start.
  // Step by step, every one of the ceil(d_C / approach_step) chain configurations is certified
  // and becomes a vertex; lazily, the whole chain is one certified segment (nothing refuses it).
  const auto model = plannerLwr4();
  const CollisionWorld world;
  MotionValidator validator(*model, world, AllowedCollisionMatrix(*model));
  const Eigen::VectorXd start = test::lwr4Config(0.3, 0.5, 0.2, -1.2, 0.1, 0.6, 0.0);
  CartesianGoal goal;
  goal.world_T_goal = test::tipPose(*model, start) * test::translation(0.08, -0.06, 0.08);
  const double d_c = CartesianMetric{}.distance(test::tipPose(*model, start), goal.world_T_goal);
  const int steps = static_cast<int>(std::ceil(d_c / 0.05));
  ASSERT_EQ(steps, 3);
  for (const bool lazy : {false, true}) {
    SCOPED_TRACE(lazy ? "lazy" : "step by step");
    CartesianRrtOptions options;
    options.lazy_approach_checks = lazy;
    options.max_iterations = 1;
    CartesianRrt planner(*model, validator, options);
    PlanningResult result;
    ASSERT_EQ(planner.plan(start, goal, TerminationCondition::after(2.0), result), Status::kSuccess);
    EXPECT_EQ(result.stats.approach_attempts, 1);
    EXPECT_EQ(result.stats.approach_successes, 1);
    EXPECT_EQ(result.stats.motion_checks, lazy ? 1 : steps);
    EXPECT_EQ(result.path.size(), lazy ? 2u : static_cast<std::size_t>(steps + 1));
    test::expectReachesGoal(*model, world, start, goal, result);
  }
}

TEST(CartesianRrt, MobileManipulatorReachesOverAWorkbenchWithoutDrivingUnderIt) {
  // A workbench like the use-case hall's (top 0.8 m x 1.6 m at 0.85-0.9 m on four legs), a
  // grasp 0.5 m beyond its near edge: the platform must stop in front of it. The goal comes from
  // a seeded collision-free IK solve with the platform in front of the bench. The default
  // approach descent (platform x, y weight 2, yaw 0.25, posture kept) and the unweighted one,
  // each with both certifications, solve it; every path is re-checked densely (0.001 rad) and
  // ends on the goal. With the defaults the approach from the start is the whole answer.
  const auto model = test::plannerOmnirob();
  CollisionWorld world;
  world.addObject("top", Shape::box(0.8, 1.6, 0.05), test::translation(-2.6, 0.0, 0.875));
  int leg = 0;
  for (const double x : {-2.25, -2.95}) {
    for (const double y : {-0.75, 0.75}) {
      world.addObject("leg_" + std::to_string(++leg), Shape::box(0.05, 0.05, 0.85), test::translation(x, y, 0.425));
    }
  }
  MotionValidator validator(*model, world, AllowedCollisionMatrix(*model));
  Eigen::VectorXd transport = model->neutralConfiguration();
  transport.tail<7>() << 0.0, -0.5, 0.0, 1.2, 0.0, -0.8, 0.0;
  Eigen::VectorXd seed = transport;
  seed.head<3>() << -1.75, 0.05, M_PI;
  IkOptions ik_options;
  ik_options.collision_free = true;
  ik_options.preferred = seed;
  ik_options.max_attempts = 20;
  ik_options.timeout = 5.0;
  IkSolver ik(*model, ik_options);
  const Eigen::Isometry3d target =
      test::translation(-2.7, 0.05, 1.08) *
      Eigen::Isometry3d(Eigen::AngleAxisd(M_PI + M_PI / 6, Eigen::Vector3d::UnitY()));
  IkResult solved;
  ASSERT_EQ(ik.solve(target, seed, solved, &validator), Status::kSuccess);
  CartesianGoal goal;
  goal.world_T_goal = test::tipPose(*model, solved.q);
  Eigen::VectorXd start = transport;
  start.head<3>() << 0.5, 0.4, 0.6;
  StateCheckResult s;
  ASSERT_EQ(validator.checkState(start, nullptr, s), Status::kSuccess);
  ASSERT_TRUE(s.valid);
  for (const bool weighted : {true, false}) {
    for (const bool lazy : {true, false}) {
      SCOPED_TRACE(testing::Message() << (weighted ? "defaults" : "unweighted") << (lazy ? ", lazy" : ", step by step"));
      CartesianRrtOptions options;
      options.optimize = true;
      if (!weighted) {
        options.approach_platform_weight = 1.0;
        options.approach_platform_yaw_weight = 1.0;
        options.approach_keeps_posture = false;
      }
      options.lazy_approach_checks = lazy;
      options.sample_lower = model->lowerLimits();
      options.sample_upper = model->upperLimits();
      options.sample_lower.head(2) << -4.0, -3.0;
      options.sample_upper.head(2) << 4.0, 3.0;
      CartesianRrt planner(*model, validator, options);
      PlanningResult result;
      ASSERT_EQ(planner.plan(start, goal, TerminationCondition::after(5.0), result), Status::kSuccess)
          << toString(result.status);
      test::expectReachesGoal(*model, world, start, goal, result);
      // In front of the bench: the platform centre stays out of the top's footprint.
      EXPECT_GT(result.path.waypoints.back()[0], -2.2);
      if (weighted) {
        EXPECT_EQ(result.stats.approach_attempts, 1);
        EXPECT_EQ(result.stats.iterations, 1);
      }
      std::printf("workbench, %s, %s: %.4f s, %ld motion checks, %d approaches\n", weighted ? "defaults" : "unweighted",
                  lazy ? "lazy" : "step by step", result.stats.time_to_first_solution,
                  result.stats.motion_checks, result.stats.approach_attempts);
    }
  }
}

TEST(CartesianRrt, UnreachableGoalsEndWithinTheDeadline) {
  const auto model = plannerLwr4();
  WallScene scene;
  MotionValidator validator(*model, scene.world, AllowedCollisionMatrix(*model));
  CartesianRrt planner(*model, validator, {});
  PlanningResult result;
  // 2 m beyond the reach: refused at once by the reach bound.
  CartesianGoal far;
  far.world_T_goal = test::translation(0.0, 0.0, 1.3485 + 2.0);
  auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(planner.plan(scene.start, far, TerminationCondition::after(0.5), result), Status::kNoSolution);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 0.05);
  EXPECT_TRUE(result.path.empty());
  // Within reach but inside the wall: the search runs until the deadline.
  CartesianGoal inside;
  inside.world_T_goal = test::translation(-0.55, 0.0, 0.25);
  const double deadline = 0.3;
  t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(planner.plan(scene.start, inside, TerminationCondition::after(deadline), result), Status::kTimeout);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(took, deadline);
  EXPECT_LT(took, deadline + 0.1);
  EXPECT_TRUE(result.path.empty());
  EXPECT_GT(result.stats.approach_attempts, 0);
  // With approximate solutions: the path to the vertex nearest to the goal, kApproximate.
  CartesianRrtOptions approx;
  approx.approximate_solutions = true;
  CartesianRrt approx_planner(*model, validator, approx);
  EXPECT_EQ(approx_planner.plan(scene.start, inside, TerminationCondition::after(0.2), result), Status::kApproximate);
  test::expectValidPath(*model, scene.world, scene.start, result);
  const double start_distance = CartesianMetric{}.distance(test::tipPose(*model, scene.start), inside.world_T_goal);
  EXPECT_LT(result.goal_distance, start_distance);
  EXPECT_NEAR(result.goal_distance,
              CartesianMetric{}.distance(test::tipPose(*model, result.path.waypoints.back()), inside.world_T_goal),
              1e-12);
  // A stop flag ends it with kStopped.
  std::atomic<bool> stop{true};
  EXPECT_EQ(planner.plan(scene.start, inside, TerminationCondition(&stop), result), Status::kStopped);
}

TEST(CartesianRrt, BadInputGetsTheRightStatus) {
  const auto model = plannerLwr4();
  WallScene scene;
  MotionValidator validator(*model, scene.world, AllowedCollisionMatrix(*model));
  CartesianRrt planner(*model, validator, {});
  PlanningResult result;
  const CartesianGoal good = goalAt(*model, scene.goal);
  const auto tc = TerminationCondition::after(0.5);

  CartesianGoal nan_goal = good;
  nan_goal.world_T_goal.translation().x() = std::nan("");
  EXPECT_EQ(planner.plan(scene.start, nan_goal, tc, result), Status::kInvalidGoal);
  CartesianGoal skew = good;
  skew.world_T_goal.linear() *= 1.01;  // a quaternion of norm != 1
  EXPECT_EQ(planner.plan(scene.start, skew, tc, result), Status::kInvalidGoal);
  CartesianGoal sheared = good;
  sheared.world_T_goal.linear()(0, 1) += 0.01;
  EXPECT_EQ(planner.plan(scene.start, sheared, tc, result), Status::kInvalidGoal);
  CartesianGoal bad_link = good;
  bad_link.link = model->numLinks();
  EXPECT_EQ(planner.plan(scene.start, bad_link, tc, result), Status::kInvalidGoal);
  CartesianGoal bad_tol = good;
  bad_tol.position_tolerance = 0.0;
  EXPECT_EQ(planner.plan(scene.start, bad_tol, tc, result), Status::kInvalidGoal);

  // Start in collision (hand inside the wall), outside the limits, wrong size, NaN.
  Eigen::VectorXd in_wall = test::lwr4Config(0.0, 0.6, 0.0, -1.4, 0.0, 0.9, 0.0);
  StateCheckResult s;
  validator.checkState(in_wall, nullptr, s);
  ASSERT_FALSE(s.valid);
  EXPECT_EQ(planner.plan(in_wall, good, tc, result), Status::kInvalidStart);
  Eigen::VectorXd beyond = scene.start;
  beyond[1] = model->upperLimits()[1] + 0.01;
  EXPECT_EQ(planner.plan(beyond, good, tc, result), Status::kInvalidStart);
  EXPECT_EQ(planner.plan(Eigen::VectorXd::Zero(6), good, tc, result), Status::kInvalidStart);
  Eigen::VectorXd nan_start = scene.start;
  nan_start[2] = std::nan("");
  EXPECT_EQ(planner.plan(nan_start, good, tc, result), Status::kInvalidStart);
  EXPECT_TRUE(result.path.empty());

  // Fixed goal configuration: in collision, outside the limits, wrong size.
  EXPECT_EQ(planner.plan(scene.start, in_wall, tc, result), Status::kInvalidGoal);
  EXPECT_EQ(planner.plan(scene.start, beyond, tc, result), Status::kInvalidGoal);
  EXPECT_EQ(planner.plan(scene.start, Eigen::VectorXd(Eigen::VectorXd::Zero(8)), tc, result), Status::kInvalidGoal);

  // Options: named with their value.
  CartesianRrtOptions bad;
  bad.range = -1.0;
  EXPECT_THROW_WITH(CartesianRrt(*model, validator, bad), InvalidArgumentError, "range", "-1");
  bad = {};
  bad.approach_probability = 1.5;
  EXPECT_THROW_WITH(CartesianRrt(*model, validator, bad), InvalidArgumentError, "approach_probability", "1.5");
  bad = {};
  bad.sample_lower = Eigen::VectorXd::Zero(3);
  bad.sample_upper = Eigen::VectorXd::Zero(3);
  EXPECT_THROW_WITH(CartesianRrt(*model, validator, bad), InvalidArgumentError, "sample_lower", "7");
}

TEST(CartesianRrt, MobileManipulatorDrivesToAGoalBeyondTheArmsReach) {
  const auto model = test::plannerOmnirob();
  ASSERT_EQ(model->numJoints(), 10);
  CollisionWorld world;
  world.addObject("table", Shape::box(0.8, 1.2, 0.05), test::translation(2.2, 0.0, 0.725));
  MotionValidator validator(*model, world, AllowedCollisionMatrix(*model));
  Eigen::VectorXd start = model->neutralConfiguration();
  start[2] = 3.0;  // yaw near +pi: the short way to the goal's yaw wraps through pi
  StateCheckResult s;
  ASSERT_EQ(validator.checkState(start, nullptr, s), Status::kSuccess);
  ASSERT_TRUE(s.valid);
  // The goal: the hand of a configuration with the base 1.2 m ahead, yawed to -2.9 rad.
  Eigen::VectorXd q_goal = start;
  q_goal[0] = 1.2;
  q_goal[1] = 0.1;
  q_goal[2] = -2.9;
  q_goal.tail(7) = test::lwr4Config(0.2, 0.5, 0.0, -1.0, 0.0, 0.8, 0.0);
  ASSERT_EQ(validator.checkState(q_goal, nullptr, s), Status::kSuccess);
  ASSERT_TRUE(s.valid);
  CartesianGoal goal;
  goal.world_T_goal = test::tipPose(*model, q_goal);
  CartesianRrtOptions options;
  options.seed = 2;
  options.sample_lower = model->lowerLimits();
  options.sample_upper = model->upperLimits();
  options.sample_lower.head(2) << -1.0, -1.5;
  options.sample_upper.head(2) << 2.5, 1.5;
  CartesianRrt planner(*model, validator, options);
  PlanningResult result;
  ASSERT_EQ(planner.plan(start, goal, TerminationCondition::after(4.0), result), Status::kSuccess)
      << toString(result.status);
  test::expectReachesGoal(*model, world, start, goal, result);
  for (const auto& q : result.path.waypoints) EXPECT_LT(std::abs(q[2]), M_PI + 1e-12);
  std::printf("omnirob: %zu waypoints, length %.3f, %d vertices, %.3f s\n", result.path.size(), result.length,
              result.stats.vertices, result.stats.seconds);
}

}  // namespace
}  // namespace safemanip
