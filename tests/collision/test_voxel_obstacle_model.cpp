// Tests of the labelled voxel obstacle model, its buffer pool and its OctoMap export.

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "collision/voxel_test_support.hpp"
#include "common/test_helpers.hpp"
#include "safemanip/collision/voxel_obstacle_model.hpp"
#include "safemanip/core/error.hpp"
#include "safemanip/core/random.hpp"

namespace safemanip {
namespace {

VoxelGridSpec smallGrid() {
  VoxelGridSpec g;
  g.origin = Eigen::Vector3d(-1.0, -0.5, 0.0);
  g.resolution = 0.1;
  g.size = Eigen::Vector3i(20, 10, 5);
  return g;
}

TEST(VoxelGridSpec, RejectsBadInputNamingTheValue) {
  VoxelGridSpec g = smallGrid();
  g.resolution = 0.0;
  EXPECT_THROW_WITH(g.validate(), InvalidArgumentError, "resolution", "0");
  g.resolution = -0.05;
  EXPECT_THROW_WITH(VoxelObstacleModel{g}, InvalidArgumentError, "resolution", "-0.05");
  g.resolution = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW_WITH(g.validate(), InvalidArgumentError, "resolution", "nan");
  g = smallGrid();
  g.origin.y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW_WITH(g.validate(), InvalidArgumentError, "origin", "nan");
  g = smallGrid();
  g.size = Eigen::Vector3i(20, 0, 5);
  EXPECT_THROW_WITH(VoxelObstacleModel{g}, InvalidArgumentError, "size", "(20, 0, 5)");
  EXPECT_THROW_WITH(VoxelModelPool(smallGrid(), 0), InvalidArgumentError, "buffers", "0");
  EXPECT_THROW_WITH(VoxelGridSpec::around(Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 1, 0), 0.05),
                    InvalidArgumentError, "extent");
}

TEST(VoxelGridSpec, AroundSnapsToMultiplesOfTheResolution) {
  const VoxelGridSpec g = VoxelGridSpec::around(Eigen::Vector3d(0.33, -0.12, 1.0),
                                                Eigen::Vector3d(2.0, 1.0, 0.5), 0.05);
  // x: [-0.67, 1.33] -> [-0.70, 1.35]: 41 voxels; y: [-0.62, 0.38] -> [-0.65, 0.40]: 21;
  // z: [0.75, 1.25] exactly: 10.
  EXPECT_NEAR(g.origin.x(), -0.70, 1e-12);
  EXPECT_NEAR(g.origin.y(), -0.65, 1e-12);
  EXPECT_NEAR(g.origin.z(), 0.75, 1e-12);
  EXPECT_EQ(g.size, Eigen::Vector3i(41, 21, 10));
}

TEST(VoxelObstacleModel, IndexingAndCentres) {
  const VoxelObstacleModel m(smallGrid());
  EXPECT_EQ(m.numVoxels(), 1000u);
  Eigen::Vector3i idx;
  ASSERT_TRUE(m.voxelIndex(Eigen::Vector3d(-1.0, -0.5, 0.0), idx));
  EXPECT_EQ(idx, Eigen::Vector3i(0, 0, 0));
  ASSERT_TRUE(m.voxelIndex(Eigen::Vector3d(0.95, 0.45, 0.45), idx));
  EXPECT_EQ(idx, Eigen::Vector3i(19, 9, 4));
  ASSERT_TRUE(m.voxelIndex(Eigen::Vector3d(0.05, 0.01, 0.21), idx));
  EXPECT_EQ(idx, Eigen::Vector3i(10, 5, 2));
  EXPECT_FALSE(m.voxelIndex(Eigen::Vector3d(1.0, 0.0, 0.1), idx));  // max corner is outside
  EXPECT_FALSE(m.voxelIndex(Eigen::Vector3d(0.0, -0.5001, 0.1), idx));
  EXPECT_FALSE(m.voxelIndex(Eigen::Vector3d(0.0, std::nan(""), 0.1), idx));
  EXPECT_EQ(m.linearIndex(Eigen::Vector3i(3, 2, 1)), 3u + 20u * (2u + 10u * 1u));
  EXPECT_EQ(m.voxelIndex(std::size_t{243}), Eigen::Vector3i(3, 2, 1));
  EXPECT_LT(maxAbsDiff(m.voxelCenter(Eigen::Vector3i(10, 5, 2)), Eigen::Vector3d(0.05, 0.05, 0.25)),
            1e-12);
}

TEST(VoxelObstacleModel, LabelsSettersAndBounds) {
  VoxelObstacleModel m(smallGrid());
  EXPECT_EQ(m.count(VoxelLabel::kUnknown), 1000u);
  EXPECT_TRUE(std::isnan(m.stamp()));
  EXPECT_EQ(m.setLabel(Eigen::Vector3i(1, 2, 3), VoxelLabel::kOccupied), Status::kSuccess);
  EXPECT_EQ(m.setLabelAt(Eigen::Vector3d(0.05, 0.05, 0.05), VoxelLabel::kOccluded),
            Status::kSuccess);
  EXPECT_EQ(m.setLabel(std::size_t{0}, VoxelLabel::kFree), Status::kSuccess);
  EXPECT_EQ(m.label(Eigen::Vector3i(1, 2, 3)), VoxelLabel::kOccupied);
  EXPECT_EQ(m.label(Eigen::Vector3i(10, 5, 0)), VoxelLabel::kOccluded);
  EXPECT_EQ(m.labelAt(Eigen::Vector3d(-0.99, -0.49, 0.01)), VoxelLabel::kFree);
  // Out-of-grid writes are flagged and change nothing.
  EXPECT_EQ(m.setLabel(Eigen::Vector3i(20, 0, 0), VoxelLabel::kOccupied), Status::kInvalidInput);
  EXPECT_EQ(m.setLabel(Eigen::Vector3i(-1, 0, 0), VoxelLabel::kOccupied), Status::kInvalidInput);
  EXPECT_EQ(m.setLabel(std::size_t{1000}, VoxelLabel::kOccupied), Status::kInvalidInput);
  EXPECT_EQ(m.setLabel(std::size_t{5}, static_cast<VoxelLabel>(7)), Status::kInvalidInput);
  EXPECT_EQ(m.setLabelAt(Eigen::Vector3d(5.0, 0.0, 0.0), VoxelLabel::kOccupied),
            Status::kInvalidInput);
  EXPECT_EQ(m.setLabelAt(Eigen::Vector3d(std::nan(""), 0.0, 0.0), VoxelLabel::kOccupied),
            Status::kInvalidInput);
  EXPECT_EQ(m.setRobot(Eigen::Vector3i(0, 10, 0)), Status::kInvalidInput);
  EXPECT_EQ(m.count(VoxelLabel::kOccupied), 1u);
  EXPECT_EQ(m.count(VoxelLabel::kOccluded), 1u);
  EXPECT_EQ(m.count(VoxelLabel::kFree), 1u);
  EXPECT_EQ(m.count(VoxelLabel::kUnknown), 997u);
  EXPECT_EQ(m.countRobot(), 0u);
  EXPECT_EQ(m.label(Eigen::Vector3i(0, 0, 7)), VoxelLabel::kUnknown);  // outside: unknown
  // The robot flag keeps the label but removes the obstacle.
  EXPECT_EQ(m.setRobot(Eigen::Vector3i(1, 2, 3)), Status::kSuccess);
  EXPECT_TRUE(m.isRobot(Eigen::Vector3i(1, 2, 3)));
  EXPECT_EQ(m.label(Eigen::Vector3i(1, 2, 3)), VoxelLabel::kOccupied);
  EXPECT_FALSE(m.isObstacle(Eigen::Vector3i(1, 2, 3)));
  EXPECT_EQ(m.setLabel(Eigen::Vector3i(1, 2, 3), VoxelLabel::kOccluded), Status::kSuccess);
  EXPECT_TRUE(m.isRobot(Eigen::Vector3i(1, 2, 3)));  // relabelling keeps the flag
  EXPECT_EQ(m.countRobot(), 1u);
  m.clearRobot();
  EXPECT_TRUE(m.isObstacle(Eigen::Vector3i(1, 2, 3)));
  m.setStamp(12.5, 42);
  EXPECT_EQ(m.stamp(), 12.5);
  EXPECT_EQ(m.sequence(), 42u);
  m.fill(VoxelLabel::kFree);
  EXPECT_EQ(m.count(VoxelLabel::kFree), 1000u);
  EXPECT_EQ(m.setOrigin(Eigen::Vector3d(std::nan(""), 0, 0)), Status::kInvalidInput);
  EXPECT_EQ(m.count(VoxelLabel::kFree), 1000u);
  EXPECT_EQ(m.setOrigin(Eigen::Vector3d(2.0, 0, 0)), Status::kSuccess);
  EXPECT_EQ(m.count(VoxelLabel::kUnknown), 1000u);
  EXPECT_EQ(m.labelAt(Eigen::Vector3d(2.05, 0.05, 0.05)), VoxelLabel::kUnknown);
}

TEST(VoxelObstacleModel, ObstaclePolicy) {
  // The conservative default: occupied, occluded and unknown are obstacles; the named less
  // conservative choice frees unknown space only.
  EXPECT_TRUE(isObstacle(VoxelLabel::kOccupied));
  EXPECT_TRUE(isObstacle(VoxelLabel::kOccluded));
  EXPECT_TRUE(isObstacle(VoxelLabel::kUnknown));
  EXPECT_FALSE(isObstacle(VoxelLabel::kFree));
  EXPECT_TRUE(isObstacle(VoxelLabel::kOccupied, UnknownSpace::kFreeLessConservative));
  EXPECT_TRUE(isObstacle(VoxelLabel::kOccluded, UnknownSpace::kFreeLessConservative));
  EXPECT_FALSE(isObstacle(VoxelLabel::kUnknown, UnknownSpace::kFreeLessConservative));
  EXPECT_FALSE(isObstacle(VoxelLabel::kFree, UnknownSpace::kFreeLessConservative));

  VoxelObstacleModel m(smallGrid());
  m.fill(VoxelLabel::kFree);
  m.setLabel(Eigen::Vector3i(4, 4, 4), VoxelLabel::kUnknown);
  m.setLabel(Eigen::Vector3i(5, 4, 4), VoxelLabel::kOccupied);
  m.setLabel(Eigen::Vector3i(6, 4, 4), VoxelLabel::kOccluded);
  m.setLabel(Eigen::Vector3i(7, 4, 4), VoxelLabel::kUnknown);
  m.setRobot(Eigen::Vector3i(7, 4, 4));
  EXPECT_EQ(m.countObstacles(), 3u);
  EXPECT_EQ(m.countObstacles(UnknownSpace::kFreeLessConservative), 2u);
  EXPECT_TRUE(m.isObstacle(Eigen::Vector3i(4, 4, 4)));
  EXPECT_FALSE(m.isObstacle(Eigen::Vector3i(4, 4, 4), UnknownSpace::kFreeLessConservative));
  EXPECT_FALSE(m.isObstacle(Eigen::Vector3i(7, 4, 4)));  // robot voxel, unknown
  // Outside the grid is unknown.
  EXPECT_TRUE(m.isObstacle(Eigen::Vector3i(-1, 4, 4)));
  EXPECT_FALSE(m.isObstacle(Eigen::Vector3i(-1, 4, 4), UnknownSpace::kFreeLessConservative));
  EXPECT_TRUE(m.isObstacleAt(Eigen::Vector3d(3.0, 0.0, 0.0)));
  EXPECT_TRUE(m.isObstacleAt(Eigen::Vector3d(-0.45, -0.05, 0.45)));   // voxel (5, 4, 4)
  EXPECT_FALSE(m.isObstacleAt(Eigen::Vector3d(-0.25, -0.05, 0.45)));  // voxel (7, 4, 4)
}

TEST(VoxelModelPool, ExhaustionReleaseAndReset) {
  VoxelModelPool pool(smallGrid(), 2);
  EXPECT_EQ(pool.capacity(), 2u);
  EXPECT_EQ(pool.available(), 2u);
  VoxelModelWriter w1, w2, w3;
  ASSERT_EQ(pool.acquire(w1), Status::kSuccess);
  ASSERT_EQ(pool.acquire(w2), Status::kSuccess);
  EXPECT_NE(&w1.model(), &w2.model());
  EXPECT_EQ(pool.available(), 0u);
  EXPECT_EQ(pool.acquire(w3), Status::kNoSolution);
  EXPECT_FALSE(w3);

  w1->setLabel(Eigen::Vector3i(1, 1, 1), VoxelLabel::kOccupied);
  w1->setStamp(3.0, 7);
  const VoxelObstacleModel* buffer1 = &w1.model();
  std::shared_ptr<const VoxelObstacleModel> snap = w1.publish();
  EXPECT_FALSE(w1);
  ASSERT_TRUE(snap);
  EXPECT_EQ(snap->label(Eigen::Vector3i(1, 1, 1)), VoxelLabel::kOccupied);
  EXPECT_EQ(snap->sequence(), 7u);
  std::shared_ptr<const VoxelObstacleModel> reader2 = snap;  // a second reader
  EXPECT_EQ(pool.acquire(w3), Status::kNoSolution);          // still held by readers
  snap.reset();
  EXPECT_EQ(pool.acquire(w3), Status::kNoSolution);  // one reader left
  reader2.reset();
  EXPECT_EQ(pool.available(), 1u);
  ASSERT_EQ(pool.acquire(w3), Status::kSuccess);  // the buffer is back ...
  EXPECT_EQ(&w3.model(), buffer1);
  EXPECT_EQ(w3->label(Eigen::Vector3i(1, 1, 1)), VoxelLabel::kUnknown);  // ... reset
  EXPECT_TRUE(std::isnan(w3->stamp()));
  EXPECT_EQ(w3->sequence(), 0u);

  // A writer dropped without publishing gives its buffer back.
  w2.release();
  EXPECT_EQ(pool.available(), 1u);
  {
    VoxelModelWriter scoped;
    ASSERT_EQ(pool.acquire(scoped), Status::kSuccess);
  }
  EXPECT_EQ(pool.available(), 1u);

  // reset = false keeps the previous snapshot's contents.
  w3->setLabel(Eigen::Vector3i(2, 2, 2), VoxelLabel::kFree);
  std::shared_ptr<const VoxelObstacleModel> s3 = w3.publish();
  s3.reset();
  w2.release();
  VoxelModelWriter a, b;
  ASSERT_EQ(pool.acquire(a, false), Status::kSuccess);
  ASSERT_EQ(pool.acquire(b, false), Status::kSuccess);
  const bool kept = a->label(Eigen::Vector3i(2, 2, 2)) == VoxelLabel::kFree ||
                    b->label(Eigen::Vector3i(2, 2, 2)) == VoxelLabel::kFree;
  EXPECT_TRUE(kept);
}

TEST(VoxelModelPool, AcquireMovesTheGridAndDoesNotAllocate) {
  VoxelModelPool pool(smallGrid(), 3);
  VoxelModelWriter w;
  std::shared_ptr<const VoxelObstacleModel> held;
  // Warm-up: one full cycle.
  ASSERT_EQ(pool.acquire(w), Status::kSuccess);
  held = w.publish();
  held.reset();
  EXPECT_EQ(pool.setOrigin(Eigen::Vector3d(std::nan(""), 0, 0)), Status::kInvalidInput);
  EXPECT_EQ(pool.setOrigin(Eigen::Vector3d(0.5, 0.0, 0.0)), Status::kSuccess);
  const long before = test::allocationCount();
  for (int cycle = 0; cycle < 20; ++cycle) {
    ASSERT_EQ(pool.acquire(w), Status::kSuccess);
    w->setLabel(Eigen::Vector3i(cycle % 20, 0, 0), VoxelLabel::kOccupied);
    w->setStamp(0.033 * cycle, static_cast<std::uint64_t>(cycle));
    held = w.publish();
    std::shared_ptr<const VoxelObstacleModel> copy = held;  // readers copy the pointer
    EXPECT_EQ(copy->grid().origin.x(), 0.5);
    EXPECT_EQ(copy->count(VoxelLabel::kOccupied), 1u);
  }
  EXPECT_EQ(test::allocationCount() - before, 0);
}

TEST(VoxelModelPool, BuffersOutliveThePool) {
  std::shared_ptr<const VoxelObstacleModel> snap;
  {
    VoxelModelPool pool(smallGrid(), 1);
    VoxelModelWriter w;
    ASSERT_EQ(pool.acquire(w), Status::kSuccess);
    w->setLabel(Eigen::Vector3i(3, 3, 3), VoxelLabel::kOccluded);
    snap = w.publish();
  }
  EXPECT_EQ(snap->label(Eigen::Vector3i(3, 3, 3)), VoxelLabel::kOccluded);
}

// Random labels (and robot flags) with a fixed seed.
VoxelObstacleModel randomModel(const VoxelGridSpec& grid, std::uint64_t seed) {
  VoxelObstacleModel m(grid);
  Rng rng(seed);
  for (std::size_t i = 0; i < m.numVoxels(); ++i) {
    m.setLabel(i, static_cast<VoxelLabel>(rng.index(4)));
    if (rng.uniform01() < 0.05) m.setRobot(i);
  }
  return m;
}

std::string tempPath(const std::string& name) {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir != nullptr ? dir : "/tmp") + "/safemanip_" + name + "_" +
         std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + ".bt";
}

TEST(VoxelObstacleModel, BinaryExportRoundTripIsVoxelByVoxel) {
  const std::uint64_t seed = 20240611;
  SCOPED_TRACE("seed " + std::to_string(seed));
  VoxelGridSpec g;
  g.origin = Eigen::Vector3d(-0.8, -0.45, 0.1);  // multiples of 0.05: aligned with OctoMap
  g.resolution = 0.05;
  g.size = Eigen::Vector3i(17, 12, 9);
  const VoxelObstacleModel m = randomModel(g, seed);
  const std::string path = tempPath("roundtrip");
  m.writeBinary(path);
  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary(path));
  std::remove(path.c_str());
  EXPECT_DOUBLE_EQ(tree.getResolution(), 0.05);
  std::size_t occupied = 0, free = 0, unknown = 0;
  for (std::size_t i = 0; i < m.numVoxels(); ++i) {
    const Eigen::Vector3i idx = m.voxelIndex(i);
    const Eigen::Vector3d c = m.voxelCenter(idx);
    const octomap::OcTreeNode* node = tree.search(c.x(), c.y(), c.z());
    const VoxelLabel label = m.label(idx);
    const bool robot = m.isRobot(idx);
    if (!robot && (label == VoxelLabel::kOccupied || label == VoxelLabel::kOccluded)) {
      ASSERT_NE(node, nullptr) << "voxel " << idx.transpose();
      EXPECT_TRUE(tree.isNodeOccupied(node)) << "voxel " << idx.transpose();
      ++occupied;
    } else if (robot || label == VoxelLabel::kFree) {
      ASSERT_NE(node, nullptr) << "voxel " << idx.transpose();
      EXPECT_FALSE(tree.isNodeOccupied(node)) << "voxel " << idx.transpose();
      ++free;
    } else {
      EXPECT_EQ(node, nullptr) << "unknown voxel " << idx.transpose() << " was exported";
      ++unknown;
    }
  }
  // Nothing else is in the tree: its leaf volume equals the known voxels.
  double occupied_volume = 0.0, free_volume = 0.0;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    const double v = std::pow(it.getSize() / 0.05, 3);
    (tree.isNodeOccupied(*it) ? occupied_volume : free_volume) += v;
  }
  EXPECT_NEAR(occupied_volume, static_cast<double>(occupied), 1e-6);
  EXPECT_NEAR(free_volume, static_cast<double>(free), 1e-6);
  EXPECT_GT(occupied, 100u);
  EXPECT_GT(unknown, 100u);
}

TEST(VoxelObstacleModel, UnalignedExportIsConservative) {
  const std::uint64_t seed = 77;
  SCOPED_TRACE("seed " + std::to_string(seed));
  VoxelGridSpec g;
  g.origin = Eigen::Vector3d(0.013, -0.021, 0.04);  // not multiples of 0.05
  g.resolution = 0.05;
  g.size = Eigen::Vector3i(8, 7, 6);
  VoxelObstacleModel m(g);
  Rng rng(seed);
  for (std::size_t i = 0; i < m.numVoxels(); ++i) {
    const double u = rng.uniform01();
    m.setLabel(
        i, u < 0.7 ? VoxelLabel::kFree : (u < 0.8 ? VoxelLabel::kUnknown : VoxelLabel::kOccupied));
  }
  const std::unique_ptr<octomap::OcTree> tree = m.toOcTree();
  // Every OctoMap leaf: free only if every model voxel it overlaps is free (and it is inside the
  // grid); every obstacle voxel is covered by occupied leaves only.
  const double res = 0.05;
  auto overlaps = [&](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                      const Eigen::Vector3i& v) {
    const Eigen::Vector3d vlo = g.origin + res * v.cast<double>();
    const Eigen::Vector3d vhi = vlo.array() + res;
    return ((lo.array() < vhi.array() - 1e-9) && (hi.array() > vlo.array() + 1e-9)).all();
  };
  std::size_t leaves = 0;
  for (auto it = tree->begin_leafs(); it != tree->end_leafs(); ++it) {
    ++leaves;
    const double h = 0.5 * it.getSize();
    const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
    const Eigen::Vector3d lo = c.array() - h, hi = c.array() + h;
    const bool occ = tree->isNodeOccupied(*it);
    bool any_obstacle = false, all_free = true;
    const bool inside =
        ((lo - g.origin).array() >= -1e-9).all() && ((g.maxCorner() - hi).array() >= -1e-9).all();
    for (std::size_t i = 0; i < m.numVoxels(); ++i) {
      const Eigen::Vector3i v = m.voxelIndex(i);
      if (!overlaps(lo, hi, v)) continue;
      any_obstacle = any_obstacle || m.isObstacle(v);
      all_free = all_free && m.label(v) == VoxelLabel::kFree;
    }
    if (occ) {
      EXPECT_TRUE(any_obstacle) << "leaf at " << c.transpose();
    } else {
      EXPECT_TRUE(all_free && inside) << "free leaf at " << c.transpose();
    }
  }
  EXPECT_GT(leaves, 100u);
  for (std::size_t i = 0; i < m.numVoxels(); ++i) {
    const Eigen::Vector3i v = m.voxelIndex(i);
    if (m.label(v) != VoxelLabel::kOccupied) continue;
    // Probe the voxel's 8 sub-cube centres: each lies in an occupied OctoMap voxel.
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d p =
          g.origin +
          res * (v.cast<double>() + Eigen::Vector3d((c & 1) ? 0.75 : 0.25, (c & 2) ? 0.75 : 0.25,
                                                    (c & 4) ? 0.75 : 0.25));
      const octomap::OcTreeNode* node = tree->search(p.x(), p.y(), p.z());
      ASSERT_NE(node, nullptr);
      EXPECT_TRUE(tree->isNodeOccupied(node));
    }
  }
}

TEST(VoxelObstacleModel, WriteBinaryReportsTheFile) {
  const VoxelObstacleModel m(smallGrid());
  EXPECT_THROW_WITH(m.writeBinary("/nonexistent-directory/model.bt"), FileError,
                    "/nonexistent-directory/model.bt");
}

}  // namespace
}  // namespace safemanip
