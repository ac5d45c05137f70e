// The 2.5D obstacle grid: insertion filters, outlier removal, clustering, features, static map.
#include <gtest/gtest.h>

#include <cmath>

#include "safemanip/core/error.hpp"
#include "safemanip/tracking/obstacle_grid.hpp"

namespace safemanip {
namespace {

ObstacleGrid makeGrid(ObstacleGridOptions o = {}) {
  return ObstacleGrid(o, {{"laser", TrackingSensorKind::kLaser2D, 0.0},
                          {"cloud", TrackingSensorKind::kPointCloud3D, 0.0}});
}

/// A dense patch of points: a square of side `side` about (x, y) at height z, `n` x `n` points.
void addPatch(ObstacleGrid& g, double x, double y, double z, double side, int n) {
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      g.addPoint(Eigen::Vector3d(x - side / 2 + side * (i + 0.5) / n,
                                 y - side / 2 + side * (j + 0.5) / n, z));
    }
  }
}

TEST(ObstacleGrid, GeometryOfDefaultGrid) {
  ObstacleGrid g = makeGrid();
  EXPECT_EQ(g.cellsX(), 200);
  EXPECT_EQ(g.cellsY(), 200);
  EXPECT_TRUE(g.origin().isApprox(Eigen::Vector2d(-5.0, -5.0)));
  int ix = 0, iy = 0;
  ASSERT_TRUE(g.cellOf(Eigen::Vector2d(0.01, -0.01), ix, iy));
  EXPECT_EQ(ix, 100);
  EXPECT_EQ(iy, 99);
  EXPECT_TRUE(g.cellCenter(ix, iy).isApprox(Eigen::Vector2d(0.025, -0.025)));
  EXPECT_FALSE(g.cellOf(Eigen::Vector2d(5.01, 0.0), ix, iy));
}

TEST(ObstacleGrid, InsertsOnlyPointsBetweenFloorAndCeiling) {
  ObstacleGrid g = makeGrid();
  ASSERT_EQ(g.beginFrame(0, 1.0, Eigen::Vector3d::Zero()), Status::kSuccess);
  EXPECT_FALSE(g.addPoint(Eigen::Vector3d(1.0, 1.0, 0.02)));  // floor
  EXPECT_FALSE(g.addPoint(Eigen::Vector3d(1.0, 1.0, 2.6)));   // above the ceiling
  EXPECT_FALSE(g.addPoint(Eigen::Vector3d(std::nan(""), 1.0, 1.0)));
  EXPECT_FALSE(g.addPoint(Eigen::Vector3d(6.0, 1.0, 1.0)));  // outside
  EXPECT_TRUE(g.addPoint(Eigen::Vector3d(1.01, 1.01, 0.3)));
  EXPECT_TRUE(g.addPoint(Eigen::Vector3d(1.02, 1.02, 0.3)));
  ASSERT_EQ(g.endFrame(), Status::kSuccess);
  int ix = 0, iy = 0;
  ASSERT_TRUE(g.cellOf(Eigen::Vector2d(1.01, 1.01), ix, iy));
  EXPECT_EQ(g.pointCount(0, ix, iy), 2);
  EXPECT_EQ(g.occupiedCells(0), 1);
  EXPECT_EQ(g.addPoint(Eigen::Vector3d(1.0, 1.0, 1.0)), false);  // no frame open
}

TEST(ObstacleGrid, RemovesIsolatedSparseCells) {
  ObstacleGrid g = makeGrid();
  g.beginFrame(0, 1.0, Eigen::Vector3d::Zero());
  g.addPoint(Eigen::Vector3d(2.01, 2.01, 0.3));  // 1 point, isolated: outlier
  g.addPoint(Eigen::Vector3d(-2.01, 2.01, 0.3));  // 2 points in one cell: kept
  g.addPoint(Eigen::Vector3d(-2.02, 2.02, 0.3));
  g.addPoint(Eigen::Vector3d(0.01, 0.01, 0.3));  // 1 point with an occupied neighbour: kept
  g.addPoint(Eigen::Vector3d(0.06, 0.01, 0.3));
  g.endFrame();
  EXPECT_EQ(g.occupiedCells(0), 3);
  int ix = 0, iy = 0;
  g.cellOf(Eigen::Vector2d(2.01, 2.01), ix, iy);
  EXPECT_EQ(g.pointCount(0, ix, iy), 0);
}

TEST(ObstacleGrid, LegsFormOneHypothesisTwoPeopleTwo) {
  ObstacleGridOptions o;
  o.min_hypothesis_points = 3;
  ObstacleGrid g = makeGrid(o);
  g.beginFrame(0, 1.0, Eigen::Vector3d(0.0, -3.0, 0.3));
  // Two legs 0.12 m wide with a 0.12 m gap (centres 0.24 m apart): one blob.
  addPatch(g, -0.12, 0.0, 0.3, 0.12, 6);
  addPatch(g, 0.12, 0.0, 0.3, 0.12, 6);
  // Another object 1 m away with a gap of about 0.8 m: a second blob.
  addPatch(g, 1.1, 0.0, 0.3, 0.1, 5);
  g.endFrame();
  std::vector<Hypothesis> h;
  ASSERT_EQ(g.extractHypotheses(0, h), Status::kSuccess);
  ASSERT_EQ(h.size(), 2u);
  const Hypothesis& legs = h[0].points == 72 ? h[0] : h[1];
  const Hypothesis& other = h[0].points == 72 ? h[1] : h[0];
  EXPECT_EQ(legs.points, 72);
  EXPECT_EQ(other.points, 25);
  // Symmetric patches: the centroid is at the middle; the offset is 0 for this sensor.
  EXPECT_NEAR(legs.centroid.x(), 0.0, 1e-6);
  EXPECT_NEAR(legs.centroid.y(), 0.0, 1e-6);
  // Radius: farthest cell centre plus half a cell diagonal. The outermost cells are centred at
  // |x| = 0.175, |y| = 0.025.
  EXPECT_NEAR(legs.radius, std::hypot(0.175, 0.025) + 0.025 * std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(legs.min_corner.x(), -0.2, 1e-9);
  EXPECT_NEAR(legs.max_corner.x(), 0.2, 1e-9);
  EXPECT_FALSE(legs.hasHeight());
  // Range-normalised density: each point weighs its range from the sensor.
  EXPECT_TRUE(legs.features.measured(0));
  EXPECT_FALSE(legs.features.measured(1));

  // With plain 8-connectivity the legs separate.
  ObstacleGridOptions o8 = o;
  o8.cluster_link_distance = 0.05;
  ObstacleGrid g8 = makeGrid(o8);
  g8.beginFrame(0, 1.0, Eigen::Vector3d(0.0, -3.0, 0.3));
  addPatch(g8, -0.12, 0.0, 0.3, 0.12, 6);
  addPatch(g8, 0.12, 0.0, 0.3, 0.12, 6);
  g8.endFrame();
  ASSERT_EQ(g8.extractHypotheses(0, h), Status::kSuccess);
  EXPECT_EQ(h.size(), 2u);
}

TEST(ObstacleGrid, DensityIsRangeNormalised) {
  ObstacleGrid g = makeGrid();
  g.beginFrame(0, 1.0, Eigen::Vector3d(0.0, 0.0, 0.3));
  for (int i = 0; i < 4; ++i) g.addPoint(Eigen::Vector3d(2.01 + 0.01 * i, 0.01, 0.3));  // 1 cell
  g.endFrame();
  std::vector<Hypothesis> h;
  g.extractHypotheses(0, h);
  ASSERT_EQ(h.size(), 1u);
  // Four points at ranges 2.01 .. 2.04 m in one cell (2D sensor: exponent 1).
  EXPECT_NEAR(h[0].features.density[0], 2.01 + 2.02 + 2.03 + 2.04, 1e-4);
}

TEST(ObstacleGrid, HeightsAndOtherSensorsFeaturesWithinFusionWindow) {
  ObstacleGrid g = makeGrid();
  // The 3D sensor sees a column up to 1.7 m at t = 1.00.
  g.beginFrame(1, 1.0, Eigen::Vector3d(0.0, 0.0, 1.0));
  for (double z = 0.2; z <= 1.7001; z += 0.1) addPatch(g, 2.0, 0.0, z, 0.2, 4);
  g.endFrame();
  // The laser sees its legs at t = 1.03.
  g.beginFrame(0, 1.03, Eigen::Vector3d(0.0, 0.0, 0.3));
  addPatch(g, 2.0, 0.0, 0.3, 0.1, 4);
  g.endFrame();
  std::vector<Hypothesis> h;
  g.extractHypotheses(0, h);
  ASSERT_EQ(h.size(), 1u);
  EXPECT_NEAR(h[0].height, 1.7, 1e-5);
  EXPECT_TRUE(h[0].features.measured(1));
  EXPECT_EQ(h[0].sensor, 0);
  EXPECT_DOUBLE_EQ(h[0].stamp, 1.03);

  // A 3D layer older than the fusion window does not contribute.
  g.beginFrame(0, 1.5, Eigen::Vector3d(0.0, 0.0, 0.3));
  addPatch(g, 2.0, 0.0, 0.3, 0.1, 4);
  g.endFrame();
  g.extractHypotheses(0, h);
  ASSERT_EQ(h.size(), 1u);
  EXPECT_FALSE(h[0].hasHeight());
  EXPECT_FALSE(h[0].features.measured(1));
}

TEST(ObstacleGrid, CentroidOffsetMovesAwayFromSensor) {
  ObstacleGrid g(ObstacleGridOptions{}, {{"laser", TrackingSensorKind::kLaser2D, 0.05}});
  g.beginFrame(0, 1.0, Eigen::Vector3d(0.0, 0.0, 0.3));
  addPatch(g, 3.0, 0.0, 0.3, 0.1, 4);
  g.endFrame();
  std::vector<Hypothesis> h;
  g.extractHypotheses(0, h);
  ASSERT_EQ(h.size(), 1u);
  EXPECT_NEAR(h[0].raw_centroid.x(), 3.0, 1e-6);
  EXPECT_NEAR(h[0].centroid.x(), 3.05, 1e-6);
  EXPECT_NEAR(h[0].centroid.y(), 0.0, 1e-6);
}

TEST(ObstacleGrid, StaticFootprintCellsFormNoHypotheses) {
  ObstacleGrid g = makeGrid();
  // A workbench 1 m x 0.5 m at (1, 1) rotated by 90 degrees: covers x in [0.75, 1.25],
  // y in [0.5, 1.5] (plus the 0.05 m margin).
  g.setStaticFootprints({{Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(1.0, 0.5), M_PI / 2}});
  int ix = 0, iy = 0;
  g.cellOf(Eigen::Vector2d(1.2, 1.45), ix, iy);
  EXPECT_TRUE(g.isStatic(ix, iy));
  g.cellOf(Eigen::Vector2d(1.4, 1.0), ix, iy);
  EXPECT_FALSE(g.isStatic(ix, iy));
  g.beginFrame(0, 1.0, Eigen::Vector3d::Zero());
  addPatch(g, 1.0, 1.0, 0.5, 0.3, 6);   // on the bench
  addPatch(g, -1.0, 1.0, 0.5, 0.2, 4);  // a person elsewhere
  g.endFrame();
  std::vector<Hypothesis> h;
  g.extractHypotheses(0, h);
  ASSERT_EQ(h.size(), 1u);
  EXPECT_NEAR(h[0].centroid.x(), -1.0, 1e-6);
}

TEST(ObstacleGrid, RecentringClearsAndSnaps) {
  ObstacleGrid g = makeGrid();
  g.beginFrame(0, 1.0, Eigen::Vector3d::Zero());
  addPatch(g, 1.0, 1.0, 0.5, 0.2, 4);
  g.endFrame();
  ASSERT_EQ(g.setCenter(Eigen::Vector2d(3.01, -1.02)), Status::kSuccess);
  EXPECT_TRUE(g.center().isApprox(Eigen::Vector2d(3.0, -1.0)));
  EXPECT_EQ(g.occupiedCells(0), 0);
  EXPECT_TRUE(std::isnan(g.layerStamp(0)));
  EXPECT_EQ(g.setCenter(Eigen::Vector2d(std::nan(""), 0.0)), Status::kInvalidInput);
  EXPECT_TRUE(g.center().isApprox(Eigen::Vector2d(3.0, -1.0)));
}

TEST(ObstacleGrid, RejectsBadConfiguration) {
  ObstacleGridOptions o;
  o.resolution = -0.05;
  EXPECT_THROW(makeGrid(o), InvalidArgumentError);
  try {
    ObstacleGrid g(ObstacleGridOptions{}, {{"a", TrackingSensorKind::kLaser2D, 0.0},
                                           {"a", TrackingSensorKind::kLaser2D, 0.0}});
    FAIL() << "duplicate id accepted";
  } catch (const InvalidArgumentError& e) {
    EXPECT_NE(std::string(e.what()).find("'a'"), std::string::npos) << e.what();
  }
  ObstacleGrid g = makeGrid();
  EXPECT_THROW(g.setStaticFootprints({{Eigen::Vector2d(0, 0), Eigen::Vector2d(-1, 1), 0.0}}),
               InvalidArgumentError);
  EXPECT_EQ(g.beginFrame(5, 1.0, Eigen::Vector3d::Zero()), Status::kInvalidInput);
  EXPECT_EQ(g.endFrame(), Status::kInvalidInput);
  std::vector<Hypothesis> h;
  EXPECT_EQ(g.extractHypotheses(-1, h), Status::kInvalidInput);
}

}  // namespace
}  // namespace safemanip
