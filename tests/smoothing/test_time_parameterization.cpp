// Tests of the time parameterizations: hand-computed durations, every limit at every 1 kHz
// sample, interleaving gains and their verification against the box, bad input.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "safemanip/core/random.hpp"
#include "smoothing/smoothing_test_util.hpp"

namespace safemanip {
namespace {

using Eigen::VectorXd;
using test::ArmScene;
using test::armAt;
using test::lwr4;

// Rest-to-rest time of one joint moving d with limits v, a (hand formula).
double restToRest(double d, double v, double a) {
  d = std::abs(d);
  return d >= v * v / a ? d / v + v / a : 2.0 * std::sqrt(d / a);
}

// Samples the trajectory at 1 kHz and checks velocity (sampled) and acceleration (finite
// differences of the sampled positions) against the scaled limits; returns the samples.
void expectLimitsAtEveryMillisecond(const Trajectory& t, double vscale, double ascale,
                                    const std::string& what) {
  const RobotModel& m = lwr4();
  const VectorXd vmax = m.velocityLimits() * vscale, amax = m.accelerationLimits() * ascale;
  const int n = m.numJoints();
  const double dt = 1e-3;
  const int steps = static_cast<int>(std::floor(t.duration() / dt));
  VectorXd q(n), v(n), q_prev(n), q_prev2(n), dummy(n);
  double worst_v = 0.0, worst_a = 0.0;
  for (int k = 0; k <= steps; ++k) {
    ASSERT_EQ(t.sample(k * dt, q, v), Status::kSuccess);
    for (int j = 0; j < n; ++j) worst_v = std::max(worst_v, std::abs(v[j]) / vmax[j]);
    if (k >= 2) {
      // Second difference of a C1 piecewise quadratic: a weighted mean of accelerations.
      for (int j = 0; j < n; ++j) {
        const double acc = (q[j] - 2.0 * q_prev[j] + q_prev2[j]) / (dt * dt);
        worst_a = std::max(worst_a, std::abs(acc) / amax[j]);
      }
    }
    q_prev2 = q_prev;
    q_prev = q;
  }
  // Velocity exactly; acceleration within 1e-6 relative (rounding of q / dt^2).
  EXPECT_LE(worst_v, 1.0 + 1e-12) << what;
  EXPECT_LE(worst_a, 1.0 + 1e-6) << what;
  // It reaches the limits somewhere (the profile is time-optimal per segment or joint).
  EXPECT_GT(worst_a, 0.9) << what;
}

TEST(TimeParameterization, SingleJointTrapezoidAndTriangleByHand) {
  const RobotModel& m = lwr4();
  const double v = m.velocityLimits()[0], a = m.accelerationLimits()[0];
  VectorXd q0 = VectorXd::Zero(7), q1 = q0, q2 = q0;
  q1[0] = 1.0;  // 1 rad: v^2 / a = 0.784 < 1, trapezoid
  q2[0] = 1.5;  // then 0.5 rad: triangle
  const Path p{{q0, q1, q2}};
  TimeParameterizationOptions o;
  const double expected = 1.0 / v + v / a + 2.0 * std::sqrt(0.5 / a);
  EXPECT_NEAR(restToRest(1.0, v, a) + restToRest(0.5, v, a), expected, 1e-15);
  EXPECT_NEAR(synchronizedDuration(m, p, o), expected, 1e-12);
  Trajectory t;
  TimeParameterizationReport r;
  ASSERT_EQ(timeSynchronized(m, p, o, t, &r), Status::kSuccess);
  EXPECT_NEAR(t.duration(), expected, 1e-12);
  EXPECT_EQ(r.synchronized_vertices, 1);
  // At the vertex the joint is at q1 and at rest; at half the first segment it is at 0.5 rad.
  VectorXd q(7), qd(7);
  ASSERT_EQ(t.sample(restToRest(1.0, v, a), q, qd), Status::kSuccess);
  EXPECT_NEAR(q[0], 1.0, 1e-12);
  EXPECT_NEAR(qd[0], 0.0, 1e-12);
  ASSERT_EQ(t.sample(0.5 * restToRest(1.0, v, a), q, qd), Status::kSuccess);
  EXPECT_NEAR(q[0], 0.5, 1e-12);
  EXPECT_NEAR(qd[0], v, 1e-12);
  // Halving the velocity limit: 1 rad at v / 2 with a: 2 / v + v / (2 a).
  o.velocity_scale = 0.5;
  EXPECT_NEAR(synchronizedDuration(m, Path{{q0, q1}}, o), 2.0 / v + v / (2.0 * a), 1e-12);
}

TEST(TimeParameterization, SynchronizedScalesTheOtherJointsOntoTheSegment) {
  // Joint 1 moves 1 rad, joint 5 (faster) 0.5 rad: joint 1 limits; joint 5 follows scaled, so
  // the trajectory stays on the straight segment.
  const RobotModel& m = lwr4();
  VectorXd q0 = VectorXd::Zero(7), q1 = q0;
  q1[0] = 1.0;
  q1[4] = 0.5;
  Trajectory t;
  ASSERT_EQ(timeSynchronized(m, Path{{q0, q1}}, {}, t), Status::kSuccess);
  EXPECT_NEAR(t.duration(), restToRest(1.0, m.velocityLimits()[0], m.accelerationLimits()[0]),
              1e-12);
  VectorXd q(7), qd(7);
  for (double s = 0.0; s <= t.duration(); s += 0.0137) {
    ASSERT_EQ(t.sample(s, q, qd), Status::kSuccess);
    EXPECT_NEAR(q[4], 0.5 * q[0], 1e-12);
  }
  expectLimitsAtEveryMillisecond(t, 1.0, 1.0, "synchronized");
}

TEST(TimeParameterization, InterleavingOverlapsTheSlowJointsOfTwoSegments) {
  // Segment 1 moves only joint 1, segment 2 only joint 2: interleaved, joint 2 starts at once
  // (it has nothing to do in segment 1 and the vertex before is the start), so both run at the
  // same time: half the synchronized time.
  ArmScene scene(false);
  const RobotModel& m = lwr4();
  VectorXd q0 = VectorXd::Zero(7), q1 = q0, q2 = q0;
  q1[0] = 1.0;
  q2[0] = 1.0;
  q2[1] = 1.0;
  const Path p{{q0, q1, q2}};
  const double t1 = restToRest(1.0, m.velocityLimits()[0], m.accelerationLimits()[0]);
  const double t2 = restToRest(1.0, m.velocityLimits()[1], m.accelerationLimits()[1]);
  Trajectory sync, inter;
  ASSERT_EQ(timeSynchronized(m, p, {}, sync), Status::kSuccess);
  TimeParameterizationReport r;
  TimeParameterizationOptions scheduling_only;  // the scheduler alone (no path shift)
  scheduling_only.shift_joint_motions = false;
  ASSERT_EQ(timeInterleaved(*scene.context, p, scheduling_only, inter, &r), Status::kSuccess);
  EXPECT_NEAR(sync.duration(), t1 + t2, 1e-12);
  EXPECT_NEAR(inter.duration(), std::max(t1, t2), 1e-12);
  EXPECT_EQ(r.failed_chords, 0);
  EXPECT_EQ(r.synchronized_vertices, 0);
  EXPECT_GT(r.motion_checks, 2);
  EXPECT_LE(r.max_chord_deviation, TimeParameterizationOptions{}.chord_tolerance);
  expectLimitsAtEveryMillisecond(inter, 1.0, 1.0, "interleaved");
  // Ends at the goal at rest.
  VectorXd q(7), qd(7);
  ASSERT_EQ(inter.sample(inter.duration(), q, qd), Status::kSuccess);
  EXPECT_LT((q - q2).norm(), 1e-12);
  EXPECT_LT(qd.norm(), 1e-12);
}

TEST(TimeParameterization, AJointThatKeepsItsDirectionDoesNotStopAtTheVertex) {
  // Joint 1 goes 0 -> 0.5 -> 1 (same direction), joint 2 goes 0 -> 0.3 -> 0 (reverses).
  // Interleaved: joint 1 makes one 1 rad trapezoid; joint 2 two 0.3 rad triangles, the second
  // starting when it finished the first. Synchronized: two triangles of the segment profile.
  ArmScene scene(false);
  const RobotModel& m = lwr4();
  const double v = m.velocityLimits()[0], a = m.accelerationLimits()[0];
  ASSERT_EQ(m.velocityLimits()[1], v);
  ASSERT_EQ(m.accelerationLimits()[1], a);
  VectorXd q0 = VectorXd::Zero(7), q1 = q0, q2 = q0;
  q1[0] = 0.5;
  q1[1] = 0.3;
  q2[0] = 1.0;
  const Path p{{q0, q1, q2}};
  Trajectory sync, inter;
  TimeParameterizationReport r;
  ASSERT_EQ(timeSynchronized(m, p, {}, sync), Status::kSuccess);
  TimeParameterizationOptions scheduling_only;  // the scheduler alone (no path shift)
  scheduling_only.shift_joint_motions = false;
  ASSERT_EQ(timeInterleaved(*scene.context, p, scheduling_only, inter, &r), Status::kSuccess);
  EXPECT_NEAR(sync.duration(), 2.0 * restToRest(0.5, v, a), 1e-12);
  EXPECT_NEAR(inter.duration(), std::max(restToRest(1.0, v, a), 2.0 * restToRest(0.3, v, a)),
              1e-12);
  EXPECT_EQ(r.failed_chords, 0);
  // Joint 1 passes 0.5 rad without stopping: at its half time it is at 0.5 rad at full speed.
  VectorXd q(7), qd(7);
  ASSERT_EQ(inter.sample(0.5 * restToRest(1.0, v, a), q, qd), Status::kSuccess);
  EXPECT_NEAR(q[0], 0.5, 1e-12);
  EXPECT_NEAR(qd[0], v, 1e-12);
  expectLimitsAtEveryMillisecond(inter, 1.0, 1.0, "merged");
}

TEST(TimeParameterization, InterleavingIsVerifiedAndFallsBackAroundTheBox) {
  // Raise the arm (joint 2 only), swing it over the box (joint 1 only), lower it (joint 2).
  // Interleaved, joint 1 would start swinging at once while the arm is still low, through the
  // box. The verification must catch that and synchronize there; dense samples of the result
  // are collision-free.
  ArmScene scene(true);
  const Path p{{armAt(-0.6, M_PI / 2), armAt(-0.6, 0.7), armAt(0.6, 0.7), armAt(0.6, M_PI / 2)}};
  Trajectory inter, sync;
  TimeParameterizationReport r;
  ASSERT_EQ(timeInterleaved(*scene.context, p, {}, inter, &r), Status::kSuccess);
  ASSERT_EQ(timeSynchronized(lwr4(), p, {}, sync), Status::kSuccess);
  EXPECT_LE(inter.duration(), sync.duration() + 1e-12);
  VectorXd q(7), qd(7);
  StateCheckResult s;
  int colliding = 0;
  for (double t = 0.0; t <= inter.duration(); t += 1e-3) {
    ASSERT_EQ(inter.sample(t, q, qd), Status::kSuccess);
    ASSERT_EQ(scene.validator->checkState(q, nullptr, s), Status::kSuccess);
    if (!s.valid) ++colliding;
  }
  EXPECT_EQ(colliding, 0);
  // The unverified interleaved motion (no obstacle) does collide with the box: the check above
  // is not vacuous.
  ArmScene free_scene(false);
  Trajectory unchecked;
  ASSERT_EQ(timeInterleaved(*free_scene.context, p, {}, unchecked), Status::kSuccess);
  int unchecked_colliding = 0;
  for (double t = 0.0; t <= unchecked.duration(); t += 1e-3) {
    ASSERT_EQ(unchecked.sample(t, q, qd), Status::kSuccess);
    ASSERT_EQ(scene.validator->checkState(q, nullptr, s), Status::kSuccess);
    if (!s.valid) ++unchecked_colliding;
  }
  EXPECT_GT(unchecked_colliding, 0);
  EXPECT_GT(r.failed_chords, 0);
  EXPECT_GE(r.fallback_rounds, 1);
}

TEST(TimeParameterization, ShiftingTheSlowJointIntoTheSegmentBeforeSavesItsTimeByHand) {
  // Segment 1: joint 1 moves 1 rad. Segment 2: joint 2 moves 1 rad, joint 1 back 0.2 rad.
  // Synchronized: T(1) + T(1) (joint 2 limits segment 2). Interleaved: joint 2, the slowest of
  // segment 2, has nothing to do in segment 1 and shifts all its motion there (it starts at
  // once); joint 1 reverses, so it stops at the vertex and then needs T(0.2). Total
  // max(T(1), T(1) + T(0.2)) = T(1) + T(0.2): a saving of T(1) - T(0.2).
  ArmScene scene(false);
  const RobotModel& m = lwr4();
  const double v0 = m.velocityLimits()[0], a0 = m.accelerationLimits()[0];
  const double v1 = m.velocityLimits()[1], a1 = m.accelerationLimits()[1];
  VectorXd q0 = VectorXd::Zero(7), q1 = q0, q2 = q0;
  q1[0] = 1.0;
  q2[0] = 0.8;
  q2[1] = 1.0;
  const Path p{{q0, q1, q2}};
  const double t_sync =
      restToRest(1.0, v0, a0) + std::max(restToRest(1.0, v1, a1), restToRest(0.2, v0, a0));
  const double t_inter =
      std::max(restToRest(1.0, v1, a1), restToRest(1.0, v0, a0) + restToRest(0.2, v0, a0));
  Trajectory sync, inter;
  TimeParameterizationReport r;
  ASSERT_EQ(timeSynchronized(m, p, {}, sync), Status::kSuccess);
  TimeParameterizationOptions scheduling_only;  // the scheduler alone (no path shift)
  scheduling_only.shift_joint_motions = false;
  ASSERT_EQ(timeInterleaved(*scene.context, p, scheduling_only, inter, &r), Status::kSuccess);
  EXPECT_NEAR(sync.duration(), t_sync, 1e-12);
  EXPECT_NEAR(inter.duration(), t_inter, 1e-12);
  // With the LWR4's limits (joints 1 and 2 equal): the saving is T(1) - T(0.2).
  ASSERT_EQ(v0, v1);
  ASSERT_EQ(a0, a1);
  EXPECT_NEAR(sync.duration() - inter.duration(),
              restToRest(1.0, v0, a0) - restToRest(0.2, v0, a0), 1e-12);
  EXPECT_EQ(r.failed_chords, 0);
  EXPECT_EQ(r.fallback_rounds, 0);
  // Joint 2 is at 1 rad and at rest when joint 1 reaches the vertex (both took T(1)).
  VectorXd q(7), qd(7);
  ASSERT_EQ(inter.sample(restToRest(1.0, v0, a0), q, qd), Status::kSuccess);
  EXPECT_NEAR(q[0], 1.0, 1e-12);
  EXPECT_NEAR(q[1], 1.0, 1e-12);
  EXPECT_NEAR(qd.norm(), 0.0, 1e-12);
  expectLimitsAtEveryMillisecond(inter, 1.0, 1.0, "shifted");
}

TEST(TimeParameterization, BisectedCouplingAroundTheBoxIsFasterThanSynchronizedAndSafe) {
  // Over the box: the free interleaving collides, full synchronization is safe; the bisected
  // coupling of each vertex lies in between. Every limit at every 1 kHz sample; a dense
  // re-check (no joint moves more than 0.001 rad between checked states) finds no collision.
  ArmScene scene(true);
  const Path p{{armAt(-0.6, M_PI / 2), armAt(-0.6, 0.7), armAt(0.6, 0.7), armAt(0.6, M_PI / 2)}};
  Trajectory inter, sync, unchecked;
  TimeParameterizationReport r;
  ASSERT_EQ(timeInterleaved(*scene.context, p, {}, inter, &r), Status::kSuccess);
  ASSERT_EQ(timeSynchronized(lwr4(), p, {}, sync), Status::kSuccess);
  ArmScene free_scene(false);
  ASSERT_EQ(timeInterleaved(*free_scene.context, p, {}, unchecked), Status::kSuccess);
  EXPECT_LE(unchecked.duration(), inter.duration() + 1e-12);
  // Bisection kept part of the interleaving: at least 5 % faster than synchronized.
  EXPECT_LT(inter.duration(), 0.95 * sync.duration());
  EXPECT_GT(r.fallback_rounds, 2);
  EXPECT_GT(r.failed_chords, 0);
  EXPECT_LT(r.synchronized_vertices, r.interior_vertices);
  std::printf("box: synchronized %.4f s, bisected %.4f s, free %.4f s, %d rounds, %d checks\n",
              sync.duration(), inter.duration(), unchecked.duration(), r.fallback_rounds,
              r.motion_checks);
  expectLimitsAtEveryMillisecond(inter, 1.0, 1.0, "bisected");
  const RobotModel& m = lwr4();
  const double dt = 1e-3 / m.velocityLimits().maxCoeff();
  VectorXd q(7), qd(7), q_prev(7);
  StateCheckResult s;
  int colliding = 0;
  double largest_step = 0.0;
  ASSERT_EQ(inter.sample(0.0, q_prev, qd), Status::kSuccess);
  for (double t = 0.0; t <= inter.duration() + dt; t += dt) {
    ASSERT_EQ(inter.sample(std::min(t, inter.duration()), q, qd), Status::kSuccess);
    largest_step = std::max(largest_step, (q - q_prev).cwiseAbs().maxCoeff());
    q_prev = q;
    ASSERT_EQ(scene.validator->checkState(q, nullptr, s), Status::kSuccess);
    if (!s.valid) ++colliding;
  }
  EXPECT_LE(largest_step, 1e-3 + 1e-12);
  EXPECT_EQ(colliding, 0);
}

TEST(JointShift, MovesTheVertexToTheHandComputedOptimum) {
  // Segment 1 moves joints 1, 2 by (2, 1) rad, segment 2 by (1, 2): synchronized 2 T(2). All
  // moves are at least v^2 / a = 0.784 rad long, where T(d) = d / v + v / a is linear. Joint 1
  // first: its vertex value x in [0, 3] gives T(max(x, 1)) + T(max(3 - x, 2)), smallest (and
  // only there) at x = 1: T(1) + T(2) = 3 / v + 2 v / a. Then joint 2 at (1, 1) has no better
  // value (T(max(1, y)) + T(max(2, 3 - y)) is smallest at y = 1).
  ArmScene scene(false);
  const RobotModel& m = lwr4();
  const double v = m.velocityLimits()[0], a = m.accelerationLimits()[0];
  ASSERT_EQ(m.velocityLimits()[1], v);
  ASSERT_EQ(m.accelerationLimits()[1], a);
  ASSERT_LT(v * v / a, 1.0);
  VectorXd q0 = VectorXd::Zero(7), q1 = q0, q2 = q0;
  q1[0] = 2.0;
  q1[1] = 1.0;
  q2[0] = 3.0;
  q2[1] = 3.0;
  // Keep inside the joint limits: joints 1, 2 of the LWR4 reach about +-2.9 / +-2.0 rad.
  q1 *= 0.5;
  q2 *= 0.5;
  const double vs = 0.5;  // half the velocity: T(d / 2) at v / 2 with a: d / v + v / (2 a)
  JointShiftOptions o;
  o.timing.velocity_scale = vs;
  Path p{{q0, q1, q2}};
  const double before = synchronizedDuration(m, p, o.timing);
  auto T = [&](double d) { return restToRest(d, vs * v, a); };
  ASSERT_GE(0.5, vs * v * vs * v / a);  // every move (0.5 .. 1.5 rad) on the linear part
  EXPECT_NEAR(before, 2.0 * T(1.0), 1e-12);
  const SmoothingReport r = shiftJointMotions(*scene.context, p, o);
  ASSERT_EQ(r.status, Status::kSuccess);
  EXPECT_EQ(r.vertices_moved, 1);
  EXPECT_NEAR(synchronizedDuration(m, p, o.timing), T(0.5) + T(1.0), 1e-9);
  EXPECT_NEAR(T(1.0) - T(0.5), 0.5 / (vs * v), 1e-12);  // the saving: 0.5 rad at v / 2
  // Joint 1's optimum (0.5) lies between grid values (step 1.5 / 64), so it ends at the grid
  // value x just below; joint 2 then has T(max(x, y)) + T(1.5 - min(x, y)), smallest only at
  // y = x, which is on its grid (the same offsets): the vertex lies on the straight line.
  EXPECT_NEAR(p.waypoints[1][0], p.waypoints[1][1], 1e-9);
  EXPECT_NEAR(p.waypoints[1][0], 0.5, 0.5 * 1.5 / o.grid + 1e-9);
  EXPECT_GT(r.motion_checks, 0);
}

TEST(JointShift, KeepsEverySegmentCertifiedAroundTheBox) {
  // Over the box: every accepted shift keeps both new segments certified, the synchronized time
  // never grows, and the interleaved timing of the result stays within every limit.
  ArmScene scene(true);
  Path p{{armAt(-0.6, M_PI / 2), armAt(-0.6, 0.7), armAt(0.6, 0.7), armAt(0.6, M_PI / 2)}};
  const double before = synchronizedDuration(lwr4(), p);
  const SmoothingReport r = shiftJointMotions(*scene.context, p);
  ASSERT_EQ(r.status, Status::kSuccess);
  EXPECT_LE(synchronizedDuration(lwr4(), p), before + 1e-12);
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    EXPECT_TRUE(scene.valid(p.waypoints[i], p.waypoints[i + 1])) << "segment " << i;
  }
  // The free space over the box lets the corners move: the time drops.
  EXPECT_GT(r.vertices_moved, 0);
  EXPECT_LT(synchronizedDuration(lwr4(), p), before);
  // Bad input: one waypoint.
  Path one{{armAt(0.0, 0.0)}};
  EXPECT_EQ(shiftJointMotions(*scene.context, one).status, Status::kInvalidInput);
}

TEST(TimeParameterization, RandomPathsKeepEveryLimitAndInterleavingIsNeverSlower) {
  ArmScene scene(false);
  const RobotModel& m = lwr4();
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    Rng rng(seed);
    Path p;
    VectorXd q(7);
    for (int k = 0; k < 6; ++k) {
      m.sampleUniform(rng, q);
      p.waypoints.push_back(0.4 * q);  // near the upright pose: free of self-collision
    }
    const double vs = seed == 2 ? 0.5 : 1.0, as = seed == 3 ? 0.25 : 1.0;
    TimeParameterizationOptions o;
    o.velocity_scale = vs;
    o.acceleration_scale = as;
    Trajectory sync, inter;
    ASSERT_EQ(timeSynchronized(m, p, o, sync), Status::kSuccess) << "seed " << seed;
    const Status st = timeInterleaved(*scene.context, p, o, inter);
    if (st == Status::kInvalidInput) continue;  // a random segment self-collides
    ASSERT_EQ(st, Status::kSuccess) << "seed " << seed;
    EXPECT_LE(inter.duration(), sync.duration() + 1e-12) << "seed " << seed;
    EXPECT_NEAR(sync.duration(), synchronizedDuration(m, p, o), 1e-12) << "seed " << seed;
    expectLimitsAtEveryMillisecond(sync, vs, as, "synchronized seed " + std::to_string(seed));
    expectLimitsAtEveryMillisecond(inter, vs, as, "interleaved seed " + std::to_string(seed));
  }
}

TEST(TimeParameterization, BadInput) {
  ArmScene scene(true);
  Trajectory t;
  t.points.resize(3);
  EXPECT_EQ(timeSynchronized(lwr4(), Path{}, {}, t), Status::kInvalidInput);
  EXPECT_EQ(t.points.size(), 3u);  // unchanged
  EXPECT_EQ(timeInterleaved(*scene.context, Path{{armAt(0, 0)}}, {}, t), Status::kInvalidInput);
  TimeParameterizationOptions o;
  o.velocity_scale = 0.0;
  EXPECT_EQ(timeSynchronized(lwr4(), Path{{armAt(0, 0), armAt(1, 0)}}, o, t),
            Status::kInvalidInput);
  EXPECT_TRUE(std::isnan(synchronizedDuration(lwr4(), Path{{armAt(0, 0)}})));
  const Path colliding{{armAt(-1.0, M_PI / 2), armAt(1.0, M_PI / 2)}};
  TimeParameterizationReport r;
  EXPECT_EQ(timeInterleaved(*scene.context, colliding, {}, t, &r), Status::kInvalidInput);
  EXPECT_EQ(r.status, Status::kInvalidInput);
  EXPECT_EQ(timeInterleaved(*scene.context, Path{{armAt(0.0, M_PI / 2), armAt(0.0, 0.0)}}, {}, t),
            Status::kInvalidStart);
}

}  // namespace
}  // namespace safemanip

namespace safemanip {
namespace {

TEST(TimeParameterization, RepeatedWaypointsTakeNoTime) {
  const VectorXd q = test::armAt(0.2, 0.1);
  Trajectory t;
  ASSERT_EQ(timeSynchronized(test::lwr4(), Path{{q, q, q}}, {}, t), Status::kSuccess);
  EXPECT_EQ(t.duration(), 0.0);
  ASSERT_EQ(t.points.size(), 1u);
  EXPECT_EQ(t.points[0].position, q);
}

TEST(TimeParameterization, ContinuousBaseYawTakesTheShortWayUnwrapped) {
  UrdfOptions options;
  options.planar_base = true;
  const auto model = UrdfRobotModel::fromFile(resourcePath("robots/omnirob_lwr4.urdf"), options);
  const CollisionWorld world;
  MotionValidator validator(*model, world, AllowedCollisionMatrix(*model));
  const SmoothingContext context{*model, validator, nullptr};
  VectorXd a = model->neutralConfiguration(), b = a;
  a[2] = 3.0;
  b[2] = -3.0;  // 2 pi - 6 = 0.283 rad the short way, across +pi
  const double d = 2.0 * M_PI - 6.0;
  const double v = model->velocityLimits()[2], acc = model->accelerationLimits()[2];
  Trajectory t;
  ASSERT_EQ(timeInterleaved(context, Path{{a, b}}, {}, t), Status::kSuccess);
  EXPECT_NEAR(t.duration(), restToRest(d, v, acc), 1e-12);
  EXPECT_NEAR(t.points.back().position[2], 3.0 + d, 1e-12);  // unwrapped, not -3.0
  for (const TrajectoryPoint& p : t.points) EXPECT_GE(p.position[2], 3.0 - 1e-12);
}

}  // namespace
}  // namespace safemanip

#include "common/dense_check.hpp"

namespace safemanip {
namespace {

using Eigen::VectorXd;
using test::ArmScene;
using test::armAt;
using test::lwr4;

// Dense re-check of a trajectory: its 1 kHz samples as a path, every 0.001 rad between them.
test::DenseCheck denseCheckTrajectory(const ArmScene& scene, const Trajectory& t) {
  const RobotModel& m = lwr4();
  Path p;
  VectorXd q(m.numJoints()), qd(m.numJoints());
  const int steps = static_cast<int>(std::ceil(t.duration() / 1e-3));
  for (int k = 0; k <= steps; ++k) {
    EXPECT_EQ(t.sample(std::min(k * 1e-3, t.duration()), q, qd), Status::kSuccess);
    p.waypoints.push_back(q);
  }
  return test::denseCheck(m, scene.world, AllowedCollisionMatrix(m), p);
}

TEST(TimeParameterization, BlendedRightAngleCornerSavesByHand) {
  // Joint 1 (yaw) 0 -> 1, then joint 2 (tilt) 0 -> 1; both with v = 1.92 rad/s, a = 4.7 rad/s^2.
  // Without obstacles the blend is as large as passing the corner at v needs: the joints'
  // accelerations v^2 |du_j| / (2 beta) <= a with |du_j| = 1 give beta = v^2 / (2a) = 0.39
  // (below half a segment). Time: two straight parts v / a + (1 - 2 beta) / v (accelerating over
  // beta, cruising), the blend 2 beta / v: in all v / a + 2 / v; synchronized 2 (1 / v + v / a):
  // the saving is exactly v / a.
  ArmScene scene(false);
  const RobotModel& m = lwr4();
  const double v = m.velocityLimits()[0], a = m.accelerationLimits()[0];
  ASSERT_DOUBLE_EQ(v, m.velocityLimits()[1]);
  ASSERT_DOUBLE_EQ(a, m.accelerationLimits()[1]);
  const double beta = v * v / (2.0 * a);
  ASSERT_LT(beta, 0.5);
  VectorXd q1 = armAt(1.0, 0.0), q2 = armAt(1.0, 1.0);
  const Path p{{armAt(0.0, 0.0), q1, q2}};
  Trajectory t;
  TimeParameterizationReport r;
  ASSERT_EQ(timeBlended(*scene.context, p, {}, t, &r), Status::kSuccess);
  EXPECT_NEAR(t.duration(), v / a + 2.0 / v, 1e-9);
  EXPECT_NEAR(synchronizedDuration(m, p) - t.duration(), v / a, 1e-9);
  EXPECT_EQ(r.blended_vertices, 1);
  EXPECT_TRUE(r.blended);
  // Mid-blend the arm passes the Bezier midpoint (1 - beta / 4, beta / 4), beta |du| / 4 from
  // the vertex, with velocity v (u_1 + u_2) / 2.
  const double t_mid = v / a + (1.0 - 2.0 * beta) / v + beta / v;
  VectorXd q(7), qd(7);
  ASSERT_EQ(t.sample(t_mid, q, qd), Status::kSuccess);
  EXPECT_NEAR(q[0], 1.0 - beta / 4.0, 1e-9);
  EXPECT_NEAR(q[1], beta / 4.0, 1e-9);
  EXPECT_NEAR(qd[0], 0.5 * v, 1e-9);
  EXPECT_NEAR(qd[1], 0.5 * v, 1e-9);
  EXPECT_NEAR((q - q1).norm(), beta * std::sqrt(2.0) / 4.0, 1e-9);
  // Straight parts on the segments: a quarter of the way along, only joint 1 has moved.
  ASSERT_EQ(t.sample(0.2, q, qd), Status::kSuccess);
  EXPECT_NEAR(q[0], 0.5 * a * 0.2 * 0.2, 1e-9);
  EXPECT_NEAR(q[1], 0.0, 1e-12);
  ASSERT_EQ(t.sample(t.duration(), q, qd), Status::kSuccess);
  EXPECT_NEAR((q - q2).norm(), 0.0, 1e-12);
  EXPECT_NEAR(qd.norm(), 0.0, 1e-12);
  expectLimitsAtEveryMillisecond(t, 1.0, 1.0, "right-angle blend");
  // A collinear vertex (joint 1 on 0 -> 0.5 -> 1.5): no deviation, the blend keeps the speed.
  Trajectory c;
  ASSERT_EQ(timeBlended(*scene.context, Path{{armAt(0.0, 0.0), armAt(0.5, 0.0), armAt(1.5, 0.0)}},
                        {}, c, &r),
            Status::kSuccess);
  // Hand computation: beta 0.25; corner speed sqrt(2 a 0.25) (reached by accelerating over the
  // first 0.25), kept for the blend's 0.5, then a trapezoid from it to rest over 0.75.
  const double s = std::sqrt(2.0 * a * 0.25);
  const double vp = std::min(v, std::sqrt((2.0 * a * 0.75 + s * s) / 2.0));
  const double last = (vp - s) / a + vp / a +
                      (0.75 - (vp * vp - s * s) / (2.0 * a) - vp * vp / (2.0 * a)) / vp;
  EXPECT_NEAR(c.duration(), s / a + 0.5 / s + last, 1e-9);
}

TEST(TimeParameterization, BisectedBlendsAroundTheBoxKeepEveryLimitAndAreSafe) {
  // Over the box: the largest blends cut the corners into the box, so they are bisected per
  // vertex. Faster than synchronized, every limit at every 1 kHz sample, and the dense re-check
  // (0.001 rad) finds no collision; without the box the blends are the largest and faster.
  ArmScene scene(true), free_scene(false);
  // The path goes down beside the box at yaw -y, over it at tilt t and down beside it at +y,
  // with y the smallest yaw (to 0.02 rad) at which the stretched arm still passes beside the box
  // and t the lowest tilt (most stretched arm, to 0.01 rad) at which the sweep over it is
  // certified: both corners then lie at the box's edge, and every corner cut dips towards it.
  double y = 0.6;
  while (y > 0.1 && scene.valid(armAt(-(y - 0.02), M_PI / 2), armAt(-(y - 0.02), 0.7)) &&
         scene.valid(armAt(y - 0.02, M_PI / 2), armAt(y - 0.02, 0.7))) {
    y -= 0.02;
  }
  double tilt = 0.7;
  while (tilt + 0.01 < M_PI / 2 && scene.valid(armAt(-y, tilt + 0.01), armAt(y, tilt + 0.01))) {
    tilt += 0.01;
  }
  ASSERT_GT(tilt, 0.75);
  ASSERT_LT(y, 0.55);
  const Path p{{armAt(-y, M_PI / 2), armAt(-y, tilt), armAt(y, tilt), armAt(y, M_PI / 2)}};
  Trajectory blended, free_blended, sync, inter;
  TimeParameterizationReport r, rf, ri;
  ASSERT_EQ(timeBlended(*scene.context, p, {}, blended, &r), Status::kSuccess);
  ASSERT_EQ(timeBlended(*free_scene.context, p, {}, free_blended, &rf), Status::kSuccess);
  ASSERT_EQ(timeSynchronized(lwr4(), p, {}, sync), Status::kSuccess);
  EXPECT_GT(r.failed_chords, 0);
  EXPECT_EQ(rf.failed_chords, 0);
  EXPECT_EQ(r.blended_vertices, 2);
  EXPECT_LT(blended.duration(), sync.duration());
  EXPECT_LT(free_blended.duration(), blended.duration());
  std::printf("box: synchronized %.4f s, bisected blends %.4f s, largest blends %.4f s, %d checks\n",
              sync.duration(), blended.duration(), free_blended.duration(), r.motion_checks);
  expectLimitsAtEveryMillisecond(blended, 1.0, 1.0, "bisected blends");
  const test::DenseCheck dense = denseCheckTrajectory(scene, blended);
  EXPECT_FALSE(dense.collides()) << dense.colliding_configurations << " colliding of "
                                 << dense.configurations;
  // The largest blends do cut into the box (what the bisection avoided).
  EXPECT_TRUE(denseCheckTrajectory(scene, free_blended).collides());
  // timeInterleaved keeps the fastest of the per-joint interleaving and the blends (of this
  // path or of the joint-shifted one).
  ASSERT_EQ(timeInterleaved(*scene.context, p, {}, inter, &ri), Status::kSuccess);
  EXPECT_LE(inter.duration(), std::min(ri.per_joint_duration, blended.duration()) + 1e-12);
  EXPECT_NEAR(inter.duration(), ri.blended ? ri.blended_duration : ri.per_joint_duration, 1e-12);
  expectLimitsAtEveryMillisecond(inter, 1.0, 1.0, "interleaved");
  EXPECT_FALSE(denseCheckTrajectory(scene, inter).collides());
}

TEST(TimeParameterization, BlendedIsNeverSlowerThanSynchronizedOnRandomPaths) {
  ArmScene scene(false);
  const RobotModel& m = lwr4();
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    Rng rng(seed);
    Path p;
    VectorXd q(7);
    for (int k = 0; k < 5; ++k) {
      m.sampleUniform(rng, q);
      p.waypoints.push_back(0.4 * q);  // near the upright pose: free of self-collision
    }
    TimeParameterizationOptions o;
    o.velocity_scale = seed == 2 ? 0.5 : 1.0;
    o.acceleration_scale = seed == 3 ? 0.25 : 1.0;
    Trajectory t;
    TimeParameterizationReport r;
    const Status st = timeBlended(*scene.context, p, o, t, &r);
    if (st == Status::kInvalidInput) continue;  // a random segment self-collides
    ASSERT_EQ(st, Status::kSuccess) << "seed " << seed;
    EXPECT_LT(t.duration(), synchronizedDuration(m, p, o)) << "seed " << seed;
    EXPECT_GE(r.blended_vertices, 1) << "seed " << seed;
    expectLimitsAtEveryMillisecond(t, o.velocity_scale, o.acceleration_scale,
                                   "blended seed " + std::to_string(seed));
  }
}

TEST(TimeParameterization, BlendedBadInput) {
  ArmScene scene(true);
  Trajectory t;
  t.points.resize(2);
  EXPECT_EQ(timeBlended(*scene.context, Path{{armAt(0, 0)}}, {}, t), Status::kInvalidInput);
  EXPECT_EQ(t.points.size(), 2u);
  TimeParameterizationOptions o;
  o.blend_bisection_steps = -1;
  EXPECT_EQ(timeBlended(*scene.context, Path{{armAt(0, 0), armAt(0.1, 0)}}, o, t),
            Status::kInvalidInput);
  const Path colliding{{armAt(-1.0, M_PI / 2), armAt(1.0, M_PI / 2)}};
  EXPECT_EQ(timeBlended(*scene.context, colliding, {}, t), Status::kInvalidInput);
  VectorXd nan_q = armAt(0, 0);
  nan_q[3] = std::nan("");
  EXPECT_EQ(timeBlended(*scene.context, Path{{armAt(0, 0), nan_q}}, {}, t), Status::kInvalidInput);
}

}  // namespace
}  // namespace safemanip
