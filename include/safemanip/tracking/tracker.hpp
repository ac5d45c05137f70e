#pragma once
/// @file
/// Multi-sensor obstacle tracker (Frese, Zube and Frey, Sec. "Obstacle tracking and
/// prediction"): frames of 2D lasers, depth cameras and 3D point clouds are mapped into a 2.5D
/// grid, clustered into hypotheses, associated with tracks by the distance d_A (centroid to the
/// prediction at the measurement time plus feature dissimilarity), filtered with constant-velocity
/// Kalman filters, classified as moving or static, and predicted over a horizon as discs enlarged
/// by the filter's uncertainty. The position-only baseline is the same tracker with the feature
/// term off (TrackerOptions::baseline()).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "safemanip/collision/point_classifier.hpp"
#include "safemanip/core/prediction.hpp"
#include "safemanip/core/robot_model.hpp"
#include "safemanip/core/sensor_frames.hpp"
#include "safemanip/core/status.hpp"
#include "safemanip/tracking/hypotheses.hpp"
#include "safemanip/tracking/imm.hpp"
#include "safemanip/tracking/kalman.hpp"
#include "safemanip/tracking/obstacle_grid.hpp"

namespace safemanip {

/// One sensor the tracker integrates.
struct TrackingSensor {
  std::string id;  ///< Must match SensorHeader::sensor_id of its frames.
  /// What it measures; its frames must be of the matching type (LaserScan, DepthImage,
  /// PointCloud).
  TrackingSensorKind kind = TrackingSensorKind::kLaser2D;
  /// Standard deviation of a hypothesis centroid measured by this sensor, per axis [m]; NaN:
  /// the kind's default from TrackerOptions.
  double measurement_sigma = std::numeric_limits<double>::quiet_NaN();
  /// Surface-bias correction of centroids (see ObstacleGridSensor::centroid_offset) [m]; NaN:
  /// the kind's default from TrackerOptions.
  double centroid_offset = std::numeric_limits<double>::quiet_NaN();
};

/// Motion model of the tracks' filters.
enum class MotionModel : std::uint8_t {
  /// One constant-velocity Kalman filter (TrackerOptions::acceleration_noise).
  kConstantVelocity = 0,
  /// Interacting multiple models, standing and walking (TrackerOptions::imm, ImmFilter): a
  /// person who stops is not predicted to walk on, nor does the velocity of one standing jitter,
  /// and a walking person keeps a tight velocity.
  kImm = 1,
};

/// Parameters of the tracker. Distances and costs are in metres.
struct TrackerOptions {
  /// The grid (world frame; default 10 m x 10 m at 5 cm about the origin).
  ObstacleGridOptions grid;
  /// Depth images are decimated into the grid by a fixed pixel stride: every stride-th pixel of
  /// every stride-th row (a Kinect frame at stride 4: 19,200 of 307,200 pixels), each point
  /// weighted by stride^2 in the densities. >= 1.
  int depth_stride = 4;
  /// Point clouds likewise keep every stride-th point. >= 1.
  int cloud_stride = 1;
  /// Added to the robot's padding by the self-filter [m], >= 0.
  double self_filter_padding = 0.03;

  // ---- association: d_A(h, o) = |centroid - prediction| + feature term ---------------------
  /// Use the feature term (false: the position-only baseline).
  bool use_features = true;
  /// Weight of the per-sensor density dissimilarity |d_h - d_o| / max(d_h, d_o) (in [0, 1],
  /// only for sensors that measured both) [m per unit].
  double density_weight = 0.2;
  /// Weight of the height difference |h_h - h_o| (only if both were measured by 3D sensors)
  /// [m per m].
  double height_weight = 1.5;
  /// Each feature term is capped at this [m], so that one odd feature cannot veto a match
  /// the position supports strongly.
  double feature_cost_cap = 1.0;
  /// Weight of a new measurement in the tracks' feature averages (exponential smoothing), (0, 1].
  double feature_smoothing = 0.2;
  /// Mahalanobis gate: a pair is allowed only if y^T S^-1 y is below the chi-square quantile
  /// of this probability (2 degrees of freedom; 0.999: 13.8), in (0, 1).
  double gate_probability = 0.999;
  /// Hard gate on |centroid - prediction| [m], > 0.
  double gate_distance = 1.0;
  /// Cost of leaving a track or a hypothesis unassigned [m]; +inf: as many pairs as the gates
  /// allow, then the least total cost (AssignmentMode::kMaxMatchesMinCost).
  double unmatched_cost = std::numeric_limits<double>::infinity();

  // ---- Kalman filter ------------------------------------------------------------------------
  /// The motion model of the tracks (see MotionModel). The IMM is opt-in: in the evaluation on
  /// the accelerating people (5 seeds per scene, docs/tracking.md, "Moving / static") it raises
  /// the moving / static F1 over the old 5 % test, but its velocity RMSE is higher in every
  /// scene, its containment at 0.5 s is 0.88 to 0.93, and it has more ID switches than the
  /// baseline in crowded (27 against 20) and crossings (8 against 6), so the constant-velocity
  /// filter stays the default.
  MotionModel motion_model = MotionModel::kConstantVelocity;
  /// White-acceleration noise density q [m^2/s^3] of MotionModel::kConstantVelocity: the
  /// velocity's random walk grows by sqrt(q t). Larger follows turns and stops faster, smaller
  /// gives tighter velocities and predicted areas.
  double acceleration_noise = 0.3;
  /// The modes of MotionModel::kImm (standing, walking).
  ImmParameters imm;
  /// Probability of the standing mode of a new track, in [0, 1].
  double initial_standing_probability = 0.5;
  /// Default measurement standard deviation per axis by sensor kind [m]. A depth camera's
  /// whole-body component (legs, arms and torso seen from above and in front) scatters about
  /// the footprint centre by about 0.15 m rms in the simulated scenes, a laser's leg pair by
  /// 0.015 m (lone legs: single_leg_sigma).
  double laser_sigma = 0.05;
  double depth_sigma = 0.15;
  double cloud_sigma = 0.04;
  /// Default surface-bias corrections by sensor kind [m] (2 r / pi for a leg of r = 0.07 m and
  /// a torso of r = 0.16 m).
  double laser_centroid_offset = 0.045;
  double depth_centroid_offset = 0.10;
  double cloud_centroid_offset = 0.10;
  /// Velocity standard deviation of a new track [m/s].
  double initial_velocity_sigma = 1.5;

  // ---- person-level hypotheses ---------------------------------------------------------------
  /// Group the components of one frame into person-level hypotheses before the association, so
  /// that one person is one hypothesis (and one track). The rule, in this order:
  /// 1. Leg pairing (every sensor kind): a component is leg-sized if its radius is at most
  ///    leg_max_radius and (for 3D sensors) its height is below torso_min_height. Two leg-sized
  ///    components that are each other's nearest leg-sized component and whose centroids are at
  ///    most leg_pair_distance apart become one hypothesis at the midpoint of their centroids
  ///    (not point-weighted: how many points each leg returns depends on the view, not on where
  ///    the person is). A walking person's legs at the laser plane are up to a step length
  ///    apart (0.415 x height: about 0.7 m). Two components whose nearest confirmed tracks
  ///    (predicted to the frame's time, within leg_track_radius) differ are never paired: when
  ///    two people pass each other, a leg of one is often nearer to a leg of the other than to
  ///    its own other leg.
  /// 2. Torso absorption (3D sensors): a component whose height is at least torso_min_height is
  ///    a torso; every other component whose centroid lies within person_radius of a torso's
  ///    centroid (the nearest torso) joins it, and the torso's centroid stays (the reference
  ///    point of a person is the torso projected onto the floor).
  /// Clusters of different sensors are not grouped here (each frame comes alone, at its own
  /// time): they meet at the association, and a hypothesis within birth_gate of any live track
  /// never starts a new one (see birth_gate).
  bool group_person_parts = true;
  double leg_max_radius = 0.25;    ///< [m], >= 0
  double leg_pair_distance = 0.8;  ///< [m], >= 0
  double leg_track_radius = 0.5;   ///< [m], >= 0
  double torso_min_height = 1.0;   ///< [m above the floor], >= 0
  double person_radius = 0.5;      ///< [m], >= 0
  /// Measurement standard deviation per axis of a laser hypothesis that is a single component
  /// no larger than one leg (parts == 1, radius below single_leg_radius): it may be one leg of a
  /// walking person whose other leg is occluded, up to half a step from the person's centre
  /// [m], > 0. (In the simulated scenes such lone legs are off by 0.3 m rms, a leg pair's
  /// midpoint by 0.015 m, legs together in one wider component by 0.03 m.)
  double single_leg_sigma = 0.3;
  double single_leg_radius = 0.15;  ///< [m], >= 0
  /// Leg pairing needs at least one lone leg: two components that are each wider than one leg
  /// (radius at least single_leg_radius, one part each) are both legs of a person standing or
  /// stepping with the legs together, i.e. two people, and are never paired. (Two people standing
  /// 0.65 m apart at the start of the crossings scene were one midpoint hypothesis, hence one
  /// track between them, until they walked off: docs/tracking.md, "Identity switches".) true:
  /// any two leg-sized components may pair (the position-only baseline keeps this).
  bool pair_wide_components = false;

  // ---- splits and merges --------------------------------------------------------------------
  /// Split: an unassigned hypothesis whose centroid is within this of a hypothesis assigned to
  /// a track is a fragment of it: merged into it (point-weighted) before the update, never a
  /// birth. Also, no track is born within this of a track updated in the same frame [m].
  double split_radius = 0.35;
  /// Merge: an unassigned confirmed track whose prediction lies within the radius (plus this
  /// margin) of a hypothesis assigned to another confirmed track shares that hypothesis [m].
  double merge_margin = 0.1;
  /// Every track sharing a merged hypothesis is updated with the measurement noise inflated to
  /// sigma^2 + (merge_sigma_fraction * hypothesis radius)^2 per axis: the blob's centroid says
  /// little about where each of its parts is.
  double merge_sigma_fraction = 0.7;
  /// Birth gate: a hypothesis left unassigned starts no track if its centroid lies within this
  /// of any live track (confirmed or tentative; predicted to the frame's time, retrodicted for
  /// a late frame) [m], >= split_radius.
  double birth_gate = 0.7;
  /// Duplicate tracks: a track that stays within duplicate_radius of an older track (smaller
  /// id), with a velocity within duplicate_speed_difference of the older one's, for at least
  /// duplicate_time is deleted (the older id is kept). People crossing move in different
  /// directions and are never merged. [m], [m/s], [s], all >= 0.
  double duplicate_radius = 0.45;
  double duplicate_speed_difference = 0.5;
  double duplicate_time = 0.2;

  // ---- track life ---------------------------------------------------------------------------
  /// Confirmation M of N: a tentative track is confirmed once it has `confirm_hits` hits among
  /// its last `confirm_window` counting frames (a frame counts for a track if its sensor has hit
  /// the track before); it is deleted once it can no longer reach M in its first N counting
  /// frames, or after tentative_coast_time without a hit. 1 <= M <= N <= 32.
  int confirm_hits = 3;
  int confirm_window = 5;
  double tentative_coast_time = 0.3;  ///< [s], > 0
  /// A confirmed track is deleted when it had no hit for this long [s], > 0.
  double coast_time = 1.0;
  /// At most this many tracks live at once, >= 1. When a birth finds the table full, it replaces
  /// the tentative track with the fewest hits (the oldest among equals) among those without a
  /// hit in the same frame; if there is none (every track confirmed or just hit), the birth is
  /// dropped (TrackerStats::births_dropped counts them). Memory is fixed at construction.
  int max_tracks = 64;
  /// A frame older than the newest frame processed (any sensor) by more than this is rejected
  /// as stale [s], > 0. Younger late frames are processed (see Tracker::processFrame).
  double max_frame_age = 0.5;

  // ---- moving / static ----------------------------------------------------------------------
  /// Significance level alpha of the moving test: moving if v^T P_vv^-1 v exceeds the chi-square
  /// (2 dof) quantile 1 - alpha (0.5: 1.39; 0.05: 5.99) AND |v| >= min_moving_speed. In (0, 1).
  /// 0.5, not 0.05: a person walking at 0.8 m/s measured as lone legs (single_leg_sigma) has a
  /// steady-state statistic of about 4.9, below 5.99, so at 0.05 walking people were static in
  /// a quarter of the crowded scene's pairs; the speed gate keeps standing people static
  /// (eval_tracking, 5 seeds: F1 crowded 0.855 -> 0.920, nominal 0.937 -> 0.961).
  double moving_significance = 0.5;
  /// Hysteresis (MotionModel::kConstantVelocity): a track classified as moving stays moving
  /// while its statistic exceeds the quantile 1 - moving_exit_significance (0.5: 1.39) and
  /// |v| >= min_moving_speed; it becomes static only when the velocity is that close to zero.
  /// A walking person's velocity loses significance while the filter is uncertain (a lone leg
  /// measured with single_leg_sigma, a merge, an occlusion), not because the person stops.
  /// In [moving_significance, 1); equal to it (the default): no hysteresis. (Measured with
  /// moving_significance 0.05: exit 0.5 raises the crowded scene's F1 from 0.855 to 0.879; with
  /// 0.5 an exit at 0.8 adds nothing.)
  double moving_exit_significance = 0.5;
  double min_moving_speed = 0.25;  ///< [m/s], >= 0 (people walk at 0.6 m/s or faster)
  /// With MotionModel::kImm the test is on the walking mode (its velocity and covariance), and
  /// a track is moving only if the walking mode's probability is at least this, in [0, 1].
  double moving_mode_probability = 0.5;

  // ---- prediction ---------------------------------------------------------------------------
  double prediction_horizon = 1.0;  ///< [s], >= 0
  double prediction_step = 0.1;     ///< [s], > 0
  /// Footprint radius = body radius + k_sigma * sqrt(largest eigenvalue of the predicted
  /// position covariance). For a Gaussian position error with that (largest) standard deviation
  /// in both axes, P(|e| <= k sigma) = 1 - exp(-k^2 / 2); k = sqrt(-2 ln 0.05) = 2.448 gives the
  /// 95 % containment target. The footprints' ellipse {e : e^T P^-1 e <= k^2} holds the same
  /// 1 - exp(-k^2 / 2) for any covariance, in less area when P is elongated. >= 0.
  double k_sigma = 2.448;
  /// The body radius of a track is the largest of its per-sensor smoothed body radii (the
  /// distance from the centroid to the farthest cell centre plus half a cell), at least this [m]
  /// (a laser sees only a person's legs, a person's arms reach farther), >= 0.
  double min_body_radius = 0.2;
  /// Added to the body radius [m], >= 0. The smoothed radius of what the sensors see falls
  /// short of a person's true footprint (arms a laser never sees): in the evaluation it is
  /// below the true radius in about 60 % of the pairs (median -0.03 m), and 0.03 m is what the
  /// crowded scene needs for 95 % containment at 0.5 s (docs/tracking.md, "The predicted area").
  double body_radius_margin = 0.04;
  /// Predictions include tentative tracks too (default: confirmed only).
  bool predict_tentative = false;

  /// The options of the position-only baseline: these options with use_features = false, the
  /// constant-velocity filter, and the start-up rules, moving test and body radius of the
  /// tracker before they were changed (pair_wide_components; moving_significance 0.05 without
  /// hysteresis; no body_radius_margin), so that the comparison stays with the same baseline.
  TrackerOptions baseline() const {
    TrackerOptions b = *this;
    b.use_features = false;
    b.motion_model = MotionModel::kConstantVelocity;
    b.pair_wide_components = true;
    b.moving_significance = 0.05;
    b.moving_exit_significance = 0.05;
    b.body_radius_margin = 0.0;
    return b;
  }
};

/// Life stage of a track.
enum class TrackStatus : std::uint8_t { kTentative = 0, kConfirmed = 1 };

/// The public state of one track.
struct Track {
  /// Unique over the tracker's life (never reused), from 1.
  std::uint64_t id = 0;
  TrackStatus status = TrackStatus::kTentative;
  /// Filter state at its last update (world frame); with MotionModel::kImm the moment-matched
  /// Gaussian of the modes (ImmFilter::combine(imm)).
  CvState state;
  /// The IMM modes at the last update (MotionModel::kImm only).
  ImmState imm;
  double first_stamp = 0.0;  ///< Time of the birth [s]
  double last_update = 0.0;  ///< Time of the last hit [s] (== state.stamp)
  int hits = 0;              ///< Hypotheses assigned in all
  /// Bit s: sensor s has hit this track.
  std::uint32_t sensor_mask = 0;
  /// Last hit came from a hypothesis shared with other tracks (a merge).
  bool merged = false;
  /// Smoothed per-sensor densities (NaN where never measured).
  SensorFeatures features;
  /// Smoothed height above the floor from 3D sensors [m]; NaN if never measured by one.
  double height = std::numeric_limits<double>::quiet_NaN();
  /// Smoothed body radius per sensor [m] (NaN where never measured): the distance from the
  /// centroid to the farthest cell centre plus half a cell.
  std::array<float, kMaxTrackingSensors> sensor_radius;
  /// Radius of the body used for the predictions [m].
  double body_radius = 0.0;
  /// Moving test statistic v^T P_vv^-1 v at the last update, and its outcome.
  double moving_statistic = 0.0;
  bool moving = false;

  // Internal bookkeeping of confirmation (M of N).
  std::uint32_t hit_history = 0;  ///< Bit 0: the newest counting frame
  int counted_frames = 0;         ///< Counting frames since the birth
  /// Since when (stamp [s]) the track duplicates an older one; NaN if it does not.
  double duplicate_since = std::numeric_limits<double>::quiet_NaN();

  Track() noexcept { sensor_radius.fill(std::numeric_limits<float>::quiet_NaN()); }
  bool confirmed() const noexcept { return status == TrackStatus::kConfirmed; }
  Eigen::Vector2d position() const noexcept { return state.position(); }
  Eigen::Vector2d velocity() const noexcept { return state.velocity(); }
};

/// What the caller knows about the robot at a frame's capture time.
struct FrameContext {
  /// The robot's forward kinematics at the frame's capture time (world = model root frame),
  /// for the self-filter; null: no self-filtering (processFrame then returns kApproximate if the
  /// tracker has a robot model).
  const KinematicsData* kinematics = nullptr;
  /// What the robot carries (counts as robot); may be null.
  const AttachedObjects* attached = nullptr;
  /// The sensor's pose in the world at capture time; null: the frame header's world_T_sensor.
  const Eigen::Isometry3d* world_T_sensor = nullptr;
};

/// Counters of the tracker's life.
struct TrackerStats {
  std::uint64_t frames_processed = 0;
  std::uint64_t frames_invalid = 0;  ///< Rejected with kInvalidInput
  std::uint64_t frames_stale = 0;    ///< Rejected with kStaleInput
  std::uint64_t tracks_created = 0;
  std::uint64_t births_dropped = 0;        ///< Births refused because every slot was confirmed
  std::uint64_t late_updates_skipped = 0;  ///< Track-frame pairs skipped (frame older than track)
  std::uint64_t points_robot = 0;          ///< Points removed by the self-filter
  std::uint64_t points_inserted = 0;       ///< Obstacle points inserted into the grid
};

/// The multi-sensor tracker. Construction and configuration may throw and allocate; the
/// per-frame call processFrame() and predict() are noexcept and do not allocate after warm-up
/// (the track table, hypothesis lists and cost matrices are sized from max_tracks and
/// max_hypotheses at construction). Not thread-safe: one thread drives it; the const accessors
/// may be read between calls.
class Tracker {
 public:
  /// @param model the robot, for the self-filter (may be null: no self-filtering).
  /// @throws InvalidArgumentError naming the option or sensor and the value for invalid options,
  /// an empty or duplicate sensor id, or more than kMaxTrackingSensors sensors.
  Tracker(std::vector<TrackingSensor> sensors, const TrackerOptions& options = {},
          std::shared_ptr<const RobotModel> model = nullptr);
  ~Tracker();
  Tracker(Tracker&&) noexcept;
  Tracker& operator=(Tracker&&) noexcept;
  Tracker(const Tracker&) = delete;
  Tracker& operator=(const Tracker&) = delete;

  const TrackerOptions& options() const noexcept;
  const std::vector<TrackingSensor>& sensors() const noexcept;
  /// Index of a sensor by id, or -1.
  int sensorIndex(const std::string& id) const noexcept;

  /// Static objects (workbenches, shelves) whose floor cells never form hypotheses. Not real time.
  void setStaticFootprints(const std::vector<StaticFootprint>& footprints);
  /// Objects about to be grasped (world frame): their points are not obstacles. Not real time.
  /// Needs a robot model. @throws InvalidArgumentError as RobotPointClassifier::setGraspTargets.
  void setGraspTargets(const std::vector<GraspTarget>& targets);
  /// Moves the grid (world frame), e.g. to keep the driving robot near its centre; clears the
  /// grid's layers (tracks are kept). noexcept; kInvalidInput for a non-finite centre.
  Status setGridCenter(const Eigen::Vector2d& center) noexcept;

  /// Processes one frame: converts it to world points (depth images decimated by depth_stride),
  /// drops robot points, inserts the rest into the frame's sensor layer, extracts hypotheses,
  /// associates them with the tracks predicted to the frame's capture time (two stages:
  /// confirmed tracks first, then tentative tracks with the rest), handles splits and merges,
  /// updates the filters, runs births, confirmations and deletions at that time.
  ///
  /// Out-of-order frames: the filters never go back in time. A frame older than a track's last
  /// update does not update that track (no retrodiction); its hypotheses near such a track
  /// (retrodicted mean within split_radius) are taken as explained by it and spawn no track.
  /// Deletion uses the newest time seen, so a late frame never revives or kills tracks early.
  ///
  /// @return kSuccess; kApproximate if processed without the self-filter (no kinematics given
  ///   though the tracker has a model, or the kinematics was invalid); kInvalidInput (nothing
  ///   changed but the counters) for an unknown sensor id, a frame type that does not match the
  ///   sensor's kind, a non-finite pose, or a frame checkFrame() rejects (an empty point cloud
  ///   is accepted: a frame that saw nothing); kStaleInput (nothing changed) for a frame
  ///   not newer than the previous frame of its sensor or older than max_frame_age.
  ///   NaN and infinite measurements inside a frame are skipped, never an error.
  Status processFrame(const SensorFrame& frame, const FrameContext& context = {}) noexcept;

  /// Advances the tracker's clock without a frame (e.g. every sensor stopped): deletes tracks
  /// whose coast time ran out by `stamp` [s]. kInvalidInput for a non-finite stamp.
  Status advanceTo(double stamp) noexcept;

  /// The live tracks (tentative and confirmed), in no particular order; the reference stays
  /// valid, the contents change with each processFrame().
  const std::vector<Track>& tracks() const noexcept;
  /// A live track by id, or null.
  const Track* findTrack(std::uint64_t id) const noexcept;
  /// A track's filter state predicted to `stamp` (no earlier than its last update: earlier
  /// times give the last-update state). kNoSolution for an unknown id.
  Status trackStateAt(std::uint64_t id, double stamp, CvState& out) const noexcept;

  /// Predicted footprints at stamp + k * prediction_step, k = 0 .. horizon / step, for every
  /// confirmed track (and tentative ones if predict_tentative): centre and covariance of the
  /// filter's prediction, radius body_radius + body_radius_margin + k_sigma sqrt(lambda_max)
  /// (the enclosing disc), and the tighter area inside it: FootprintAt::body_radius (the same
  /// body radius with its margin) and the k_sigma ellipse of the covariance (semi_axes =
  /// k_sigma sqrt(eigenvalues), orientation of the major axis; footprint_area.hpp), height the
  /// track's (the grid's ceiling if never measured). `out` is reused: it allocates
  /// only when the number of obstacles grows beyond that of its previous use.
  /// @return kSuccess; kInvalidInput for a non-finite stamp.
  Status predict(double stamp, ObstaclePredictions& out) const noexcept;

  /// The hypotheses of the last processed frame (after split merging).
  const std::vector<Hypothesis>& lastHypotheses() const noexcept;
  /// The grid with the layers of the newest frames.
  const ObstacleGrid& grid() const noexcept;
  /// Newest capture time processed [s] (-inf before the first frame).
  double time() const noexcept;
  const TrackerStats& stats() const noexcept;
  /// Whether a track's velocity passes the moving test (chi-square and minimum speed).
  bool isMoving(const CvState& state) const noexcept;

  /// Deletes all tracks and clears the grid; ids continue (never reused). Not real time.
  void reset();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace safemanip
