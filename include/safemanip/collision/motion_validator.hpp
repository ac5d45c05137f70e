#pragma once
/// @file
/// Certified validity of straight configuration-space motions.
///
/// A segment q(s) = interpolate(q0, q1, s) is split recursively; a piece [a, b] is certified
/// collision-free when, for every link l, c_l(a) + c_l(b) > D_l(a, b), where c_l is the link's
/// clearance (padded distance minus the required margin) at the piece's ends and D_l bounds the
/// path length of every point of the link over the whole piece. (Any point that touched an
/// obstacle inside the piece would have been within D_l of it at one end or the other.) Pairs of
/// robot shapes are certified the same way with their relative motion.
///
/// The bound on the whole piece, not only at its start: the bubble radii r_j(q) of Frese et al.,
/// eq. (1) (RobotModel::bubbleRadii, RobotModel::motionBound) bound the speed of every robot point,
/// |dx/ds| <= v(s) = sum_rot r_j(q(s)) |dq_j| + |dq_trans|, but they change along the piece. A
/// point's distance to joint j's axis changes only through the motion relative to joint j's
/// frame, which is at most v as well, so r_j(s) <= r_j(a) + L(s) with L(s) = integral of v. Hence
/// L' <= A + B L with A = motionBound(r(a), dq) and B = sum_rot |dq_j|, and Groenwall's lemma gives
/// L(1) <= A (e^B - 1) / B. For a link l moved by the joint set S_l:
/// D_l = A_l + B_l A (e^B - 1 - B) / B^2 (A_l, B_l: the sums over S_l only); for a pair of shapes
/// the same with the joints that move one of them but not the other. The bound is evaluated
/// from both ends of the piece and the smaller one is used.

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "safemanip/collision/allowed_collision_matrix.hpp"
#include "safemanip/collision/collision_world.hpp"
#include "safemanip/core/robot_model.hpp"
#include "safemanip/core/status.hpp"

namespace safemanip {

/// Options of the motion validator.
struct MotionValidatorOptions {
  /// Required clearance: a configuration is valid only if every padded robot shape is farther
  /// than this from every obstacle (and, unless `self_clearance` is set, from the robot shapes
  /// it may not touch) [m].
  double clearance = 0.0;
  /// Required clearance between robot shapes that may not touch (the self pairs, attached objects
  /// included) [m]; unset: `clearance`. A planner or smoother that wants room from obstacles only
  /// sets `clearance` and leaves this at the robot's own (smaller) gaps, e.g. 0.
  std::optional<double> self_clearance;
  /// Check self-collision (with the validator's AllowedCollisionMatrix).
  bool check_self = true;
  /// Configurations outside the joint limits are invalid.
  bool check_limits = true;
  /// Which obstacles count (max_distance is chosen by the validator).
  DistanceRequest environment;
  /// Deepest bisection level; a piece 2^-max_depth of the segment long that still cannot be
  /// certified ends the check with kApproximate (not certified, nothing found).
  int max_depth = 30;
  /// At most this many configurations are evaluated per motion (then kApproximate).
  int max_evaluations = 100000;
};

/// Result of a motion check.
struct MotionCheckResult {
  /// True only if the whole segment is certified collision-free (with the required clearance).
  bool valid = false;
  /// The motion is certified valid on [0, certified_until] (fraction of the segment).
  double certified_until = 0.0;
  /// Fraction at which an invalid configuration was found, or NaN if none was.
  double invalid_at = std::numeric_limits<double>::quiet_NaN();
  /// Configurations evaluated (forward kinematics + distances).
  int evaluations = 0;
  /// Smallest clearance (padded distance, environment and self) at the evaluated configurations,
  /// capped at the distance the check needed to look [m].
  double min_clearance = std::numeric_limits<double>::infinity();
};

/// Result of a single-configuration check.
struct StateCheckResult {
  bool valid = false;
  bool within_limits = false;
  double environment_clearance = std::numeric_limits<double>::infinity();  ///< [m], padded
  double self_clearance = std::numeric_limits<double>::infinity();         ///< [m], padded
};

/// Certified straight-line motion checks of one robot against one collision world.
///
/// Holds references to the model and the world: both must outlive it, and the world must not be
/// reconfigured during a check. Not thread-safe (it owns its scratch space); use one per thread.
/// After the first check with a given attached set, checks do not allocate (see CollisionWorld
/// for the one degenerate exception).
class MotionValidator {
 public:
  /// @throws InvalidArgumentError if the options are out of range or `acm` is not for `model`.
  MotionValidator(const RobotModel& model, const CollisionWorld& world,
                  AllowedCollisionMatrix acm, const MotionValidatorOptions& options = {});

  /// Checks the straight segment from q0 to q1 (RobotModel::interpolate) by bisection: a piece
  /// is certified when the clearances at its ends exceed the displacement bound over it, or split
  /// at its midpoint. The levels down to pieces of 1/32 of the segment go breadth-first (a
  /// collision is refuted at the coarsest level that shows it, wherever it lies), the finer ones
  /// depth-first, left to right. `attached == nullptr` uses the world's attached objects.
  /// @return kSuccess when decided (result.valid says how), kApproximate when neither certified
  /// nor refuted within max_depth / max_evaluations (result.valid is false), kInvalidInput for
  /// wrong sizes or non-finite values.
  Status checkMotion(const Eigen::Ref<const Eigen::VectorXd>& q0,
                     const Eigen::Ref<const Eigen::VectorXd>& q1, const AttachedObjects* attached,
                     MotionCheckResult& result) noexcept;

  /// Checks one configuration (limits, environment and self clearance against the margin).
  Status checkState(const Eigen::Ref<const Eigen::VectorXd>& q, const AttachedObjects* attached,
                    StateCheckResult& result) noexcept;

  const MotionValidatorOptions& options() const noexcept { return options_; }
  const AllowedCollisionMatrix& allowedCollisions() const noexcept { return acm_; }

 private:
  struct Node {
    double t = 0.0;
    Eigen::VectorXd q, r, env;
    std::vector<double> self;
    bool invalid = false;
    int refs = 0;
  };
  struct Piece {
    int a = -1, b = -1, depth = 0;
  };

  // Distances and radii of node `n` (kinematics already in kin_), an end of pieces `scale` of
  // the segment long; returns kInvalidInput on failure.
  Status evaluate(Node& n, const AttachedObjects& attached, double scale,
                  MotionCheckResult& result) noexcept;
  // Motion bounds of every link and pair for the step dq_piece from a node with radii r.
  void bounds(const Eigen::VectorXd& r, const Eigen::VectorXd& dq_piece,
              std::vector<double>& link_bound, std::vector<double>& pair_bound) noexcept;
  bool certified(const Node& a, const Node& b) noexcept;
  int allocNode() noexcept;
  void release(int node) noexcept;
  void prepareAttached(const AttachedObjects& attached);

  const RobotModel& model_;
  const CollisionWorld& world_;
  AllowedCollisionMatrix acm_;
  MotionValidatorOptions options_;
  double self_margin_ = 0.0;  // options_.self_clearance, or options_.clearance when unset

  std::vector<std::uint8_t> joint_kind_;  // 0 rotational, 1 planar-base prismatic, 2 prismatic
  std::vector<int> lca_;                  // deepest common ancestor link of every link pair
  std::vector<double> sum_lin_, sum_sq_, sum_rot_;  // per-link sums of the bound's terms
  std::vector<double> pair_caps_;         // per self pair: how far its distance is needed [m]
  std::vector<double> pair_need_;         // per self pair: its motion bound over the segment [m]
  double need_env_ = 0.0;                 // largest link motion bound over the segment [m]
  bool use_pair_caps_ = false;
  KinematicsData kin_;
  CollisionData scratch_;
  RobotDistanceResult distance_;
  std::vector<ShapePairDistance> pairs_;
  std::vector<std::uint8_t> link_has_shape_;
  std::size_t num_pairs_ = 0;
  std::vector<int> pair_link_a_, pair_link_b_;

  Eigen::VectorXd q0_, q1_, dq_, dq_piece_;
  std::vector<double> bound_a_link_, bound_b_link_, bound_a_pair_, bound_b_pair_;
  std::vector<Node> pool_;
  std::vector<int> free_;
  std::vector<Piece> stack_;
  // Breadth-first levels of the coarse pieces (the last one has at most kProbeWidth pieces).
  static constexpr std::size_t kProbeWidth = 16;
  std::vector<Piece> level_, next_;
};

}  // namespace safemanip
