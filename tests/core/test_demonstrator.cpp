// The shipped demonstrator models (KUKA OmniRob + LWR4, and the fixed-base LWR4) against the
// published LWR4 figures: joint order and types, limits converted from degrees by hand, flange
// poses computed by hand and by an independent Denavit-Hartenberg forward kinematics written
// here from the DH table, the geometric Jacobian from the same DH frames, the planar base, the
// collision primitives and the sensor frames.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "common/reference_bubble_radii.hpp"
#include "common/test_helpers.hpp"
#include "safemanip/core/conformance.hpp"
#include "safemanip/core/random.hpp"
#include "safemanip/core/resources.hpp"
#include "safemanip/core/urdf_model.hpp"

using namespace safemanip;

namespace {

constexpr double kPi = 3.14159265358979323846;
double deg(double d) { return d * kPi / 180.0; }

// KUKA LWR4 DH table (standard DH, T_i = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i), a = 0), as
// published: d = 310.5 / 0 / 400 / 0 / 390 / 0 / 78 mm; twists +-pi/2 with alpha_7 = 0. The sign
// pattern is the one of the published LWR4 URDF descriptions (joint axes z, -y, z, +y, z, -y, z
// at the zero configuration).
constexpr std::array<double, 7> kDhD = {0.3105, 0.0, 0.4, 0.0, 0.39, 0.0, 0.078};
constexpr std::array<double, 7> kDhAlpha = {kPi / 2, -kPi / 2, -kPi / 2, kPi / 2,
                                            kPi / 2, -kPi / 2, 0.0};

// Where the arm sits on the platform and where the gripper's tcp is (from the model's README).
const Eigen::Vector3d kArmMount(0.25, 0.0, 0.71);
constexpr double kTcpOffset = 0.17;
constexpr double kArmLength = 0.3105 + 0.4 + 0.39 + 0.078;  // base to flange, straight up

const std::array<const char*, 7> kArmJoints = {"lwr_joint_1", "lwr_joint_2", "lwr_joint_3",
                                               "lwr_joint_4", "lwr_joint_5", "lwr_joint_6",
                                               "lwr_joint_7"};

Eigen::Isometry3d rotZ(double a) {
  return Eigen::Isometry3d(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()));
}
Eigen::Isometry3d rotX(double a) {
  return Eigen::Isometry3d(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()));
}
Eigen::Isometry3d trans(double x, double y, double z) {
  return Eigen::Isometry3d(Eigen::Translation3d(x, y, z));
}

/// DH frames 0..7 of the arm in its base frame (frame 0 = identity, frame 7 = flange).
std::array<Eigen::Isometry3d, 8> dhFrames(const Eigen::Ref<const Eigen::VectorXd>& q_arm) {
  std::array<Eigen::Isometry3d, 8> f;
  f[0] = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 7; ++i) {
    f[i + 1] = f[i] * rotZ(q_arm[i]) * trans(0, 0, kDhD[i]) * rotX(kDhAlpha[i]);
  }
  return f;
}

/// Pose of the mobile base platform in the world for base coordinates (x, y, yaw).
Eigen::Isometry3d platformPose(double x, double y, double yaw) {
  return trans(x, y, 0) * rotZ(yaw);
}

/// Geometric Jacobian (world-aligned, at the origin of `world_T_tip`) of the 10-DoF chain from
/// the DH frames: prismatic x, y; yaw about z through the platform centre; revolute joint i
/// about z_(i-1) through o_(i-1).
Matrix6Xd dhJacobian(const Eigen::VectorXd& q, const Eigen::Isometry3d& flange_T_tip) {
  const Eigen::Isometry3d world_T_platform = platformPose(q[0], q[1], q[2]);
  const Eigen::Isometry3d world_T_arm = world_T_platform * Eigen::Translation3d(kArmMount);
  const auto f = dhFrames(q.tail(7));
  const Eigen::Vector3d p = (world_T_arm * f[7] * flange_T_tip).translation();
  Matrix6Xd J = Matrix6Xd::Zero(6, 10);
  J.col(0).head<3>() = Eigen::Vector3d::UnitX();
  J.col(1).head<3>() = Eigen::Vector3d::UnitY();
  J.col(2).head<3>() = Eigen::Vector3d::UnitZ().cross(p - world_T_platform.translation());
  J.col(2).tail<3>() = Eigen::Vector3d::UnitZ();
  for (int i = 0; i < 7; ++i) {
    const Eigen::Isometry3d w = world_T_arm * f[i];
    const Eigen::Vector3d z = w.linear().col(2);
    J.col(3 + i).head<3>() = z.cross(p - w.translation());
    J.col(3 + i).tail<3>() = z;
  }
  return J;
}

std::shared_ptr<const UrdfRobotModel> loadOmniRob() {
  UrdfOptions options;
  options.planar_base = true;
  options.tip_link = "tcp";
  return UrdfRobotModel::fromFile(resourcePath("robots/omnirob_lwr4.urdf"), options);
}

std::shared_ptr<const UrdfRobotModel> loadLwr4() {
  UrdfOptions options;
  options.tip_link = "tcp";
  return UrdfRobotModel::fromFile(resourcePath("robots/lwr4.urdf"), options);
}

/// Pose of a link from a fresh forward kinematics.
Eigen::Isometry3d linkPose(const RobotModel& m, const Eigen::VectorXd& q, const std::string& link) {
  KinematicsData data = m.makeData();
  EXPECT_EQ(m.forwardKinematics(q, data), Status::kSuccess);
  return data.world_T_link[static_cast<std::size_t>(m.linkIndex(link))];
}

double poseError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return std::max((a.translation() - b.translation()).cwiseAbs().maxCoeff(),
                  (a.linear() - b.linear()).cwiseAbs().maxCoeff());
}

/// Random arm configuration within the published limits.
Eigen::VectorXd randomArm(Rng& rng) {
  Eigen::VectorXd q(7);
  for (int i = 0; i < 7; ++i) {
    const double limit = (i % 2 == 0) ? deg(170) : deg(120);
    q[i] = rng.uniform(-limit, limit);
  }
  return q;
}

/// The only collision shape of a link.
const CollisionGeometry& onlyShape(const RobotModel& m, const std::string& link) {
  const auto& c = m.links()[static_cast<std::size_t>(m.linkIndex(link))].collision;
  EXPECT_EQ(c.size(), 1u) << link;
  return c.front();
}

}  // namespace

// ---- joints and limits ------------------------------------------------------------------------

TEST(Demonstrator, OmniRobHasTenJointsInOrder) {
  const auto m = loadOmniRob();
  ASSERT_EQ(m->numJoints(), 10);
  const std::vector<std::string> names = {
      "base_x",      "base_y",      "base_yaw",    "lwr_joint_1", "lwr_joint_2",
      "lwr_joint_3", "lwr_joint_4", "lwr_joint_5", "lwr_joint_6", "lwr_joint_7"};
  for (int i = 0; i < 10; ++i) {
    const JointInfo& j = m->joints()[static_cast<std::size_t>(i)];
    EXPECT_EQ(j.name, names[static_cast<std::size_t>(i)]);
    EXPECT_EQ(j.planar_base, i < 3) << j.name;
  }
  EXPECT_EQ(m->joints()[0].type, JointType::kPrismatic);
  EXPECT_EQ(m->joints()[1].type, JointType::kPrismatic);
  EXPECT_EQ(m->joints()[2].type, JointType::kContinuous);
  for (int i = 3; i < 10; ++i)
    EXPECT_EQ(m->joints()[static_cast<std::size_t>(i)].type, JointType::kRevolute);
  EXPECT_EQ(m->links()[static_cast<std::size_t>(m->tipLink())].name, "tcp");
  EXPECT_EQ(m->linkSupport(m->tipLink()).size(), 10u);
}

TEST(Demonstrator, TcpIsTheDefaultTip) {
  // Several gripper leaves have all joints in their support; the tcp comes first in the files.
  UrdfOptions options;
  options.planar_base = true;
  const auto omni = UrdfRobotModel::fromFile(resourcePath("robots/omnirob_lwr4.urdf"), options);
  EXPECT_EQ(omni->links()[static_cast<std::size_t>(omni->tipLink())].name, "tcp");
  const auto lwr = UrdfRobotModel::fromFile(resourcePath("robots/lwr4.urdf"));
  EXPECT_EQ(lwr->links()[static_cast<std::size_t>(lwr->tipLink())].name, "tcp");
}

TEST(Demonstrator, ArmLimitsAreThePublishedOnes) {
  // Position limits +-170 deg (joints 1, 3, 5, 7) and +-120 deg (2, 4, 6); velocity limits
  // 110, 110, 128, 128, 204, 184, 184 deg/s. The acceleration limits are the file's estimates:
  // each joint reaches its velocity limit in about 0.4 s.
  const std::array<double, 7> position = {170, 120, 170, 120, 170, 120, 170};
  const std::array<double, 7> velocity = {110, 110, 128, 128, 204, 184, 184};
  const std::array<double, 7> acceleration = {4.7, 4.7, 5.5, 5.5, 8.9, 8.0, 8.0};
  for (const auto& m : {std::shared_ptr<const RobotModel>(loadOmniRob()),
                        std::shared_ptr<const RobotModel>(loadLwr4())}) {
    SCOPED_TRACE(m->name());
    for (std::size_t i = 0; i < 7; ++i) {
      const JointInfo& j = m->joints()[static_cast<std::size_t>(m->jointIndex(kArmJoints[i]))];
      EXPECT_NEAR(j.lower, -deg(position[i]), 1e-12) << j.name;
      EXPECT_NEAR(j.upper, deg(position[i]), 1e-12) << j.name;
      EXPECT_NEAR(j.max_velocity, deg(velocity[i]), 1e-12) << j.name;
      EXPECT_DOUBLE_EQ(j.max_acceleration, acceleration[i]) << j.name;
      const double time_to_full_speed = j.max_velocity / j.max_acceleration;
      EXPECT_GT(time_to_full_speed, 0.4) << j.name;
      EXPECT_LT(time_to_full_speed, 0.42) << j.name;
    }
  }
}

TEST(Demonstrator, BaseLimitsAreThePlanarBaseDefaults) {
  const auto m = loadOmniRob();
  const PlanarBaseOptions defaults;
  const JointInfo& x = m->joints()[0];
  const JointInfo& yaw = m->joints()[2];
  EXPECT_DOUBLE_EQ(x.lower, defaults.x_lower);
  EXPECT_DOUBLE_EQ(x.upper, defaults.x_upper);
  EXPECT_DOUBLE_EQ(x.max_velocity, defaults.max_linear_velocity);
  EXPECT_DOUBLE_EQ(yaw.max_velocity, defaults.max_angular_velocity);
  EXPECT_TRUE(std::isinf(yaw.lower) && yaw.lower < 0);
  EXPECT_TRUE(std::isinf(yaw.upper) && yaw.upper > 0);
}

TEST(Demonstrator, FixedBaseArmHasSevenJoints) {
  const auto m = loadLwr4();
  ASSERT_EQ(m->numJoints(), 7);
  // Joint axes in their joint frames (all joint frames are aligned with the base frame at the
  // zero configuration): z, -y, z, +y, z, -y, z.
  const std::array<Eigen::Vector3d, 7> axes = {Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitY(),
                                               Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY(),
                                               Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitY(),
                                               Eigen::Vector3d::UnitZ()};
  for (std::size_t i = 0; i < 7; ++i) {
    const JointInfo& j = m->joints()[i];
    EXPECT_EQ(j.name, kArmJoints[i]);
    EXPECT_EQ(j.type, JointType::kRevolute);
    EXPECT_FALSE(j.planar_base);
    EXPECT_LT(maxAbsDiff(j.axis, axes[i]), 1e-12) << j.name;
  }
  EXPECT_EQ(m->links()[static_cast<std::size_t>(m->tipLink())].name, "tcp");
  EXPECT_EQ(m->links().front().name, "lwr_link_0");
}

// ---- forward kinematics -----------------------------------------------------------------------

TEST(Demonstrator, FlangeStraightUpAtZero) {
  const auto omni = loadOmniRob();
  const auto lwr = loadLwr4();
  const Eigen::Isometry3d f_omni = linkPose(*omni, Eigen::VectorXd::Zero(10), "lwr_flange");
  const Eigen::Isometry3d f_lwr = linkPose(*lwr, Eigen::VectorXd::Zero(7), "lwr_flange");
  // 0.71 deck + 0.3105 + 0.4 + 0.39 + 0.078 = 1.8885 m.
  EXPECT_LT(maxAbsDiff(f_omni.translation(), Eigen::Vector3d(0.25, 0.0, 1.8885)), 1e-12);
  EXPECT_LT(maxAbsDiff(f_omni.linear(), Eigen::Matrix3d::Identity()), 1e-12);
  EXPECT_LT(maxAbsDiff(f_lwr.translation(), Eigen::Vector3d(0.0, 0.0, 1.1785)), 1e-12);
  EXPECT_LT(maxAbsDiff(f_lwr.linear(), Eigen::Matrix3d::Identity()), 1e-12);
  const Eigen::Isometry3d tcp = linkPose(*lwr, Eigen::VectorXd::Zero(7), "tcp");
  EXPECT_LT(maxAbsDiff(tcp.translation(), Eigen::Vector3d(0.0, 0.0, 1.1785 + 0.17)), 1e-12);
}

TEST(Demonstrator, FlangeAtHandComputedConfigurations) {
  const auto m = loadLwr4();
  struct Case {
    const char* what;
    std::array<double, 7> q_deg;
    Eigen::Vector3d flange;
    Eigen::Matrix3d rotation;
  };
  const double shoulder = 0.3105;
  const double elbow = 0.3105 + 0.4;
  const double wrist = 0.3105 + 0.4 + 0.39;
  // A2 = +90 deg turns the upper arm about -y: the arm points along -x from the shoulder.
  const Eigen::Matrix3d about_minus_y_90 =
      Eigen::AngleAxisd(kPi / 2, -Eigen::Vector3d::UnitY()).toRotationMatrix();
  // A1 = 90 deg, A3 = 90 deg: the forearm turns about the elbow axis, which A1 has turned from
  // +y to -x, so it points along +y.
  const Eigen::Matrix3d a1_a3 = (Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitY()))
                                    .toRotationMatrix();
  // A5 = -90 deg about -y = +90 deg about +y: the flange points along +x from the wrist.
  const Eigen::Matrix3d about_y_90 =
      Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  // A6 = 90 deg only rotates the flange about its own axis.
  const Eigen::Matrix3d about_z_90 =
      Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const std::vector<Case> cases = {
      {"A2 +90",
       {0, 90, 0, 0, 0, 0, 0},
       Eigen::Vector3d(-(0.4 + 0.39 + 0.078), 0, shoulder),
       about_minus_y_90},
      {"A1 +90, A3 +90", {90, 0, 0, 90, 0, 0, 0}, Eigen::Vector3d(0, 0.39 + 0.078, elbow), a1_a3},
      {"A5 -90", {0, 0, 0, 0, 0, -90, 0}, Eigen::Vector3d(0.078, 0, wrist), about_y_90},
      {"A6 +90", {0, 0, 0, 0, 0, 0, 90}, Eigen::Vector3d(0, 0, wrist + 0.078), about_z_90},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    Eigen::VectorXd q(7);
    for (int i = 0; i < 7; ++i) q[i] = deg(c.q_deg[static_cast<std::size_t>(i)]);
    const Eigen::Isometry3d f = linkPose(*m, q, "lwr_flange");
    EXPECT_LT(maxAbsDiff(f.translation(), c.flange), 1e-12);
    EXPECT_LT(maxAbsDiff(f.linear(), c.rotation), 1e-12);
    // The hand-computed cases agree with the DH table too.
    EXPECT_LT(poseError(f, dhFrames(q)[7]), 1e-12);
  }
}

TEST(Demonstrator, FlangeMatchesDhTableOnRandomConfigurations) {
  const auto omni = loadOmniRob();
  const auto lwr = loadLwr4();
  const std::uint64_t seed = 20240611;
  Rng rng(seed);
  KinematicsData d_omni = omni->makeData();
  KinematicsData d_lwr = lwr->makeData();
  const int flange_omni = omni->linkIndex("lwr_flange");
  const int flange_lwr = lwr->linkIndex("lwr_flange");
  const int tcp_lwr = lwr->linkIndex("tcp");
  double worst = 0.0;
  for (int k = 0; k < 500; ++k) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed << ", sample " << k);
    const Eigen::VectorXd q_arm = randomArm(rng);
    Eigen::VectorXd q(10);
    q << rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-kPi, kPi), q_arm;
    ASSERT_EQ(omni->forwardKinematics(q, d_omni), Status::kSuccess);
    ASSERT_EQ(lwr->forwardKinematics(q_arm, d_lwr), Status::kSuccess);
    const auto f = dhFrames(q_arm);
    const Eigen::Isometry3d expected_omni =
        platformPose(q[0], q[1], q[2]) * Eigen::Translation3d(kArmMount) * f[7];
    const double e1 =
        poseError(d_omni.world_T_link[static_cast<std::size_t>(flange_omni)], expected_omni);
    const double e2 = poseError(d_lwr.world_T_link[static_cast<std::size_t>(flange_lwr)], f[7]);
    const double e3 = poseError(d_lwr.world_T_link[static_cast<std::size_t>(tcp_lwr)],
                                f[7] * trans(0, 0, kTcpOffset));
    EXPECT_LT(e1, 1e-9);
    EXPECT_LT(e2, 1e-9);
    EXPECT_LT(e3, 1e-9);
    worst = std::max({worst, e1, e2, e3});
  }
  EXPECT_LT(worst, 1e-9) << "seed " << seed;
}

TEST(Demonstrator, TcpJacobianMatchesDhGeometricJacobian) {
  const auto m = loadOmniRob();
  const std::uint64_t seed = 77;
  Rng rng(seed);
  KinematicsData data = m->makeData();
  Matrix6Xd J(6, 10);
  for (int k = 0; k < 200; ++k) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed << ", sample " << k);
    Eigen::VectorXd q(10);
    q << rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-kPi, kPi), randomArm(rng);
    ASSERT_EQ(m->forwardKinematics(q, data), Status::kSuccess);
    ASSERT_EQ(m->frameJacobian(data, m->tipLink(), ReferenceFrame::kWorldAligned, J),
              Status::kSuccess);
    EXPECT_LT(maxAbsDiff(J, dhJacobian(q, trans(0, 0, kTcpOffset))), 1e-9);
  }
}

TEST(Demonstrator, PlanarBaseMovesThePlatformAsXYYaw) {
  const auto omni = loadOmniRob();
  const auto lwr = loadLwr4();
  const std::uint64_t seed = 5;
  Rng rng(seed);
  const std::vector<std::string> platform_links = {"omnirob_base_link", "laser_front",
                                                   "laser_rear",        "kinect_left",
                                                   "kinect_right",      "lwr_link_0"};
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(10);
  for (int k = 0; k < 50; ++k) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed << ", sample " << k);
    Eigen::VectorXd q(10);
    q << rng.uniform(-9, 9), rng.uniform(-9, 9), rng.uniform(-kPi, kPi), randomArm(rng);
    const Eigen::Isometry3d world_T_platform = platformPose(q[0], q[1], q[2]);
    EXPECT_LT(poseError(linkPose(*omni, q, "omnirob_base_link"), world_T_platform), 1e-12);
    // Every link on the platform moves rigidly with it, whatever the arm does.
    for (const std::string& link : platform_links) {
      EXPECT_LT(poseError(linkPose(*omni, q, link), world_T_platform * linkPose(*omni, zero, link)),
                1e-12)
          << link;
    }
    // The arm on the platform is the fixed-base arm placed at the mount.
    EXPECT_LT(
        poseError(linkPose(*omni, q, "tcp"), world_T_platform * Eigen::Translation3d(kArmMount) *
                                                 linkPose(*lwr, q.tail(7), "tcp")),
        1e-12);
  }
  // Moving only x moves the tcp by x, only yaw turns it about the platform centre.
  Eigen::VectorXd q = Eigen::VectorXd::Zero(10);
  q[0] = 1.5;
  EXPECT_LT(maxAbsDiff(linkPose(*omni, q, "tcp").translation(),
                       Eigen::Vector3d(1.75, 0, 0.71 + kArmLength + kTcpOffset)),
            1e-12);
  q.setZero();
  q[1] = -0.5;
  q[2] = kPi / 2;
  EXPECT_LT(
      maxAbsDiff(linkPose(*omni, q, "lwr_link_0").translation(), Eigen::Vector3d(0, -0.25, 0.71)),
      1e-12);
}

// ---- collision geometry -----------------------------------------------------------------------

TEST(Demonstrator, ArmCollisionPrimitivesArePublishedOnes) {
  const auto m = loadLwr4();
  for (int k = 1; k <= 5; ++k) {
    const std::string link = "lwr_link_" + std::to_string(k);
    const CollisionGeometry& g = onlyShape(*m, link);
    EXPECT_EQ(g.shape.type, ShapeType::kCapsule) << link;
    EXPECT_DOUBLE_EQ(g.shape.radius, 0.07) << link;
  }
  const CollisionGeometry& wrist = onlyShape(*m, "lwr_link_6");
  EXPECT_EQ(wrist.shape.type, ShapeType::kSphere);
  EXPECT_DOUBLE_EQ(wrist.shape.radius, 0.08);
  EXPECT_LT(wrist.link_T_shape.translation().norm(), 1e-12);  // about the wrist centre
  const CollisionGeometry& flange = onlyShape(*m, "lwr_link_7");
  EXPECT_EQ(flange.shape.type, ShapeType::kCylinder);
  EXPECT_DOUBLE_EQ(flange.shape.radius, 0.04);
  // The flange cylinder ends at the flange plane, 0.078 m above the wrist.
  EXPECT_NEAR(flange.link_T_shape.translation().z() + flange.shape.length / 2, 0.078, 1e-12);
  EXPECT_EQ(onlyShape(*m, "lwr_link_0").shape.type, ShapeType::kCylinder);
}

TEST(Demonstrator, ArmCapsulesFormAChainWithoutGapsAtAnyConfiguration) {
  // The capsule of link k ends where the capsule of link k+1 begins (on the joint axis between
  // them), the last one 0.07 m before the wrist centre, inside the wrist sphere (r 0.08 m; ending
  // it at the centre would overlap the flange cylinder at the neutral configuration); the first
  // starts on top of the base housing. Checked at random configurations, so each shared end point lies on the axis.
  const auto m = loadLwr4();
  const std::uint64_t seed = 99;
  Rng rng(seed);
  KinematicsData data = m->makeData();
  auto endPoints = [&](const std::string& link) {
    const CollisionGeometry& g = onlyShape(*m, link);
    const Eigen::Isometry3d w =
        data.world_T_link[static_cast<std::size_t>(m->linkIndex(link))] * g.link_T_shape;
    const Eigen::Vector3d half = w.linear().col(2) * (g.shape.length / 2);
    return std::array<Eigen::Vector3d, 2>{w.translation() - half, w.translation() + half};
  };
  for (int k = 0; k < 50; ++k) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed << ", sample " << k);
    ASSERT_EQ(m->forwardKinematics(randomArm(rng), data), Status::kSuccess);
    const auto base = onlyShape(*m, "lwr_link_0");
    EXPECT_LT(maxAbsDiff(endPoints("lwr_link_1")[0],
                         Eigen::Vector3d(
                             0, 0, base.link_T_shape.translation().z() + base.shape.length / 2)),
              1e-12);
    for (int l = 1; l < 5; ++l) {
      EXPECT_LT(maxAbsDiff(endPoints("lwr_link_" + std::to_string(l))[1],
                           endPoints("lwr_link_" + std::to_string(l + 1))[0]),
                1e-12)
          << "link " << l;
    }
    const Eigen::Vector3d wrist =
        data.world_T_link[static_cast<std::size_t>(m->linkIndex("lwr_link_6"))].translation();
    const Eigen::Vector3d axis5 =
        data.world_T_link[static_cast<std::size_t>(m->linkIndex("lwr_link_5"))].linear().col(2);
    EXPECT_LT(maxAbsDiff(endPoints("lwr_link_5")[1], wrist - 0.07 * axis5), 1e-12);
  }
  // Straight up, the capsules cover the axis from 0.11 m to 0.07 m below the wrist at 1.1005 m.
  ASSERT_EQ(m->forwardKinematics(Eigen::VectorXd::Zero(7), data), Status::kSuccess);
  EXPECT_NEAR(endPoints("lwr_link_1")[0].z(), 0.11, 1e-12);
  EXPECT_NEAR(endPoints("lwr_link_2")[0].z(), 0.3105, 1e-12);
  EXPECT_NEAR(endPoints("lwr_link_4")[0].z(), 0.7105, 1e-12);
  EXPECT_NEAR(endPoints("lwr_link_5")[1].z(), 1.1005 - 0.07, 1e-12);
}

TEST(Demonstrator, PlatformAndGripperGeometry) {
  const auto m = loadOmniRob();
  const auto& platform = m->links()[static_cast<std::size_t>(m->linkIndex("omnirob_base_link"))];
  ASSERT_EQ(platform.collision.size(), 1u);
  const Shape& box = platform.collision.front().shape;
  EXPECT_EQ(box.type, ShapeType::kBox);
  EXPECT_LT(maxAbsDiff(box.box_size, Eigen::Vector3d(0.916, 0.70, 0.71)), 1e-12);
  // From the floor to the deck, on which the arm stands.
  EXPECT_NEAR(platform.collision.front().link_T_shape.translation().z() - box.box_size.z() / 2, 0.0,
              1e-12);
  EXPECT_NEAR(linkPose(*m, Eigen::VectorXd::Zero(10), "lwr_link_0").translation().z(),
              box.box_size.z(), 1e-12);

  const CollisionGeometry& palm =
      m->links()[static_cast<std::size_t>(m->linkIndex("gripper_palm"))].collision.front();
  EXPECT_EQ(palm.shape.type, ShapeType::kCylinder);
  for (int f = 1; f <= 3; ++f) {
    const std::string link = "gripper_finger_" + std::to_string(f);
    EXPECT_EQ(onlyShape(*m, link).shape.type, ShapeType::kBox) << link;
  }
  // Every link of the gripper is rigid on the flange: the same 10 joints support it.
  for (const char* link : {"gripper_palm", "gripper_finger_1", "gripper_finger_2",
                           "gripper_finger_3", "tcp", "hand_camera"}) {
    EXPECT_EQ(m->linkSupport(m->linkIndex(link)).size(), 10u) << link;
  }
  // The tcp lies between the three fingers: inside their convex hull in the flange xy plane and
  // below the fingertips.
  const Eigen::Isometry3d zero_flange = linkPose(*m, Eigen::VectorXd::Zero(10), "lwr_flange");
  const Eigen::Vector3d tcp =
      zero_flange.inverse() * linkPose(*m, Eigen::VectorXd::Zero(10), "tcp").translation();
  double tip_min = 1e9;
  for (int f = 1; f <= 3; ++f) {
    const std::string link = "gripper_finger_" + std::to_string(f);
    const CollisionGeometry& g = onlyShape(*m, link);
    const Eigen::Vector3d top =
        zero_flange.inverse() * (linkPose(*m, Eigen::VectorXd::Zero(10), link) * g.link_T_shape *
                                 Eigen::Vector3d(0, 0, g.shape.box_size.z() / 2));
    tip_min = std::min(tip_min, top.z());
  }
  EXPECT_LT(maxAbsDiff(tcp, Eigen::Vector3d(0, 0, kTcpOffset)), 1e-12);
  EXPECT_LT(tcp.z(), tip_min);
}

// ---- sensor frames ----------------------------------------------------------------------------

TEST(Demonstrator, SensorFramesExistWithoutGeometry) {
  const auto m = loadOmniRob();
  for (const char* s :
       {"laser_front", "laser_rear", "kinect_left", "kinect_right", "hand_camera"}) {
    const int i = m->findLink(s);
    ASSERT_GE(i, 0) << s;
    EXPECT_TRUE(m->links()[static_cast<std::size_t>(i)].collision.empty()) << s;
  }
  // Platform sensors move with the base only.
  for (const char* s : {"laser_front", "laser_rear", "kinect_left", "kinect_right"}) {
    EXPECT_EQ(m->linkSupport(m->linkIndex(s)).size(), 3u) << s;
  }
  const auto lwr = loadLwr4();
  EXPECT_GE(lwr->findLink("hand_camera"), 0);
}

TEST(Demonstrator, LasersAtOppositeCornersSeeAllAround) {
  const auto m = loadOmniRob();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(10);
  const Eigen::Vector3d half =
      m->links()[static_cast<std::size_t>(m->linkIndex("omnirob_base_link"))]
          .collision.front()
          .shape.box_size /
      2;
  const Eigen::Isometry3d front = linkPose(*m, zero, "laser_front");
  const Eigen::Isometry3d rear = linkPose(*m, zero, "laser_rear");
  // Corners (+x, -y) and (-x, +y) of the platform box, a few cm above the floor, scanning a
  // horizontal plane.
  EXPECT_LT(maxAbsDiff(front.translation().head<2>(), Eigen::Vector2d(half.x(), -half.y())), 1e-12);
  EXPECT_LT(maxAbsDiff(rear.translation().head<2>(), Eigen::Vector2d(-half.x(), half.y())), 1e-12);
  for (const Eigen::Isometry3d* l : {&front, &rear}) {
    EXPECT_GT(l->translation().z(), 0.02);
    EXPECT_LT(l->translation().z(), 0.10);
    EXPECT_LT(maxAbsDiff(l->linear().col(2), Eigen::Vector3d::UnitZ()), 1e-12);
  }
  // Centre beams diagonally outward, bisecting the corners.
  const double s = std::sqrt(0.5);
  EXPECT_LT(maxAbsDiff(front.linear().col(0), Eigen::Vector3d(s, -s, 0)), 1e-12);
  EXPECT_LT(maxAbsDiff(rear.linear().col(0), Eigen::Vector3d(-s, s, 0)), 1e-12);
  // Every point around the platform at scan height is inside the 270 deg field (+-135 deg of the
  // centre beam) of at least one scanner, from just outside the box corners (radius 0.6 m) to
  // far away; and each scanner alone misses points (so both are needed).
  auto inField = [](const Eigen::Isometry3d& laser, const Eigen::Vector3d& p) {
    const Eigen::Vector3d l = laser.inverse() * p;
    return std::abs(std::atan2(l.y(), l.x())) <= deg(135) + 1e-12;
  };
  int missed_by_front = 0, missed_by_rear = 0;
  for (const double r : {0.6, 1.0, 3.0, 10.0}) {
    for (int k = 0; k < 720; ++k) {
      const double a = 2 * kPi * k / 720;
      const Eigen::Vector3d p(r * std::cos(a), r * std::sin(a), front.translation().z());
      EXPECT_TRUE(inField(front, p) || inField(rear, p)) << "r " << r << " angle " << a;
      missed_by_front += inField(front, p) ? 0 : 1;
      missed_by_rear += inField(rear, p) ? 0 : 1;
    }
  }
  EXPECT_GT(missed_by_front, 0);
  EXPECT_GT(missed_by_rear, 0);
}

TEST(Demonstrator, KinectsSeeTheWorkspaceInFrontBeyondMinimumRange) {
  const auto m = loadOmniRob();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(10);
  const double half_h = deg(57.0 / 2), half_v = deg(43.0 / 2), min_range = 0.8;
  const Eigen::Vector3d arm_base = linkPose(*m, zero, "lwr_link_0").translation();
  const Eigen::Vector3d shoulder = linkPose(*m, zero, "lwr_link_2").translation();
  // A table top in front of the robot (x 0.7 .. 1.3 m, y -0.5 .. 0.5 m, z 0.75 m): every point
  // in the 57 x 43 deg field of at least one camera (the poses diverge to cover more, see the
  // coverage study in docs/benchmarks.md) and beyond the 0.8 m minimum range of both.
  std::vector<Eigen::Vector3d> table;
  for (const double x : {0.7, 1.0, 1.3}) {
    for (const double y : {-0.5, 0.0, 0.5}) table.emplace_back(x, y, 0.75);
  }
  std::vector<int> seen_by(table.size(), 0);
  for (const char* name : {"kinect_left", "kinect_right"}) {
    SCOPED_TRACE(name);
    const Eigen::Isometry3d cam = linkPose(*m, zero, name);
    const Eigen::Matrix3d R = cam.linear();
    // Each camera aims at (1.0, +-0.5, 0.9) on its own side.
    const double side = cam.translation().y() > 0.0 ? 1.0 : -1.0;
    const Eigen::Vector3d target(1.0, 0.5 * side, 0.9);
    // Optical frame: right-handed, z toward the aim point, x horizontal (no roll), y down.
    EXPECT_LT(maxAbsDiff(R.col(0).cross(R.col(1)), R.col(2)), 1e-12);
    EXPECT_LT(maxAbsDiff(R.col(2), (target - cam.translation()).normalized()), 1e-9);
    EXPECT_LT(std::abs(R.col(0).z()), 1e-12);
    EXPECT_LT(R.col(1).z(), 0.0);
    // On a mast above the rear part of the deck.
    EXPECT_LT(cam.translation().x(), 0.0);
    EXPECT_GT(cam.translation().z(), 1.0);
    // The arm's base and shoulder are beyond the minimum range. (The arm itself may come
    // closer: straight up, its elbow is 0.74 m from the cameras.)
    EXPECT_GT((cam.translation() - arm_base).norm(), min_range);
    EXPECT_GT((cam.translation() - shoulder).norm(), min_range);
    for (std::size_t k = 0; k < table.size(); ++k) {
      const Eigen::Vector3d c = cam.inverse() * table[k];
      EXPECT_GT(c.norm(), min_range) << table[k].transpose();
      if (c.z() > 0.0 && std::abs(std::atan2(c.x(), c.z())) <= half_h &&
          std::abs(std::atan2(c.y(), c.z())) <= half_v) {
        ++seen_by[k];
      }
    }
  }
  for (std::size_t k = 0; k < table.size(); ++k) {
    EXPECT_GE(seen_by[k], 1) << "table point " << table[k].transpose() << " is in no field";
  }
  // Left and right as named.
  EXPECT_GT(linkPose(*m, zero, "kinect_left").translation().y(), 0.0);
  EXPECT_LT(linkPose(*m, zero, "kinect_right").translation().y(), 0.0);
}

TEST(Demonstrator, HandCameraLooksAlongTheApproachDirection) {
  const auto m = loadOmniRob();
  const std::uint64_t seed = 3;
  Rng rng(seed);
  const CollisionGeometry& palm =
      m->links()[static_cast<std::size_t>(m->linkIndex("gripper_palm"))].collision.front();
  for (int k = 0; k < 20; ++k) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed << ", sample " << k);
    Eigen::VectorXd q(10);
    q << rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-kPi, kPi), randomArm(rng);
    const Eigen::Isometry3d flange = linkPose(*m, q, "lwr_flange");
    const Eigen::Isometry3d cam = linkPose(*m, q, "hand_camera");
    const Eigen::Isometry3d tcp = linkPose(*m, q, "tcp");
    // Optical z = flange z (the approach direction); right-handed frame.
    EXPECT_LT(maxAbsDiff(cam.linear().col(2), flange.linear().col(2)), 1e-12);
    EXPECT_LT(maxAbsDiff(cam.linear().col(0).cross(cam.linear().col(1)), cam.linear().col(2)),
              1e-12);
    // The tcp is in front of the camera, and the camera is off the flange axis, outside the palm.
    const Eigen::Vector3d tcp_in_cam = cam.inverse() * tcp.translation();
    EXPECT_GT(tcp_in_cam.z(), 0.0);
    const Eigen::Vector3d cam_in_flange = flange.inverse() * cam.translation();
    EXPECT_NEAR(cam_in_flange.head<2>().norm(), 0.06, 1e-12);
    EXPECT_GT(cam_in_flange.head<2>().norm(), palm.shape.radius);
    EXPECT_NEAR(cam_in_flange.z(), palm.link_T_shape.translation().z() + palm.shape.length / 2,
                1e-12);
  }
}

// ---- the generic conformance suite ------------------------------------------------------------

TEST(Demonstrator, ModelsPassTheConformanceSuite) {
  ConformanceOptions options;
  options.seed = 11;
  options.threads = 2;
  for (const auto& m : {std::shared_ptr<const RobotModel>(loadOmniRob()),
                        std::shared_ptr<const RobotModel>(loadLwr4())}) {
    const ConformanceReport report = checkRobotModelConformance(*m, options);
    EXPECT_TRUE(report.ok()) << m->name() << " (seed " << options.seed << "):\n"
                             << report.summary();
    EXPECT_GT(report.checks, 0);
  }
}

TEST(Demonstrator, BubbleRadiiEqualTheJointByJointDefinition) {
  // RobotModel::bubbleRadii visits every shape once for all joints; the reference measures every
  // shape again for every joint (Shape::maxDistanceFromAxis). Same maxima, to the last bit, with
  // and without a part held at the tcp.
  const std::uint64_t seed = 31;
  Rng rng(seed);
  for (const auto& m : {loadOmniRob(), loadLwr4()}) {
    SCOPED_TRACE(m->name() + ", seed " + std::to_string(seed));
    AttachedObjects held;
    AttachedObject part;
    part.name = "part";
    part.link = m->tipLink();
    part.shape = Shape::box(0.12, 0.08, 0.2);
    part.link_T_object.translation() = Eigen::Vector3d(0.02, 0.0, 0.1);
    part.padding = 0.01;
    held.attach(part);
    KinematicsData data = m->makeData();
    Eigen::VectorXd q(m->numJoints()), r(m->numJoints()), expected;
    for (int trial = 0; trial < 200; ++trial) {
      for (int j = 0; j < m->numJoints(); ++j) {
        const double lo = std::max(m->lowerLimits()[j], -3.0), hi = std::min(m->upperLimits()[j], 3.0);
        q[j] = rng.uniform(lo, hi);
      }
      ASSERT_EQ(m->forwardKinematics(q, data), Status::kSuccess);
      const std::array<const AttachedObjects*, 2> sets = {nullptr, &held};
      for (const AttachedObjects* att : sets) {
        ASSERT_EQ(m->bubbleRadii(data, att, r), Status::kSuccess);
        test::referenceBubbleRadii(*m, data, att, expected);
        for (int j = 0; j < m->numJoints(); ++j) {
          EXPECT_EQ(r[j], expected[j]) << "joint " << j << ", trial " << trial;
        }
      }
    }
  }
}
