// eval_smoothing: path smoothing and time parameterization beside OMPL's PathSimplifier.
//
// Raw paths: OMPL RRTConnect (seeded) through the planning benchmarks' OMPL adapter
// (benchmarks/planning/ompl_adapter.hpp: a StateValidityChecker and an OMPL MotionValidator
// wrapping safemanip's certified MotionValidator, the base yaw as SO2), on (a) the 7-DoF LWR4 over a table in front
// of a two-board shelf (start beside the table, goal behind a board) and (b) the 10-DoF OmniRob
// + LWR4 in the use-case hall (share/safemanip/scenes/use_case.yaml). Every method gets the
// same raw paths and the same certified segment check; every output is re-checked densely
// (0.001 rad steps, CollisionWorld::checkCollision and checkSelfCollision at interpolated
// states, independent of the certified check).
//
// Usage: eval_smoothing [--paths N] [--seed S] [--json FILE] [--svg DIR] [--scene lwr4|omnirob|all]
//                       [--pipeline key=value,...] [--only-pipeline] [--margin M]
// --pipeline changes the options of our pipeline rows (keys: see applyPipelineSpec);
// --only-pipeline runs only the pipeline and simplifyMax (OMPL's random numbers then differ, so
// the raw paths are a different set); --margin sets the margin pipeline's clearance [m].
// The interleaving gain is also given without obstacles (an empty world, no self check): the
// most a verification could keep.

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "common/dense_check.hpp"
#include "planning/ompl_adapter.hpp"
#include "safemanip/collision/collision_world.hpp"
#include "safemanip/collision/motion_validator.hpp"
#include "safemanip/core/resources.hpp"
#include "safemanip/core/urdf_model.hpp"
#include "safemanip/sim/scene.hpp"
#include "safemanip/sim/scene_collision.hpp"
#include "safemanip/smoothing.hpp"

namespace ob = ompl::base;
namespace og = ompl::geometric;
using namespace safemanip;
using Eigen::VectorXd;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// ---- scenes ------------------------------------------------------------------------------------
struct Problem {
  std::string name;
  std::shared_ptr<const RobotModel> model;
  CollisionWorld world;
  std::unique_ptr<MotionValidator> validator;
  std::function<bool(const VectorXd&, const Eigen::Vector3d&)> is_start, is_goal;
};

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

std::unique_ptr<Problem> tableAndShelf() {
  auto p = std::make_unique<Problem>();
  p->name = "lwr4 table+shelf";
  p->model = UrdfRobotModel::fromFile(resourcePath("robots/lwr4.urdf"));
  // Table top under the arm (its top 2 cm below the arm's base), shelf in front (+x): two
  // side walls, a back wall and two boards.
  p->world.addObject("table", Shape::box(1.6, 1.6, 0.04), at(0.3, 0.0, -0.04));
  p->world.addObject("shelf_side_left", Shape::box(0.35, 0.02, 1.0), at(0.72, 0.45, 0.5));
  p->world.addObject("shelf_side_right", Shape::box(0.35, 0.02, 1.0), at(0.72, -0.45, 0.5));
  p->world.addObject("shelf_back", Shape::box(0.02, 0.92, 1.0), at(0.9, 0.0, 0.5));
  p->world.addObject("shelf_board_low", Shape::box(0.35, 0.92, 0.02), at(0.72, 0.0, 0.3));
  p->world.addObject("shelf_board_high", Shape::box(0.35, 0.92, 0.02), at(0.72, 0.0, 0.65));
  p->validator = std::make_unique<MotionValidator>(*p->model, p->world,
                                                   AllowedCollisionMatrix(*p->model));
  p->is_start = [](const VectorXd&, const Eigen::Vector3d& tcp) {
    return tcp.x() < 0.0 && tcp.z() > 0.3;  // beside / behind the arm, above the table
  };
  p->is_goal = [](const VectorXd&, const Eigen::Vector3d& tcp) {
    // Inside the shelf between the boards, behind the front edge of the low board.
    return tcp.x() > 0.62 && tcp.x() < 0.85 && std::abs(tcp.y()) < 0.35 && tcp.z() > 0.36 &&
           tcp.z() < 0.6;
  };
  return p;
}

std::unique_ptr<Problem> useCaseHall() {
  auto p = std::make_unique<Problem>();
  p->name = "omnirob use-case hall";
  UrdfOptions options;
  options.planar_base = true;
  p->model = UrdfRobotModel::fromFile(resourcePath("robots/omnirob_lwr4.urdf"), options);
  // Every object but the floor (the platform stands on it) is an obstacle.
  sim::addStaticObjects(sim::loadScene(resourcePath("scenes/use_case.yaml")), p->world);
  p->validator = std::make_unique<MotionValidator>(*p->model, p->world,
                                                   AllowedCollisionMatrix(*p->model));
  // Start: the TCP above workbench A's top.
  p->is_start = [](const VectorXd& q, const Eigen::Vector3d& tcp) {
    return q[0] < -1.0 && q[0] > -2.0 && std::abs(q[1]) < 0.8 && tcp.x() < -2.2 &&
           tcp.z() > 1.0 && tcp.z() < 1.3;
  };
  // Goal: the TCP under workbench B's top, between its legs.
  p->is_goal = [](const VectorXd& q, const Eigen::Vector3d& tcp) {
    return q[0] > 1.0 && q[0] < 2.0 && std::abs(q[1]) < 0.8 && tcp.x() > 2.3 && tcp.x() < 2.9 &&
           std::abs(tcp.y()) < 0.6 && tcp.z() > 0.35 && tcp.z() < 0.7;
  };
  return p;
}

// Rejection-samples a valid configuration satisfying `accept` (platform within the hall's
// middle for the mobile robot) with some clearance.
bool sampleConfiguration(Problem& p, Rng& rng,
                         const std::function<bool(const VectorXd&, const Eigen::Vector3d&)>& accept,
                         VectorXd& q) {
  const RobotModel& m = *p.model;
  KinematicsData kin = m.makeData();
  q.resize(m.numJoints());
  const VectorXd lo = m.lowerLimits(), hi = m.upperLimits();
  for (int attempt = 0; attempt < 200000; ++attempt) {
    m.sampleUniform(rng, q);
    if (m.joints()[0].planar_base) {
      q[0] = rng.uniform(-2.0, 2.0);
      q[1] = rng.uniform(-1.0, 1.0);
      q[2] = rng.uniform(-M_PI, M_PI);
    }
    if (m.forwardKinematics(q, kin) != Status::kSuccess) continue;
    const Eigen::Vector3d tcp = kin.world_T_link[static_cast<std::size_t>(m.tipLink())].translation();
    if (!accept(q, tcp)) continue;
    StateCheckResult s;
    // Start and goal keep 1 cm from obstacles and 6 mm between robot parts (the LWR4's wrist
    // sphere and palm are 8 mm apart in every configuration), so that the 5 mm variant can use
    // them.
    if (p.validator->checkState(q, nullptr, s) == Status::kSuccess && s.valid &&
        s.environment_clearance > 0.01 && s.self_clearance > 0.006) {
      return true;
    }
  }
  return false;
}

// ---- methods ----------------------------------------------------------------------------------
struct Row {
  std::vector<double> length, ee_length, reversals, ms, sync_time, inter_time, checks, waypoints;
  std::vector<double> free_inter_time;  // interleaving without obstacles (bound)
  std::vector<double> per_joint_time;   // the per-joint interleaving alone (verified)
  std::vector<double> interior;         // interior vertices of the timed path (per inter_time)
  int colliding_paths = 0, paths = 0;
  int colliding_trajectories = 0;  // interleaved trajectories colliding on the dense re-check
  int blended = 0;                 // interleaved timings won by the blended path following
};

// The dense re-check of a trajectory: its 1 kHz samples (normalized) as a path, whose segments
// denseCheck re-checks every 0.001 rad (the curve leaves a 1 ms chord by under 1e-6 rad).
Path sampledPath(const RobotModel& m, const Trajectory& t) {
  Path p;
  VectorXd q(m.numJoints()), qd(m.numJoints());
  const int steps = static_cast<int>(std::ceil(t.duration() / 1e-3));
  for (int k = 0; k <= steps; ++k) {
    t.sample(std::min(k * 1e-3, t.duration()), q, qd);
    m.normalize(q);
    p.waypoints.push_back(q);
  }
  return p;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// ---- SVG --------------------------------------------------------------------------------------
std::string polyline(const std::vector<std::pair<double, double>>& pts, double x0, double y0,
                     double w, double h, double xmin, double xmax, double ymin, double ymax,
                     const char* colour, const char* dash) {
  std::ostringstream s;
  s << "<polyline fill='none' stroke='" << colour << "' stroke-width='1.2'" << dash << " points='";
  for (const auto& [x, y] : pts) {
    const double px = x0 + (x - xmin) / std::max(1e-9, xmax - xmin) * w;
    const double py = y0 + h - (y - ymin) / std::max(1e-9, ymax - ymin) * h;
    s << static_cast<float>(px) << ',' << static_cast<float>(py) << ' ';
  }
  s << "'/>\n";
  return s.str();
}

void writeSvg(const std::string& file, const RobotModel& m, const Trajectory& before,
              const Trajectory& after, const std::string& title) {
  const char* colours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                           "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  const int n = m.numJoints();
  std::ostringstream svg;
  const double W = 900, H = 620;
  svg << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H
      << "' font-family='sans-serif' font-size='11'>\n<rect width='100%' height='100%' fill='white'/>\n";
  svg << "<text x='10' y='16' font-size='13'>" << title << "</text>\n";
  const double tmax = std::max(before.duration(), after.duration());
  double qmin = 1e9, qmax = -1e9;
  for (const Trajectory* t : {&before, &after}) {
    for (const auto& p : t->points) {
      qmin = std::min(qmin, p.position.minCoeff());
      qmax = std::max(qmax, p.position.maxCoeff());
    }
  }
  auto panel = [&](const Trajectory& t, double y0, const char* label) {
    svg << "<rect x='50' y='" << y0 << "' width='800' height='160' fill='none' stroke='#999'/>\n";
    svg << "<text x='55' y='" << y0 + 12 << "'>" << label << " (" << t.duration()
        << " s); joint positions [rad, m] over time, 0 .. " << tmax << " s</text>\n";
    for (int j = 0; j < n; ++j) {
      std::vector<std::pair<double, double>> pts;
      VectorXd q(n), v(n);
      for (double s = 0.0; s <= t.duration(); s += t.duration() / 400.0) {
        t.sample(s, q, v);
        pts.emplace_back(s, q[j]);
      }
      svg << polyline(pts, 50, y0, 800, 160, 0, tmax, qmin, qmax, colours[j % 10], "");
    }
  };
  panel(before, 30, "raw path, synchronized");
  panel(after, 210, "smoothed path, interleaved");
  // End-effector path: top (x-y) and side (x-z) projections.
  KinematicsData kin = m.makeData();
  std::vector<std::pair<double, double>> top_b, side_b, top_a, side_a;
  double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9, zmin = 1e9, zmax = -1e9;
  for (int pass = 0; pass < 2; ++pass) {
    const Trajectory& t = pass == 0 ? before : after;
    VectorXd q(n), v(n);
    for (double s = 0.0; s <= t.duration(); s += t.duration() / 400.0) {
      t.sample(s, q, v);
      m.forwardKinematics(q, kin);
      const Eigen::Vector3d x = kin.world_T_link[static_cast<std::size_t>(m.tipLink())].translation();
      (pass == 0 ? top_b : top_a).emplace_back(x.x(), x.y());
      (pass == 0 ? side_b : side_a).emplace_back(x.x(), x.z());
      xmin = std::min(xmin, x.x()); xmax = std::max(xmax, x.x());
      ymin = std::min(ymin, x.y()); ymax = std::max(ymax, x.y());
      zmin = std::min(zmin, x.z()); zmax = std::max(zmax, x.z());
    }
  }
  svg << "<rect x='50' y='400' width='380' height='200' fill='none' stroke='#999'/>\n"
      << "<text x='55' y='412'>tool centre point, top view (x right, y up) [m]</text>\n"
      << "<rect x='470' y='400' width='380' height='200' fill='none' stroke='#999'/>\n"
      << "<text x='475' y='412'>tool centre point, side view (x right, z up) [m]</text>\n";
  svg << polyline(top_b, 50, 400, 380, 200, xmin, xmax, ymin, ymax, "#999", " stroke-dasharray='4,3'");
  svg << polyline(top_a, 50, 400, 380, 200, xmin, xmax, ymin, ymax, "#d62728", "");
  svg << polyline(side_b, 470, 400, 380, 200, xmin, xmax, zmin, zmax, "#999", " stroke-dasharray='4,3'");
  svg << polyline(side_a, 470, 400, 380, 200, xmin, xmax, zmin, zmax, "#d62728", "");
  svg << "<text x='55' y='615'>dashed grey: raw; red: smoothed</text>\n</svg>\n";
  std::ofstream(file) << svg.str();
}

// --pipeline rounds=1,shortcut_attempts=100,...: changes to the pipeline's options.
bool applyPipelineSpec(const std::string& spec, SmoothingPipelineOptions& o, std::string& error) {
  std::stringstream ss(spec);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos) {
      error = "expected key=value, got '" + item + "'";
      return false;
    }
    const std::string key = item.substr(0, eq);
    const double v = std::stod(item.substr(eq + 1));
    if (key == "rounds") o.rounds = static_cast<int>(v);
    else if (key == "min_round_gain") o.min_round_gain = v;
    else if (key == "interval_removal") o.interval_removal = v != 0.0;
    else if (key == "vertex_removal") o.vertex_removal = v != 0.0;
    else if (key == "shortcut_attempts") o.shortcuts.max_attempts = static_cast<int>(v);
    else if (key == "shortcut_failures") o.shortcuts.max_consecutive_failures = static_cast<int>(v);
    else if (key == "shortcut_inside") o.shortcuts.inside_segments = v != 0.0;
    else if (key == "partial_attempts") o.partial.max_attempts = static_cast<int>(v);
    else if (key == "partial_failures") o.partial.max_consecutive_failures = static_cast<int>(v);
    else if (key == "flattening") o.joint_flattening = v != 0.0;
    else if (key == "flattening_passes") o.flattening.max_passes = static_cast<int>(v);
    else if (key == "centres") o.centre_connections = v != 0.0;
    else if (key == "centre_min_length") o.centres.min_segment_length = v;
    else if (key == "centre_passes") o.centres.max_passes = static_cast<int>(v);
    else {
      error = "unknown key '" + key + "'";
      return false;
    }
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  int paths = 20;
  std::uint64_t seed = 1;
  std::string json_file, svg_dir, which = "all", pipeline_spec;
  bool only_pipeline = false;
  double margin = 0.005;  // clearance of the "margin" pipeline [m]
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--paths") paths = std::stoi(next());
    else if (a == "--seed") seed = std::stoull(next());
    else if (a == "--json") json_file = next();
    else if (a == "--svg") svg_dir = next();
    else if (a == "--scene") which = next();
    else if (a == "--pipeline") pipeline_spec = next();
    else if (a == "--only-pipeline") only_pipeline = true;
    else if (a == "--margin") margin = std::stod(next());
    else {
      std::fprintf(stderr, "usage: eval_smoothing [--paths N] [--seed S] [--json FILE] [--svg DIR] [--scene lwr4|omnirob|all] [--pipeline key=value,...] [--only-pipeline] [--margin M]\n");
      return 2;
    }
  }
  // Our pipeline's options (both variants): the defaults, changed by --pipeline.
  SmoothingPipelineOptions pipeline;
  std::string pipeline_error;
  if (!applyPipelineSpec(pipeline_spec, pipeline, pipeline_error)) {
    std::fprintf(stderr, "--pipeline: %s\n", pipeline_error.c_str());
    return 2;
  }
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(seed));
  std::ostringstream json;
  json << "{\n  \"paths_per_scene\": " << paths << ",\n  \"seed\": " << seed << ",\n  \"scenes\": [\n";
  bool first_scene = true;
  std::ostringstream json_gains;  // the interleaving gains per scene and method
  const std::vector<std::string> methods = {
      "raw", "ours: pipeline", "ours: pipeline, fast", "ours: pipeline, thorough",
      "ours: pipeline, margin", "OMPL reduce+shortcut+bspline",
      "OMPL simplifyMax",
      "ours: vertex removal", "ours: interval search", "ours: random shortcuts",
      "ours: partial shortcuts", "ours: joint flattening", "ours: centre connections",
      "bound: straight start-goal"};
  for (const std::string scene_name : {"lwr4", "omnirob"}) {
    if (which != "all" && which != scene_name) continue;
    std::unique_ptr<Problem> problem = scene_name == "lwr4" ? tableAndShelf() : useCaseHall();
    Problem& p = *problem;
    const RobotModel& m = *p.model;
    const bench::OmplStateMap map(m);
    bench::OmplCheckCounters counters;
    const ob::SpaceInformationPtr si =
        bench::makeSpaceInformation(map, *p.validator, bench::OmplMotionCheck::kCertified, &counters);
    SmoothingContext ctx{m, *p.validator, nullptr};
    // The same pipeline keeping --margin (5 mm by default) from the obstacles in its new
    // segments, which leaves the interleaved timing (checked at the scene's 0 margin) room to cut
    // corners. Between robot parts it keeps 0 (self_clearance): the LWR4's wrist-palm gap is 8 mm.
    MotionValidatorOptions margin_options;
    margin_options.clearance = margin;
    margin_options.self_clearance = 0.0;
    MotionValidator margin_validator(m, p.world, AllowedCollisionMatrix(m), margin_options);
    SmoothingContext margin_ctx{m, margin_validator, nullptr};
    // The interleaving with no obstacle and no self-collision check: the most any verification
    // could keep (a bound, not a method).
    const CollisionWorld empty_world;
    MotionValidatorOptions free_options;
    free_options.check_self = false;
    MotionValidator free_validator(m, empty_world, AllowedCollisionMatrix(m), free_options);
    SmoothingContext free_ctx{m, free_validator, nullptr};
    Rng rng(seed * 7919 + (scene_name == "lwr4" ? 0 : 1));
    std::map<std::string, Row> rows;
    double plan_seconds = 0.0;
    int planned = 0, failed = 0;
    int simplify_max_straight = 0;  // paths simplifyMax shortened to within 1 % of the bound
    for (int k = 0; k < paths && failed < 3 * paths; ++k) {
      VectorXd qs, qg;
      if (!sampleConfiguration(p, rng, p.is_start, qs) || !sampleConfiguration(p, rng, p.is_goal, qg)) {
        std::fprintf(stderr, "%s: no start or goal found\n", p.name.c_str());
        break;
      }
      auto pdef = std::make_shared<ob::ProblemDefinition>(si);
      ob::ScopedState<> s(si->getStateSpace()), g(si->getStateSpace());
      map.toOmpl(qs, s.get());
      map.toOmpl(qg, g.get());
      pdef->setStartAndGoalStates(s, g);
      og::RRTConnect planner(si);
      planner.setProblemDefinition(pdef);
      planner.setup();
      const auto t0 = Clock::now();
      const ob::PlannerStatus st = planner.solve(ob::timedPlannerTerminationCondition(10.0));
      plan_seconds += since(t0);
      if (st != ob::PlannerStatus::EXACT_SOLUTION) {
        ++failed;
        --k;
        continue;
      }
      ++planned;
      const auto& solution = *pdef->getSolutionPath()->as<og::PathGeometric>();
      const Path raw = bench::toPath(solution, map);
      Path ours_path;
      for (const std::string& method : methods) {
        Path out = raw;
        const long checks_before = counters.motion_checks.load();
        int our_checks = 0;
        const auto t1 = Clock::now();
        if (method == "raw") {
        } else if (only_pipeline && method != "ours: pipeline" && method != "OMPL simplifyMax") {
          continue;
        } else if (method == "ours: pipeline") {
          SmoothingPipelineOptions po = pipeline;
          po.seed = seed + static_cast<std::uint64_t>(k);
          po.verify_input = false;  // certified by the same validator in the planner
          our_checks = smoothPath(ctx, out, po).motion_checks;
        } else if (method == "ours: pipeline, fast" || method == "ours: pipeline, thorough") {
          SmoothingPipelineOptions po = method == "ours: pipeline, fast"
                                            ? SmoothingPipelineOptions::fast()
                                            : SmoothingPipelineOptions::thorough();
          po.seed = seed + static_cast<std::uint64_t>(k);
          po.verify_input = false;
          our_checks = smoothPath(ctx, out, po).motion_checks;
        } else if (method == "ours: pipeline, margin") {
          SmoothingPipelineOptions po = pipeline;
          po.seed = seed + static_cast<std::uint64_t>(k);
          po.verify_input = false;  // the raw segments keep their (certified) 0 margin
          our_checks = smoothPath(margin_ctx, out, po).motion_checks;
        } else if (method == "OMPL reduce+shortcut+bspline") {
          og::PathGeometric gp = bench::toOmplPath(si, raw, map);
          og::PathSimplifier ps(si);
          ps.reduceVertices(gp);
          ps.shortcutPath(gp);
          ps.smoothBSpline(gp);
          out = bench::toPath(gp, map);
        } else if (method == "OMPL simplifyMax") {
          og::PathGeometric gp = bench::toOmplPath(si, raw, map);
          og::PathSimplifier ps(si);
          ps.simplifyMax(gp);
          out = bench::toPath(gp, map);
        } else if (method == "ours: vertex removal") {
          our_checks = removeVertices(ctx, out).motion_checks;
        } else if (method == "ours: interval search") {
          our_checks = removeIntervals(ctx, out).motion_checks;
        } else if (method == "ours: random shortcuts") {
          RandomShortcutOptions ro;
          ro.seed = seed + static_cast<std::uint64_t>(k);
          our_checks = randomShortcuts(ctx, out, ro).motion_checks;
        } else if (method == "ours: partial shortcuts") {
          PartialShortcutOptions ro;
          ro.seed = seed + static_cast<std::uint64_t>(k);
          our_checks = partialShortcuts(ctx, out, ro).motion_checks;
        } else if (method == "bound: straight start-goal") {
          // Not a method: the length no smoother can beat (usually in collision).
          out = Path{{raw.waypoints.front(), raw.waypoints.back()}};
        } else if (method == "ours: joint flattening") {
          our_checks = flattenJointExtrema(ctx, out).motion_checks;
        } else if (method == "ours: centre connections") {
          our_checks = connectSegmentCentres(ctx, out).motion_checks;
        }
        const double ms = since(t1) * 1e3;
        Row& r = rows[method];
        ++r.paths;
        r.ms.push_back(ms);
        r.checks.push_back(our_checks +
                           static_cast<double>(counters.motion_checks.load() - checks_before));
        PathMetricsOptions mo;
        mo.clearance = false;
        const PathMetrics pm = computePathMetrics(ctx, out, mo);
        r.length.push_back(pm.configuration_length);
        r.ee_length.push_back(pm.end_effector_length);
        r.reversals.push_back(pm.direction_reversals);
        r.sync_time.push_back(pm.synchronized_time);
        r.waypoints.push_back(static_cast<double>(out.size()));
        if (method == "raw" || method.rfind("ours: pipeline", 0) == 0) {
          Trajectory traj;
          TimeParameterizationOptions to;
          TimeParameterizationReport tr;
          if (timeInterleaved(ctx, out, to, traj, &tr) == Status::kSuccess) {
            r.inter_time.push_back(traj.duration());
            r.per_joint_time.push_back(tr.per_joint_duration);
            r.interior.push_back(tr.interior_vertices);
            r.blended += tr.blended ? 1 : 0;
            if (test::denseCheck(m, p.world, AllowedCollisionMatrix(m), sampledPath(m, traj))
                    .collides()) {
              ++r.colliding_trajectories;
            }
          }
          to.verify_input = false;
          if (timeInterleaved(free_ctx, out, to, traj, &tr) == Status::kSuccess) {
            r.free_inter_time.push_back(traj.duration());
          }
        }
        if (method == "OMPL simplifyMax" &&
            pm.configuration_length <= 1.01 * m.distance(raw.waypoints.front(), raw.waypoints.back())) {
          ++simplify_max_straight;
        }
        if (test::denseCheck(m, p.world, AllowedCollisionMatrix(m), out).collides()) ++r.colliding_paths;
        if (method == "ours: pipeline") ours_path = out;
      }
      if (!svg_dir.empty() && planned == 1) {
        Trajectory before, after;
        timeSynchronized(m, raw, {}, before);
        timeInterleaved(ctx, ours_path, {}, after);
        writeSvg(svg_dir + "/smoothing_" + scene_name + ".svg", m, before, after,
                 "eval_smoothing, " + p.name + ", path 1: joint motion before and after smoothing");
      }
    }
    // Table.
    std::printf("\n%s: %d raw RRTConnect paths (%d planner failures, %.2f s planning)\n", p.name.c_str(),
                planned, failed, plan_seconds);
    std::printf("%-30s %9s %9s %8s %9s %9s %9s %9s %8s %9s\n", "method (medians)", "len[rad]",
                "ee len[m]", "revers.", "time[ms]", "checks", "sync[s]", "inter[s]", "vertices",
                "colliding");
    if (!first_scene) json << ",\n";
    first_scene = false;
    json << "    {\"scene\": \"" << p.name << "\", \"paths\": " << planned << ", \"methods\": [\n";
    bool first_method = true;
    for (const std::string& method : methods) {
      const Row& r = rows[method];
      std::printf("%-30s %9.3f %9.3f %8.1f %9.2f %9.0f %9.3f %9.3f %8.1f %6d/%-3d\n", method.c_str(),
                  median(r.length), median(r.ee_length), median(r.reversals), median(r.ms),
                  median(r.checks), median(r.sync_time), median(r.inter_time), median(r.waypoints),
                  r.colliding_paths, r.paths);
      if (!first_method) json << ",\n";
      first_method = false;
      auto num = [](double v) { return std::isfinite(v) ? std::to_string(v) : std::string("null"); };
      json << "      {\"method\": \"" << method << "\", \"median_length_rad\": " << num(median(r.length))
           << ", \"median_ee_length_m\": " << num(median(r.ee_length))
           << ", \"median_reversals\": " << num(median(r.reversals))
           << ", \"median_time_ms\": " << num(median(r.ms))
           << ", \"median_checks\": " << num(median(r.checks))
           << ", \"median_synchronized_s\": " << num(median(r.sync_time))
           << ", \"median_interleaved_s\": " << num(median(r.inter_time))
           << ", \"median_waypoints\": " << num(median(r.waypoints))
           << ", \"colliding_paths\": " << r.colliding_paths << ", \"paths\": " << r.paths << "}";
    }
    json << "\n    ]}";
    // Targets.
    const Row& ours = rows["ours: pipeline"];
    const Row& omax = rows["OMPL simplifyMax"];
    const Row& obsp = rows["OMPL reduce+shortcut+bspline"];
    std::vector<double> len_ratio, time_ratio;
    for (std::size_t i = 0; i < ours.length.size() && i < omax.length.size(); ++i) {
      len_ratio.push_back(ours.length[i] / omax.length[i]);
      time_ratio.push_back(ours.ms[i] / omax.ms[i]);
    }
    auto gain = [](const Row& r, bool bound) {
      std::vector<double> g;
      const auto& t = bound ? r.free_inter_time : r.inter_time;
      for (std::size_t i = 0; i < t.size() && i < r.sync_time.size(); ++i) {
        g.push_back(1.0 - t[i] / r.sync_time[i]);
      }
      return 100.0 * median(g);
    };
    // The gain on the paths with at least one interior vertex (a single segment has no vertex
    // to interleave at: its gain is 0 by definition), and the per-joint interleaving alone.
    auto gainWithVertex = [](const Row& r, int& single) {
      std::vector<double> g;
      single = 0;
      for (std::size_t i = 0; i < r.inter_time.size() && i < r.sync_time.size(); ++i) {
        if (r.interior[i] < 1) {
          ++single;
          continue;
        }
        g.push_back(1.0 - r.inter_time[i] / r.sync_time[i]);
      }
      return 100.0 * median(g);
    };
    auto gainPerJoint = [](const Row& r) {
      std::vector<double> g;
      for (std::size_t i = 0; i < r.per_joint_time.size() && i < r.sync_time.size(); ++i) {
        g.push_back(1.0 - r.per_joint_time[i] / r.sync_time[i]);
      }
      return 100.0 * median(g);
    };
    for (const char* name : {"raw", "ours: pipeline", "ours: pipeline, fast",
                             "ours: pipeline, thorough", "ours: pipeline, margin"}) {
      const Row& r = rows[name];
      if (r.inter_time.empty()) continue;
      int single = 0;
      const double gv = gainWithVertex(r, single);
      std::printf("interleaving %s: gain %.1f %% (median per path), %.1f %% on the %zu paths with "
                  "an interior vertex (%d single segments), per-joint interleaving alone %.1f %%; "
                  "blended path following won %d of %zu; %d of %zu trajectories collide on the dense "
                  "re-check\n",
                  name, gain(r, false), gv, r.inter_time.size() - static_cast<std::size_t>(single),
                  single, gainPerJoint(r), r.blended, r.inter_time.size(),
                  r.colliding_trajectories, r.inter_time.size());
      json_gains << (json_gains.tellp() > 0 ? ",\n" : "") << "      {\"scene\": \"" << p.name
                 << "\", \"method\": \"" << name << "\", \"median_gain_percent\": "
                 << gain(r, false) << ", \"median_gain_with_vertex_percent\": "
                 << (std::isfinite(gv) ? std::to_string(gv) : std::string("null"))
                 << ", \"single_segments\": " << single << ", \"paths\": " << r.inter_time.size()
                 << ", \"blended\": " << r.blended << ", \"colliding_trajectories\": "
                 << r.colliding_trajectories << "}";
    }
    const Row& raw_row = rows["raw"];
    const Row& margin_row = rows["ours: pipeline, margin"];
    std::printf("targets: length ours / simplifyMax median %.3f (<= 0.95), time ours / simplifyMax "
                "median %.3f (<= 0.5), reversals ours %.1f vs OMPL %.1f / %.1f (at least halved), "
                "interleaved vs synchronized %.1f %% shorter (>= 10 %%)\n",
                median(len_ratio), median(time_ratio), median(ours.reversals), median(omax.reversals),
                median(obsp.reversals), gain(ours, false));
    for (const char* name : {"ours: pipeline", "ours: pipeline, fast", "ours: pipeline, thorough",
                             "ours: pipeline, margin"}) {
      const Row& r = rows[name];
      std::vector<double> lr, tr;
      for (std::size_t i = 0; i < r.length.size() && i < omax.length.size(); ++i) {
        lr.push_back(r.length[i] / omax.length[i]);
        tr.push_back(r.ms[i] / omax.ms[i]);
      }
      std::printf("%s / simplifyMax (median per path): length %.3f, time %.3f, checks %.0f vs %.0f\n",
                  name, median(lr), median(tr), median(r.checks), median(omax.checks));
    }
    std::printf("interleaving gain (median per path, verified / without obstacles): pipeline "
                "%.1f / %.1f %%, %.0f mm margin pipeline %.1f / %.1f %%, raw paths %.1f / %.1f %%\n",
                gain(ours, false), gain(ours, true), margin * 1e3, gain(margin_row, false),
                gain(margin_row, true),
                gain(raw_row, false), gain(raw_row, true));
    std::printf("simplifyMax reached the straight start-goal segment (within 1 %%) on %d of %d "
                "paths: there no smoother can be shorter\n",
                simplify_max_straight, planned);
    // The length target's oracle: the straight start-goal segment (usually colliding) against
    // simplifyMax, the shortest any smoother could be; and ours on the paths that leave room.
    const Row& straight = rows["bound: straight start-goal"];
    if (!straight.length.empty()) {
      std::vector<double> oracle, ours_room;
      for (std::size_t i = 0; i < straight.length.size() && i < omax.length.size() &&
                              i < ours.length.size(); ++i) {
        oracle.push_back(straight.length[i] / omax.length[i]);
        if (straight.length[i] < 0.99 * omax.length[i]) {
          ours_room.push_back(ours.length[i] / omax.length[i]);
        }
      }
      std::printf("length oracle: straight start-goal / simplifyMax median %.3f (no smoother is "
                  "shorter); ours / simplifyMax %.3f on the %zu paths where simplifyMax is over "
                  "1 %% longer than the straight segment\n",
                  median(oracle), median(ours_room), ours_room.size());
    }
  }
  json << "\n  ],\n  \"interleaving\": [\n" << json_gains.str() << "\n  ]\n}\n";
  if (!json_file.empty()) std::ofstream(json_file) << json.str();
  return 0;
}
