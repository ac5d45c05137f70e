// quick_planners: a small, fast comparison of safemanip's own planners on an LWR4 table-and-shelf
// scene (no OMPL; the full evaluation against OMPL is eval_planning).
//
// Problems: the hand from a fixed start above the table to goal poses inside the two shelf
// compartments and above the table, made by forward kinematics of seeded random collision-free
// configurations whose hand lies in those regions. Planners: CartesianRrt (RRT), CartesianRrt
// (RRT*, optimization_time after the first solution), TwoStagePlanner (random IK seeds and from
// the start, RRT-Connect). Figures per planner: success within the deadline, median and p95 time
// to the first solution, median weighted path length [rad], and returned paths that collide on an
// independent re-check every 0.001 rad of the largest joint motion.
//
// Usage: quick_planners [--problems N] [--deadline S] [--optimization-time S] [--seed K]
//                       [--approach-probability P] [--single-tree]
// --single-tree: CartesianRrt as the paper describes it (one tree, one step per sample, every
// approach step certified and a vertex, RRT* rewiring from the first vertex: greedy_extension,
// bidirectional, lazy_rewiring and lazy_approach_checks off; the platform weight does not
// matter for the fixed LWR4), the baseline of the defaults.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "common/dense_check.hpp"
#include "safemanip/collision/allowed_collision_matrix.hpp"
#include "safemanip/collision/collision_world.hpp"
#include "safemanip/collision/motion_validator.hpp"
#include "safemanip/core/random.hpp"
#include "safemanip/core/resources.hpp"
#include "safemanip/core/urdf_model.hpp"
#include "safemanip/planning.hpp"

using namespace safemanip;

namespace {

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

// Table under the arm's base; a shelf in front (x 0.55 .. 0.85) with boards at 0.25, 0.6 and 0.95 m.
void buildScene(CollisionWorld& world) {
  world.addObject("table", Shape::box(1.6, 1.6, 0.04), at(0.3, 0.0, -0.05));
  world.addObject("shelf_back", Shape::box(0.02, 0.8, 1.0), at(0.86, 0.0, 0.5));
  world.addObject("shelf_left", Shape::box(0.3, 0.02, 1.0), at(0.7, 0.4, 0.5));
  world.addObject("shelf_right", Shape::box(0.3, 0.02, 1.0), at(0.7, -0.4, 0.5));
  for (const double z : {0.25, 0.6, 0.95}) {
    world.addObject("board_" + std::to_string(z), Shape::box(0.3, 0.8, 0.02), at(0.7, 0.0, z));
  }
}

bool inGoalRegion(const Eigen::Vector3d& p) {
  const bool compartment = p.x() > 0.6 && p.x() < 0.8 && std::abs(p.y()) < 0.3 &&
                           ((p.z() > 0.32 && p.z() < 0.52) || (p.z() > 0.67 && p.z() < 0.87));
  const bool table = p.x() > -0.2 && p.x() < 0.45 && std::abs(p.y()) > 0.3 && std::abs(p.y()) < 0.7 &&
                     p.z() > 0.05 && p.z() < 0.3;
  return compartment || table;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t i = static_cast<std::size_t>(std::min<double>(v.size() - 1, std::floor(q * (v.size() - 1) + 0.5)));
  return v[i];
}


struct Row {
  std::string name;
  int solved = 0, colliding = 0;
  std::vector<double> times, lengths;
};

}  // namespace

int main(int argc, char** argv) {
  int problems = 20;
  double deadline = 1.0, optimization_time = 0.2;
  std::uint64_t seed = 1;
  double approach_probability = CartesianRrtOptions{}.approach_probability;
  bool single_tree = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--problems") problems = std::atoi(next());
    else if (a == "--deadline") deadline = std::atof(next());
    else if (a == "--optimization-time") optimization_time = std::atof(next());
    else if (a == "--seed") seed = std::strtoull(next(), nullptr, 10);
    else if (a == "--approach-probability") approach_probability = std::atof(next());
    else if (a == "--single-tree") single_tree = true;
    else {
      std::fprintf(stderr, "usage: quick_planners [--problems N] [--deadline S] [--optimization-time S] [--seed K]\n                      [--approach-probability P] [--single-tree]\n");
      return 2;
    }
  }
  const auto model = UrdfRobotModel::fromFile(resourcePath("robots/lwr4.urdf"));
  CollisionWorld world;
  buildScene(world);
  MotionValidator validator(*model, world, AllowedCollisionMatrix(*model));
  const Eigen::VectorXd start = (Eigen::VectorXd(7) << 0.0, -0.3, 0.0, -1.6, 0.0, 1.0, 0.0).finished();
  StateCheckResult state;
  validator.checkState(start, nullptr, state);
  if (!state.valid) {
    std::fprintf(stderr, "the start configuration collides\n");
    return 1;
  }

  // Goals: FK of random valid configurations with the hand in a goal region.
  Rng rng(seed);
  std::vector<CartesianGoal> goals;
  KinematicsData data = model->makeData();
  Eigen::VectorXd q(7);
  while (static_cast<int>(goals.size()) < problems) {
    model->sampleUniform(rng, q);
    model->forwardKinematics(q, data);
    const Eigen::Isometry3d tip = model->framePose(data, model->tipLink());
    if (!inGoalRegion(tip.translation())) continue;
    validator.checkState(q, nullptr, state);
    if (!state.valid) continue;
    CartesianGoal goal;
    goal.world_T_goal = tip;
    goals.push_back(goal);
  }

  std::vector<Row> rows(4);
  rows[0].name = "CartesianRrt RRT";
  rows[1].name = "CartesianRrt RRT*";
  rows[2].name = "TwoStage (random IK seeds)";
  rows[3].name = "TwoStage (IK from start)";
  CartesianRrtOptions rrt_options;
  rrt_options.approach_probability = approach_probability;
  if (single_tree) {
    rrt_options.greedy_extension = false;
    rrt_options.bidirectional = false;
    rrt_options.lazy_rewiring = false;
    rrt_options.lazy_approach_checks = false;
  }
  CartesianRrtOptions star_options = rrt_options;
  star_options.optimize = true;
  star_options.optimization_time = optimization_time;
  TwoStagePlannerOptions random_options, start_options;
  start_options.seeding = IkSeeding::kFromStart;
  CartesianRrt rrt(*model, validator, rrt_options);
  CartesianRrt star(*model, validator, star_options);
  TwoStagePlanner two_random(*model, validator, random_options);
  TwoStagePlanner two_start(*model, validator, start_options);
  for (const CartesianGoal& goal : goals) {
    PlanningResult r[4];
    rrt.plan(start, goal, TerminationCondition::after(deadline), r[0]);
    star.plan(start, goal, TerminationCondition::after(deadline + optimization_time), r[1]);
    two_random.plan(start, goal, TerminationCondition::after(deadline), r[2]);
    two_start.plan(start, goal, TerminationCondition::after(deadline), r[3]);
    for (int k = 0; k < 4; ++k) {
      if (r[k].status != Status::kSuccess || !(r[k].stats.time_to_first_solution <= deadline)) continue;
      ++rows[static_cast<std::size_t>(k)].solved;
      rows[static_cast<std::size_t>(k)].times.push_back(r[k].stats.time_to_first_solution);
      rows[static_cast<std::size_t>(k)].lengths.push_back(r[k].length);
      rows[static_cast<std::size_t>(k)].colliding +=
          test::denseCheck(*model, world, AllowedCollisionMatrix(*model), r[k].path).collides() ? 1 : 0;
    }
  }
  std::printf("LWR4 table + shelf, %d problems, deadline %.2f s (RRT*: + %.2f s optimization), CartesianRrt %s\n",
              problems, deadline, optimization_time, single_tree ? "single tree (the paper's)" : "defaults");
  std::printf("%-28s %8s %12s %12s %14s %10s\n", "planner", "solved", "median [ms]", "p95 [ms]", "length [rad]",
              "colliding");
  for (const Row& row : rows) {
    std::printf("%-28s %4d/%-3d %12.2f %12.2f %14.3f %10d\n", row.name.c_str(), row.solved, problems,
                1e3 * quantile(row.times, 0.5), 1e3 * quantile(row.times, 0.95), quantile(row.lengths, 0.5),
                row.colliding);
  }
  return 0;
}
