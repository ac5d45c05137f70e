// The workspace monitor is conservative over randomized simulated scenes (people standing,
// walking and reaching between a Kinect and the arm, boxes on the floor and on tables, thin
// poles, random robot poses, lasers and Kinects): no voxel that a true obstacle intersects is
// free, the distances are at most the true ones plus a voxel diagonal, and the price of safety
// (truly free space not labelled free) is reported. The full evaluation over hundreds of seeds is
// benchmarks/monitoring/eval_monitoring.

#include <gtest/gtest.h>

#include <cstdio>
#include <variant>
#include <vector>

#include "monitoring/random_scenes.hpp"

namespace safemanip {
namespace {

using testing::RandomScene;
using testing::RandomSceneGenerator;
using testing::SceneEvaluation;

const RandomSceneGenerator& generator() {
  static const RandomSceneGenerator g;
  return g;
}

TEST(ConservativeMonitoring, GeneratorIsDeterministicAndKeepsTheMargin) {
  for (std::uint64_t seed : {3ULL, 17ULL}) {
    const RandomScene a = generator().generate(seed);
    const RandomScene b = generator().generate(seed);
    EXPECT_EQ(sim::toYaml(a.scene), sim::toYaml(b.scene)) << "seed " << seed;
    EXPECT_EQ(a.sensor_ids, b.sensor_ids) << "seed " << seed;
    // The simulator's own ground truth confirms the margin between robot and obstacles.
    const sim::GroundTruth truth = a.world->truth();
    for (const sim::BodyTruth& body : truth.bodies) {
      EXPECT_GE(body.robot_distance, testing::kObstacleMargin) << "seed " << seed << " " << body.name;
    }
    for (std::size_t i = 0; i < truth.objects.size(); ++i) {
      if (a.scene.objects[i].kind == sim::ObjectKind::kFloor) continue;
      EXPECT_GE(truth.objects[i].robot_distance, testing::kObstacleMargin)
          << "seed " << seed << " " << truth.objects[i].name;
    }
  }
}

// The exact base-frame truth of the check agrees with the simulator's world-grid occupancy where
// both apply (a grid-aligned base pose with a yaw that is a multiple of pi / 2).
TEST(ConservativeMonitoring, ExactTruthMatchesTheSimulatorsOccupancyForAnAlignedBase) {
  std::uint64_t seed = 0;
  RandomScene rs = generator().generate(seed);
  while (!rs.aligned_base) rs = generator().generate(++seed);
  sim::SimWorld& world = *rs.world;
  const Eigen::Isometry3d world_T_base = worldTBase(world.model(), world.robot().position());
  WorkspaceMonitorOptions options;
  const VoxelGridSpec g =
      VoxelGridSpec::around(options.volume_center, options.volume_extent, options.resolution);
  std::vector<int> mine(g.numVoxels(), -1);
  std::vector<const sim::Primitive*> obstacles;
  for (const sim::Primitive& p : world.geometry().primitives) {
    if (p.owner != sim::Owner::kRobot) obstacles.push_back(&p);
  }
  const Eigen::Isometry3d base_T_world = world_T_base.inverse();
  testing::detail::markIntersected(
      g, obstacles.size(),
      [&](std::size_t i, const Shape*& s, Eigen::Isometry3d& T, double& pad) {
        s = obstacles[i]->shape;
        T = base_T_world * obstacles[i]->world_T_shape;
        pad = 0.0;
      },
      mine);
  // The simulator's grid over the same cubes in the world frame.
  const Eigen::Vector3d a = world_T_base * g.origin, b = world_T_base * g.maxCorner();
  const Eigen::Vector3d lo = a.cwiseMin(b);
  // A quarter turn swaps the grid's x and y extents in the world.
  const Eigen::Vector3i wsize = std::abs(world_T_base.linear()(0, 0)) > 0.5
                                    ? g.size
                                    : Eigen::Vector3i(g.size.y(), g.size.x(), g.size.z());
  const std::vector<std::uint8_t> theirs = world.occupancy(lo, g.resolution, wsize);
  std::size_t occupied = 0, differ = 0;
  for (std::size_t k = 0; k < g.numVoxels(); ++k) {
    const int x = static_cast<int>(k % static_cast<std::size_t>(g.size.x()));
    const int y = static_cast<int>((k / static_cast<std::size_t>(g.size.x())) %
                                   static_cast<std::size_t>(g.size.y()));
    const int z = static_cast<int>(k / (static_cast<std::size_t>(g.size.x()) * g.size.y()));
    const Eigen::Vector3d c =
        world_T_base * (g.origin + g.resolution * (Eigen::Vector3d(x, y, z).array() + 0.5).matrix());
    const Eigen::Vector3i w = ((c - lo) / g.resolution).array().floor().cast<int>();
    ASSERT_TRUE((w.array() >= 0).all() && (w.array() < wsize.array()).all()) << w.transpose();
    const bool t = theirs[static_cast<std::size_t>(w.x()) +
                          static_cast<std::size_t>(wsize.x()) *
                              (static_cast<std::size_t>(w.y()) +
                               static_cast<std::size_t>(wsize.y()) * static_cast<std::size_t>(w.z()))] != 0;
    occupied += t ? 1 : 0;
    if (t != (mine[k] >= 0)) ++differ;
  }
  EXPECT_GT(occupied, 1000U) << "seed " << seed;
  EXPECT_EQ(differ, 0U) << "seed " << seed << ": " << differ << " of " << occupied
                        << " occupied voxels differ";
}

// Runs the check on `seeds` and prints the price of safety.
void checkSeeds(const std::vector<int>& seeds) {
  SceneEvaluation total;
  int distance_checks = 0, distance_checks_unknown = 0;
  double max_excess = -1.0, max_excess_unknown = -1.0;
  for (int seed : seeds) {
    RandomScene rs = generator().generate(static_cast<std::uint64_t>(seed));
    const SceneEvaluation ev = testing::evaluateScene(rs, 10);
    ASSERT_EQ(ev.update_status, Status::kSuccess) << "seed " << seed;
    EXPECT_LT(ev.truth_time_error, 1e-9) << "seed " << seed << ": truth not at the fusion time";
    EXPECT_GT(ev.truly_occupied, 0U) << "seed " << seed;  // every scene has obstacles in the volume
    EXPECT_EQ(ev.violations, 0U) << "seed " << seed << " (" << toString(rs.family)
                                 << "): truly occupied voxels labelled free";
    for (const std::string& r : ev.violation_reports) ADD_FAILURE() << r;
    for (const std::string& r : ev.distance_reports) ADD_FAILURE() << r;
    distance_checks += ev.links_checked;
    distance_checks_unknown += ev.links_checked_unknown;
    max_excess = std::max(max_excess, ev.max_excess);
    max_excess_unknown = std::max(max_excess_unknown, ev.max_excess_unknown);
    total.truly_free += ev.truly_free;
    total.free_occupied += ev.free_occupied;
    total.free_occluded += ev.free_occluded;
    total.free_unknown += ev.free_unknown;
    total.free_in_view += ev.free_in_view;
    total.in_view_occupied += ev.in_view_occupied;
    total.in_view_occluded += ev.in_view_occluded;
    total.in_view_unknown += ev.in_view_unknown;
    std::printf("seed %d %-8s base %s, %d people (%d reaching, %d walking), %d boxes, %d poles, "
                "%zu sensors: violations %zu, price of safety %.3f (in view %.3f)\n",
                seed, toString(rs.family), rs.aligned_base ? "aligned" : "rotated",
                rs.num_people, rs.num_reaching, rs.num_walking, rs.num_boxes, rs.num_poles,
                rs.sensor_ids.size(), ev.violations, ev.priceOfSafety(), ev.priceOfSafetyInView());
  }
  // The distance bound was exercised, not vacuous.
  EXPECT_GT(distance_checks, 0);
  EXPECT_GT(distance_checks_unknown, 0);
  ASSERT_GT(total.truly_free, 0U);
  std::printf(
      "price of safety over %d scenes: of the truly free voxels %.3f occupied, %.3f occluded, "
      "%.3f unknown (sum %.3f); of those in a free-space sensor's view: %.3f occupied, %.3f "
      "occluded, %.3f unknown (sum %.3f); distance excess max %.4f m (obstacles), %.4f m "
      "(including unknown), bound %.4f m\n",
      static_cast<int>(seeds.size()), total.fraction(total.free_occupied, total.truly_free),
      total.fraction(total.free_occluded, total.truly_free),
      total.fraction(total.free_unknown, total.truly_free), total.priceOfSafety(),
      total.fraction(total.in_view_occupied, total.free_in_view),
      total.fraction(total.in_view_occluded, total.free_in_view),
      total.fraction(total.in_view_unknown, total.free_in_view), total.priceOfSafetyInView(),
      max_excess, max_excess_unknown, std::sqrt(3.0) * 0.05);
  // Some truly free space in view is certified free (the check is not passed by labelling
  // everything obstacle).
  EXPECT_LT(total.priceOfSafetyInView(), 1.0);
}

// Few seeds here (ctest stays fast); eval_monitoring runs hundreds. Seeds 0 - 4 are one scene of
// each family with all four sensors, seed 5 people seen by the two Kinects alone.
TEST(ConservativeMonitoring, NoTrueObstacleIsFreeAmongPeopleStandingWalkingAndReaching) {
  checkSeeds({0, 1, 5});
}

TEST(ConservativeMonitoring, NoTrueObstacleIsFreeAmongBoxesPolesAndMixedClutter) {
  checkSeeds({2, 3, 4});
}

// Negative control: the check finds what a wrong monitor gets wrong. With the Kinects' depths
// scaled 20 % too long (a depth calibration error far beyond every noise margin), the certified
// free space reaches into the surfaces they see, and the check reports those voxels.
TEST(ConservativeMonitoring, TheCheckCatchesAMiscalibratedDepthScale) {
  std::size_t violations = 0;
  for (const std::uint64_t seed : {0U, 1U, 4U}) {  // scenes with people before the Kinects
    RandomScene rs = generator().generate(seed);
    const SceneEvaluation ev = testing::evaluateScene(rs, 1, [](SensorFrame& frame) {
      if (auto* image = std::get_if<DepthImage>(&frame)) {
        for (float& d : image->depth) d *= 1.2f;  // a depth scale 20 % too long
      }
    });
    ASSERT_EQ(ev.update_status, Status::kSuccess);
    violations += ev.violations;
    if (!ev.violation_reports.empty()) {
      std::printf("negative control (Kinect depths 20 %% too long), seed %llu: %zu violations, e.g. %s\n",
                  static_cast<unsigned long long>(seed), ev.violations,
                  ev.violation_reports[0].c_str());
    }
  }
  EXPECT_GT(violations, 0U);
}

}  // namespace
}  // namespace safemanip
