// Extrinsic calibration against the robot model: closest surface points against brute force,
// exact recovery on analytic shapes, the demonstrator's Kinect in simulation with a known
// mis-calibration, degenerate geometry and bad input.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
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

TEST(Calibration, SeededSubsetsOfThePointsAreRepeatable) {
  const KinematicTreeModel model(turntable(false));
  const Eigen::Isometry3d truth = pose({0.01, 0.0, 0.08}, Eigen::Vector3d(1, 0, 1), 95 * kDeg);
  const auto obs = sampledObservations(model, model.linkIndex("mast"), truth, {0.2, -1.0, 2.0},
                                       400, 6);
  const SensorMount guess{"mast", truth * pose({0.02, -0.02, 0.0}, {0, 1, 1}, 2 * kDeg)};
  CalibrationOptions o;
  o.stride = 1;
  o.max_points_per_observation = 150;
  const CalibrationResult a = calibrateSensorExtrinsics(model, guess, obs, o);
  const CalibrationResult b = calibrateSensorExtrinsics(model, guess, obs, o);
  o.seed = 2;
  const CalibrationResult c = calibrateSensorExtrinsics(model, guess, obs, o);
  EXPECT_EQ(a.points_used, 3u * 150u);
  EXPECT_EQ(a.inliers_per_observation, std::vector<std::size_t>(3, 150u));
  // The same seed gives the same subset and bit for bit the same estimate.
  EXPECT_EQ(a.mount_T_sensor.matrix(), b.mount_T_sensor.matrix());
  EXPECT_EQ(a.iterations, b.iterations);
  // Another subset of exact points gives the same pose up to rounding, by another path.
  EXPECT_NE(a.mount_T_sensor.matrix(), c.mount_T_sensor.matrix());
  for (const CalibrationResult* r : {&a, &c}) {
    EXPECT_EQ(r->status, Status::kSuccess) << r->message;
    EXPECT_LT(translationError(r->mount_T_sensor, truth), 1e-6);
    EXPECT_LT(rotationError(r->mount_T_sensor, truth), 1e-6);
  }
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
                                        const CalibrationOptions& options = {},
                                        bool noise_free = false) {
  sim::Scene scene = sim::loadScene(resourcePath("scenes/empty_room.yaml"));
  sim::SensorSpec kinect = sim::sensorPreset("kinect");
  kinect.id = "kinect_left";
  kinect.mount.link = "kinect_left";
  kinect.mount.mount_T_sensor = truth;
  kinect.seed = 21;
  if (noise_free) {
    kinect.noise = sim::NoiseSpec{};
    kinect.camera.quantize_disparity = false;
  }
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
              "residual %.2f mm, %zu inliers of %zu points, %d iterations, conditioning %.3g, %.3f s\n",
              dt * 1e3, dr / kDeg, r.rms_residual * 1e3, r.inliers, r.points_used, r.iterations,
              r.conditioning, c.seconds);
  EXPECT_EQ(r.status, Status::kSuccess) << r.message;
  EXPECT_LT(dt, 0.0015);
  EXPECT_LT(dr, 0.1 * kDeg);
  EXPECT_LT(r.rms_residual, 0.006);
  EXPECT_GT(r.inliers, 2000u);
  EXPECT_NEAR(r.correction_translation, 0.03, 0.003);
  EXPECT_NEAR(r.correction_rotation, 3 * kDeg, 0.1 * kDeg);
}

TEST(CalibrationSim, ASingleViewOfTheFoldedArmIsWorseThanManyViews) {
  // The arm folded back towards the platform: few points, on nearly parallel capsules. A single
  // such view constrains some directions only weakly (noise-free, its conditioning is 1e-4);
  // eight views of the arm in different configurations, the folded one among them, fix it.
  const Eigen::Isometry3d truth = kinectMisCalibration();
  const Eigen::VectorXd folded_arm = arm({0.0, 0.5, 0.0, -2.0, 0.0, 2.0, 0.0});
  const SimCalibration folded = calibrateSimulatedKinect({folded_arm}, truth);
  const SimCalibration many = calibrateSimulatedKinect(
      {arm({0.5, 0.6, 0.0, 0.9, 0.0, 0.5, 0.0}), arm({-0.6, 0.8, 0.3, 0.6, -0.5, 0.7, 1.0}),
       arm({1.0, 0.3, -0.4, 1.5, 0.8, -0.6, 0.0}), arm({-1.2, 1.0, 0.5, 0.4, 0.0, 1.0, 0.5}),
       arm({0.9, 0.9, -0.8, 1.1, 0.6, -0.4, 0.0}), arm({-0.3, 0.4, 1.0, 1.6, -1.0, 0.9, 0.0}),
       folded_arm, arm({0.2, 1.3, 0.0, 0.3, 1.2, 1.0, 0.0})},
      truth);
  const double folded_t = translationError(folded.result.mount_T_sensor, truth);
  const double folded_r = rotationError(folded.result.mount_T_sensor, truth);
  const double many_t = translationError(many.result.mount_T_sensor, truth);
  const double many_r = rotationError(many.result.mount_T_sensor, truth);
  std::printf("[ figures  ] folded arm, 1 view: %.3f mm, %.4f deg, conditioning %.3g; 8 views: "
              "%.3f mm, %.4f deg, conditioning %.3g, %.3f s\n",
              folded_t * 1e3, folded_r / kDeg, folded.result.conditioning, many_t * 1e3,
              many_r / kDeg, many.result.conditioning, many.seconds);
  EXPECT_TRUE(succeeded(folded.result.status)) << folded.result.message;
  EXPECT_GT(folded_t, 3.0 * many_t);
  EXPECT_GT(folded_r, 3.0 * many_r);
  EXPECT_LT(folded.result.conditioning, many.result.conditioning);
  EXPECT_EQ(many.result.status, Status::kSuccess) << many.result.message;
  EXPECT_LT(many_t, 0.002);
  EXPECT_LT(many_r, 0.15 * kDeg);
  EXPECT_LT(many.result.rms_residual, 0.006);
}

TEST(CalibrationSim, TheStraightArmAloneIsDegenerate) {
  // Arm straight up and noise-free: every visible shape is coaxial, so the rotation about the
  // arm's axis is unobservable; it is reported, and the rest is exact.
  const Eigen::Isometry3d truth = kinectMisCalibration();
  CalibrationOptions o;
  o.stride = 2;
  const SimCalibration c = calibrateSimulatedKinect({arm({0, 0, 0, 0, 0, 0, 0})}, truth, o, true);
  EXPECT_EQ(c.result.status, Status::kApproximate);
  EXPECT_NE(c.result.message.find("degenerate"), std::string::npos) << c.result.message;
  EXPECT_LT(c.result.conditioning, 1e-6);
  EXPECT_LT(c.result.rms_residual, 1e-5);
  // Noise-free data with a well-posed set of views: exact.
  const SimCalibration good = calibrateSimulatedKinect(
      {arm({0.0, -0.5, 0.0, 1.2, 0.0, -0.8, 0.0}), arm({1.0, 0.3, -0.4, 1.5, 0.8, -0.6, 0.0})},
      truth, o, true);
  EXPECT_EQ(good.result.status, Status::kSuccess) << good.result.message;
  EXPECT_LT(translationError(good.result.mount_T_sensor, truth), 1e-5);
  EXPECT_LT(rotationError(good.result.mount_T_sensor, truth), 1e-5);
  EXPECT_LT(good.result.rms_residual, 1e-5);
}

// ---- bad input --------------------------------------------------------------------------------

namespace {
std::vector<CalibrationObservation> goodObservations(const KinematicTreeModel& model,
                                                     const Eigen::Isometry3d& truth) {
  return sampledObservations(model, model.linkIndex("mast"), truth, {0.0, 1.0, -1.2}, 300, 2);
}
}  // namespace

TEST(CalibrationBadInput, MalformedFramesConfigurationsAndOptionsThrowNamingTheValue) {
  const KinematicTreeModel model(turntable(false));
  const Eigen::Isometry3d truth = pose({0.0, 0.0, 0.1}, {0, 1, 0}, 100 * kDeg);
  const SensorMount guess{"mast", truth};
  auto obs = goodObservations(model, truth);

  EXPECT_THROW_WITH(calibrateSensorExtrinsics(model, guess, {}), InvalidArgumentError,
                    "no observations");
  EXPECT_THROW_WITH(calibrateSensorExtrinsics(model, SensorMount{"camera_mast", truth}, obs),
                    UnknownNameError, "camera_mast");
  SensorMount bad_guess = guess;
  bad_guess.mount_T_sensor.matrix()(0, 3) = std::nan("");
  EXPECT_THROW_WITH(calibrateSensorExtrinsics(model, bad_guess, obs), InvalidArgumentError,
                    "initial mount_T_sensor");

  auto wrong_size = obs;
  wrong_size[1].q = Eigen::VectorXd::Zero(3);
  EXPECT_THROW_WITH(calibrateSensorExtrinsics(model, guess, wrong_size), InvalidArgumentError,
                    "observation 1", "3 entries", "1 joints");
  auto nan_q = obs;
  nan_q[2].q[0] = std::nan("");
  EXPECT_THROW_WITH(calibrateSensorExtrinsics(model, guess, nan_q), InvalidArgumentError,
                    "observation 2", "joint 'turn'", "nan");

  auto empty_cloud = obs;
  std::get<PointCloud>(empty_cloud[0].frame).points.clear();
  EXPECT_THROW_WITH(calibrateSensorExtrinsics(model, guess, empty_cloud), InvalidArgumentError,
                    "observation 0", "empty");
  DepthImage image;
  image.intrinsics = CameraIntrinsics{500, 500, 31.5, 23.5, 64, 48};
  image.range_min = 0.5;
  image.range_max = 4.0;
  image.depth.assign(64 * 47, 1.0f);  // one row short
  auto wrong_image = obs;
  wrong_image[1].frame = image;
  EXPECT_THROW_WITH(calibrateSensorExtrinsics(model, guess, wrong_image), InvalidArgumentError,
                    "observation 1", "size differs");
  image.depth.clear();
  image.intrinsics.width = 0;
  wrong_image[1].frame = image;
  EXPECT_THROW_WITH(calibrateSensorExtrinsics(model, guess, wrong_image), InvalidArgumentError,
                    "observation 1", "empty");

  const auto expectOptionError = [&](auto set, const char* fragment) {
    CalibrationOptions o;
    set(o);
    EXPECT_THROW_WITH(calibrateSensorExtrinsics(model, guess, obs, o), InvalidArgumentError,
                      fragment);
  };
  expectOptionError([](CalibrationOptions& o) { o.stride = 0; }, "stride = 0");
  expectOptionError([](CalibrationOptions& o) { o.initial_gate = -0.1; }, "initial_gate = -0.1");
  expectOptionError([](CalibrationOptions& o) { o.final_gate = 0.5; }, "final_gate = 0.5");
  expectOptionError([](CalibrationOptions& o) { o.gate_shrink = 0.0; }, "gate_shrink = 0");
  expectOptionError([](CalibrationOptions& o) { o.robust_scale = std::nan(""); },
                    "robust_scale = nan");
  expectOptionError([](CalibrationOptions& o) { o.max_iterations = 0; }, "max_iterations = 0");
  expectOptionError([](CalibrationOptions& o) { o.translation_tolerance = -1; },
                    "translation_tolerance = -1");
  expectOptionError([](CalibrationOptions& o) { o.max_step_rotation = 0; },
                    "max_step_rotation = 0");
  expectOptionError([](CalibrationOptions& o) { o.min_inliers = 2; }, "min_inliers = 2");
  expectOptionError([](CalibrationOptions& o) { o.degeneracy_threshold = 1.0; },
                    "degeneracy_threshold = 1");
}

TEST(CalibrationBadInput, NoUsablePointsGiveNoSolutionAndKeepTheGuess) {
  const KinematicTreeModel model(turntable(false));
  const Eigen::Isometry3d truth = pose({0.0, 0.0, 0.1}, {0, 1, 0}, 100 * kDeg);
  const SensorMount guess{"mast", truth * pose({0.01, 0, 0}, {0, 0, 1}, 1 * kDeg)};
  // A depth image of NaN, zero, infinite and out-of-range depths only.
  DepthImage image;
  image.intrinsics = CameraIntrinsics{500, 500, 31.5, 23.5, 64, 48};
  image.range_min = 0.5;
  image.range_max = 4.0;
  image.depth.assign(64 * 48, std::numeric_limits<float>::quiet_NaN());
  for (std::size_t i = 0; i < image.depth.size(); i += 3) image.depth[i] = 0.0f;
  for (std::size_t i = 1; i < image.depth.size(); i += 3) {
    image.depth[i] = (i % 2 == 0) ? std::numeric_limits<float>::infinity() : 0.2f;
  }
  CalibrationObservation ob;
  ob.frame = image;
  ob.q = Eigen::VectorXd::Zero(1);
  CalibrationResult r = calibrateSensorExtrinsics(model, guess, {ob});
  EXPECT_EQ(r.status, Status::kNoSolution);
  EXPECT_NE(r.message.find("too few inliers: 0"), std::string::npos) << r.message;
  EXPECT_EQ(r.points_used, 0u);
  EXPECT_LT(maxAbsDiff(r.mount_T_sensor.matrix(), guess.mount_T_sensor.matrix()), 1e-15);
  EXPECT_TRUE(std::isnan(r.rms_residual));

  // Points that are all far from the robot (a wall 3 m away): none are candidates.
  PointCloud wall;
  for (int i = 0; i < 500; ++i) wall.points.emplace_back(0.001f * i - 0.25f, 0.1f, 3.0f);
  ob.frame = wall;
  r = calibrateSensorExtrinsics(model, guess, {ob});
  EXPECT_EQ(r.status, Status::kNoSolution);
  EXPECT_EQ(r.inliers, 0u);
  EXPECT_LT(maxAbsDiff(r.mount_T_sensor.matrix(), guess.mount_T_sensor.matrix()), 1e-15);

  // Fewer robot points than min_inliers.
  auto few = sampledObservations(model, model.linkIndex("mast"), truth, {0.4}, 20, 9);
  r = calibrateSensorExtrinsics(model, guess, few);  // 60 points, every 4th used: 15 < 100
  EXPECT_EQ(r.status, Status::kNoSolution);
  EXPECT_EQ(r.points_used, 15u);
  EXPECT_NE(r.message.find("minimum 100"), std::string::npos) << r.message;
}
