#include <gtest/gtest.h>

#include <cmath>

#include "common/test_helpers.hpp"
#include "safemanip/core/error.hpp"
#include "safemanip/core/resources.hpp"
#include "safemanip/core/urdf_model.hpp"
#include "safemanip/monitoring/joint_state_history.hpp"
#include "safemanip/monitoring/workspace_monitor.hpp"

namespace safemanip {
namespace {

std::shared_ptr<const UrdfRobotModel> demonstrator() {
  UrdfOptions options;
  options.planar_base = true;
  return UrdfRobotModel::fromFile(resourcePath("robots/omnirob_lwr4.urdf"), options);
}

TEST(JointStateHistory, InterpolatesLinearlyBetweenSamples) {
  const auto model = demonstrator();
  JointStateHistory history(*model, 8);
  const int n = model->numJoints();
  Eigen::VectorXd a = Eigen::VectorXd::Zero(n), b = Eigen::VectorXd::Zero(n);
  a[0] = 1.0;  // base_x
  b[0] = 2.0;
  a[3] = 0.2;  // lwr_joint_1
  b[3] = -0.4;
  ASSERT_EQ(history.push(10.0, a), Status::kSuccess);
  ASSERT_EQ(history.push(10.1, b), Status::kSuccess);
  Eigen::VectorXd q(n);
  ASSERT_EQ(history.at(10.025, q), Status::kSuccess);
  // A quarter of the way: 1 + 0.25 * 1 and 0.2 + 0.25 * (-0.6).
  EXPECT_NEAR(q[0], 1.25, 1e-12);
  EXPECT_NEAR(q[3], 0.05, 1e-12);
  ASSERT_EQ(history.at(10.0, q), Status::kSuccess);
  EXPECT_LT(maxAbsDiff(q, a), 1e-15);
  ASSERT_EQ(history.at(10.1, q), Status::kSuccess);
  EXPECT_LT(maxAbsDiff(q, b), 1e-15);
}

TEST(JointStateHistory, YawInterpolatesAcrossTheWrap) {
  const auto model = demonstrator();
  const int yaw = model->jointIndex("base_yaw");
  JointStateHistory history(*model, 4);
  Eigen::VectorXd a = Eigen::VectorXd::Zero(model->numJoints()), b = a;
  a[yaw] = M_PI - 0.1;
  b[yaw] = -M_PI + 0.1;  // 0.2 rad further, across +-pi
  ASSERT_EQ(history.push(0.0, a), Status::kSuccess);
  ASSERT_EQ(history.push(1.0, b), Status::kSuccess);
  Eigen::VectorXd q(model->numJoints());
  ASSERT_EQ(history.at(0.5, q), Status::kSuccess);
  EXPECT_NEAR(std::abs(q[yaw]), M_PI, 1e-12);  // the short way, not through 0
}

TEST(JointStateHistory, RejectsOutOfOrderStaleAndBadSamples) {
  const auto model = demonstrator();
  const int n = model->numJoints();
  JointStateHistory history(*model, 3, 0.001);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n), out(n);
  EXPECT_EQ(history.at(0.0, out), Status::kStaleInput);  // empty
  ASSERT_EQ(history.push(1.0, q), Status::kSuccess);
  EXPECT_EQ(history.push(1.0, q), Status::kStaleInput);  // not newer
  EXPECT_EQ(history.push(0.5, q), Status::kStaleInput);  // older
  EXPECT_EQ(history.push(NAN, q), Status::kInvalidInput);
  Eigen::VectorXd bad = q;
  bad[2] = INFINITY;
  EXPECT_EQ(history.push(2.0, bad), Status::kInvalidInput);
  EXPECT_EQ(history.push(2.0, Eigen::VectorXd::Zero(n - 1)), Status::kInvalidInput);
  EXPECT_EQ(history.size(), 1U);
  // Within the tolerance of the single sample; beyond it stale.
  EXPECT_EQ(history.at(1.0005, out), Status::kSuccess);
  EXPECT_EQ(history.at(1.002, out), Status::kStaleInput);
  EXPECT_EQ(history.at(0.998, out), Status::kStaleInput);
  Eigen::VectorXd wrong(n + 1);
  EXPECT_EQ(history.at(1.0, wrong), Status::kInvalidInput);
  EXPECT_EQ(history.at(NAN, out), Status::kInvalidInput);
}

TEST(JointStateHistory, RingBufferForgetsTheOldest) {
  const auto model = demonstrator();
  const int n = model->numJoints();
  JointStateHistory history(*model, 3);
  for (int i = 0; i < 5; ++i) {
    Eigen::VectorXd q = Eigen::VectorXd::Constant(n, 0.01 * i);
    ASSERT_EQ(history.push(static_cast<double>(i), q), Status::kSuccess);
  }
  EXPECT_EQ(history.size(), 3U);
  EXPECT_DOUBLE_EQ(history.oldest(), 2.0);
  EXPECT_DOUBLE_EQ(history.newest(), 4.0);
  Eigen::VectorXd out(n);
  EXPECT_EQ(history.at(1.5, out), Status::kStaleInput);
  ASSERT_EQ(history.at(3.5, out), Status::kSuccess);
  EXPECT_NEAR(out[5], 0.035, 1e-12);
  EXPECT_NEAR(history.newestConfiguration()[5], 0.04, 1e-15);
}

TEST(JointStateHistory, ConstructorNamesBadArguments) {
  const auto model = demonstrator();
  EXPECT_THROW_WITH(JointStateHistory(*model, 1), InvalidArgumentError, "capacity", "1");
  EXPECT_THROW_WITH(JointStateHistory(*model, 4, -1.0), InvalidArgumentError, "tolerance", "-1");
}

TEST(BaseFrame, WorldTBaseIsThePlanarMotion) {
  const auto model = demonstrator();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model->numJoints());
  q[model->jointIndex("base_x")] = 1.5;
  q[model->jointIndex("base_y")] = -0.5;
  q[model->jointIndex("base_yaw")] = 0.7;
  q[model->jointIndex("lwr_joint_2")] = 0.3;
  const Eigen::Isometry3d world_T_base = worldTBase(*model, q);
  Eigen::Isometry3d expected = Eigen::Isometry3d::Identity();
  expected.translate(Eigen::Vector3d(1.5, -0.5, 0.0));
  expected.rotate(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()));
  EXPECT_LT(maxAbsDiff(world_T_base.matrix(), expected.matrix()), 1e-12);
  // Every link in the world equals world_T_base times the link in the base frame.
  const Eigen::VectorXd q_base = baseFrameConfiguration(*model, q);
  EXPECT_EQ(q_base[model->jointIndex("base_x")], 0.0);
  EXPECT_EQ(q_base[model->jointIndex("lwr_joint_2")], 0.3);
  KinematicsData world = model->makeData(), base = model->makeData();
  ASSERT_EQ(model->forwardKinematics(q, world), Status::kSuccess);
  ASSERT_EQ(model->forwardKinematics(q_base, base), Status::kSuccess);
  const int tcp = model->linkIndex("tcp");
  EXPECT_LT(maxAbsDiff(world.world_T_link[static_cast<std::size_t>(tcp)].matrix(),
                       (world_T_base * base.world_T_link[static_cast<std::size_t>(tcp)]).matrix()),
            1e-12);
}

}  // namespace
}  // namespace safemanip
