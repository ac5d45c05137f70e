// The single-stage Cartesian-goal RRT / RRT* of Frese, Zube and Frey (Sec. "Path planning to
// Cartesian goal poses"), with its fixed-goal-configuration mode.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <queue>
#include <utility>
#include <vector>

#include "planner_internal.hpp"
#include "safemanip/core/error.hpp"
#include "safemanip/planning/ik.hpp"
#include "safemanip/planning/planner.hpp"

namespace safemanip {

using detail::Checker;
using detail::FlatMetric;
using detail::SamplingBox;
using detail::Tree;

struct CartesianRrt::Impl {
  Impl(const RobotModel& m, MotionValidator& v, const CartesianRrtOptions& o)
      : model(m), validator(v), options(o), metric(m, o.configuration_metric) {
    options.validate();
    box.configure(m, options, "CartesianRrtOptions");
    gamma = box.rrtStarGamma(metric, m, options.configuration_metric);
    q_rand.resize(m.numJoints());
    q_new.resize(m.numJoints());
    q_near.resize(m.numJoints());
    q_step.resize(m.numJoints());
  }

  Status run(const Eigen::VectorXd& start, const CartesianGoal* goal, const Eigen::VectorXd* q_goal,
             const TerminationCondition& termination, PlanningResult& result,
             const AttachedObjects* attached);

  // ---- tree bookkeeping -----------------------------------------------------------------------
  int addVertex(const Eigen::VectorXd& q, int parent, double cost, bool approach_candidate);
  int insert(const Eigen::VectorXd& q, int default_parent, bool approach_candidate);
  // The RRT* neighbourhood (see CartesianRrtOptions::rewire_factor).
  void neighbours(const Eigen::VectorXd& q) {
    const double n = static_cast<double>(tree.size() + 1);
    const double d = static_cast<double>(metric.dim());
    const double r = options.rewire_factor * gamma * std::pow(std::log(n) / n, 1.0 / d);
    const int k = static_cast<int>(std::ceil(options.rewire_factor * M_E * (1.0 + 1.0 / d) * std::log(n)));
    tree.kNearest(metric, q.data(), k, r, near_);
  }
  void noteGoalVertex(int id);
  int bestGoalVertex() const {
    int best = -1;
    for (int v : goal_vertices) {
      if (best < 0 || tree.cost(v) < tree.cost(best)) best = v;
    }
    return best;
  }

  // ---- growth -----------------------------------------------------------------------------------
  // Extends the tree toward target (greedily if greedy_extension); the last vertex added, or -1.
  int extend(const Eigen::VectorXd& target);
  int pickApproachStart();
  // Certifies chain_ from index `from` (already in a tree) toward `to`: lazily (the whole chain
  // first, lazy_approach_checks), then step by step; add(t, a) is called for every
  // configuration t joined (from a).
  // Returns the index of the last configuration joined.
  template <class Add>
  int walk(int from, int to, Add&& add);
  void approach(int v);

  // ---- the second tree (bidirectional) ---------------------------------------------------------
  // Extends the second tree toward target; the last vertex added (or the one on target), -1 if
  // blocked at once; `reached` says whether it is on target.
  int extendGoalTree(const Eigen::VectorXd& target, bool& reached);
  // Copies the second tree's branch from g to its root onto the first tree after vertex s.
  void graft(int s, int g);
  // One bidirectional iteration toward a sample.
  void bidirectionalStep(const Eigen::VectorXd& sample);

  const RobotModel& model;
  MotionValidator& validator;
  CartesianRrtOptions options;
  FlatMetric metric;
  SamplingBox box;
  double gamma = 1.0;

  // Per plan() call.
  const CartesianGoal* goal_ = nullptr;
  const Eigen::VectorXd* q_goal_ = nullptr;
  std::optional<IkSolver> coarse, fine;
  Checker checker;
  PlannerStatistics* stats = nullptr;
  std::chrono::steady_clock::time_point t0, t_first;
  Rng rng;
  Tree tree;
  Tree goal_tree;  // bidirectional: rooted at goal configurations (several roots)
  bool goal_tree_turn = false;
  std::vector<Eigen::VectorXd> chain_;
  std::vector<Eigen::Isometry3d> pose;  // frame pose per vertex (Cartesian mode)
  std::vector<double> goal_dist;        // d_C (Cartesian) or weighted distance (configuration)
  std::vector<int> goal_vertices;
  using Candidate = std::pair<double, int>;
  std::priority_queue<Candidate, std::vector<Candidate>, std::greater<Candidate>> candidates;
  std::vector<Candidate> popped;
  double best_cost = std::numeric_limits<double>::infinity();
  std::vector<int> near_;
  std::vector<std::pair<double, int>> order_;
  Eigen::VectorXd q_rand, q_new, q_near, q_step;
};

int CartesianRrt::Impl::addVertex(const Eigen::VectorXd& q, int parent, double cost, bool approach_candidate) {
  const int id = tree.add(q, parent, cost);
  if (goal_ != nullptr) {
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    fine->framePose(q, p);
    pose.push_back(p);
    const double d = options.cartesian_metric.distance(p, goal_->world_T_goal);
    goal_dist.push_back(d);
    if (detail::withinGoal(*goal_, p)) {
      noteGoalVertex(id);
    } else if (approach_candidate) {
      candidates.emplace(d, id);
    }
  } else {
    const double d = metric.distance(q.data(), q_goal_->data());
    goal_dist.push_back(d);
    if (d <= 1e-12) noteGoalVertex(id);
  }
  return id;
}

void CartesianRrt::Impl::noteGoalVertex(int id) {
  goal_vertices.push_back(id);
  if (std::isnan(stats->time_to_first_solution)) {
    t_first = std::chrono::steady_clock::now();
    stats->time_to_first_solution = detail::secondsSince(t0);
  }
  const double c = tree.cost(bestGoalVertex());
  if (c < best_cost) {
    best_cost = c;
    ++stats->solutions;
  }
}

int CartesianRrt::Impl::insert(const Eigen::VectorXd& q, int default_parent, bool approach_candidate) {
  const double d_default = metric.distance(tree.at(default_parent), q.data());
  // Lazy rewiring: until the first solution, RRT*'s neighbourhood checks only cost time to it.
  if (!options.optimize || (options.lazy_rewiring && goal_ != nullptr && goal_vertices.empty())) {
    return addVertex(q, default_parent, tree.cost(default_parent) + d_default, approach_candidate);
  }
  // RRT*: the cheapest certified parent among the neighbours (tried in order of cost), then
  // rewiring of the neighbours through the new vertex.
  neighbours(q);
  int parent = default_parent;
  double cost = tree.cost(default_parent) + d_default;
  order_.clear();
  for (int i : near_) {
    if (i == default_parent) continue;
    const double c = tree.cost(i) + metric.distance(tree.at(i), q.data());
    if (c < cost - 1e-12) order_.emplace_back(c, i);
  }
  std::sort(order_.begin(), order_.end());
  for (const auto& [c, i] : order_) {
    q_step = tree.config(i);
    if (checker.motionValid(q_step, q)) {
      parent = i;
      cost = c;
      break;
    }
  }
  const int id = addVertex(q, parent, cost, approach_candidate);
  bool improved = false;
  for (int i : near_) {
    if (i == parent) continue;
    const double c = cost + metric.distance(q.data(), tree.at(i));
    if (c < tree.cost(i) - 1e-12) {
      q_step = tree.config(i);
      if (checker.motionValid(q, q_step)) {
        tree.reparent(i, id, c);
        improved = true;
      }
    }
  }
  if (improved && !goal_vertices.empty()) {
    const double c = tree.cost(bestGoalVertex());
    if (c < best_cost - 1e-12) {
      best_cost = c;
      ++stats->solutions;
    }
  }
  return id;
}

int CartesianRrt::Impl::extend(const Eigen::VectorXd& target) {
  int near = tree.nearest(metric, target.data());
  int last = -1;
  while (true) {
    const double d = metric.distance(tree.at(near), target.data());
    if (!(d > 1e-12)) break;
    q_near = tree.config(near);
    if (d <= options.range) {
      q_new = target;
    } else {
      model.interpolate(q_near, target, options.range / d, q_new);
    }
    if (!checker.motionValid(q_near, q_new)) break;
    const int id = insert(q_new, near, true);
    last = id;
    if (q_goal_ != nullptr && goal_vertices.empty()) {
      const double dg = goal_dist[static_cast<std::size_t>(id)];
      if (dg > 1e-12 && dg <= options.range && checker.motionValid(q_new, *q_goal_)) {
        insert(*q_goal_, id, false);
        break;
      }
    }
    if (!options.greedy_extension || goal_ == nullptr || d <= options.range || !goal_vertices.empty()) break;
    if (tree.size() + goal_tree.size() >= options.max_vertices) break;
    near = id;
  }
  return last;
}

int CartesianRrt::Impl::extendGoalTree(const Eigen::VectorXd& target, bool& reached) {
  reached = false;
  int near = goal_tree.nearest(metric, target.data());
  if (near < 0) return -1;
  int last = -1;
  while (true) {
    const double d = metric.distance(goal_tree.at(near), target.data());
    if (!(d > 1e-12)) {
      reached = true;
      return near;
    }
    q_near = goal_tree.config(near);
    if (d <= options.range) {
      q_new = target;
    } else {
      model.interpolate(q_near, target, options.range / d, q_new);
    }
    if (!checker.motionValid(q_near, q_new)) return last;
    last = goal_tree.add(q_new, near, goal_tree.cost(near) + metric.distance(q_near, q_new));
    if (d <= options.range) {
      reached = true;
      return last;
    }
    if (!options.greedy_extension) return last;
    if (tree.size() + goal_tree.size() >= options.max_vertices) return last;
    near = last;
  }
}

void CartesianRrt::Impl::graft(int s, int g) {
  int prev = s;
  for (int u = g; u >= 0; u = goal_tree.parent(u)) {
    const double d = metric.distance(tree.at(prev), goal_tree.at(u));
    if (!(d > 1e-12)) continue;
    q_step = goal_tree.config(u);
    prev = addVertex(q_step, prev, tree.cost(prev) + d, false);
  }
}

void CartesianRrt::Impl::bidirectionalStep(const Eigen::VectorXd& sample) {
  goal_tree_turn = !goal_tree_turn;
  if (!goal_tree_turn) {
    const int s = extend(sample);
    if (s < 0 || !goal_vertices.empty()) return;
    bool reached = false;
    q_rand = tree.config(s);
    const int g = extendGoalTree(q_rand, reached);
    if (g >= 0 && reached) graft(s, g);
    return;
  }
  bool reached = false;
  const int g = extendGoalTree(sample, reached);
  if (g < 0) return;
  q_rand = goal_tree.config(g);
  const int s = extend(q_rand);
  if (s >= 0 && goal_vertices.empty() && metric.distance(tree.at(s), q_rand.data()) <= 1e-12) graft(s, g);
}

int CartesianRrt::Impl::pickApproachStart() {
  popped.clear();
  while (!candidates.empty() && static_cast<int>(popped.size()) < options.approach_candidates) {
    popped.push_back(candidates.top());
    candidates.pop();
  }
  if (popped.empty()) return -1;
  const std::size_t k = static_cast<std::size_t>(rng.index(popped.size()));
  for (std::size_t i = 0; i < popped.size(); ++i) {
    if (i != k) candidates.push(popped[i]);
  }
  return popped[k].second;
}

template <class Add>
int CartesianRrt::Impl::walk(int from, int to, Add&& add) {
  const int dir = to >= from ? 1 : -1;
  // Lazy: the whole rest of the chain as one segment first; once that is refused, step by step
  // (a chain that collides at all usually collides early in clutter, where short steps are the
  // cheaper certificates).
  bool whole = options.lazy_approach_checks;
  int a = from;
  while (a != to) {
    const int t = whole ? to : a + dir;
    if (checker.motionValid(chain_[static_cast<std::size_t>(a)], chain_[static_cast<std::size_t>(t)])) {
      add(t, a);
      a = t;
      continue;
    }
    if (t == a + dir) break;  // the next configuration is not reachable: blocked
    whole = false;
  }
  return a;
}

void CartesianRrt::Impl::approach(int v) {
  ++stats->approach_attempts;
  const Eigen::Isometry3d start_pose = pose[static_cast<std::size_t>(v)];
  const Eigen::Isometry3d& target = goal_->world_T_goal;
  const double d = options.cartesian_metric.distance(start_pose, target);
  const int steps = std::max(1, static_cast<int>(std::ceil(d / options.approach_step)));
  const Eigen::Quaterniond r0(start_pose.linear()), r1(target.linear());
  // 1. The approach chain: chain_[0] is the vertex, chain_[k] the descent's configuration for
  // the k-th waypoint of the straight Cartesian line; no collision checks yet.
  chain_.clear();
  chain_.emplace_back(tree.config(v));
  if (options.approach_keeps_posture) {
    coarse->setPreferred(chain_[0]);
    fine->setPreferred(chain_[0]);
  }
  IkResult ik;
  const int fine_iterations = std::max(options.approach_iterations, fine->options().max_iterations);
  Eigen::Isometry3d reached = Eigen::Isometry3d::Identity();
  bool stalled = false;
  for (int k = 1; k <= steps; ++k) {
    const double s = static_cast<double>(k) / steps;
    Eigen::Isometry3d waypoint = Eigen::Isometry3d::Identity();
    waypoint.linear() = r0.slerp(s, r1).normalized().toRotationMatrix();
    waypoint.translation() = (1.0 - s) * start_pose.translation() + s * target.translation();
    if (k == steps) waypoint = target;
    q_new = chain_.back();
    IkSolver& solver = k == steps ? *fine : *coarse;
    const int iterations = k == steps ? fine_iterations : options.approach_iterations;
    const Status st = solver.descend(waypoint, q_new, iterations, ik);
    if (st == Status::kInvalidInput || st == Status::kInvalidGoal || !q_new.allFinite()) return;
    if (fine->framePose(q_new, reached) != Status::kSuccess) return;
    // A descent that falls behind the line (a joint limit, a singularity) ends the chain.
    if ((k < steps && options.cartesian_metric.distance(reached, waypoint) > 0.5 * options.approach_step) ||
        !model.withinLimits(q_new) || (k == steps && !detail::withinGoal(*goal_, reached))) {
      stalled = true;
      break;
    }
    chain_.push_back(q_new);
  }
  if (stalled) {
    ++stats->approach_stalls;
    // The bidirectional variant still tries a direct descent from the chain's end to the goal.
    if (options.bidirectional) {
      q_new = chain_.back();
      if (fine->descend(target, q_new, 4 * fine_iterations, ik) == Status::kSuccess &&
          fine->framePose(q_new, reached) == Status::kSuccess && detail::withinGoal(*goal_, reached) &&
          model.withinLimits(q_new)) {
        chain_.push_back(q_new);
        stalled = false;
      }
    }
  }
  const int last = static_cast<int>(chain_.size()) - 1;
  if (last == 0) return;
  // 2. Certify the chain forward from the vertex (lazily: the longest certified straight
  // segment first, then step by step); the configurations it joins become vertices.
  int prev = v;
  const int ok = walk(0, last, [&](int t, int) {
    prev = insert(chain_[static_cast<std::size_t>(t)], prev, false);
  });
  if (ok == last) {
    if (!stalled) ++stats->approach_successes;
    return;
  }
  ++stats->approach_collisions;
  // 3. Bidirectional: a goal configuration the chain reached beyond the collision roots the
  // second tree, with the chain walked back from it while certified.
  if (!options.bidirectional || stalled) return;
  const Eigen::VectorXd& root = chain_[static_cast<std::size_t>(last)];
  const int existing = goal_tree.nearest(metric, root.data());
  if (existing >= 0 && metric.distance(goal_tree.at(existing), root.data()) < 1e-3) return;
  if (!checker.stateValid(root)) return;
  ++stats->goal_roots;
  int gprev = goal_tree.add(root, -1, 0.0);
  walk(last, ok + 1, [&](int t, int a) {
    const Eigen::VectorXd& q = chain_[static_cast<std::size_t>(t)];
    gprev = goal_tree.add(q, gprev, goal_tree.cost(gprev) +
                                        metric.distance(chain_[static_cast<std::size_t>(a)].data(), q.data()));
  });
  // The first tree may reach the walked-back end at once.
  const Eigen::VectorXd end_q = goal_tree.config(gprev);
  const int s = extend(end_q);
  if (s >= 0 && goal_vertices.empty() && metric.distance(tree.at(s), end_q.data()) <= 1e-12) graft(s, gprev);
}

Status CartesianRrt::Impl::run(const Eigen::VectorXd& start, const CartesianGoal* goal,
                               const Eigen::VectorXd* q_goal, const TerminationCondition& termination,
                               PlanningResult& result, const AttachedObjects* attached) {
  t0 = std::chrono::steady_clock::now();
  result.path.waypoints.clear();
  result.length = 0.0;
  result.goal_distance = std::numeric_limits<double>::infinity();
  result.stats = PlannerStatistics{};
  stats = &result.stats;
  checker.validator = &validator;
  checker.attached = attached;
  checker.stats = stats;
  goal_ = goal;
  q_goal_ = q_goal;
  tree.reset(model.numJoints(), options.optimize);
  goal_tree.reset(model.numJoints(), false);
  goal_tree_turn = false;
  pose.clear();
  goal_dist.clear();
  goal_vertices.clear();
  candidates = {};
  best_cost = std::numeric_limits<double>::infinity();
  auto finish = [&](Status s) {
    result.status = s;
    result.stats.vertices = tree.size() + goal_tree.size();
    result.stats.seconds = detail::secondsSince(t0);
    return s;
  };

  const int n = model.numJoints();
  if (start.size() != n) return finish(Status::kInvalidStart);
  if (goal != nullptr) {
    const Status g = checkCartesianGoal(model, *goal);
    if (g != Status::kSuccess) return finish(g);
  } else if (q_goal->size() != n || model.checkConfiguration(*q_goal) != Status::kSuccess) {
    return finish(Status::kInvalidGoal);
  }
  Status s = detail::checkStart(model, checker, start);
  if (s != Status::kSuccess) return finish(s);
  if (q_goal != nullptr) {
    s = detail::checkGoalConfiguration(model, checker, *q_goal);
    if (s != Status::kSuccess) return finish(s);
  } else {
    s = detail::checkReach(model, *goal);
    if (s != Status::kSuccess) return finish(s);
    IkOptions fine_options = detail::ikOptionsForGoal(options.ik, model, *goal);
    fine_options.collision_free = false;
    if (options.approach_platform_weight != 1.0 || options.approach_platform_yaw_weight != 1.0) {
      Eigen::VectorXd w = Eigen::VectorXd::Ones(n);
      bool any = false;
      for (int j = 0; j < n; ++j) {
        if (model.joints()[static_cast<std::size_t>(j)].planar_base) {
          w[j] = options.approach_platform_weight;
          if (model.joints()[static_cast<std::size_t>(j)].type != JointType::kPrismatic) {
            w[j] = options.approach_platform_yaw_weight;
          }
          any = true;
        }
      }
      if (any) fine_options.joint_weights = w;
    }
    IkOptions coarse_options = fine_options;
    coarse_options.position_tolerance = std::max(fine_options.position_tolerance, 0.05 * options.approach_step);
    coarse_options.orientation_tolerance =
        std::max(fine_options.orientation_tolerance,
                 0.05 * options.approach_step / std::max(options.cartesian_metric.orientation_weight, 0.05));
    try {
      fine.emplace(model, fine_options);
      coarse.emplace(model, coarse_options);
    } catch (const Error&) {
      return finish(Status::kInvalidGoal);
    }
  }

  rng.seed(options.seed);
  addVertex(start, -1, 0.0, true);
  Status ended = Status::kNoSolution;  // exhausted unless the termination condition fires
  while (true) {
    const Status t = termination.check();
    if (t != Status::kSuccess) {
      ended = t;
      break;
    }
    if (!goal_vertices.empty()) {
      if (!options.optimize) break;
      if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t_first).count() >=
          options.optimization_time) {
        break;
      }
    }
    if (options.max_iterations > 0 && stats->iterations >= options.max_iterations) break;
    if (tree.size() + goal_tree.size() >= options.max_vertices) break;
    ++stats->iterations;
    const double u = rng.uniform01();
    // Bidirectional: once goal configurations root the second tree, connecting the trees matters
    // more than further approaches, which become rarer with every root.
    const double p_approach = options.bidirectional ? options.approach_probability / (1.0 + stats->goal_roots)
                                                    : options.approach_probability;
    // The first iteration is an approach from the start itself (often the whole answer).
    if (goal != nullptr && (u < p_approach || (stats->iterations == 1 && options.approach_probability > 0.0))) {
      const int v = pickApproachStart();
      if (v >= 0) {
        approach(v);
        continue;
      }
    }
    if (q_goal != nullptr && u < options.goal_bias) {
      extend(*q_goal);
    } else {
      box.sample(rng, q_rand);
      if (goal != nullptr && options.bidirectional && goal_tree.size() > 0 && goal_vertices.empty()) {
        bidirectionalStep(q_rand);
      } else {
        extend(q_rand);
      }
    }
  }

  int end = bestGoalVertex();
  Status status = Status::kSuccess;
  if (end < 0) {
    status = ended;
    if (options.approximate_solutions) {
      end = static_cast<int>(std::min_element(goal_dist.begin(), goal_dist.end()) - goal_dist.begin());
      status = Status::kApproximate;
    }
  }
  if (end >= 0) {
    detail::extractPath(tree, end, result.path.waypoints);
    result.length = detail::pathLength(metric, result.path.waypoints);
    result.goal_distance = goal_dist[static_cast<std::size_t>(end)];
  }
  return finish(status);
}

CartesianRrt::CartesianRrt(const RobotModel& model, MotionValidator& validator, const CartesianRrtOptions& options)
    : impl_(std::make_unique<Impl>(model, validator, options)) {}
CartesianRrt::~CartesianRrt() = default;
CartesianRrt::CartesianRrt(CartesianRrt&&) noexcept = default;

Status CartesianRrt::plan(const Eigen::VectorXd& start, const CartesianGoal& goal,
                          const TerminationCondition& termination, PlanningResult& result,
                          const AttachedObjects* attached) {
  return impl_->run(start, &goal, nullptr, termination, result, attached);
}

Status CartesianRrt::plan(const Eigen::VectorXd& start, const Eigen::VectorXd& goal_configuration,
                          const TerminationCondition& termination, PlanningResult& result,
                          const AttachedObjects* attached) {
  return impl_->run(start, nullptr, &goal_configuration, termination, result, attached);
}

const CartesianRrtOptions& CartesianRrt::options() const noexcept { return impl_->options; }

}  // namespace safemanip
