#pragma once
/// @file
/// Time parameterization of a path under joint velocity and acceleration limits: the
/// synchronized baseline and the paper's interleaving of joint motions (Frese, Zube and Frey,
/// Sec. "Path smoothing": "For each path segment, the joint requiring the longest motion time
/// is identified ... Then it is attempted to shift part of the joint motion to the adjacent
/// path segments if this reduces the required motion time").
///
/// Both produce a core Trajectory whose knots include every switch of every joint's
/// acceleration, so that its cubic Hermite interpolation reproduces the piecewise-quadratic
/// motion exactly: a controller may sample it at any rate (1 kHz) and sees the limits kept.
/// Continuous joints are unwrapped along the trajectory (positions may leave [-pi, pi)).

#include <limits>

#include "safemanip/core/trajectory.hpp"
#include "safemanip/smoothing/path_smoothing.hpp"

namespace safemanip {

/// Options of both parameterizations.
struct TimeParameterizationOptions {
  /// Fraction of every joint's velocity limit (RobotModel::velocityLimits) to use, in (0, 1].
  double velocity_scale = 1.0;
  /// Fraction of every joint's acceleration limit to use, in (0, 1].
  double acceleration_scale = 1.0;
  /// Largest time between two trajectory knots [s] (> 0).
  double max_knot_spacing = 0.01;
  /// Interleaved only: the trajectory between two knots leaves their straight chord (which
  /// checkMotion certifies) by at most a * h^2 / 8 per joint (acceleration a, knot spacing h);
  /// knots are placed so that this deviation, weighted with the bubble radii at the knot
  /// (RobotModel::motionBound), stays below this many metres. Keep the validator's clearance at
  /// least this large.
  double chord_tolerance = 2e-4;
  /// Interleaved only: verify the input path (limits, start, goal, every segment) first.
  bool verify_input = true;
  /// Interleaved only: first shift joint motion between adjacent segments (shiftJointMotions)
  /// where that shortens the synchronized time, then interleave on the shifted path.
  bool shift_joint_motions = true;
  /// Interleaved only: sweeps of shiftJointMotions over the path's vertices.
  int shift_sweeps = 3;
  /// Interleaved only: rounds of "verify, then bisect the coupling of every vertex next to a
  /// failed chord"; the best verified trajectory found by then is returned (the synchronized one
  /// if none was verified).
  int max_fallback_rounds = 40;
  /// Interleaved only: also time the path by blended path following (timeBlended) and return
  /// whichever verified trajectory is faster.
  bool blend_vertices = true;
  /// Blended only: bisection steps on each vertex's blend size after the largest was refused
  /// (resolution 2^-steps of the largest).
  int blend_bisection_steps = 6;
};

/// What a parameterization did.
struct TimeParameterizationReport {
  Status status = Status::kSuccess;
  double duration = 0.0;           ///< Execution time [s].
  int knots = 0;                   ///< Trajectory points.
  int motion_checks = 0;           ///< checkMotion calls on chords (and the input check).
  int failed_chords = 0;           ///< Chords refused by checkMotion (then fallen back).
  int fallback_rounds = 0;
  int synchronized_vertices = 0;   ///< Interior vertices where all joints stop together.
  /// Vertices shiftJointMotions moved in the path the returned trajectory follows (0 when the
  /// interleaving of the original path was faster).
  int shifted_vertices = 0;
  /// Synchronized time of the path the returned trajectory follows [s].
  double shifted_synchronized = 0.0;
  int interior_vertices = 0;
  double max_chord_deviation = 0.0;  ///< Largest bound of the curve's distance to a chord [m].
  /// The returned trajectory is the blended path following (timeBlended), not the per-joint
  /// interleaving.
  bool blended = false;
  /// Interior vertices with a blend of nonzero size (of the blended timing, when it was computed).
  int blended_vertices = 0;
  /// Duration of the blended timing [s] (NaN when it was not computed).
  double blended_duration = std::numeric_limits<double>::quiet_NaN();
  /// Duration of the per-joint interleaving [s] (NaN when it was not computed).
  double per_joint_duration = std::numeric_limits<double>::quiet_NaN();
  double seconds = 0.0;            ///< Wall-clock time [s].
};

/// Synchronized baseline: on every segment all joints start and stop together, following the
/// straight segment with the trapezoidal (or triangular) rest-to-rest profile of the limiting
/// joints (the others scaled), so the trajectory stays on the path exactly.
/// @return kSuccess; kInvalidInput for a malformed path (checkPathForm) or options out of range
/// (scales not in (0, 1], spacing not > 0), leaving `out` unchanged.
Status timeSynchronized(const RobotModel& model, const Path& path,
                        const TimeParameterizationOptions& options, Trajectory& out,
                        TimeParameterizationReport* report = nullptr);

/// Execution time of the synchronized baseline [s] (no trajectory built); NaN for bad input.
double synchronizedDuration(const RobotModel& model, const Path& path,
                            const TimeParameterizationOptions& options = {}) noexcept;

/// Options of the joint-motion shift.
struct JointShiftOptions : StepOptions {
  /// Limits the times are computed with.
  TimeParameterizationOptions timing;
  /// Sweeps over the interior vertices; it stops earlier when a sweep moves nothing.
  int max_sweeps = 3;
  /// Candidate values of a vertex's joint tried on its range (the time is pure arithmetic).
  int grid = 64;
  /// Bisection steps on the fraction of a refused shift.
  int bisection_steps = 4;
  /// A shift must save at least this fraction of the two segments' synchronized time.
  double min_relative_gain = 1e-3;
};

/// The paper's shift of joint motion into adjacent segments, as a path change: for each interior
/// vertex q_i and joint j, the value q_i[j] is moved within the range of q_{i-1}[j], q_i[j],
/// q_{i+1}[j] (so no new reversal appears) to where the synchronized time of the two adjacent
/// segments is smallest (the slowest joint of one segment gives part of its motion to the other
/// segment, where it has time to spare). A move is accepted only if both new segments are
/// certified; a refused move is bisected towards the old value (largest certified fraction that
/// still saves time). The synchronized time never grows; the configuration-space length may
/// (this step trades length for time). Deterministic.
SmoothingReport shiftJointMotions(const SmoothingContext& context, Path& path,
                                  const JointShiftOptions& options = {},
                                  const TerminationCondition& termination = TerminationCondition());

/// Interleaved joint motions (unless shift_joint_motions is off, also on a copy of the path
/// changed by shiftJointMotions; the faster verified result is returned): every joint moves through its own sequence of waypoint values
/// with its own fastest rest-to-rest profile per segment and may start a segment as soon as it
/// finished the previous one and every joint has reached the vertex before (so the joints are
/// never more than one segment apart at the start of a move). A joint that keeps its direction
/// through a vertex does not stop there: its moves on both sides are one profile. The slowest
/// joint of a segment thereby shifts part of its motion into the adjacent segments, where
/// faster joints have time to spare. The result is never slower than timeSynchronized.
///
/// The curve leaves the certified segments, so it is verified: every chord between consecutive
/// knots with checkMotion (knot spacing from chord_tolerance). Each interior vertex has a
/// coupling c in [0, 1]: a joint may leave the vertex only when every joint has covered the
/// fraction c of its move on the segment before, and the moves next to the vertex last at least
/// c times the synchronized segment time; c = 1 synchronizes the vertex (all joints stop there
/// together and follow the straight segments between synchronized vertices, which the input
/// check certified). All vertices start free (c = 0); after each verification the coupling of
/// every vertex next to a refused chord is bisected between the largest value known to fail and
/// the smallest known to pass (to 1/32), and the trajectory is rebuilt and verified again. The
/// fastest fully verified trajectory is returned; if none was verified, or coupling made one
/// slower than timeSynchronized, the synchronized trajectory is.
/// With blend_vertices (the default) the path, and the shifted path if the shift moved a
/// vertex, are also timed by timeBlended, and the fastest verified trajectory is returned (TimeParameterizationReport::blended says which;
/// per_joint_duration and blended_duration give both).
/// @return kSuccess; kInvalidInput / kInvalidStart / kInvalidGoal as verifyPath (input not
/// certified) or for options out of range, leaving `out` unchanged.
Status timeInterleaved(const SmoothingContext& context, const Path& path,
                       const TimeParameterizationOptions& options, Trajectory& out,
                       TimeParameterizationReport* report = nullptr);

/// Blended path following: the trajectory moves along the straight segments with one common
/// path speed (time-optimal under the joint velocity and acceleration limits: accelerate,
/// cruise, decelerate) and leaves them only around each interior vertex q_k, in a parabolic
/// blend from q_k - beta_k u_{k-1} to q_k + beta_k u_k (u: unit segment directions in joint
/// space, beta_k: the blend size [rad and m, joint-space Euclidean], at most half the shorter
/// adjacent segment). In the blend every joint accelerates constantly, so the curve is the
/// quadratic Bezier with control points q_k - beta_k u_{k-1}, q_k, q_k + beta_k u_k and passes
/// the vertex at the distance beta_k |u_k - u_{k-1}| / 4; the corner speed s_k (path speed at
/// both ends of the blend) is the largest with s_k^2 |u_k[j] - u_{k-1}[j]| / (2 beta_k) <= a_j
/// and s_k within both segments' speed limits, lowered where a straight part between blends
/// cannot brake or accelerate enough. Each vertex's blend size is bisected on its own: the
/// largest size is tried first, and a blend is accepted when checkMotion certifies every chord
/// of its curve (chord deviation weighted with the bubble radii at most chord_tolerance);
/// a refused one is halved towards 0 blend_bisection_steps times (0: all joints stop at the
/// vertex). The straight parts lie on the input's certified segments. The result is never
/// slower than timeSynchronized (with every blend size 0 it is the synchronized trajectory).
/// @return as timeInterleaved.
Status timeBlended(const SmoothingContext& context, const Path& path,
                   const TimeParameterizationOptions& options, Trajectory& out,
                   TimeParameterizationReport* report = nullptr);

}  // namespace safemanip
