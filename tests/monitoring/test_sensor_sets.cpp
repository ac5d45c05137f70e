// Per-sensor voxel sets (P, O, R, V, F) of depth images, laser scans and point clouds, checked
// against an independent brute force over every pixel / beam, analytic scenes and the simulator.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "common/test_helpers.hpp"
#include "safemanip/core/error.hpp"
#include "safemanip/core/kinematic_tree.hpp"
#include "safemanip/core/random.hpp"
#include "safemanip/core/resources.hpp"
#include "safemanip/monitoring/sensor_sets.hpp"
#include "safemanip/sim/scene.hpp"
#include "safemanip/sim/sim_world.hpp"

namespace safemanip {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// ---- scene helpers ------------------------------------------------------------------------------

// An axis-aligned box [lo, hi] in the world.
struct Box {
  Eigen::Vector3d lo, hi;
};

// Entry parameter of the ray o + t d into the box, or +inf.
double rayBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Box& b) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-15) {
      if (o[a] < b.lo[a] || o[a] > b.hi[a]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double ta = (b.lo[a] - o[a]) / d[a], tb = (b.hi[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1 ? t0 : std::numeric_limits<double>::infinity();
}

// Entry parameter of the ray into the vertical cylinder of radius r about (cx, cy), or +inf.
double rayPole(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double cx, double cy, double r) {
  const double ox = o.x() - cx, oy = o.y() - cy;
  const double a = d.x() * d.x() + d.y() * d.y();
  const double b = 2.0 * (ox * d.x() + oy * d.y());
  const double c = ox * ox + oy * oy - r * r;
  const double disc = b * b - 4.0 * a * c;
  if (a < 1e-15 || disc < 0.0) return std::numeric_limits<double>::infinity();
  const double t = (-b - std::sqrt(disc)) / (2.0 * a);
  return t > 0.0 ? t : std::numeric_limits<double>::infinity();
}

// Optical frame at `eye` looking at `target` (z forward, x right, y down; world z up).
Eigen::Isometry3d lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

// A fixed robot: one box link (the "known robot" of the paper's figure) and a prismatic joint to
// a link without geometry.
std::shared_ptr<KinematicTreeModel> boxRobot(const Box& box) {
  KinematicTreeDescription d;
  d.name = "box_robot";
  KinematicTreeDescription::Link base;
  base.name = "base";
  CollisionGeometry g;
  g.shape = Shape::box(box.hi - box.lo);
  g.link_T_shape.translation() = 0.5 * (box.lo + box.hi);
  base.collision.push_back(g);
  KinematicTreeDescription::Link tip;
  tip.name = "tip";
  tip.parent = "base";
  tip.joint_name = "slide";
  tip.joint = KinematicTreeDescription::JointKind::kPrismatic;
  tip.lower = -1.0;
  tip.upper = 1.0;
  tip.max_velocity = 1.0;
  tip.max_acceleration = 1.0;
  d.links = {base, tip};
  return std::make_shared<KinematicTreeModel>(d);
}

KinematicsData fk(const RobotModel& model) {
  KinematicsData data = model.makeData();
  EXPECT_EQ(model.forwardKinematics(Eigen::VectorXd::Zero(model.numJoints()), data),
            Status::kSuccess);
  return data;
}

// Renders a depth image of the boxes (and poles) for a camera at world_T_cam; `hit` receives
// per pixel -1 (nothing), or the index of the nearest box (poles follow the boxes).
DepthImage render(const CameraIntrinsics& K, const Eigen::Isometry3d& world_T_cam,
                  const std::vector<Box>& boxes, std::vector<int>& hit,
                  const std::vector<Eigen::Vector3d>& poles = {}, double range_max = 4.0) {
  DepthImage img;
  img.intrinsics = K;
  img.range_min = 0.3;
  img.range_max = range_max;
  img.header.world_T_sensor = world_T_cam;
  img.depth.assign(static_cast<std::size_t>(K.width * K.height), kInf);
  hit.assign(img.depth.size(), -1);
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const Eigen::Vector3d dir = world_T_cam.linear() * K.ray(u, v);  // z_cam = 1: t is depth
      double best = std::numeric_limits<double>::infinity();
      int who = -1;
      for (std::size_t b = 0; b < boxes.size(); ++b) {
        const double t = rayBox(world_T_cam.translation(), dir, boxes[b]);
        if (t < best) best = t, who = static_cast<int>(b);
      }
      for (std::size_t p = 0; p < poles.size(); ++p) {
        const double t = rayPole(world_T_cam.translation(), dir, poles[p].x(), poles[p].y(), poles[p].z());
        if (t < best) best = t, who = static_cast<int>(boxes.size() + p);
      }
      const std::size_t idx = static_cast<std::size_t>(v * K.width + u);
      if (best <= range_max) {
        img.depth[idx] = static_cast<float>(best);
        hit[idx] = who;
      }
    }
  }
  return img;
}

// ---- brute force reference of the footprint sets ------------------------------------------------

// The sets of a depth image by the definitions, pixel by pixel: for each voxel its 8 corners are
// projected directly and every pixel of the (pixel-area) footprint is visited.
std::vector<std::uint8_t> bruteForceDepthSets(const DepthImage& img,
                                              const std::vector<RayClass>& cls,
                                              const RangeNoiseBound& noise,
                                              const Eigen::Isometry3d& grid_T_cam,
                                              const VoxelGridSpec& g) {
  const CameraIntrinsics& K = img.intrinsics;
  const int W = K.width, H = K.height;
  std::vector<std::uint8_t> bits(g.numVoxels(), 0);
  auto value = [&](std::size_t p) -> double {
    switch (cls[p]) {
      case RayClass::kInvalid: return -std::numeric_limits<double>::infinity();
      case RayClass::kNoReturn: return img.range_max - noise.at(img.range_max);
      default: return img.depth[p] - noise.at(img.depth[p]);
    }
  };
  // P: the voxel of every obstacle point.
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const std::size_t p = static_cast<std::size_t>(v * W + u);
      if (cls[p] != RayClass::kObstacle) continue;
      const Eigen::Vector3d q = grid_T_cam * (K.ray(u, v) * static_cast<double>(img.depth[p]));
      const Eigen::Vector3d f = (q - g.origin) / g.resolution;
      const Eigen::Vector3i i(static_cast<int>(std::floor(f.x())), static_cast<int>(std::floor(f.y())),
                              static_cast<int>(std::floor(f.z())));
      if ((i.array() < 0).any() || (i.array() >= g.size.array()).any()) continue;
      bits[static_cast<std::size_t>(i.x() + g.size.x() * (i.y() + g.size.y() * i.z()))] |= kSetP | kSetO;
    }
  }
  const Eigen::Isometry3d cam_T_grid = grid_T_cam.inverse();
  for (int k = 0; k < g.size.z(); ++k) {
    for (int j = 0; j < g.size.y(); ++j) {
      for (int i = 0; i < g.size.x(); ++i) {
        const std::size_t vi = static_cast<std::size_t>(i + g.size.x() * (j + g.size.y() * k));
        double zlo = 1e9, zhi = -1e9, ulo = 1e9, uhi = -1e9, vlo = 1e9, vhi = -1e9;
        for (int c = 0; c < 8; ++c) {
          const Eigen::Vector3d corner =
              g.origin + g.resolution * Eigen::Vector3d(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
          const Eigen::Vector3d q = cam_T_grid * corner;
          zlo = std::min(zlo, q.z());
          zhi = std::max(zhi, q.z());
          if (q.z() > 1e-3) {
            ulo = std::min(ulo, K.fx * q.x() / q.z() + K.cx);
            uhi = std::max(uhi, K.fx * q.x() / q.z() + K.cx);
            vlo = std::min(vlo, K.fy * q.y() / q.z() + K.cy);
            vhi = std::max(vhi, K.fy * q.y() / q.z() + K.cy);
          }
        }
        if (zhi <= 1e-3) continue;
        int u0 = 0, u1 = W - 1, v0 = 0, v1 = H - 1;
        bool in_view = false;
        if (zlo > 1e-3) {
          u0 = std::max(0, static_cast<int>(std::floor(ulo + 0.5)));
          u1 = std::min(W - 1, static_cast<int>(std::floor(uhi + 0.5)));
          v0 = std::max(0, static_cast<int>(std::floor(vlo + 0.5)));
          v1 = std::min(H - 1, static_cast<int>(std::floor(vhi + 0.5)));
          in_view = zhi <= img.range_max && ulo >= -0.5 && uhi <= W - 0.5 && vlo >= -0.5 && vhi <= H - 0.5;
        }
        bool o = false, r = false, all_beyond = true;
        for (int v = v0; v <= v1; ++v) {
          for (int u = u0; u <= u1; ++u) {
            const std::size_t p = static_cast<std::size_t>(v * W + u);
            const double val = value(p);
            if (val <= zhi) all_beyond = false;
            if (cls[p] == RayClass::kObstacle && val <= zhi) o = true;
            if (cls[p] == RayClass::kRobot && val <= zhi) r = true;
          }
        }
        if (u0 > u1 || v0 > v1) continue;
        std::uint8_t b = bits[vi];
        if (in_view) b |= kSetV;
        if (o) b |= kSetO;
        if (r) b |= kSetR;
        if (in_view && all_beyond && !(b & kSetO)) b |= kSetF;
        bits[vi] = b;
      }
    }
  }
  return bits;
}

// The paper's two-sensor scene (fig. OctreeFusion) on a 1 m grid at 0.1 m: a robot box in the
// middle, an obstacle box between camera A and the robot; camera B looks from the side.
struct TwoSensorScene {
  VoxelGridSpec grid;
  Box robot{{0.413, 0.457, 0.0}, {0.587, 0.593, 0.61}};
  Box obstacle{{0.352, 0.148, 0.0}, {0.548, 0.243, 0.36}};
  CameraIntrinsics K{80.0, 80.0, 63.5, 47.5, 128, 96};
  Eigen::Isometry3d world_T_a = lookAt({0.517, -1.61, 0.337}, {0.517, 0.5, 0.337});
  Eigen::Isometry3d world_T_b = lookAt({2.63, 0.489, 0.343}, {0.0, 0.489, 0.343});
  RangeNoiseBound noise{0.02, 0.0, 0.0};
  std::shared_ptr<KinematicTreeModel> model = boxRobot(robot);

  TwoSensorScene() {
    grid.origin = Eigen::Vector3d::Zero();
    grid.resolution = 0.1;
    grid.size = Eigen::Vector3i(10, 10, 10);
  }
};

std::size_t idx(const VoxelGridSpec& g, int i, int j, int k) {
  return static_cast<std::size_t>(i + g.size.x() * (j + g.size.y() * k));
}

TEST(SensorSets, TwoSensorExampleMatchesBruteForceVoxelByVoxel) {
  TwoSensorScene s;
  SensorProcessingOptions opt;
  opt.noise = s.noise;
  opt.self_filter_padding = 0.01;
  const KinematicsData data = fk(*s.model);
  const Eigen::Isometry3d grid_T_world = Eigen::Isometry3d::Identity();
  std::vector<std::vector<std::uint8_t>> expected;
  std::vector<std::unique_ptr<SensorVoxelSets>> sets;
  for (const Eigen::Isometry3d& cam : {s.world_T_a, s.world_T_b}) {
    std::vector<int> hit;
    DepthImage img = render(s.K, cam, {s.robot, s.obstacle}, hit);
    SensorProcessor proc(*s.model, s.grid, opt);
    sets.push_back(std::make_unique<SensorVoxelSets>(s.grid));
    std::vector<RayClass> cls;
    ASSERT_EQ(proc.process(img, data, nullptr, cam, grid_T_world, *sets.back(), &cls),
              Status::kSuccess);
    ASSERT_EQ(cls.size(), img.depth.size());
    // Ray classes: the renderer knows which box each pixel hit.
    std::size_t robot_px = 0, obstacle_px = 0;
    for (std::size_t p = 0; p < cls.size(); ++p) {
      const RayClass want = hit[p] == 0 ? RayClass::kRobot
                            : hit[p] == 1 ? RayClass::kObstacle
                                          : RayClass::kNoReturn;
      ASSERT_EQ(cls[p], want) << "pixel " << p;
      robot_px += want == RayClass::kRobot;
      obstacle_px += want == RayClass::kObstacle;
    }
    EXPECT_GT(robot_px, 20u);
    EXPECT_GT(obstacle_px, 20u);
    EXPECT_EQ(sets.back()->stats.robot, robot_px);
    EXPECT_EQ(sets.back()->stats.obstacle, obstacle_px);
    EXPECT_TRUE(sets.back()->contributes_free_space);
    expected.push_back(bruteForceDepthSets(img, cls, s.noise, grid_T_world * cam, s.grid));
    for (std::size_t v = 0; v < s.grid.numVoxels(); ++v) {
      ASSERT_EQ(static_cast<int>(sets.back()->bits()[v]), static_cast<int>(expected.back()[v]))
          << "voxel " << v << " of camera " << expected.size();
    }
  }
  const SensorVoxelSets& A = *sets[0];
  const SensorVoxelSets& B = *sets[1];
  // By hand (the geometry of the scene): voxel (5, 0, 2), y in [0, 0.1], lies between camera A
  // (y = -1.61) and the obstacle's face (y = 0.148): its far side at depth 1.71 m is before
  // 1.758 - 0.02: free for A. Voxel (5, 3, 2), y in [0.3, 0.4], lies between the obstacle and the
  // robot (y >= 0.457): occluded for A; camera B looks along -x at y ~ 0.49 and sees it with
  // nothing in front (the robot starts 5.7 cm beside it, more than the half-pixel margin): free
  // for B, so the fusion frees it. Voxel (5, 8, 2) is behind the robot for A (R_A) and beside
  // the robot (y in [0.8, 0.9]) for B: free. Voxel (1, 5, 2) is behind the robot for B (R_B);
  // for A it lies beside the obstacle and the robot (x in [0.1, 0.2]): free.
  EXPECT_EQ(A.bits()[idx(s.grid, 5, 0, 2)] & (kSetF | kSetO), kSetF);
  EXPECT_EQ(A.bits()[idx(s.grid, 5, 3, 2)] & (kSetF | kSetO | kSetP), kSetO);
  EXPECT_EQ(B.bits()[idx(s.grid, 5, 3, 2)] & (kSetF | kSetO), kSetF);
  EXPECT_EQ(A.bits()[idx(s.grid, 5, 8, 2)] & (kSetR | kSetF), kSetR);
  EXPECT_EQ(B.bits()[idx(s.grid, 5, 8, 2)] & (kSetR | kSetF | kSetO), kSetF);
  EXPECT_EQ(B.bits()[idx(s.grid, 1, 5, 2)] & (kSetR | kSetF), kSetR);
  EXPECT_EQ(A.bits()[idx(s.grid, 1, 5, 2)] & (kSetR | kSetF | kSetO), kSetF);
  // The noise margin: voxel (5, 1, 2) holds the obstacle's face, (5, 0, 2) is free, but with a
  // bound of 0.05 m its far side (1.71 m) is within the bound of the face (1.758 m): not free.
  {
    std::vector<int> hit;
    const DepthImage img = render(s.K, s.world_T_a, {s.robot, s.obstacle}, hit);
    SensorProcessingOptions wide = opt;
    wide.noise.constant = 0.05;
    SensorProcessor proc(*s.model, s.grid, wide);
    SensorVoxelSets noisy(s.grid);
    ASSERT_EQ(proc.process(img, data, nullptr, s.world_T_a, grid_T_world, noisy), Status::kSuccess);
    EXPECT_EQ(noisy.bits()[idx(s.grid, 5, 0, 2)] & (kSetF | kSetO), kSetO);
  }
  // The obstacle's front face (y = 0.118) is seen by A: voxel (5, 1, 2) holds obstacle points.
  EXPECT_NE(A.bits()[idx(s.grid, 5, 1, 2)] & kSetP, 0);

  // Fusion: O = u_i (P_i u (O_i \ u_{j != i} F_j)), checked voxel by voxel from the brute force.
  VoxelObstacleModel model(s.grid);
  FusionWorkspace ws(s.grid);
  ASSERT_EQ(fuse({{&A, 0.0}, {&B, 0.0}}, FusionOptions{}, ws, model), Status::kSuccess);
  std::size_t reduced = 0;
  for (std::size_t v = 0; v < s.grid.numVoxels(); ++v) {
    const std::uint8_t a = expected[0][v], b = expected[1][v];
    const bool p = ((a | b) & kSetP) != 0;
    const bool o = p || ((a & kSetO) && !(b & kSetF)) || ((b & kSetO) && !(a & kSetF));
    const bool f = ((a | b) & kSetF) != 0;
    const VoxelLabel want = p ? VoxelLabel::kOccupied
                            : o ? VoxelLabel::kOccluded
                            : f ? VoxelLabel::kFree
                                : VoxelLabel::kUnknown;
    ASSERT_EQ(model.label(v), want) << "voxel " << v;
    EXPECT_EQ(model.inRobotShadow(model.voxelIndex(v)),
              want == VoxelLabel::kUnknown && ((a | b) & kSetR) != 0);
    if (((a | b) & kSetO) && !p && want == VoxelLabel::kFree) ++reduced;
  }
  // The second sensor removes occluded space (the point of the paper's figure).
  EXPECT_GT(reduced, 5u);
  EXPECT_EQ(model.label(idx(s.grid, 5, 3, 2)), VoxelLabel::kFree);
  EXPECT_EQ(model.label(idx(s.grid, 5, 1, 2)), VoxelLabel::kOccupied);
}

TEST(SensorSets, LargeFootprintsAreConservativeSupersets) {
  // At 640 x 480 the footprints span up to ~40 pixels; the pyramid query then answers for a
  // slightly larger rectangle: O and R may only grow and F may only shrink against the exact
  // footprint, while P and V are exact.
  TwoSensorScene s;
  s.K = CameraIntrinsics{575.8157, 575.8157, 314.5, 235.5, 640, 480};
  SensorProcessingOptions opt;
  opt.noise = s.noise;
  opt.self_filter_padding = 0.01;
  const KinematicsData data = fk(*s.model);
  for (const Eigen::Isometry3d& cam : {s.world_T_a, s.world_T_b}) {
    std::vector<int> hit;
    const DepthImage img = render(s.K, cam, {s.robot, s.obstacle}, hit);
    SensorProcessor proc(*s.model, s.grid, opt);
    SensorVoxelSets sets(s.grid);
    std::vector<RayClass> cls;
    ASSERT_EQ(proc.process(img, data, nullptr, cam, Eigen::Isometry3d::Identity(), sets, &cls),
              Status::kSuccess);
    const std::vector<std::uint8_t> exact =
        bruteForceDepthSets(img, cls, s.noise, cam, s.grid);
    std::size_t grown = 0;
    for (std::size_t v = 0; v < s.grid.numVoxels(); ++v) {
      const std::uint8_t k = sets.bits()[v], e = exact[v];
      EXPECT_EQ(k & (kSetP | kSetV), e & (kSetP | kSetV)) << "voxel " << v;
      if (e & kSetO) { EXPECT_NE(k & kSetO, 0) << "voxel " << v; }
      if (e & kSetR) { EXPECT_NE(k & kSetR, 0) << "voxel " << v; }
      if (k & kSetF) { EXPECT_NE(e & kSetF, 0) << "voxel " << v; }
      grown += k != e;
    }
    EXPECT_GT(sets.count(kSetF), 100u);
    // The price of the constant-time query stays small.
    EXPECT_LT(grown, s.grid.numVoxels() / 10);
  }
}

TEST(SensorSets, FrustumCullingSkipsOnlyVoxelsWithoutBits) {
  // Cameras inside and around the grid, looking in seeded random directions: voxels behind the
  // camera, straddling its plane, beside the frustum and in it. The kernel culls whole ranges of
  // each voxel row; against the brute force (every voxel, every footprint pixel) no bit may be
  // lost. A wide noise bound brings obstacle values close to the camera (0.3 m - 0.25 m), so
  // that voxels straddling the camera plane get O from the image's minimum.
  TwoSensorScene s;
  SensorProcessingOptions opt;
  opt.noise = RangeNoiseBound{0.25, 0.0, 0.0};
  opt.self_filter_padding = 0.01;
  const KinematicsData data = fk(*s.model);
  const Box floor_box{{-1.0, -1.0, -0.2}, {2.0, 2.0, 0.0}};
  const std::uint64_t seed = 20240611;
  Rng rng(seed);
  std::size_t straddling_with_o = 0, culled_outside = 0;
  for (int trial = 0; trial < 10; ++trial) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed << " trial " << trial);
    const Eigen::Vector3d eye(rng.uniform(-0.3, 1.3), rng.uniform(-0.3, 1.3), rng.uniform(0.1, 1.2));
    Eigen::Vector3d target(rng.uniform(-1.0, 2.0), rng.uniform(-1.0, 2.0), rng.uniform(-0.5, 1.5));
    if ((target - eye).head<2>().norm() < 0.2) target.x() += 0.5;  // lookAt needs a horizontal part
    const Eigen::Isometry3d cam = lookAt(eye, target);
    std::vector<int> hit;
    const DepthImage img = render(s.K, cam, {s.robot, s.obstacle, floor_box}, hit);
    SensorProcessor proc(*s.model, s.grid, opt);
    SensorVoxelSets sets(s.grid);
    std::vector<RayClass> cls;
    ASSERT_EQ(proc.process(img, data, nullptr, cam, Eigen::Isometry3d::Identity(), sets, &cls),
              Status::kSuccess);
    const std::vector<std::uint8_t> exact = bruteForceDepthSets(img, cls, opt.noise, cam, s.grid);
    const Eigen::Isometry3d cam_T_grid = cam.inverse();
    for (int k = 0; k < s.grid.size.z(); ++k) {
      for (int j = 0; j < s.grid.size.y(); ++j) {
        for (int i = 0; i < s.grid.size.x(); ++i) {
          const std::size_t v = idx(s.grid, i, j, k);
          const std::uint8_t got = sets.bits()[v], e = exact[v];
          ASSERT_EQ(got & (kSetP | kSetV), e & (kSetP | kSetV)) << "voxel " << i << " " << j << " " << k;
          if (e & kSetO) {
            ASSERT_NE(got & kSetO, 0) << "voxel " << i << " " << j << " " << k;
          }
          if (e & kSetR) {
            ASSERT_NE(got & kSetR, 0) << "voxel " << i << " " << j << " " << k;
          }
          if (got & kSetF) {
            ASSERT_NE(e & kSetF, 0) << "voxel " << i << " " << j << " " << k;
          }
          double zlo = 1e9, zhi = -1e9;
          for (int c = 0; c < 8; ++c) {
            const Eigen::Vector3d q =
                cam_T_grid * (s.grid.origin + s.grid.resolution * Eigen::Vector3d(i + (c & 1), j + ((c >> 1) & 1),
                                                                                  k + ((c >> 2) & 1)));
            zlo = std::min(zlo, q.z());
            zhi = std::max(zhi, q.z());
          }
          if (zlo <= 1e-3 && zhi > 1e-3 && (e & kSetO)) ++straddling_with_o;
          if (zlo > 1e-3 && e == 0) ++culled_outside;
        }
      }
    }
  }
  // The trials reach the cases the culling has to respect.
  EXPECT_GT(straddling_with_o, 0u);
  EXPECT_GT(culled_outside, 1000u);
}

TEST(SensorSets, SelfFilterFindsEveryRobotPixelFromAnyViewpoint) {
  // The self-filter tests only the pixels in a rectangle around each padded shape's projected
  // bounding sphere. A sphere link fills its bounding sphere, so its silhouette touches that
  // rectangle: near, off-centre and oblique views must still classify every pixel that sees the
  // padded sphere as robot, and the others as no return.
  const double radius = 0.2, pad = 0.01;
  const Eigen::Vector3d centre(0.5, 0.5, 0.5);
  KinematicTreeDescription d;
  d.name = "sphere_robot";
  KinematicTreeDescription::Link base;
  base.name = "base";
  CollisionGeometry geom;
  geom.shape = Shape::sphere(radius);
  geom.link_T_shape.translation() = centre;
  base.collision.push_back(geom);
  d.links = {base};
  const KinematicTreeModel model(d);
  const KinematicsData data = fk(model);
  TwoSensorScene s;
  SensorProcessingOptions opt;
  opt.noise = s.noise;
  opt.self_filter_padding = pad;
  // The image sees the sphere shrunk by 2 mm (inside the padded sphere by a margin, whatever
  // the depth's float rounding), so that every pixel that sees it must be robot.
  const double seen = radius - 0.002;
  const std::uint64_t seed = 77;
  Rng rng(seed);
  std::size_t robot_pixels = 0, crossing = 0;
  for (int trial = 0; trial < 24; ++trial) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed << " trial " << trial);
    // 0.25 m .. 2 m from the centre, looking at a point up to 0.35 m (every third trial 0.9 m)
    // beside it: the padded sphere lies in front of the camera or reaches its plane.
    Eigen::Vector3d dir(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-0.6, 0.6));
    if (dir.head<2>().norm() < 0.3) dir.x() += 0.5;
    dir.normalize();
    const Eigen::Vector3d eye = centre + rng.uniform(0.25, 2.0) * dir;
    Eigen::Vector3d target =
        centre + Eigen::Vector3d(rng.uniform(-0.35, 0.35), rng.uniform(-0.35, 0.35), rng.uniform(-0.3, 0.3));
    if (trial % 4 == 0) {
      // 0.3 m away, looking about 80 deg past the centre: the sphere reaches the image side.
      const Eigen::Vector3d side = Eigen::Vector3d(-dir.y(), dir.x(), 0.0).normalized();
      const Eigen::Vector3d near_eye = centre + 0.3 * dir;
      target = near_eye + side - 0.2 * dir;
      target.z() = near_eye.z();
      const Eigen::Isometry3d probe = lookAt(near_eye, target);
      if ((probe.inverse() * centre).z() - radius - pad <= 1e-3) {
        ++crossing;
      }
    }
    const Eigen::Isometry3d cam = lookAt(trial % 4 == 0 ? Eigen::Vector3d(centre + 0.3 * dir) : eye, target);
    DepthImage img;
    img.intrinsics = s.K;
    img.range_min = 0.1;
    img.range_max = 4.0;
    img.header.world_T_sensor = cam;
    img.depth.assign(static_cast<std::size_t>(s.K.width * s.K.height), kInf);
    std::vector<bool> hit(img.depth.size(), false);
    for (int v = 0; v < s.K.height; ++v) {
      for (int u = 0; u < s.K.width; ++u) {
        // Ray o + t dir with dir's camera z = 1, so t is the depth.
        const Eigen::Vector3d dw = cam.linear() * s.K.ray(u, v);
        const Eigen::Vector3d oc = cam.translation() - centre;
        const double qa = dw.squaredNorm(), qb = 2.0 * oc.dot(dw), qc = oc.squaredNorm() - seen * seen;
        const double disc = qb * qb - 4.0 * qa * qc;
        if (disc < 0.0) continue;
        const double t = (-qb - std::sqrt(disc)) / (2.0 * qa);
        const std::size_t p = static_cast<std::size_t>(v * s.K.width + u);
        img.depth[p] = static_cast<float>(t);
        hit[p] = true;
      }
    }
    SensorProcessor proc(model, s.grid, opt);
    SensorVoxelSets sets(s.grid);
    std::vector<RayClass> cls;
    ASSERT_EQ(proc.process(img, data, nullptr, cam, Eigen::Isometry3d::Identity(), sets, &cls),
              Status::kSuccess);
    for (std::size_t p = 0; p < cls.size(); ++p) {
      const RayClass want = hit[p] ? RayClass::kRobot : RayClass::kNoReturn;
      ASSERT_EQ(cls[p], want) << "pixel " << p % 128 << " " << p / 128;
      robot_pixels += want == RayClass::kRobot;
    }
  }
  EXPECT_GT(robot_pixels, 24u * 100u);
  EXPECT_GT(crossing, 0u);  // some views see the sphere reach the camera plane
}

TEST(SensorSets, SelfFilterAgreesWithTheClassifierAroundCapsulesAndSpheres) {
  // Points scattered in depth around a capsule link and a sphere link (inside, on and beyond
  // their padded surfaces): every pixel's class must be the classifier's verdict on its point
  // (robot iff the classifier labels it robot), whatever shortcut the self-filter takes.
  KinematicTreeDescription d;
  d.name = "capsule_robot";
  KinematicTreeDescription::Link base;
  base.name = "base";
  CollisionGeometry capsule;
  capsule.shape = Shape::capsule(0.08, 0.4);
  capsule.link_T_shape = Eigen::Translation3d(0.5, 0.5, 0.5) * Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 1, 0).normalized());
  base.collision.push_back(capsule);
  CollisionGeometry ball;
  ball.shape = Shape::sphere(0.1);
  ball.link_T_shape.translation() = Eigen::Vector3d(0.5, 0.2, 0.6);
  base.collision.push_back(ball);
  d.links = {base};
  const KinematicTreeModel model(d);
  const KinematicsData data = fk(model);
  TwoSensorScene s;
  SensorProcessingOptions opt;
  opt.noise = s.noise;
  opt.self_filter_padding = 0.02;
  RobotPointClassifier classifier(model, PointClassifierOptions{opt.self_filter_padding});
  ASSERT_EQ(classifier.setConfiguration(data, nullptr), Status::kSuccess);
  const std::uint64_t seed = 99;
  Rng rng(seed);
  std::size_t robot = 0, near_misses = 0;
  for (int trial = 0; trial < 6; ++trial) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed << " trial " << trial);
    const Eigen::Vector3d eye(rng.uniform(-0.5, 1.5), rng.uniform(-0.8, -0.3), rng.uniform(0.2, 1.0));
    const Eigen::Isometry3d cam = lookAt(eye, Eigen::Vector3d(0.5, 0.4, 0.55));
    DepthImage img;
    img.intrinsics = s.K;
    img.range_min = 0.1;
    img.range_max = 4.0;
    img.header.world_T_sensor = cam;
    img.depth.resize(static_cast<std::size_t>(s.K.width * s.K.height));
    const double z_mid = (cam.inverse() * Eigen::Vector3d(0.5, 0.4, 0.55)).z();
    for (float& z : img.depth) z = static_cast<float>(z_mid + rng.uniform(-0.35, 0.35));
    SensorProcessor proc(model, s.grid, opt);
    SensorVoxelSets sets(s.grid);
    std::vector<RayClass> cls;
    ASSERT_EQ(proc.process(img, data, nullptr, cam, Eigen::Isometry3d::Identity(), sets, &cls),
              Status::kSuccess);
    for (int v = 0; v < s.K.height; ++v) {
      for (int u = 0; u < s.K.width; ++u) {
        const std::size_t p = static_cast<std::size_t>(v * s.K.width + u);
        const Eigen::Vector3d pw = cam * (s.K.ray(u, v) * static_cast<double>(img.depth[p]));
        const bool is_robot = classifier.classifyPoint(pw) != PointLabel::kOther;
        ASSERT_EQ(cls[p], is_robot ? RayClass::kRobot : RayClass::kObstacle) << "pixel " << u << " " << v;
        robot += is_robot;
      }
    }
    // Non-robot points within 2 cm of the padded shapes exist in every view.
    RobotPointClassifier wider(model, PointClassifierOptions{opt.self_filter_padding + 0.02});
    ASSERT_EQ(wider.setConfiguration(data, nullptr), Status::kSuccess);
    for (int v = 0; v < s.K.height; ++v) {
      for (int u = 0; u < s.K.width; ++u) {
        const std::size_t p = static_cast<std::size_t>(v * s.K.width + u);
        const Eigen::Vector3d pw = cam * (s.K.ray(u, v) * static_cast<double>(img.depth[p]));
        if (cls[p] == RayClass::kObstacle && wider.classifyPoint(pw) != PointLabel::kOther) ++near_misses;
      }
    }
  }
  EXPECT_GT(robot, 500u);
  EXPECT_GT(near_misses, 100u);
}

TEST(SensorSets, SelfFilterAgreesWithTheClassifierAroundBoxesAndCylinders) {
  // A long cylinder whose bounding sphere holds the camera and a flat box, seen from nearby:
  // the self-filter bounds their pixels by the shapes' boxes, and every pixel's class must still
  // be the classifier's verdict on its point; invalid and out-of-range depths keep their class.
  KinematicTreeDescription d;
  d.name = "box_robot";
  KinematicTreeDescription::Link base;
  base.name = "base";
  CollisionGeometry mast;
  mast.shape = Shape::cylinder(0.03, 1.0);
  mast.link_T_shape = Eigen::Translation3d(0.5, 0.5, 0.6) * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX());
  base.collision.push_back(mast);
  CollisionGeometry plate;
  plate.shape = Shape::box(Eigen::Vector3d(0.6, 0.05, 0.3));
  plate.link_T_shape = Eigen::Translation3d(0.4, 0.3, 0.5) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ());
  base.collision.push_back(plate);
  d.links = {base};
  const KinematicTreeModel model(d);
  const KinematicsData data = fk(model);
  TwoSensorScene s;
  SensorProcessingOptions opt;
  opt.noise = s.noise;
  opt.self_filter_padding = 0.02;
  RobotPointClassifier classifier(model, PointClassifierOptions{opt.self_filter_padding});
  ASSERT_EQ(classifier.setConfiguration(data, nullptr), Status::kSuccess);
  const double mast_sphere = std::hypot(0.03, 0.5) + opt.self_filter_padding;
  const std::uint64_t seed = 123;
  Rng rng(seed);
  std::size_t robot = 0, eye_in_sphere = 0, special = 0;
  for (int trial = 0; trial < 6; ++trial) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed << " trial " << trial);
    const Eigen::Vector3d eye(rng.uniform(0.4, 0.6), rng.uniform(0.0, 0.1), rng.uniform(0.4, 0.8));
    eye_in_sphere += (eye - Eigen::Vector3d(0.5, 0.5, 0.6)).norm() < mast_sphere;
    const Eigen::Isometry3d cam = lookAt(eye, Eigen::Vector3d(0.5, 0.4, 0.6));
    DepthImage img;
    img.intrinsics = s.K;
    img.range_min = 0.1;
    img.range_max = 4.0;
    img.header.world_T_sensor = cam;
    img.depth.resize(static_cast<std::size_t>(s.K.width * s.K.height));
    const double z_mid = (cam.inverse() * Eigen::Vector3d(0.5, 0.4, 0.6)).z();
    for (std::size_t p = 0; p < img.depth.size(); ++p) {
      float z = static_cast<float>(z_mid + rng.uniform(-0.3, 0.3));
      if (p % 97 == 5) z = std::numeric_limits<float>::quiet_NaN();
      if (p % 101 == 7) z = std::numeric_limits<float>::infinity();
      if (p % 103 == 11) z = -std::numeric_limits<float>::infinity();
      if (p % 107 == 13) z = 0.05f;  // below range_min
      if (p % 109 == 17) z = 0.0f;
      if (p % 113 == 19) z = 4.5f;  // beyond range_max
      img.depth[p] = z;
    }
    SensorProcessor proc(model, s.grid, opt);
    SensorVoxelSets sets(s.grid);
    std::vector<RayClass> cls;
    ASSERT_EQ(proc.process(img, data, nullptr, cam, Eigen::Isometry3d::Identity(), sets, &cls),
              Status::kSuccess);
    for (int v = 0; v < s.K.height; ++v) {
      for (int u = 0; u < s.K.width; ++u) {
        const std::size_t p = static_cast<std::size_t>(v * s.K.width + u);
        const float z = img.depth[p];
        if (std::isnan(z) || z < 0.1f) {
          ASSERT_EQ(cls[p], RayClass::kInvalid) << "pixel " << u << " " << v << " depth " << z;
          ++special;
          continue;
        }
        if (z > 4.0f) {
          ASSERT_EQ(cls[p], RayClass::kNoReturn) << "pixel " << u << " " << v << " depth " << z;
          ++special;
          continue;
        }
        const Eigen::Vector3d pw = cam * (s.K.ray(u, v) * static_cast<double>(z));
        const bool is_robot = classifier.classifyPoint(pw) != PointLabel::kOther;
        ASSERT_EQ(cls[p], is_robot ? RayClass::kRobot : RayClass::kObstacle) << "pixel " << u << " " << v;
        robot += is_robot;
      }
    }
  }
  EXPECT_GT(robot, 500u);
  EXPECT_GT(eye_in_sphere, 2u);  // views from inside the mast's bounding sphere
  EXPECT_GT(special, 100u);
}

TEST(SensorSets, NoiseMarginKeepsVoxelsJustInFrontOfASurfaceNonFree) {
  // Camera frame = grid frame; a wall facing the camera at depth 2.03 m over the whole image.
  VoxelGridSpec g;
  g.origin = Eigen::Vector3d(-0.5, -0.5, 1.0);
  g.resolution = 0.1;
  g.size = Eigen::Vector3i(10, 10, 20);
  auto model = boxRobot({{5.0, 5.0, 5.0}, {5.1, 5.1, 5.1}});  // far away
  const KinematicsData data = fk(*model);
  DepthImage img;
  img.intrinsics = {100.0, 100.0, 99.5, 99.5, 200, 200};
  img.range_min = 0.5;
  img.range_max = 4.0;
  img.depth.assign(200 * 200, 2.03f);
  for (double bound : {0.02, 0.04}) {
    SensorProcessingOptions opt;
    opt.noise.constant = bound;
    SensorProcessor proc(*model, g, opt);
    SensorVoxelSets sets(g);
    ASSERT_EQ(proc.process(img, data, nullptr, Eigen::Isometry3d::Identity(),
                           Eigen::Isometry3d::Identity(), sets),
              Status::kSuccess);
    // Every voxel of the grid is in view (|x|, |y| <= 0.5 at z >= 1 project inside +-50 px).
    EXPECT_EQ(sets.count(kSetV), g.numVoxels());
    for (int k = 0; k < 20; ++k) {
      // Layer k spans z in [1 + 0.1 k, 1.1 + 0.1 k]; free iff its far side is before
      // 2.03 - bound; O iff its far side reaches 2.03 - bound.
      const double far = 1.1 + 0.1 * k;
      const bool free = far < 2.03 - bound;
      for (int j = 0; j < 10; ++j) {
        for (int i = 0; i < 10; ++i) {
          const std::uint8_t b = sets.bits()[idx(g, i, j, k)];
          EXPECT_EQ((b & kSetF) != 0, free) << "bound " << bound << " voxel " << i << j << k;
          EXPECT_EQ((b & kSetO) != 0, !free) << "bound " << bound << " voxel " << i << j << k;
          EXPECT_EQ((b & kSetP) != 0, k == 10) << "bound " << bound << " voxel " << i << j << k;
        }
      }
    }
  }
}

TEST(SensorSets, ThinPoleIsObstacleAndNeverFree) {
  // A 1 cm pole 2.5 m from a low-resolution camera (pixel spacing 3.5 cm there, voxels 5 cm).
  VoxelGridSpec g;
  g.origin = Eigen::Vector3d(-0.5, 1.5, -0.5);
  g.resolution = 0.05;
  g.size = Eigen::Vector3i(20, 30, 20);
  auto model = boxRobot({{5.0, 5.0, 5.0}, {5.1, 5.1, 5.1}});
  const KinematicsData data = fk(*model);
  const CameraIntrinsics K{72.0, 72.0, 39.5, 29.5, 80, 60};
  // Camera at the origin looking along world +y.
  const Eigen::Isometry3d world_T_cam = lookAt(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY());
  const Eigen::Vector3d pole(0.0173, 2.5, 0.005);  // x, y, radius
  std::vector<int> hit;
  const DepthImage img = render(K, world_T_cam, {}, hit, {pole});
  std::size_t pole_px = 0;
  for (int h : hit) pole_px += h == 0;
  ASSERT_GT(pole_px, 10u);  // one pixel column sees it
  ASSERT_LT(pole_px, 120u);
  SensorProcessingOptions opt;
  opt.noise.constant = 0.005;
  SensorProcessor proc(*model, g, opt);
  SensorVoxelSets sets(g);
  ASSERT_EQ(proc.process(img, data, nullptr, world_T_cam, Eigen::Isometry3d::Identity(), sets),
            Status::kSuccess);
  VoxelObstacleModel fused(g);
  FusionWorkspace ws(g);
  ASSERT_EQ(fuse({{&sets, 0.0}}, FusionOptions{}, ws, fused), Status::kSuccess);
  std::size_t pole_voxels = 0;
  for (int k = 0; k < g.size.z(); ++k) {
    for (int j = 0; j < g.size.y(); ++j) {
      for (int i = 0; i < g.size.x(); ++i) {
        const Eigen::Vector3d lo = g.origin + g.resolution * Eigen::Vector3d(i, j, k);
        const Eigen::Vector3d hi = lo + Eigen::Vector3d::Constant(g.resolution);
        // Does the voxel intersect the pole (disc of radius r about (x, y))?
        const double dx = std::max({lo.x() - pole.x(), 0.0, pole.x() - hi.x()});
        const double dy = std::max({lo.y() - pole.y(), 0.0, pole.y() - hi.y()});
        if (dx * dx + dy * dy > pole.z() * pole.z()) continue;
        ++pole_voxels;
        const std::uint8_t b = sets.bits()[idx(g, i, j, k)];
        EXPECT_EQ(b & kSetF, 0) << "pole voxel " << i << " " << j << " " << k << " is free";
        EXPECT_NE(b & kSetO, 0) << "pole voxel " << i << " " << j << " " << k;
        EXPECT_TRUE(isObstacle(fused.label(Eigen::Vector3i(i, j, k))));
      }
    }
  }
  EXPECT_GE(pole_voxels, 20u);
  // And the voxels behind the pole are occluded, the ones in front and beside it free.
  EXPECT_EQ(fused.label(g.size.x() / 2 + g.size.x() * (28 + g.size.y() * 10)), VoxelLabel::kOccluded);
  EXPECT_EQ(fused.labelAt(Eigen::Vector3d(0.2, 2.0, 0.0)), VoxelLabel::kFree);
}

TEST(SensorSets, BadInputGivesStatusAndNoFreeSpace) {
  TwoSensorScene s;
  const KinematicsData data = fk(*s.model);
  SensorProcessor proc(*s.model, s.grid, {});
  SensorVoxelSets sets(s.grid);
  std::vector<int> hit;
  const DepthImage good = render(s.K, s.world_T_a, {s.robot, s.obstacle}, hit);
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  std::vector<RayClass> cls;
  auto expectRejected = [&](const SensorFrame& frame, const KinematicsData& d,
                            const Eigen::Isometry3d& world_T_sensor, const Eigen::Isometry3d& grid_T_world,
                            SensorVoxelSets& out, const char* what) {
    std::fill(out.bits(), out.bits() + out.numVoxels(), std::uint8_t{0xff});
    out.contributes_free_space = true;
    EXPECT_EQ(proc.process(frame, d, nullptr, world_T_sensor, grid_T_world, out, &cls),
              Status::kInvalidInput)
        << what;
    EXPECT_FALSE(out.contributes_free_space) << what;
    if (out.grid().size == s.grid.size) { EXPECT_EQ(out.count(kSetF), 0u) << what; }
  };
  DepthImage wrong = good;
  wrong.depth.resize(10);
  expectRejected(wrong, data, s.world_T_a, I, sets, "wrong image size");
  DepthImage empty = good;
  empty.depth.clear();
  empty.intrinsics.width = empty.intrinsics.height = 0;
  expectRejected(empty, data, s.world_T_a, I, sets, "empty image");
  DepthImage nan_k = good;
  nan_k.intrinsics.fx = std::nan("");
  expectRejected(nan_k, data, s.world_T_a, I, sets, "NaN intrinsics");
  Eigen::Isometry3d nan_pose = s.world_T_a;
  nan_pose.translation().x() = std::nan("");
  expectRejected(good, data, nan_pose, I, sets, "NaN sensor pose");
  Eigen::Isometry3d inf_pose = I;
  inf_pose.translation().z() = std::numeric_limits<double>::infinity();
  expectRejected(good, data, s.world_T_a, inf_pose, sets, "infinite grid pose");
  KinematicsData bad_data = data;
  bad_data.world_T_link[0].translation().x() = std::nan("");
  expectRejected(good, bad_data, s.world_T_a, I, sets, "NaN link pose");
  VoxelGridSpec other = s.grid;
  other.resolution = 0.05;
  other.size = Eigen::Vector3i(20, 20, 20);
  SensorVoxelSets other_sets(other);
  expectRejected(good, data, s.world_T_a, I, other_sets, "grid mismatch");
  LaserScan no_beams;
  no_beams.angle_increment = 0.01;
  no_beams.range_max = 10.0;
  expectRejected(no_beams, data, I, I, sets, "empty scan");

  // Measurements that carry no information: accepted, but no free space.
  for (float bad : {kNaN, 0.0f, -kInf, 0.1f /* below range_min */}) {
    DepthImage img = good;
    std::fill(img.depth.begin(), img.depth.end(), bad);
    ASSERT_EQ(proc.process(img, data, nullptr, s.world_T_a, I, sets, &cls), Status::kSuccess);
    EXPECT_EQ(sets.count(kSetF), 0u) << bad;
    EXPECT_EQ(sets.count(kSetO), 0u) << bad;
    EXPECT_EQ(sets.stats.invalid, img.depth.size());
  }
  // +infinity: free up to range_max minus its noise bound (range_max 1.2 m here).
  {
    DepthImage img = good;
    img.range_max = 1.2;
    std::fill(img.depth.begin(), img.depth.end(), kInf);
    ASSERT_EQ(proc.process(img, data, nullptr, s.world_T_a, I, sets), Status::kSuccess);
    EXPECT_EQ(sets.count(kSetF), 0u);  // the grid starts 1.6 m from camera A
    EXPECT_EQ(sets.stats.no_return, img.depth.size());
  }
  // A scan of NaN beams and a cloud of NaN points.
  LaserScan scan;
  scan.angle_min = -1.0;
  scan.angle_increment = 0.01;
  scan.range_min = 0.1;
  scan.range_max = 10.0;
  scan.ranges.assign(200, kNaN);
  ASSERT_EQ(proc.process(scan, data, nullptr, I, I, sets, &cls), Status::kSuccess);
  EXPECT_EQ(sets.count(kSetF), 0u);
  EXPECT_EQ(sets.count(kSetO), 0u);
  EXPECT_EQ(cls.size(), 200u);
  PointCloud cloud;
  cloud.points.assign(50, Eigen::Vector3f::Constant(kNaN));
  cloud.points.push_back(Eigen::Vector3f(0.25f, 0.25f, 0.25f));  // an obstacle point in voxel (2,2,2)
  ASSERT_EQ(proc.process(cloud, data, nullptr, I, I, sets, &cls), Status::kSuccess);
  EXPECT_EQ(sets.count(kSetP), 1u);
  EXPECT_NE(sets.bits()[idx(s.grid, 2, 2, 2)] & kSetP, 0);
  EXPECT_FALSE(sets.contributes_free_space);
  EXPECT_EQ(sets.stats.invalid, 50u);
  // An empty cloud is a frame checkFrame rejects.
  PointCloud none;
  expectRejected(none, data, I, I, sets, "empty cloud");

  // Configuration errors throw, naming the value.
  SensorProcessingOptions neg;
  neg.self_filter_padding = -0.1;
  EXPECT_THROW_WITH(SensorProcessor(*s.model, s.grid, neg), InvalidArgumentError, "self_filter_padding", "-0.1");
  SensorProcessingOptions neg_noise;
  neg_noise.noise.quadratic = -1.0;
  EXPECT_THROW_WITH(SensorProcessor(*s.model, s.grid, neg_noise), InvalidArgumentError, "quadratic");
}

// A laser scanning the horizontal plane z = 0.25 of the two-sensor scene, from camera B's side.
TEST(SensorSets, LaserScanSetsMatchBruteForceBeams) {
  TwoSensorScene s;
  const KinematicsData data = fk(*s.model);
  Eigen::Isometry3d world_T_laser = Eigen::Isometry3d::Identity();
  world_T_laser.translation() = Eigen::Vector3d(1.43, 0.471, 0.25);
  world_T_laser.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  LaserScan scan;
  scan.angle_min = -0.75 * M_PI;
  scan.angle_increment = 0.5 * M_PI / 180.0;
  scan.range_min = 0.1;
  scan.range_max = 2.0;
  const int n = 541;
  std::vector<int> hit(n, -1);
  for (int b = 0; b < n; ++b) {
    const double a = scan.angle_min + b * scan.angle_increment;
    const Eigen::Vector3d dir = world_T_laser.linear() * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
    const double tr = rayBox(world_T_laser.translation(), dir, s.robot);
    const double to = rayBox(world_T_laser.translation(), dir, s.obstacle);
    const double t = std::min(tr, to);
    scan.ranges.push_back(t <= scan.range_max ? static_cast<float>(t) : kInf);
    if (t <= scan.range_max) hit[static_cast<std::size_t>(b)] = tr < to ? 0 : 1;
  }
  SensorProcessingOptions opt;
  opt.noise.constant = 0.03;
  for (bool slice : {false, true}) {
    opt.planar_free_space =
        slice ? PlanarScanFreeSpace::kSliceCertifiesVoxelLessConservative : PlanarScanFreeSpace::kNone;
    SensorProcessor proc(*s.model, s.grid, opt);
    SensorVoxelSets sets(s.grid);
    std::vector<RayClass> cls;
    ASSERT_EQ(proc.process(scan, data, nullptr, world_T_laser, Eigen::Isometry3d::Identity(), sets, &cls),
              Status::kSuccess);
    EXPECT_EQ(sets.contributes_free_space, slice);
    for (int b = 0; b < n; ++b) {
      const RayClass want = hit[b] == 0 ? RayClass::kRobot : hit[b] == 1 ? RayClass::kObstacle : RayClass::kNoReturn;
      ASSERT_EQ(cls[static_cast<std::size_t>(b)], want) << "beam " << b;
    }
    // Brute force: sample each voxel's slice of the plane densely, take the beams whose angular
    // cell holds a sample: they are a subset of the kernel's footprint (which bounds the slice by
    // the projected corners), so O and R of the brute force must be in the kernel's, and the
    // kernel's F in the brute force's F.
    const Eigen::Isometry3d laser_T_grid = world_T_laser.inverse();
    std::size_t cut = 0, exact_o = 0;
    for (int k = 0; k < 10; ++k) {
      for (int j = 0; j < 10; ++j) {
        for (int i = 0; i < 10; ++i) {
          const std::uint8_t b = sets.bits()[idx(s.grid, i, j, k)];
          const bool cuts = k == 2;  // z in [0.2, 0.3] contains the plane z = 0.25
          if (!cuts) {
            EXPECT_EQ(b, 0) << i << " " << j << " " << k;
            continue;
          }
          ++cut;
          bool o = false, r = false, all_beyond = true;
          for (int sy = 0; sy <= 20; ++sy) {
            for (int sx = 0; sx <= 20; ++sx) {
              const Eigen::Vector3d p(0.1 * (i + sx / 20.0), 0.1 * (j + sy / 20.0), 0.25);
              const Eigen::Vector3d q = laser_T_grid * p;
              const double a = std::atan2(q.y(), q.x());
              const int beam = static_cast<int>(std::lround((a - scan.angle_min) / scan.angle_increment));
              if (beam < 0 || beam >= n) {
                all_beyond = false;
                continue;
              }
              const RayClass c = cls[static_cast<std::size_t>(beam)];
              const double range = std::hypot(q.x(), q.y());
              const double val = c == RayClass::kNoReturn ? scan.range_max - 0.03
                                                          : scan.ranges[static_cast<std::size_t>(beam)] - 0.03;
              if (val <= range) all_beyond = false;
              if (c == RayClass::kObstacle && val <= range) o = true;
              if (c == RayClass::kRobot && val <= range) r = true;
            }
          }
          if (o) {
            EXPECT_NE(b & kSetO, 0) << i << " " << j;
            ++exact_o;
          }
          if (r) { EXPECT_NE(b & kSetR, 0) << i << " " << j; }
          if (b & kSetF) { EXPECT_TRUE(all_beyond) << i << " " << j; }
          if (!slice) { EXPECT_EQ(b & kSetF, 0); }
        }
      }
    }
    EXPECT_EQ(cut, 100u);
    EXPECT_GT(exact_o, 5u);
    if (slice) {
      // Hand check: voxel (8, 4, 2), centre (0.85, 0.45), lies between the laser (x = 1.43) and
      // the robot (x <= 0.587) with nothing in between: free in the slice mode.
      EXPECT_NE(sets.bits()[idx(s.grid, 8, 4, 2)] & kSetF, 0);
      // Voxel (2, 4, 2) lies behind the robot: R, not free.
      EXPECT_EQ(sets.bits()[idx(s.grid, 2, 4, 2)] & (kSetR | kSetF), kSetR);
    }
  }
}

TEST(SensorSets, LaserOriginInsideAVoxelSeesEveryBeam) {
  TwoSensorScene s;
  const KinematicsData data = fk(*s.model);
  Eigen::Isometry3d world_T_laser = Eigen::Isometry3d::Identity();
  world_T_laser.translation() = Eigen::Vector3d(0.85, 0.15, 0.25);  // centre of voxel (8, 1, 2)
  LaserScan scan;
  scan.angle_min = -M_PI;
  scan.angle_increment = 2.0 * M_PI / 360.0;
  scan.range_min = 0.01;
  scan.range_max = 5.0;
  scan.ranges.assign(360, kInf);
  scan.ranges[0] = 0.06f;  // one obstacle beam backwards (-x): the point (0.79, 0.15)
  SensorProcessingOptions opt;
  opt.planar_free_space = PlanarScanFreeSpace::kSliceCertifiesVoxelLessConservative;
  SensorProcessor proc(*s.model, s.grid, opt);
  SensorVoxelSets sets(s.grid);
  ASSERT_EQ(proc.process(scan, data, nullptr, world_T_laser, Eigen::Isometry3d::Identity(), sets),
            Status::kSuccess);
  // The voxel holding the sensor has every beam in its footprint, among them the obstacle beam
  // whose range 0.06 is below the voxel's farthest corner (0.0707 m): O, never V or F.
  EXPECT_EQ(sets.bits()[idx(s.grid, 8, 1, 2)] & (kSetO | kSetV | kSetF | kSetP), kSetO);
  // The point itself is in voxel (7, 1, 2); voxel (6, 1, 2) lies behind it: O, not F.
  EXPECT_EQ(sets.bits()[idx(s.grid, 7, 1, 2)] & (kSetP | kSetF), kSetP);
  EXPECT_EQ(sets.bits()[idx(s.grid, 6, 1, 2)] & (kSetO | kSetF), kSetO);
  // Voxels (9, 1, 2) (+x) and (8, 3, 2) (+y): every beam there returns nothing: free.
  EXPECT_NE(sets.bits()[idx(s.grid, 9, 1, 2)] & kSetF, 0);
  EXPECT_NE(sets.bits()[idx(s.grid, 8, 3, 2)] & kSetF, 0);
  EXPECT_EQ(sets.bits()[idx(s.grid, 8, 1, 1)], 0);  // not cut by the plane
}

// The simulator's ground truth labels every ray: robot rays must be classified robot; obstacle
// rays obstacle unless their true point lies within the self-filter padding of the robot.
TEST(SensorSets, RayClassesAgreeWithSimulatorGroundTruth) {
  sim::Scene scene = sim::loadScene(resourcePath("scenes/use_case.yaml"));
  sim::SimWorld world(scene);
  const RobotModel& model = world.model();
  const KinematicsData& data = world.robot().kinematics();
  const VoxelGridSpec grid =
      VoxelGridSpec::around(Eigen::Vector3d(0.0, 0.0, 1.25), Eigen::Vector3d(4.0, 4.0, 2.5), 0.05);
  SensorProcessingOptions opt;
  opt.self_filter_padding = 0.03;
  opt.noise.quadratic = 0.0045 + 0.0016;  // 3 sigma + half a disparity step
  RobotPointClassifier near_robot(model, PointClassifierOptions{opt.self_filter_padding + 0.03});
  ASSERT_EQ(near_robot.setConfiguration(data, nullptr), Status::kSuccess);
  const Eigen::Isometry3d base_T_world =
      data.world_T_link[static_cast<std::size_t>(model.linkIndex("omnirob_base_link"))].inverse();
  for (const std::string id : {"kinect_left", "kinect_right", "laser_front"}) {
    const sim::LabelledFrame lf = world.captureNow(id);
    const Eigen::Isometry3d world_T_sensor = headerOf(lf.frame).world_T_sensor;
    SensorProcessor proc(model, grid, opt);
    SensorVoxelSets sets(grid);
    std::vector<RayClass> cls;
    ASSERT_EQ(proc.process(lf.frame, data, nullptr, world_T_sensor, base_T_world, sets, &cls),
              Status::kSuccess);
    ASSERT_EQ(cls.size(), lf.labels.size());
    std::size_t robot_rays = 0, mismatches = 0;
    for (std::size_t r = 0; r < cls.size(); ++r) {
      const sim::RayLabel& l = lf.labels[r];
      if (cls[r] == RayClass::kInvalid) continue;  // dropouts, edges, out of range
      if (l.hit() && l.owner == sim::Owner::kRobot) {
        ++robot_rays;
        if (cls[r] != RayClass::kRobot) ++mismatches;
        EXPECT_EQ(cls[r], RayClass::kRobot) << id << " ray " << r;
      } else if (l.hit() && cls[r] == RayClass::kRobot) {
        // Allowed only within the padding (plus noise) of the robot.
        Eigen::Vector3d dir;
        if (const auto* img = std::get_if<DepthImage>(&lf.frame)) {
          const int w = img->intrinsics.width;
          dir = img->intrinsics.ray(static_cast<double>(r % static_cast<std::size_t>(w)),
                                    static_cast<double>(r / static_cast<std::size_t>(w)));
        } else {
          dir = std::get<LaserScan>(lf.frame).beamDirection(r);
        }
        const Eigen::Vector3d p = world_T_sensor * (dir * static_cast<double>(l.distance));
        EXPECT_NE(near_robot.classifyPoint(p), PointLabel::kOther) << id << " ray " << r;
      } else if (!l.hit()) {
        EXPECT_EQ(cls[r], RayClass::kNoReturn) << id << " ray " << r;
      }
    }
    if (id != "laser_front") { EXPECT_GT(robot_rays, 1000u) << id; }
    EXPECT_EQ(mismatches, 0u) << id;
    if (id != "laser_front") { EXPECT_GT(sets.count(kSetF), 1000u) << id; }
  }
}

}  // namespace
}  // namespace safemanip
