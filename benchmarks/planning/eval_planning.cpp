// eval_planning: planning to Cartesian goals, our planners beside OMPL 1.5 with the same
// collision checker (MotionValidator::checkState as OMPL's StateValidityChecker and the
// certified segment check as OMPL's MotionValidator), on two problem sets:
//
// 1. MotionBenchMaker Panda problems (7 scenarios x 100; the data directory's
//    vamp/resources/panda/problems.tar.bz2, extracted at run time into a temporary directory,
//    or --problems-dir) with panda_spherized.urdf. The Cartesian goal is the panda_hand frame
//    at the request's goal configuration (forward kinematics). Self-collision: the default
//    matrix (adjacent links) plus the pairs the scene's allowed_collision_matrix allows.
//    The program prints how many of the requests' start and goal configurations our validator
//    (checkState with the scene's matrix) rejects and how many it accepts only thanks to the
//    scene's matrix. Of all 700: no start rejected; one goal configuration,
//    table_pick_panda/0041 (environment clearance -0.0036 m: the spheres enclose the meshes
//    that MotionBenchMaker validated with; the Cartesian goal may still be reached by another
//    configuration); none valid only thanks to the scene's matrix.
// 2. The 10-DoF OmniRob + LWR4 (planar base, its x and y limited to the hall's interior,
//    |x| <= 4.4 m, |y| <= 3.4 m, for every planner) in the simulated use-case hall
//    (share/safemanip/scenes/use_case.yaml; every object but the floor is an obstacle), 100
//    seeded problems by this procedure, for problem i with Rng(seed * 1000003 + i):
//    - start: base x uniform in [-1.5, 1.5] m, y in [-1.0, 1.0] m (the aisle between the
//      workbenches), yaw uniform in [-pi, pi); the arm in the scene's transport configuration
//      (robot.start: lwr_joint_2 -0.5, lwr_joint_4 1.2, lwr_joint_6 -0.8, others 0: the TCP
//      about 1 m ahead of the platform centre, 1.12 m high); redrawn until checkState accepts it;
//    - goal kind i mod 3, the TCP frame's pose:
//      pick = 0.10 m above the top of part i/3 mod 3 of (part_screws, part_tools, part_small) on
//      workbench A (the fingers end 0.06 m above it), a top-down grasp tilted 30 deg away from
//      the platform (z axis toward -x and down), turned uniformly about its z axis;
//      place = 0.15 m above workbench B's top at x in [2.3, 2.7] m, y in [-0.7, 0.7] m (the part
//      of the top within reach from its near edge; not within 0.25 m of part_delivered in both
//      x and y), tilted 30 deg toward +x, turned uniformly;
//      handover = 0.35 to 0.5 m in front of worker_b's standing position (3.35, 0.2) beyond
//      workbench B, y offset within +-0.2 m, 1.1 to 1.3 m high (at least 0.2 m above the top:
//      hand and forearm in free space), the TCP z axis along +x toward the worker, turned
//      uniformly about it.
//      The tilt: a vertical TCP 1.05 m to 1.08 m high puts the wrist 0.28 m above the shoulder,
//      which then needs a wrist bend of at least 72 deg, and the LWR4 collision model's wrist
//      (link 5's capsule against link 7's flange cylinder) hits itself beyond 76 deg
//      (|lwr_joint_6| > 1.33 rad): the untilted goals of an earlier version were reachable
//      (IK error 1e-11) but every solution collided (lwr_link_5 with lwr_link_7, and, from the
//      IK's restarts that move the platform under the target, the platform or lwr_link_1 with
//      the workbench).
//    - a goal is kept when collision-free IK finds a configuration for it the way a user seeds
//      it: up to 6 seeds, each the platform in front of the target on the aisle side
//      (workbench A approached from +x, B from -x), facing it (yaw +-0.3 rad), its centre
//      0.85 m to 1.1 m behind the target (+-0.1 m), the arm in the transport configuration;
//      IkOptions::preferred = the seed (redundancy resolution and restarts around it),
//      collision_free, 8 attempts per seed (the attempt count, not the 1 s timeout, ends a
//      solve: deterministic); else the goal is redrawn (up to 50 times). With seed 1 every first
//      goal is kept and 100 problems take about 0.1 s (108 IK solves).
//    The goal configurations found are not given to the planners: they only prove reachability.
//
// Planners (every one stops at its first exact solution or at --time-limit; the same
// CartesianGoal tolerances, 1e-3 m and 1e-2 rad, for all; every time counts the whole call,
// inverse kinematics included):
//   ours-rrt*         CartesianRrt with optimize (RRT*) and otherwise the library's default
//                     options (range, approach probability and step, rewire factor: the
//                     program prints the values it ran with), optimization_time 0 (return at
//                     the first solution).
//   ours-two-stage    TwoStagePlanner with the library's default options: collision-free IK,
//                     one damped least squares descent (at most IkOptions::timeout, 5 ms) per
//                     uniformly random seed until one succeeds, then RRT-Connect (range printed).
//   ompl-rrtc-ik      OMPL RRTConnect fed with IK goal samples (CartesianGoalRegion with IK
//                     sampling; MoveIt's way for pose goals), certified motions. Each goal sample
//                     is the two-stage planner's IK: one collision-free descent of at most 5 ms
//                     from a uniformly random seed, with the same tolerances (half the goal's,
//                     split over the components), no sample cap but time; RRTConnect samples
//                     more goals as its goal tree grows (OMPL's rule).
//   ompl-rrt*-dC      OMPL RRT* with a goal region of the same d_C and tolerances, certified; the
//                     region cannot be sampled, so the goal bias has no effect.
//   ompl-rrtc-ik-disc The same as ompl-rrtc-ik with OMPL's default discretized motion check
//                     (resolution 0.01 of the space extent): the reference row.
// OMPL planners run with their default ranges (0.2 of the space's extent: 2.68 for the Panda,
// 4.19 for the OmniRob); the program prints every planner's effective settings.
//
// Figures per planner and set: success within the time limit; median and p95 of the time to
// the first solution over all problems (a failure counts as the time limit); median
// configuration-space length (unweighted norm, rad and m: translation weight 1 rad/m) and
// end-effector (goal frame) path length of the successful paths, raw and after the same
// smoothing for all (OMPL's PathSimplifier::shortcutPath with the certified validator); and
// how many returned paths (raw / smoothed) collide when re-checked at 0.001 (every
// configuration coordinate steps at most 0.001 rad or m) by CollisionWorld::checkCollision
// and checkSelfCollision, independent of the validator.
//
// Options: --problems N (per scenario / for set 2), --time-limit S (1), --seed S (1),
// --set panda|omnirob|all, --data-dir DIR, --problems-dir DIR, --json FILE (the table, the
// settings, the sets' notes and the wall time), --write-raw-paths FILE, --planners a,b,...,
// --verbose (rejected Panda starts and goals, the first colliding goal IK solution),
// --filter SUBSTRING (only the problems whose id, e.g. "cage_panda/0001" or "place/", contains
// it; generated and numbered as without the filter), --optimization-time T (both of our
// planners run RRT* and improve for T s after their first solution, for path lengths at equal
// time; their time columns then include T), --rrt-option key=value (repeatable: one of
// CartesianRrtOptions' range, approach_probability, approach_step, approach_candidates,
// approach_platform_weight, approach_platform_yaw_weight, approach_keeps_posture,
// lazy_approach_checks, bidirectional, greedy_extension,
// lazy_rewiring for ours-rrt*; booleans as 0 / 1), --verbose also prints every run of our
// planners with its statistics (iterations, vertices, checks, approach attempts and how they
// ended, goal roots).
//
// --write-raw-paths FILE: every returned raw path (before smoothing), for the smoothing
// evaluation. Text: a first comment line, then per path a line
// "# <set> <problem id> <planner> <waypoints> <dof> <solved within the limit 0|1>" followed by one
// waypoint per line (the model's joint order, rad or m, space-separated) and an empty line.

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/dense_check.hpp"
#include "planning/ompl_adapter.hpp"
#include "safemanip/collision/collision_world.hpp"
#include "safemanip/collision/motion_validator.hpp"
#include "safemanip/core/resources.hpp"
#include "safemanip/core/urdf_model.hpp"
#include "safemanip/planning/motion_bench_maker.hpp"
#include "safemanip/planning/planner.hpp"
#include "safemanip/sim/scene.hpp"
#include "safemanip/sim/scene_collision.hpp"

namespace fs = std::filesystem;
namespace ob = ompl::base;
namespace og = ompl::geometric;
using Eigen::VectorXd;

namespace safemanip {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Goal samples OMPL's RRTConnect may draw per problem: in effect unlimited, as the two-stage
// planner's IK (max_ik_solves = 0), so that only the time limit ends the search.
constexpr unsigned kMaxIkSamples = 1000000;

struct Problem {
  std::string id;
  std::size_t index = 0;  // position in the set before --filter (the planners' seed depends on it)
  std::shared_ptr<CollisionWorld> world;
  AllowedCollisionMatrix acm;
  VectorXd start;
  CartesianGoal goal;
};

struct ProblemSet {
  std::string name;
  std::shared_ptr<const RobotModel> model;
  std::vector<Problem> problems;
  std::string notes;  // how the problems were checked or generated (printed, in the JSON)
};

struct Options {
  int problems = 100;
  double time_limit = 1.0;
  std::uint64_t seed = 1;
  std::string set = "all";
  std::string data_dir = SAFEMANIP_SOURCE_DIR "/../shared/data";
  std::string problems_dir;
  std::string json;
  std::string raw_paths;
  bool verbose = false;
  std::string filter;  // keep only problems whose id contains it
  // > 0: both of our planners run RRT* and keep improving for this long after their first
  // solution (the single-stage one in its tree, the two-stage one in configuration space), so
  // that their path lengths compare at equal time.
  double optimization_time = 0.0;
  // --rrt-option key=value: CartesianRrtOptions of ours-rrt* changed from the defaults.
  std::vector<std::pair<std::string, double>> rrt_options;
  std::vector<std::string> planners = {"ours-rrt*", "ours-two-stage", "ompl-rrtc-ik",
                                       "ompl-rrt*-dC", "ompl-rrtc-ik-disc"};
};

double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// ---- problem set 1: MotionBenchMaker Panda ------------------------------------------------------

bool loadPanda(const Options& opt, ProblemSet& set, std::string& why) {
  const std::string root = opt.data_dir + "/vamp/resources/panda";
  const std::string urdf = root + "/panda_spherized.urdf";
  if (!fs::exists(urdf)) {
    why = urdf + " not found (give --data-dir)";
    return false;
  }
  fs::path dir = opt.problems_dir;
  if (dir.empty()) {
    const std::string tar = root + "/problems.tar.bz2";
    if (!fs::exists(tar)) {
      why = tar + " not found (give --data-dir or --problems-dir)";
      return false;
    }
    std::string tmpl = (fs::temp_directory_path() / "eval_planning_mbm_XXXXXX").string();
    if (mkdtemp(tmpl.data()) == nullptr) {
      why = "cannot create a temporary directory under " + fs::temp_directory_path().string();
      return false;
    }
    dir = tmpl;
    const std::string cmd = "tar -xjf '" + tar + "' -C '" + dir.string() + "'";
    if (std::system(cmd.c_str()) != 0) {
      why = "extracting " + tar + " failed";
      return false;
    }
  }
  if (fs::exists(dir / "problems")) dir /= "problems";
  set.name = "panda-mbm";
  set.model = UrdfRobotModel::fromFile(urdf);
  MotionBenchMakerOptions mbm;
  mbm.ignored_joints = {"panda_finger_joint1", "panda_finger_joint2"};
  mbm.goal_link = "panda_hand";
  const AllowedCollisionMatrix default_acm(*set.model);
  int invalid[2] = {0, 0}, scene_acm_only[2] = {0, 0};
  const char* scenarios[] = {"bookshelf_small_panda", "bookshelf_tall_panda",
                             "bookshelf_thin_panda",  "box_panda",
                             "cage_panda",            "table_pick_panda",
                             "table_under_pick_panda"};
  for (const char* scenario : scenarios) {
    for (int i = 1; i <= opt.problems; ++i) {
      char num[16];
      std::snprintf(num, sizeof num, "%04d", i);
      const fs::path scene_path = dir / scenario / (std::string("scene") + num + ".yaml");
      const fs::path request_path = dir / scenario / (std::string("request") + num + ".yaml");
      if (!fs::exists(scene_path)) break;
      Problem p;
      p.id = std::string(scenario) + "/" + num;
      const MotionBenchMakerScene scene = loadMotionBenchMakerScene(scene_path.string());
      const MotionBenchMakerProblem mp = makeMotionBenchMakerProblem(
          *set.model, loadMotionBenchMakerRequest(request_path.string()), mbm);
      p.world = std::make_shared<CollisionWorld>();
      addToWorld(scene, *p.world);
      p.acm = AllowedCollisionMatrix(*set.model);
      applyAllowedCollisions(scene, p.acm);
      p.start = mp.start;
      p.goal.world_T_goal = mp.world_T_goal;
      p.goal.link = mp.goal_link;
      // Our validator on the request's start and goal configurations, with the scene's matrix
      // and with the default one alone.
      MotionValidator with_scene(*set.model, *p.world, p.acm);
      MotionValidator default_only(*set.model, *p.world, default_acm);
      StateCheckResult c;
      const VectorXd* qs[2] = {&mp.start, &mp.goal_configuration};
      for (int k = 0; k < 2; ++k) {
        const bool valid = with_scene.checkState(*qs[k], nullptr, c) == Status::kSuccess && c.valid;
        if (!valid) {
          ++invalid[k];
          if (opt.verbose) {
            std::printf("  %s: %s invalid (within limits %d, environment %.4f m, self %.4f m)\n",
                        p.id.c_str(), k == 0 ? "start" : "goal", c.within_limits ? 1 : 0,
                        c.environment_clearance, c.self_clearance);
          }
        } else if (default_only.checkState(*qs[k], nullptr, c) != Status::kSuccess || !c.valid) {
          ++scene_acm_only[k];
        }
      }
      set.problems.push_back(std::move(p));
    }
  }
  char notes[256];
  std::snprintf(notes, sizeof notes,
                "invalid for our validator: %d starts, %d goal configurations; valid only with "
                "the scene's ACM: %d starts, %d goal configurations",
                invalid[0], invalid[1], scene_acm_only[0], scene_acm_only[1]);
  set.notes = notes;
  if (set.problems.empty()) {
    why = "no problems under " + dir.string();
    return false;
  }
  return true;
}

// ---- problem set 2: OmniRob + LWR4 in the use-case hall -----------------------------------------

// A top-down grasp pose: the TCP z axis points down, tilted by `tilt` [rad] toward +x (side = +1)
// or -x (side = -1), turned by `spin` [rad] about itself.
Eigen::Isometry3d tiltedDown(const Eigen::Vector3d& p, double side, double tilt, double spin) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(kPi - side * tilt, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitZ()))
                   .toRotationMatrix();
  T.translation() = p;
  return T;
}

Eigen::Isometry3d facingPlusX(const Eigen::Vector3d& p, double roll) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitY()) *  // z axis along +x
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()))
                   .toRotationMatrix();
  T.translation() = p;
  return T;
}

// The deepest contacts of the padded robot at q (environment and self), for diagnostics.
std::string describeContacts(const RobotModel& m, const CollisionWorld& world,
                             const AllowedCollisionMatrix& acm, const VectorXd& q) {
  KinematicsData kin = m.makeData();
  if (m.forwardKinematics(q, kin) != Status::kSuccess) return "forward kinematics failed";
  CollisionData scratch = world.makeData(m);
  CollisionRequest req;
  req.max_contacts = 64;
  CollisionResult res;
  std::ostringstream out;
  auto deepest = [](const CollisionResult& r) {
    const Contact* best = nullptr;
    for (const Contact& c : r.contacts) {
      if (best == nullptr || c.depth > best->depth) best = &c;
    }
    return best;
  };
  world.checkCollision(m, kin, nullptr, req, res, scratch);
  if (const Contact* c = deepest(res)) {
    out << "environment: " << res.num_contacts << " contacts, deepest "
        << m.links()[static_cast<std::size_t>(c->link)].name << " - "
        << world.object(c->index).name << " depth " << c->depth << " m";
  } else {
    out << "environment: free";
  }
  res.clear();
  world.checkSelfCollision(m, kin, nullptr, acm, req, res, scratch);
  if (const Contact* c = deepest(res)) {
    out << "; self: " << res.num_contacts << " contacts, deepest "
        << m.links()[static_cast<std::size_t>(c->link)].name << " - "
        << m.links()[static_cast<std::size_t>(c->index)].name << " depth " << c->depth << " m";
  } else {
    out << "; self: free";
  }
  return out.str();
}

// Base limits of the OmniRob problems: the hall's interior (walls at |x| = 5 m, |y| = 4 m) less
// the platform's half diagonal (0.57 m), for every planner's sampling and every IK seed.
constexpr double kHallX = 4.4, kHallY = 3.4;
// Horizontal distance of the TCP ahead of the platform centre in the IK seed [m]: the arm in the
// scene's transport configuration holds the TCP about 1 m ahead (comfortable reach, elbow bent).
constexpr double kSeedReach = 1.0;
// IK seeds per goal and attempts per seed (the first from the seed, then restarts around it).
constexpr int kGoalSeeds = 6;
// Tilt of the top-down pick and place poses away from the platform [rad]. A vertical TCP 1.05 m
// to 1.08 m above the floor puts the wrist about 1.3 m high, 0.28 m above the shoulder (1.02 m):
// the wrist must then bend by at least 72 deg, and the LWR4 collision model's wrist (link 5's
// capsule against the flange cylinder of link 7) collides with itself beyond 76 deg (|joint 6| >
// 1.33 rad). Tilted by 30 deg, the wrist bends about 45 deg.
constexpr double kGraspTilt = 30.0 * kPi / 180.0;
constexpr int kSeedAttempts = 8;

bool loadOmnirob(const Options& opt, ProblemSet& set, std::string& why) {
  UrdfOptions urdf;
  urdf.planar_base = true;
  urdf.base.x_lower = -kHallX;
  urdf.base.x_upper = kHallX;
  urdf.base.y_lower = -kHallY;
  urdf.base.y_upper = kHallY;
  set.name = "omnirob-use-case";
  set.model = UrdfRobotModel::fromFile(resourcePath("robots/omnirob_lwr4.urdf"), urdf);
  const RobotModel& m = *set.model;
  const sim::Scene scene = sim::loadScene(resourcePath("scenes/use_case.yaml"));
  auto world = std::make_shared<CollisionWorld>();
  sim::addStaticObjects(scene, *world);  // every object but the floor (the platform stands on it)
  std::map<std::string, const sim::ObjectSpec*> by_name;
  for (const sim::ObjectSpec& o : scene.objects) by_name[o.name] = &o;
  VectorXd transport = m.neutralConfiguration();
  for (const auto& [joint, value] : scene.robot.start) {
    if (m.joints()[static_cast<std::size_t>(m.jointIndex(joint))].planar_base) continue;
    transport[m.jointIndex(joint)] = value;
  }
  const AllowedCollisionMatrix acm(m);
  MotionValidator validator(m, *world, acm);
  // Deterministic IK: the attempt count ends every solve long before the (generous) timeout.
  IkOptions ik_options;
  ik_options.collision_free = true;
  ik_options.max_attempts = kSeedAttempts;
  ik_options.timeout = 1.0;
  const char* parts[] = {"part_screws", "part_tools", "part_small"};
  const Eigen::Vector3d delivered = by_name.at("part_delivered")->world_T_object.translation();
  const Eigen::Vector2d worker(3.35, 0.2);
  const bool verbose = opt.verbose;
  if (verbose) {
    KinematicsData kin = m.makeData();
    VectorXd q0 = transport;
    q0.head<3>().setZero();
    m.forwardKinematics(q0, kin);
    const Eigen::Isometry3d T = kin.world_T_link[static_cast<std::size_t>(m.tipLink())];
    std::cout << "  transport TCP at base 0: " << T.translation().transpose() << " z axis "
              << T.linear().col(2).transpose() << "\n";
  }
  bool printed_collision = false;
  int draws = 0, solves = 0;
  const auto t_gen = std::chrono::steady_clock::now();
  for (int i = 0; i < opt.problems; ++i) {
    Rng rng(opt.seed * 1000003u + static_cast<std::uint64_t>(i));
    Problem p;
    p.world = world;
    p.acm = acm;
    StateCheckResult check;
    VectorXd q = transport;
    int tries = 0;
    do {
      q[0] = rng.uniform(-1.5, 1.5);
      q[1] = rng.uniform(-1.0, 1.0);
      q[2] = rng.uniform(-kPi, kPi);
      if (++tries > 1000) {
        why = "no collision-free start found";
        return false;
      }
    } while (validator.checkState(q, nullptr, check) != Status::kSuccess || !check.valid);
    p.start = q;
    const int kind = i % 3;
    const char* kind_name[] = {"pick", "place", "handover"};
    bool found = false;
    IkResult r;
    for (int attempt = 0; attempt < 50 && !found; ++attempt) {
      Eigen::Isometry3d goal;
      if (kind == 0) {
        const sim::ObjectSpec& part = *by_name.at(parts[(i / 3) % 3]);
        const Eigen::Vector3d top =
            part.world_T_object.translation() + Eigen::Vector3d(0, 0, part.shape.box_size.z() / 2);
        goal = tiltedDown(top + Eigen::Vector3d(0, 0, 0.10), -1.0, kGraspTilt,
                          rng.uniform(-kPi, kPi));
      } else if (kind == 1) {
        Eigen::Vector3d spot(rng.uniform(2.3, 2.7), rng.uniform(-0.7, 0.7), 0.9 + 0.15);
        if (std::abs(spot.x() - delivered.x()) < 0.25 && std::abs(spot.y() - delivered.y()) < 0.25) {
          continue;
        }
        goal = tiltedDown(spot, 1.0, kGraspTilt, rng.uniform(-kPi, kPi));
      } else {
        const Eigen::Vector3d hand(worker.x() - rng.uniform(0.35, 0.5),
                                   worker.y() + rng.uniform(-0.2, 0.2), rng.uniform(1.1, 1.3));
        goal = facingPlusX(hand, rng.uniform(-kPi, kPi));
      }
      ++draws;
      // Workbench A (x < 0) is approached from +x (platform facing -x), workbench B from -x.
      const double facing = goal.translation().x() < 0.0 ? kPi : 0.0;
      for (int k = 0; k < kGoalSeeds && !found; ++k) {
        // The seed a user would give: the platform in front of the target at a comfortable
        // reach, facing it, the arm in the transport (reaching) configuration; the IK resolves
        // the redundancy toward it (preferred) and restarts around it.
        const double yaw = facing + rng.uniform(-0.3, 0.3);
        const double reach = kSeedReach + rng.uniform(-0.15, 0.1);
        VectorXd seed_q = transport;
        seed_q[0] = goal.translation().x() - reach * std::cos(yaw) + rng.uniform(-0.1, 0.1);
        seed_q[1] = goal.translation().y() - reach * std::sin(yaw) + rng.uniform(-0.1, 0.1);
        seed_q[2] = yaw;
        m.clamp(seed_q);
        IkOptions o = ik_options;
        o.preferred = seed_q;
        o.seed = rng.bits();
        IkSolver ik(m, o);
        ++solves;
        found = ik.solve(goal, seed_q, r, &validator) == Status::kSuccess;
        if (!found && verbose && !printed_collision && ik.withinTolerance(r.error)) {
          printed_collision = true;
          std::printf("  omnirob problem %d: IK solution in collision: %s\n", i,
                      describeContacts(m, *world, acm, r.q).c_str());
        }
      }
      if (found) p.goal.world_T_goal = goal;
    }
    if (!found) {
      why = "problem " + std::to_string(i) + ": no reachable goal found";
      return false;
    }
    char id[64];
    std::snprintf(id, sizeof id, "%s/%03d", kind_name[kind], i);
    p.id = id;
    p.goal.link = m.tipLink();
    set.problems.push_back(std::move(p));
  }
  char notes[256];
  std::snprintf(notes, sizeof notes, "generated in %.2f s: %d goal draws, %d IK solves",
                seconds(t_gen), draws, solves);
  set.notes = notes;
  return true;
}

// ---- the independent fine re-check and path metrics ---------------------------------------------

struct PathMetrics {
  double cspace_length = 0.0;  // [rad + m]
  double ee_length = 0.0;      // [m]
  bool collides = false;
};

PathMetrics measure(const RobotModel& m, const CollisionWorld& world,
                    const AllowedCollisionMatrix& acm, int link, const Path& path,
                    double step = 1e-3) {
  PathMetrics out;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    out.cspace_length += m.distance(path.waypoints[i], path.waypoints[i + 1]);
  }
  Eigen::Vector3d prev = Eigen::Vector3d::Zero();
  bool first = true;
  const test::DenseCheck check =
      test::denseCheck(m, world, acm, path, step, [&](const VectorXd&, const KinematicsData& kin) {
        const Eigen::Vector3d p = kin.world_T_link[static_cast<std::size_t>(link)].translation();
        if (!first) out.ee_length += (p - prev).norm();
        prev = p;
        first = false;
      });
  out.collides = check.collides();
  return out;
}

// ---- running the planners -------------------------------------------------------------------------

struct Run {
  std::string settings;  // the planner's effective options
  bool success = false;
  double ik_seconds = 0.0;  // inverse kinematics inside the timed call [s]
  double seconds = 0.0;
  Path raw, smoothed;
  PathMetrics raw_metrics, smoothed_metrics;
  std::string diagnostics;  // our planners' statistics (printed with --verbose)
};

struct Stats {
  std::vector<Run> runs;
};


// --rrt-option: the CartesianRrtOptions that the evaluation may change (booleans as 0 / 1).
void setRrtOption(CartesianRrtOptions& o, const std::string& key, double value) {
  if (key == "range") o.range = value;
  else if (key == "approach_probability") o.approach_probability = value;
  else if (key == "approach_step") o.approach_step = value;
  else if (key == "approach_candidates") o.approach_candidates = static_cast<int>(value);
  else if (key == "approach_platform_weight") o.approach_platform_weight = value;
  else if (key == "approach_platform_yaw_weight") o.approach_platform_yaw_weight = value;
  else if (key == "approach_keeps_posture") o.approach_keeps_posture = value != 0.0;
  else if (key == "lazy_approach_checks") o.lazy_approach_checks = value != 0.0;
  else if (key == "bidirectional") o.bidirectional = value != 0.0;
  else if (key == "greedy_extension") o.greedy_extension = value != 0.0;
  else if (key == "lazy_rewiring") o.lazy_rewiring = value != 0.0;
  else throw std::invalid_argument("--rrt-option: unknown option '" + key + "'");
}

Run runPlanner(const std::string& planner, const ProblemSet& set, const Problem& p,
               const Options& opt, std::uint64_t seed) {
  const RobotModel& m = *set.model;
  MotionValidator validator(m, *p.world, p.acm);
  Run run;
  const int link = p.goal.link;
  if (planner == "ours-rrt*" || planner == "ours-two-stage") {
    PlanningResult result;
    const auto t0 = std::chrono::steady_clock::now();
    Status s;
    if (planner == "ours-rrt*") {
      CartesianRrtOptions o;
      o.optimize = true;
      o.seed = seed;
      o.optimization_time = opt.optimization_time;
      for (const auto& [key, value] : opt.rrt_options) setRrtOption(o, key, value);
      CartesianRrt rrt(m, validator, o);
      char buf[320];
      std::snprintf(buf, sizeof buf,
                    "range %.3g, approach probability %.3g, approach step %.3g m, platform "
                    "weight %.3g, yaw %.3g, keeps posture %d, lazy approach checks %d, "
                    "bidirectional %d, rewire factor %.3g, optimization time %.3g s",
                    o.range, o.approach_probability, o.approach_step, o.approach_platform_weight,
                    o.approach_platform_yaw_weight, o.approach_keeps_posture ? 1 : 0,
                    o.lazy_approach_checks ? 1 : 0, o.bidirectional ? 1 : 0, o.rewire_factor,
                    o.optimization_time);
      run.settings = buf;
      s = rrt.plan(p.start, p.goal, TerminationCondition::after(opt.time_limit), result);
    } else {
      TwoStagePlannerOptions o;
      o.planner.seed = seed;
      if (opt.optimization_time > 0.0) {
        o.planner.algorithm = ConfigurationPlannerAlgorithm::kRrtStar;
        o.planner.optimization_time = opt.optimization_time;
      }
      TwoStagePlanner two(m, validator, o);
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "IK: one collision-free descent of at most %.3g s per uniform seed; "
                    "%s range %.3g, optimization time %.3g s",
                    o.ik.timeout, opt.optimization_time > 0.0 ? "RRT*" : "RRT-Connect",
                    o.planner.range, o.planner.optimization_time);
      run.settings = buf;
      s = two.plan(p.start, p.goal, TerminationCondition::after(opt.time_limit), result);
      run.ik_seconds = result.stats.ik_seconds;
    }
    run.seconds = seconds(t0);
    run.success = s == Status::kSuccess && run.seconds <= opt.time_limit;
    if (s == Status::kSuccess) run.raw = result.path;
    const PlannerStatistics& st = result.stats;
    char diag[320];
    std::snprintf(diag, sizeof diag,
                  "%s: %.4f s, %ld iterations, %d vertices, %ld state / %ld motion checks, "
                  "approaches %d (%d reached, %d collided, %d stalled), %d goal roots, IK %d "
                  "solves %.4f s",
                  toString(s), run.seconds, st.iterations, st.vertices, st.state_checks,
                  st.motion_checks, st.approach_attempts, st.approach_successes,
                  st.approach_collisions, st.approach_stalls, st.goal_roots, st.ik_solves,
                  st.ik_seconds);
    run.diagnostics = diag;
  } else {
    bench::OmplStateMap map(m);
    const bool discretized = planner == "ompl-rrtc-ik-disc";
    ob::SpaceInformationPtr si = bench::makeSpaceInformation(
        map, validator,
        discretized ? bench::OmplMotionCheck::kDiscretized : bench::OmplMotionCheck::kCertified);
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    ob::State* start = si->allocState();
    map.toOmpl(p.start, start);
    pdef->addStartState(start);
    si->freeState(start);
    auto goal = std::make_shared<bench::CartesianGoalRegion>(
        si, map, link, p.goal.link_T_frame, p.goal.world_T_goal, p.goal.position_tolerance,
        p.goal.orientation_tolerance, CartesianMetric{});
    ob::PlannerPtr algo;
    if (planner == "ompl-rrt*-dC") {
      algo = std::make_shared<og::RRTstar>(si);
    } else {
      // The two-stage planner's IK exactly: one collision-free descent from a uniformly random
      // seed per goal sample, its per-solve timeout and its tolerances (half the goal's
      // tolerances, split over the three components), and no cap on the samples but time.
      const TwoStagePlannerOptions two_stage;
      IkOptions ik = two_stage.ik;
      ik.max_attempts = 1;
      ik.position_tolerance = 0.5 * p.goal.position_tolerance / std::sqrt(3.0);
      ik.orientation_tolerance = 0.5 * p.goal.orientation_tolerance / std::sqrt(3.0);
      goal->enableIkSampling(*p.world, p.acm, ik, seed, kMaxIkSamples);
      algo = std::make_shared<og::RRTConnect>(si);
    }
    pdef->setGoal(goal);
    algo->setProblemDefinition(pdef);
    const auto t0 = std::chrono::steady_clock::now();
    algo->setup();
    const ob::PlannerTerminationCondition ptc = ob::plannerOrTerminationCondition(
        ob::timedPlannerTerminationCondition(opt.time_limit - seconds(t0)),
        ob::exactSolnPlannerTerminationCondition(pdef));
    const ob::PlannerStatus status = algo->solve(ptc);
    run.seconds = seconds(t0);
    char buf[200];
    if (auto* star = dynamic_cast<og::RRTstar*>(algo.get())) {
      std::snprintf(buf, sizeof buf,
                    "OMPL defaults: range %.3g (0.2 of the space's extent), goal bias %.3g "
                    "(no effect: the region cannot be sampled), rewire factor %.3g",
                    star->getRange(), star->getGoalBias(), star->getRewireFactor());
    } else {
      std::snprintf(buf, sizeof buf,
                    "OMPL defaults: range %.3g (0.2 of the space's extent); %s; IK goal "
                    "samples as ours-two-stage",
                    algo->as<og::RRTConnect>()->getRange(),
                    discretized ? "discretized motion check at 0.01 of the extent"
                                : "certified motion check");
    run.ik_seconds = goal->ikSeconds();
    }
    run.settings = buf;
    const bool exact = status == ob::PlannerStatus::EXACT_SOLUTION && pdef->hasExactSolution();
    run.success = exact && run.seconds <= opt.time_limit;
    if (exact) run.raw = bench::toPath(*pdef->getSolutionPath()->as<og::PathGeometric>(), map);
  }
  if (!run.raw.empty()) {
    // The same smoothing for all: OMPL's shortcutPath with the certified validator.
    bench::OmplStateMap map(m);
    ob::SpaceInformationPtr si =
        bench::makeSpaceInformation(map, validator, bench::OmplMotionCheck::kCertified);
    og::PathGeometric path = bench::toOmplPath(si, run.raw, map);
    og::PathSimplifier simplifier(si);
    simplifier.shortcutPath(path);
    run.smoothed = bench::toPath(path, map);
    run.raw_metrics = measure(m, *p.world, p.acm, link, run.raw);
    run.smoothed_metrics = measure(m, *p.world, p.acm, link, run.smoothed);
  }
  return run;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

struct RunRecord {
  std::string id;
  bool success = false;
  double seconds = 0.0;
};

struct Row {
  std::string set, planner, settings;
  std::vector<RunRecord> runs;  // per problem, in the set's order
  int problems = 0, solved = 0, raw_colliding = 0, smoothed_colliding = 0;
  double ik_median = 0;
  double t_median = 0, t_p95 = 0, len_raw = 0, len_smooth = 0, ee_raw = 0, ee_smooth = 0;
};

Row summarize(const std::string& set, const std::string& planner, const std::vector<Run>& runs,
              double time_limit) {
  Row r;
  r.set = set;
  r.planner = planner;
  if (!runs.empty()) r.settings = runs.front().settings;
  r.problems = static_cast<int>(runs.size());
  std::vector<double> t, lr, ls, er, es, ik;
  for (const Run& run : runs) {
    ik.push_back(run.ik_seconds);
    t.push_back(run.success ? run.seconds : time_limit);
    if (run.success) {
      ++r.solved;
      lr.push_back(run.raw_metrics.cspace_length);
      ls.push_back(run.smoothed_metrics.cspace_length);
      er.push_back(run.raw_metrics.ee_length);
      es.push_back(run.smoothed_metrics.ee_length);
    }
    if (!run.raw.empty()) {
      r.raw_colliding += run.raw_metrics.collides ? 1 : 0;
      r.smoothed_colliding += run.smoothed_metrics.collides ? 1 : 0;
    }
  }
  r.ik_median = quantile(ik, 0.5);
  r.t_median = quantile(t, 0.5);
  r.t_p95 = quantile(t, 0.95);
  r.len_raw = quantile(lr, 0.5);
  r.len_smooth = quantile(ls, 0.5);
  r.ee_raw = quantile(er, 0.5);
  r.ee_smooth = quantile(es, 0.5);
  return r;
}

void printTable(const std::vector<Row>& rows) {
  std::printf("%-17s %-18s %9s %9s %9s %17s %17s %11s\n", "set", "planner", "success", "t_med[s]",
              "t_p95[s]", "cspace raw/sm", "ee[m] raw/sm", "collide r/s");
  for (const Row& r : rows) {
    char success[32], cs[32], ee[32], col[32];
    std::snprintf(success, sizeof success, "%d/%d", r.solved, r.problems);
    std::snprintf(cs, sizeof cs, "%.2f/%.2f", r.len_raw, r.len_smooth);
    std::snprintf(ee, sizeof ee, "%.2f/%.2f", r.ee_raw, r.ee_smooth);
    std::snprintf(col, sizeof col, "%d/%d", r.raw_colliding, r.smoothed_colliding);
    std::printf("%-17s %-18s %9s %9.4f %9.4f %17s %17s %11s\n", r.set.c_str(), r.planner.c_str(),
                success, r.t_median, r.t_p95, cs, ee, col);
  }
}

std::string jsonNumber(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream out;
  out.precision(9);
  out << v;
  return out.str();
}

std::string jsonString(const std::string& v) {
  std::string out = "\"";
  for (const char c : v) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

void writeJson(const std::string& file, const Options& opt, const std::vector<ProblemSet>& sets,
               const std::vector<Row>& rows, double wall_seconds) {
  std::ofstream out(file);
  out << "{\n  \"program\": \"eval_planning\",\n  \"time_limit\": " << opt.time_limit
      << ",\n  \"seed\": " << opt.seed << ",\n  \"problems_per_scenario\": " << opt.problems
      << ",\n  \"wall_seconds\": " << jsonNumber(wall_seconds) << ",\n  \"sets\": [\n";
  for (std::size_t i = 0; i < sets.size(); ++i) {
    out << "    {\"name\": " << jsonString(sets[i].name)
        << ", \"problems\": " << sets[i].problems.size()
        << ", \"dof\": " << sets[i].model->numJoints()
        << ", \"notes\": " << jsonString(sets[i].notes) << "}"
        << (i + 1 < sets.size() ? "," : "") << "\n";
  }
  out << "  ],\n  \"rows\": [\n";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    out << "    {\"set\": \"" << r.set << "\", \"planner\": \"" << r.planner
        << "\", \"settings\": " << jsonString(r.settings)
        << ", \"problems\": " << r.problems << ", \"solved\": " << r.solved
        << ", \"success_rate\": " << jsonNumber(r.problems ? double(r.solved) / r.problems : 0.0)
        << ", \"time_median_s\": " << jsonNumber(r.t_median)
        << ", \"time_p95_s\": " << jsonNumber(r.t_p95)
        << ", \"ik_time_median_s\": " << jsonNumber(r.ik_median)
        << ", \"cspace_length_raw\": " << jsonNumber(r.len_raw)
        << ", \"cspace_length_smoothed\": " << jsonNumber(r.len_smooth)
        << ", \"ee_length_raw_m\": " << jsonNumber(r.ee_raw)
        << ", \"ee_length_smoothed_m\": " << jsonNumber(r.ee_smooth)
        << ", \"raw_paths_colliding\": " << r.raw_colliding
        << ", \"smoothed_paths_colliding\": " << r.smoothed_colliding << ",\n     \"runs\": [";
    for (std::size_t k = 0; k < r.runs.size(); ++k) {
      out << (k ? ", " : "") << "{\"id\": " << jsonString(r.runs[k].id)
          << ", \"solved\": " << (r.runs[k].success ? "true" : "false")
          << ", \"seconds\": " << jsonNumber(r.runs[k].seconds) << "}";
    }
    out << "]}"
        << (i + 1 < rows.size() ? "," : "") << "\n";
  }
  out << "  ]\n}\n";
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

int run(int argc, char** argv) {
  Options opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "missing value after " << a << "\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--problems") opt.problems = std::stoi(value());
    else if (a == "--time-limit") opt.time_limit = std::stod(value());
    else if (a == "--optimization-time") opt.optimization_time = std::stod(value());
    else if (a == "--seed") opt.seed = std::stoull(value());
    else if (a == "--set") opt.set = value();
    else if (a == "--data-dir") opt.data_dir = value();
    else if (a == "--problems-dir") opt.problems_dir = value();
    else if (a == "--json") opt.json = value();
    else if (a == "--write-raw-paths") opt.raw_paths = value();
    else if (a == "--planners") opt.planners = split(value());
    else if (a == "--verbose") opt.verbose = true;
    else if (a == "--filter") opt.filter = value();
    else if (a == "--rrt-option") {
      const std::string kv = value();
      const std::size_t eq = kv.find('=');
      if (eq == std::string::npos) {
        std::cerr << "--rrt-option needs key=value, got '" << kv << "'\n";
        return 2;
      }
      opt.rrt_options.emplace_back(kv.substr(0, eq), std::stod(kv.substr(eq + 1)));
    }
    else {
      std::cerr << "usage: eval_planning [--problems N] [--time-limit S] [--seed S] "
                   "[--set panda|omnirob|all] [--data-dir DIR] [--problems-dir DIR] "
                   "[--json FILE] [--write-raw-paths FILE] [--planners a,b,...] [--verbose] "
                   "[--filter SUBSTRING] [--optimization-time T] [--rrt-option key=value]...\n";
      return 2;
    }
  }
  const auto t_wall = std::chrono::steady_clock::now();
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(opt.seed));

  std::vector<ProblemSet> sets;
  if (opt.set == "all" || opt.set == "panda") {
    ProblemSet s;
    std::string why;
    if (loadPanda(opt, s, why)) {
      sets.push_back(std::move(s));
    } else {
      std::printf("skipping the MotionBenchMaker Panda set: %s\n", why.c_str());
    }
  }
  if (opt.set == "all" || opt.set == "omnirob") {
    ProblemSet s;
    std::string why;
    if (loadOmnirob(opt, s, why)) {
      sets.push_back(std::move(s));
    } else {
      std::printf("skipping the OmniRob set: %s\n", why.c_str());
    }
  }
  for (ProblemSet& set : sets) {
    for (std::size_t i = 0; i < set.problems.size(); ++i) set.problems[i].index = i;
  }
  if (!opt.filter.empty()) {
    for (ProblemSet& set : sets) {
      std::vector<Problem> kept;
      for (Problem& p : set.problems) {
        if (p.id.find(opt.filter) != std::string::npos) kept.push_back(std::move(p));
      }
      set.problems = std::move(kept);
    }
  }
  std::ofstream raw;
  if (!opt.raw_paths.empty()) {
    raw.open(opt.raw_paths);
    if (!raw) {
      std::cerr << "eval_planning: cannot write " << opt.raw_paths << "\n";
      return 1;
    }
    raw << "# eval_planning raw paths: seed " << opt.seed << ", time limit " << opt.time_limit
        << " s; per path a line '# <set> <problem> <planner> <waypoints> <dof> <solved>', then "
           "one waypoint per line (model joint order, rad or m), then an empty line\n";
  }
  std::vector<Row> rows;
  for (const ProblemSet& set : sets) {
    std::printf("%s: %zu problems, %d DoF; %s\n", set.name.c_str(), set.problems.size(),
                set.model->numJoints(), set.notes.c_str());
    std::fflush(stdout);
    for (const std::string& planner : opt.planners) {
      std::vector<Run> runs;
      for (std::size_t i = 0; i < set.problems.size(); ++i) {
        const Problem& p = set.problems[i];
        runs.push_back(runPlanner(planner, set, p, opt, opt.seed * 7919u + p.index));
        if (opt.verbose) {
          std::printf("    %s %s %s %.4f s %s\n", p.id.c_str(), planner.c_str(),
                      runs.back().success ? "solved" : "FAILED", runs.back().seconds,
                      runs.back().diagnostics.c_str());
          std::fflush(stdout);
        }
        if (raw.is_open() && !runs.back().raw.empty()) {
          const Run& last = runs.back();
          raw << "# " << set.name << " " << p.id << " " << planner << " "
              << last.raw.size() << " " << set.model->numJoints() << " "
              << (last.success ? 1 : 0) << "\n";
          for (const VectorXd& q : runs.back().raw.waypoints) {
            for (int j = 0; j < q.size(); ++j) raw << (j ? " " : "") << jsonNumber(q[j]);
            raw << "\n";
          }
          raw << "\n";
        }
      }
      rows.push_back(summarize(set.name, planner, runs, opt.time_limit));
      for (std::size_t i = 0; i < runs.size(); ++i) {
        rows.back().runs.push_back({set.problems[i].id, runs[i].success, runs[i].seconds});
      }
      std::printf("  %-18s done: %d/%zu solved\n", planner.c_str(), rows.back().solved,
                  set.problems.size());
      std::fflush(stdout);
    }
  }
  printTable(rows);
  for (const Row& r : rows) {
    std::printf("%-17s %-18s %s\n", r.set.c_str(), r.planner.c_str(), r.settings.c_str());
  }
  // Success per scenario (Panda) or goal kind (OmniRob): the problem id up to its '/'.
  for (const Row& r : rows) {
    std::map<std::string, std::pair<int, int>> groups;
    for (const RunRecord& run : r.runs) {
      auto& g = groups[run.id.substr(0, run.id.find('/'))];
      g.first += run.success ? 1 : 0;
      ++g.second;
    }
    std::printf("%-17s %-18s", r.set.c_str(), r.planner.c_str());
    for (const auto& [name, g] : groups) std::printf(" %s %d/%d", name.c_str(), g.first, g.second);
    std::printf("\n");
  }
  const double wall = seconds(t_wall);
  std::printf("wall time %.1f s\n", wall);
  if (!opt.json.empty()) writeJson(opt.json, opt, sets, rows, wall);
  return 0;
}

}  // namespace
}  // namespace safemanip

int main(int argc, char** argv) {
  try {
    return safemanip::run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "eval_planning: " << e.what() << "\n";
    return 1;
  }
}
