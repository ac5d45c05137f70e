#include "safemanip/tracking/tracker.hpp"

#include <algorithm>
#include <bitset>
#include <cmath>
#include <limits>
#include <utility>

#include "safemanip/collision/point_classifier.hpp"
#include "safemanip/core/error.hpp"
#include "safemanip/tracking/assignment.hpp"
#include "safemanip/tracking/footprint_area.hpp"

namespace safemanip {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

int popcount(std::uint32_t v) noexcept { return static_cast<int>(std::bitset<32>(v).count()); }

/// Exponential smoothing that starts at the first measurement.
template <typename T>
T smooth(T old_value, double value, double alpha) noexcept {
  if (!std::isfinite(static_cast<double>(old_value))) return static_cast<T>(value);
  return static_cast<T>((1.0 - alpha) * static_cast<double>(old_value) + alpha * value);
}

void checkOption(bool ok, const char* name, double value) {
  SAFEMANIP_CHECK(ok, InvalidArgumentError, "TrackerOptions::", name, " is invalid: ", value);
}

}  // namespace

struct Tracker::Impl {
  TrackerOptions opt;
  std::vector<TrackingSensor> sensors;
  std::vector<double> sigma;  ///< Per sensor [m]
  std::shared_ptr<const RobotModel> model;
  std::unique_ptr<RobotPointClassifier> classifier;
  ObstacleGrid grid;
  ConstantVelocityKalman kf;
  ImmFilter imm;
  AssignmentSolver solver;

  std::vector<Track> tracks;
  std::vector<Hypothesis> hyps;
  std::vector<double> last_stamp;  ///< Per sensor, NaN before the first frame
  double newest = -kInf;
  std::uint64_t next_id = 1;
  TrackerStats stats;
  double gate_chi2 = 0.0;
  double moving_chi2 = 0.0;
  double moving_exit_chi2 = 0.0;  ///< The test a moving track must fail to become static

  // Per-frame scratch (sized at construction).
  std::vector<CvState> pred;
  std::vector<ImmState> imm_pred;  ///< Per track with MotionModel::kImm: the predicted modes
  std::vector<char> eligible;
  std::vector<int> track_hyp;  ///< Hypothesis assigned to each track, -1
  std::vector<int> hyp_track;  ///< Track assigned to each hypothesis, -1
  std::vector<char> hyp_shared;
  std::vector<char> hyp_consumed;
  std::vector<char> updated;
  std::vector<int> rows;
  std::vector<double> cost;
  std::vector<int> nearest;  ///< Per hypothesis: nearest leg-sized partner, -1
  std::vector<int> partner;  ///< Per hypothesis: grouped into this one, -1
  std::vector<int> owner;    ///< Per hypothesis: nearest confirmed track, -1

  Impl(std::vector<TrackingSensor> s, const TrackerOptions& o, std::vector<ObstacleGridSensor> gs,
       std::shared_ptr<const RobotModel> m)
      : opt(o),
        sensors(std::move(s)),
        model(std::move(m)),
        grid(o.grid, std::move(gs)),
        kf(o.acceleration_noise),
        imm(o.imm) {}

  bool useImm() const noexcept { return opt.motion_model == MotionModel::kImm; }

  /// The Gaussian of a predicted footprint: with the IMM each mode held over the horizon
  /// (ImmFilter::predictHeld), combined with the current mode probabilities.
  Status predictFootprint(const Track& t, double stamp, CvState& out) const noexcept {
    if (!useImm()) return kf.predict(t.state, stamp, out);
    ImmState p;
    const Status s = imm.predictHeld(t.imm, stamp, p);
    if (s != Status::kSuccess) return s;
    out = ImmFilter::combine(p);
    return Status::kSuccess;
  }

  /// A track's filter predicted to `stamp` (retrodicted for an earlier one), and with the IMM
  /// its predicted modes into `modes` if not null.
  Status predictTrack(const Track& t, double stamp, CvState& out,
                      ImmState* modes = nullptr) const noexcept {
    if (!useImm()) return kf.predict(t.state, stamp, out);
    ImmState p;
    const Status s = imm.predict(t.imm, stamp, p);
    if (s != Status::kSuccess) return s;
    out = ImmFilter::combine(p);
    if (modes != nullptr) *modes = p;
    return Status::kSuccess;
  }

  double featureCost(const Track& t, const Hypothesis& h) const noexcept {
    if (!opt.use_features) return 0.0;
    double c = 0.0;
    for (int s = 0; s < static_cast<int>(sensors.size()); ++s) {
      if (!h.features.measured(s) || !t.features.measured(s)) continue;
      const double a = h.features.density[static_cast<std::size_t>(s)];
      const double b = t.features.density[static_cast<std::size_t>(s)];
      const double m = std::max(a, b);
      if (m > 0.0) c += std::min(opt.feature_cost_cap, opt.density_weight * std::abs(a - b) / m);
    }
    if (std::isfinite(h.height) && std::isfinite(t.height)) {
      c += std::min(opt.feature_cost_cap, opt.height_weight * std::abs(h.height - t.height));
    }
    return c;
  }

  Eigen::Matrix2d noise(const Hypothesis& h) const noexcept {
    double s = sigma[static_cast<std::size_t>(h.sensor)];
    if (opt.group_person_parts && h.parts == 1 && h.radius < opt.single_leg_radius &&
        sensors[static_cast<std::size_t>(h.sensor)].kind == TrackingSensorKind::kLaser2D) {
      s = std::max(s, opt.single_leg_sigma);
    }
    return Eigen::Matrix2d::Identity() * (s * s);
  }

  /// Height of the producing 3D sensor's torso test; a laser hypothesis's height comes from
  /// other sensors' layers over its cells (which may hold a torso above a leg) and does not count.
  bool isTorso(const Hypothesis& h) const noexcept {
    return is3D(sensors[static_cast<std::size_t>(h.sensor)].kind) &&
           h.height >= opt.torso_min_height;
  }

  bool legSized(const Hypothesis& h) const noexcept {
    return h.radius <= opt.leg_max_radius && !isTorso(h);
  }

  /// Person-level hypotheses (TrackerOptions::group_person_parts): leg pairing, then torso
  /// absorption; the grouped-away hypotheses are removed from `hyps`. Allocation-free.
  void groupPersonParts(std::size_t nt) noexcept {
    const std::size_t nh = hyps.size();
    if (nh < 2) return;
    for (std::size_t j = 0; j < nh; ++j) {
      partner[j] = -1;
      // The confirmed track nearest to the component (within leg_track_radius), -1.
      owner[j] = -1;
      double best = opt.leg_track_radius;
      for (std::size_t i = 0; i < nt; ++i) {
        if (!eligible[i] || !tracks[i].confirmed()) continue;
        const double d = (pred[i].position() - hyps[j].centroid).norm();
        if (d <= best) {
          best = d;
          owner[j] = static_cast<int>(i);
        }
      }
    }
    // Two legs nearest to different confirmed tracks belong to different people, and so do two
    // components that are each wider than one leg (TrackerOptions::pair_wide_components).
    auto wide = [&](std::size_t j) {
      return hyps[j].parts == 1 && hyps[j].radius >= opt.single_leg_radius;
    };
    auto compatible = [&](std::size_t j, std::size_t k) {
      if (!opt.pair_wide_components && wide(j) && wide(k)) return false;
      return owner[j] < 0 || owner[k] < 0 || owner[j] == owner[k];
    };
    // 1. Mutual nearest leg-sized pairs within leg_pair_distance, in rounds.
    const double dmax = opt.leg_pair_distance;
    for (int round = 0; round < 8; ++round) {
      for (std::size_t j = 0; j < nh; ++j) {
        nearest[j] = -1;
        if (partner[j] != -1 || !legSized(hyps[j])) continue;
        double best = dmax;
        for (std::size_t k = 0; k < nh; ++k) {
          if (k == j || partner[k] != -1 || !legSized(hyps[k]) || !compatible(j, k)) continue;
          const double d = (hyps[k].centroid - hyps[j].centroid).norm();
          if (d <= best) {
            best = d;
            nearest[j] = static_cast<int>(k);
          }
        }
      }
      bool changed = false;
      for (std::size_t j = 0; j < nh; ++j) {
        const int k = nearest[j];
        if (k > static_cast<int>(j) &&
            nearest[static_cast<std::size_t>(k)] == static_cast<int>(j)) {
          partner[j] = k;  // j keeps the pair, k is absorbed
          partner[static_cast<std::size_t>(k)] = static_cast<int>(nh);  // marker: absorbed
          changed = true;
        }
      }
      if (!changed) break;
    }
    for (std::size_t j = 0; j < nh; ++j) {
      const int k = partner[j];
      if (k <= static_cast<int>(j) || k >= static_cast<int>(nh)) continue;  // j keeps k > j
      combine(hyps[j], hyps[static_cast<std::size_t>(k)], Combine::kMidpoint);
      partner[static_cast<std::size_t>(k)] = static_cast<int>(j);
      partner[j] = -1;
    }
    // partner[k] >= 0 now marks k as absorbed (into partner[k]).
    // 2. Torso absorption.
    for (std::size_t j = 0; j < nh; ++j) {
      if (partner[j] >= 0 || isTorso(hyps[j])) continue;
      double best = opt.person_radius;
      int torso = -1;
      for (std::size_t k = 0; k < nh; ++k) {
        if (partner[k] >= 0 || !isTorso(hyps[k])) continue;
        const double d = (hyps[k].centroid - hyps[j].centroid).norm();
        if (d <= best) {
          best = d;
          torso = static_cast<int>(k);
        }
      }
      if (torso >= 0) {
        combine(hyps[static_cast<std::size_t>(torso)], hyps[j], Combine::kKeepFirst);
        partner[j] = torso;
      }
    }
    std::size_t w = 0;
    for (std::size_t j = 0; j < nh; ++j) {
      if (partner[j] >= 0) continue;
      if (w != j) hyps[w] = hyps[j];
      ++w;
    }
    hyps.resize(w);  // shrinking: no allocation
  }

  Eigen::Matrix2d sharedNoise(const Hypothesis& h) const noexcept {
    const double e = opt.merge_sigma_fraction * h.radius;
    return noise(h) + Eigen::Matrix2d::Identity() * (e * e);
  }

  /// Gated association cost of track i with hypothesis j, +inf outside the gates.
  double pairCost(std::size_t i, const Hypothesis& h, const Eigen::Matrix2d& R) const noexcept {
    CvInnovation inn;
    if (ConstantVelocityKalman::innovation(pred[i], h.centroid, R, inn) != Status::kSuccess) {
      return kInf;
    }
    const double d = inn.y.norm();
    if (!(inn.mahalanobis2 <= gate_chi2) || !(d <= opt.gate_distance)) return kInf;
    return d + featureCost(tracks[i], h);
  }

  /// Optimal assignment of the tracks in `rows` to the unassigned hypotheses.
  void assign() noexcept {
    const int nr = static_cast<int>(rows.size());
    const int nc = static_cast<int>(hyps.size());
    if (nr == 0 || nc == 0) return;
    for (int r = 0; r < nr; ++r) {
      const auto i = static_cast<std::size_t>(rows[static_cast<std::size_t>(r)]);
      for (int j = 0; j < nc; ++j) {
        const Hypothesis& h = hyps[static_cast<std::size_t>(j)];
        cost[static_cast<std::size_t>(r * nc + j)] =
            hyp_track[static_cast<std::size_t>(j)] >= 0 ? kInf : pairCost(i, h, noise(h));
      }
    }
    AssignmentOptions ao;
    if (std::isinf(opt.unmatched_cost)) {
      ao.mode = AssignmentMode::kMaxMatchesMinCost;
    } else {
      ao.mode = AssignmentMode::kMinCostWithUnmatchedCost;
      ao.unmatched_cost = opt.unmatched_cost;
    }
    if (solver.solve(cost.data(), nr, nc, ao) != Status::kSuccess) return;
    for (int r = 0; r < nr; ++r) {
      const int j = solver.colOf(r);
      if (j < 0) continue;
      if (!std::isfinite(cost[static_cast<std::size_t>(r * nc + j)])) continue;
      const int i = rows[static_cast<std::size_t>(r)];
      track_hyp[static_cast<std::size_t>(i)] = j;
      hyp_track[static_cast<std::size_t>(j)] = i;
    }
  }

  /// How combine() places the centroid.
  enum class Combine {
    kPointWeighted,  ///< Point-weighted mean (a fragment of the same surface)
    kMidpoint,       ///< Midpoint of the two centroids (a leg pair)
    kKeepFirst,      ///< The first one's centroid (a torso absorbing its legs)
  };

  /// Merges hypothesis f into g.
  static void combine(Hypothesis& g, const Hypothesis& f, Combine mode) noexcept {
    const double wg = mode == Combine::kPointWeighted ? g.points : 1.0;
    const double wf = mode == Combine::kPointWeighted ? f.points
                      : mode == Combine::kMidpoint    ? 1.0
                                                      : 0.0;
    const double w = wg + wf;
    const Eigen::Vector2d c = (wg * g.centroid + wf * f.centroid) / w;
    g.raw_centroid = (wg * g.raw_centroid + wf * f.raw_centroid) / w;
    g.radius = std::max((g.centroid - c).norm() + g.radius, (f.centroid - c).norm() + f.radius);
    g.centroid = c;
    g.min_corner = g.min_corner.cwiseMin(f.min_corner);
    g.max_corner = g.max_corner.cwiseMax(f.max_corner);
    for (std::size_t s = 0; s < static_cast<std::size_t>(kMaxTrackingSensors); ++s) {
      const float a = g.features.density[s], b = f.features.density[s];
      if (!std::isfinite(a)) {
        g.features.density[s] = b;
      } else if (std::isfinite(b)) {
        g.features.density[s] = static_cast<float>((a * g.cells + b * f.cells) /
                                                   static_cast<double>(g.cells + f.cells));
      }
    }
    if (std::isfinite(f.height) && !(g.height >= f.height)) g.height = f.height;
    g.cells += f.cells;
    g.points += f.points;
    g.parts += f.parts;
  }

  /// Merges fragment f into hypothesis g (point-weighted).
  static void absorb(Hypothesis& g, const Hypothesis& f) noexcept {
    combine(g, f, Combine::kPointWeighted);
  }

  /// Farthest cell centre plus half a cell (the hypothesis radius adds half a cell diagonal).
  double bodyRadius(const Hypothesis& h) const noexcept {
    const double res = opt.grid.resolution;
    return std::max(0.0, h.radius - (0.5 * std::sqrt(2.0) - 0.5) * res);
  }

  void refreshDerived(Track& t) const noexcept {
    double r = opt.min_body_radius;
    for (float sr : t.sensor_radius) {
      if (std::isfinite(sr)) r = std::max(r, static_cast<double>(sr));
    }
    t.body_radius = r + opt.body_radius_margin;
    if (useImm()) {
      // The walking mode's velocity against zero, and the walking mode more probable than
      // moving_mode_probability: the mixture's covariance holds the spread between the modes,
      // which says how sure the filter is about the mode, not about the walking velocity.
      const CvState& walking = t.imm.mode[static_cast<std::size_t>(kImmWalking)];
      t.moving_statistic = ConstantVelocityKalman::velocityStatistic(walking);
      t.moving = t.imm.mu(kImmWalking) >= opt.moving_mode_probability &&
                 walking.velocity().norm() >= opt.min_moving_speed;
    } else {
      t.moving_statistic = ConstantVelocityKalman::velocityStatistic(t.state);
      // Hysteresis: a moving track stays moving while its velocity passes the looser test.
      t.moving = t.moving ? (std::isfinite(t.moving_statistic) &&
                             t.moving_statistic > moving_exit_chi2 &&
                             t.state.velocity().norm() >= opt.min_moving_speed)
                          : movingTest(t.state, t.moving_statistic);
    }
  }

  bool movingTest(const CvState& s, double statistic) const noexcept {
    return std::isfinite(statistic) && statistic > moving_chi2 &&
           s.velocity().norm() >= opt.min_moving_speed;
  }

  void applyHit(Track& t, const CvState& predicted, const ImmState& predicted_modes,
                const Hypothesis& h, bool shared, double stamp) noexcept {
    const Eigen::Matrix2d R = shared ? sharedNoise(h) : noise(h);
    if (useImm()) {
      ImmState s = predicted_modes;
      if (ImmFilter::update(s, h.centroid, R) != Status::kSuccess) return;
      t.imm = s;
      t.state = ImmFilter::combine(s);
    } else {
      CvState s = predicted;
      if (ConstantVelocityKalman::update(s, h.centroid, R) != Status::kSuccess) return;
      t.state = s;
    }
    t.last_update = stamp;
    ++t.hits;
    t.sensor_mask |= 1u << h.sensor;
    t.merged = shared;
    t.hit_history = (t.hit_history << 1) | 1u;
    ++t.counted_frames;
    if (!shared) {
      const double a = opt.feature_smoothing;
      for (std::size_t k = 0; k < static_cast<std::size_t>(kMaxTrackingSensors); ++k) {
        if (std::isfinite(h.features.density[k])) {
          t.features.density[k] = smooth(t.features.density[k], h.features.density[k], a);
        }
      }
      if (std::isfinite(h.height)) t.height = smooth(t.height, h.height, a);
      auto& sr = t.sensor_radius[static_cast<std::size_t>(h.sensor)];
      sr = smooth(sr, bodyRadius(h), a);
    }
    refreshDerived(t);
  }

  bool newTrack(const Hypothesis& h, double stamp) noexcept {
    std::size_t slot = tracks.size();
    if (tracks.size() >= static_cast<std::size_t>(opt.max_tracks)) {
      // Replace the tentative track with the fewest hits (the oldest among equals) among those
      // that had no hit in this frame.
      slot = tracks.size();
      for (std::size_t i = 0; i < tracks.size(); ++i) {
        if (tracks[i].confirmed() || tracks[i].last_update >= stamp) continue;
        if (slot == tracks.size() || tracks[i].hits < tracks[slot].hits ||
            (tracks[i].hits == tracks[slot].hits &&
             tracks[i].last_update < tracks[slot].last_update)) {
          slot = i;
        }
      }
      if (slot == tracks.size()) {
        ++stats.births_dropped;
        return false;
      }
    } else {
      tracks.emplace_back();  // capacity reserved: no allocation
    }
    Track& t = tracks[slot];
    t = Track();
    t.id = next_id++;
    t.state =
        ConstantVelocityKalman::initialize(stamp, h.centroid, noise(h), opt.initial_velocity_sigma);
    t.imm = ImmFilter::initialize(stamp, h.centroid, noise(h), opt.initial_velocity_sigma,
                                  opt.initial_standing_probability);
    t.first_stamp = stamp;
    t.last_update = stamp;
    t.hits = 1;
    t.sensor_mask = 1u << h.sensor;
    t.hit_history = 1u;
    t.counted_frames = 1;
    t.features = h.features;
    t.height = h.height;
    t.sensor_radius[static_cast<std::size_t>(h.sensor)] = static_cast<float>(bodyRadius(h));
    t.status = opt.confirm_hits <= 1 ? TrackStatus::kConfirmed : TrackStatus::kTentative;
    refreshDerived(t);
    ++stats.tracks_created;
    return true;
  }

  /// Duplicate tracks (TrackerOptions::duplicate_radius ...): a track near an older one with a
  /// similar velocity for duplicate_time is marked for deletion (last_update = -inf).
  void markDuplicates(double t) noexcept {
    const std::size_t n = tracks.size();
    for (std::size_t j = 0; j < n; ++j) {
      Track& tj = tracks[j];
      if (!std::isfinite(tj.last_update) || tj.last_update > t) continue;
      CvState pj;
      if (predictTrack(tj, t, pj) != Status::kSuccess) continue;
      bool duplicate = false;
      for (std::size_t i = 0; i < n && !duplicate; ++i) {
        const Track& ti = tracks[i];
        if (i == j || ti.id > tj.id || !std::isfinite(ti.last_update) || ti.last_update > t) {
          continue;
        }
        CvState pi;
        if (predictTrack(ti, t, pi) != Status::kSuccess) continue;
        duplicate = (pi.position() - pj.position()).norm() <= opt.duplicate_radius &&
                    (pi.velocity() - pj.velocity()).norm() <= opt.duplicate_speed_difference;
      }
      if (!duplicate) {
        tj.duplicate_since = kNaN;
      } else if (!std::isfinite(tj.duplicate_since)) {
        tj.duplicate_since = t;
      } else if (t - tj.duplicate_since >= opt.duplicate_time) {
        tj.last_update = -kInf;  // deleted below
      }
    }
  }

  void deleteExpired() noexcept {
    const double now = newest;
    auto dead = [&](const Track& t) {
      const double idle = now - t.last_update;
      return t.confirmed() ? idle > opt.coast_time : idle > opt.tentative_coast_time;
    };
    tracks.erase(std::remove_if(tracks.begin(), tracks.end(), dead), tracks.end());
  }

  /// Converts the frame into grid points; returns the number of robot points removed.
  template <typename Insert>
  void forEachPoint(const SensorFrame& frame, const Eigen::Isometry3d& pose,
                    Insert&& insert) const noexcept {
    if (const auto* scan = std::get_if<LaserScan>(&frame)) {
      for (std::size_t i = 0; i < scan->ranges.size(); ++i) {
        const double r = scan->ranges[i];
        if (!std::isfinite(r) || r < scan->range_min || r > scan->range_max) continue;
        const double a = scan->angle_min + static_cast<double>(i) * scan->angle_increment;
        insert(pose * Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.0), 1.0);
      }
    } else if (const auto* img = std::get_if<DepthImage>(&frame)) {
      const int stride = opt.depth_stride;
      const double w = static_cast<double>(stride) * stride;
      const CameraIntrinsics& k = img->intrinsics;
      for (int v = stride / 2; v < k.height; v += stride) {
        for (int u = stride / 2; u < k.width; u += stride) {
          const double d = img->at(u, v);
          if (!std::isfinite(d) || d <= 0.0 || d < img->range_min || d > img->range_max) continue;
          insert(pose * (k.ray(u, v) * d), w);
        }
      }
    } else if (const auto* cloud = std::get_if<PointCloud>(&frame)) {
      const auto stride = static_cast<std::size_t>(opt.cloud_stride);
      for (std::size_t i = 0; i < cloud->points.size(); i += stride) {
        const Eigen::Vector3d p = cloud->points[i].cast<double>();
        if (!p.allFinite()) continue;
        insert(pose * p, static_cast<double>(stride));
      }
    }
  }
};

Tracker::Tracker(std::vector<TrackingSensor> sensors, const TrackerOptions& o,
                 std::shared_ptr<const RobotModel> model) {
  checkOption(o.depth_stride >= 1, "depth_stride", o.depth_stride);
  checkOption(o.cloud_stride >= 1, "cloud_stride", o.cloud_stride);
  checkOption(std::isfinite(o.self_filter_padding) && o.self_filter_padding >= 0.0,
              "self_filter_padding", o.self_filter_padding);
  checkOption(std::isfinite(o.density_weight) && o.density_weight >= 0.0, "density_weight",
              o.density_weight);
  checkOption(std::isfinite(o.height_weight) && o.height_weight >= 0.0, "height_weight",
              o.height_weight);
  checkOption(std::isfinite(o.feature_cost_cap) && o.feature_cost_cap >= 0.0, "feature_cost_cap",
              o.feature_cost_cap);
  checkOption(o.feature_smoothing > 0.0 && o.feature_smoothing <= 1.0, "feature_smoothing",
              o.feature_smoothing);
  checkOption(o.gate_probability > 0.0 && o.gate_probability < 1.0, "gate_probability",
              o.gate_probability);
  checkOption(std::isfinite(o.gate_distance) && o.gate_distance > 0.0, "gate_distance",
              o.gate_distance);
  checkOption(!std::isnan(o.unmatched_cost) && o.unmatched_cost > 0.0, "unmatched_cost",
              o.unmatched_cost);
  checkOption(std::isfinite(o.acceleration_noise) && o.acceleration_noise >= 0.0,
              "acceleration_noise", o.acceleration_noise);
  checkOption(o.motion_model == MotionModel::kConstantVelocity ||
                  o.motion_model == MotionModel::kImm,
              "motion_model", static_cast<int>(o.motion_model));
  checkOption(std::isfinite(o.imm.standing_position_noise) && o.imm.standing_position_noise > 0.0,
              "imm.standing_position_noise", o.imm.standing_position_noise);
  checkOption(std::isfinite(o.imm.standing_velocity_sigma) && o.imm.standing_velocity_sigma > 0.0,
              "imm.standing_velocity_sigma", o.imm.standing_velocity_sigma);
  checkOption(std::isfinite(o.imm.walking_acceleration_noise) &&
                  o.imm.walking_acceleration_noise >= 0.0,
              "imm.walking_acceleration_noise", o.imm.walking_acceleration_noise);
  checkOption(std::isfinite(o.imm.standing_sojourn) && o.imm.standing_sojourn > 0.0,
              "imm.standing_sojourn", o.imm.standing_sojourn);
  checkOption(std::isfinite(o.imm.walking_sojourn) && o.imm.walking_sojourn > 0.0,
              "imm.walking_sojourn", o.imm.walking_sojourn);
  checkOption(o.moving_mode_probability >= 0.0 && o.moving_mode_probability <= 1.0,
              "moving_mode_probability", o.moving_mode_probability);
  checkOption(o.initial_standing_probability >= 0.0 && o.initial_standing_probability <= 1.0,
              "initial_standing_probability", o.initial_standing_probability);
  for (auto [name, v] : {std::pair<const char*, double>{"laser_sigma", o.laser_sigma},
                         {"depth_sigma", o.depth_sigma},
                         {"cloud_sigma", o.cloud_sigma},
                         {"initial_velocity_sigma", o.initial_velocity_sigma}}) {
    checkOption(std::isfinite(v) && v > 0.0, name, v);
  }
  for (auto [name, v] :
       {std::pair<const char*, double>{"laser_centroid_offset", o.laser_centroid_offset},
        {"depth_centroid_offset", o.depth_centroid_offset},
        {"cloud_centroid_offset", o.cloud_centroid_offset},
        {"split_radius", o.split_radius},
        {"merge_margin", o.merge_margin},
        {"merge_sigma_fraction", o.merge_sigma_fraction},
        {"min_moving_speed", o.min_moving_speed},
        {"prediction_horizon", o.prediction_horizon},
        {"k_sigma", o.k_sigma},
        {"min_body_radius", o.min_body_radius},
        {"leg_max_radius", o.leg_max_radius},
        {"leg_pair_distance", o.leg_pair_distance},
        {"leg_track_radius", o.leg_track_radius},
        {"single_leg_radius", o.single_leg_radius},
        {"torso_min_height", o.torso_min_height},
        {"person_radius", o.person_radius},
        {"duplicate_radius", o.duplicate_radius},
        {"duplicate_speed_difference", o.duplicate_speed_difference},
        {"duplicate_time", o.duplicate_time},
        {"body_radius_margin", o.body_radius_margin}}) {
    checkOption(std::isfinite(v) && v >= 0.0, name, v);
  }
  checkOption(std::isfinite(o.single_leg_sigma) && o.single_leg_sigma > 0.0, "single_leg_sigma",
              o.single_leg_sigma);
  checkOption(std::isfinite(o.birth_gate) && o.birth_gate >= o.split_radius, "birth_gate",
              o.birth_gate);
  checkOption(o.confirm_hits >= 1, "confirm_hits", o.confirm_hits);
  checkOption(o.confirm_window >= o.confirm_hits && o.confirm_window <= 32, "confirm_window",
              o.confirm_window);
  checkOption(std::isfinite(o.tentative_coast_time) && o.tentative_coast_time > 0.0,
              "tentative_coast_time", o.tentative_coast_time);
  checkOption(std::isfinite(o.coast_time) && o.coast_time > 0.0, "coast_time", o.coast_time);
  checkOption(o.max_tracks >= 1 && o.max_tracks <= 100000, "max_tracks", o.max_tracks);
  checkOption(std::isfinite(o.max_frame_age) && o.max_frame_age > 0.0, "max_frame_age",
              o.max_frame_age);
  checkOption(o.moving_significance > 0.0 && o.moving_significance < 1.0, "moving_significance",
              o.moving_significance);
  checkOption(o.moving_exit_significance >= o.moving_significance &&
                  o.moving_exit_significance < 1.0,
              "moving_exit_significance", o.moving_exit_significance);
  checkOption(std::isfinite(o.prediction_step) && o.prediction_step > 0.0 &&
                  o.prediction_horizon / o.prediction_step <= 10000.0,
              "prediction_step", o.prediction_step);

  std::vector<ObstacleGridSensor> gs;
  std::vector<double> sig;
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    TrackingSensor& s = sensors[i];
    const double def_sigma = s.kind == TrackingSensorKind::kLaser2D       ? o.laser_sigma
                             : s.kind == TrackingSensorKind::kDepthCamera ? o.depth_sigma
                                                                          : o.cloud_sigma;
    const double def_off = s.kind == TrackingSensorKind::kLaser2D       ? o.laser_centroid_offset
                           : s.kind == TrackingSensorKind::kDepthCamera ? o.depth_centroid_offset
                                                                        : o.cloud_centroid_offset;
    if (std::isnan(s.measurement_sigma)) s.measurement_sigma = def_sigma;
    if (std::isnan(s.centroid_offset)) s.centroid_offset = def_off;
    SAFEMANIP_CHECK(std::isfinite(s.measurement_sigma) && s.measurement_sigma > 0.0,
                    InvalidArgumentError, "tracking sensor '", s.id,
                    "': measurement_sigma must be positive, got ", s.measurement_sigma);
    gs.push_back({s.id, s.kind, s.centroid_offset});
    sig.push_back(s.measurement_sigma);
  }
  impl_ = std::make_unique<Impl>(std::move(sensors), o, std::move(gs), std::move(model));
  Impl& m = *impl_;
  m.sigma = std::move(sig);
  if (m.model) {
    PointClassifierOptions po;
    po.extra_padding = o.self_filter_padding;
    m.classifier = std::make_unique<RobotPointClassifier>(*m.model, po);
  }
  m.gate_chi2 = chiSquare2Quantile(o.gate_probability);
  m.moving_chi2 = chiSquare2Quantile(1.0 - o.moving_significance);
  m.moving_exit_chi2 = chiSquare2Quantile(1.0 - o.moving_exit_significance);
  const auto nt = static_cast<std::size_t>(o.max_tracks);
  const auto nh = static_cast<std::size_t>(o.grid.max_hypotheses);
  m.tracks.reserve(nt);
  m.hyps.reserve(nh);
  m.last_stamp.assign(m.sensors.size(), kNaN);
  m.pred.resize(nt);
  m.imm_pred.resize(nt);
  m.eligible.resize(nt);
  m.track_hyp.resize(nt);
  m.updated.resize(nt);
  m.rows.reserve(nt);
  m.hyp_track.resize(nh);
  m.hyp_shared.resize(nh);
  m.hyp_consumed.resize(nh);
  m.nearest.resize(nh);
  m.partner.resize(nh);
  m.owner.resize(nh);
  m.cost.resize(nt * nh);
  m.solver.reserve(o.max_tracks, o.grid.max_hypotheses);
}

Tracker::~Tracker() = default;
Tracker::Tracker(Tracker&&) noexcept = default;
Tracker& Tracker::operator=(Tracker&&) noexcept = default;

const TrackerOptions& Tracker::options() const noexcept { return impl_->opt; }
const std::vector<TrackingSensor>& Tracker::sensors() const noexcept { return impl_->sensors; }
int Tracker::sensorIndex(const std::string& id) const noexcept {
  return impl_->grid.sensorIndex(id);
}

void Tracker::setStaticFootprints(const std::vector<StaticFootprint>& footprints) {
  impl_->grid.setStaticFootprints(footprints);
}

void Tracker::setGraspTargets(const std::vector<GraspTarget>& targets) {
  SAFEMANIP_CHECK(impl_->classifier != nullptr, InvalidArgumentError,
                  "Tracker::setGraspTargets: the tracker has no robot model");
  impl_->classifier->setGraspTargets(targets);
}

Status Tracker::setGridCenter(const Eigen::Vector2d& center) noexcept {
  return impl_->grid.setCenter(center);
}

Status Tracker::processFrame(const SensorFrame& frame, const FrameContext& ctx) noexcept {
  Impl& m = *impl_;
  const SensorHeader& header = headerOf(frame);
  const int s = m.grid.sensorIndex(header.sensor_id);
  if (s < 0) {
    ++m.stats.frames_invalid;
    return Status::kInvalidInput;
  }
  const TrackingSensorKind kind = m.sensors[static_cast<std::size_t>(s)].kind;
  const bool type_ok = (kind == TrackingSensorKind::kLaser2D && frame.index() == 0) ||
                       (kind == TrackingSensorKind::kDepthCamera && frame.index() == 1) ||
                       (kind == TrackingSensorKind::kPointCloud3D && frame.index() == 2);
  const Eigen::Isometry3d pose =
      ctx.world_T_sensor != nullptr ? *ctx.world_T_sensor : header.world_T_sensor;
  // An empty point cloud is a valid frame that saw nothing (checkFrame rejects it).
  const auto* cloud = std::get_if<PointCloud>(&frame);
  const bool empty_cloud = cloud != nullptr && cloud->points.empty();
  if (!type_ok || !pose.matrix().allFinite() ||
      (empty_cloud ? !std::isfinite(header.stamp) : checkFrame(frame) != Status::kSuccess)) {
    ++m.stats.frames_invalid;
    return Status::kInvalidInput;
  }
  const double t = header.stamp;
  const double prev = m.last_stamp[static_cast<std::size_t>(s)];
  if ((std::isfinite(prev) && !(t > prev)) || t < m.newest - m.opt.max_frame_age) {
    ++m.stats.frames_stale;
    return Status::kStaleInput;
  }

  // Self-filter set-up.
  Status result = Status::kSuccess;
  bool filter = false;
  if (m.classifier) {
    if (ctx.kinematics != nullptr &&
        m.classifier->setConfiguration(*ctx.kinematics, ctx.attached) == Status::kSuccess) {
      filter = true;
    } else {
      result = Status::kApproximate;
    }
  }

  // Points into the sensor's layer.
  m.grid.beginFrame(s, t, pose.translation());
  const double floor_z = m.opt.grid.floor_z;
  const double h_min = m.opt.grid.min_obstacle_height, h_max = m.opt.grid.ceiling_height;
  std::uint64_t robot = 0, inserted = 0;
  m.forEachPoint(frame, pose, [&](const Eigen::Vector3d& p, double w) {
    const double h = p.z() - floor_z;
    if (!(h > h_min && h < h_max)) return;  // floor, ceiling, NaN: before the costly filter
    if (filter && m.classifier->classifyPoint(p) != PointLabel::kOther) {
      ++robot;
      return;
    }
    if (m.grid.addPoint(p, w)) ++inserted;
  });
  m.grid.endFrame();
  m.stats.points_robot += robot;
  m.stats.points_inserted += inserted;
  m.last_stamp[static_cast<std::size_t>(s)] = t;
  m.newest = std::max(m.newest, t);
  ++m.stats.frames_processed;
  m.grid.extractHypotheses(s, m.hyps);

  // Prediction of every track to the measurement time.
  const std::size_t nt = m.tracks.size();
  for (std::size_t i = 0; i < nt; ++i) {
    const Track& tr = m.tracks[i];
    m.eligible[i] = t >= tr.last_update;
    m.track_hyp[i] = -1;
    m.updated[i] = 0;
    if (m.eligible[i]) {
      if (m.predictTrack(tr, t, m.pred[i], &m.imm_pred[i]) != Status::kSuccess) m.eligible[i] = 0;
    } else {
      ++m.stats.late_updates_skipped;
    }
  }
  if (m.opt.group_person_parts) m.groupPersonParts(nt);
  const std::size_t nh = m.hyps.size();
  for (std::size_t j = 0; j < nh; ++j) {
    m.hyp_track[j] = -1;
    m.hyp_shared[j] = 0;
    m.hyp_consumed[j] = 0;
  }

  // Two-stage global assignment: confirmed tracks first, then tentative ones.
  for (int stage = 0; stage < 2; ++stage) {
    m.rows.clear();
    for (std::size_t i = 0; i < nt; ++i) {
      if (m.eligible[i] && (m.tracks[i].confirmed() == (stage == 0))) {
        m.rows.push_back(static_cast<int>(i));
      }
    }
    m.assign();
  }

  // Splits: unassigned fragments near an assigned hypothesis join it.
  for (std::size_t j = 0; j < nh; ++j) {
    if (m.hyp_track[j] >= 0) continue;
    double best = m.opt.split_radius;
    int g = -1;
    for (std::size_t k = 0; k < nh; ++k) {
      if (m.hyp_track[k] < 0) continue;
      const double d = (m.hyps[k].centroid - m.hyps[j].centroid).norm();
      if (d <= best) {
        best = d;
        g = static_cast<int>(k);
      }
    }
    if (g >= 0) {
      Impl::absorb(m.hyps[static_cast<std::size_t>(g)], m.hyps[j]);
      m.hyp_consumed[j] = 1;
    }
  }

  // Merges: an unassigned confirmed track inside a hypothesis assigned to another confirmed
  // track shares it; every sharer is updated with inflated noise.
  for (std::size_t i = 0; i < nt; ++i) {
    if (!m.eligible[i] || m.track_hyp[i] >= 0 || !m.tracks[i].confirmed()) continue;
    double best = kInf;
    int hb = -1;
    for (std::size_t j = 0; j < nh; ++j) {
      const int owner = m.hyp_track[j];
      if (owner < 0 || !m.tracks[static_cast<std::size_t>(owner)].confirmed()) continue;
      const Hypothesis& h = m.hyps[j];
      const double d = (m.pred[i].position() - h.centroid).norm();
      if (d > h.radius + m.opt.merge_margin || d >= best) continue;
      if (!std::isfinite(m.pairCost(i, h, m.sharedNoise(h)))) continue;
      best = d;
      hb = static_cast<int>(j);
    }
    if (hb >= 0) {
      m.track_hyp[i] = hb;
      m.hyp_shared[static_cast<std::size_t>(hb)] = 1;
    }
  }

  // Updates and misses.
  for (std::size_t i = 0; i < nt; ++i) {
    Track& tr = m.tracks[i];
    if (!m.eligible[i]) continue;
    const int j = m.track_hyp[i];
    if (j >= 0) {
      const Hypothesis& h = m.hyps[static_cast<std::size_t>(j)];
      m.applyHit(tr, m.pred[i], m.imm_pred[i], h, m.hyp_shared[static_cast<std::size_t>(j)] != 0,
                 t);
      m.updated[i] = 1;
    } else if ((tr.sensor_mask >> s) & 1u) {
      tr.hit_history <<= 1;  // a counting frame without a hit
      ++tr.counted_frames;
    }
  }
  // Confirmation (M of N) and failed tentative tracks.
  const int M = m.opt.confirm_hits, N = m.opt.confirm_window;
  const std::uint32_t window = N >= 32 ? ~0u : ((1u << N) - 1u);
  for (std::size_t i = 0; i < nt; ++i) {
    Track& tr = m.tracks[i];
    if (tr.confirmed()) continue;
    const int hits = popcount(tr.hit_history & window);
    if (hits >= M) {
      tr.status = TrackStatus::kConfirmed;
    } else if (hits + std::max(0, N - tr.counted_frames) < M) {
      tr.last_update = -kInf;  // cannot be confirmed any more: deleted below
    }
  }

  // Births from the remaining hypotheses.
  for (std::size_t j = 0; j < nh; ++j) {
    if (m.hyp_track[j] >= 0 || m.hyp_consumed[j]) continue;
    const Hypothesis& h = m.hyps[j];
    bool explained = false;
    for (std::size_t i = 0; i < m.tracks.size() && !explained; ++i) {
      const Track& tr = m.tracks[i];
      if (!std::isfinite(tr.last_update)) continue;
      const double gate = m.opt.birth_gate;
      if (i >= nt || m.updated[i]) {  // updated or born in this frame
        explained = (tr.position() - h.centroid).norm() <= gate;
      } else if (m.eligible[i]) {  // predicted to the frame's time
        explained = (m.pred[i].position() - h.centroid).norm() <= gate;
      } else {
        // A late frame: compare with the track retrodicted to the frame's time.
        CvState back;
        explained = m.predictTrack(tr, t, back) == Status::kSuccess &&
                    (back.position() - h.centroid).norm() <= gate;
      }
    }
    if (!explained) m.newTrack(h, t);
  }
  m.markDuplicates(t);
  m.deleteExpired();
  return result;
}

Status Tracker::advanceTo(double stamp) noexcept {
  if (!std::isfinite(stamp)) return Status::kInvalidInput;
  impl_->newest = std::max(impl_->newest, stamp);
  impl_->deleteExpired();
  return Status::kSuccess;
}

const std::vector<Track>& Tracker::tracks() const noexcept { return impl_->tracks; }

const Track* Tracker::findTrack(std::uint64_t id) const noexcept {
  for (const Track& t : impl_->tracks) {
    if (t.id == id) return &t;
  }
  return nullptr;
}

Status Tracker::trackStateAt(std::uint64_t id, double stamp, CvState& out) const noexcept {
  if (!std::isfinite(stamp)) return Status::kInvalidInput;
  const Track* t = findTrack(id);
  if (t == nullptr) return Status::kNoSolution;
  return impl_->predictTrack(*t, std::max(stamp, t->last_update), out);
}

Status Tracker::predict(double stamp, ObstaclePredictions& out) const noexcept {
  const Impl& m = *impl_;
  if (!std::isfinite(stamp)) return Status::kInvalidInput;
  const int steps =
      static_cast<int>(std::floor(m.opt.prediction_horizon / m.opt.prediction_step + 1e-9));
  std::size_t n = 0;
  for (const Track& t : m.tracks) {
    if (t.confirmed() || m.opt.predict_tentative) ++n;
  }
  try {
    out.obstacles.resize(n);
    for (auto& o : out.obstacles) o.footprints.resize(static_cast<std::size_t>(steps + 1));
  } catch (...) {
    return Status::kInvalidInput;
  }
  out.stamp = stamp;
  std::size_t k = 0;
  const double ceiling = m.opt.grid.ceiling_height;
  for (const Track& t : m.tracks) {
    if (!(t.confirmed() || m.opt.predict_tentative)) continue;
    ObstaclePrediction& o = out.obstacles[k++];
    o.track_id = t.id;
    CvState now;
    if (m.predictTrack(t, std::max(stamp, t.last_update), now) != Status::kSuccess)
      now = t.state;
    o.position = now.position();
    o.velocity = now.velocity();
    for (int i = 0; i <= steps; ++i) {
      FootprintAt& f = o.footprints[static_cast<std::size_t>(i)];
      f.time = stamp + i * m.opt.prediction_step;
      CvState p;
      if (m.predictFootprint(t, std::max(f.time, t.last_update), p) != Status::kSuccess)
        p = t.state;
      f.center = p.position();
      f.covariance = p.positionCovariance();
      f.body_radius = t.body_radius;
      covarianceEllipse(f.covariance, m.opt.k_sigma, f.semi_axes, f.orientation);
      f.radius = t.body_radius + f.semi_axes.x();
      f.height = std::isfinite(t.height) ? t.height : ceiling;
    }
  }
  return Status::kSuccess;
}

const std::vector<Hypothesis>& Tracker::lastHypotheses() const noexcept { return impl_->hyps; }
const ObstacleGrid& Tracker::grid() const noexcept { return impl_->grid; }
double Tracker::time() const noexcept { return impl_->newest; }
const TrackerStats& Tracker::stats() const noexcept { return impl_->stats; }

bool Tracker::isMoving(const CvState& state) const noexcept {
  return impl_->movingTest(state, ConstantVelocityKalman::velocityStatistic(state));
}

void Tracker::reset() {
  Impl& m = *impl_;
  m.tracks.clear();
  m.hyps.clear();
  m.grid.clear();
  std::fill(m.last_stamp.begin(), m.last_stamp.end(), kNaN);
  m.newest = -kInf;
}

}  // namespace safemanip
