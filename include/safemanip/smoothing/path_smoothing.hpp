#pragma once
/// @file
/// Path smoothing (Frese, Zube and Frey, Sec. "Path smoothing"): composable steps that shorten a
/// geometric path and remove purposeless joint motion while keeping every segment certified
/// collision-free by MotionValidator::checkMotion.
///
/// Every step takes a path whose segments are certified (it verifies that first unless told the
/// caller already did), changes it only by segments that checkMotion certified valid, and
/// returns a SmoothingReport. By the triangle inequality no step makes the configuration-space
/// length (RobotModel::distance summed over segments) grow.
///
/// Status of every step (SmoothingReport::status):
/// - kSuccess: done (possibly without a change);
/// - kTimeout / kStopped: the termination condition ended the step early; the path is valid and
///   holds the improvements made so far;
/// - kInvalidInput: fewer than two waypoints, a waypoint of the wrong size or with NaN or
///   infinite entries, or a segment of the input that checkMotion does not certify (then
///   `first_invalid_segment` names it); the path is left unchanged;
/// - kInvalidStart / kInvalidGoal: the first / last waypoint is outside the limits or in
///   collision (with the validator's clearance); the path is left unchanged.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "safemanip/collision/motion_validator.hpp"
#include "safemanip/core/robot_model.hpp"
#include "safemanip/core/status.hpp"
#include "safemanip/core/trajectory.hpp"

namespace safemanip {

/// Remembered answers of certified segment checks, so that a segment asked about again (by a
/// later pass or a later step) is not checked twice. A segment and its reverse share an entry.
/// Valid for one validator, collision world and attached set only: smoothPath makes one per run
/// unless its context brings one.
struct SegmentCheckCache {
  struct Entry {
    Eigen::VectorXd a, b;
    bool valid = false;
  };
  std::vector<Entry> entries;
  std::size_t capacity = 1024;  ///< The oldest entry is dropped beyond this.
  int hits = 0;                 ///< Answers given from the cache.
};

/// What a smoothing step works with: the robot model, the certified motion checker (its
/// options set the required clearance) and the attached objects (nullptr: the world's).
/// The validator must be for `model`; it is not thread-safe, so neither is a step.
struct SmoothingContext {
  const RobotModel& model;
  MotionValidator& validator;
  const AttachedObjects* attached = nullptr;
  /// Shared answers of earlier checks (nullptr: each step remembers only its own).
  SegmentCheckCache* cache = nullptr;
};

/// What a step changed.
struct SmoothingReport {
  Status status = Status::kSuccess;
  int vertices_removed = 0;
  int vertices_added = 0;
  int vertices_moved = 0;       ///< Waypoints changed in place (joint flattening).
  double length_before = 0.0;   ///< Configuration-space length [rad and m, unweighted].
  double length_after = 0.0;
  int motion_checks = 0;        ///< checkMotion calls (including the input verification).
  double seconds = 0.0;         ///< Wall-clock time of the step [s].
  /// Index i of the first input segment (waypoint i to i + 1) that is not certified, or -1.
  int first_invalid_segment = -1;

  /// Adds the counts and time of `other` (a later step) and takes its final length and status.
  void append(const SmoothingReport& other) noexcept;
};

/// Options every step shares.
struct StepOptions {
  /// Verify the input path (limits, start, goal and every segment) before changing it. A step
  /// that is handed a path it or the pipeline just produced may skip this.
  bool verify_input = true;
};

/// Configuration-space length of a path: the sum of RobotModel::distance over its segments.
double pathLength(const RobotModel& model, const Path& path) noexcept;

/// Checks the form of a path: at least two waypoints, each of the model's size and finite.
/// @return kSuccess or kInvalidInput.
Status checkPathForm(const RobotModel& model, const Path& path) noexcept;

/// Checks a path with the validator: form (checkPathForm), start and goal states, then every
/// segment with checkMotion. `report` (optional) receives the check count and the first invalid
/// segment. @return as described in the file comment.
Status verifyPath(const SmoothingContext& context, const Path& path,
                  SmoothingReport* report = nullptr);

// ---- vertex removal ---------------------------------------------------------------------------

/// Options of the single-vertex removal.
struct VertexRemovalOptions : StepOptions {
  int max_passes = 100;  ///< Sweeps over the path; it stops earlier when a sweep removes nothing.
};

/// Iteratively removes single vertices q_i by connecting q_{i-1} to q_{i+1} directly when that
/// segment is certified (the paper's first vertex-removal strategy).
SmoothingReport removeVertices(const SmoothingContext& context, Path& path,
                               const VertexRemovalOptions& options = {},
                               const TerminationCondition& termination = TerminationCondition());

/// Options of the interval search.
struct IntervalRemovalOptions : StepOptions {};

/// Binary interval search (the paper's second strategy): from each vertex q_i, the largest k
/// with q_i -> q_{i+k} certified is searched by bisection on k (trying the farthest vertex
/// first), and q_{i+1} .. q_{i+k-1} are removed. Validity need not be monotone in k, so the
/// result is the largest k bisection finds, not necessarily the largest k.
SmoothingReport removeIntervals(const SmoothingContext& context, Path& path,
                                const IntervalRemovalOptions& options = {},
                                const TerminationCondition& termination = TerminationCondition());

/// Options of the random shortcuts.
struct RandomShortcutOptions : StepOptions {
  std::uint64_t seed = 1;
  int max_attempts = 200;              ///< Shortcut attempts in all.
  int max_consecutive_failures = 25;   ///< Stop after this many attempts in a row fail.
  /// Also connect points inside segments (as OMPL's shortcutPath does): the two ends are drawn
  /// by arc length, and a shortcut replaces what lies between them by one segment.
  bool inside_segments = false;
  /// A shortcut must shorten the path by at least this much to be tried [rad and m].
  double min_gain = 1e-9;
};

/// Connects random non-adjacent vertex pairs q_i, q_k (k > i + 1), or random points of two
/// different segments, when the connection is certified (the paper's third strategy).
/// Deterministic for a given seed.
SmoothingReport randomShortcuts(const SmoothingContext& context, Path& path,
                                const RandomShortcutOptions& options = {},
                                const TerminationCondition& termination = TerminationCondition());

/// Options of the partial (one-joint) shortcuts.
struct PartialShortcutOptions : StepOptions {
  std::uint64_t seed = 1;
  int max_attempts = 30;               ///< Shortcut attempts in all.
  int max_consecutive_failures = 10;   ///< Stop after this many attempts in a row fail.
  /// A shortcut must shorten the path by at least this much to be tried [rad and m].
  double min_gain = 1e-6;
};

/// Partial shortcuts (Geraerts and Overmars 2007, "Creating high-quality paths for motion
/// planning"): draws two points q_a, q_b of the path by arc length (on different segments) and
/// one joint j, and replaces joint j's motion between them by its straight line from q_a[j] to
/// q_b[j], distributed over the path's vertices in proportion to the motion of the other joints
/// (which minimizes the length of the new piece: sqrt(L^2 + d_j^2) for the other joints' length
/// L), keeping every other joint as it was. The points q_a and q_b become vertices. A change is
/// accepted only if it shortens the path and every new segment is certified. Deterministic for a
/// given seed.
SmoothingReport partialShortcuts(const SmoothingContext& context, Path& path,
                                 const PartialShortcutOptions& options = {},
                                 const TerminationCondition& termination = TerminationCondition());

/// One partial shortcut: joint `joint`'s motion between the points at arc lengths s_a < s_b
/// (configuration-space length from the start) is replaced as described for partialShortcuts,
/// if that shortens the path and every new segment is certified; otherwise the path is left
/// unchanged. kInvalidInput also for a joint index out of range or s_a >= s_b.
SmoothingReport shortcutJoint(const SmoothingContext& context, Path& path, int joint,
                              double s_a, double s_b, const StepOptions& options = {});

// ---- per-joint extremum flattening ------------------------------------------------------------

/// Options of the joint flattening.
struct JointFlatteningOptions : StepOptions {
  int max_passes = 20;
  /// A joint counts as extremal at a vertex only if both of its steps exceed this [rad or m].
  double tolerance = 1e-9;
};

/// For each interior vertex q_i and joint j with a local extremum (q_{i,j} beyond both
/// neighbours' values), sets q_{i,j} to the straight line between q_{i-1,j} and q_{i+1,j} at the
/// vertex's fraction of the path between the neighbours (the length of the other joints'
/// motion), and holds it still at the neighbours' value where they agree. A change is accepted
/// only if both new segments are certified. Each accepted change shortens both segments in
/// joint j and leaves the other joints unchanged, so the length cannot grow.
SmoothingReport flattenJointExtrema(const SmoothingContext& context, Path& path,
                                    const JointFlatteningOptions& options = {},
                                    const TerminationCondition& termination =
                                        TerminationCondition());

/// Number of joint direction reversals of a path: for each joint, the number of sign changes
/// of its steps between waypoints, steps of at most `tolerance` skipped [rad or m].
int countDirectionReversals(const RobotModel& model, const Path& path,
                            double tolerance = 1e-6) noexcept;

// ---- centre-to-centre connections -------------------------------------------------------------

/// Options of the centre connections.
struct CentreConnectionOptions : StepOptions {
  /// Both adjacent segments must be at least this long [rad and m].
  double min_segment_length = 0.2;
  /// Sweeps over the path (each sweep can cut the corners the previous one made: recursion).
  int max_passes = 8;
  /// The step adds no vertex once the path has this many.
  int max_vertices = 1000;
};

/// At a vertex q_i whose adjacent segments are both at least min_segment_length long, connects
/// their midpoints q' and q'' directly when that segment is certified, replacing q_i by q', q''
/// (the paper's Fig. "SmoothingCenterConnection"); repeated on the new corners.
SmoothingReport connectSegmentCentres(const SmoothingContext& context, Path& path,
                                      const CentreConnectionOptions& options = {},
                                      const TerminationCondition& termination =
                                          TerminationCondition());

// ---- the default pipeline ---------------------------------------------------------------------

/// Options of the default pipeline.
struct SmoothingPipelineOptions {
  std::uint64_t seed = 1;
  /// Verify the input path first (limits, start, goal, every segment). A caller whose planner
  /// certified the path with the same validator may skip it.
  bool verify_input = true;
  /// Total time budget [s] (also bounded by the termination condition passed in).
  double time_budget = 1.0;
  bool interval_removal = true;
  bool vertex_removal = true;
  RandomShortcutOptions shortcuts;  ///< max_attempts 0 skips the random shortcuts.
  /// max_attempts 0 skips the partial shortcuts. The pipeline tries 10 per round, stopping
  /// after 5 failures in a row (the step alone defaults to 30 / 10, as the thorough preset).
  PartialShortcutOptions partial = [] {
    PartialShortcutOptions o;
    o.max_attempts = 10;
    o.max_consecutive_failures = 5;
    return o;
  }();
  JointFlatteningOptions flattening;
  bool joint_flattening = true;
  CentreConnectionOptions centres;
  /// Off by default: the connections rarely shorten a path the shortcuts already shortened,
  /// and each added vertex costs certified checks (on the LWR4 a quarter of the pipeline's
  /// time); the blended timing (timeBlended) rounds the corners instead. On in thorough().
  bool centre_connections = false;
  /// Rounds of shortcuts and removal after flattening and centre connections (which create
  /// new shortcut opportunities).
  int rounds = 3;
  /// The rounds end when one shortens the path by less than this fraction of its length
  /// (0: only when a round changes nothing).
  double min_round_gain = 0.01;

  /// The defaults were chosen on eval_smoothing against OMPL's simplifyMax with the same
  /// certified check (medians per path over 30 LWR4 table-and-shelf paths; docs/benchmarks.md
  /// has the figures): rounds of 10 partial shortcuts, repeated while a round still gains 1 %,
  /// without centre connections: length 0.96x at 0.68x simplifyMax's time (84 checks against
  /// its 221), where the earlier default (2 rounds with centre connections) needed 0.79x and
  /// 106 checks for the same length; fewer partial shortcuts (6 per round) are cheaper
  /// (0.56x, 56 checks) but longer (0.98x).
  /// Fewer checks, longer paths: one round, no partial shortcuts.
  static SmoothingPipelineOptions fast();
  /// More partial shortcuts (30 attempts per round, stop after 10 failures in a row), centre
  /// connections, rounds until one changes nothing: shorter, at about twice the time.
  static SmoothingPipelineOptions thorough();
};

/// The default pipeline: verify the input once; interval search; single-vertex removal; then
/// `rounds` times: random shortcuts (seeded from `seed` and the round), partial (one-joint)
/// shortcuts, vertex removal, centre connections (if on), vertex removal, joint flattening (the
/// rounds end early when one gains less than min_round_gain). All steps share one cache of
/// check answers (SmoothingContext::cache, or one made for the run). Deterministic for a given
/// seed as long as the time budget does not end it.
SmoothingReport smoothPath(const SmoothingContext& context, Path& path,
                           const SmoothingPipelineOptions& options = {},
                           const TerminationCondition& termination = TerminationCondition());

}  // namespace safemanip
