// Extrinsic calibration against the robot model: closest surface points against brute force,
// exact recovery on analytic shapes, the demonstrator's Kinect in simulation with a known
// mis-calibration, degenerate geometry and bad input.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include "common/test_helpers.hpp"
#include "safemanip/core/error.hpp"
#include "safemanip/core/kinematic_tree.hpp"
#include "safemanip/core/random.hpp"
#include "safemanip/core/resources.hpp"
#include "safemanip/monitoring/calibration.hpp"
#include "safemanip/sim/scene.hpp"
#include "safemanip/sim/sim_world.hpp"

using namespace safemanip;
using Kind = KinematicTreeDescription::JointKind;

namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Isometry3d pose(const Eigen::Vector3d& t, const Eigen::Vector3d& axis, double angle) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  T.translation() = t;
  return T;
}

double rotationError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

double translationError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm();
}

/// A box as a closed 12-triangle mesh, counter-clockwise seen from outside.
std::shared_ptr<const Mesh> boxMesh(const Eigen::Vector3d& size) {
  auto m = std::make_shared<Mesh>();
  const Eigen::Vector3d h = 0.5 * size;
  for (int i = 0; i < 8; ++i) {
    m->vertices.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                             (i & 4) ? h.z() : -h.z());
  }
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m->triangles.emplace_back(q[0], q[1], q[2]);
    m->triangles.emplace_back(q[0], q[2], q[3]);
  }
  m->convex = true;
  return m;
}

/// A random point on the surface of a shape, in the shape frame (uniform by area for boxes,
/// cylinders and meshes; uniform on spheres and capsules by their parts' areas).
Eigen::Vector3d sampleSurface(const Shape& s, Rng& rng) {
  switch (s.type) {
    case ShapeType::kSphere: {
      Eigen::Vector3d d(rng.normal(), rng.normal(), rng.normal());
      return s.radius * d.normalized();
    }
    case ShapeType::kCapsule: {
      const double side = 2.0 * M_PI * s.radius * s.length;
      const double caps = 4.0 * M_PI * s.radius * s.radius;
      if (rng.uniform01() * (side + caps) < side) {
        const double a = rng.uniform(0.0, 2.0 * M_PI);
        return {s.radius * std::cos(a), s.radius * std::sin(a),
                rng.uniform(-0.5 * s.length, 0.5 * s.length)};
      }
      Eigen::Vector3d d = Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()).normalized();
      return s.radius * d + Eigen::Vector3d(0, 0, d.z() >= 0 ? 0.5 * s.length : -0.5 * s.length);
    }
    case ShapeType::kBox: {
      const Eigen::Vector3d e = s.box_size;
      const double areas[3] = {e.y() * e.z(), e.x() * e.z(), e.x() * e.y()};
      double pick = rng.uniform01() * (areas[0] + areas[1] + areas[2]);
      int axis = 0;
      while (axis < 2 && pick >= areas[axis]) pick -= areas[axis++];
      Eigen::Vector3d p(rng.uniform(-0.5, 0.5) * e.x(), rng.uniform(-0.5, 0.5) * e.y(),
                        rng.uniform(-0.5, 0.5) * e.z());
      p[axis] = (rng.uniform01() < 0.5 ? -0.5 : 0.5) * e[axis];
      return p;
    }
    case ShapeType::kCylinder: {
      const double side = 2.0 * M_PI * s.radius * s.length;
      const double caps = 2.0 * M_PI * s.radius * s.radius;
      const double a = rng.uniform(0.0, 2.0 * M_PI);
      if (rng.uniform01() * (side + caps) < side) {
        return {s.radius * std::cos(a), s.radius * std::sin(a),
                rng.uniform(-0.5 * s.length, 0.5 * s.length)};
      }
      const double r = s.radius * std::sqrt(rng.uniform01());
      return {r * std::cos(a), r * std::sin(a),
              rng.uniform01() < 0.5 ? -0.5 * s.length : 0.5 * s.length};
    }
    case ShapeType::kMesh: {
      const Mesh& m = *s.mesh;
      const auto& t = m.triangles[rng.index(m.triangles.size())];
      double u = rng.uniform01(), v = rng.uniform01();
      if (u + v > 1.0) {
        u = 1.0 - u;
        v = 1.0 - v;
      }
      const Eigen::Vector3d& a = m.vertices[static_cast<std::size_t>(t[0])];
      return a + u * (m.vertices[static_cast<std::size_t>(t[1])] - a) +
             v * (m.vertices[static_cast<std::size_t>(t[2])] - a);
    }
  }
  return Eigen::Vector3d::Zero();
}

/// Analytic inside test (the solid, not the surface) of the shapes sampled above.
bool inside(const Shape& s, const Eigen::Vector3d& p) {
  switch (s.type) {
    case ShapeType::kSphere: return p.norm() < s.radius;
    case ShapeType::kCapsule: {
      const double z = std::clamp(p.z(), -0.5 * s.length, 0.5 * s.length);
      return (p - Eigen::Vector3d(0, 0, z)).norm() < s.radius;
    }
    case ShapeType::kBox:
      return (p.cwiseAbs().array() < 0.5 * s.box_size.array()).all();
    case ShapeType::kCylinder:
      return std::hypot(p.x(), p.y()) < s.radius && std::abs(p.z()) < 0.5 * s.length;
    case ShapeType::kMesh: {
      // Only the convex box meshes of these tests: inside every face plane.
      for (const auto& t : s.mesh->triangles) {
        const Eigen::Vector3d& a = s.mesh->vertices[static_cast<std::size_t>(t[0])];
        const Eigen::Vector3d n = (s.mesh->vertices[static_cast<std::size_t>(t[1])] - a)
                                      .cross(s.mesh->vertices[static_cast<std::size_t>(t[2])] - a);
        if (n.dot(p - a) >= 0.0) return false;
      }
      return true;
    }
  }
  return false;
}

// A fixed platform (box) with a turntable arm (cylinder) and a camera mast link: every kind of
// surface the registration uses. The mast link carries no geometry.
KinematicTreeDescription turntable(bool mesh_platform) {
  KinematicTreeDescription d;
  d.name = "turntable";
  d.source = "turntable";
  KinematicTreeDescription::Link base;
  base.name = "base";
  CollisionGeometry platform;
  platform.shape = mesh_platform ? Shape::fromMesh(boxMesh({0.5, 0.36, 0.2}))
                                 : Shape::box(0.5, 0.36, 0.2);
  platform.link_T_shape.translation() = Eigen::Vector3d(0.0, 0.0, 0.1);
  base.collision.push_back(platform);
  d.links.push_back(base);
  KinematicTreeDescription::Link arm;
  arm.name = "arm";
  arm.parent = "base";
  arm.joint_name = "turn";
  arm.joint = Kind::kRevolute;
  arm.parent_T_joint.translation() = Eigen::Vector3d(0.1, 0.0, 0.2);
  arm.axis = Eigen::Vector3d::UnitZ();
  arm.lower = -3.0;
  arm.upper = 3.0;
  arm.max_velocity = 1.0;
  arm.max_acceleration = 1.0;
  CollisionGeometry tube;
  tube.shape = Shape::cylinder(0.05, 0.4);
  tube.link_T_shape = pose({0.22, 0.0, 0.12}, Eigen::Vector3d::UnitY(), 70 * kDeg);
  arm.collision.push_back(tube);
  CollisionGeometry knob;
  knob.shape = Shape::capsule(0.03, 0.1);
  knob.link_T_shape.translation() = Eigen::Vector3d(0.0, 0.0, 0.05);
  arm.collision.push_back(knob);
  d.links.push_back(arm);
  KinematicTreeDescription::Link mast;
  mast.name = "mast";
  mast.parent = "base";
  mast.joint_name = "mast_joint";
  mast.joint = Kind::kFixed;
  mast.parent_T_joint = pose({-0.6, 0.1, 0.9}, Eigen::Vector3d::UnitY(), 30 * kDeg);
  d.links.push_back(mast);
  return d;
}

/// Point clouds of points sampled on every robot shape at each configuration, in the frame of
/// a sensor at mount_T_sensor on link `mount`.
std::vector<CalibrationObservation> sampledObservations(
    const RobotModel& model, int mount, const Eigen::Isometry3d& mount_T_sensor,
    const std::vector<double>& turns, int points_per_shape, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<CalibrationObservation> out;
  KinematicsData data = model.makeData();
  for (const double q : turns) {
    CalibrationObservation ob;
    ob.q = Eigen::VectorXd::Constant(model.numJoints(), q);
    EXPECT_EQ(model.forwardKinematics(ob.q, data), Status::kSuccess);
    const Eigen::Isometry3d sensor_T_world =
        (data.world_T_link[static_cast<std::size_t>(mount)] * mount_T_sensor).inverse();
    PointCloud cloud;
    cloud.header.sensor_id = "test_sensor";
    for (int l = 0; l < model.numLinks(); ++l) {
      for (const CollisionGeometry& g : model.links()[static_cast<std::size_t>(l)].collision) {
        const Eigen::Isometry3d world_T_shape =
            data.world_T_link[static_cast<std::size_t>(l)] * g.link_T_shape;
        for (int i = 0; i < points_per_shape; ++i) {
          const Eigen::Vector3d w = world_T_shape * sampleSurface(g.shape, rng);
          cloud.points.push_back((sensor_T_world * w).cast<float>());
        }
      }
    }
    ob.frame = cloud;
    out.push_back(std::move(ob));
  }
  return out;
}

}  // namespace

// ---- closest surface points -----------------------------------------------------------------

TEST(CalibrationSurface, ClosestPointsMatchDenseSamplingForEveryShapeType) {
  const std::uint64_t seed = 11;
  Rng rng(seed);
  const std::vector<Shape> shapes = {Shape::sphere(0.2), Shape::box(0.3, 0.2, 0.1),
                                     Shape::cylinder(0.1, 0.3), Shape::capsule(0.08, 0.25),
                                     Shape::fromMesh(boxMesh({0.25, 0.15, 0.3}))};
  constexpr int kSamples = 60000;
  for (const Shape& s : shapes) {
    std::vector<Eigen::Vector3d> surface(kSamples);
    for (auto& p : surface) p = sampleSurface(s, rng);
    for (int i = 0; i < 150; ++i) {
      const Eigen::Vector3d p(rng.uniform(-0.35, 0.35), rng.uniform(-0.35, 0.35),
                              rng.uniform(-0.35, 0.35));
      const SurfacePoint sp = closestSurfacePoint(s, p);
      double brute = std::numeric_limits<double>::infinity();
      for (const auto& q : surface) brute = std::min(brute, (q - p).norm());
      // The closest sample lies at most a sampling gap beyond the true closest point.
      EXPECT_LE(std::abs(sp.signed_distance), brute + 1e-12)
          << toString(s.type) << " seed " << seed << " point " << p.transpose();
      EXPECT_NEAR(std::abs(sp.signed_distance), brute, 6e-3)
          << toString(s.type) << " seed " << seed << " point " << p.transpose();
      EXPECT_EQ(sp.signed_distance < 0.0, inside(s, p))
          << toString(s.type) << " seed " << seed << " point " << p.transpose();
      // The returned point is on the surface, at the reported distance along the normal.
      EXPECT_NEAR((p - sp.point).norm(), std::abs(sp.signed_distance), 1e-12);
      EXPECT_NEAR(sp.normal.norm(), 1.0, 1e-12);
      EXPECT_NEAR(sp.normal.dot(p - sp.point), sp.signed_distance, 1e-12);
      EXPECT_NEAR(std::abs(closestSurfacePoint(s, sp.point).signed_distance), 0.0, 1e-12)
          << toString(s.type);
    }
  }
}

TEST(CalibrationSurface, HandComputedBoxCylinderCapsuleCases) {
  // Box 0.4 x 0.2 x 0.1: a point 0.1 above the top face; inside, nearest the +y face; beyond a
  // corner at (0.3, 0.2, 0.05) + (0.1, 0.1, 0) -> distance sqrt(0.02).
  const Shape box = Shape::box(0.4, 0.2, 0.1);
  SurfacePoint s = closestSurfacePoint(box, {0.05, 0.0, 0.15});
  EXPECT_NEAR(s.signed_distance, 0.1, 1e-15);
  EXPECT_LT(maxAbsDiff(s.normal, Eigen::Vector3d(0, 0, 1)), 1e-15);
  s = closestSurfacePoint(box, {0.0, 0.09, 0.0});
  EXPECT_NEAR(s.signed_distance, -0.01, 1e-15);
  EXPECT_LT(maxAbsDiff(s.point, Eigen::Vector3d(0, 0.1, 0)), 1e-15);
  s = closestSurfacePoint(box, {0.3, 0.2, 0.0});
  EXPECT_NEAR(s.signed_distance, std::sqrt(0.02), 1e-15);
  // Cylinder r 0.1, length 0.4: beyond the rim at (0.2, 0, 0.3): (0.1, 0, 0.1) from the rim.
  const Shape cyl = Shape::cylinder(0.1, 0.4);
  s = closestSurfacePoint(cyl, {0.2, 0.0, 0.3});
  EXPECT_NEAR(s.signed_distance, std::sqrt(0.02), 1e-15);
  EXPECT_LT(maxAbsDiff(s.point, Eigen::Vector3d(0.1, 0, 0.2)), 1e-15);
  s = closestSurfacePoint(cyl, {0.0, 0.05, 0.19});  // inside, cap nearer (0.01) than side (0.05)
  EXPECT_NEAR(s.signed_distance, -0.01, 1e-15);
  // Capsule r 0.05, length 0.2: a point 0.3 above the centre is 0.3 - 0.1 - 0.05 = 0.15 away.
  s = closestSurfacePoint(Shape::capsule(0.05, 0.2), {0.0, 0.0, 0.3});
  EXPECT_NEAR(s.signed_distance, 0.15, 1e-15);
}

// ---- analytic registration ------------------------------------------------------------------

TEST(Calibration, RecoversThePoseExactlyFromNoiseFreePointsOnBoxCylinderAndCapsule) {
  for (const bool mesh : {false, true}) {
    const KinematicTreeModel model(turntable(mesh));
    const int mount = model.linkIndex("mast");
    const Eigen::Isometry3d truth =
        pose({0.03, -0.05, 0.12}, Eigen::Vector3d(1, 2, -1), 100 * kDeg);
    const auto obs = sampledObservations(model, mount, truth, {0.0, 1.1, -1.4, 2.5}, 600, 5);
    // Initial guess 5 cm and 5 deg off.
    SensorMount guess{"mast", truth * pose(Eigen::Vector3d(0.03, -0.03, 0.028), Eigen::Vector3d(
                                               -1, 1, 2), 5 * kDeg)};
    ASSERT_NEAR(translationError(guess.mount_T_sensor, truth), 0.05, 0.002);
    ASSERT_NEAR(rotationError(guess.mount_T_sensor, truth), 5 * kDeg, 1e-12);
    const CalibrationResult r = calibrateSensorExtrinsics(model, guess, obs);
    SCOPED_TRACE(mesh ? "mesh platform" : "box platform");
    EXPECT_EQ(r.status, Status::kSuccess) << r.message;
    EXPECT_TRUE(r.message.empty()) << r.message;
    EXPECT_LT(translationError(r.mount_T_sensor, truth), 1e-6);
    EXPECT_LT(rotationError(r.mount_T_sensor, truth), 1e-6);
    EXPECT_LT(r.rms_residual, 1e-6);  // float point clouds: rounding of about 1e-7 m
    // Every 4th point of each cloud (the default stride), all of them inliers.
    EXPECT_EQ(r.points_used, 4u * 3u * 600u / 4u);
    EXPECT_EQ(r.inliers, r.points_used);
    ASSERT_EQ(r.inliers_per_observation.size(), 4u);
    EXPECT_EQ(r.inliers_per_observation[2], 3u * 600u / 4u);
    EXPECT_NEAR(r.correction_translation,
                translationError(guess.mount_T_sensor, r.mount_T_sensor), 1e-12);
    EXPECT_NEAR(r.correction_rotation, 5 * kDeg, 1e-6);
    EXPECT_GT(r.iterations, 2);
    EXPECT_GT(r.conditioning, 1e-4);
  }
}

TEST(Calibration, OutliersOffTheRobotAndNaNPointsAreIgnored) {
  const KinematicTreeModel model(turntable(false));
  const int mount = model.linkIndex("mast");
  const Eigen::Isometry3d truth = pose({0.0, 0.02, 0.05}, Eigen::Vector3d(0, 1, 0), 120 * kDeg);
  auto obs = sampledObservations(model, mount, truth, {0.3, -0.9, 1.8}, 500, 8);
  // A floor 0.5 m below the platform and a wall 1 m in front of it (in the sensor frame), and
  // NaN points: none may count.
  KinematicsData data = model.makeData();
  Rng rng(3);
  for (auto& ob : obs) {
    ASSERT_EQ(model.forwardKinematics(ob.q, data), Status::kSuccess);
    const Eigen::Isometry3d sensor_T_world = (data.world_T_link[mount] * truth).inverse();
    auto& cloud = std::get<PointCloud>(ob.frame);
    for (int i = 0; i < 1500; ++i) {
      const Eigen::Vector3d floor(rng.uniform(-1, 2), rng.uniform(-1, 1), -0.5);
      const Eigen::Vector3d wall(1.5, rng.uniform(-1, 1), rng.uniform(-0.5, 1.5));
      cloud.points.push_back((sensor_T_world * floor).cast<float>());
      cloud.points.push_back((sensor_T_world * wall).cast<float>());
    }
    cloud.points.emplace_back(std::nanf(""), 0.0f, 1.0f);
  }
  const SensorMount guess{"mast", truth * pose({0.02, 0.01, -0.02}, {1, 1, 0}, 3 * kDeg)};
  CalibrationOptions o;
  o.loss = CalibrationLoss::kCauchy;
  o.stride = 1;
  const CalibrationResult r = calibrateSensorExtrinsics(model, guess, obs, o);
  EXPECT_EQ(r.status, Status::kSuccess) << r.message;
  EXPECT_LT(translationError(r.mount_T_sensor, truth), 1e-6);
  EXPECT_LT(rotationError(r.mount_T_sensor, truth), 1e-6);
  EXPECT_EQ(r.inliers, 3u * 3u * 500u);  // exactly the robot's points
  EXPECT_LT(r.rms_residual, 1e-6);
}

TEST(Calibration, ASphereAloneIsFlaggedDegenerateAndItsCentreStillFound) {
  // Rotations about a sphere's centre do not move its surface: three directions unconstrained.
  KinematicTreeDescription d;
  d.name = "ball";
  KinematicTreeDescription::Link base;
  base.name = "base";
  CollisionGeometry g;
  g.shape = Shape::sphere(0.15);
  g.link_T_shape.translation() = Eigen::Vector3d(0.4, 0.1, 0.3);
  base.collision.push_back(g);
  d.links.push_back(base);
  const KinematicTreeModel model(d);
  const Eigen::Isometry3d truth = pose({-0.5, 0.0, 1.0}, {0, 1, 0}, 90 * kDeg);
  const auto obs = sampledObservations(model, 0, truth, {0.0}, 2000, 4);
  const SensorMount guess{"", truth * pose({0.03, 0.0, -0.03}, {0, 0, 1}, 4 * kDeg)};
  const CalibrationResult r = calibrateSensorExtrinsics(model, guess, obs);
  EXPECT_EQ(r.status, Status::kApproximate);
  EXPECT_NE(r.message.find("degenerate"), std::string::npos) << r.message;
  EXPECT_LT(r.conditioning, 1e-6);
  // The sphere's centre is where the sensor saw it: the estimate maps the centre exactly.
  const Eigen::Vector3d c = g.link_T_shape.translation();
  EXPECT_LT(((r.mount_T_sensor.inverse() * c) - (truth.inverse() * c)).norm(), 1e-6);
  EXPECT_LT(r.rms_residual, 1e-6);
}

// ---- the demonstrator in simulation ---------------------------------------------------------

namespace {

struct SimCalibration {
  CalibrationResult result;
  Eigen::Isometry3d truth;
  double seconds = 0.0;
};

/// The demonstrator in the empty room with one Kinect on link kinect_left, mounted off its
/// nominal (URDF) pose by `truth`; calibrated from the nominal pose (the identity).
SimCalibration calibrateSimulatedKinect(const std::vector<Eigen::VectorXd>& arm_configurations,
                                        const Eigen::Isometry3d& truth,
                                        const CalibrationOptions& options = {}) {
  sim::Scene scene = sim::loadScene(resourcePath("scenes/empty_room.yaml"));
  sim::SensorSpec kinect = sim::sensorPreset("kinect");
  kinect.id = "kinect_left";
  kinect.mount.link = "kinect_left";
  kinect.mount.mount_T_sensor = truth;
  kinect.seed = 21;
  scene.sensors = {kinect};
  sim::SimWorld world(scene);
  const RobotModel& model = world.model();
  std::vector<Eigen::VectorXd> qs;
  for (const Eigen::VectorXd& arm : arm_configurations) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(model.numJoints());
    q.tail(7) = arm;  // the planar base (x, y, yaw) at the origin
    qs.push_back(q);
  }
  const std::vector<sim::LabelledFrame> frames = world.renderForConfigurations("kinect_left", qs);
  std::vector<CalibrationObservation> obs;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    CalibrationObservation ob;
    ob.frame = frames[i].frame;
    ob.q = qs[i];
    obs.push_back(std::move(ob));
  }
  SimCalibration out;
  out.truth = truth;
  const auto t0 = std::chrono::steady_clock::now();
  out.result = calibrateSensorExtrinsics(model, SensorMount{"kinect_left", Eigen::Isometry3d::Identity()}, obs, options);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

Eigen::VectorXd arm(std::initializer_list<double> v) {
  Eigen::VectorXd q(7);
  int i = 0;
  for (const double x : v) q[i++] = x;
  return q;
}

// 3 cm and 3 deg off the nominal mount.
Eigen::Isometry3d kinectMisCalibration() {
  return pose(Eigen::Vector3d(0.02, -0.015, 0.0166), Eigen::Vector3d(0.3, -1.0, 0.5), 3 * kDeg);
}

}  // namespace

TEST(CalibrationSim, DemonstratorKinectRecoversAKnownMisCalibration) {
  const Eigen::Isometry3d truth = kinectMisCalibration();
  ASSERT_NEAR(truth.translation().norm(), 0.03, 2e-4);
  const SimCalibration c = calibrateSimulatedKinect(
      {arm({0.0, -0.5, 0.0, 1.2, 0.0, -0.8, 0.0}), arm({0.5, 0.6, 0.0, 0.9, 0.0, 0.5, 0.0}),
       arm({-0.6, 0.8, 0.3, 0.6, -0.5, 0.7, 1.0}), arm({1.0, 0.3, -0.4, 1.5, 0.8, -0.6, 0.0}),
       arm({-1.2, 1.0, 0.5, 0.4, 0.0, 1.0, 0.5})},
      truth);
  const CalibrationResult& r = c.result;
  const double dt = translationError(r.mount_T_sensor, truth);
  const double dr = rotationError(r.mount_T_sensor, truth);
  std::printf("[ figures  ] 5 configurations: translation error %.3f mm, rotation error %.4f deg, "
              "residual %.2f mm, %zu inliers of %zu points, %d iterations, %.2f s\n",
              dt * 1e3, dr / kDeg, r.rms_residual * 1e3, r.inliers, r.points_used, r.iterations,
              c.seconds);
  EXPECT_EQ(r.status, Status::kSuccess) << r.message;
  EXPECT_LT(dt, 0.002);
  EXPECT_LT(dr, 0.1 * kDeg);
  EXPECT_LT(r.rms_residual, 0.006);
  EXPECT_GT(r.inliers, 2000u);
  EXPECT_NEAR(r.correction_translation, 0.03, 0.003);
  EXPECT_NEAR(r.correction_rotation, 3 * kDeg, 0.1 * kDeg);
}
