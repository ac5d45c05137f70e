#pragma once
/// @file
/// Multi-object tracking metrics for ground-plane points: CLEAR MOT (Bernardin and
/// Stiefelhagen, "Evaluating Multiple Object Tracking Performance: The CLEAR MOT Metrics",
/// EURASIP J. Image and Video Processing, 2008), the identity metrics IDF1 / IDP / IDR (Ristani
/// et al., "Performance Measures and a Data Set for Multi-Target, Multi-Camera Tracking", ECCV
/// workshops 2016) and HOTA (Luiten et al., "HOTA: A Higher Order Metric for Evaluating
/// Multi-Object Tracking", IJCV 2020).
///
/// Feed a MotAccumulator frame by frame with the truth and the hypotheses (a tracker's output),
/// then compute(). This is evaluation code, not real-time code: it stores the sequence and
/// throws InvalidArgumentError on bad input, naming the frame index and the value.
///
/// Definitions (where the references leave a choice, the choice of py-motmetrics and TrackEval,
/// the reference implementations, is taken and stated):
/// - A truth-hypothesis pair is *allowed* if its distance is finite and below the match
///   threshold (d < threshold). The same pairs count for CLEAR MOT and IDF1.
/// - Ignored truths (optional, per frame: objects the tracker may but need not report, e.g.
///   people no sensor sees, or static scene objects whose tracks should count neither as hits
///   nor as false positives) are handled as TrackEval's MOTChallenge preprocessing handles
///   distractors: all truths of the frame are matched to its hypotheses (allowed pairs, most
///   matches, then least distance); the hypotheses matched to an ignored truth and the ignored
///   truths are then removed from the frame before any metric sees it.
/// - CLEAR MOT, per frame: first keep every current correspondence (truth t, hypothesis h)
///   whose pair is still allowed; (t, h) is current if h is the hypothesis that t was last
///   matched to (in any earlier frame) and t the truth that h was last matched to. Then match
///   the remaining truths and hypotheses with AssignmentMode::kMaxMatchesMinCost on the allowed
///   distances (most matches, then least total distance). A match of truth t to a hypothesis
///   other than the one t was last matched to is an ID switch; unmatched truths are false
///   negatives (misses), unmatched hypotheses false positives.
///   MOTA = 1 - (FN + FP + IDSW) / GT, where GT is the number of truth points over all frames;
///   MOTP = mean distance of the matched pairs [m] (a distance, lower is better).
///   A fragmentation is a truth going from matched to unmatched and later matched again (each
///   such interruption counts once, over the frames in which the truth is present).
///   A truth is mostly tracked if it is matched in >= 80 % of the frames in which it is present,
///   mostly lost if in < 20 %, partly tracked otherwise.
/// - IDF1: one global one-to-one assignment of truth ids to hypothesis ids that maximises the
///   number IDTP of frames in which an assigned pair is allowed; IDFN = truth points - IDTP,
///   IDFP = hypothesis points - IDTP, IDF1 = 2 IDTP / (2 IDTP + IDFP + IDFN).
/// - HOTA with the similarity S = max(0, 1 - d / d_max) and alpha = 0.05, 0.10, ..., 0.95,
///   computed as TrackEval's HOTA does: a global alignment score A(t, h) from the per-frame
///   similarities, then per frame one Hungarian matching maximising A(t, h) * S(t, h), of which
///   the pairs with S >= alpha are the true positives TP_alpha of that alpha.
///   DetA = TP / (TP + FN + FP); AssA = mean over the TPs c of
///   |TPA(c)| / (|TPA(c)| + |FNA(c)| + |FPA(c)|); HOTA_alpha = sqrt(DetA * AssA); LocA = mean S
///   over the TPs (1 when there are none, as in TrackEval). HOTA, DetA, AssA and LocA are the
///   means over the 19 alphas.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace safemanip {

/// Identifier of a truth object or a hypothesis (track) within one sequence.
using ObjectId = std::int64_t;

/// Number of alpha values of HOTA (0.05, 0.10, ..., 0.95).
inline constexpr int kHotaAlphaCount = 19;

/// The alpha value with index `a` (0 .. kHotaAlphaCount - 1): 0.05 * (a + 1).
constexpr double hotaAlpha(int a) noexcept { return 0.05 * (a + 1); }

/// Options of the metrics.
struct MotOptions {
  /// A pair matches only if its distance is below this [m]; > 0, may be +inf (then every finite
  /// distance is an allowed pair).
  double match_threshold = 0.5;
  /// d_max of the HOTA similarity S = max(0, 1 - d / d_max) [m]; finite, > 0.
  double hota_max_distance = 1.0;
  /// Fractions of a truth's frames for mostly tracked (>=) and mostly lost (<); 0 <= lost <=
  /// tracked <= 1.
  double mostly_tracked_ratio = 0.8;
  double mostly_lost_ratio = 0.2;
};

/// Marks a pair that cannot match in a distance matrix given to MotAccumulator::addFrame.
inline constexpr double kNoMatch = std::numeric_limits<double>::infinity();

/// Every figure of one evaluation. Ratios that are undefined (MOTA without truth, MOTP without
/// matches, IDF1 without any point) are NaN.
struct MotMetrics {
  // Configuration the figures were computed with.
  double match_threshold = 0.0;    ///< [m]
  double hota_max_distance = 0.0;  ///< [m]

  // Counts.
  int frames = 0;
  int truth_ids = 0;                   ///< Distinct truth objects.
  int hypothesis_ids = 0;              ///< Distinct hypotheses (tracks).
  std::int64_t truth_points = 0;       ///< GT: truth objects summed over frames.
  std::int64_t hypothesis_points = 0;  ///< Hypotheses summed over frames.

  // CLEAR MOT.
  std::int64_t matches = 0;
  std::int64_t false_positives = 0;
  std::int64_t false_negatives = 0;
  std::int64_t id_switches = 0;
  std::int64_t fragmentations = 0;
  int mostly_tracked = 0;
  int partly_tracked = 0;
  int mostly_lost = 0;
  double mota = 0.0;
  double motp = 0.0;       ///< Mean distance of matched pairs [m].
  double precision = 0.0;  ///< matches / hypothesis points.
  double recall = 0.0;     ///< matches / truth points.

  // Identity metrics.
  std::int64_t idtp = 0;
  std::int64_t idfp = 0;
  std::int64_t idfn = 0;
  double idf1 = 0.0;
  double idp = 0.0;  ///< IDTP / (IDTP + IDFP)
  double idr = 0.0;  ///< IDTP / (IDTP + IDFN)

  // HOTA (means over the alphas) and the per-alpha values (index a: alpha = hotaAlpha(a)).
  double hota = 0.0;
  double deta = 0.0;
  double assa = 0.0;
  double loca = 0.0;
  std::array<double, kHotaAlphaCount> hota_alpha{};
  std::array<double, kHotaAlphaCount> deta_alpha{};
  std::array<double, kHotaAlphaCount> assa_alpha{};
  std::array<double, kHotaAlphaCount> loca_alpha{};
};

/// Collects a sequence frame by frame and computes MotMetrics.
class MotAccumulator {
 public:
  /// @throws InvalidArgumentError for options outside their documented ranges.
  explicit MotAccumulator(const MotOptions& options = {});

  /// Adds one frame of ground-plane points (world x-y [m]): truth i has id truth_ids[i] at
  /// truth_positions[i], hypothesis j has id hypothesis_ids[j] at hypothesis_positions[j].
  /// `ignored_truth` is empty (every truth counts) or has one flag per truth (true: ignored,
  /// see the file comment).
  /// @throws InvalidArgumentError (naming the frame index and the value) for ids and positions
  /// of different counts, duplicate ids within the frame, non-finite positions, or an
  /// `ignored_truth` of the wrong size.
  void addFrame(const std::vector<ObjectId>& truth_ids,
                const std::vector<Eigen::Vector2d>& truth_positions,
                const std::vector<ObjectId>& hypothesis_ids,
                const std::vector<Eigen::Vector2d>& hypothesis_positions,
                const std::vector<bool>& ignored_truth = {});

  /// Adds one frame given by its distances [m]: distances(i, j) between truth i and hypothesis
  /// j, kNoMatch (+inf) for a pair that cannot match. The match threshold still applies.
  /// `ignored_truth` as for the other overload.
  /// @throws InvalidArgumentError (naming the frame index and the value) for a matrix that is
  /// not truth_ids.size() x hypothesis_ids.size(), duplicate ids, NaN or negative distances, or
  /// an `ignored_truth` of the wrong size.
  void addFrame(const std::vector<ObjectId>& truth_ids, const std::vector<ObjectId>& hypothesis_ids,
                const Eigen::MatrixXd& distances, const std::vector<bool>& ignored_truth = {});

  /// Frames added so far.
  int frameCount() const noexcept { return static_cast<int>(frames_.size()); }
  const MotOptions& options() const noexcept { return options_; }

  /// The metrics of all frames added so far.
  MotMetrics compute() const;

 private:
  struct Frame {
    std::vector<int> truth;       ///< Dense truth indices.
    std::vector<int> hypothesis;  ///< Dense hypothesis indices.
    Eigen::MatrixXd distance;     ///< truth x hypothesis [m], +inf = no match.
  };
  struct TruthState {
    int last_match = -1;  ///< Dense hypothesis index last matched, -1 if never.
    int frames_present = 0;
    int frames_matched = 0;
    bool was_tracked = false;   ///< Matched in some earlier frame.
    bool missed_since = false;  ///< Missed after having been tracked.
  };

  void checkIds(const std::vector<ObjectId>& ids, const char* what) const;
  void addDistances(std::vector<ObjectId> truth_ids, std::vector<ObjectId> hypothesis_ids,
                    Eigen::MatrixXd distances, const std::vector<bool>& ignored_truth);
  void removeIgnored(std::vector<ObjectId>& truth_ids, std::vector<ObjectId>& hypothesis_ids,
                     Eigen::MatrixXd& distances, const std::vector<bool>& ignored_truth) const;
  bool allowed(double d) const noexcept { return d < options_.match_threshold; }
  void computeIdentity(MotMetrics& m) const;
  void computeHota(MotMetrics& m) const;

  MotOptions options_;
  std::vector<Frame> frames_;
  std::map<ObjectId, int> truth_index_;
  std::map<ObjectId, int> hypothesis_index_;
  std::vector<TruthState> truth_state_;
  std::vector<int> hypothesis_last_match_;  ///< Dense truth index last matched, -1 if never.

  // CLEAR MOT sums.
  std::int64_t truth_points_ = 0;
  std::int64_t hypothesis_points_ = 0;
  std::int64_t matches_ = 0;
  std::int64_t false_positives_ = 0;
  std::int64_t false_negatives_ = 0;
  std::int64_t id_switches_ = 0;
  std::int64_t fragmentations_ = 0;
  double matched_distance_ = 0.0;
};

/// The metrics as a JSON object (NaN as null), keys as the field names of MotMetrics, the
/// per-alpha arrays under "hota_alpha", "deta_alpha", "assa_alpha", "loca_alpha" and the alphas
/// under "alphas".
std::string toJson(const MotMetrics& metrics);

/// One line for logs and tables, e.g.
/// "MOTA 0.500 MOTP 0.340 m IDF1 0.833 HOTA 0.512 (DetA 0.5 AssA 0.5 LocA 0.8) FP 1 FN 1 ...".
std::string summaryLine(const MotMetrics& metrics);

}  // namespace safemanip
