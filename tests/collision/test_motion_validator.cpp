// Tests of the certified motion validator: every segment it reports valid is collision-free at
// thousands of intermediate configurations; segments through obstacles are refuted; nearly
// touching motions are still certified; margins, attached objects, limits and errors.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

#include "collision/collision_test_util.hpp"
#include "common/test_helpers.hpp"
#include "safemanip/collision.hpp"  // the umbrella header (it must compile on its own)
#include "safemanip/core/error.hpp"
#include "safemanip/core/kinematic_tree.hpp"
#include "safemanip/core/random.hpp"
#include "safemanip/core/resources.hpp"
#include "safemanip/core/urdf_model.hpp"

namespace safemanip {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;
using Eigen::VectorXd;

Isometry3d at(const Vector3d& t) {
  Isometry3d p = Isometry3d::Identity();
  p.translation() = t;
  return p;
}

// Dense reference: configurations at t = k / n along the segment, checked for environment and
// self-collision (the world's collision queries, themselves tested against FCL).
struct DenseChecker {
  const RobotModel& model;
  const CollisionWorld& world;
  AllowedCollisionMatrix acm;
  KinematicsData data;
  CollisionData scratch;
  CollisionResult result;
  RobotDistanceResult distance;
  VectorXd q;

  DenseChecker(const RobotModel& m, const CollisionWorld& w)
      : model(m), world(w), acm(m), data(m.makeData()), scratch(w.makeData(m)),
        q(m.numJoints()) {}

  bool collides(const VectorXd& c, const AttachedObjects* att = nullptr) {
    EXPECT_EQ(model.forwardKinematics(c, data), Status::kSuccess);
    CollisionRequest first;
    first.stop_at_first = true;
    EXPECT_EQ(world.checkCollision(model, data, att, first, result, scratch), Status::kSuccess);
    if (result.collision) return true;
    EXPECT_EQ(world.checkSelfCollision(model, data, att, acm, first, result, scratch), Status::kSuccess);
    return result.collision;
  }
  // Smallest padded environment clearance at the samples, or -1 if a sample collides.
  double minClearance(const VectorXd& q0, const VectorXd& q1, int n, double t_end = 1.0,
                      const AttachedObjects* att = nullptr) {
    double best = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= n; ++k) {
      model.interpolate(q0, q1, t_end * k / n, q);
      if (collides(q, att)) return -1.0;
      EXPECT_EQ(world.computeDistance(model, data, att, {}, distance, scratch), Status::kSuccess);
      best = std::min(best, distance.minimum.distance);
    }
    return best;
  }
};

struct ValidatorFixture : ::testing::Test {
  KinematicTreeModel model{test::mobileArm()};
  CollisionWorld world;
};

TEST_F(ValidatorFixture, ValidSegmentsAreCollisionFreeAtThousandsOfIntermediateConfigurations) {
  const std::uint64_t seed = 99;
  SCOPED_TRACE("seed " + std::to_string(seed));
  Rng rng(seed);
  // Clutter inside the arm's reach: boxes, a sphere and a cylinder (GJK path).
  for (int i = 0; i < 40; ++i) {
    const Vector3d c(rng.uniform(-0.6, 1.0), rng.uniform(-0.9, 0.9), rng.uniform(0.3, 1.1));
    if (std::abs(c.x()) < 0.45 && std::abs(c.y()) < 0.35) continue;  // keep the column free
    world.addObject("box" + std::to_string(i),
                    Shape::box(rng.uniform(0.04, 0.12), rng.uniform(0.04, 0.12), rng.uniform(0.04, 0.12)), at(c));
  }
  world.addObject("ball", Shape::sphere(0.06), at({0.5, 0.4, 0.9}));
  world.addObject("post", Shape::cylinder(0.04, 0.6), at({0.7, -0.5, 0.3}));
  MotionValidator validator(model, world, AllowedCollisionMatrix(model));
  DenseChecker dense(model, world);
  const VectorXd lo = (VectorXd(6) << -0.2, -0.2, -0.5, -3.0, -1.5, -2.0).finished();
  const VectorXd hi = (VectorXd(6) << 0.2, 0.2, 0.5, 3.0, 1.0, 2.0).finished();
  auto sample = [&](VectorXd& q) {
    for (int j = 0; j < 6; ++j) q[j] = rng.uniform(lo[j], hi[j]);
  };
  int valid = 0, refuted = 0, close_valid = 0, approximate = 0;
  VectorXd q0(6), q1(6), dir(6);
  for (int trial = 0; trial < 500; ++trial) {
    do {
      sample(q0);
    } while (dense.collides(q0));
    for (int j = 0; j < 6; ++j) dir[j] = rng.normal();
    q1 = q0 + rng.uniform(0.2, 2.0) * dir.normalized();
    q1 = q1.cwiseMax(model.lowerLimits().cwiseMax(lo)).cwiseMin(model.upperLimits().cwiseMin(hi));
    if (dense.collides(q1)) continue;
    SCOPED_TRACE("trial " + std::to_string(trial));
    MotionCheckResult r;
    const Status st = validator.checkMotion(q0, q1, nullptr, r);
    ASSERT_TRUE(st == Status::kSuccess || st == Status::kApproximate) << toString(st);
    if (st == Status::kApproximate) {
      ++approximate;
      EXPECT_FALSE(r.valid);
      continue;
    }
    if (r.valid) {
      ++valid;
      const double clearance = dense.minClearance(q0, q1, 3000);
      EXPECT_GT(clearance, 0.0) << "a certified segment collides";
      if (clearance < 0.02) ++close_valid;
    } else {
      ++refuted;
      ASSERT_TRUE(std::isfinite(r.invalid_at));
      // The refuting configuration really is invalid (collision or self-collision).
      model.interpolate(q0, q1, r.invalid_at, dense.q);
      const VectorXd q_bad = dense.q;
      EXPECT_TRUE(dense.collides(q_bad));
      // And the certified prefix is free.
      EXPECT_GT(dense.minClearance(q0, q1, 1000, r.certified_until), 0.0);
    }
  }
  std::printf("valid %d (close %d), refuted %d, approximate %d\n", valid, close_valid, refuted, approximate);
  EXPECT_GE(valid, 100);
  EXPECT_GE(refuted, 30);
  EXPECT_GE(close_valid, 20) << "too few certified segments came close to an obstacle";
  EXPECT_LE(approximate, 3);
}

TEST_F(ValidatorFixture, SegmentThroughAnObstacleIsRefuted) {
  // A low plate (x 1.39 .. 1.41, under the arm's height) across the platform's path; the platform
  // (x -0.3 .. 0.3 about the base) starts before it and ends past it.
  const int plate = world.addObject("plate", Shape::box(0.02, 2.0, 0.2), at({1.4, 0, 0.1}));
  MotionValidator validator(model, world, AllowedCollisionMatrix(model));
  VectorXd q0 = VectorXd::Zero(6), q1 = VectorXd::Zero(6);
  q1[0] = 2.0;
  MotionCheckResult r;
  ASSERT_EQ(validator.checkMotion(q0, q1, nullptr, r), Status::kSuccess);
  EXPECT_FALSE(r.valid);
  ASSERT_TRUE(std::isfinite(r.invalid_at));
  // The refuting fraction lies where the platform overlaps the plate (base x in 1.09 .. 1.71).
  EXPECT_GE(r.invalid_at * 2.0, 1.09 - 1e-9);
  EXPECT_LE(r.invalid_at * 2.0, 1.71 + 1e-9);
  EXPECT_LE(r.certified_until * 2.0, 1.09);
  DenseChecker dense(model, world);
  model.interpolate(q0, q1, r.invalid_at, dense.q);
  const VectorXd q_bad = dense.q;
  EXPECT_TRUE(dense.collides(q_bad));
  EXPECT_GT(dense.minClearance(q0, q1, 2000, r.certified_until), 0.0);
  // Moving the plate out of the way makes the same motion valid.
  world.setPose(plate, at({5.0, 0, 0.1}));
  ASSERT_EQ(validator.checkMotion(q0, q1, nullptr, r), Status::kSuccess);
  EXPECT_TRUE(r.valid);
  EXPECT_EQ(r.certified_until, 1.0);
}

TEST_F(ValidatorFixture, ACollisionNearTheEndIsRefutedAtTheCoarsestLevelThatShowsIt) {
  // The plate of the test above at x = 3.5 on a 4 m drive along a wall 1 cm beside the platform:
  // the platform overlaps the plate for base x in 3.19 .. 3.81, i.e. t in 0.7975 .. 0.9525. Of the
  // midpoints in level order (1/2; 1/4, 3/4; 1/8, 3/8, 5/8, 7/8) only 7/8 lies in there:
  // breadth-first, the check refutes at t = 0.875 after at most the two ends and those seven
  // midpoints (left to right, it would first certify the drive along the wall up to t = 0.7975,
  // in pieces of a few centimetres).
  world.addObject("plate", Shape::box(0.02, 2.0, 0.2), at({3.5, 0, 0.1}));
  world.addObject("wall", Shape::box(5.0, 0.1, 1.5), at({2.0, 0.2 + 0.01 + 0.05, 0.75}));
  MotionValidator validator(model, world, AllowedCollisionMatrix(model));
  VectorXd q0 = VectorXd::Zero(6), q1 = VectorXd::Zero(6);
  q1[0] = 4.0;
  MotionCheckResult r;
  ASSERT_EQ(validator.checkMotion(q0, q1, nullptr, r), Status::kSuccess);
  EXPECT_FALSE(r.valid);
  EXPECT_DOUBLE_EQ(r.invalid_at, 0.875);
  EXPECT_LE(r.evaluations, 9);
  EXPECT_LE(r.certified_until, 3.19 / 4.0);
  DenseChecker dense(model, world);
  EXPECT_GT(dense.minClearance(q0, q1, 2000, r.certified_until), 0.0);
}

TEST_F(ValidatorFixture, NearlyTouchingMotionsAreCertified) {
  // A wall 1 cm beside the platform (half width 0.2 m) along the whole drive.
  world.addObject("wall", Shape::box(4.0, 0.1, 1.5), at({1.0, 0.2 + 0.01 + 0.05, 0.75}));
  MotionValidator validator(model, world, AllowedCollisionMatrix(model));
  VectorXd q0 = VectorXd::Zero(6), q1 = VectorXd::Zero(6);
  q1[0] = 1.0;
  MotionCheckResult r;
  ASSERT_EQ(validator.checkMotion(q0, q1, nullptr, r), Status::kSuccess);
  EXPECT_TRUE(r.valid);
  EXPECT_NEAR(r.min_clearance, 0.01, 1e-9);
  // A pure translation moves every point exactly |dx|: pieces of just under 2 cm certify, so the
  // check needs about 1 / 0.02 pieces, not many more.
  EXPECT_LE(r.evaluations, 2 * 128 + 2);
  EXPECT_GE(r.evaluations, 50);
  // The arm swinging over a box with 1 cm to spare: joint 1 turns link2 and link3 (z 0.55 .. 0.65)
  // above a box whose top is at 0.54.
  CollisionWorld w2;
  w2.addObject("crate", Shape::box(0.3, 0.3, 0.2), at({0.0, 0.75, 0.44}));
  MotionValidator v2(model, w2, AllowedCollisionMatrix(model));
  q0.setZero();
  q1.setZero();
  q0[3] = -0.2;
  q1[3] = 2.5;
  ASSERT_EQ(v2.checkMotion(q0, q1, nullptr, r), Status::kSuccess);
  EXPECT_TRUE(r.valid);
  EXPECT_LT(r.min_clearance, 0.011);
  DenseChecker dense(model, w2);
  EXPECT_NEAR(dense.minClearance(q0, q1, 4000), 0.01, 2e-4);
  // Raising the crate by 2 cm makes the swing collide.
  CollisionWorld w3;
  w3.addObject("crate", Shape::box(0.3, 0.3, 0.2), at({0.0, 0.75, 0.46}));
  MotionValidator v3(model, w3, AllowedCollisionMatrix(model));
  ASSERT_EQ(v3.checkMotion(q0, q1, nullptr, r), Status::kSuccess);
  EXPECT_FALSE(r.valid);
}

TEST_F(ValidatorFixture, RequiredClearanceAndStateChecks) {
  world.addObject("wall", Shape::box(4.0, 0.1, 1.5), at({1.0, 0.2 + 0.01 + 0.05, 0.75}));
  MotionValidatorOptions options;
  options.clearance = 0.02;
  MotionValidator strict(model, world, AllowedCollisionMatrix(model), options);
  VectorXd q0 = VectorXd::Zero(6), q1 = VectorXd::Zero(6);
  q1[0] = 1.0;
  MotionCheckResult r;
  ASSERT_EQ(strict.checkMotion(q0, q1, nullptr, r), Status::kSuccess);
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(r.invalid_at, 0.0);
  StateCheckResult s;
  ASSERT_EQ(strict.checkState(q0, nullptr, s), Status::kSuccess);
  EXPECT_FALSE(s.valid);
  EXPECT_TRUE(s.within_limits);
  EXPECT_NEAR(s.environment_clearance, 0.01, 1e-12);
  EXPECT_GT(s.self_clearance, 0.0);
  // Out of the joint limits.
  VectorXd q_out = q0;
  q_out[4] = 3.0;
  ASSERT_EQ(strict.checkMotion(q_out, q1, nullptr, r), Status::kSuccess);
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(r.invalid_at, 0.0);
}

TEST_F(ValidatorFixture, AttachedObjectsCountAsRobot) {
  // A shelf above the arm's swing that only a carried tall box reaches.
  world.addObject("shelf", Shape::box(2.0, 2.0, 0.05), at({0.0, 0.0, 0.9}));
  // A parcel in front of the tool (x 0.96 .. 1.06, 1 cm beyond link3's end), z 0.45 .. 0.75.
  const int box = world.addObject("parcel", Shape::box(0.1, 0.1, 0.3), at({1.01, 0.0, 0.6}),
                                  ObjectRole::kGraspTarget);
  MotionValidator validator(model, world, AllowedCollisionMatrix(model));
  VectorXd q0 = VectorXd::Zero(6), q1 = VectorXd::Zero(6);
  q1[3] = 1.5;
  MotionCheckResult r;
  ASSERT_EQ(validator.checkMotion(q0, q1, nullptr, r), Status::kSuccess);
  EXPECT_TRUE(r.valid);
  KinematicsData data = model.makeData();
  ASSERT_EQ(model.forwardKinematics(q0, data), Status::kSuccess);
  world.attachAtCurrentPose(box, model, data, "tool");  // carried, its top (0.75) below the shelf (0.875)
  EXPECT_EQ(world.role(box), ObjectRole::kAttached);
  ASSERT_EQ(validator.checkMotion(q0, q1, nullptr, r), Status::kSuccess);
  EXPECT_TRUE(r.valid);
  world.detachAtCurrentPose(box, data, ObjectRole::kGraspTarget);
  world.setPose(box, at({1.01, 0.0, 0.7}));                  // top at 0.85
  world.attachAtCurrentPose(box, model, data, "tool", 0.05);  // padded top at 0.9: in the shelf
  ASSERT_EQ(validator.checkMotion(q0, q1, nullptr, r), Status::kSuccess);
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(r.invalid_at, 0.0);
  // An explicitly empty attached set ignores it.
  const AttachedObjects none;
  ASSERT_EQ(validator.checkMotion(q0, q1, &none, r), Status::kSuccess);
  EXPECT_TRUE(r.valid);
}

TEST_F(ValidatorFixture, ErrorsAndAllocationFreeChecks) {
  world.addObject("crate", Shape::box(0.3, 0.3, 0.2), at({0.0, 0.75, 0.44}));
  EXPECT_THROW_WITH(MotionValidator(model, world, AllowedCollisionMatrix()), InvalidArgumentError,
                    "allowed-collision matrix");
  MotionValidatorOptions bad;
  bad.clearance = -1.0;
  EXPECT_THROW_WITH(MotionValidator(model, world, AllowedCollisionMatrix(model), bad), InvalidArgumentError,
                    "clearance");
  MotionValidator validator(model, world, AllowedCollisionMatrix(model));
  MotionCheckResult r;
  EXPECT_EQ(validator.checkMotion(VectorXd::Zero(5), VectorXd::Zero(6), nullptr, r), Status::kInvalidInput);
  VectorXd nan = VectorXd::Zero(6);
  nan[2] = std::nan("");
  EXPECT_EQ(validator.checkMotion(nan, VectorXd::Zero(6), nullptr, r), Status::kInvalidInput);
  // After a warm-up, checks do not allocate.
  VectorXd q0 = VectorXd::Zero(6), q1 = VectorXd::Zero(6);
  q0[3] = -0.2;
  q1[3] = 2.5;
  ASSERT_EQ(validator.checkMotion(q0, q1, nullptr, r), Status::kSuccess);
  const long before = test::allocationCount();
  Status st = Status::kSuccess;
  for (int i = 0; i < 5; ++i) {
    q1[4] = -0.1 * i;
    const Status s = validator.checkMotion(q0, q1, nullptr, r);
    if (s != Status::kSuccess) st = s;
  }
  EXPECT_EQ(test::allocationCount() - before, 0);
  EXPECT_EQ(st, Status::kSuccess);
}

TEST(MotionValidator, DemonstratorsAreFreeOfSelfCollisionAtNeutralWithTheDefaultMatrix) {
  // The shipped robots' shapes do not overlap at the neutral configuration except across a
  // joint, so the default matrix (adjacent pairs only) accepts it: planners can start there.
  for (const char* file : {"robots/lwr4.urdf", "robots/omnirob_lwr4.urdf"}) {
    SCOPED_TRACE(file);
    UrdfOptions options;
    options.planar_base = std::string(file) == "robots/omnirob_lwr4.urdf";
    const auto model = UrdfRobotModel::fromFile(resourcePath(file), options);
    const CollisionWorld world;
    MotionValidator validator(*model, world, AllowedCollisionMatrix(*model));
    StateCheckResult s;
    ASSERT_EQ(validator.checkState(model->neutralConfiguration(), nullptr, s), Status::kSuccess);
    EXPECT_TRUE(s.valid);
    // The closest non-adjacent pair: link 5's capsule and the flange cylinder, 4.8 cm apart
    // along the arm (capsule end 0.07 m before the wrist centre, flange from 0.048 m after it),
    // or the wrist sphere and the palm (0.088 - 0.08 = 8 mm), whichever is smaller.
    EXPECT_NEAR(s.self_clearance, 0.008, 1e-9);
  }
}

TEST(MotionValidator, SelfClearanceApartFromTheObstacleClearance) {
  // The LWR4 at neutral keeps 8 mm between the wrist sphere and the palm (test above). A 15 mm
  // clearance refuses it when it also holds between robot parts, and accepts it (the box being
  // 0.2 m away) when the self pairs keep their own 0 or 5 mm; 10 mm for the self pairs refuses it
  // again. The certified motion check follows the same two margins.
  const auto model = UrdfRobotModel::fromFile(resourcePath("robots/lwr4.urdf"), UrdfOptions());
  CollisionWorld world;
  const VectorXd q0 = model->neutralConfiguration();
  KinematicsData data = model->makeData();
  ASSERT_EQ(model->forwardKinematics(q0, data), Status::kSuccess);
  // A box whose near face is 0.2 m beside the arm's tip (every other shape is farther).
  const Vector3d tip = data.world_T_link[static_cast<std::size_t>(model->tipLink())].translation();
  world.addObject("box", Shape::box(0.1, 0.1, 0.1), at(tip + Vector3d(0.45, 0.0, 0.0)));
  auto validator = [&](std::optional<double> self) {
    MotionValidatorOptions o;
    o.clearance = 0.015;
    o.self_clearance = self;
    return std::make_unique<MotionValidator>(*model, world, AllowedCollisionMatrix(*model), o);
  };
  StateCheckResult s;
  ASSERT_EQ(validator(std::nullopt)->checkState(q0, nullptr, s), Status::kSuccess);
  EXPECT_NEAR(s.self_clearance, 0.008, 1e-9);
  EXPECT_GT(s.environment_clearance, 0.1);
  EXPECT_FALSE(s.valid);
  ASSERT_EQ(validator(0.0)->checkState(q0, nullptr, s), Status::kSuccess);
  EXPECT_TRUE(s.valid);
  ASSERT_EQ(validator(0.005)->checkState(q0, nullptr, s), Status::kSuccess);
  EXPECT_TRUE(s.valid);
  ASSERT_EQ(validator(0.010)->checkState(q0, nullptr, s), Status::kSuccess);
  EXPECT_FALSE(s.valid);
  // A small motion of the first joint keeps the wrist-palm gap (it turns the whole arm).
  VectorXd q1 = q0;
  q1[0] += 0.1;
  MotionCheckResult r;
  ASSERT_EQ(validator(0.0)->checkMotion(q0, q1, nullptr, r), Status::kSuccess);
  EXPECT_TRUE(r.valid);
  ASSERT_EQ(validator(std::nullopt)->checkMotion(q0, q1, nullptr, r), Status::kSuccess);
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(r.invalid_at, 0.0);  // both ends are refused; the start is reported
  MotionValidatorOptions bad;
  bad.self_clearance = -0.001;
  EXPECT_THROW_WITH(MotionValidator(*model, world, AllowedCollisionMatrix(*model), bad),
                    InvalidArgumentError, "self_clearance");
}

}  // namespace
}  // namespace safemanip
