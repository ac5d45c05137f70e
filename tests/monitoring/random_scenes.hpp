#pragma once
// Seeded random scenes of the simulated workspace and the conservativeness check of the
// workspace monitor against the simulator's ground truth, shared by the ctest
// (tests/monitoring/test_conservative.cpp) and the evaluation program
// (benchmarks/monitoring/eval_monitoring.cpp).
//
// A scene: the demonstrator (OmniRob + LWR4) at a random base pose (half of the scenes with a yaw
// that is a multiple of pi / 2 and a grid-aligned position, half with any yaw and position) and a
// random arm configuration within the joint limits; a room with walls, 0 - 2 tables with boxes,
// boxes on the floor, thin poles (cylinders of radius 1 - 2 cm), 0 - 4 people standing, walking
// or reaching with the right arm between a Kinect and the robot's arm, sometimes a trolley; the
// two S300 lasers and the two Kinects (all four, or a subset). Every obstacle keeps a margin from
// the padded robot (walkers for the whole run), so that the self-filter's padding never has to
// decide between robot and obstacle.
//
// The check: after about 0.15 s of simulation fed into a WorkspaceMonitor, at the fusion time,
//  (a) no voxel of the monitored volume whose cube intersects a true obstacle (people, trolleys,
//      objects; the robot excluded) is labelled free (exact: each base-frame voxel cube is tested
//      against every obstacle primitive with the collision module's shape distance, for any yaw);
//  (b) per link, the monitor's distance to the obstacle voxels is at most the true distance to
//      the obstacle primitives that lie wholly inside the monitored volume, plus one voxel
//      diagonal. The obstacle-only distance (unknown space as free) is compared with the
//      primitives whose nearest point lies in an occupied or occluded voxel; the distance that
//      includes unknown space outside the robot's shadow with the primitives whose nearest point
//      lies in any voxel that is not in the robot's shadow;
//  (c) the price of safety: of the voxels that are truly free (no obstacle and not the padded
//      robot intersects them), the fractions labelled occupied, occluded and unknown, over the
//      whole volume and over the part that some sensor contributing free space had in view (V).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <iomanip>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/sim_monitoring.hpp"
#include "safemanip/collision/collision_world.hpp"
#include "safemanip/core/random.hpp"
#include "safemanip/core/resources.hpp"
#include "safemanip/core/robot_geometry.hpp"
#include "safemanip/core/urdf_model.hpp"
#include "safemanip/monitoring/workspace_monitor.hpp"
#include "safemanip/sim/person.hpp"
#include "safemanip/sim/scene.hpp"
#include "safemanip/sim/sim_world.hpp"
#include "safemanip/sim/trolley.hpp"

namespace safemanip::testing {

/// What a random scene emphasises (every family also gets some background clutter).
enum class SceneFamily : int { kPeople = 0, kReaching, kBoxes, kPoles, kMixed };
inline constexpr int kNumSceneFamilies = 5;

inline const char* toString(SceneFamily f) {
  switch (f) {
    case SceneFamily::kPeople: return "people";
    case SceneFamily::kReaching: return "reaching";
    case SceneFamily::kBoxes: return "boxes";
    case SceneFamily::kPoles: return "poles";
    case SceneFamily::kMixed: return "mixed";
  }
  return "unknown";
}

/// Margin between every obstacle and the padded robot [m]: larger than a voxel diagonal (8.7 cm at
/// 5 cm) plus the self-filter's extra padding (3 cm), so no voxel touches both.
inline constexpr double kObstacleMargin = 0.13;
/// Simulated time fed into the monitor before the fused snapshot is checked [s].
inline constexpr double kRunTime = 0.15;
inline constexpr double kSimDt = 1.0 / 150.0;

/// A generated scene with its world.
struct RandomScene {
  std::uint64_t seed = 0;
  SceneFamily family = SceneFamily::kPeople;
  bool aligned_base = true;  ///< Yaw a multiple of pi / 2 and a grid-aligned base position.
  sim::Scene scene;
  std::vector<std::string> sensor_ids;  ///< The sensors the monitor fuses.
  int num_people = 0, num_reaching = 0, num_walking = 0, num_poles = 0, num_boxes = 0;
  std::unique_ptr<sim::SimWorld> world;
};

namespace detail {

inline Eigen::Isometry3d poseXyzYaw(double x, double y, double z, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

inline double minDistanceTo(const std::vector<PlacedShape>& robot, const Shape& shape,
                            const Eigen::Isometry3d& world_T_shape) {
  double best = std::numeric_limits<double>::infinity();
  ShapeDistance d;
  for (const PlacedShape& r : robot) {
    if (shapeDistance(*r.shape, r.world_T_shape, r.padding, shape, world_T_shape, 0.0, d) ==
        Status::kSuccess) {
      best = std::min(best, d.distance);
    }
  }
  return best;
}

inline double minDistanceTo(const std::vector<PlacedShape>& robot,
                            const std::vector<sim::Primitive>& prims) {
  double best = std::numeric_limits<double>::infinity();
  for (const sim::Primitive& p : prims) {
    best = std::min(best, minDistanceTo(robot, *p.shape, p.world_T_shape));
  }
  return best;
}

}  // namespace detail

/// Generates random scenes around the demonstrator (the robot model is loaded once).
class RandomSceneGenerator {
 public:
  RandomSceneGenerator() {
    UrdfOptions options;
    options.planar_base = true;
    model_path_ = resourcePath("robots/omnirob_lwr4.urdf");
    model_ = UrdfRobotModel::fromFile(model_path_, options);
  }

  const std::shared_ptr<const RobotModel>& model() const { return model_; }

  /// The scene of `seed` (the same seed gives the same scene). Family = seed mod 5.
  RandomScene generate(std::uint64_t seed) const {
    RandomScene out;
    out.seed = seed;
    out.family = static_cast<SceneFamily>(seed % kNumSceneFamilies);
    Rng rng(0x9E3779B97F4A7C15ULL ^ (seed * 0xBF58476D1CE4E5B9ULL + 12345));
    const RobotModel& m = *model_;
    sim::Scene& s = out.scene;
    s.name = "random_" + std::to_string(seed);
    s.source = "<random scene seed " + std::to_string(seed) + ">";
    s.robot.model_file = model_path_;
    s.robot.planar_base = true;
    s.robot.seed = seed + 1;

    // ---- robot base pose and arm --------------------------------------------------------------
    out.aligned_base = rng.uniform01() < 0.5;
    double bx, by, byaw;
    if (out.aligned_base) {
      bx = 0.05 * static_cast<double>(static_cast<int>(rng.index(41)) - 20);
      by = 0.05 * static_cast<double>(static_cast<int>(rng.index(41)) - 20);
      byaw = 0.5 * M_PI * static_cast<double>(static_cast<int>(rng.index(4)) - 1);
    } else {
      bx = rng.uniform(-1.0, 1.0);
      by = rng.uniform(-1.0, 1.0);
      byaw = rng.uniform(-M_PI, M_PI);
    }
    const Eigen::Isometry3d world_T_base = detail::poseXyzYaw(bx, by, 0.0, byaw);
    Eigen::VectorXd q = Eigen::VectorXd::Zero(m.numJoints());
    KinematicsData data = m.makeData();
    std::vector<PlacedShape> robot;
    const Shape floor_shape = Shape::box(14.0, 14.0, 0.05);
    const Eigen::Isometry3d world_T_floor = detail::poseXyzYaw(bx, by, -0.025, 0.0);
    for (int attempt = 0;; ++attempt) {
      if (attempt > 200) throw std::runtime_error("no collision-free arm configuration found");
      q.setZero();
      q[m.jointIndex("base_x")] = bx;
      q[m.jointIndex("base_y")] = by;
      q[m.jointIndex("base_yaw")] = byaw;
      const bool working_pose = rng.uniform01() < 0.5;
      const double nominal[7] = {0.0, -0.5, 0.0, 1.2, 0.0, -0.8, 0.0};
      for (int j = 1; j <= 7; ++j) {
        const int k = m.jointIndex("lwr_joint_" + std::to_string(j));
        const JointInfo& info = m.joints()[static_cast<std::size_t>(k)];
        double v = working_pose ? nominal[j - 1] + rng.uniform(-0.5, 0.5)
                                : rng.uniform(info.lower, info.upper);
        q[k] = std::clamp(v, info.lower, info.upper);
      }
      if (m.forwardKinematics(q, data) != Status::kSuccess) continue;
      placeRobotShapes(m, data, nullptr, robot);
      // The arm (beyond its first two links) keeps clear of the floor and the platform.
      bool ok = true;
      ShapeDistance d;
      for (const PlacedShape& a : robot) {
        if (linkGroup(m, a.link) != LinkGroup::kManipulator) continue;
        const std::string& name = m.links()[static_cast<std::size_t>(a.link)].name;
        if (name == "lwr_link_0" || name == "lwr_link_1") continue;
        if (detail::minDistanceTo({a}, floor_shape, world_T_floor) < 0.08) ok = false;
        for (const PlacedShape& p : robot) {
          if (linkGroup(m, p.link) != LinkGroup::kPlatform) continue;
          if (shapeDistance(*a.shape, a.world_T_shape, a.padding, *p.shape, p.world_T_shape,
                            p.padding, d) == Status::kSuccess &&
              d.distance < 0.03) {
            ok = false;
          }
        }
        if (!ok) break;
      }
      if (ok) break;
    }
    for (int j = 0; j < m.numJoints(); ++j) {
      s.robot.start[m.joints()[static_cast<std::size_t>(j)].name] = q[j];
    }
    auto toWorld = [&](const Eigen::Vector3d& p_base) { return world_T_base * p_base; };

    // ---- room ---------------------------------------------------------------------------------
    s.objects.push_back({"floor", sim::ObjectKind::kFloor, floor_shape, world_T_floor});
    {
      const double hx = rng.uniform(2.6, 4.5), hy = rng.uniform(2.6, 4.5);
      const double cx = bx + rng.uniform(-0.3, 0.3), cy = by + rng.uniform(-0.3, 0.3);
      s.objects.push_back({"wall_n", sim::ObjectKind::kWall, Shape::box(2 * hx + 0.4, 0.2, 3.0),
                           detail::poseXyzYaw(cx, cy + hy + 0.1, 1.5, 0.0)});
      s.objects.push_back({"wall_s", sim::ObjectKind::kWall, Shape::box(2 * hx + 0.4, 0.2, 3.0),
                           detail::poseXyzYaw(cx, cy - hy - 0.1, 1.5, 0.0)});
      s.objects.push_back({"wall_e", sim::ObjectKind::kWall, Shape::box(0.2, 2 * hy, 3.0),
                           detail::poseXyzYaw(cx + hx + 0.1, cy, 1.5, 0.0)});
      s.objects.push_back({"wall_w", sim::ObjectKind::kWall, Shape::box(0.2, 2 * hy, 3.0),
                           detail::poseXyzYaw(cx - hx - 0.1, cy, 1.5, 0.0)});
    }

    // Adds an object if it keeps the margin from the robot.
    auto tryObject = [&](const std::string& name, sim::ObjectKind kind, const Shape& shape,
                         const Eigen::Isometry3d& world_T_object) {
      if (detail::minDistanceTo(robot, shape, world_T_object) < kObstacleMargin) return false;
      s.objects.push_back({name, kind, shape, world_T_object});
      return true;
    };
    // A random point on the floor around the robot, base frame, at a distance in [r0, r1].
    auto around = [&](double r0, double r1) {
      const double a = rng.uniform(-M_PI, M_PI), r = rng.uniform(r0, r1);
      return Eigen::Vector2d(r * std::cos(a), r * std::sin(a));
    };
    const SceneFamily fam = out.family;

    // ---- tables with boxes --------------------------------------------------------------------
    struct Table {
      Eigen::Isometry3d world_T_top;
      Eigen::Vector2d half;
      double top_z;
    };
    std::vector<Table> tables;
    const int num_tables = static_cast<int>(rng.index(fam == SceneFamily::kBoxes ? 3 : 2));
    for (int t = 0, tries = 0; t < num_tables && tries < 20; ++tries) {
      const Eigen::Vector2d c = around(1.2, 2.0);
      const double sx = rng.uniform(0.6, 1.0), sy = rng.uniform(0.8, 1.6);
      const double h = rng.uniform(0.72, 0.95), yaw = rng.uniform(-M_PI, M_PI);
      const Eigen::Vector3d cw = toWorld(Eigen::Vector3d(c.x(), c.y(), 0.0));
      const Eigen::Isometry3d top = detail::poseXyzYaw(cw.x(), cw.y(), h - 0.025, yaw);
      const std::string name = "table_" + std::to_string(t);
      if (!tryObject(name, sim::ObjectKind::kWorkbench, Shape::box(sx, sy, 0.05), top)) continue;
      for (int l = 0; l < 4; ++l) {
        const double lx = (l % 2 ? 1 : -1) * (0.5 * sx - 0.05);
        const double ly = (l / 2 ? 1 : -1) * (0.5 * sy - 0.05);
        Eigen::Isometry3d leg = top;
        leg.translation() = top * Eigen::Vector3d(lx, ly, 0.0);
        leg.translation().z() = 0.5 * (h - 0.05);
        s.objects.push_back({name + "_leg_" + std::to_string(l), sim::ObjectKind::kWorkbench,
                             Shape::box(0.05, 0.05, h - 0.05), leg});
      }
      tables.push_back({top, Eigen::Vector2d(0.5 * sx, 0.5 * sy), h});
      ++t;
    }
    int box_id = 0;
    auto addBox = [&](const Eigen::Isometry3d& support_T, double support_z) {
      const Eigen::Vector3d size(rng.uniform(0.05, 0.4), rng.uniform(0.05, 0.4),
                                 rng.uniform(0.05, 0.4));
      Eigen::Isometry3d T = support_T;
      T.linear() = Eigen::AngleAxisd(rng.uniform(-M_PI, M_PI), Eigen::Vector3d::UnitZ())
                       .toRotationMatrix();
      T.translation().z() = support_z + 0.5 * size.z();
      if (tryObject("box_" + std::to_string(box_id), sim::ObjectKind::kPart, Shape::box(size), T)) {
        ++box_id;
        ++out.num_boxes;
      }
    };
    for (const Table& t : tables) {
      const int n = static_cast<int>(rng.index(fam == SceneFamily::kBoxes ? 4 : 3));
      for (int i = 0; i < n; ++i) {
        Eigen::Isometry3d at = Eigen::Isometry3d::Identity();
        at.translation() = t.world_T_top * Eigen::Vector3d(rng.uniform(-0.7, 0.7) * t.half.x(),
                                                           rng.uniform(-0.7, 0.7) * t.half.y(), 0);
        addBox(at, t.top_z);
      }
    }
    const int floor_boxes =
        static_cast<int>(rng.index(fam == SceneFamily::kBoxes || fam == SceneFamily::kMixed ? 5 : 2));
    for (int i = 0; i < floor_boxes; ++i) {
      const Eigen::Vector2d c = around(0.7, 1.9);
      Eigen::Isometry3d at = Eigen::Isometry3d::Identity();
      at.translation() = toWorld(Eigen::Vector3d(c.x(), c.y(), 0.0));
      addBox(at, 0.0);
    }

    // ---- thin poles ---------------------------------------------------------------------------
    const int num_poles = static_cast<int>(
        fam == SceneFamily::kPoles ? 2 + rng.index(4) : rng.index(fam == SceneFamily::kMixed ? 3 : 2));
    for (int i = 0, tries = 0; i < num_poles && tries < 30; ++tries) {
      const Eigen::Vector2d c = around(0.6, 1.9);
      const double r = rng.uniform(0.01, 0.02), len = rng.uniform(0.4, 2.2);
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() = toWorld(Eigen::Vector3d(c.x(), c.y(), 0.0));
      if (rng.uniform01() < 0.3) {  // leaning
        const double tilt = rng.uniform(0.1, 0.5), dir = rng.uniform(-M_PI, M_PI);
        T.linear() = (Eigen::AngleAxisd(dir, Eigen::Vector3d::UnitZ()) *
                      Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY()))
                         .toRotationMatrix();
      }
      T.translation() += T.linear() * Eigen::Vector3d(0, 0, 0.5 * len);
      if (tryObject("pole_" + std::to_string(i), sim::ObjectKind::kOther, Shape::cylinder(r, len),
                    T)) {
        ++i;
        ++out.num_poles;
      }
    }

    // ---- people -------------------------------------------------------------------------------
    int num_people = static_cast<int>(rng.index(5));
    if (fam == SceneFamily::kPeople) num_people = 1 + static_cast<int>(rng.index(4));
    if (fam == SceneFamily::kReaching) num_people = 1 + static_cast<int>(rng.index(3));
    if (fam == SceneFamily::kPoles || fam == SceneFamily::kBoxes) num_people = static_cast<int>(rng.index(2));
    const int kinect_link[2] = {m.linkIndex("kinect_left"), m.linkIndex("kinect_right")};
    const Eigen::Vector3d tcp = data.world_T_link[static_cast<std::size_t>(m.linkIndex("tcp"))].translation();
    const Eigen::Vector3d elbow =
        data.world_T_link[static_cast<std::size_t>(m.linkIndex("lwr_link_3"))].translation();
    for (int i = 0, tries = 0; i < num_people && tries < 60; ++tries) {
      sim::PersonSpec p;
      p.name = "person_" + std::to_string(i);
      p.body.height = rng.uniform(1.55, 1.95);
      p.body.shoulder_width = rng.uniform(0.36, 0.48);
      p.body.torso_radius = rng.uniform(0.13, 0.17);
      const double u = rng.uniform01();
      const bool reaching = (fam == SceneFamily::kReaching && i == 0) || u < 0.3;
      const bool walking = !reaching && u < 0.65;
      double speed = 0.0;
      if (reaching) {
        // Reach with the right arm towards a point between a Kinect and the arm.
        const Eigen::Vector3d cam =
            data.world_T_link[static_cast<std::size_t>(kinect_link[rng.index(2)])].translation();
        const Eigen::Vector3d target_arm = rng.uniform01() < 0.5 ? tcp : elbow;
        const Eigen::Vector3d target =
            cam + rng.uniform(0.35, 0.75) * (target_arm - cam) +
            Eigen::Vector3d(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1));
        // Stand beside the target, about an arm's length away, on the far side of the robot.
        const Eigen::Vector3d base_p = world_T_base.inverse() * target;
        const double side = base_p.y() >= 0 ? 1.0 : -1.0;
        const Eigen::Vector2d stand_b(
            base_p.x() + rng.uniform(-0.3, 0.3),
            side * std::max(std::abs(base_p.y()) + rng.uniform(0.5, 0.75), 0.75));
        const Eigen::Vector3d stand = toWorld(Eigen::Vector3d(stand_b.x(), stand_b.y(), 0.0));
        const double approach = rng.uniform(-M_PI, M_PI);
        p.start = stand.head<2>() + 0.4 * Eigen::Vector2d(std::cos(approach), std::sin(approach));
        const double face = std::atan2(target.y() - stand.y(), target.x() - stand.x());
        p.start_yaw = face;
        p.start_time = -4.0;
        sim::Waypoint w;
        w.position = stand.head<2>();
        w.speed = 0.8;
        w.wait = 30.0;
        w.reach = target;
        w.face_yaw = face;
        p.path.push_back(w);
      } else if (walking) {
        // Walk a straight line past the robot at up to 1.6 m/s, already under way.
        const Eigen::Vector2d c = around(0.9, 1.8);
        const double dir = rng.uniform(-M_PI, M_PI);
        const Eigen::Vector2d d(std::cos(dir), std::sin(dir));
        speed = rng.uniform(0.5, sim::kMaxPersonSpeed);
        const Eigen::Vector3d a = toWorld(Eigen::Vector3d(c.x() - 3.0 * d.x(), c.y() - 3.0 * d.y(), 0));
        const Eigen::Vector3d b = toWorld(Eigen::Vector3d(c.x() + 3.0 * d.x(), c.y() + 3.0 * d.y(), 0));
        p.start = a.head<2>();
        p.start_yaw = std::atan2(b.y() - a.y(), b.x() - a.x());
        p.start_time = -3.0 / speed + rng.uniform(-0.3, 0.3);  // near c at t = 0
        sim::Waypoint w;
        w.position = b.head<2>();
        w.speed = speed;
        p.path.push_back(w);
      } else {
        const Eigen::Vector2d c = around(0.8, 1.9);
        const Eigen::Vector3d cw = toWorld(Eigen::Vector3d(c.x(), c.y(), 0));
        p.start = cw.head<2>();
        p.start_yaw = rng.uniform(-M_PI, M_PI);
      }
      // Keep the margin over the whole run (walkers move at most speed * run time).
      const sim::Person person(p);
      double clearance = std::numeric_limits<double>::infinity();
      for (double t = 0.0; t <= kRunTime + 0.1; t += 0.025) {
        std::vector<sim::Primitive> prims;
        person.appendPrimitives(t, 0, prims);
        clearance = std::min(clearance, detail::minDistanceTo(robot, prims));
      }
      if (clearance < kObstacleMargin + (walking ? 0.05 : 0.0)) continue;
      s.people.push_back(p);
      ++i;
      ++out.num_people;
      out.num_reaching += reaching ? 1 : 0;
      out.num_walking += walking ? 1 : 0;
    }

    // ---- a trolley, sometimes -----------------------------------------------------------------
    if (fam == SceneFamily::kMixed && rng.uniform01() < 0.5) {
      const Eigen::Vector2d c = around(1.4, 1.9);
      sim::TrolleySpec t;
      t.name = "trolley";
      t.size = Eigen::Vector3d(rng.uniform(0.6, 0.9), rng.uniform(0.4, 0.6), rng.uniform(0.7, 1.0));
      t.start = toWorld(Eigen::Vector3d(c.x(), c.y(), 0)).head<2>();
      std::vector<sim::Primitive> prims;
      sim::Trolley(t).appendPrimitives(0.0, 0, prims);
      if (detail::minDistanceTo(robot, prims) >= kObstacleMargin) {
        s.trolleys.push_back(t);
      }
    }

    // ---- sensors ------------------------------------------------------------------------------
    const double sensor_choice = rng.uniform01();
    if (sensor_choice < 0.6) {
      out.sensor_ids = {"laser_front", "laser_rear", "kinect_left", "kinect_right"};
    } else if (sensor_choice < 0.8) {
      out.sensor_ids = {"kinect_left", "kinect_right"};
    } else {
      out.sensor_ids = {"laser_front", "kinect_left"};
    }
    const char* presets[4] = {"s300", "s300", "kinect", "kinect"};
    const char* ids[4] = {"laser_front", "laser_rear", "kinect_left", "kinect_right"};
    const double phases[4] = {0.0, 0.02, 0.0, 0.0167};
    for (int k = 0; k < 4; ++k) {
      sim::SensorSpec spec = sim::sensorPreset(presets[k]);
      spec.id = ids[k];
      spec.mount.link = ids[k];
      spec.phase = phases[k];
      spec.seed = seed * 8 + static_cast<std::uint64_t>(k) + 1;
      s.sensors.push_back(spec);
    }
    out.world = std::make_unique<sim::SimWorld>(s, model_);
    return out;
  }

 private:
  std::string model_path_;
  std::shared_ptr<const RobotModel> model_;
};

// ---- evaluation ---------------------------------------------------------------------------------

/// The figures of one scene.
struct SceneEvaluation {
  Status update_status = Status::kNoSolution;
  double fusion_time = 0.0;      ///< [s]
  double truth_time_error = 0.0;  ///< |world time - fusion time| (0: truth at the fusion time) [s]
  std::size_t voxels = 0;
  std::size_t truly_occupied = 0;  ///< Voxels a true obstacle intersects
  std::size_t violations = 0;      ///< (a): truly occupied voxels labelled free
  std::vector<std::string> violation_reports;  ///< The first few, described in full
  // (b)
  int links_checked = 0;          ///< Link / primitive pairs with an obstacle-labelled nearest voxel
  int links_checked_unknown = 0;  ///< ... with a nearest voxel not in the robot's shadow
  double max_excess = -std::numeric_limits<double>::infinity();  ///< monitor - truth [m]
  double max_excess_unknown = -std::numeric_limits<double>::infinity();
  std::vector<std::string> distance_reports;
  double diagonal = 0.0;  ///< One voxel diagonal [m]
  double monitor_min = std::numeric_limits<double>::infinity();  ///< obstacles.minimum [m]
  // (c)
  std::size_t truly_free = 0;
  std::size_t free_occupied = 0, free_occluded = 0, free_unknown = 0, free_unknown_shadow = 0;
  std::size_t free_in_view = 0;  ///< Truly free voxels in V of a sensor contributing free space
  std::size_t in_view_occupied = 0, in_view_occluded = 0, in_view_unknown = 0;
  double unknown_fraction = 0.0;  ///< Snapshot's unknown voxels / all voxels

  double fraction(std::size_t n, std::size_t of) const {
    return of == 0 ? 0.0 : static_cast<double>(n) / static_cast<double>(of);
  }
  double priceOfSafety() const {
    return fraction(free_occupied + free_occluded + free_unknown, truly_free);
  }
  double priceOfSafetyInView() const {
    return fraction(in_view_occupied + in_view_occluded + in_view_unknown, free_in_view);
  }
};

namespace detail {

inline std::string describePrimitive(const sim::SimWorld& world, const sim::Primitive& p) {
  std::ostringstream o;
  switch (p.owner) {
    case sim::Owner::kObject:
      o << "object '" << world.scene().objects.at(static_cast<std::size_t>(p.owner_index)).name << "'";
      break;
    case sim::Owner::kPerson:
      o << "person '" << world.scene().people.at(static_cast<std::size_t>(p.owner_index)).name
        << "' " << sim::bodyPartName(p.part);
      break;
    case sim::Owner::kTrolley:
      o << "trolley '" << world.scene().trolleys.at(static_cast<std::size_t>(p.owner_index)).name << "'";
      break;
    case sim::Owner::kRobot: o << "robot link " << p.owner_index; break;
  }
  o << " (" << toString(p.shape->type) << ")";
  return o.str();
}

inline std::string setBits(std::uint8_t b) {
  std::string s;
  if (b & kSetP) s += "P";
  if (b & kSetO) s += "O";
  if (b & kSetR) s += "R";
  if (b & kSetV) s += "V";
  if (b & kSetF) s += "F";
  return s.empty() ? "-" : s;
}

/// Axis-aligned bounds of a placed shape in frame `frame_T_world` (exact for boxes, from the
/// bounding sphere otherwise).
inline Eigen::AlignedBox3d boundsIn(const Shape& shape, const Eigen::Isometry3d& frame_T_shape) {
  Eigen::AlignedBox3d box;
  if (shape.type == ShapeType::kBox) {
    const Eigen::Vector3d h = 0.5 * shape.box_size;
    const Eigen::Vector3d e = frame_T_shape.linear().cwiseAbs() * h;
    box.extend(frame_T_shape.translation() - e);
    box.extend(frame_T_shape.translation() + e);
  } else {
    const double r = shape.boundingRadius();
    box.extend(frame_T_shape.translation() - Eigen::Vector3d::Constant(r));
    box.extend(frame_T_shape.translation() + Eigen::Vector3d::Constant(r));
  }
  return box;
}

/// For every voxel of `grid` (base frame): the index of the first of `shapes` whose cube it
/// intersects (shape distance <= 1e-9 m, touching counts), -1 for none.
template <typename GetShape>
void markIntersected(const VoxelGridSpec& grid, std::size_t num_shapes, GetShape get,
                     std::vector<int>& owner) {
  const Shape voxel = Shape::box(grid.resolution, grid.resolution, grid.resolution);
  ShapeDistance d;
  for (std::size_t s = 0; s < num_shapes; ++s) {
    const Shape* shape = nullptr;
    Eigen::Isometry3d base_T_shape;
    double padding = 0.0;
    get(s, shape, base_T_shape, padding);
    Eigen::AlignedBox3d b = boundsIn(*shape, base_T_shape);
    b.min().array() -= padding;
    b.max().array() += padding;
    const Eigen::Vector3i lo = ((b.min() - grid.origin) / grid.resolution)
                                   .array().floor().cast<int>().max(0);
    const Eigen::Vector3i hi = ((b.max() - grid.origin) / grid.resolution)
                                   .array().floor().cast<int>().min(grid.size.array() - 1);
    for (int z = lo.z(); z <= hi.z(); ++z) {
      for (int y = lo.y(); y <= hi.y(); ++y) {
        for (int x = lo.x(); x <= hi.x(); ++x) {
          const std::size_t k = static_cast<std::size_t>(x) +
                                static_cast<std::size_t>(grid.size.x()) *
                                    (static_cast<std::size_t>(y) +
                                     static_cast<std::size_t>(grid.size.y()) * static_cast<std::size_t>(z));
          if (owner[k] >= 0) continue;
          Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
          T.translation() = grid.origin + grid.resolution * (Eigen::Vector3d(x, y, z).array() + 0.5).matrix();
          if (shapeDistance(voxel, T, 0.0, *shape, base_T_shape, padding, d) == Status::kSuccess &&
              d.distance <= 1e-9) {
            owner[k] = static_cast<int>(s);
          }
        }
      }
    }
  }
}

}  // namespace detail

/// Runs one random scene through a monitor of its sensors and checks it (see the file comment).
/// `max_reports`: how many violations to describe in full. `alter_frame`, if given, changes every
/// frame before the monitor gets it (for negative controls).
inline SceneEvaluation evaluateScene(RandomScene& rs, std::size_t max_reports = 5,
                                     const std::function<void(SensorFrame&)>& alter_frame = nullptr) {
  SceneEvaluation ev;
  sim::SimWorld& world = *rs.world;
  WorkspaceMonitor monitor(world.robot().modelPtr(), monitoredSensorsFor(rs.scene, rs.sensor_ids));
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(world.model().numJoints());

  // Feed until kRunTime has passed and the last step delivered a frame, so that the truth (the
  // world now) is the truth at the fusion time (the newest frame's stamp).
  monitor.pushJointState(world.time(), world.robot().position());
  for (int step = 0; step < 1000; ++step) {
    world.step(kSimDt, zero);
    monitor.pushJointState(world.time(), world.robot().position());
    bool accepted = false;
    for (sim::LabelledFrame& f : world.pollSensors()) {
      if (alter_frame) alter_frame(f.frame);
      if (monitor.addFrame(f.frame) == Status::kSuccess) accepted = true;
    }
    if (accepted && world.time() >= kRunTime - 1e-9) break;
  }
  MonitorSnapshot snap;
  ev.update_status = monitor.update(snap);
  if (ev.update_status != Status::kSuccess || !snap.model) return ev;
  ev.fusion_time = snap.stamp;
  ev.truth_time_error = std::abs(world.time() - snap.stamp);
  ev.unknown_fraction = snap.unknown_fraction;
  const VoxelObstacleModel& model = *snap.model;
  const VoxelGridSpec& g = model.grid();
  ev.voxels = model.numVoxels();
  ev.diagonal = std::sqrt(3.0) * g.resolution;
  const Eigen::Isometry3d base_T_world = snap.world_T_base.inverse();

  // Truth: obstacle primitives (everything but the robot) and the padded robot, in the base frame.
  const sim::WorldGeometry& geometry = world.geometry();
  std::vector<const sim::Primitive*> obstacles;
  for (const sim::Primitive& p : geometry.primitives) {
    if (p.owner != sim::Owner::kRobot) obstacles.push_back(&p);
  }
  std::vector<int> occupant(g.numVoxels(), -1), robot_voxel(g.numVoxels(), -1);
  detail::markIntersected(g, obstacles.size(),
                          [&](std::size_t i, const Shape*& s, Eigen::Isometry3d& T, double& pad) {
                            s = obstacles[i]->shape;
                            T = base_T_world * obstacles[i]->world_T_shape;
                            pad = 0.0;
                          },
                          occupant);
  std::vector<PlacedShape> robot;
  placeRobotShapes(world.model(), world.robot().kinematics(), &world.robot().attachedObjects(), robot);
  detail::markIntersected(g, robot.size(),
                          [&](std::size_t i, const Shape*& s, Eigen::Isometry3d& T, double& pad) {
                            s = robot[i].shape;
                            T = base_T_world * robot[i].world_T_shape;
                            pad = robot[i].padding;
                          },
                          robot_voxel);

  // Which voxels some sensor contributing free space had in view.
  const std::size_t num_sensors = monitor.sensors().size();
  const std::uint8_t* cells = model.rawCells();
  for (std::size_t k = 0; k < g.numVoxels(); ++k) {
    const VoxelLabel label = VoxelObstacleModel::decodeLabel(cells[k]);
    const bool robot_flag = (cells[k] & VoxelObstacleModel::kRobotFlag) != 0;
    if (occupant[k] >= 0) {
      ++ev.truly_occupied;
      if (label == VoxelLabel::kFree) {
        ++ev.violations;
        if (ev.violation_reports.size() < max_reports) {
          const Eigen::Vector3i ijk = model.voxelIndex(k);
          const Eigen::Vector3d c = model.voxelCenter(ijk);
          std::ostringstream o;
          o << std::setprecision(4) << "seed " << rs.seed << " (" << toString(rs.family)
            << "): voxel (" << ijk.transpose() << ") centre base (" << c.transpose()
            << ") world (" << (snap.world_T_base * c).transpose() << ") labelled free"
            << (robot_flag ? " [robot flag]" : "") << "; truth: intersects "
            << detail::describePrimitive(world, *obstacles[static_cast<std::size_t>(occupant[k])]);
          ShapeDistance d;
          Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
          T.translation() = snap.world_T_base * c;
          const sim::Primitive& p = *obstacles[static_cast<std::size_t>(occupant[k])];
          if (shapeDistance(Shape::sphere(1e-6), T, 0.0, *p.shape, p.world_T_shape, 0.0, d) ==
              Status::kSuccess) {
            o << " (centre " << d.distance << " m from its surface)";
          }
          o << "; sets:";
          for (std::size_t i = 0; i < num_sensors; ++i) {
            const SensorVoxelSets& sets = monitor.lastSensorSets(i);
            o << " " << monitor.sensors()[i].id << "=" << detail::setBits(sets.bits()[k])
              << (sets.contributes_free_space ? "" : "(no free)") << "@" << sets.stamp;
          }
          ev.violation_reports.push_back(o.str());
        }
      }
      continue;
    }
    if (robot_voxel[k] >= 0 || robot_flag) continue;
    ++ev.truly_free;
    bool in_view = false;
    for (std::size_t i = 0; i < num_sensors && !in_view; ++i) {
      const SensorVoxelSets& sets = monitor.lastSensorSets(i);
      in_view = sets.contributes_free_space && (sets.bits()[k] & kSetV) != 0;
    }
    ev.free_in_view += in_view ? 1 : 0;
    switch (label) {
      case VoxelLabel::kOccupied:
        ++ev.free_occupied;
        ev.in_view_occupied += in_view ? 1 : 0;
        break;
      case VoxelLabel::kOccluded:
        ++ev.free_occluded;
        ev.in_view_occluded += in_view ? 1 : 0;
        break;
      case VoxelLabel::kUnknown:
        ++ev.free_unknown;
        ev.free_unknown_shadow += (cells[k] & VoxelObstacleModel::kRobotShadowFlag) ? 1 : 0;
        ev.in_view_unknown += in_view ? 1 : 0;
        break;
      case VoxelLabel::kFree: break;
    }
  }

  // (b) Distances per link.
  MonitorDistance dist;
  if (monitor.distance(snap, dist) != Status::kSuccess) {
    ev.distance_reports.push_back("seed " + std::to_string(rs.seed) + ": distance() failed");
    return ev;
  }
  ev.monitor_min = dist.obstacles.minimum.distance;
  const Eigen::AlignedBox3d volume(g.origin, g.maxCorner());
  const int num_links = world.model().numLinks();
  std::vector<double> truth_obs(static_cast<std::size_t>(num_links),
                                std::numeric_limits<double>::infinity());
  std::vector<double> truth_unk = truth_obs;
  std::vector<std::string> nearest_obs(static_cast<std::size_t>(num_links)), nearest_unk = nearest_obs;
  ShapeDistance d;
  for (const sim::Primitive* p : obstacles) {
    if (!volume.contains(detail::boundsIn(*p->shape, base_T_world * p->world_T_shape))) continue;
    for (const PlacedShape& r : robot) {
      if (shapeDistance(*r.shape, r.world_T_shape, r.padding, *p->shape, p->world_T_shape, 0.0, d) !=
          Status::kSuccess) {
        continue;
      }
      Eigen::Vector3i ijk;
      if (!model.voxelIndex(base_T_world * d.point_b, ijk)) continue;
      const std::uint8_t cell = cells[model.linearIndex(ijk)];
      if (cell & VoxelObstacleModel::kRobotFlag) continue;
      const VoxelLabel label = VoxelObstacleModel::decodeLabel(cell);
      const std::size_t l = static_cast<std::size_t>(r.link);
      const bool obstacle_label = label == VoxelLabel::kOccupied || label == VoxelLabel::kOccluded;
      const bool shadow =
          label == VoxelLabel::kUnknown && (cell & VoxelObstacleModel::kRobotShadowFlag) != 0;
      if (obstacle_label && d.distance < truth_obs[l]) {
        truth_obs[l] = d.distance;
        nearest_obs[l] = detail::describePrimitive(world, *p);
      }
      if (!shadow && d.distance < truth_unk[l]) {
        truth_unk[l] = d.distance;
        nearest_unk[l] = detail::describePrimitive(world, *p);
      }
    }
  }
  for (int l = 0; l < num_links; ++l) {
    const std::size_t k = static_cast<std::size_t>(l);
    const std::string& name = world.model().links()[k].name;
    if (std::isfinite(truth_obs[k])) {
      ++ev.links_checked;
      const double excess = dist.obstacles.links[k].distance - truth_obs[k];
      ev.max_excess = std::max(ev.max_excess, excess);
      if (excess > ev.diagonal) {
        std::ostringstream o;
        o << "seed " << rs.seed << " (" << toString(rs.family) << "): link " << name
          << " obstacle distance " << dist.obstacles.links[k].distance << " m > true "
          << truth_obs[k] << " m to " << nearest_obs[k] << " + diagonal " << ev.diagonal;
        ev.distance_reports.push_back(o.str());
      }
    }
    if (std::isfinite(truth_unk[k])) {
      ++ev.links_checked_unknown;
      const double excess = dist.including_unknown.links[k].distance - truth_unk[k];
      ev.max_excess_unknown = std::max(ev.max_excess_unknown, excess);
      if (excess > ev.diagonal) {
        std::ostringstream o;
        o << "seed " << rs.seed << " (" << toString(rs.family) << "): link " << name
          << " distance including unknown " << dist.including_unknown.links[k].distance
          << " m > true " << truth_unk[k] << " m to " << nearest_unk[k] << " + diagonal "
          << ev.diagonal;
        ev.distance_reports.push_back(o.str());
      }
    }
  }
  return ev;
}

}  // namespace safemanip::testing
