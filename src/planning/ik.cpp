#include "safemanip/planning/ik.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlopt.hpp>
#include <vector>

#include "safemanip/collision/motion_validator.hpp"
#include "safemanip/core/error.hpp"

namespace safemanip {

namespace {

using Clock = std::chrono::steady_clock;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

// Damping schedule of the Levenberg-Marquardt style descent, as lambda^2 in the units of
// J J^T (m^2 for the position rows, 1 for the orientation rows). An accepted step lowers it, a
// rejected one raises it; beyond kLambdaSqMax the attempt is stuck (no direction decreases |e|).
constexpr double kLambdaSqStart = 1e-3;
constexpr double kLambdaSqMin = 1e-12;
constexpr double kLambdaSqMax = 1e3;
constexpr double kLambdaSqDown = 0.2;
constexpr double kLambdaSqUp = 10.0;
// Largest change of one joint in one step [rad or m]: keeps a step inside the region where the
// linearisation means something; the whole step is scaled, so its direction is kept.
constexpr double kMaxJointStep = 0.5;
// An iteration whose squared error is not below kStallRatio times the previous one is poor;
// kStallIterations poor iterations in a row end the attempt (a limit or a local minimum).
constexpr double kStallRatio = 0.75;
constexpr int kStallIterations = 4;
// Restarts drawn around `preferred` before the uniform ones, with a standard deviation of
// kPreferredSigma times the restart's number [rad or m].
constexpr int kPreferredRestarts = 3;
constexpr double kPreferredSigma = 0.2;
// Redundancy resolution after convergence: at most kRefineRounds null-space moves toward
// `preferred`, each followed by at most kRefineIterations steps back onto the target.
constexpr int kRefineRounds = 20;
constexpr int kRefineIterations = 10;
// Damped least squares steps that polish an SLSQP result to the tolerances.
constexpr int kPolishIterations = 20;
// A rotation is accepted as orthonormal when |R^T R - I| and |det R - 1| are below this.
constexpr double kOrthonormalTolerance = 1e-6;

bool isRigid(const Eigen::Isometry3d& T) noexcept {
  if (!T.matrix().allFinite()) return false;
  const Eigen::Matrix3d R = T.linear();
  const double orth = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  return orth < kOrthonormalTolerance && std::abs(R.determinant() - 1.0) < kOrthonormalTolerance;
}

enum class LocalEnd : std::uint8_t { kConverged, kStalled, kIterations, kTimeout };

}  // namespace

const char* toString(IkAlgorithm algorithm) noexcept {
  switch (algorithm) {
    case IkAlgorithm::kDampedLeastSquares: return "dls";
    case IkAlgorithm::kSlsqp: return "slsqp";
  }
  return "unknown";
}

void IkOptions::validate(const RobotModel& model) const {
  SAFEMANIP_CHECK(algorithm == IkAlgorithm::kDampedLeastSquares || algorithm == IkAlgorithm::kSlsqp,
                  InvalidArgumentError, "IkOptions::algorithm: unknown value ",
                  static_cast<int>(algorithm));
  SAFEMANIP_CHECK(link >= -1 && link < model.numLinks(), InvalidArgumentError,
                  "IkOptions::link: index ", link, " is out of range for model '", model.name(),
                  "' with ", model.numLinks(), " links (-1: the tip link)");
  SAFEMANIP_CHECK(isRigid(link_T_frame), InvalidArgumentError,
                  "IkOptions::link_T_frame: not a finite rigid transform:\n", link_T_frame.matrix());
  SAFEMANIP_CHECK(std::isfinite(position_tolerance) && position_tolerance > 0.0, InvalidArgumentError,
                  "IkOptions::position_tolerance must be finite and > 0 m, got ", position_tolerance);
  SAFEMANIP_CHECK(std::isfinite(orientation_tolerance) && orientation_tolerance > 0.0,
                  InvalidArgumentError,
                  "IkOptions::orientation_tolerance must be finite and > 0 rad, got ",
                  orientation_tolerance);
  SAFEMANIP_CHECK(timeout > 0.0 && !std::isnan(timeout), InvalidArgumentError,
                  "IkOptions::timeout must be > 0 s, got ", timeout);
  SAFEMANIP_CHECK(std::isfinite(timeout) || max_attempts > 0, InvalidArgumentError,
                  "IkOptions::timeout may be infinite only with max_attempts > 0, got timeout ",
                  timeout, " and max_attempts ", max_attempts);
  SAFEMANIP_CHECK(max_iterations >= 1, InvalidArgumentError,
                  "IkOptions::max_iterations must be >= 1, got ", max_iterations);
  SAFEMANIP_CHECK(max_attempts >= 0, InvalidArgumentError,
                  "IkOptions::max_attempts must be >= 0 (0: until the timeout), got ", max_attempts);
  SAFEMANIP_CHECK(preferred.size() == 0 || preferred.size() == model.numJoints(), InvalidArgumentError,
                  "IkOptions::preferred has ", preferred.size(), " entries, model '", model.name(),
                  "' has ", model.numJoints(), " joints (or leave it empty)");
  for (Eigen::Index j = 0; j < preferred.size(); ++j) {
    SAFEMANIP_CHECK(std::isfinite(preferred[j]), InvalidArgumentError, "IkOptions::preferred[", j,
                    "] (joint '", model.joints()[static_cast<std::size_t>(j)].name,
                    "') is not finite: ", preferred[j]);
  }
  SAFEMANIP_CHECK(joint_weights.size() == 0 || joint_weights.size() == model.numJoints(),
                  InvalidArgumentError, "IkOptions::joint_weights has ", joint_weights.size(),
                  " entries, model '", model.name(), "' has ", model.numJoints(), " joints");
  for (Eigen::Index j = 0; j < joint_weights.size(); ++j) {
    SAFEMANIP_CHECK(std::isfinite(joint_weights[j]) && joint_weights[j] > 0.0, InvalidArgumentError,
                    "IkOptions::joint_weights[", j, "] must be positive and finite, got ",
                    joint_weights[j]);
  }
  SAFEMANIP_CHECK(preferred_gain >= 0.0 && preferred_gain <= 1.0, InvalidArgumentError,
                  "IkOptions::preferred_gain must be in [0, 1], got ", preferred_gain);
}

struct IkSolver::Impl {
  Impl(const RobotModel& m, const IkOptions& o)
      : model(m),
        options(o),
        link(o.link < 0 ? m.tipLink() : o.link),
        n(m.numJoints()),
        data(m.makeData()),
        J(6, m.numJoints()),
        q(m.numJoints()),
        q_trial(m.numJoints()),
        q_best(m.numJoints()),
        q_save(m.numJoints()),
        dq(m.numJoints()),
        z(m.numJoints()),
        x(static_cast<std::size_t>(m.numJoints())),
        opt(nlopt::LD_SLSQP, static_cast<unsigned>(m.numJoints())) {
    has_preferred = options.preferred.size() == n && options.preferred_gain > 0.0;
    has_weights = options.joint_weights.size() == n;
    if (has_weights) inv_weights = options.joint_weights.cwiseInverse();
    lower = m.lowerLimits();
    upper = m.upperLimits();
    for (int j = 0; j < n; ++j) {
      const JointInfo& info = m.joints()[static_cast<std::size_t>(j)];
      if (info.planar_base && info.type == JointType::kPrismatic) planar_prismatic.push_back(j);
    }
    std::vector<double> lb(static_cast<std::size_t>(n)), ub(static_cast<std::size_t>(n));
    for (int j = 0; j < n; ++j) {
      lb[static_cast<std::size_t>(j)] = std::isfinite(lower[j]) ? lower[j] : -HUGE_VAL;
      ub[static_cast<std::size_t>(j)] = std::isfinite(upper[j]) ? upper[j] : HUGE_VAL;
    }
    opt.set_lower_bounds(lb);
    opt.set_upper_bounds(ub);
    opt.set_min_objective(&Impl::slsqpObjective, this);
    const double tol = std::min(options.position_tolerance, options.orientation_tolerance);
    // 0.5 |e|^2 <= 0.5 tol^2 puts every component within tol; DLS polishing finishes the rest.
    opt.set_stopval(0.5 * tol * tol);
    opt.set_xtol_abs(1e-12);
    opt.set_ftol_abs(1e-16);
  }

  // Forward kinematics and pose error at qq into data / err; false for invalid input.
  bool evaluate(const Eigen::VectorXd& qq, Vector6d& err) noexcept {
    if (model.forwardKinematics(qq, data) != Status::kSuccess) return false;
    err = poseError(model.framePose(data, link, options.link_T_frame), target);
    return err.allFinite();
  }

  bool within(const Vector6d& err) const noexcept {
    for (int i = 0; i < 6; ++i) {
      const double tol = i < 3 ? options.position_tolerance : options.orientation_tolerance;
      if (!(std::abs(err[i]) <= tol)) return false;  // NaN fails too
    }
    return true;
  }

  // Damped least squares from q (e and cost hold its error): at most max_iter trial steps.
  // `any_accepted` tells whether a step decreased the error.
  LocalEnd runDls(int max_iter, bool check_deadline, int& iterations, bool& any_accepted) noexcept {
    any_accepted = false;
    double lambda_sq = kLambdaSqStart;
    bool need_jacobian = true;
    int poor = 0;
    for (int it = 0;; ++it) {
      if (within(e)) return LocalEnd::kConverged;
      if (it >= max_iter) return LocalEnd::kIterations;
      if (check_deadline && Clock::now() >= deadline) return LocalEnd::kTimeout;
      if (need_jacobian) {
        // data holds the kinematics of q: the last evaluation was of q itself.
        model.frameJacobian(data, link, options.link_T_frame, ReferenceFrame::kWorldAligned, J);
        // Weighted: the descent runs in the coordinates u = W dq, whose Jacobian is J W^-1.
        if (has_weights) J.array().rowwise() *= inv_weights.transpose().array();
        JJt.noalias() = J * J.transpose();
        if (has_preferred) {
          model.difference(q, options.preferred, z);
          z *= options.preferred_gain;
          if (has_weights) z.array() *= options.joint_weights.array();
          Jz.noalias() = J * z;
        }
        need_jacobian = false;
      }
      Matrix6d A = JJt;
      A.diagonal().array() += lambda_sq;
      llt.compute(A);
      const Vector6d y = llt.solve(e);
      dq.noalias() = J.transpose() * y;
      if (has_preferred && pull_active) {
        // (I - J^+ J) z with the damped pseudo-inverse J^+ = J^T (J J^T + lambda^2 I)^-1.
        const Vector6d yz = llt.solve(Jz);
        dq += z;
        dq.noalias() -= J.transpose() * yz;
      }
      if (has_weights) dq.array() *= inv_weights.array();
      const double largest = dq.cwiseAbs().maxCoeff();
      if (largest > kMaxJointStep) dq *= kMaxJointStep / largest;
      q_trial = q + dq;
      model.clamp(q_trial);
      ++iterations;
      Vector6d e_trial;
      const bool ok = evaluate(q_trial, e_trial);
      const double cost_trial = ok ? e_trial.squaredNorm() : HUGE_VAL;
      if (cost_trial < cost) {
        poor = cost_trial > kStallRatio * cost ? poor + 1 : 0;
        q.swap(q_trial);
        e = e_trial;
        cost = cost_trial;
        lambda_sq = std::max(lambda_sq * kLambdaSqDown, kLambdaSqMin);
        need_jacobian = true;
        any_accepted = true;
      } else {
        ++poor;
        if (has_preferred && pull_active) {
          // The null-space pull's curvature outweighs the decrease near the solution: drop it
          // for this attempt and retry with the same damping.
          pull_active = false;
        } else {
          lambda_sq *= kLambdaSqUp;
          if (lambda_sq > kLambdaSqMax) {
            evaluate(q, e);  // data back to q
            return LocalEnd::kStalled;
          }
        }
        // data now holds q_trial; q's Jacobian is cached, so only a new evaluation of q is
        // needed when the next step is accepted.
      }
      if (poor >= kStallIterations) {
        evaluate(q, e);
        return LocalEnd::kStalled;
      }
    }
  }

  // Moves a converged q along the null space of J toward `preferred` while it stays on the
  // target (each move is followed by a few steps back onto it and kept only if it ends within
  // tolerance and closer to `preferred`), so the solution approaches the local minimum of the
  // distance to `preferred` on the self-motion manifold. data holds q's kinematics on entry
  // and exit.
  void refinePreferred(int& iterations, bool check_deadline) noexcept {
    const bool pull_before = pull_active;
    pull_active = false;
    double alpha = 1.0;
    for (int round = 0; round < kRefineRounds; ++round) {
      if (check_deadline && Clock::now() >= deadline) break;
      model.frameJacobian(data, link, options.link_T_frame, ReferenceFrame::kWorldAligned, J);
      Matrix6d A = J * J.transpose();
      A.diagonal().array() += 1e-8;
      llt.compute(A);
      model.difference(q, options.preferred, z);
      const double dist = z.norm();
      Jz.noalias() = J * z;
      const Vector6d y = llt.solve(Jz);
      dq = z;
      dq.noalias() -= J.transpose() * y;
      if (dq.norm() < 1e-6) break;  // at a stationary point of the distance on the manifold
      const double largest = dq.cwiseAbs().maxCoeff();
      if (largest > kMaxJointStep) dq *= kMaxJointStep / largest;
      q_save = q;
      e_save = e;
      const double cost_save = cost;
      q += alpha * dq;
      model.clamp(q);
      bool any = false;
      LocalEnd end = LocalEnd::kStalled;
      if (evaluate(q, e)) {
        cost = e.squaredNorm();
        end = runDls(kRefineIterations, check_deadline, iterations, any);
      }
      model.difference(q, options.preferred, z);
      if (end == LocalEnd::kConverged && z.norm() < dist) {
        alpha = std::min(1.0, 2.0 * alpha);
        continue;
      }
      q.swap(q_save);
      e = e_save;
      cost = cost_save;
      evaluate(q, e);
      alpha *= 0.5;
      if (alpha < 0.05) break;
    }
    pull_active = pull_before;
  }

  static double slsqpObjective(unsigned nn, const double* xx, double* grad, void* self) {
    Impl& s = *static_cast<Impl*>(self);
    s.q_trial = Eigen::Map<const Eigen::VectorXd>(xx, static_cast<Eigen::Index>(nn));
    Vector6d err;
    if (!s.evaluate(s.q_trial, err)) return HUGE_VAL;
    if (grad != nullptr) {
      s.model.frameJacobian(s.data, s.link, s.options.link_T_frame, ReferenceFrame::kWorldAligned,
                            s.J);
      Eigen::Map<Eigen::VectorXd>(grad, static_cast<Eigen::Index>(nn)).noalias() =
          -(s.J.transpose() * err);
    }
    return 0.5 * err.squaredNorm();
  }

  // SLSQP from q, then DLS polishing; leaves q, e, cost at the result.
  LocalEnd runSlsqp(int& iterations) noexcept {
    const double remaining = std::chrono::duration<double>(deadline - Clock::now()).count();
    if (!(remaining > 0.0)) return LocalEnd::kTimeout;
    for (int j = 0; j < n; ++j) x[static_cast<std::size_t>(j)] = q[j];
    double f = 0.0;
    try {
      opt.set_maxeval(options.max_iterations);
      opt.set_maxtime(std::isfinite(remaining) ? remaining : 0.0);
      opt.optimize(x, f);
    } catch (...) {
      // Round-off limits and forced stops leave the last iterate in x; other failures too.
    }
    iterations += std::max(0, opt.get_numevals());
    for (int j = 0; j < n; ++j) q_trial[j] = x[static_cast<std::size_t>(j)];
    model.clamp(q_trial);
    Vector6d e_trial;
    if (evaluate(q_trial, e_trial) && e_trial.squaredNorm() < cost) {
      q = q_trial;
      e = e_trial;
      cost = e_trial.squaredNorm();
    } else {
      evaluate(q, e);
    }
    bool any = false;
    return runDls(kPolishIterations, true, iterations, any);
  }

  void sampleRestart(int attempt) noexcept {
    if (has_preferred && attempt <= kPreferredRestarts) {
      const double sigma = kPreferredSigma * attempt;
      for (int j = 0; j < n; ++j) q[j] = options.preferred[j] + sigma * rng.normal();
      model.clamp(q);
      return;
    }
    model.sampleUniform(rng, q);
    if (planar_prismatic.empty()) return;
    // A uniform platform position within its limits is almost never within reach: move the
    // platform so that the frame's origin is above the target (x, y axes are orthonormal).
    if (model.forwardKinematics(q, data) != Status::kSuccess) return;
    const Eigen::Vector3d dp =
        target.translation() - model.framePose(data, link, options.link_T_frame).translation();
    for (const int j : planar_prismatic) {
      q[j] += data.joint_axis[static_cast<std::size_t>(j)].dot(dp);
    }
    model.clamp(q);
  }

  const RobotModel& model;
  IkOptions options;
  int link;
  int n;
  bool has_preferred = false;
  bool has_weights = false;
  Eigen::VectorXd inv_weights;
  bool pull_active = false;
  KinematicsData data;
  Matrix6Xd J;
  Matrix6d JJt;
  Vector6d Jz;
  Eigen::LLT<Matrix6d> llt;
  Eigen::VectorXd lower, upper;
  std::vector<int> planar_prismatic;
  Eigen::VectorXd q, q_trial, q_best, q_save, dq, z;
  Vector6d e, e_best, e_save;
  double cost = HUGE_VAL;
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  Clock::time_point deadline;
  Rng rng;
  std::vector<double> x;
  nlopt::opt opt;
};

IkSolver::IkSolver(const RobotModel& model, const IkOptions& options) {
  options.validate(model);
  impl_ = std::make_unique<Impl>(model, options);
}

IkSolver::~IkSolver() = default;
IkSolver::IkSolver(IkSolver&&) noexcept = default;

const IkOptions& IkSolver::options() const noexcept { return impl_->options; }
const RobotModel& IkSolver::model() const noexcept { return impl_->model; }
int IkSolver::link() const noexcept { return impl_->link; }

bool IkSolver::withinTolerance(const Vector6d& error) const noexcept { return impl_->within(error); }

Status IkSolver::framePose(const Eigen::Ref<const Eigen::VectorXd>& q,
                           Eigen::Isometry3d& world_T_frame) noexcept {
  Impl& s = *impl_;
  if (s.model.forwardKinematics(q, s.data) != Status::kSuccess) return Status::kInvalidInput;
  world_T_frame = s.model.framePose(s.data, s.link, s.options.link_T_frame);
  return Status::kSuccess;
}

Status IkSolver::setPreferred(const Eigen::Ref<const Eigen::VectorXd>& preferred) noexcept {
  Impl& s = *impl_;
  if (preferred.size() == 0) {
    s.has_preferred = false;
    s.options.preferred.resize(0);
    return Status::kSuccess;
  }
  if (preferred.size() != s.n || !preferred.allFinite()) return Status::kInvalidInput;
  s.options.preferred = preferred;
  s.has_preferred = s.options.preferred_gain > 0.0;
  return Status::kSuccess;
}

Status IkSolver::descend(const Eigen::Isometry3d& world_T_target, Eigen::Ref<Eigen::VectorXd> q,
                         int max_iterations, IkResult& result) noexcept {
  const Clock::time_point t0 = Clock::now();
  Impl& s = *impl_;
  if (!isRigid(world_T_target)) return result.status = Status::kInvalidGoal;
  if (q.size() != s.n || !q.allFinite() || max_iterations < 0) {
    return result.status = Status::kInvalidInput;
  }
  s.target = world_T_target;
  s.q = q;
  s.model.clamp(s.q);
  if (!s.evaluate(s.q, s.e)) return result.status = Status::kInvalidInput;
  s.cost = s.e.squaredNorm();
  s.pull_active = s.has_preferred;
  int iterations = 0;
  bool any = false;
  const LocalEnd end = s.runDls(max_iterations, false, iterations, any);
  q = s.q;
  if (result.q.size() != s.n) result.q.resize(s.n);
  result.q = s.q;
  result.error = s.e;
  result.iterations = iterations;
  result.attempts = 1;
  result.status = end == LocalEnd::kConverged ? Status::kSuccess
                  : any                       ? Status::kApproximate
                                              : Status::kNoSolution;
  result.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return result.status;
}

Status IkSolver::solve(const Eigen::Isometry3d& world_T_target,
                       const Eigen::Ref<const Eigen::VectorXd>& seed, IkResult& result,
                       MotionValidator* validator, const AttachedObjects* attached) noexcept {
  const Clock::time_point t0 = Clock::now();
  Impl& s = *impl_;
  if (!isRigid(world_T_target)) return result.status = Status::kInvalidGoal;
  if (seed.size() != s.n || !seed.allFinite() ||
      (s.options.collision_free && validator == nullptr)) {
    return result.status = Status::kInvalidInput;
  }
  s.target = world_T_target;
  s.deadline = std::isfinite(s.options.timeout)
                   ? t0 + std::chrono::duration_cast<Clock::duration>(
                              std::chrono::duration<double>(s.options.timeout))
                   : Clock::time_point::max();
  s.rng.seed(s.options.seed);
  if (result.q.size() != s.n) result.q.resize(s.n);

  double best_cost = HUGE_VAL;
  int iterations = 0;
  int attempt = 0;
  Status status = Status::kNoSolution;
  // With `preferred`, a solution from the seed may lie on another branch of the inverse (the
  // elbow flipped), which the null-space motion cannot leave: one more attempt then starts from
  // `preferred` itself, and the solution closer to it is returned.
  bool have_solution = false;
  bool from_preferred = false;
  double best_distance = HUGE_VAL;
  while (true) {
    if (s.options.max_attempts > 0 && attempt >= s.options.max_attempts) {
      status = have_solution ? Status::kSuccess : Status::kNoSolution;
      break;
    }
    if (attempt > 0 && Clock::now() >= s.deadline) {
      status = have_solution ? Status::kSuccess : Status::kTimeout;
      break;
    }
    if (attempt == 0) {
      s.q = seed;
      s.model.clamp(s.q);
    } else if (from_preferred) {
      s.q = s.options.preferred;
      s.model.clamp(s.q);
    } else {
      s.sampleRestart(attempt);
    }
    ++attempt;
    if (!s.evaluate(s.q, s.e)) continue;
    s.cost = s.e.squaredNorm();
    s.pull_active = s.has_preferred;
    LocalEnd end;
    if (s.options.algorithm == IkAlgorithm::kSlsqp) {
      end = s.runSlsqp(iterations);
    } else {
      bool any = false;
      end = s.runDls(s.options.max_iterations, true, iterations, any);
    }
    if (end == LocalEnd::kConverged && s.has_preferred) s.refinePreferred(iterations, true);
    bool accepted = end == LocalEnd::kConverged;
    if (accepted && s.options.collision_free) {
      StateCheckResult check;
      accepted = validator->checkState(s.q, attached, check) == Status::kSuccess && check.valid;
    }
    if (accepted) {
      const double distance = s.has_preferred ? s.model.distance(s.q, s.options.preferred) : 0.0;
      if (!have_solution || distance < best_distance) {
        s.q_best = s.q;
        s.e_best = s.e;
        best_cost = s.cost;
        best_distance = distance;
      }
      if (have_solution || !s.has_preferred || distance < 1e-9 || from_preferred) {
        status = Status::kSuccess;
        break;
      }
      have_solution = true;
      from_preferred = true;  // the next attempt starts from `preferred`
      continue;
    }
    if (have_solution) {  // the attempt from `preferred` failed: keep the seed's solution
      status = Status::kSuccess;
      break;
    }
    if (s.cost < best_cost) {
      best_cost = s.cost;
      s.q_best = s.q;
      s.e_best = s.e;
    }
    if (end == LocalEnd::kTimeout) {
      status = Status::kTimeout;
      break;
    }
  }
  if (best_cost < HUGE_VAL) {
    result.q = s.q_best;
    result.error = s.e_best;
  } else {
    result.q = s.q;
    result.error = Vector6d::Constant(std::numeric_limits<double>::infinity());
  }
  result.iterations = iterations;
  result.attempts = attempt;
  result.status = status;
  result.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return status;
}

}  // namespace safemanip
