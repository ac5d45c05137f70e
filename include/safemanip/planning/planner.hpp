#pragma once
/// @file
/// Sampling-based path planners to Cartesian goal poses (Frese, Zube and Frey, "Workspace
/// monitoring and planning for safe mobile manipulation", Sec. "Path planning to Cartesian goal
/// poses"): the single-stage Cartesian-goal RRT / RRT* with approach attempts, configuration-space
/// RRT-Connect / RRT*, and the two-stage baseline (IK first, then a configuration-space planner).
///
/// Every planner checks states and motions only through a MotionValidator (checkState and the
/// certified segment check checkMotion), so every returned path is collision-free for the robot's
/// padded geometry along every segment, not only at sampled states. Planners are not thread-safe
/// (they own their scratch space and use the validator's); use one per thread.
///
/// Determinism: with the same options (seed included), inputs and world, a planner makes the same
/// decisions and returns the same path. Only termination depends on time: a deadline that cuts the
/// search at a different iteration (or an optimization_time budget) can change the result. For a
/// reproducible run, bound the work by PlannerOptions::max_iterations and give a generous deadline.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <memory>

#include "safemanip/core/robot_model.hpp"
#include "safemanip/core/status.hpp"
#include "safemanip/core/trajectory.hpp"
#include "safemanip/planning/cartesian.hpp"
#include "safemanip/planning/ik.hpp"

namespace safemanip {

class MotionValidator;

/// A Cartesian goal: the frame `link_T_frame` on `link` shall reach `world_T_goal`.
struct CartesianGoal {
  /// Goal pose of the frame in the model's root frame. The rotation must be orthonormal
  /// (a unit quaternion) within 1e-6.
  Eigen::Isometry3d world_T_goal = Eigen::Isometry3d::Identity();
  /// The link carrying the frame; -1: the model's tipLink().
  int link = -1;
  /// The frame on the link (a tool centre point, a grasp frame).
  Eigen::Isometry3d link_T_frame = Eigen::Isometry3d::Identity();
  /// The path's end must have |p_end - p_goal| <= position_tolerance [m] ...
  double position_tolerance = 1e-3;
  /// ... and an orientation within this angle of the goal's [rad].
  double orientation_tolerance = 1e-2;
};

/// What a planner did.
struct PlannerStatistics {
  long iterations = 0;        ///< Main-loop iterations (samples drawn).
  long state_checks = 0;      ///< MotionValidator::checkState calls.
  long motion_checks = 0;     ///< MotionValidator::checkMotion calls.
  int vertices = 0;           ///< Tree vertices at the end (both trees, if bidirectional).
  int approach_attempts = 0;  ///< Cartesian approach attempts started (CartesianRrt).
  int approach_successes = 0; ///< Approach attempts that reached the goal tolerance.
  int approach_collisions = 0; ///< Approach attempts that ended in a motion found invalid.
  /// Approach attempts whose descent fell behind the line (a joint limit, a singularity).
  int approach_stalls = 0;
  /// Goal configurations rooting the second tree (CartesianRrtOptions::bidirectional).
  int goal_roots = 0;
  int solutions = 0;          ///< Exact solutions found (improvements, for RRT*).
  /// Time from the start of plan() to the first exact solution [s]; NaN if none.
  double time_to_first_solution = std::numeric_limits<double>::quiet_NaN();
  /// Time spent in inverse kinematics before planning (TwoStagePlanner; 0 otherwise) [s].
  double ik_seconds = 0.0;
  /// Inverse-kinematics solves run (TwoStagePlanner).
  int ik_solves = 0;
  double seconds = 0.0;       ///< Total time of plan() [s].
};

/// Result of a plan() call.
struct PlanningResult {
  /// kSuccess: exact solution (path ends within the goal tolerance / at the goal configuration).
  /// kApproximate: only with PlannerOptions::approximate_solutions, when no exact solution was
  ///   found before termination: the path to the tree vertex nearest to the goal (in d_C for
  ///   Cartesian goals, in the configuration metric for configuration goals).
  /// kTimeout / kStopped: terminated without a solution (path empty).
  /// kInvalidStart: the start has the wrong size, is not finite, outside the limits or invalid
  ///   for the validator. kInvalidGoal: NaN or infinite goal, non-orthonormal rotation, bad
  ///   tolerances or link, a goal configuration in collision or outside the limits.
  /// kNoSolution: the goal is provably unreachable (beyond the reach of the kinematic chain),
  ///   or the search space was exhausted (max_iterations reached without a solution).
  /// kInvalidInput: wrong-size inputs other than the start.
  Status status = Status::kNoSolution;
  /// Waypoints from the start to the end, joined by certified straight segments.
  Path path;
  /// Length of the path in the weighted configuration metric [rad] (0 if empty).
  double length = 0.0;
  /// d_C of the path end's frame to the Cartesian goal [m] (configuration-goal modes: the
  /// weighted configuration distance of the end to the goal configuration); inf if no path.
  double goal_distance = std::numeric_limits<double>::infinity();
  PlannerStatistics stats;
};

/// Options shared by every planner.
struct PlannerOptions {
  /// Seed of the planner's random generator (reset at every plan(): same input, same output).
  std::uint64_t seed = 1;
  /// Weighs joint angles against translations (platform, prismatic joints).
  ConfigurationMetric configuration_metric;
  /// Weighs orientation against position in d_C.
  CartesianMetric cartesian_metric;
  /// Largest step of one tree extension in the weighted configuration metric [rad].
  double range = 0.5;
  /// Stop after this many iterations (0: no limit; only the termination condition ends it).
  long max_iterations = 0;
  /// Stop when the tree(s) hold this many vertices (memory bound) [-].
  int max_vertices = 200000;
  /// Return the path to the vertex nearest to the goal with kApproximate when no exact
  /// solution was found (otherwise kTimeout / kStopped / kNoSolution with an empty path).
  bool approximate_solutions = false;
  /// Box from which random configurations are drawn (model joint order); empty: the joint
  /// limits ([-pi, pi) for continuous joints). Use it to keep a mobile base's samples near the
  /// task (the tree may still leave the box through steering toward the goal and approaches).
  Eigen::VectorXd sample_lower, sample_upper;

  /// @throws InvalidArgumentError naming the option and value.
  void validate() const;
};

/// Options of CartesianRrt.
struct CartesianRrtOptions : PlannerOptions {
  /// RRT* (choose-parent and rewiring) instead of plain RRT.
  bool optimize = false;
  /// Fixed-goal-configuration mode: probability of extending toward the goal configuration
  /// [0, 1]. (For Cartesian goals, approach_probability plays this role.)
  double goal_bias = 0.05;
  /// Probability per iteration of an approach attempt from a vertex near the goal [0, 1].
  double approach_probability = 0.3;
  /// The approach starts from one of the this many vertices nearest to the goal in d_C,
  /// chosen at random (the nearest ones are tried first over successive attempts).
  int approach_candidates = 5;
  /// Cartesian step along the approach line, in d_C [m].
  double approach_step = 0.05;
  /// Descent iterations per approach step.
  int approach_iterations = 20;
  /// Weight of the planar base's x and y joints in the approach descent's weighted damped least
  /// squares (IkOptions::joint_weights; 1 for every joint that is not the platform's): above 1
  /// the arm reaches before the platform drives, so that an approach to a goal over a table does
  /// not drive the platform under it. No effect on a model without a planar base.
  double approach_platform_weight = 2.0;
  /// Weight of the planar base's yaw joint in the approach descent: below 1 the platform turns
  /// toward the goal rather than driving sideways under a table (its sensor masts first).
  double approach_platform_yaw_weight = 0.25;
  /// The approach descent's null-space pull (IkOptions::preferred, preferred_gain) toward the
  /// approach's start vertex: the redundant joints keep the posture they start with (the wrist
  /// bends no more than it must). false: no pull (the options in `ik`, if any, apply).
  bool approach_keeps_posture = true;
  /// Lazy certification of an approach chain: the descent first computes the whole chain (one
  /// configuration per approach_step along the Cartesian line), then checkMotion certifies the
  /// straight configuration-space segment from the chain's start to its end; only if that is
  /// refused is the chain certified step by step. An accepted chain adds one vertex (the goal
  /// configuration) instead of one per step. false: every step is certified and becomes a
  /// vertex (the paper's chain). Either way every joined segment is certified; a refused step
  /// ends the chain at its last certified configuration.
  bool lazy_approach_checks = true;
  /// After the first exact solution keep improving (RRT*) for this long [s]; the termination
  /// condition still ends the search first. 0 returns at the first solution.
  double optimization_time = 0.0;
  /// RRT* neighbourhood: the k nearest vertices within the radius r, with
  /// r = rewire_factor * gamma * (log n / n)^(1/d), gamma = 2 (1 + 1/d)^(1/d) (mu / zeta_d)^(1/d)
  /// (Karaman and Frazzoli 2011, Thm. 38) and k = ceil(rewire_factor * e (1 + 1/d) log n) (their
  /// k-nearest variant, as in OMPL's RRTstar), n the number of vertices, d the number of joints,
  /// mu the weighted volume of the sampling box (an upper bound of the free volume) and zeta_d the
  /// volume of the unit d-ball. The k bound keeps the motion checks per insertion O(log n).
  double rewire_factor = 1.1;
  /// RRT* to a Cartesian goal: choose-parent and rewiring start at the first exact solution (the
  /// vertices before it
  /// join the tree as in RRT), so that the neighbourhood's motion checks do not delay the first
  /// solution; optimization_time then improves the path as RRT* does. false: RRT* from the start
  /// (the first solution costs more checks but is usually shorter).
  bool lazy_rewiring = true;
  /// RRT-Connect-style greedy extension (Kuffner and LaValle 2000) for Cartesian goals: a tree
  /// extends toward a sample in certified steps of at most `range` until it reaches it or is
  /// blocked, instead of one step per sample. (The fixed-goal-configuration mode always takes one
  /// step per sample, as plain RRT / RRT* with goal bias.)
  bool greedy_extension = true;
  /// Bidirectional variant (Cartesian goals only): an approach attempt that ends in a collision
  /// (or falls behind the line) continues its descent to the goal pose without collision checks;
  /// if the configuration it reaches is within the goal tolerance and valid, it becomes a root of
  /// a second tree, together with the collision-free end of that approach chain (walked back from
  /// the goal while certified). The second tree grows RRT-Connect-style toward samples and the
  /// first tree's new vertices, and a joined pair grafts the second tree's branch onto the first
  /// tree. The planner stays single-stage in the paper's sense: goal configurations come only
  /// from approach attempts of the tree, with no inverse kinematics step before planning.
  /// false: the paper's single tree.
  bool bidirectional = true;
  /// Options of the approach descent (algorithm, iterations); link, link_T_frame and the
  /// tolerances are taken from the goal.
  IkOptions ik;

  /// @throws InvalidArgumentError naming the option and value.
  void validate() const;
};

/// The single-stage Cartesian-goal RRT / RRT* of Frese et al.: a tree in configuration space
/// whose vertices carry their frame pose and d_C to the goal; approach attempts from vertices
/// near the goal follow the straight Cartesian line (linear position, slerp orientation) to the
/// goal pose in steps of approach_step, each step's configuration found by IkSolver::descend
/// from the previous one under the joint limits and certified by checkMotion. A successful
/// approach adds the chain to the tree and ends within the goal tolerance; a colliding one adds
/// its last valid configuration. Works for any RobotModel, a planar base included.
/// The first iteration is an approach from the start itself. The defaults add five options to
/// the paper's method (each can be turned off): greedy_extension, bidirectional (a second tree
/// rooted at goal configurations that failed approaches reach), lazy_rewiring (RRT* work after
/// the first solution), lazy_approach_checks (an approach chain certified in as few straight
/// segments as the certified check accepts) and approach_platform_weight (a mobile base's
/// approach descent lets the arm reach before the platform drives). On the MotionBenchMaker
/// Panda problems (eval_planning) the first three raised success within 1 s from 23/35 to 34/35
/// and cut the median time to the first solution from 0.22 s to 0.05-0.08 s.
class CartesianRrt {
 public:
  /// Model and validator must outlive the planner.
  /// @throws InvalidArgumentError for invalid options.
  CartesianRrt(const RobotModel& model, MotionValidator& validator,
               const CartesianRrtOptions& options = {});
  ~CartesianRrt();
  CartesianRrt(CartesianRrt&&) noexcept;
  CartesianRrt& operator=(CartesianRrt&&) = delete;
  CartesianRrt(const CartesianRrt&) = delete;
  CartesianRrt& operator=(const CartesianRrt&) = delete;

  /// Plans from `start` to a configuration whose frame is within the goal's tolerances.
  /// `attached == nullptr`: the collision world's attached objects.
  Status plan(const Eigen::VectorXd& start, const CartesianGoal& goal,
              const TerminationCondition& termination, PlanningResult& result,
              const AttachedObjects* attached = nullptr);

  /// Fixed-goal-configuration mode: the same tree (RRT or RRT*) toward `goal_configuration`.
  Status plan(const Eigen::VectorXd& start, const Eigen::VectorXd& goal_configuration,
              const TerminationCondition& termination, PlanningResult& result,
              const AttachedObjects* attached = nullptr);

  const CartesianRrtOptions& options() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Configuration-space planners to a goal configuration.
enum class ConfigurationPlannerAlgorithm : std::uint8_t {
  /// Bidirectional RRT-Connect (Kuffner and LaValle 2000).
  kRrtConnect,
  /// RRT* (Karaman and Frazzoli 2011) with goal bias.
  kRrtStar,
};

/// Options of ConfigurationSpacePlanner.
struct ConfigurationPlannerOptions : PlannerOptions {
  ConfigurationPlannerAlgorithm algorithm = ConfigurationPlannerAlgorithm::kRrtConnect;
  /// RRT*: probability of steering toward the goal configuration [0, 1].
  double goal_bias = 0.05;
  /// RRT*: keep improving for this long after the first solution [s].
  double optimization_time = 0.0;
  /// RRT*: neighbourhood radius factor (see CartesianRrtOptions::rewire_factor).
  double rewire_factor = 1.1;

  /// @throws InvalidArgumentError naming the option and value.
  void validate() const;
};

/// RRT-Connect or RRT* in configuration space from a start to a goal configuration.
class ConfigurationSpacePlanner {
 public:
  /// @throws InvalidArgumentError for invalid options.
  ConfigurationSpacePlanner(const RobotModel& model, MotionValidator& validator,
                            const ConfigurationPlannerOptions& options = {});
  ~ConfigurationSpacePlanner();
  ConfigurationSpacePlanner(ConfigurationSpacePlanner&&) noexcept;
  ConfigurationSpacePlanner& operator=(ConfigurationSpacePlanner&&) = delete;
  ConfigurationSpacePlanner(const ConfigurationSpacePlanner&) = delete;
  ConfigurationSpacePlanner& operator=(const ConfigurationSpacePlanner&) = delete;

  /// Plans from `start` to `goal_configuration` (both validated: kInvalidStart / kInvalidGoal).
  Status plan(const Eigen::VectorXd& start, const Eigen::VectorXd& goal_configuration,
              const TerminationCondition& termination, PlanningResult& result,
              const AttachedObjects* attached = nullptr);

  const ConfigurationPlannerOptions& options() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// How the two-stage planner seeds its inverse kinematics.
enum class IkSeeding : std::uint8_t {
  /// From uniformly random configurations (the paper's two-stage case: the goal configuration
  /// ignores the start).
  kRandom,
  /// From the start configuration first (then random restarts).
  kFromStart,
};

/// Options of TwoStagePlanner.
struct TwoStagePlannerOptions {
  /// The configuration-space planner of the second stage (its seed is the planner's seed).
  ConfigurationPlannerOptions planner;
  IkSeeding seeding = IkSeeding::kRandom;
  /// IK options (algorithm, iterations, per-solve timeout); collision_free is always on, link,
  /// link_T_frame and tolerances come from the goal, the seed from planner.seed, and every solve
  /// is one local descent (max_attempts = 1) from a seed that the planner draws (`seeding`).
  IkOptions ik;
  /// At most this many IK solves (one descent from one seed each) before giving up with
  /// kInvalidGoal (no collision-free goal configuration found); 0: until termination.
  int max_ik_solves = 0;

  /// @throws InvalidArgumentError naming the option and value.
  void validate() const;
};

/// The two-stage baseline: collision-free IK to a goal configuration, then RRT-Connect or RRT*
/// in configuration space. The IK time is reported in stats.ik_seconds and counted in the total.
class TwoStagePlanner {
 public:
  /// @throws InvalidArgumentError for invalid options.
  TwoStagePlanner(const RobotModel& model, MotionValidator& validator,
                  const TwoStagePlannerOptions& options = {});
  ~TwoStagePlanner();
  TwoStagePlanner(TwoStagePlanner&&) noexcept;
  TwoStagePlanner& operator=(TwoStagePlanner&&) = delete;
  TwoStagePlanner(const TwoStagePlanner&) = delete;
  TwoStagePlanner& operator=(const TwoStagePlanner&) = delete;

  Status plan(const Eigen::VectorXd& start, const CartesianGoal& goal,
              const TerminationCondition& termination, PlanningResult& result,
              const AttachedObjects* attached = nullptr);

  const TwoStagePlannerOptions& options() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Checks a Cartesian goal against a model: finite pose, orthonormal rotation (within 1e-6),
/// a valid link, positive finite tolerances.
/// @return kSuccess or kInvalidGoal.
Status checkCartesianGoal(const RobotModel& model, const CartesianGoal& goal) noexcept;

/// A cheap upper bound on how far the goal frame's origin can be from a point fixed in the root
/// frame (`world_anchor`), from the kinematic chain's constant joint-to-joint distances plus the
/// ranges of prismatic joints [m]; inf if a prismatic joint is unbounded. A goal position farther
/// than this (plus its tolerance) from the anchor is unreachable.
/// @return false (and inf) for an invalid link.
bool reachBound(const RobotModel& model, int link, const Eigen::Isometry3d& link_T_frame,
                Eigen::Vector3d& world_anchor, double& bound);

}  // namespace safemanip
