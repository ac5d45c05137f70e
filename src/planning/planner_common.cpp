// Shared parts of the sampling-based planners: options, goal checks, the reach bound, the flat
// tree and metric.

#include <algorithm>
#include <cmath>
#include <string>

#include "planner_internal.hpp"
#include "safemanip/core/error.hpp"
#include "safemanip/planning/planner.hpp"

namespace safemanip {

namespace {
bool finiteIn(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }
}  // namespace

void PlannerOptions::validate() const {
  configuration_metric.validate();
  cartesian_metric.validate();
  SAFEMANIP_CHECK(std::isfinite(range) && range > 0.0, InvalidArgumentError,
                  "PlannerOptions: range must be finite and > 0 rad, got ", range);
  SAFEMANIP_CHECK(max_iterations >= 0, InvalidArgumentError,
                  "PlannerOptions: max_iterations must be >= 0, got ", max_iterations);
  SAFEMANIP_CHECK(max_vertices >= 2, InvalidArgumentError,
                  "PlannerOptions: max_vertices must be >= 2, got ", max_vertices);
  SAFEMANIP_CHECK(sample_lower.size() == sample_upper.size(), InvalidArgumentError,
                  "PlannerOptions: sample_lower has ", sample_lower.size(), " entries but sample_upper ",
                  sample_upper.size());
}

void CartesianRrtOptions::validate() const {
  PlannerOptions::validate();
  SAFEMANIP_CHECK(finiteIn(goal_bias, 0.0, 1.0), InvalidArgumentError,
                  "CartesianRrtOptions: goal_bias must be in [0, 1], got ", goal_bias);
  SAFEMANIP_CHECK(finiteIn(approach_probability, 0.0, 1.0), InvalidArgumentError,
                  "CartesianRrtOptions: approach_probability must be in [0, 1], got ", approach_probability);
  SAFEMANIP_CHECK(approach_candidates >= 1, InvalidArgumentError,
                  "CartesianRrtOptions: approach_candidates must be >= 1, got ", approach_candidates);
  SAFEMANIP_CHECK(std::isfinite(approach_step) && approach_step > 0.0, InvalidArgumentError,
                  "CartesianRrtOptions: approach_step must be finite and > 0 m, got ", approach_step);
  SAFEMANIP_CHECK(std::isfinite(approach_platform_weight) && approach_platform_weight > 0.0,
                  InvalidArgumentError,
                  "CartesianRrtOptions: approach_platform_weight must be positive and finite, got ",
                  approach_platform_weight);
  SAFEMANIP_CHECK(std::isfinite(approach_platform_yaw_weight) && approach_platform_yaw_weight > 0.0,
                  InvalidArgumentError,
                  "CartesianRrtOptions: approach_platform_yaw_weight must be positive and finite, got ",
                  approach_platform_yaw_weight);
  SAFEMANIP_CHECK(approach_iterations >= 1, InvalidArgumentError,
                  "CartesianRrtOptions: approach_iterations must be >= 1, got ", approach_iterations);
  SAFEMANIP_CHECK(std::isfinite(optimization_time) && optimization_time >= 0.0, InvalidArgumentError,
                  "CartesianRrtOptions: optimization_time must be finite and >= 0 s, got ", optimization_time);
  SAFEMANIP_CHECK(std::isfinite(rewire_factor) && rewire_factor > 0.0, InvalidArgumentError,
                  "CartesianRrtOptions: rewire_factor must be finite and > 0, got ", rewire_factor);
}

void ConfigurationPlannerOptions::validate() const {
  PlannerOptions::validate();
  SAFEMANIP_CHECK(finiteIn(goal_bias, 0.0, 1.0), InvalidArgumentError,
                  "ConfigurationPlannerOptions: goal_bias must be in [0, 1], got ", goal_bias);
  SAFEMANIP_CHECK(std::isfinite(optimization_time) && optimization_time >= 0.0, InvalidArgumentError,
                  "ConfigurationPlannerOptions: optimization_time must be finite and >= 0 s, got ",
                  optimization_time);
  SAFEMANIP_CHECK(std::isfinite(rewire_factor) && rewire_factor > 0.0, InvalidArgumentError,
                  "ConfigurationPlannerOptions: rewire_factor must be finite and > 0, got ", rewire_factor);
}

void TwoStagePlannerOptions::validate() const {
  planner.validate();
  SAFEMANIP_CHECK(max_ik_solves >= 0, InvalidArgumentError,
                  "TwoStagePlannerOptions: max_ik_solves must be >= 0, got ", max_ik_solves);
}

Status checkCartesianGoal(const RobotModel& model, const CartesianGoal& goal) noexcept {
  if (goal.link < -1 || goal.link >= model.numLinks()) return Status::kInvalidGoal;
  if (!goal.world_T_goal.matrix().allFinite() || !goal.link_T_frame.matrix().allFinite()) {
    return Status::kInvalidGoal;
  }
  for (const Eigen::Isometry3d* pose : {&goal.world_T_goal, &goal.link_T_frame}) {
    const Eigen::Matrix3d R = pose->linear();
    if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6) {
      return Status::kInvalidGoal;
    }
    if (R.determinant() < 0.0) return Status::kInvalidGoal;  // a reflection
    const Eigen::RowVector4d last = pose->matrix().row(3);
    if ((last - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-12) return Status::kInvalidGoal;
  }
  if (!(std::isfinite(goal.position_tolerance) && goal.position_tolerance > 0.0)) return Status::kInvalidGoal;
  if (!(std::isfinite(goal.orientation_tolerance) && goal.orientation_tolerance > 0.0)) {
    return Status::kInvalidGoal;
  }
  return Status::kSuccess;
}

bool reachBound(const RobotModel& model, int link, const Eigen::Isometry3d& link_T_frame,
                Eigen::Vector3d& world_anchor, double& bound) {
  bound = std::numeric_limits<double>::infinity();
  if (link == -1) link = model.tipLink();
  if (link < 0 || link >= model.numLinks() || !link_T_frame.matrix().allFinite()) return false;
  // Rotational joints keep the distance between their axis point and every point moved by them;
  // the axis points of consecutive joints of the chain sit on one rigid body, so with the
  // prismatic joints at 0 their distances are constant, and a prismatic joint adds at most
  // max(|lower|, |upper|) (triangle inequality along the chain).
  Eigen::VectorXd q = model.neutralConfiguration();
  const auto& joints = model.joints();
  const std::vector<int>& support = model.linkSupport(link);
  double prismatic = 0.0;
  for (int j : support) {
    const JointInfo& info = joints[static_cast<std::size_t>(j)];
    if (info.type == JointType::kPrismatic) {
      q[j] = 0.0;
      prismatic += std::max(std::abs(info.lower), std::abs(info.upper));
    }
  }
  KinematicsData data = model.makeData();
  if (model.forwardKinematics(q, data) != Status::kSuccess) return false;
  const Eigen::Vector3d p = model.framePose(data, link, link_T_frame).translation();
  if (support.empty()) {
    world_anchor = p;
    bound = 0.0;
    return true;
  }
  world_anchor = data.joint_origin[static_cast<std::size_t>(support.front())];
  double sum = 0.0;
  for (std::size_t k = 0; k + 1 < support.size(); ++k) {
    sum += (data.joint_origin[static_cast<std::size_t>(support[k + 1])] -
            data.joint_origin[static_cast<std::size_t>(support[k])])
               .norm();
  }
  sum += (p - data.joint_origin[static_cast<std::size_t>(support.back())]).norm();
  bound = sum + prismatic;
  return true;
}

namespace detail {

FlatMetric::FlatMetric(const RobotModel& model, const ConfigurationMetric& metric) : dim_(model.numJoints()) {
  const Eigen::VectorXd w = metric.weights(model);
  w_.assign(w.data(), w.data() + w.size());
  wrap_.resize(static_cast<std::size_t>(dim_));
  for (int j = 0; j < dim_; ++j) {
    wrap_[static_cast<std::size_t>(j)] = model.joints()[static_cast<std::size_t>(j)].type == JointType::kContinuous;
  }
}

int Tree::add(const Eigen::VectorXd& q, int parent, double cost) {
  q_.insert(q_.end(), q.data(), q.data() + dim_);
  parent_.push_back(parent);
  cost_.push_back(cost);
  const int id = size() - 1;
  if (with_children_) {
    children_.emplace_back();
    if (parent >= 0) children_[static_cast<std::size_t>(parent)].push_back(id);
  }
  return id;
}

int Tree::nearest(const FlatMetric& metric, const double* x) const noexcept {
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  const int n = size();
  for (int i = 0; i < n; ++i) {
    const double d = metric.squaredDistance(x, at(i), best_d);
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  return best;
}

void Tree::near(const FlatMetric& metric, const double* x, double radius, std::vector<int>& out) const {
  out.clear();
  const double r2 = radius * radius;
  const int n = size();
  for (int i = 0; i < n; ++i) {
    if (metric.squaredDistance(x, at(i), r2) <= r2) out.push_back(i);
  }
}

void Tree::kNearest(const FlatMetric& metric, const double* x, int k, double radius, std::vector<int>& out) {
  out.clear();
  scratch_.clear();
  const double r2 = radius * radius;
  const int n = size();
  for (int i = 0; i < n; ++i) {
    const double d = metric.squaredDistance(x, at(i), r2);
    if (d <= r2) scratch_.emplace_back(d, i);
  }
  const std::size_t m = std::min(scratch_.size(), static_cast<std::size_t>(std::max(k, 0)));
  std::partial_sort(scratch_.begin(), scratch_.begin() + static_cast<std::ptrdiff_t>(m), scratch_.end());
  for (std::size_t i = 0; i < m; ++i) out.push_back(scratch_[i].second);
}

void Tree::reparent(int v, int new_parent, double new_cost) {
  const std::size_t sv = static_cast<std::size_t>(v);
  if (with_children_) {
    auto& siblings = children_[static_cast<std::size_t>(parent_[sv])];
    siblings.erase(std::find(siblings.begin(), siblings.end(), v));
    children_[static_cast<std::size_t>(new_parent)].push_back(v);
  }
  const double delta = new_cost - cost_[sv];
  parent_[sv] = new_parent;
  if (!with_children_) {
    cost_[sv] = new_cost;
    return;
  }
  stack_.clear();
  stack_.push_back(v);
  while (!stack_.empty()) {
    const int u = stack_.back();
    stack_.pop_back();
    cost_[static_cast<std::size_t>(u)] += delta;
    for (int c : children_[static_cast<std::size_t>(u)]) stack_.push_back(c);
  }
}

void SamplingBox::configure(const RobotModel& model, const PlannerOptions& options, const char* who) {
  const int n = model.numJoints();
  if (options.sample_lower.size() == 0 && options.sample_upper.size() == 0) {
    lower = model.lowerLimits();
    upper = model.upperLimits();
  } else {
    SAFEMANIP_CHECK(options.sample_lower.size() == n && options.sample_upper.size() == n, InvalidArgumentError,
                    who, ": sample_lower / sample_upper must have ", n, " entries (the model's joints), got ",
                    options.sample_lower.size(), " / ", options.sample_upper.size());
    lower = options.sample_lower;
    upper = options.sample_upper;
  }
  for (int j = 0; j < n; ++j) {
    const JointInfo& info = model.joints()[static_cast<std::size_t>(j)];
    if (info.type == JointType::kContinuous) {
      if (!std::isfinite(lower[j])) lower[j] = -M_PI;
      if (!std::isfinite(upper[j])) upper[j] = M_PI;
    }
    SAFEMANIP_CHECK(std::isfinite(lower[j]) && std::isfinite(upper[j]) && lower[j] <= upper[j],
                    InvalidArgumentError, who, ": the sampling box of joint '", info.name, "' is [", lower[j],
                    ", ", upper[j], "]: it must be finite and not empty");
    if (info.type != JointType::kContinuous) {
      SAFEMANIP_CHECK(lower[j] >= info.lower - 1e-12 && upper[j] <= info.upper + 1e-12, InvalidArgumentError,
                      who, ": the sampling box of joint '", info.name, "' [", lower[j], ", ", upper[j],
                      "] leaves its limits [", info.lower, ", ", info.upper, "]");
    }
  }
}

void SamplingBox::sample(Rng& rng, Eigen::VectorXd& q) const {
  for (Eigen::Index j = 0; j < q.size(); ++j) q[j] = rng.uniform(lower[j], upper[j]);
}

double SamplingBox::rrtStarGamma(const FlatMetric& metric, const RobotModel& model,
                                 const ConfigurationMetric& cm) const {
  const double d = metric.dim();
  const Eigen::VectorXd w = cm.weights(model);
  double log_mu = 0.0;
  for (Eigen::Index j = 0; j < lower.size(); ++j) log_mu += std::log(std::max(1e-9, w[j] * (upper[j] - lower[j])));
  const double log_zeta = 0.5 * d * std::log(M_PI) - std::lgamma(0.5 * d + 1.0);
  return 2.0 * std::pow(1.0 + 1.0 / d, 1.0 / d) * std::exp((log_mu - log_zeta) / d);
}

void extractPath(const Tree& tree, int v, std::vector<Eigen::VectorXd>& out) {
  out.clear();
  for (int u = v; u >= 0; u = tree.parent(u)) out.emplace_back(tree.config(u));
  std::reverse(out.begin(), out.end());
}

double pathLength(const FlatMetric& metric, const std::vector<Eigen::VectorXd>& path) {
  double s = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) s += metric.distance(path[i - 1], path[i]);
  return s;
}

Status checkStart(const RobotModel& model, Checker& checker, const Eigen::VectorXd& start) {
  if (model.checkConfiguration(start) != Status::kSuccess) return Status::kInvalidStart;
  if (!model.withinLimits(start)) return Status::kInvalidStart;
  if (!checker.stateValid(start)) return Status::kInvalidStart;
  return Status::kSuccess;
}

Status checkGoalConfiguration(const RobotModel& model, Checker& checker, const Eigen::VectorXd& goal) {
  if (model.checkConfiguration(goal) != Status::kSuccess) return Status::kInvalidGoal;
  if (!model.withinLimits(goal)) return Status::kInvalidGoal;
  if (!checker.stateValid(goal)) return Status::kInvalidGoal;
  return Status::kSuccess;
}

void poseErrorNorms(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double& position,
                    double& angle) noexcept {
  const Vector6d e = poseError(a, b);
  position = e.head<3>().norm();
  angle = e.tail<3>().norm();
}

bool withinGoal(const CartesianGoal& goal, const Eigen::Isometry3d& pose) noexcept {
  double p = 0.0, a = 0.0;
  poseErrorNorms(pose, goal.world_T_goal, p, a);
  return p <= goal.position_tolerance && a <= goal.orientation_tolerance;
}

Status checkReach(const RobotModel& model, const CartesianGoal& goal) {
  Eigen::Vector3d anchor;
  double bound = 0.0;
  if (!reachBound(model, goalLink(model, goal), goal.link_T_frame, anchor, bound)) return Status::kInvalidGoal;
  if (!std::isfinite(bound)) return Status::kSuccess;
  const double d = (goal.world_T_goal.translation() - anchor).norm();
  return d > bound + goal.position_tolerance ? Status::kNoSolution : Status::kSuccess;
}

IkOptions ikOptionsForGoal(const IkOptions& base, const RobotModel& model, const CartesianGoal& goal) {
  IkOptions o = base;
  o.link = goalLink(model, goal);
  o.link_T_frame = goal.link_T_frame;
  o.position_tolerance = 0.5 * goal.position_tolerance / std::sqrt(3.0);
  o.orientation_tolerance = 0.5 * goal.orientation_tolerance / std::sqrt(3.0);
  return o;
}

}  // namespace detail
}  // namespace safemanip
