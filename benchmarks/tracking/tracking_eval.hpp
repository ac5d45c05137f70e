#pragma once
// The tracking evaluation harness: simulated scenes with ground truth (share/safemanip/scenes/
// tracking_*.yaml), a seed-driven variation of each scene, one run of the simulator feeding the
// same frames to the multi-sensor tracker and to its position-only baseline, and the figures of
// the evaluation (CLEAR MOT, IDF1, HOTA, velocity error, moving / static classification,
// containment of the true future footprints in the predicted areas). Used by eval_tracking and by
// the smoke test tests/tracking/test_tracking_eval.cpp. docs/tracking.md describes the protocol.
//
// Protocol (every choice stated):
// - The truth is every person and trolley (sim::GroundTruth bodies; the reference point is the
//   footprint centre) inside the scene's tracked area. It is evaluated twice: "all" counts every
//   such body; "visible" counts only bodies that a valid return of some sensor hit within the
//   last evaluation period (a laser beam or depth pixel whose ray-cast label is the body and
//   whose reading is a finite range within the sensor's limits); the others are ignored truths.
// - Ignored truths (outside the tracked area; not visible, in the visible mode) and the static
//   scene objects (every object but the floor, as its floor outline: a track's distance to it is
//   its distance to the outline, 0 inside) are handed to MotAccumulator as distractors: a track
//   matched to one of them counts neither as a hit nor as a false positive.
// - Hypotheses are the tracker's confirmed tracks, their state predicted to the evaluation time,
//   inside the tracked area. A match needs a distance below 0.5 m; HOTA uses d_max = 1 m.
// - Evaluation times: every eval_period (0.1 s) from eval_start (0.5 s: the tracker's start-up is
//   not scored) to the end. Several seeds of a scene are scored as one sequence set (ids of
//   different seeds never match), which is how TrackEval combines sequences.
// - Velocity RMSE, moving / static F1 and the prediction figures use the pairs of an optimal
//   assignment (most matches, then least distance, gate 0.5 m) of the counted truths ("all") to
//   the confirmed tracks at each evaluation time. A body is moving if its true speed is at least
//   moving_speed_threshold (0.3 m/s: half the slowest walking speed in the scenes; people and
//   trolleys otherwise stand still or turn on the spot); a track is moving if Track::moving.
// - Prediction: for every pair and every predicted footprint k (time t + k * 0.1 s), the true
//   footprint disc at that time (sim: the disc about the footprint centre that contains the
//   body's floor projection) lies inside the predicted disc if |c_pred - c_true| + r_true <=
//   r_pred; the area ratio is r_pred^2 / r_true^2.
// - Tracks live in the world frame through the drifting base odometry: the harness gives the
//   tracker each sensor's pose as odometry * (true base)^-1 * (true sensor pose), and the
//   robot's kinematics at the odometry's base pose for the self-filter.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "safemanip/core/prediction.hpp"
#include "safemanip/sim/scene.hpp"
#include "safemanip/tracking/metrics.hpp"
#include "safemanip/tracking/obstacle_grid.hpp"
#include "safemanip/tracking/tracker.hpp"

namespace safemanip::eval {

/// A scripted drive of the base along world x: +speed for move_time, standing for stop_time,
/// -speed for move_time, standing for stop_time, repeated (the robot comes back to its start).
struct BaseMotion {
  double speed = 0.0;      ///< [m/s]; 0: the robot stands
  double move_time = 0.0;  ///< [s]
  double stop_time = 0.0;  ///< [s]
  /// Commanded base x velocity at time t [m/s].
  double velocityAt(double t) const noexcept;
};

/// One evaluation scene: the file, how long it runs, where tracks are scored.
struct EvalScene {
  std::string name;  ///< Short name, e.g. "nominal"
  std::string file;  ///< Resource path below share/safemanip, e.g. "scenes/tracking_nominal.yaml"
  double duration = 20.0;                                  ///< Simulated time [s]
  Eigen::Vector2d area_min = Eigen::Vector2d(-4.0, -4.0);  ///< Tracked area, world x-y [m]
  Eigen::Vector2d area_max = Eigen::Vector2d(4.0, 4.0);
  BaseMotion base_motion;
  bool inArea(const Eigen::Vector2d& p) const noexcept {
    return p.x() >= area_min.x() && p.x() <= area_max.x() && p.y() >= area_min.y() &&
           p.y() <= area_max.y();
  }
};

/// The five evaluation scenes: nominal, crowded, crossings, handover, stop_and_go.
const std::vector<EvalScene>& evalScenes();
/// A scene of evalScenes() by name. @throws UnknownNameError listing the names.
const EvalScene& evalScene(const std::string& name);

/// The scene of `seed`: seed 0 is the file as written; other seeds draw (from Rng(seed)) new
/// sensor noise and odometry seeds, shift every person's and trolley's start position by up to
/// +-0.15 m per axis and their start time by up to +0.8 s, and scale every speed by one factor
/// in [0.92, 1.08] (at most 1.6 m/s), so that people on a shared circuit keep their spacing.
sim::Scene variedScene(const sim::Scene& scene, std::uint64_t seed);

/// The static map of a scene for the tracker: every object but the floor as an oriented
/// rectangle (exact for boxes rotated about z; otherwise the bounding rectangle of the floor
/// outline).
std::vector<StaticFootprint> staticFootprints(const sim::Scene& scene);

/// Options of one run.
struct RunOptions {
  double duration = 0.0;      ///< Simulated time [s]; <= 0: the scene's
  double step = 1.0 / 150.0;  ///< Simulator step [s] (divides 1/25 s and 1/30 s)
  double eval_period = 0.1;   ///< [s]
  double eval_start = 0.5;    ///< First evaluation time [s]
  /// Depth cameras render 1 / camera_decimation of the pixels per axis (focal lengths and
  /// principal point scaled; 2, the default: the Kinect's 320 x 240 depth mode, a quarter of the
  /// rendering time); the trackers' depth_stride is divided by the same factor (at least 1), so
  /// that they integrate the same points per frame (stride 4 at 640 x 480 = stride 2 at 320 x 240).
  int camera_decimation = 2;
  TrackerOptions tracker;               ///< The tracker with features (the paper's d_A)
  TrackerOptions baseline;              ///< The position-only baseline (use_features = false)
  double moving_speed_threshold = 0.3;  ///< [m/s]
  MotOptions mot;                       ///< Match threshold 0.5 m, HOTA d_max 1 m
  bool record_picture = false;          ///< Keep what eval pictures draw (tracks' footprints)
  RunOptions() { baseline = tracker.baseline(); }
};

/// A body (person or trolley) at one evaluation time.
struct EvalBody {
  std::string name;
  bool is_person = true;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< [m]
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  ///< [m/s]
  double radius = 0.0;                                 ///< Footprint radius [m]
  bool in_area = false;
  bool visible = false;  ///< Hit by a valid return within the last evaluation period
};

/// A confirmed track at one evaluation time.
struct EvalTrack {
  std::uint64_t id = 0;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< Predicted to the evaluation time [m]
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  ///< [m/s]
  bool moving = false;
  bool in_area = false;
  std::vector<FootprintAt> footprints;  ///< Kept only with RunOptions::record_picture
};

/// One evaluation time.
struct EvalFrame {
  double time = 0.0;                                     ///< [s]
  Eigen::Vector3d robot_pose = Eigen::Vector3d::Zero();  ///< True base x, y [m], yaw [rad]
  std::vector<EvalBody> bodies;                          ///< People, then trolleys, in scene order
  std::vector<EvalTrack> tracks[2];  ///< [0]: tracker with features, [1]: baseline
};

/// Prediction figures for one horizon sample.
struct HorizonFigures {
  double horizon = 0.0;              ///< [s]
  std::int64_t samples = 0;          ///< Matched pairs with a footprint at this horizon
  std::int64_t inside = 0;           ///< ... whose true footprint lies inside the predicted disc
  double area_ratio_sum = 0.0;       ///< Sum of r_pred^2 / r_true^2
  std::vector<float> area_ratios;    ///< Every ratio (for the median)
  /// The same with the tighter area of FootprintAt (body disc + covariance ellipse,
  /// footprintContainsDisc / footprintArea): inside it, and area / (pi r_true^2).
  std::int64_t inside_ellipse = 0;
  std::vector<float> ellipse_area_ratios;
  double coverage() const noexcept;  ///< inside / samples (NaN without samples)
  double meanAreaRatio() const noexcept;
  double medianAreaRatio() const;
  double ellipseCoverage() const noexcept;  ///< inside_ellipse / samples
  double medianEllipseAreaRatio() const;
};

/// One (track, truth) pair at one horizon, kept for the bound of the predicted area
/// (predictionBound).
struct PredictionPair {
  Eigen::Vector2d error = Eigen::Vector2d::Zero();  ///< True footprint centre - predicted [m]
  double true_radius = 0.0;                         ///< [m]
  double body_radius = 0.0;                         ///< The track's body radius [m]
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();  ///< Predicted position covariance [m^2]
  Eigen::Vector2d semi_axes = Eigen::Vector2d::Zero();   ///< The tracker's ellipse [m]
  double orientation = 0.0;                              ///< ... its major axis [rad]
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();    ///< The track's velocity now [m/s]
  /// The error of the constant-velocity oracle: true footprint centre minus (true position now
  /// + true velocity now x horizon) [m]; what no constant-velocity prediction can beat.
  Eigen::Vector2d oracle_error = Eigen::Vector2d::Zero();
};

/// The smallest area of one shape family that contains the true footprints of a given share
/// of the pairs (an oracle: its one parameter is fitted to the pairs afterwards).
struct ShapeBound {
  std::string shape;         ///< What the family is (see predictionBound)
  double parameter = 0.0;    ///< The fitted parameter (slack [m] or k)
  double aspect = 1.0;       ///< Along / across the velocity (velocity-aligned ellipses)
  double coverage = 0.0;     ///< Share of the pairs inside with that parameter
  double median_area_ratio = 0.0;  ///< Median of area / (pi r_true^2) over the pairs
};

/// What bounds the predicted area at one horizon, over pairs: the centre error (median and
/// 95th percentile of |error|), the body radius against the true one, and the smallest shape of
/// each family reaching `share` containment: the disc r_true + s (true radius known, constant
/// slack), the disc r_body + s, the disc r_body + k sqrt(lambda_max) (the tracker's disc with a
/// fitted k), the Minkowski sum of the disc r_body and the k-sigma ellipse of the covariance
/// (fitted k; also with r_true in place of r_body), the tracker's own ellipse with the body
/// radius enlarged by a fitted margin m, and the Minkowski sum of the disc r_body and an ellipse along
/// the track's velocity with constant semi-axes (fitted aspect and size); then the same
/// constant-slack disc and velocity ellipse about the constant-velocity oracle's centre with the
/// true radius (the best any constant-velocity prediction can do with these shapes).
struct PredictionBound {
  std::int64_t pairs = 0;
  double error_median = 0.0, error_p95 = 0.0;  ///< |error| [m]
  double oracle_error_median = 0.0, oracle_error_p95 = 0.0;  ///< |oracle_error| [m]
  double along_p95 = 0.0, across_p95 = 0.0;    ///< |error| along / across the velocity [m]
  double body_minus_true_median = 0.0;         ///< r_body - r_true [m]
  double body_below_true = 0.0;                ///< Share of pairs with r_body < r_true
  /// The tracker's own area (r_body + k_sigma ellipse) and what limits it: its containment,
  /// with r_true in place of r_body, and with the true centre in place of the predicted one.
  double tracker_coverage = 0.0, true_radius_coverage = 0.0, true_centre_coverage = 0.0;
  std::vector<ShapeBound> shapes;
};
PredictionBound predictionBound(const std::vector<PredictionPair>& pairs, double share = 0.95);
/// The bound as text (one line per shape) and as JSON.
std::string toText(const PredictionBound& bound);
std::string toJson(const PredictionBound& bound);

/// What one tracker scored in one run (or, merged, in several).
struct TrackerScore {
  std::int64_t velocity_samples = 0;
  double velocity_sq_error = 0.0;  ///< Sum of |v_track - v_true|^2 [m^2/s^2]
  /// The same pairs scored for an oracle that knows the true velocity one evaluation period
  /// (0.1 s) late: sum of |v_true(t - 0.1 s) - v_true(t)|^2 [m^2/s^2], what a causal estimator
  /// with that lag cannot beat (pairs at the first evaluation time count 0).
  double lagged_truth_sq_error = 0.0;
  double laggedTruthRmse() const noexcept;  ///< [m/s]
  /// The velocity error split by situation: [0] the body was not visible to any sensor in the
  /// last evaluation period (the track coasts or lives on merged blobs), [1] visible and its true
  /// velocity changed by more than 0.3 m/s within the last 0.5 s (starts, stops, turns), [2]
  /// visible and steady. Samples and sums of squared errors [m^2/s^2].
  std::int64_t split_samples[3] = {0, 0, 0};
  double split_sq_error[3] = {0.0, 0.0, 0.0};
  double splitRmse(int i) const noexcept;  ///< [m/s]
  /// The moving / static classification of an oracle that knows the true speed kLagFrames[i]
  /// evaluation periods late (moving if it was >= moving_speed_threshold then): what a causal
  /// classifier with that lag cannot beat. Pairs earlier than the lag are left out.
  static constexpr int kLags = 4;
  static constexpr int kLagFrames[kLags] = {1, 2, 3, 5};
  std::int64_t lag_tp[kLags] = {0, 0, 0, 0}, lag_fp[kLags] = {0, 0, 0, 0},
               lag_fn[kLags] = {0, 0, 0, 0};
  double laggedTruthF1(int i) const noexcept;
  std::int64_t moving_tp = 0, moving_fp = 0, moving_fn = 0, moving_tn = 0;  ///< positive: moving
  std::vector<HorizonFigures> horizons;    ///< k = 0 .. horizon / step
  /// Every pair at horizon 0 ([0]) and at 0.5 s ([1]), for predictionBound.
  std::vector<PredictionPair> bound_pairs[2];
  std::vector<double> laser_ms, depth_ms;  ///< processFrame wall times [ms]
  std::uint64_t tracks_created = 0;
  TrackerStats stats;  ///< The tracker's counters at the end (summed over merged runs)
  double velocityRmse() const noexcept;  ///< [m/s], NaN without samples
  double movingF1() const noexcept;      ///< NaN if undefined
  void merge(const TrackerScore& other);
};

/// Everything one run produced.
struct RunRecord {
  std::string scene;
  std::uint64_t seed = 0;
  double duration = 0.0;      ///< Simulated [s]
  double wall_seconds = 0.0;  ///< Wall time of the run [s]
  std::vector<EvalFrame> frames;
  TrackerScore score[2];  ///< [0]: features, [1]: baseline
  std::int64_t laser_frames = 0, depth_frames = 0;
  /// Floor outlines of the static objects (counter-clockwise) [m], for scoring and pictures.
  std::vector<std::vector<Eigen::Vector2d>> static_outlines;
  std::vector<std::string> static_names;
  /// Floor outlines of the robot's shapes at the end of the run [m], for pictures.
  std::vector<std::vector<Eigen::Vector2d>> robot_outlines;
  EvalScene spec;
};

/// Runs one scene for one seed.
/// @throws FileError / ModelError from loading, InvalidArgumentError for bad options.
RunRecord runScene(const EvalScene& scene, std::uint64_t seed, const RunOptions& options);

/// CLEAR MOT / IDF1 / HOTA of tracker `which` (0 features, 1 baseline) over a set of runs of
/// one scene; `visible_only` selects the visible mode.
MotMetrics scoreRuns(const std::vector<const RunRecord*>& runs, int which, bool visible_only,
                     const MotOptions& options = {});

/// The figures of one scene over its seeds, both trackers.
struct SceneFigures {
  std::string scene;
  int seeds = 0;
  double duration = 0.0;      ///< Per seed [s]
  double wall_seconds = 0.0;  ///< Sum over the seeds [s]
  MotMetrics all[2], visible[2];
  TrackerScore score[2];
  /// MOTA (all) of the worst and the best seed.
  double mota_min[2] = {0.0, 0.0}, mota_max[2] = {0.0, 0.0};
};

/// Scores a scene's runs (all of the same scene).
SceneFigures sceneFigures(const std::vector<RunRecord>& runs, const MotOptions& options = {});

/// The figures as a JSON object (numbers only, NaN as null); the MOT blocks are toJson(MotMetrics).
std::string toJson(const SceneFigures& figures);
/// A table of the figures, both trackers side by side, with the targets.
std::string table(const SceneFigures& figures);

/// One identity switch of a tracker: a body matched to track `old_track` until `last_time`
/// is matched to `new_track` at `time` (the CLEAR MOT matching: correspondences kept while within
/// the match threshold, the rest by optimal assignment), with what the frames say about why.
struct SwitchEvent {
  std::uint64_t seed = 0;
  double time = 0.0;       ///< Evaluation time of the switch [s]
  double last_time = 0.0;  ///< Last time the body was matched to old_track [s]
  std::string body;        ///< The body that changes track
  std::uint64_t old_track = 0, new_track = 0;
  /// Cause, from the frames:
  /// "exchange": the old track is now matched to another body whose previous track is the new
  ///   one (two tracks swapped people: the association preferred the crossed pairs);
  /// "taken": the old track is now matched to another body (it followed the other person);
  /// "drift": the old track is still there but more than the match threshold from the body
  ///   (its prediction ran away: velocity lag or a wrong update), and another track took over;
  /// "occlusion": the old track is gone and the body was not visible to any sensor in some
  ///   evaluation since its last match;
  /// "deleted": the old track is gone although the body stayed visible (its measurements fell
  ///   outside the track's gate, or were given to a new track, until it was deleted).
  std::string cause;
  std::string other_body;  ///< exchange / taken: the body the old track went to
  double old_distance = 0.0;  ///< Body to old track at `time` [m] (NaN if the track is gone)
  double new_distance = 0.0;  ///< Body to new track at `time` [m]
  double nearest_body = 0.0;  ///< Distance to the nearest other body at `time` [m]
  double body_speed = 0.0;    ///< True speed of the body [m/s]
  double track_speed = 0.0;   ///< Speed of the new track [m/s]
};

/// The identity switches of tracker `which` (0 features, 1 baseline) in one run, with their
/// causes. Bodies outside the tracked area and tracks outside it take no part (the static map is
/// not used: the count can differ slightly from scoreRuns' IDSW).
std::vector<SwitchEvent> switchEvents(const RunRecord& run, int which,
                                      const MotOptions& options = {});

/// Distance of a point to a convex polygon (0 inside) [m].
double polygonDistance(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p);

/// An SVG top view over time of a run with a recorded picture: left the ground truth (trails,
/// footprints, velocity arrows, names), right the tracks of the tracker with features (trails in
/// one colour per id, ids, velocity arrows, the predicted discs at 0.5 s and 1 s of the last
/// evaluation time, and at snapshots every `snapshot_period` seconds faintly), static objects,
/// the robot (its shapes at the end, its base path dotted) and the tracked area on both.
/// @throws FileError if the file cannot be written.
void writeTrackSvg(const std::string& path, const RunRecord& run, double snapshot_period = 4.0);
std::string renderTrackSvg(const RunRecord& run, double snapshot_period = 4.0);

}  // namespace safemanip::eval
