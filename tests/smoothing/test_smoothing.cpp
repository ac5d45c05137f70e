// Tests of the path smoothing steps on hand-made paths with known results, the triangle
// inequality on random paths, determinism and bad input.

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

VectorXd lerp(const VectorXd& a, const VectorXd& b, double t) { return a + t * (b - a); }

// The detour of the box scene: A and B with the arm low on either side of the box, C raised
// above it; A -> B sweeps through the box.
struct Detour {
  VectorXd A = armAt(-1.0, M_PI / 2), C = armAt(0.0, 0.3), B = armAt(1.0, M_PI / 2);
  Path path() const {
    // Extra vertices on both legs and a loop off the first leg (joint 3 raised and lowered).
    VectorXd loop = lerp(A, C, 0.5);
    loop[2] += 0.4;
    return Path{{A, lerp(A, C, 0.3), loop, lerp(A, C, 0.7), C, lerp(C, B, 0.4), lerp(C, B, 0.8), B}};
  }
  double optimal(const RobotModel& m) const { return m.distance(A, C) + m.distance(C, B); }
};

TEST(Smoothing, DetourPreconditions) {
  ArmScene scene(true);
  const Detour d;
  EXPECT_FALSE(scene.valid(d.A, d.B));
  Path p = d.path();
  EXPECT_EQ(verifyPath(*scene.context, p), Status::kSuccess);
  // No vertex of the second leg can be reached from A directly, nor B from the first leg.
  for (std::size_t k = 5; k < p.size(); ++k) EXPECT_FALSE(scene.valid(d.A, p.waypoints[k])) << k;
  for (std::size_t k = 1; k < 4; ++k) EXPECT_FALSE(scene.valid(p.waypoints[k], d.B)) << k;
}

TEST(Smoothing, VertexRemovalStraightensTheDetourToTheCorner) {
  ArmScene scene(true);
  const Detour d;
  Path p = d.path();
  const double before = pathLength(lwr4(), p);
  const SmoothingReport r = removeVertices(*scene.context, p);
  ASSERT_EQ(r.status, Status::kSuccess);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p.waypoints[1], d.C);
  EXPECT_EQ(r.vertices_removed, 5);
  EXPECT_NEAR(r.length_before, before, 1e-12);
  EXPECT_NEAR(r.length_after, d.optimal(lwr4()), 1e-12);
  EXPECT_GT(r.motion_checks, 7);  // the input's 7 segments plus the tries
}

TEST(Smoothing, IntervalSearchFindsTheCorner) {
  ArmScene scene(true);
  const Detour d;
  Path p = d.path();
  const SmoothingReport r = removeIntervals(*scene.context, p);
  ASSERT_EQ(r.status, Status::kSuccess);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p.waypoints[1], d.C);
  EXPECT_NEAR(r.length_after, d.optimal(lwr4()), 1e-12);
  // From A: tries B (refused), then bisects [1, 7]: 4 = C (ok), 5 (refused): 3 tries; from C:
  // B at once. 7 input checks + 4.
  EXPECT_EQ(r.motion_checks, 11);
}

TEST(Smoothing, RandomVertexShortcutsStraightenAFreePath) {
  // Without obstacles the optimum is the straight segment from start to goal.
  ArmScene scene(false);
  const Detour d;
  Path p = d.path();
  RandomShortcutOptions o;
  o.seed = 7;
  o.max_attempts = 300;
  o.max_consecutive_failures = 300;
  const SmoothingReport r = randomShortcuts(*scene.context, p, o);
  ASSERT_EQ(r.status, Status::kSuccess) << "seed " << o.seed;
  ASSERT_EQ(p.size(), 2u) << "seed " << o.seed;
  EXPECT_EQ(r.vertices_removed, 6);
  EXPECT_NEAR(r.length_after, lwr4().distance(d.A, d.B), 1e-12);
}

TEST(Smoothing, RandomVertexShortcutsKeepTheDetourValid) {
  ArmScene scene(true);
  const Detour d;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    Path p = d.path();
    RandomShortcutOptions o;
    o.seed = seed;
    const SmoothingReport r = randomShortcuts(*scene.context, p, o);
    ASSERT_EQ(r.status, Status::kSuccess) << "seed " << seed;
    EXPECT_GE(p.size(), 3u) << "seed " << seed;  // A -> B is blocked
    EXPECT_LT(r.length_after, r.length_before) << "seed " << seed;
    EXPECT_EQ(verifyPath(*scene.context, p), Status::kSuccess) << "seed " << seed;
  }
}

TEST(Smoothing, ShortcutsInsideSegmentsShortenTheDetourBelowTheVertexOptimum) {
  // Points inside segments can cut the corner at C, which vertex shortcuts cannot.
  ArmScene scene(true);
  const Detour d;
  Path p{{d.A, d.C, d.B}};
  RandomShortcutOptions o;
  o.seed = 3;
  o.inside_segments = true;
  o.max_attempts = 100;
  const SmoothingReport r = randomShortcuts(*scene.context, p, o);
  ASSERT_EQ(r.status, Status::kSuccess);
  EXPECT_LT(r.length_after, d.optimal(lwr4()) - 1e-3) << "seed " << o.seed;
  EXPECT_EQ(verifyPath(*scene.context, p), Status::kSuccess);
  EXPECT_EQ(p.waypoints.front(), d.A);
  EXPECT_EQ(p.waypoints.back(), d.B);
}

// Joint 3 (index 2) zig-zags while joint 1 moves steadily.
Path zigZag() {
  Path p;
  const double z[] = {0.0, 0.3, -0.1, 0.4, 0.2};
  for (int k = 0; k < 5; ++k) {
    VectorXd q = VectorXd::Zero(lwr4().numJoints());
    q[0] = 0.4 * k;
    q[2] = z[k];
    p.waypoints.push_back(q);
  }
  return p;
}

// Partial shortcuts: on the detour A -> C' -> B, C' = C with the upper arm turned by 0.6 rad
// (joint 3). Joint 2 (shoulder) cannot move straight (through the box), joint 3 can: the one-joint
// shortcut over the whole path holds joint 3 still and gives exactly A -> C -> B (the other
// joints' lengths are equal on both legs, so C keeps its place at fraction 1/2).
TEST(Smoothing, PartialShortcutRemovesOnlyTheRemovableJointDetour) {
  ArmScene scene(true);
  const Detour d;
  const RobotModel& m = lwr4();
  VectorXd c_turned = d.C;
  c_turned[2] = 0.6;
  Path p{{d.A, c_turned, d.B}};
  ASSERT_EQ(verifyPath(*scene.context, p), Status::kSuccess);
  const double total = pathLength(m, p);
  // Joint 2 straight from pi/2 to pi/2 sweeps the low arm through the box: refused, unchanged.
  SmoothingReport r = shortcutJoint(*scene.context, p, 1, 0.0, total);
  EXPECT_EQ(r.status, Status::kSuccess);
  EXPECT_EQ(p.size(), 3u);
  EXPECT_EQ(p.waypoints[1], c_turned);
  // Joint 3 straight (held at 0): exactly A -> C -> B.
  r = shortcutJoint(*scene.context, p, 2, 0.0, total);
  EXPECT_EQ(r.status, Status::kSuccess);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_NEAR((p.waypoints[1] - d.C).norm(), 0.0, 1e-12);
  const double expected = 2.0 * std::sqrt(1.0 + (M_PI / 2 - 0.3) * (M_PI / 2 - 0.3));
  EXPECT_NEAR(r.length_after, expected, 1e-12);
  EXPECT_NEAR(r.length_before, 2.0 * std::sqrt(1.0 + std::pow(M_PI / 2 - 0.3, 2) + 0.36), 1e-12);
  EXPECT_EQ(verifyPath(*scene.context, p), Status::kSuccess);
  // Bad input.
  EXPECT_EQ(shortcutJoint(*scene.context, p, 7, 0.0, 1.0).status, Status::kInvalidInput);
  EXPECT_EQ(shortcutJoint(*scene.context, p, 0, 1.0, 1.0).status, Status::kInvalidInput);
}

// Inside one segment's interval the partial shortcut is a cut between two points: q_a and
// q_b become vertices only where joint 3's detour is cut (hand computation on a free path).
TEST(Smoothing, PartialShortcutBetweenInnerPointsMatchesHandComputation) {
  ArmScene scene(false);
  const RobotModel& m = lwr4();
  VectorXd a = VectorXd::Zero(7), b = VectorXd::Zero(7), c = VectorXd::Zero(7);
  a[0] = 0.0;
  b[0] = 0.4;
  b[3] = 0.3;  // joint 4 out and back: 0 -> 0.3 -> 0
  c[0] = 0.8;
  a[1] = b[1] = c[1] = 0.5;
  Path p{{a, b, c}};
  const double leg = std::sqrt(0.16 + 0.09);  // 0.5
  ASSERT_NEAR(pathLength(m, p), 2.0 * leg, 1e-12);
  // From the middle of leg 1 to the middle of leg 2: q_a = (0.2, .., 0.15), q_b = (0.6, .., 0.15);
  // joint 4 becomes 0.15 throughout, the middle vertex (0.4, .., 0.15).
  const SmoothingReport r = shortcutJoint(*scene.context, p, 3, 0.5 * leg, 1.5 * leg);
  EXPECT_EQ(r.status, Status::kSuccess);
  ASSERT_EQ(p.size(), 5u);
  EXPECT_NEAR(p.waypoints[1][0], 0.2, 1e-12);
  EXPECT_NEAR(p.waypoints[2][3], 0.15, 1e-12);
  EXPECT_NEAR(p.waypoints[2][0], 0.4, 1e-12);
  EXPECT_NEAR(p.waypoints[3][0], 0.6, 1e-12);
  EXPECT_NEAR(r.length_after, 2.0 * 0.5 * leg + 0.4, 1e-12);
}

// Random partial shortcuts never lengthen the detour, keep it certified and are deterministic.
TEST(Smoothing, PartialShortcutsShortenTheDetourDeterministically) {
  ArmScene scene(true);
  const Detour d;
  const RobotModel& m = lwr4();
  Path p1 = d.path(), p2 = d.path();
  PartialShortcutOptions o;
  o.seed = 5;
  const SmoothingReport r1 = partialShortcuts(*scene.context, p1, o);
  const SmoothingReport r2 = partialShortcuts(*scene.context, p2, o);
  EXPECT_EQ(r1.status, Status::kSuccess);
  EXPECT_LT(r1.length_after, r1.length_before - 0.1) << "seed " << o.seed;
  EXPECT_NEAR(r1.length_after, pathLength(m, p1), 1e-12);
  EXPECT_EQ(r1.motion_checks, r2.motion_checks);
  ASSERT_EQ(p1.size(), p2.size());
  for (std::size_t i = 0; i < p1.size(); ++i) EXPECT_EQ(p1.waypoints[i], p2.waypoints[i]);
  EXPECT_EQ(verifyPath(*scene.context, p1), Status::kSuccess);
}

TEST(Smoothing, FlatteningOnePassMatchesHandComputation) {
  ArmScene scene(false);
  Path p = zigZag();
  JointFlatteningOptions o;
  o.max_passes = 1;
  const SmoothingReport r = flattenJointExtrema(*scene.context, p, o);
  ASSERT_EQ(r.status, Status::kSuccess);
  // Equal steps of joint 1, so the fraction is 1/2: vertex 1: 0 + (-0.1 - 0) / 2 = -0.05;
  // vertex 2 (between -0.05 and 0.4): 0.175; vertex 3 (between 0.175 and 0.2): 0.1875.
  EXPECT_NEAR(p.waypoints[1][2], -0.05, 1e-15);
  EXPECT_NEAR(p.waypoints[2][2], 0.175, 1e-15);
  EXPECT_NEAR(p.waypoints[3][2], 0.1875, 1e-15);
  EXPECT_EQ(r.vertices_moved, 3);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(p.waypoints[k][0], 0.4 * k);
  EXPECT_EQ(countDirectionReversals(lwr4(), zigZag()), 3);
  EXPECT_EQ(countDirectionReversals(lwr4(), p), 1);  // down to -0.05, then up
}

TEST(Smoothing, FlatteningMakesTheZigZagMonotone) {
  ArmScene scene(false);
  Path p = zigZag();
  const SmoothingReport r = flattenJointExtrema(*scene.context, p);
  ASSERT_EQ(r.status, Status::kSuccess);
  EXPECT_EQ(countDirectionReversals(lwr4(), p), 0);
  for (int k = 1; k < 5; ++k) EXPECT_GE(p.waypoints[k][2], p.waypoints[k - 1][2]);
  EXPECT_LT(r.length_after, r.length_before);
  EXPECT_EQ(p.waypoints.back()[2], 0.2);
}

TEST(Smoothing, FlatteningHoldsAJointStillWhereTheNeighboursAgree) {
  ArmScene scene(false);
  VectorXd a = VectorXd::Zero(7), b = VectorXd::Zero(7), c = VectorXd::Zero(7);
  b[0] = 0.3;
  c[0] = 1.0;
  b[3] = 0.5;  // joint 4 goes out and back
  Path p{{a, b, c}};
  ASSERT_EQ(flattenJointExtrema(*scene.context, p).status, Status::kSuccess);
  EXPECT_EQ(p.waypoints[1][3], 0.0);
  EXPECT_EQ(p.waypoints[1][0], 0.3);
  EXPECT_NEAR(pathLength(lwr4(), p), 1.0, 1e-15);  // now a straight line in joint 1
}

TEST(Smoothing, FlatteningRefusesAChangeThatCollides) {
  // The detour's corner C is an extremum of joint 2 (tilt 1.57 -> 0.3 -> 1.57); lowering it to
  // the neighbours' value would sweep through the box, so it stays.
  ArmScene scene(true);
  const Detour d;
  Path p{{d.A, d.C, d.B}};
  const SmoothingReport r = flattenJointExtrema(*scene.context, p);
  ASSERT_EQ(r.status, Status::kSuccess);
  EXPECT_EQ(p.waypoints[1], d.C);
  EXPECT_EQ(r.vertices_moved, 0);
  EXPECT_EQ(r.motion_checks, 2 + 1);  // the input, then the first new segment is refused
}

TEST(Smoothing, CentreConnectionCutsTheCornerByTheAnalyticLength) {
  ArmScene scene(false);
  VectorXd a = VectorXd::Zero(7), b = a, c = a;
  b[0] = 1.0;
  c[0] = 1.0;
  c[1] = 1.0;
  Path p{{a, b, c}};
  CentreConnectionOptions o;
  o.min_segment_length = 0.6;  // the new 0.5 long halves are too short to be cut again
  const SmoothingReport r = connectSegmentCentres(*scene.context, p, o);
  ASSERT_EQ(r.status, Status::kSuccess);
  ASSERT_EQ(p.size(), 4u);
  EXPECT_EQ(r.vertices_added, 1);
  EXPECT_NEAR(r.length_after, 1.0 + std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(p.waypoints[1][0], 0.5, 1e-15);
  EXPECT_NEAR(p.waypoints[2][1], 0.5, 1e-15);
}

TEST(Smoothing, CentreConnectionRecursesOnTheNewCorners) {
  ArmScene scene(false);
  VectorXd a = VectorXd::Zero(7), b = a, c = a;
  b[0] = 1.0;
  c[0] = 1.0;
  c[1] = 1.0;
  Path p{{a, b, c}};
  CentreConnectionOptions o;
  o.min_segment_length = 0.3;
  o.max_passes = 2;
  ASSERT_EQ(connectSegmentCentres(*scene.context, p, o).status, Status::kSuccess);
  // Pass 1: corner (1, 0) -> (0.5, 0), (1, 0.5). Pass 2: corner (0.5, 0) between segments of
  // 0.5 and 0.707 -> (0.25, 0), (0.75, 0.25); the next corner (1, 0.5) between 0.354 and 0.5
  // -> (0.875, 0.375), (1, 0.75).
  const double expected[][2] = {{0, 0}, {0.25, 0}, {0.75, 0.25}, {0.875, 0.375}, {1, 0.75}, {1, 1}};
  ASSERT_EQ(p.size(), 6u);
  double length = 0.0;
  for (int k = 0; k < 6; ++k) {
    EXPECT_NEAR(p.waypoints[k][0], expected[k][0], 1e-15) << k;
    EXPECT_NEAR(p.waypoints[k][1], expected[k][1], 1e-15) << k;
    if (k > 0) {
      length += std::hypot(expected[k][0] - expected[k - 1][0], expected[k][1] - expected[k - 1][1]);
    }
  }
  EXPECT_NEAR(pathLength(lwr4(), p), length, 1e-14);
}

// A random valid path: a walk of small random steps from a valid start, each step certified.
Path randomValidPath(ArmScene& scene, Rng& rng, int vertices) {
  const RobotModel& m = lwr4();
  Path p;
  VectorXd q = armAt(-1.0, M_PI / 2);
  p.waypoints.push_back(q);
  VectorXd next(m.numJoints());
  while (static_cast<int>(p.size()) < vertices) {
    for (int j = 0; j < m.numJoints(); ++j) next[j] = q[j] + rng.uniform(-0.4, 0.4);
    m.clamp(next);
    if (!scene.valid(q, next)) continue;
    q = next;
    p.waypoints.push_back(q);
  }
  return p;
}

TEST(Smoothing, NoStepMakesARandomPathLonger) {
  ArmScene scene(true);
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    Rng rng(seed);
    const Path raw = randomValidPath(scene, rng, 8);
    for (int step = 0; step < 8; ++step) {
      Path p = raw;
      SmoothingReport r;
      switch (step) {
        case 6: r = smoothPath(*scene.context, p, SmoothingPipelineOptions::fast()); break;
        case 7: r = smoothPath(*scene.context, p, SmoothingPipelineOptions::thorough()); break;
        case 0: r = removeVertices(*scene.context, p); break;
        case 1: r = removeIntervals(*scene.context, p); break;
        case 2: {
          RandomShortcutOptions o;
          o.seed = seed;
          o.inside_segments = true;
          r = randomShortcuts(*scene.context, p, o);
          break;
        }
        case 3: r = flattenJointExtrema(*scene.context, p); break;
        case 4: r = connectSegmentCentres(*scene.context, p); break;
        default: r = smoothPath(*scene.context, p); break;
      }
      ASSERT_EQ(r.status, Status::kSuccess) << "seed " << seed << " step " << step;
      EXPECT_LE(r.length_after, r.length_before + 1e-12) << "seed " << seed << " step " << step;
      EXPECT_NEAR(r.length_after, pathLength(lwr4(), p), 1e-12);
      EXPECT_NEAR(r.length_before, pathLength(lwr4(), raw), 1e-12);
      EXPECT_EQ(p.waypoints.front(), raw.waypoints.front());
      EXPECT_EQ(p.waypoints.back(), raw.waypoints.back());
      EXPECT_EQ(verifyPath(*scene.context, p), Status::kSuccess) << "seed " << seed;
    }
  }
}

TEST(Smoothing, PipelineIsDeterministicWithASeed) {
  ArmScene scene(true);
  Rng rng(11);
  const Path raw = randomValidPath(scene, rng, 10);
  SmoothingPipelineOptions o;
  o.seed = 5;
  o.time_budget = 1e6;
  Path p1 = raw, p2 = raw;
  const SmoothingReport r1 = smoothPath(*scene.context, p1, o);
  const SmoothingReport r2 = smoothPath(*scene.context, p2, o);
  ASSERT_EQ(r1.status, Status::kSuccess);
  ASSERT_EQ(p1.size(), p2.size());
  for (std::size_t k = 0; k < p1.size(); ++k) EXPECT_EQ(p1.waypoints[k], p2.waypoints[k]);
  EXPECT_EQ(r1.motion_checks, r2.motion_checks);
  EXPECT_LT(r1.length_after, r1.length_before);
}

TEST(Smoothing, PresetsAndTheRoundGainBoundTheChecks) {
  // fast: one round, no partial shortcuts; thorough: 30 / 10 partial shortcuts. On the same
  // path the fast preset needs no more checks than the default, the default none more than
  // thorough (the same steps with fewer attempts, the same seeds). A round gain of 100 % ends
  // the rounds after the first, as rounds = 1 does.
  const SmoothingPipelineOptions fast = SmoothingPipelineOptions::fast();
  const SmoothingPipelineOptions thorough = SmoothingPipelineOptions::thorough();
  EXPECT_EQ(fast.rounds, 1);
  EXPECT_EQ(fast.partial.max_attempts, 0);
  EXPECT_EQ(thorough.partial.max_attempts, 30);
  EXPECT_EQ(thorough.partial.max_consecutive_failures, 10);
  EXPECT_TRUE(thorough.centre_connections);
  EXPECT_EQ(SmoothingPipelineOptions{}.partial.max_attempts, 10);
  EXPECT_FALSE(SmoothingPipelineOptions{}.centre_connections);
  ArmScene scene(true);
  Rng rng(11);
  const Path raw = randomValidPath(scene, rng, 10);
  Path pf = raw, pd = raw, pt = raw;
  const SmoothingReport rf = smoothPath(*scene.context, pf, fast);
  const SmoothingReport rd = smoothPath(*scene.context, pd);
  const SmoothingReport rt = smoothPath(*scene.context, pt, thorough);
  ASSERT_EQ(rf.status, Status::kSuccess);
  ASSERT_EQ(rd.status, Status::kSuccess);
  ASSERT_EQ(rt.status, Status::kSuccess);
  EXPECT_LE(rf.motion_checks, rd.motion_checks);
  EXPECT_LE(rd.motion_checks, rt.motion_checks);
  SmoothingPipelineOptions one_round = fast, gain_bound = fast;
  one_round.rounds = 1;
  gain_bound.rounds = 5;
  gain_bound.min_round_gain = 1.0;
  Path p1 = raw, p2 = raw;
  const SmoothingReport r1 = smoothPath(*scene.context, p1, one_round);
  const SmoothingReport r2 = smoothPath(*scene.context, p2, gain_bound);
  EXPECT_EQ(r1.motion_checks, r2.motion_checks);
  ASSERT_EQ(p1.size(), p2.size());
  for (std::size_t k = 0; k < p1.size(); ++k) EXPECT_EQ(p1.waypoints[k], p2.waypoints[k]);
}

TEST(Smoothing, ASharedCacheAnswersRepeatedChecks) {
  // The same step twice with one cache: the second run asks only what the first asked (its
  // input is the first one's output: every segment was certified, every remaining vertex's
  // removal refused in the first run's last pass), so it checks nothing, and the results equal
  // those of a run without the cache.
  ArmScene scene(true);
  Rng rng(11);
  const Path raw = randomValidPath(scene, rng, 10);
  SegmentCheckCache cache;
  const SmoothingContext cached{scene.context->model, scene.context->validator, nullptr, &cache};
  Path a = raw, b = raw;
  const SmoothingReport first = removeVertices(cached, a);
  const SmoothingReport plain = removeVertices(*scene.context, b);
  ASSERT_EQ(first.status, Status::kSuccess);
  EXPECT_EQ(first.motion_checks, plain.motion_checks);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_EQ(a.waypoints[k], b.waypoints[k]);
  EXPECT_GT(first.motion_checks, 0);
  const int hits_before = cache.hits;
  Path again = a;
  const SmoothingReport second = removeVertices(cached, again);
  EXPECT_EQ(second.motion_checks, 0);
  EXPECT_GT(cache.hits, hits_before);
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_EQ(again.waypoints[k], a.waypoints[k]);
}

TEST(Smoothing, PipelineStopsAtTheStopFlag) {
  ArmScene scene(true);
  const Detour d;
  Path p = d.path();
  const Path raw = p;
  std::atomic<bool> stop{true};
  const SmoothingReport r = smoothPath(*scene.context, p, {}, TerminationCondition(&stop));
  EXPECT_EQ(r.status, Status::kStopped);
  EXPECT_EQ(p.size(), raw.size());  // stopped before the first step
  EXPECT_EQ(verifyPath(*scene.context, p), Status::kSuccess);
}

TEST(Smoothing, BadInputGetsAClearStatusAndIsLeftUnchanged) {
  ArmScene scene(true);
  const Detour d;
  Path empty;
  EXPECT_EQ(removeVertices(*scene.context, empty).status, Status::kInvalidInput);
  EXPECT_EQ(smoothPath(*scene.context, empty).status, Status::kInvalidInput);
  Path one{{d.A}};
  EXPECT_EQ(removeIntervals(*scene.context, one).status, Status::kInvalidInput);
  EXPECT_EQ(smoothPath(*scene.context, one).status, Status::kInvalidInput);
  Path wrong{{d.A, VectorXd::Zero(3)}};
  EXPECT_EQ(flattenJointExtrema(*scene.context, wrong).status, Status::kInvalidInput);
  VectorXd nan = d.C;
  nan[4] = std::numeric_limits<double>::quiet_NaN();
  Path with_nan{{d.A, nan, d.B}};
  EXPECT_EQ(connectSegmentCentres(*scene.context, with_nan).status, Status::kInvalidInput);
  // A segment through the box.
  Path colliding{{d.A, d.C, d.B, d.A}};
  Path copy = colliding;
  SmoothingReport r = smoothPath(*scene.context, copy);
  EXPECT_EQ(r.status, Status::kInvalidInput);
  EXPECT_EQ(r.first_invalid_segment, 2);
  EXPECT_EQ(copy.size(), colliding.size());
  r = removeVertices(*scene.context, copy);
  EXPECT_EQ(r.status, Status::kInvalidInput);
  EXPECT_EQ(r.first_invalid_segment, 2);
  // Start and goal inside the box (arm stretched through it).
  const VectorXd inside = armAt(0.0, M_PI / 2);
  Path bad_start{{inside, d.C}};
  EXPECT_EQ(randomShortcuts(*scene.context, bad_start).status, Status::kInvalidStart);
  Path bad_goal{{d.C, inside}};
  EXPECT_EQ(smoothPath(*scene.context, bad_goal).status, Status::kInvalidGoal);
  EXPECT_EQ(bad_goal.waypoints[1], inside);
}

TEST(Smoothing, MetricsOfAStraightJointMotion) {
  ArmScene scene(false);
  // Joint 1 turns the stretched-out arm by 1 rad: the tip moves on a circle of its horizontal
  // radius.
  const VectorXd a = armAt(0.0, M_PI / 2), b = armAt(1.0, M_PI / 2);
  KinematicsData kin = lwr4().makeData();
  ASSERT_EQ(lwr4().forwardKinematics(a, kin), Status::kSuccess);
  const Eigen::Vector3d tip = kin.world_T_link[static_cast<std::size_t>(lwr4().tipLink())].translation();
  const double radius = std::hypot(tip.x(), tip.y());
  PathMetricsOptions o;
  o.step = 0.001;
  const PathMetrics m = computePathMetrics(*scene.context, Path{{a, b}}, o);
  ASSERT_EQ(m.status, Status::kSuccess);
  EXPECT_NEAR(m.configuration_length, 1.0, 1e-15);
  // Chord polygon of 1000 pieces: 2000 r sin(1 / 2000), within 1e-7 of the arc r.
  EXPECT_NEAR(m.end_effector_length, 2000.0 * radius * std::sin(0.0005), 1e-9);
  EXPECT_EQ(m.direction_reversals, 0);
  EXPECT_GT(m.min_clearance, 0.0);
  TimeParameterizationOptions t;
  EXPECT_NEAR(m.synchronized_time, synchronizedDuration(lwr4(), Path{{a, b}}, t), 1e-15);
}

}  // namespace
}  // namespace safemanip
