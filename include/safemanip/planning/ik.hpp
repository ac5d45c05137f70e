#pragma once
/// @file
/// Inverse kinematics to a 6-DoF pose under joint limits: damped least squares (Jacobian
/// gradient descent, Frese et al., section "Path planning to Cartesian goal poses") with random
/// restarts, and NLopt's SLSQP as a second solver.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <memory>

#include "safemanip/core/random.hpp"
#include "safemanip/core/robot_model.hpp"
#include "safemanip/core/status.hpp"
#include "safemanip/planning/cartesian.hpp"

namespace safemanip {

class MotionValidator;

/// Which local solver an attempt runs.
enum class IkAlgorithm : std::uint8_t {
  /// Damped least squares steps dq = J^T (J J^T + lambda^2 I)^-1 e on the pose error e
  /// (poseError) with the kWorldAligned frame Jacobian J. The damping adapts in the
  /// Levenberg-Marquardt way: a step is accepted only if it decreases |e|, else lambda grows and
  /// the step is recomputed. Every step is clamped into the joint limits. Allocation-free.
  kDampedLeastSquares,
  /// NLopt's SLSQP minimising 0.5 |W e|^2 with W = I (a metre of position error weighs like a
  /// radian of orientation error; gradient -J^T W^2 e, exact to first order in e) inside the
  /// joint-limit box, stopped at 0.5 min(tolerance)^2, after max_iterations evaluations or at
  /// the deadline, followed by a few damped least squares steps that polish the result to the
  /// tolerances. NLopt allocates inside every optimisation.
  kSlsqp,
};

/// Short name of an algorithm, e.g. "dls".
const char* toString(IkAlgorithm algorithm) noexcept;

/// Options of IkSolver.
struct IkOptions {
  IkAlgorithm algorithm = IkAlgorithm::kDampedLeastSquares;
  /// The link whose frame `link_T_frame` is placed on the target; -1: the model's tipLink().
  int link = -1;
  /// The solved frame in the link's frame (a tool centre point), rigid.
  Eigen::Isometry3d link_T_frame = Eigen::Isometry3d::Identity();
  /// Every component of the position error must be within this (> 0) [m].
  double position_tolerance = 1e-5;
  /// Every component of the rotation-vector error must be within this (> 0) [rad].
  double orientation_tolerance = 1e-5;
  /// Wall-clock budget of one solve, restarts included (> 0; +inf only with max_attempts > 0)
  /// [s].
  double timeout = 0.005;
  /// Iterations (trial steps, accepted or not) of the local solver per attempt before a random
  /// restart (>= 1). An attempt also ends early when it stalls (a joint limit or a local
  /// minimum of |e|).
  int max_iterations = 100;
  /// At most this many attempts (the first from the seed, then random restarts); 0: until the
  /// timeout.
  int max_attempts = 0;
  /// Redundancy resolution: when not empty, every step adds the motion toward this
  /// configuration (model joint order) projected into the null space of the damped Jacobian
  /// (kept only while it does not slow the error's decrease); a converged solution is then moved
  /// along the self-motion manifold toward it (a few null-space moves, each followed by steps
  /// back onto the target, kept only if closer); one more attempt starts from `preferred` itself
  /// (another branch of the inverse, e.g. the elbow flipped, cannot be reached through the null
  /// space) and the solution closer to it in RobotModel::distance is returned; failed attempts
  /// restart around it first.
  Eigen::VectorXd preferred;
  /// Weighted damped least squares: when not empty (one positive weight per joint, model joint
  /// order), every damped least squares step minimises sum_j (w_j dq_j)^2 + lambda^2-damped
  /// error instead of |dq|^2, so that a joint of weight w moves about 1/w^2 as much as it would
  /// otherwise (the null-space pull toward `preferred` is weighted alike). The mobile planners'
  /// approach descent uses it to let the arm reach before the platform drives. Empty: unweighted.
  /// (SLSQP's objective is not weighted; its polishing steps are.)
  Eigen::VectorXd joint_weights;
  /// Gain of the null-space pull toward `preferred` per iteration, in [0, 1]: the fraction of
  /// the configuration difference that one step moves in the null space.
  double preferred_gain = 0.1;
  /// Only collision-free solutions count (needs a MotionValidator in solve()); a solution that
  /// the validator rejects starts the next restart.
  bool collision_free = false;
  /// Seed of the restarts' random generator (reset at every solve: same input, same output).
  std::uint64_t seed = 1;

  /// @throws InvalidArgumentError naming the option and value: tolerances or timeout not
  /// positive, max_iterations < 1, max_attempts < 0, link out of range, link_T_frame not a
  /// finite rigid transform, preferred of the wrong size or not finite, preferred_gain outside
  /// [0, 1].
  void validate(const RobotModel& model) const;
};

/// Result of a solve or a local descent.
struct IkResult {
  Status status = Status::kNoSolution;
  /// The solution (or the best configuration found, for kApproximate / failures). Resized on
  /// the first use; reuse the result to keep solves allocation-free.
  Eigen::VectorXd q;
  /// Pose error of q (see poseError) toward the target: position [m], rotation vector [rad].
  Vector6d error = Vector6d::Constant(std::numeric_limits<double>::infinity());
  int iterations = 0;  ///< Local solver iterations over all attempts.
  int attempts = 0;    ///< Attempts started (1 + restarts).
  double seconds = 0.0;  ///< Wall-clock time of the call [s].
};

/// Inverse kinematics of one frame of one robot. Owns its scratch space: not thread-safe, use
/// one per thread. The model must outlive the solver. Damped least squares solves do not
/// allocate after construction (given a result whose q is sized); SLSQP allocates inside NLopt.
class IkSolver {
 public:
  /// @throws InvalidArgumentError for invalid options (IkOptions::validate).
  IkSolver(const RobotModel& model, const IkOptions& options = {});
  ~IkSolver();
  IkSolver(IkSolver&&) noexcept;
  IkSolver& operator=(IkSolver&&) = delete;
  IkSolver(const IkSolver&) = delete;
  IkSolver& operator=(const IkSolver&) = delete;

  /// Solves for a configuration within the joint limits that puts the frame on `world_T_target`
  /// (root frame) within the tolerances: one attempt from `seed` (clamped into the limits), then
  /// random restarts (uniform within the limits; around `preferred` first when set; a planar
  /// base is moved under the target) until the timeout or max_attempts. With
  /// options.collision_free, `validator` must be given and only configurations it reports valid
  /// (MotionValidator::checkState with `attached`) count.
  /// @return kSuccess; kTimeout (deadline first) or kNoSolution (max_attempts used up),
  /// result.q then holds the configuration of least error found; kInvalidGoal for a non-finite
  /// target or one whose rotation is not orthonormal with determinant 1; kInvalidInput for a
  /// wrong-size or non-finite seed, or collision_free without a validator.
  Status solve(const Eigen::Isometry3d& world_T_target, const Eigen::Ref<const Eigen::VectorXd>& seed,
               IkResult& result, MotionValidator* validator = nullptr,
               const AttachedObjects* attached = nullptr) noexcept;

  /// A local damped least squares descent from q toward the target (whatever
  /// options.algorithm), without restarts, without collision checks and without a deadline: at
  /// most `max_iterations` trial steps, each clamped into the joint limits, with the null-space
  /// pull toward `preferred` when set. The planners' approach attempts use it to follow a
  /// Cartesian line. q is updated in place (clamped into the limits even if no step succeeds).
  /// @return kSuccess if within tolerance, kApproximate if the error decreased but is not yet
  /// within tolerance, kNoSolution if no step decreased it, kInvalidInput (wrong size,
  /// non-finite q or max_iterations < 0) / kInvalidGoal (as in solve) with q unchanged.
  Status descend(const Eigen::Isometry3d& world_T_target, Eigen::Ref<Eigen::VectorXd> q,
                 int max_iterations, IkResult& result) noexcept;

  /// Replaces options().preferred (redundancy resolution target) without reconstructing the
  /// solver, e.g. per approach attempt; an empty vector (size 0) turns the pull off. Does not
  /// allocate once the preferred configuration has been set to the model's size before.
  /// @return kInvalidInput (nothing changed) for a wrong size or non-finite entries.
  Status setPreferred(const Eigen::Ref<const Eigen::VectorXd>& preferred) noexcept;

  /// Pose of the solver's frame at q (forward kinematics), for callers that need f(q).
  /// @return kInvalidInput for a wrong-size or non-finite q (world_T_frame unchanged).
  Status framePose(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Isometry3d& world_T_frame) noexcept;

  /// True if every component of `error` is within the tolerances (false for NaN).
  bool withinTolerance(const Vector6d& error) const noexcept;

  const IkOptions& options() const noexcept;
  const RobotModel& model() const noexcept;
  /// The link index of the solved frame (options.link resolved).
  int link() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace safemanip
