#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/sim_monitoring.hpp"
#include "common/test_helpers.hpp"
#include "safemanip/core/error.hpp"
#include "safemanip/core/resources.hpp"
#include "safemanip/monitoring/workspace_monitor.hpp"
#include "safemanip/sim/scene.hpp"
#include "safemanip/sim/sim_world.hpp"

namespace safemanip {
namespace {

using testing::feed;
using testing::monitoredSensorsFor;

const std::vector<std::string> kPaperSensors = {"laser_front", "laser_rear", "kinect_left",
                                                "kinect_right"};
constexpr double kDt = 1.0 / 150.0;

struct Fixture {
  sim::Scene scene = sim::loadScene(resourcePath("scenes/use_case.yaml"));
  std::unique_ptr<sim::SimWorld> world;
  std::unique_ptr<WorkspaceMonitor> monitor;
  Eigen::VectorXd zero;

  explicit Fixture(const WorkspaceMonitorOptions& options = {},
                   const std::vector<std::string>& ids = kPaperSensors) {
    world = std::make_unique<sim::SimWorld>(scene);
    monitor = std::make_unique<WorkspaceMonitor>(world->robot().modelPtr(),
                                                 monitoredSensorsFor(scene, ids), options);
    zero = Eigen::VectorXd::Zero(world->model().numJoints());
  }
  int run(int steps) { return feed(*world, *monitor, kDt, steps, zero); }
};

// The world-frame occupancy (1 = a true obstacle intersects the cube) of the snapshot's voxels,
// for a base yaw that is a multiple of pi / 2 and a grid-aligned base position, where every
// base-frame voxel is exactly a world-frame voxel.
std::vector<std::uint8_t> trueOccupancyInBaseGrid(const sim::SimWorld& world,
                                                  const MonitorSnapshot& snap) {
  const VoxelGridSpec& g = snap.model->grid();
  const Eigen::Vector3d a = snap.world_T_base * g.origin;
  const Eigen::Vector3d b = snap.world_T_base * g.maxCorner();
  const Eigen::Vector3d lo = a.cwiseMin(b);
  const Eigen::Vector3d extent = a.cwiseMax(b) - lo;
  const Eigen::Vector3i size = (extent / g.resolution).array().round().cast<int>();
  const std::vector<std::uint8_t> world_occ = world.occupancy(lo, g.resolution, size);
  std::vector<std::uint8_t> out(g.numVoxels(), 0);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const Eigen::Vector3d c = snap.world_T_base * snap.model->voxelCenter(snap.model->voxelIndex(i));
    const Eigen::Vector3i w = ((c - lo) / g.resolution).array().floor().cast<int>();
    if ((w.array() < 0).any() || (w.array() >= size.array()).any()) continue;
    out[i] = world_occ[static_cast<std::size_t>(w.x()) +
                       static_cast<std::size_t>(size.x()) *
                           (static_cast<std::size_t>(w.y()) +
                            static_cast<std::size_t>(size.y()) * static_cast<std::size_t>(w.z()))];
  }
  return out;
}

TEST(WorkspaceMonitor, FusesThePaperSensorsOfTheUseCaseScene) {
  Fixture f;
  EXPECT_GT(f.run(30), 8);  // 0.2 s: 5 scans per laser and 6 frames per Kinect
  MonitorSnapshot snap;
  ASSERT_EQ(f.monitor->update(snap), Status::kSuccess);
  ASSERT_TRUE(snap.model);
  ASSERT_EQ(snap.sensors.size(), 4U);
  for (const SensorHealth& h : snap.sensors) {
    EXPECT_TRUE(h.used) << h.id;
    EXPECT_FALSE(h.stale) << h.id;
    EXPECT_FALSE(h.corrupt) << h.id;
    EXPECT_GT(h.stats.rays, 500U) << h.id;
  }
  // The fusion time is the newest frame's, and the grid frame is the base at that time.
  double newest = 0.0;
  for (const SensorHealth& h : snap.sensors) newest = std::max(newest, h.stamp);
  EXPECT_DOUBLE_EQ(snap.stamp, newest);
  EXPECT_DOUBLE_EQ(snap.model->stamp(), newest);
  const Eigen::Isometry3d expected = worldTBase(f.world->model(), f.world->robot().position());
  EXPECT_LT(maxAbsDiff(snap.world_T_base.matrix(), expected.matrix()), 1e-9);  // the robot stands

  // Something is seen free, something occupied; the robot's own voxels are flagged.
  EXPECT_GT(snap.model->count(VoxelLabel::kFree), 10000U);
  EXPECT_GT(snap.model->count(VoxelLabel::kOccupied), 50U);
  EXPECT_GT(snap.model->countRobot(), 100U);
  EXPECT_GT(snap.unknown_fraction, 0.0);
  EXPECT_LT(snap.unknown_fraction, 1.0);
  EXPECT_LE(snap.robot_shadow_fraction, snap.unknown_fraction);

  // Conservative: no voxel that a true obstacle intersects is free.
  const std::vector<std::uint8_t> occ = trueOccupancyInBaseGrid(*f.world, snap);
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < occ.size(); ++i) {
    if (occ[i] != 0 && snap.model->label(i) == VoxelLabel::kFree) ++wrong;
  }
  EXPECT_EQ(wrong, 0U);
}

TEST(WorkspaceMonitor, DistanceIsBelowTheTrueDistancePlusOneVoxelDiagonal) {
  Fixture f;
  f.run(30);
  MonitorSnapshot snap;
  ASSERT_EQ(f.monitor->update(snap), Status::kSuccess);
  MonitorDistance d;
  ASSERT_EQ(f.monitor->distance(snap, d), Status::kSuccess);
  EXPECT_EQ(d.sequence, snap.sequence);
  const sim::GroundTruth truth = f.world->truth();
  double true_min = truth.min_person_distance;
  for (const auto& b : truth.bodies) true_min = std::min(true_min, b.robot_distance);
  // The floor lies below the monitored volume (which starts 5 cm above it): not an obstacle.
  for (const auto& o : truth.objects) {
    if (o.name != "floor") true_min = std::min(true_min, o.robot_distance);
  }
  const double diagonal = std::sqrt(3.0) * f.monitor->grid().resolution;
  EXPECT_LE(d.obstacles.minimum.distance, true_min + diagonal);
  std::printf("distance: platform %.3f m, manipulator %.3f m, with unknown space %.3f / %.3f m, "
              "true minimum %.3f m\n",
              d.obstacles.platform_minimum.distance, d.obstacles.manipulator_minimum.distance,
              d.including_unknown.platform_minimum.distance,
              d.including_unknown.manipulator_minimum.distance, true_min);
  // The floor under the platform is no obstacle; nothing else is as near as it (the platform's
  // nearest obstacle in this scene is over 0.2 m away, so even the lower bound stays positive).
  EXPECT_GT(d.obstacles.platform_minimum.distance, 0.1);
  // Unknown space only adds obstacles.
  EXPECT_LE(d.including_unknown.minimum.distance, d.obstacles.minimum.distance);
  // Nearest points: the obstacle point is at the reported distance from the robot point, or
  // farther (the reported distance is a lower bound).
  if (std::isfinite(d.obstacles.minimum.distance)) {
    const double pair = (d.obstacles.minimum.point_on_obstacle -
                         d.obstacles.minimum.point_on_robot).norm();
    EXPECT_GE(pair + 1e-9, d.obstacles.minimum.distance);
  }
  // A second query of the same snapshot gives the same answer (cached fields).
  MonitorDistance again;
  ASSERT_EQ(f.monitor->distance(snap, again), Status::kSuccess);
  EXPECT_EQ(again.obstacles.minimum.distance, d.obstacles.minimum.distance);
}

TEST(WorkspaceMonitor, ASensorThatStopsIsStaleAndGivesNoFreeSpace) {
  Fixture f;
  f.run(30);
  // kinect_left stops delivering: feed the others only for 0.2 s.
  for (int i = 0; i < 30; ++i) {
    f.world->step(kDt, f.zero);
    f.monitor->pushJointState(f.world->time(), f.world->robot().position());
    for (const auto& frame : f.world->pollSensors()) {
      if (headerOf(frame.frame).sensor_id != "kinect_left") f.monitor->addFrame(frame.frame);
    }
  }
  MonitorSnapshot snap;
  ASSERT_EQ(f.monitor->update(snap), Status::kSuccess);
  const SensorHealth& left = snap.sensors[2];
  ASSERT_EQ(left.id, "kinect_left");
  EXPECT_TRUE(left.stale);
  EXPECT_FALSE(snap.sensors[3].stale);
  EXPECT_FALSE(f.monitor->lastSensorSets(2).contributes_free_space);
  EXPECT_TRUE(f.monitor->lastSensorSets(3).contributes_free_space);
}

TEST(WorkspaceMonitor, CorruptFramesAreRejectedAndMarkTheSensor) {
  Fixture f;
  f.run(30);
  DepthImage bad = std::get<DepthImage>(f.world->captureNow("kinect_right").frame);
  bad.header.stamp = f.world->time() + 1e-4;
  bad.depth.pop_back();  // wrong size
  EXPECT_EQ(f.monitor->addFrame(bad), Status::kInvalidInput);
  MonitorSnapshot snap;
  ASSERT_EQ(f.monitor->update(snap), Status::kSuccess);
  EXPECT_TRUE(snap.sensors[3].corrupt);
  EXPECT_EQ(snap.sensors[3].last_status, Status::kInvalidInput);
  EXPECT_EQ(snap.sensors[3].frames_rejected, 1U);
  EXPECT_FALSE(f.monitor->lastSensorSets(3).contributes_free_space);
  // A good frame heals it.
  EXPECT_GT(f.run(12), 0);
  ASSERT_EQ(f.monitor->update(snap), Status::kSuccess);
  EXPECT_FALSE(snap.sensors[3].corrupt);
  EXPECT_TRUE(f.monitor->lastSensorSets(3).contributes_free_space);
}

TEST(WorkspaceMonitor, BadInputGetsAStatus) {
  Fixture f;
  MonitorSnapshot snap;
  EXPECT_EQ(f.monitor->update(snap), Status::kNoSolution);  // nothing yet
  sim::LabelledFrame frame = f.world->captureNow("laser_front");
  // No joint state yet: the frame cannot be placed.
  EXPECT_EQ(f.monitor->addFrame(frame.frame), Status::kStaleInput);
  f.run(30);
  LaserScan scan = std::get<LaserScan>(f.world->captureNow("laser_front").frame);
  scan.header.stamp = f.world->time();
  LaserScan unknown = scan;
  unknown.header.sensor_id = "laser_left";
  EXPECT_EQ(f.monitor->addFrame(unknown), Status::kInvalidInput);
  LaserScan old = scan;
  old.header.stamp = f.world->time() - 0.1;  // older than the newest frame of laser_front
  EXPECT_EQ(f.monitor->addFrame(old), Status::kStaleInput);
  LaserScan future = scan;
  future.header.stamp = f.world->time() + 1.0;  // newer than the joint-state history
  EXPECT_EQ(f.monitor->addFrame(future), Status::kStaleInput);
  LaserScan nan_pose = scan;
  nan_pose.header.stamp = f.world->time() + 1e-4;
  nan_pose.header.mount.mount_T_sensor.translation().x() = NAN;
  EXPECT_EQ(f.monitor->addFrame(nan_pose), Status::kInvalidInput);
  LaserScan nan_ranges = scan;
  nan_ranges.header.stamp = f.world->time() + 1e-4;
  std::fill(nan_ranges.ranges.begin(), nan_ranges.ranges.end(), NAN);
  EXPECT_EQ(f.monitor->addFrame(nan_ranges), Status::kSuccess);  // NaN returns are allowed
  ASSERT_EQ(f.monitor->update(snap), Status::kSuccess);
  EXPECT_EQ(snap.sensors[0].stats.invalid, nan_ranges.ranges.size());
  EXPECT_EQ(f.monitor->pushJointState(NAN, f.zero), Status::kInvalidInput);
  EXPECT_EQ(f.monitor->pushJointState(f.world->time() + 1.0, Eigen::VectorXd::Zero(3)),
            Status::kInvalidInput);
}

TEST(WorkspaceMonitor, PoolExhaustionIsReportedNotBlocking) {
  WorkspaceMonitorOptions options;
  options.num_buffers = 2;
  Fixture f(options, {"laser_front"});
  f.run(10);
  MonitorSnapshot a, b, c;
  ASSERT_EQ(f.monitor->update(a), Status::kSuccess);
  ASSERT_EQ(f.monitor->update(b), Status::kSuccess);
  EXPECT_EQ(f.monitor->update(c), Status::kNoSolution);
  a.model.reset();  // a reader lets go
  EXPECT_EQ(f.monitor->update(c), Status::kSuccess);
  EXPECT_GT(c.sequence, b.sequence);
}

TEST(WorkspaceMonitor, TwoThreadsGiveTheSameModel) {
  WorkspaceMonitorOptions one, two;
  two.threads = 2;
  Fixture f1(one), f2(two);
  f1.run(20);
  f2.run(20);
  MonitorSnapshot s1, s2;
  ASSERT_EQ(f1.monitor->update(s1), Status::kSuccess);
  ASSERT_EQ(f2.monitor->update(s2), Status::kSuccess);
  ASSERT_EQ(s1.model->numVoxels(), s2.model->numVoxels());
  EXPECT_TRUE(std::equal(s1.model->rawCells(), s1.model->rawCells() + s1.model->numVoxels(),
                         s2.model->rawCells()));
}

TEST(WorkspaceMonitor, ConstructorNamesBadConfiguration) {
  const sim::Scene scene = sim::loadScene(resourcePath("scenes/use_case.yaml"));
  sim::SimWorld world(scene);
  auto sensors = monitoredSensorsFor(scene, {"laser_front"});
  EXPECT_THROW_WITH(WorkspaceMonitor(world.robot().modelPtr(), {}), InvalidArgumentError,
                    "no sensors");
  auto twice = sensors;
  twice.push_back(sensors[0]);
  EXPECT_THROW_WITH(WorkspaceMonitor(world.robot().modelPtr(), twice), InvalidArgumentError,
                    "duplicate", "laser_front");
  auto stale = sensors;
  stale[0].staleness_limit = 0.0;
  EXPECT_THROW_WITH(WorkspaceMonitor(world.robot().modelPtr(), stale), InvalidArgumentError,
                    "staleness_limit", "laser_front");
  WorkspaceMonitorOptions options;
  options.resolution = -0.05;
  EXPECT_THROW_WITH(WorkspaceMonitor(world.robot().modelPtr(), sensors, options),
                    InvalidArgumentError, "resolution");
}

}  // namespace
}  // namespace safemanip
