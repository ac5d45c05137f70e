// Sensor-placement coverage: the accumulator's classes and fractions on hand-made voxel sets
// (exact counts worked out by hand below), the SVG and .bt writers read back, bad paths, and a
// simulated Kinect whose coverage must stay inside its viewing frustum.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "common/sim_monitoring.hpp"
#include "common/test_helpers.hpp"
#include "safemanip/core/error.hpp"
#include "safemanip/core/resources.hpp"
#include "safemanip/monitoring/coverage.hpp"
#include "safemanip/sim/sim_world.hpp"

namespace safemanip {
namespace {

// 4 x 3 x 2 voxels of 0.5 m from the origin: voxel v = i + 4 (j + 3 k).
VoxelGridSpec smallGrid() {
  VoxelGridSpec g;
  g.origin = Eigen::Vector3d::Zero();
  g.resolution = 0.5;
  g.size = Eigen::Vector3i(4, 3, 2);
  return g;
}

void setBits(SensorVoxelSets& s, std::size_t first, std::size_t last, std::uint8_t bits) {
  for (std::size_t v = first; v <= last; ++v) s.bits()[v] |= bits;
}

std::string tempPath(const std::string& name, const std::string& ext) {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir != nullptr ? dir : "/tmp") + "/safemanip_coverage_" + name + "_" +
         std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + ext;
}

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::size_t countMatches(const std::string& text, const std::regex& re) {
  return static_cast<std::size_t>(
      std::distance(std::sregex_iterator(text.begin(), text.end(), re), std::sregex_iterator()));
}

// Three configurations seen by two sensors A and B (the expected classes per voxel):
//  1: A: V 0..11, F 0..5, R 6..9, O 10..11; B: F 4..7, R 12..13, P and O 14.
//     seen 0..7 (B frees A's shadow at 6, 7), robot 8, 9, 12, 13, obstacle 10, 11, 14, never 9.
//  2: A: V and F everywhere but contributes_free_space = false, R 0..1; B absent.
//     robot 0, 1; never the other 22.
//  3: A: F on the even voxels, O on voxel 1; B absent (nullptr).
//     seen the 12 even voxels, obstacle 1, never 11.
struct HandMade {
  CoverageAccumulator acc{smallGrid()};
  HandMade() {
    SensorVoxelSets a(smallGrid()), b(smallGrid());
    setBits(a, 0, 11, kSetV);
    setBits(a, 0, 5, kSetF);
    setBits(a, 6, 9, kSetR);
    setBits(a, 10, 11, kSetO);
    setBits(b, 4, 7, kSetV | kSetF);
    setBits(b, 12, 13, kSetV | kSetR);
    setBits(b, 14, 14, kSetV | kSetP | kSetO);
    EXPECT_EQ(acc.addConfiguration({&a, &b}), Status::kSuccess);

    a.clear();
    b.clear();
    setBits(a, 0, 23, kSetV | kSetF);
    a.bits()[0] = kSetV | kSetR;
    a.bits()[1] = kSetV | kSetR;
    a.contributes_free_space = false;
    EXPECT_EQ(acc.addConfiguration({&a}), Status::kSuccess);

    a.clear();
    a.contributes_free_space = true;
    for (std::size_t v = 0; v < 24; v += 2) a.bits()[v] = kSetV | kSetF;
    a.bits()[1] = kSetV | kSetO;
    EXPECT_EQ(acc.addConfiguration({&a, nullptr}), Status::kSuccess);
  }
};

TEST(Coverage, ClassesAndFractionsOfHandMadeSets) {
  HandMade h;
  const CoverageAccumulator& acc = h.acc;
  ASSERT_EQ(acc.numConfigurations(), 3u);
  // Totals over 24 voxels x 3 configurations: seen 8 + 0 + 12, robot 4 + 2 + 0,
  // obstacle 3 + 0 + 1, never 9 + 22 + 11.
  const CoverageFractions f = acc.fractions();
  EXPECT_EQ(f.num_voxels, 24u);
  EXPECT_EQ(f.num_configurations, 3u);
  EXPECT_DOUBLE_EQ(f.seen(), 20.0 / 72.0);
  EXPECT_DOUBLE_EQ(f.robotOccluded(), 6.0 / 72.0);
  EXPECT_DOUBLE_EQ(f.obstacleOccluded(), 4.0 / 72.0);
  EXPECT_DOUBLE_EQ(f.neverSeen(), 42.0 / 72.0);
  // Seen at some time: 0..7 and the even voxels 8..22 (16); in every configuration: none.
  EXPECT_DOUBLE_EQ(f.seen_always, 0.0);
  EXPECT_DOUBLE_EQ(f.seen_never, 8.0 / 24.0);

  // Per-voxel counts of a few voxels.
  EXPECT_EQ(acc.count(CoverageClass::kSeen, 0), 2u);           // configurations 1, 3
  EXPECT_EQ(acc.count(CoverageClass::kRobotOccluded, 0), 1u);  // configuration 2
  EXPECT_EQ(acc.count(CoverageClass::kSeen, 1), 1u);
  EXPECT_EQ(acc.count(CoverageClass::kRobotOccluded, 1), 1u);
  EXPECT_EQ(acc.count(CoverageClass::kObstacleOccluded, 1), 1u);
  EXPECT_EQ(acc.count(CoverageClass::kSeen, 6), 2u);  // B frees A's robot shadow
  EXPECT_EQ(acc.count(CoverageClass::kRobotOccluded, 6), 0u);
  EXPECT_EQ(acc.count(CoverageClass::kObstacleOccluded, 14), 1u);  // P counts as obstacle
  EXPECT_EQ(acc.count(CoverageClass::kSeen, 14), 1u);
  EXPECT_EQ(acc.count(CoverageClass::kNeverSeen, 14), 1u);
  EXPECT_EQ(acc.count(CoverageClass::kNeverSeen, 23), 3u);
  EXPECT_EQ(acc.count(CoverageClass::kNeverSeen, 24), 0u);  // outside the grid
  for (std::size_t v = 0; v < 24; ++v) {
    std::uint32_t sum = 0;
    for (std::size_t c = 0; c < kNumCoverageClasses; ++c) {
      sum += acc.count(static_cast<CoverageClass>(c), v);
    }
    EXPECT_EQ(sum, 3u) << "voxel " << v;
  }

  // Dominant classes; ties go to the less covered class.
  EXPECT_EQ(acc.dominantClass(0), CoverageClass::kSeen);
  EXPECT_EQ(acc.dominantClass(1), CoverageClass::kObstacleOccluded);  // 1 : 1 : 1 : 0
  EXPECT_EQ(acc.dominantClass(8), CoverageClass::kNeverSeen);         // seen, robot, never
  EXPECT_EQ(acc.dominantClass(3), CoverageClass::kNeverSeen);
  EXPECT_EQ(acc.dominantClass(100), CoverageClass::kNeverSeen);
}

TEST(Coverage, RegionsOfInterest) {
  HandMade h;
  // Box over i in {0, 1}, all j, k = 0: voxels 0, 1, 4, 5, 8, 9.
  //  1: seen 0, 1, 4, 5; robot 8, 9.  2: robot 0, 1; never 4, 5, 8, 9.
  //  3: seen 0, 4, 8; obstacle 1; never 5, 9.
  const CoverageFractions b = h.acc.fractionsInBox(
      Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1.5, 0.5)));
  EXPECT_EQ(b.num_voxels, 6u);
  EXPECT_DOUBLE_EQ(b.seen(), 7.0 / 18.0);
  EXPECT_DOUBLE_EQ(b.robotOccluded(), 4.0 / 18.0);
  EXPECT_DOUBLE_EQ(b.obstacleOccluded(), 1.0 / 18.0);
  EXPECT_DOUBLE_EQ(b.neverSeen(), 6.0 / 18.0);
  EXPECT_DOUBLE_EQ(b.seen_never, 1.0 / 6.0);  // voxel 9
  EXPECT_DOUBLE_EQ(b.seen_always, 0.0);

  // A sphere around voxel 0's centre that holds no other centre.
  const CoverageFractions s = h.acc.fractionsInSphere(Eigen::Vector3d(0.25, 0.25, 0.25), 0.3);
  EXPECT_EQ(s.num_voxels, 1u);
  EXPECT_DOUBLE_EQ(s.seen(), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.robotOccluded(), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.seen_never, 0.0);

  // The mask of the upper layer (12..23): seen 0 + 0 + 6, robot 2 + 0 + 0, obstacle 1 + 0 + 0.
  std::vector<std::uint8_t> mask(24, 0);
  for (std::size_t v = 12; v < 24; ++v) mask[v] = 1;
  const CoverageFractions m = h.acc.fractionsInMask(mask);
  EXPECT_EQ(m.num_voxels, 12u);
  EXPECT_DOUBLE_EQ(m.seen(), 6.0 / 36.0);
  EXPECT_DOUBLE_EQ(m.robotOccluded(), 2.0 / 36.0);
  EXPECT_DOUBLE_EQ(m.obstacleOccluded(), 1.0 / 36.0);
  EXPECT_DOUBLE_EQ(m.neverSeen(), 27.0 / 36.0);
  EXPECT_EQ(h.acc.fractionsInMask(std::vector<std::uint8_t>(5, 1)).num_voxels, 0u);

  // An empty region gives zeros, not NaN.
  const CoverageFractions e = h.acc.fractionsInSphere(Eigen::Vector3d(-5, -5, -5), 0.1);
  EXPECT_EQ(e.num_voxels, 0u);
  EXPECT_EQ(e.seen(), 0.0);
  EXPECT_EQ(e.neverSeen(), 0.0);
}

TEST(Coverage, RejectsSetsOfAnotherGridAndClears) {
  HandMade h;
  VoxelGridSpec other = smallGrid();
  other.origin.x() = 0.5;
  SensorVoxelSets wrong(other), right(smallGrid());
  setBits(right, 0, 23, kSetV | kSetF);
  EXPECT_EQ(h.acc.addConfiguration({&right, &wrong}), Status::kInvalidInput);
  EXPECT_EQ(h.acc.numConfigurations(), 3u);
  EXPECT_EQ(h.acc.count(CoverageClass::kSeen, 23), 0u);  // nothing of `right` was added
  // A configuration without any sensor sees nothing.
  EXPECT_EQ(h.acc.addConfiguration({}), Status::kSuccess);
  EXPECT_EQ(h.acc.count(CoverageClass::kNeverSeen, 23), 4u);
  h.acc.clear();
  EXPECT_EQ(h.acc.numConfigurations(), 0u);
  EXPECT_EQ(h.acc.count(CoverageClass::kNeverSeen, 23), 0u);
  EXPECT_EQ(h.acc.fractions().seen(), 0.0);
  EXPECT_EQ(h.acc.dominantClass(0), CoverageClass::kNeverSeen);
  VoxelGridSpec bad = smallGrid();
  bad.resolution = -1.0;
  EXPECT_THROW(CoverageAccumulator{bad}, InvalidArgumentError);
}

TEST(Coverage, SvgSlicesHaveOneCellPerVoxelInTheDominantColour) {
  HandMade h;
  const std::string path = tempPath("slices", ".svg");
  CoverageSvgOptions o;
  o.heights = {0.1, 0.6};  // layers 0 and 1
  o.title = "hand <made> & small";
  h.acc.writeSvgSlices(path, o);
  const std::string svg = readText(path);
  std::remove(path.c_str());
  ASSERT_FALSE(svg.empty());
  EXPECT_EQ(countMatches(svg, std::regex("class=\"cell\"")), 24u);
  EXPECT_EQ(countMatches(svg, std::regex("class=\"slice\"")), 2u);
  EXPECT_NE(svg.find("hand &lt;made&gt; &amp; small"), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  // Dominant classes (worked out from the three configurations): layer 0 seen 0, 2, 4, 6,
  // obstacle 1, never 3, 5, 7..11; layer 1 never everywhere (ties with seen go to never).
  const auto cells = [&](const char* colour) {
    return countMatches(svg, std::regex(std::string("class=\"cell\"[^>]*fill=\"") + colour + "\""));
  };
  EXPECT_EQ(cells("#2ca02c"), 4u);   // seen
  EXPECT_EQ(cells("#ff9a2e"), 1u);   // obstacle-occluded
  EXPECT_EQ(cells("#ff8fb1"), 0u);   // robot-occluded
  EXPECT_EQ(cells("#404040"), 19u);  // never seen

  // Three slices of the same layer: 36 cells.
  o.heights = {0.0, 0.2, 0.49};
  h.acc.writeSvgSlices(path, o);
  EXPECT_EQ(countMatches(readText(path), std::regex("class=\"cell\"")), 36u);
  std::remove(path.c_str());

  o.heights = {1.0};  // the grid ends at z = 1.0
  EXPECT_THROW_WITH(h.acc.writeSvgSlices(path, o), InvalidArgumentError, std::string("height 1"),
                    path);
  o.heights = {};
  EXPECT_THROW_WITH(h.acc.writeSvgSlices(path, o), InvalidArgumentError, "no slice heights");
}

// Occupied and free leaf volumes of a .bt file, in voxels of `res`.
void leafVolumes(const std::string& path, double res, double& occupied, double& free) {
  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary(path)) << path;
  EXPECT_DOUBLE_EQ(tree.getResolution(), res);
  occupied = free = 0.0;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    (tree.isNodeOccupied(*it) ? occupied : free) += std::pow(it.getSize() / res, 3);
  }
}

TEST(Coverage, BinaryExportReadsBackWithTheEncodedLeaves) {
  HandMade h;
  const std::string path = tempPath("map", ".bt");
  // Times seen per voxel: 2 for 0, 2, 4, 6; 1 for 1, 3, 5, 7 and the even voxels 8..22; 0 for
  // the odd voxels 9..23.
  struct Case {
    double min_seen_fraction;
    double free;
  };
  for (const Case c : {Case{1.0, 0.0}, Case{0.5, 4.0}, Case{0.3, 16.0}, Case{0.0, 16.0}}) {
    SCOPED_TRACE(c.min_seen_fraction);
    h.acc.writeBinary(path, c.min_seen_fraction);
    double occupied = -1.0, free = -1.0;
    leafVolumes(path, 0.5, occupied, free);
    EXPECT_NEAR(free, c.free, 1e-9);
    EXPECT_NEAR(occupied, 24.0 - c.free, 1e-9);
  }
  // Voxel by voxel for 0.5: the four voxels seen twice are free, voxel 1 (seen once) occupied.
  const auto tree = h.acc.toOcTree(0.5);
  for (const std::size_t v : {0, 2, 4, 6}) {
    const double x = 0.25 + 0.5 * static_cast<double>(v % 4);
    const octomap::OcTreeNode* n = tree->search(x, 0.25 + 0.5 * static_cast<double>(v / 4), 0.25);
    ASSERT_NE(n, nullptr) << v;
    EXPECT_FALSE(tree->isNodeOccupied(n)) << v;
  }
  const octomap::OcTreeNode* n1 = tree->search(0.75, 0.25, 0.25);
  ASSERT_NE(n1, nullptr);
  EXPECT_TRUE(tree->isNodeOccupied(n1));
  EXPECT_EQ(tree->search(2.25, 0.25, 0.25), nullptr);  // outside the grid: not in the tree
  std::remove(path.c_str());
  EXPECT_THROW_WITH(h.acc.toOcTree(1.5), InvalidArgumentError, "1.5");
}

TEST(Coverage, BadOutputPathThrowsFileErrorNamingTheFile) {
  HandMade h;
  const std::string dir = tempPath("no_such_directory", "");
  const std::string bt = dir + "/coverage.bt";
  const std::string svg = dir + "/coverage.svg";
  CoverageSvgOptions o;
  o.heights = {0.25};
  EXPECT_THROW_WITH(h.acc.writeBinary(bt), FileError, bt);
  EXPECT_THROW_WITH(h.acc.writeSvgSlices(svg, o), FileError, svg);
  try {
    h.acc.writeBinary(bt);
  } catch (const FileError& e) {
    EXPECT_EQ(e.file(), bt);
  }
}

// One simulated Kinect in the empty room, two arm configurations: a voxel counts as seen only
// where the camera's frustum (57 x 43 deg, up to its maximum range) holds the whole voxel, a
// voxel wholly outside the frustum is never seen, and the voxel inside the arm is never seen.
TEST(Coverage, SimulatedKinectCoverageStaysInsideItsFrustum) {
  sim::Scene scene = sim::loadScene(resourcePath("scenes/empty_room.yaml"));
  std::vector<sim::SensorSpec> kept;
  for (const sim::SensorSpec& s : scene.sensors) {
    if (s.id == "kinect_left") kept.push_back(s);
  }
  ASSERT_EQ(kept.size(), 1u);
  scene.sensors = kept;
  sim::SimWorld world(scene);
  const RobotModel& model = world.model();
  std::vector<Eigen::VectorXd> configs(2, model.neutralConfiguration());
  configs[1][model.jointIndex("lwr_joint_2")] = 0.9;  // the arm leans forward over the floor
  configs[1][model.jointIndex("lwr_joint_4")] = -0.6;
  const std::vector<sim::LabelledFrame> frames =
      world.renderForConfigurations("kinect_left", configs);
  ASSERT_EQ(frames.size(), 2u);

  const VoxelGridSpec grid =
      VoxelGridSpec::around(Eigen::Vector3d(0.5, 0, 1.0), Eigen::Vector3d(3.0, 3.0, 2.0), 0.1);
  SensorProcessor processor(model, grid, testing::monitoredSensorFor(kept[0]).processing);
  SensorVoxelSets sets(grid);
  KinematicsData data = model.makeData();
  const VoxelObstacleModel probe(grid);
  const int arm_link = model.linkIndex("lwr_link_3");
  for (std::size_t c = 0; c < configs.size(); ++c) {
    SCOPED_TRACE("configuration " + std::to_string(c));
    CoverageAccumulator acc(grid);
    ASSERT_EQ(model.forwardKinematics(configs[c], data), Status::kSuccess);
    const auto& image = std::get<DepthImage>(frames[c].frame);
    ASSERT_EQ(processor.process(frames[c].frame, data, nullptr, image.header.world_T_sensor,
                                Eigen::Isometry3d::Identity(), sets),
              Status::kSuccess);
    ASSERT_EQ(acc.addConfiguration({&sets}), Status::kSuccess);
    const Eigen::Isometry3d sensor_T_world = image.header.world_T_sensor.inverse();
    const CameraIntrinsics& k = image.intrinsics;
    // The frustum's five half-spaces n . p <= b in the optical frame: the four image edges (the
    // pixel areas span u in [-1/2, width - 1/2], v in [-1/2, height - 1/2]; the principal point
    // need not be centred) and the maximum range. (Not the minimum range: a valid return beyond
    // it proves the ray free in front of it too, as an obstacle there would have blanked the
    // pixel.) A voxel is wholly inside iff every plane's signed distance of its centre plus the
    // box's support (resolution / 2 times the 1-norm of the unit normal in grid axes) is <= 0,
    // and wholly outside iff some distance minus that support is > 0.
    const double x_lo = (-0.5 - k.cx) / k.fx, x_hi = (k.width - 0.5 - k.cx) / k.fx;
    const double y_lo = (-0.5 - k.cy) / k.fy, y_hi = (k.height - 0.5 - k.cy) / k.fy;
    const Eigen::Vector3d normals[5] = {
        Eigen::Vector3d(1, 0, -x_hi).normalized(), Eigen::Vector3d(-1, 0, x_lo).normalized(),
        Eigen::Vector3d(0, 1, -y_hi).normalized(), Eigen::Vector3d(0, -1, y_lo).normalized(),
        Eigen::Vector3d(0, 0, 1)};
    const double offsets[5] = {0, 0, 0, 0, image.range_max};
    double support[5];
    for (int q = 0; q < 5; ++q) {
      support[q] =
          0.5 * grid.resolution * (image.header.world_T_sensor.linear() * normals[q]).lpNorm<1>();
    }
    std::size_t seen = 0;
    for (std::size_t v = 0; v < grid.numVoxels(); ++v) {
      const Eigen::Vector3d centre = probe.voxelCenter(probe.voxelIndex(v));
      const Eigen::Vector3d p = sensor_T_world * centre;
      const double slack = 1e-6;  // rounding [m]
      bool inside = true, outside = false;
      for (int q = 0; q < 5; ++q) {
        const double d = normals[q].dot(p) - offsets[q];
        inside = inside && d + support[q] <= slack;
        outside = outside || d - support[q] > slack;
      }
      if (acc.count(CoverageClass::kSeen, v) > 0) {
        ++seen;
        EXPECT_TRUE(inside) << "seen voxel " << centre.transpose();
      }
      if (outside) {
        EXPECT_EQ(acc.count(CoverageClass::kNeverSeen, v), 1u)
            << "voxel " << centre.transpose() << " is " << toString(acc.dominantClass(v));
      }
    }
    // The frustum holds a good part of the grid: the camera sees the room in front of it.
    EXPECT_GT(seen, grid.numVoxels() / 50);
    // The voxel at the origin of lwr_link_3 (inside the upper-arm capsule) is never seen free.
    Eigen::Vector3i arm_voxel;
    ASSERT_TRUE(probe.voxelIndex(model.framePose(data, arm_link).translation(), arm_voxel));
    EXPECT_EQ(acc.count(CoverageClass::kSeen, probe.linearIndex(arm_voxel)), 0u);
  }
}

}  // namespace
}  // namespace safemanip
