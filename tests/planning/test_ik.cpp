// Tests of the inverse kinematics solver: forward -> inverse -> forward round trips on the 7-DoF
// LWR4 and the 10-DoF OmniRob + LWR4 with both algorithms (errors recomputed independently from
// the 4 x 4 matrices and Eigen::AngleAxis), joint limits, determinism, the null-space pull
// toward a preferred configuration, collision-free solutions, unreachable targets, the local
// descent, bad input and the allocation-free contract.

#include <gtest/gtest.h>

#include <Eigen/SVD>

#include <chrono>
#include <cmath>
#include <memory>
#include <string>

#include "common/allocation_counter.hpp"
#include "safemanip/collision/allowed_collision_matrix.hpp"
#include "safemanip/collision/collision_world.hpp"
#include "safemanip/collision/motion_validator.hpp"
#include "safemanip/core/error.hpp"
#include "safemanip/core/random.hpp"
#include "safemanip/core/resources.hpp"
#include "safemanip/core/urdf_model.hpp"
#include "safemanip/planning/ik.hpp"

namespace safemanip {
namespace {

using Eigen::Isometry3d;
using Eigen::VectorXd;

constexpr double kTol = 1e-5;  // the default tolerances [m, rad]

std::shared_ptr<const UrdfRobotModel> lwr4() {
  static const auto model = UrdfRobotModel::fromFile(resourcePath("robots/lwr4.urdf"));
  return model;
}

std::shared_ptr<const UrdfRobotModel> omnirob() {
  static const auto model = [] {
    UrdfOptions options;
    options.planar_base = true;
    return UrdfRobotModel::fromFile(resourcePath("robots/omnirob_lwr4.urdf"), options);
  }();
  return model;
}

// Pose of `link` at q by the model's forward kinematics (not through the solver).
Isometry3d fk(const RobotModel& model, const VectorXd& q, int link) {
  KinematicsData data = model.makeData();
  EXPECT_EQ(model.forwardKinematics(q, data), Status::kSuccess);
  return data.world_T_link[static_cast<std::size_t>(link)];
}

// Rotation vector of target * current^T from Eigen::AngleAxis of the matrices themselves.
Eigen::Vector3d rotationVector(const Isometry3d& current, const Isometry3d& target) {
  const Eigen::AngleAxisd aa(Eigen::Matrix3d(target.linear() * current.linear().transpose()));
  return aa.axis() * aa.angle();
}

// Checks that `solved` is on `target` within the default tolerances, from the 4 x 4 matrices.
void expectOnTarget(const Isometry3d& solved, const Isometry3d& target) {
  const Eigen::Matrix4d D = solved.matrix() - target.matrix();
  const Eigen::Vector3d dp = D.block<3, 1>(0, 3);
  EXPECT_LE(dp.cwiseAbs().maxCoeff(), kTol) << "position difference " << dp.transpose();
  const Eigen::Vector3d rv = rotationVector(solved, target);
  EXPECT_LE(rv.cwiseAbs().maxCoeff(), kTol) << "rotation vector " << rv.transpose();
  // Each rotation-matrix entry moves by at most the angle.
  const Eigen::Matrix3d dR = D.block<3, 3>(0, 0);
  EXPECT_LE(dR.cwiseAbs().maxCoeff(), std::sqrt(3.0) * kTol);
  EXPECT_DOUBLE_EQ(D.row(3).cwiseAbs().sum(), 0.0);
}

struct RoundTripCase {
  const char* name;
  bool mobile;
  IkAlgorithm algorithm;
};

class IkRoundTrip : public ::testing::TestWithParam<RoundTripCase> {};

TEST_P(IkRoundTrip, ForwardInverseForwardFromTheZeroSeed) {
  const RoundTripCase c = GetParam();
  const auto model = c.mobile ? omnirob() : lwr4();
  IkOptions options;
  options.algorithm = c.algorithm;
  options.timeout = 0.2;  // generous: the machine may be loaded; the benchmark measures speed
  IkSolver ik(*model, options);
  EXPECT_EQ(ik.link(), model->tipLink());
  EXPECT_EQ(model->links()[static_cast<std::size_t>(ik.link())].name, "tcp");
  const int n = model->numJoints();
  EXPECT_EQ(n, c.mobile ? 10 : 7);
  const VectorXd seed = VectorXd::Zero(n);
  const int kTargets = c.algorithm == IkAlgorithm::kSlsqp ? 8 : 20;
  for (int i = 0; i < kTargets; ++i) {
    const std::uint64_t s = 1000 + static_cast<std::uint64_t>(i);
    SCOPED_TRACE("seed " + std::to_string(s));
    Rng rng(s);
    VectorXd q_true(n);
    model->sampleUniform(rng, q_true);
    if (c.mobile) {  // keep the platform within a few metres of the origin
      q_true[0] = rng.uniform(-3.0, 3.0);
      q_true[1] = rng.uniform(-3.0, 3.0);
    }
    const Isometry3d target = fk(*model, q_true, model->tipLink());
    IkResult r;
    ASSERT_EQ(ik.solve(target, seed, r), Status::kSuccess);
    ASSERT_EQ(r.q.size(), n);
    EXPECT_TRUE(model->withinLimits(r.q)) << r.q.transpose();
    for (int j = 0; j < n; ++j) {
      const JointInfo& info = model->joints()[static_cast<std::size_t>(j)];
      if (info.type == JointType::kContinuous) {
        EXPECT_GE(r.q[j], -M_PI);
        EXPECT_LT(r.q[j], M_PI);
      }
    }
    const Isometry3d solved = fk(*model, r.q, model->tipLink());
    expectOnTarget(solved, target);
    // The reported error is the solution's error, recomputed independently.
    EXPECT_LE((r.error.head<3>() - (target.translation() - solved.translation())).norm(), 1e-12);
    EXPECT_LE((r.error.tail<3>() - rotationVector(solved, target)).norm(), 1e-9);
    EXPECT_TRUE(ik.withinTolerance(r.error));
    EXPECT_GE(r.attempts, 1);
    EXPECT_GE(r.iterations, 1);
    EXPECT_GT(r.seconds, 0.0);
    EXPECT_LE(r.seconds, options.timeout + 0.05);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Robots, IkRoundTrip,
    ::testing::Values(RoundTripCase{"lwr4_dls", false, IkAlgorithm::kDampedLeastSquares},
                      RoundTripCase{"lwr4_slsqp", false, IkAlgorithm::kSlsqp},
                      RoundTripCase{"omnirob_dls", true, IkAlgorithm::kDampedLeastSquares},
                      RoundTripCase{"omnirob_slsqp", true, IkAlgorithm::kSlsqp}),
    [](const ::testing::TestParamInfo<RoundTripCase>& param) { return std::string(param.param.name); });

TEST(IkSolver, WithinToleranceChecksEveryComponent) {
  IkOptions options;
  options.position_tolerance = 1e-4;
  options.orientation_tolerance = 1e-3;
  IkSolver ik(*lwr4(), options);
  Vector6d e = Vector6d::Zero();
  EXPECT_TRUE(ik.withinTolerance(e));
  e << 1e-4, -1e-4, 1e-4, 1e-3, -1e-3, 1e-3;  // on the bounds: norm larger than either tolerance
  EXPECT_TRUE(ik.withinTolerance(e));
  e[1] = -1.01e-4;
  EXPECT_FALSE(ik.withinTolerance(e));
  e[1] = 0.0;
  e[5] = 1.01e-3;
  EXPECT_FALSE(ik.withinTolerance(e));
  e[5] = std::nan("");
  EXPECT_FALSE(ik.withinTolerance(e));
}

TEST(IkSolver, FramePoseIsTheOffsetLinkPose) {
  const auto model = lwr4();
  IkOptions options;
  options.link = model->linkIndex("lwr_flange");
  options.link_T_frame.translation() = Eigen::Vector3d(0.0, 0.0, 0.1);
  IkSolver ik(*model, options);
  VectorXd q(7);
  q << 0.1, -0.4, 0.3, 1.2, -0.5, 0.7, 0.2;
  Isometry3d T;
  ASSERT_EQ(ik.framePose(q, T), Status::kSuccess);
  const Isometry3d flange = fk(*model, q, options.link);
  EXPECT_LE((T.matrix() - (flange * options.link_T_frame).matrix()).cwiseAbs().maxCoeff(), 1e-15);
  // 0.1 m along the flange z axis.
  EXPECT_NEAR((T.translation() - flange.translation()).norm(), 0.1, 1e-15);
  const Isometry3d before = T;
  EXPECT_EQ(ik.framePose(VectorXd::Zero(6), T), Status::kInvalidInput);
  q[2] = std::nan("");
  EXPECT_EQ(ik.framePose(q, T), Status::kInvalidInput);
  EXPECT_TRUE(T.isApprox(before));
}

TEST(IkSolver, SolvesAnOffsetFrameOnAnotherLink) {
  const auto model = lwr4();
  IkOptions options;
  options.link = model->linkIndex("lwr_flange");
  options.link_T_frame = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()) *
                         Eigen::Translation3d(0.02, 0.0, 0.15);
  options.timeout = 0.2;
  IkSolver ik(*model, options);
  Rng rng(7);
  VectorXd q_true(7);
  model->sampleUniform(rng, q_true);
  const Isometry3d target = fk(*model, q_true, options.link) * options.link_T_frame;
  IkResult r;
  ASSERT_EQ(ik.solve(target, VectorXd::Zero(7), r), Status::kSuccess);
  expectOnTarget(fk(*model, r.q, options.link) * options.link_T_frame, target);
}

TEST(IkSolver, SameSeedSameSolutionDifferentSeedDifferentRestarts) {
  const auto model = lwr4();
  IkOptions options;
  options.max_iterations = 8;  // few iterations: most attempts fail, restarts decide
  options.max_attempts = 2000;
  options.timeout = std::numeric_limits<double>::infinity();  // independent of the clock
  options.seed = 11;
  Rng rng(5);
  VectorXd q_true(7);
  model->sampleUniform(rng, q_true);
  const Isometry3d target = fk(*model, q_true, model->tipLink());
  const VectorXd seed = VectorXd::Zero(7);

  IkSolver a(*model, options), b(*model, options);
  IkResult ra1, ra2, rb;
  const Status sa1 = a.solve(target, seed, ra1);
  const Status sa2 = a.solve(target, seed, ra2);
  const Status sb = b.solve(target, seed, rb);
  ASSERT_EQ(sa1, Status::kSuccess);
  EXPECT_GT(ra1.attempts, 1);
  EXPECT_EQ(sa2, sa1);
  EXPECT_EQ(sb, sa1);
  EXPECT_EQ(ra2.attempts, ra1.attempts);
  EXPECT_EQ(rb.attempts, ra1.attempts);
  EXPECT_EQ(ra2.iterations, ra1.iterations);
  for (int j = 0; j < 7; ++j) {
    EXPECT_EQ(ra2.q[j], ra1.q[j]) << "joint " << j;
    EXPECT_EQ(rb.q[j], ra1.q[j]) << "joint " << j;
  }
  options.seed = 12;
  IkSolver c(*model, options);
  IkResult rc;
  ASSERT_EQ(c.solve(target, seed, rc), Status::kSuccess);
  EXPECT_GT((rc.q - ra1.q).norm() + std::abs(rc.attempts - ra1.attempts), 1e-6);
}

TEST(IkSolver, PreferredConfigurationPullsTheRedundantArm) {
  // The LWR4 has one redundant degree of freedom: without a preference the solver ends anywhere
  // on the self-motion manifold (or on another branch). The preferred configuration is the one
  // that made the target plus noise, so a solution lies within |noise| of it: pulled toward it,
  // the solver must end at least that close (and closer than without the pull).
  const auto model = lwr4();
  IkOptions plain;
  plain.timeout = 0.2;
  IkSolver ik_plain(*model, plain);
  double sum_plain = 0.0, sum_pulled = 0.0;
  constexpr int kTargets = 12;
  for (int i = 0; i < kTargets; ++i) {
    const std::uint64_t s = 300 + static_cast<std::uint64_t>(i);
    SCOPED_TRACE("seed " + std::to_string(s));
    Rng rng(s);
    VectorXd q_true(7);
    model->sampleUniform(rng, q_true);
    q_true *= 0.8;  // away from the limits
    VectorXd preferred = q_true;
    for (int j = 0; j < 7; ++j) preferred[j] += rng.uniform(-0.2, 0.2);
    const double noise = (preferred - q_true).norm();
    const Isometry3d target = fk(*model, q_true, model->tipLink());
    const VectorXd seed = VectorXd::Zero(7);
    IkOptions pulled = plain;
    pulled.preferred = preferred;
    IkSolver ik_pulled(*model, pulled);
    IkResult rp, rq;
    ASSERT_EQ(ik_plain.solve(target, seed, rp), Status::kSuccess);
    ASSERT_EQ(ik_pulled.solve(target, seed, rq), Status::kSuccess);
    expectOnTarget(fk(*model, rq.q, model->tipLink()), target);
    EXPECT_TRUE(model->withinLimits(rq.q));
    const double d_plain = (rp.q - preferred).norm();
    const double d_pulled = (rq.q - preferred).norm();
    EXPECT_LE(d_pulled, noise + 1e-3) << "plain " << d_plain;
    EXPECT_LE(d_pulled, d_plain + 1e-9);
    sum_plain += d_plain;
    sum_pulled += d_pulled;
  }
  EXPECT_LT(sum_pulled, 0.5 * sum_plain) << "mean distance to preferred: pulled "
                                         << sum_pulled / kTargets << " rad, plain "
                                         << sum_plain / kTargets << " rad";
}

TEST(IkSolver, NullSpaceMotionMovesASolutionTowardPreferred) {
  // Seeded with a solution, the solver stays on the target and slides along the self-motion
  // manifold toward `preferred`: q_true's elbow angle about the shoulder-wrist axis differs
  // from the preferred one only by a null-space motion of the redundant joint chain.
  const auto model = lwr4();
  VectorXd q_true(7);
  q_true << 0.4, 0.7, -0.3, -1.2, 0.5, 0.9, -0.4;
  const Isometry3d target = fk(*model, q_true, model->tipLink());
  // Walk q_true along the self-motion manifold with the model's own Jacobian null space.
  KinematicsData data = model->makeData();
  Matrix6Xd J(6, 7);
  VectorXd q_far = q_true;
  IkSolver walker(*model);
  IkResult r;
  for (int k = 0; k < 40; ++k) {
    ASSERT_EQ(model->forwardKinematics(q_far, data), Status::kSuccess);
    ASSERT_EQ(model->frameJacobian(data, model->tipLink(), ReferenceFrame::kWorldAligned, J),
              Status::kSuccess);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullV);
    VectorXd v = svd.matrixV().col(6);
    if (v[2] < 0.0) v = -v;
    q_far += 0.02 * v;
    ASSERT_NE(walker.descend(target, q_far, 20, r), Status::kInvalidInput);
  }
  ASSERT_TRUE(walker.withinTolerance(r.error));
  const double start_distance = (q_far - q_true).norm();
  ASSERT_GT(start_distance, 0.5);
  IkOptions options;
  options.preferred = q_true;
  options.max_attempts = 1;  // only the null-space motion from the seed, no second attempt
  options.timeout = std::numeric_limits<double>::infinity();
  IkSolver ik(*model, options);
  ASSERT_EQ(ik.solve(target, q_far, r), Status::kSuccess);
  expectOnTarget(fk(*model, r.q, model->tipLink()), target);
  EXPECT_LT((r.q - q_true).norm(), 1e-3) << "from " << start_distance << " rad away";
}

TEST(IkSolver, CollisionFreeSolutionAvoidsABoxAtTheElbow) {
  const auto model = lwr4();
  const int elbow = model->linkIndex("lwr_link_4");
  const CollisionWorld empty;
  MotionValidator free_space(*model, empty, AllowedCollisionMatrix(*model));
  // A target whose generating configuration is free of self-collision, with a bent elbow.
  VectorXd q_true(7);
  Rng rng(21);
  StateCheckResult check;
  do {
    model->sampleUniform(rng, q_true);
    ASSERT_EQ(free_space.checkState(q_true, nullptr, check), Status::kSuccess);
  } while (!check.valid || std::abs(q_true[3]) < 1.0);
  const Isometry3d target = fk(*model, q_true, model->tipLink());

  IkOptions options;
  options.timeout = 0.5;
  IkSolver plain(*model, options);
  IkResult r0;
  ASSERT_EQ(plain.solve(target, VectorXd::Zero(7), r0), Status::kSuccess);

  // A 0.12 m cube on the plain solution's elbow.
  CollisionWorld world;
  Isometry3d box_pose = Isometry3d::Identity();
  box_pose.translation() = fk(*model, r0.q, elbow).translation();
  world.addObject("box", Shape::box(0.12, 0.12, 0.12), box_pose);
  MotionValidator validator(*model, world, AllowedCollisionMatrix(*model));
  ASSERT_EQ(validator.checkState(r0.q, nullptr, check), Status::kSuccess);
  ASSERT_FALSE(check.valid) << "the box must block the plain solution";

  options.collision_free = true;
  IkSolver ik(*model, options);
  IkResult r;
  EXPECT_EQ(ik.solve(target, VectorXd::Zero(7), r), Status::kInvalidInput);  // no validator
  ASSERT_EQ(ik.solve(target, VectorXd::Zero(7), r, &validator), Status::kSuccess);
  expectOnTarget(fk(*model, r.q, model->tipLink()), target);
  // Checked again by an independent validator of the same world.
  MotionValidator independent(*model, world, AllowedCollisionMatrix(*model));
  ASSERT_EQ(independent.checkState(r.q, nullptr, check), Status::kSuccess);
  EXPECT_TRUE(check.valid);
  EXPECT_TRUE(check.within_limits);
  EXPECT_GT(check.environment_clearance, 0.0);
  // Independently of the validator: the elbow joint is no longer at the box centre.
  EXPECT_GT((fk(*model, r.q, elbow).translation() - box_pose.translation()).norm(), 0.06);
}

TEST(IkSolver, UnreachableTargetEndsWithinTheDeadline) {
  const auto model = lwr4();
  Isometry3d target = Isometry3d::Identity();
  target.translation() = Eigen::Vector3d(2.0, 0.0, 0.3);  // the reach is about 1.2 m
  for (const IkAlgorithm algorithm : {IkAlgorithm::kDampedLeastSquares, IkAlgorithm::kSlsqp}) {
    SCOPED_TRACE(toString(algorithm));
    IkOptions options;
    options.algorithm = algorithm;
    options.timeout = 0.01;
    IkSolver ik(*model, options);
    IkResult r;
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(ik.solve(target, VectorXd::Zero(7), r), Status::kTimeout);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_GE(r.seconds, options.timeout);
    EXPECT_LE(wall, options.timeout + 0.03);
    EXPECT_GT(r.attempts, 1);
    ASSERT_EQ(r.q.size(), 7);
    EXPECT_TRUE(model->withinLimits(r.q));
    // The reported error is the real one; the best configuration reaches toward the target
    // (the tcp at zero is sqrt(2^2 + 1.0485^2) = 2.258 m away) but no closer than the distance
    // from the shoulder (0, 0, 0.3105) minus the reach 0.4 + 0.39 + 0.078 + 0.17 = 1.038 m.
    const Isometry3d best = fk(*model, r.q, model->tipLink());
    EXPECT_NEAR(r.error.head<3>().norm(), (target.translation() - best.translation()).norm(), 1e-12);
    const double shoulder_distance =
        (target.translation() - Eigen::Vector3d(0.0, 0.0, 0.3105)).norm();
    EXPECT_GE(r.error.head<3>().norm(), shoulder_distance - 1.038 - 1e-9);
    EXPECT_LT(r.error.head<3>().norm(), 1.3);

    options.max_attempts = 3;
    options.timeout = 10.0;
    IkSolver limited(*model, options);
    EXPECT_EQ(limited.solve(target, VectorXd::Zero(7), r), Status::kNoSolution);
    EXPECT_EQ(r.attempts, 3);
  }
}

TEST(IkSolver, DescendFollowsTheLocalGradient) {
  const auto model = lwr4();
  IkSolver ik(*model);
  VectorXd q_true(7);
  q_true << 0.3, 0.5, -0.2, -1.1, 0.4, 0.8, -0.6;
  const Isometry3d target = fk(*model, q_true, model->tipLink());
  IkResult r;
  // Near the solution: converges.
  VectorXd q = q_true + VectorXd::Constant(7, 0.05);
  ASSERT_EQ(ik.descend(target, q, 100, r), Status::kSuccess);
  expectOnTarget(fk(*model, q, model->tipLink()), target);
  EXPECT_EQ(q, r.q);
  EXPECT_EQ(r.attempts, 1);
  // One step from farther away: the error decreases but stays out of tolerance.
  q = q_true + VectorXd::Constant(7, 0.3);
  const Isometry3d start = fk(*model, q, model->tipLink());
  const double before = (target.translation() - start.translation()).norm();
  EXPECT_EQ(ik.descend(target, q, 1, r), Status::kApproximate);
  EXPECT_EQ(r.iterations, 1);
  const Isometry3d after = fk(*model, q, model->tipLink());
  const double after_norm = (target.translation() - after.translation()).norm();
  const double angle_before = rotationVector(start, target).norm();
  const double angle_after = rotationVector(after, target).norm();
  // The step decreases |e|^2 (position and angle together), measured independently.
  EXPECT_LT(after_norm * after_norm + angle_after * angle_after,
            before * before + angle_before * angle_before);
  EXPECT_GT(after_norm * after_norm + angle_after * angle_after, kTol * kTol);
  EXPECT_NEAR(r.error.head<3>().norm(), after_norm, 1e-12);
  // No iterations allowed: no step decreased the error.
  q = q_true + VectorXd::Constant(7, 0.3);
  EXPECT_EQ(ik.descend(target, q, 0, r), Status::kNoSolution);
  // Against the joint limits: a seed outside is clamped in.
  q = q_true;
  q[0] = 10.0;
  ik.descend(target, q, 50, r);
  EXPECT_TRUE(model->withinLimits(q));
}

TEST(IkSolver, BadInputGetsAStatusAndLeavesOutputsAlone) {
  const auto model = lwr4();
  IkSolver ik(*model);
  IkResult r;
  const VectorXd zero = VectorXd::Zero(7);
  Isometry3d target = fk(*model, VectorXd::Constant(7, 0.3), model->tipLink());
  Isometry3d bad = target;
  bad.translation().x() = std::nan("");
  EXPECT_EQ(ik.solve(bad, zero, r), Status::kInvalidGoal);
  bad = target;
  bad.matrix()(0, 1) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ik.solve(bad, zero, r), Status::kInvalidGoal);
  bad = target;
  bad.linear() *= 1.01;  // not orthonormal
  EXPECT_EQ(ik.solve(bad, zero, r), Status::kInvalidGoal);
  bad = target;
  bad.linear().col(2) *= -1.0;  // a reflection
  EXPECT_EQ(ik.solve(bad, zero, r), Status::kInvalidGoal);
  EXPECT_EQ(ik.solve(target, VectorXd::Zero(6), r), Status::kInvalidInput);
  VectorXd nan_seed = zero;
  nan_seed[4] = std::nan("");
  EXPECT_EQ(ik.solve(target, nan_seed, r), Status::kInvalidInput);
  EXPECT_EQ(r.status, Status::kInvalidInput);

  VectorXd q = VectorXd::Constant(7, 0.1);
  const VectorXd q_before = q;
  EXPECT_EQ(ik.descend(bad, q, 10, r), Status::kInvalidGoal);
  EXPECT_EQ(q, q_before);
  q[1] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ik.descend(target, q, 10, r), Status::kInvalidInput);
  q = q_before;
  EXPECT_EQ(ik.descend(target, q, -1, r), Status::kInvalidInput);
  EXPECT_EQ(q, q_before);
  VectorXd wrong = VectorXd::Zero(8);
  EXPECT_EQ(ik.descend(target, wrong, 10, r), Status::kInvalidInput);
  EXPECT_EQ(wrong, VectorXd::Zero(8));
}

// Expects IkSolver construction to throw InvalidArgumentError naming all of `words`.
void expectInvalid(const IkOptions& options, std::initializer_list<const char*> words) {
  try {
    IkSolver ik(*lwr4(), options);
    ADD_FAILURE() << "no exception";
  } catch (const InvalidArgumentError& e) {
    for (const char* w : words) {
      EXPECT_NE(std::string(e.what()).find(w), std::string::npos) << e.what() << " lacks " << w;
    }
  }
}

TEST(IkSolver, JointWeightsKeepAHeavyPlatformStill) {
  // The OmniRob's arm alone can reach a target 0.1 rad per arm joint away from q0; the
  // unweighted descent moves the platform too (its columns are as cheap as the arm's), the
  // weighted one (platform weight 100: 1e4 times the cost per unit of motion) hardly at all, and
  // both end on the target (checked from the matrices).
  const auto model = omnirob();
  VectorXd q0 = model->neutralConfiguration();
  q0.tail<7>() << 0.2, 0.6, 0.1, -1.2, 0.2, 0.7, 0.1;
  VectorXd q_arm = q0;
  q_arm.tail<7>().array() += 0.1;
  const Isometry3d target = fk(*model, q_arm, model->tipLink());
  IkResult r;
  IkSolver plain(*model);
  VectorXd q = q0;
  ASSERT_EQ(plain.descend(target, q, 200, r), Status::kSuccess);
  expectOnTarget(fk(*model, q, model->tipLink()), target);
  const double base_plain = (q.head<3>() - q0.head<3>()).norm();
  IkOptions o;
  o.joint_weights = VectorXd::Ones(10);
  o.joint_weights.head<3>().setConstant(100.0);
  IkSolver weighted(*model, o);
  VectorXd qw = q0;
  ASSERT_EQ(weighted.descend(target, qw, 200, r), Status::kSuccess);
  expectOnTarget(fk(*model, qw, model->tipLink()), target);
  const double base_weighted = (qw.head<3>() - q0.head<3>()).norm();
  EXPECT_GT(base_plain, 0.01);
  EXPECT_LT(base_weighted, 1e-2 * base_plain);
  // Weights of 1 are the unweighted descent exactly.
  o.joint_weights.setOnes();
  IkSolver ones(*model, o);
  VectorXd q1 = q0;
  ASSERT_EQ(ones.descend(target, q1, 200, r), Status::kSuccess);
  EXPECT_EQ(q1, q);
}

TEST(IkSolver, SetPreferredActsAsTheOption) {
  // A solver whose preferred configuration is set afterwards descends exactly as one built with
  // it; an empty vector turns the pull off again (as a solver built without it); bad sizes and
  // NaN are refused and change nothing.
  const auto model = omnirob();
  VectorXd q0 = model->neutralConfiguration();
  q0.tail<7>() << 0.2, 0.6, 0.1, -1.2, 0.2, 0.7, 0.1;
  VectorXd preferred = q0;
  preferred.tail<7>().array() -= 0.3;
  VectorXd q_target = q0;
  q_target.array() += 0.08;
  const Isometry3d target = fk(*model, q_target, model->tipLink());
  IkOptions with;
  with.preferred = preferred;
  IkSolver built(*model, with), plain(*model), set(*model);
  IkResult r;
  ASSERT_EQ(set.setPreferred(preferred), Status::kSuccess);
  VectorXd a = q0, b = q0, c = q0, d = q0;
  built.descend(target, a, 100, r);
  set.descend(target, b, 100, r);
  EXPECT_EQ(a, b);
  plain.descend(target, c, 100, r);
  EXPECT_NE(a, c);
  EXPECT_EQ(set.setPreferred(VectorXd::Zero(3)), Status::kInvalidInput);
  VectorXd bad = preferred;
  bad[4] = std::nan("");
  EXPECT_EQ(set.setPreferred(bad), Status::kInvalidInput);
  VectorXd e = q0;
  set.descend(target, e, 100, r);
  EXPECT_EQ(e, a);  // still the valid preferred
  ASSERT_EQ(set.setPreferred(VectorXd()), Status::kSuccess);
  set.descend(target, d, 100, r);
  EXPECT_EQ(d, c);
}

TEST(IkOptions, InvalidOptionsAreNamedWithTheirValue) {
  IkOptions o;
  EXPECT_NO_THROW(o.validate(*lwr4()));
  o.position_tolerance = -1e-5;
  expectInvalid(o, {"position_tolerance", "-1e-05"});
  o = {};
  o.orientation_tolerance = 0.0;
  expectInvalid(o, {"orientation_tolerance", "0"});
  o = {};
  o.timeout = -0.5;
  expectInvalid(o, {"timeout", "-0.5"});
  o = {};
  o.timeout = std::numeric_limits<double>::infinity();
  expectInvalid(o, {"timeout", "max_attempts"});
  o.max_attempts = 10;
  EXPECT_NO_THROW(o.validate(*lwr4()));
  o = {};
  o.link = 99;
  expectInvalid(o, {"link", "99"});
  o = {};
  o.link = -2;
  expectInvalid(o, {"link", "-2"});
  o = {};
  o.preferred = VectorXd::Zero(6);
  expectInvalid(o, {"preferred", "6", "7"});
  o.preferred = VectorXd::Zero(7);
  o.preferred[3] = std::nan("");
  expectInvalid(o, {"preferred[3]", "lwr_joint_4"});
  o = {};
  o.joint_weights = VectorXd::Ones(5);
  expectInvalid(o, {"joint_weights", "5", "7"});
  o.joint_weights = VectorXd::Ones(7);
  o.joint_weights[2] = -1.0;
  expectInvalid(o, {"joint_weights[2]", "-1"});
  o = {};
  o.preferred_gain = 1.5;
  expectInvalid(o, {"preferred_gain", "1.5"});
  o = {};
  o.max_iterations = 0;
  expectInvalid(o, {"max_iterations", "0"});
  o = {};
  o.max_attempts = -1;
  expectInvalid(o, {"max_attempts", "-1"});
  o = {};
  o.link_T_frame.linear() *= 2.0;
  expectInvalid(o, {"link_T_frame"});
}

TEST(IkSolver, DampedLeastSquaresSolvesDoNotAllocate) {
  const auto model = omnirob();
  IkOptions options;
  options.preferred = model->neutralConfiguration();
  options.joint_weights = VectorXd::Constant(10, 1.0);
  options.joint_weights.head<3>().setConstant(2.0);  // weighted steps allocate nothing either
  options.timeout = 0.2;
  IkSolver ik(*model, options);
  IkResult r;
  Rng rng(3);
  VectorXd q(10);
  VectorXd seed = VectorXd::Zero(10);
  VectorXd qd = VectorXd::Zero(10);  // descend works in place on a pre-sized vector
  Isometry3d targets[5];
  for (Isometry3d& t : targets) {
    model->sampleUniform(rng, q);
    q.head<2>().setZero();
    t = fk(*model, q, model->tipLink());
  }
  ASSERT_EQ(ik.solve(targets[0], seed, r), Status::kSuccess);  // warm-up sizes r.q
  const long before = test::allocationCount();
  int solved = 0;
  for (const Isometry3d& t : targets) {
    if (ik.solve(t, seed, r) == Status::kSuccess) ++solved;
    qd.setZero();
    ik.descend(t, qd, 20, r);
  }
  EXPECT_EQ(test::allocationCount() - before, 0);
  EXPECT_EQ(solved, 5);
}

}  // namespace
}  // namespace safemanip
