// fuse() and markRobotVoxels() on hand-made sets: every rule of O = u_i (P_i u (O_i \ u_{j != i}
// F_j)), the labels, the robot-shadow flag, and the erosion of old free space against a brute
// force.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "../src/monitoring/sensor_kernels.hpp"
#include "safemanip/core/kinematic_tree.hpp"
#include "safemanip/core/resources.hpp"
#include "safemanip/core/random.hpp"
#include "safemanip/core/urdf_model.hpp"
#include "safemanip/monitoring/sensor_sets.hpp"

namespace safemanip {
namespace {

VoxelGridSpec smallGrid(int nx = 6, int ny = 5, int nz = 4) {
  VoxelGridSpec g;
  g.origin = Eigen::Vector3d(-0.3, 0.2, 0.0);
  g.resolution = 0.1;
  g.size = Eigen::Vector3i(nx, ny, nz);
  return g;
}

std::size_t lin(const VoxelGridSpec& g, int i, int j, int k) {
  return static_cast<std::size_t>(i + g.size.x() * (j + g.size.y() * k));
}

TEST(Fusion, EachRuleOnHandMadeSets) {
  const VoxelGridSpec g = smallGrid();
  SensorVoxelSets a(g), b(g), laser(g);
  // Voxel 0: P in a, F in b -> occupied (P wins).
  a.bits()[0] = kSetP | kSetO | kSetV;
  b.bits()[0] = kSetV | kSetF;
  // Voxel 1: O in a, F in b -> free (O_a \ F_b).
  a.bits()[1] = kSetO | kSetV;
  b.bits()[1] = kSetV | kSetF;
  // Voxel 2: O in a, nothing in b -> occluded.
  a.bits()[2] = kSetO | kSetV;
  // Voxel 3: O in a, F in the laser that contributes no free space -> occluded.
  a.bits()[3] = kSetO | kSetV;
  laser.bits()[3] = kSetV | kSetF;
  laser.contributes_free_space = false;
  // Voxel 4: R in a only -> unknown in the robot's shadow.
  a.bits()[4] = kSetR | kSetV;
  // Voxel 5: R in a, F in b -> free (another sensor sees behind the robot).
  a.bits()[5] = kSetR | kSetV;
  b.bits()[5] = kSetV | kSetF;
  // Voxel 6: seen by nobody -> unknown, no shadow.
  // Voxel 7: F in a only -> free.
  a.bits()[7] = kSetV | kSetF;
  // Voxel 8: O in both -> occluded; voxel 9: P in the laser (contributes P) -> occupied.
  a.bits()[8] = kSetO;
  b.bits()[8] = kSetO;
  laser.bits()[9] = kSetP | kSetO;
  // Voxel 10: R in a and O in b -> occluded (O beats the shadow).
  a.bits()[10] = kSetR;
  b.bits()[10] = kSetO;

  VoxelObstacleModel out(g);
  out.setRobot(std::size_t{7});  // a robot flag the fusion must keep
  out.setLabel(std::size_t{6}, VoxelLabel::kOccupied);  // stale content is overwritten
  out.setRobotShadow(6);
  FusionWorkspace ws(g);
  ASSERT_EQ(fuse({{&a, 0.0}, {&b, 0.0}, {&laser, 0.0}, {nullptr, 0.0}}, FusionOptions{}, ws, out),
            Status::kSuccess);
  const VoxelLabel want[] = {VoxelLabel::kOccupied, VoxelLabel::kFree,     VoxelLabel::kOccluded,
                             VoxelLabel::kOccluded, VoxelLabel::kUnknown,  VoxelLabel::kFree,
                             VoxelLabel::kUnknown,  VoxelLabel::kFree,     VoxelLabel::kOccluded,
                             VoxelLabel::kOccupied, VoxelLabel::kOccluded};
  const bool shadow[] = {false, false, false, false, true, false, false, false, false, false, false};
  for (std::size_t v = 0; v < 11; ++v) {
    EXPECT_EQ(out.label(v), want[v]) << "voxel " << v;
    EXPECT_EQ(out.inRobotShadow(out.voxelIndex(v)), shadow[v]) << "voxel " << v;
  }
  EXPECT_TRUE(out.isRobot(out.voxelIndex(7)));
  EXPECT_FALSE(out.isRobot(out.voxelIndex(1)));
  for (std::size_t v = 11; v < g.numVoxels(); ++v) EXPECT_EQ(out.label(v), VoxelLabel::kUnknown);
  EXPECT_EQ(out.count(VoxelLabel::kUnknown), g.numVoxels() - 9);
}

TEST(Fusion, ErosionWidthMatchesBruteForce) {
  const VoxelGridSpec g = smallGrid(14, 12, 11);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 6; ++trial) {
    const unsigned seed = 1000u + static_cast<unsigned>(trial);
    rng.seed(seed);
    SensorVoxelSets old_frame(g), fresh(g);
    // Mostly free with a few non-free voxels: erosion leaves some free space for small ages.
    std::bernoulli_distribution nonfree(0.01);
    for (std::size_t v = 0; v < g.numVoxels(); ++v) {
      old_frame.bits()[v] = nonfree(rng) ? kSetO : (kSetV | kSetF);
    }
    const double ages[] = {0.0, 0.01, 0.03, 0.0625, 0.1, 0.2};
    const double age = ages[trial];
    const double speed = 1.6;
    const int h = erosionHalfWidth(age, speed, g.resolution);
    const int want_h = age > 0.0 ? static_cast<int>(std::floor(speed * age / g.resolution)) + 1 : 0;
    EXPECT_EQ(h, want_h) << "age " << age;
    VoxelObstacleModel out(g);
    FusionWorkspace ws(g);
    ASSERT_EQ(fuse({{&old_frame, age}, {&fresh, 0.0}}, FusionOptions{speed}, ws, out),
              Status::kSuccess);
    std::size_t free = 0;
    for (int k = 0; k < g.size.z(); ++k) {
      for (int j = 0; j < g.size.y(); ++j) {
        for (int i = 0; i < g.size.x(); ++i) {
          // Brute force: free iff every voxel within Chebyshev distance h is inside the grid
          // and free.
          bool f = true;
          for (int dk = -h; dk <= h && f; ++dk) {
            for (int dj = -h; dj <= h && f; ++dj) {
              for (int di = -h; di <= h && f; ++di) {
                const int x = i + di, y = j + dj, z = k + dk;
                if (x < 0 || y < 0 || z < 0 || x >= g.size.x() || y >= g.size.y() || z >= g.size.z() ||
                    !(old_frame.bits()[lin(g, x, y, z)] & kSetF)) {
                  f = false;
                }
              }
            }
          }
          const VoxelLabel l = out.label(lin(g, i, j, k));
          const bool is_o = (old_frame.bits()[lin(g, i, j, k)] & kSetO) != 0;
          ASSERT_EQ(l, f ? VoxelLabel::kFree : (is_o ? VoxelLabel::kOccluded : VoxelLabel::kUnknown))
              << "seed " << seed << " age " << age << " voxel " << i << " " << j << " " << k;
          free += f;
        }
      }
    }
    if (h <= 1) { EXPECT_GT(free, 50u) << "seed " << seed; }
  }
  // An age whose box does not fit into the grid erodes everything.
  SensorVoxelSets all_free(g);
  std::fill(all_free.bits(), all_free.bits() + all_free.numVoxels(), std::uint8_t{kSetV | kSetF});
  VoxelObstacleModel out(g);
  FusionWorkspace ws(g);
  ASSERT_EQ(fuse({{&all_free, 1.0}}, FusionOptions{}, ws, out), Status::kSuccess);
  EXPECT_EQ(out.count(VoxelLabel::kFree), 0u);
  // With h = 1 exactly the boundary shell goes: (14 - 2)(12 - 2)(11 - 2) stay free.
  ASSERT_EQ(fuse({{&all_free, 0.01}}, FusionOptions{}, ws, out), Status::kSuccess);
  EXPECT_EQ(out.count(VoxelLabel::kFree), 12u * 10u * 9u);
  // Zero person speed: no erosion.
  ASSERT_EQ(fuse({{&all_free, 5.0}}, FusionOptions{0.0}, ws, out), Status::kSuccess);
  EXPECT_EQ(out.count(VoxelLabel::kFree), g.numVoxels());
}

TEST(Fusion, ShortAndLongErosionsMatchBruteForce) {
  // Half-widths 1 .. 4 take the shifted-AND erosion, wider ones the run-length erosion; both
  // must equal the Chebyshev brute force, next to the grid's faces too.
  const VoxelGridSpec g = smallGrid(20, 17, 16);
  const unsigned seed = 4242u;
  std::mt19937 rng(seed);
  std::bernoulli_distribution nonfree(0.002);
  SensorVoxelSets old_frame(g);
  for (std::size_t v = 0; v < g.numVoxels(); ++v) {
    old_frame.bits()[v] = nonfree(rng) ? kSetO : (kSetV | kSetF);
  }
  const double speed = 1.6;
  for (int want_h = 1; want_h <= 6; ++want_h) {
    const double age = (static_cast<double>(want_h) - 0.5) * g.resolution / speed;
    ASSERT_EQ(erosionHalfWidth(age, speed, g.resolution), want_h);
    VoxelObstacleModel out(g);
    FusionWorkspace ws(g);
    ASSERT_EQ(fuse({{&old_frame, age}}, FusionOptions{speed}, ws, out), Status::kSuccess);
    const int h = want_h;
    std::size_t free = 0;
    for (int k = 0; k < g.size.z(); ++k) {
      for (int j = 0; j < g.size.y(); ++j) {
        for (int i = 0; i < g.size.x(); ++i) {
          bool f = i >= h && j >= h && k >= h && i + h < g.size.x() && j + h < g.size.y() &&
                   k + h < g.size.z();
          for (int dk = -h; dk <= h && f; ++dk) {
            for (int dj = -h; dj <= h && f; ++dj) {
              for (int di = -h; di <= h && f; ++di) {
                f = (old_frame.bits()[lin(g, i + di, j + dj, k + dk)] & kSetF) != 0;
              }
            }
          }
          ASSERT_EQ(out.label(lin(g, i, j, k)) == VoxelLabel::kFree, f)
              << "seed " << seed << " h " << h << " voxel " << i << " " << j << " " << k;
          free += f;
        }
      }
    }
    EXPECT_GT(free, 0u) << "h " << h;
  }
}

TEST(Fusion, BadInputIsRejectedAndLeavesTheModelUnchanged) {
  const VoxelGridSpec g = smallGrid();
  VoxelGridSpec other = g;
  other.origin.x() += 0.05;
  SensorVoxelSets sets(g), wrong(other);
  std::fill(sets.bits(), sets.bits() + sets.numVoxels(), std::uint8_t{kSetV | kSetF});
  VoxelObstacleModel out(g);
  FusionWorkspace ws(g);
  EXPECT_EQ(fuse({{&sets, 0.0}, {&wrong, 0.0}}, FusionOptions{}, ws, out), Status::kInvalidInput);
  EXPECT_EQ(fuse({{&sets, -0.1}}, FusionOptions{}, ws, out), Status::kInvalidInput);
  EXPECT_EQ(fuse({{&sets, std::nan("")}}, FusionOptions{}, ws, out), Status::kInvalidInput);
  EXPECT_EQ(fuse({{&sets, 0.0}}, FusionOptions{std::nan("")}, ws, out), Status::kInvalidInput);
  FusionWorkspace small(smallGrid(2, 2, 2));
  EXPECT_EQ(fuse({{&sets, 0.0}}, FusionOptions{}, small, out), Status::kInvalidInput);
  EXPECT_EQ(out.count(VoxelLabel::kUnknown), g.numVoxels());
  // No inputs: everything unknown.
  EXPECT_EQ(fuse({}, FusionOptions{}, ws, out), Status::kSuccess);
  EXPECT_EQ(out.count(VoxelLabel::kUnknown), g.numVoxels());
}

TEST(Fusion, MarkRobotVoxelsFlagsCentresWithinHalfAVoxel) {
  // A sphere robot of radius 0.17 m at (0.05, 0.02, 0.33) on a 0.1 m grid.
  KinematicTreeDescription d;
  d.name = "ball";
  KinematicTreeDescription::Link base;
  base.name = "base";
  CollisionGeometry geom;
  geom.shape = Shape::sphere(0.17);
  geom.link_T_shape.translation() = Eigen::Vector3d(0.05, 0.02, 0.33);
  base.collision.push_back(geom);
  base.padding = 0.01;
  KinematicTreeDescription::Link tip;
  tip.name = "tip";
  tip.parent = "base";
  tip.joint_name = "j";
  tip.joint = KinematicTreeDescription::JointKind::kRevolute;
  tip.lower = -1.0;
  tip.upper = 1.0;
  tip.max_velocity = 1.0;
  tip.max_acceleration = 1.0;
  d.links = {base, tip};
  KinematicTreeModel model(d);
  KinematicsData data = model.makeData();
  ASSERT_EQ(model.forwardKinematics(Eigen::VectorXd::Zero(1), data), Status::kSuccess);
  VoxelGridSpec g;
  g.origin = Eigen::Vector3d(-0.5, -0.5, 0.0);
  g.resolution = 0.1;
  g.size = Eigen::Vector3i(10, 10, 8);
  const double self_pad = 0.02;
  RobotPointClassifier classifier(model, PointClassifierOptions{self_pad + 0.5 * g.resolution});
  VoxelObstacleModel out(g);
  EXPECT_EQ(markRobotVoxels(classifier, out), Status::kInvalidInput);  // not configured
  ASSERT_EQ(classifier.setConfiguration(data, nullptr), Status::kSuccess);
  out.setRobot(std::size_t{0});  // a stale flag far from the robot
  ASSERT_EQ(markRobotVoxels(classifier, out), Status::kSuccess);
  std::size_t flagged = 0;
  for (std::size_t v = 0; v < g.numVoxels(); ++v) {
    const Eigen::Vector3d c = out.voxelCenter(out.voxelIndex(v));
    const double dist = (c - geom.link_T_shape.translation()).norm() - 0.17 - 0.01;  // padded
    const bool want = dist <= self_pad + 0.5 * g.resolution;
    if (std::abs(dist - (self_pad + 0.5 * g.resolution)) < 1e-6) continue;  // tie
    EXPECT_EQ(out.isRobot(out.voxelIndex(v)), want) << "voxel " << v << " dist " << dist;
    flagged += want;
  }
  EXPECT_GT(flagged, 20u);
  EXPECT_FALSE(out.isRobot(out.voxelIndex(0)));
}


TEST(Fusion, RobotVoxelsNearTheShapesEqualTheBoundingBoxScan) {
  // The demonstrator at random configurations with an attached box: visiting only the voxels in
  // the shapes' bounding spheres flags exactly the voxels the full scan of the robot's bounding
  // box flags (the classifier decides both).
  UrdfOptions uo;
  uo.planar_base = true;
  const std::shared_ptr<const UrdfRobotModel> model_ptr =
      UrdfRobotModel::fromFile(resourcePath("robots/omnirob_lwr4.urdf"), uo);
  const RobotModel& model = *model_ptr;
  KinematicsData data = model.makeData();
  const VoxelGridSpec g =
      VoxelGridSpec::around(Eigen::Vector3d(0, 0, 1.2), Eigen::Vector3d(3, 3, 2.4), 0.05);
  const double extra = 0.02 + 0.5 * g.resolution;
  RobotPointClassifier classifier(model, PointClassifierOptions{extra});
  AttachedObjects attached;
  AttachedObject box;
  box.name = "box";
  box.link = model.numLinks() - 1;
  box.link_T_object.translation() = Eigen::Vector3d(0.0, 0.0, 0.12);
  box.shape = Shape::box(0.2, 0.1, 0.15);
  box.padding = 0.01;
  attached.attach(box);
  VoxelObstacleModel full(g), near(g);
  std::vector<PlacedShape> placed;
  EXPECT_EQ(detail::markRobotVoxelsNear(classifier, model, data, &attached, extra, placed, near),
            Status::kInvalidInput);  // not configured
  const std::uint64_t seed = 7;
  Rng rng(seed);
  const Eigen::VectorXd lo = model.lowerLimits(), hi = model.upperLimits();
  for (int trial = 0; trial < 3; ++trial) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed << " trial " << trial);
    Eigen::VectorXd q(model.numJoints());
    for (int a = 0; a < q.size(); ++a) {
      const double l = std::isfinite(lo[a]) ? std::max(lo[a], -3.0) : -3.0;
      const double h = std::isfinite(hi[a]) ? std::min(hi[a], 3.0) : 3.0;
      q[a] = rng.uniform(l, h);
    }
    q.head(3).setZero();  // the planar base at the grid's centre
    ASSERT_EQ(model.forwardKinematics(q, data), Status::kSuccess);
    ASSERT_EQ(classifier.setConfiguration(data, &attached), Status::kSuccess);
    near.setRobot(std::size_t{0});  // a stale flag far from the robot
    ASSERT_EQ(markRobotVoxels(classifier, full), Status::kSuccess);
    ASSERT_EQ(detail::markRobotVoxelsNear(classifier, model, data, &attached, extra, placed, near),
              Status::kSuccess);
    std::size_t flagged = 0;
    for (std::size_t v = 0; v < g.numVoxels(); ++v) {
      ASSERT_EQ(near.isRobot(near.voxelIndex(v)), full.isRobot(full.voxelIndex(v))) << "voxel " << v;
      flagged += full.isRobot(full.voxelIndex(v));
    }
    EXPECT_GT(flagged, 500u);
  }
  EXPECT_EQ(detail::markRobotVoxelsNear(classifier, model, data, &attached, -1.0, placed, near),
            Status::kInvalidInput);
}

}  // namespace
}  // namespace safemanip
