// The tracking evaluation harness (see tracking_eval.hpp for the protocol).
#include "tracking/tracking_eval.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <variant>

#include "safemanip/core/error.hpp"
#include "safemanip/core/random.hpp"
#include "safemanip/core/resources.hpp"
#include "safemanip/core/robot_geometry.hpp"
#include "safemanip/sim/sim_world.hpp"
#include "safemanip/sim/top_view_svg.hpp"
#include "safemanip/tracking/assignment.hpp"
#include "safemanip/tracking/footprint_area.hpp"

namespace safemanip::eval {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;
/// Ids of different runs live in disjoint ranges: run index << kRunShift.
constexpr int kRunShift = 32;
/// Truth ids of static objects start here (bodies are 1 .. number of bodies).
constexpr ObjectId kStaticIdBase = 100000;

std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

/// A true footprint (centre, radius) of body `index` (people first, then trolleys) at time t.
void trueFootprint(const sim::SimWorld& world, std::size_t index, double t, Eigen::Vector2d& c,
                   double& r) {
  const std::size_t people = world.people().size();
  if (index < people) {
    const sim::PersonFootprint f = world.people()[index].footprintAt(t);
    c = f.center;
    r = f.radius;
  } else {
    const sim::TrolleyFootprint f = world.trolleys()[index - people].footprintAt(t);
    c = f.center;
    r = f.radius;
  }
}

/// True if some valid return of the frame hit body `index`; marks those bodies in `seen`.
void markVisible(const sim::LabelledFrame& lf, std::size_t people, std::vector<char>& seen) {
  const auto mark = [&](const sim::RayLabel& label) {
    if (!label.hit() || label.owner_index < 0) return;
    std::size_t body = 0;
    if (label.owner == sim::Owner::kPerson) {
      body = static_cast<std::size_t>(label.owner_index);
    } else if (label.owner == sim::Owner::kTrolley) {
      body = people + static_cast<std::size_t>(label.owner_index);
    } else {
      return;
    }
    if (body < seen.size()) seen[body] = 1;
  };
  if (const auto* scan = std::get_if<LaserScan>(&lf.frame)) {
    const std::size_t n = std::min(scan->ranges.size(), lf.labels.size());
    for (std::size_t i = 0; i < n; ++i) {
      const float r = scan->ranges[i];
      if (std::isfinite(r) && r >= scan->range_min && r <= scan->range_max) mark(lf.labels[i]);
    }
  } else if (const auto* image = std::get_if<DepthImage>(&lf.frame)) {
    const std::size_t n = std::min(image->depth.size(), lf.labels.size());
    for (std::size_t i = 0; i < n; ++i) {
      const float z = image->depth[i];
      if (std::isfinite(z) && z > 0.0f && z >= image->range_min && z <= image->range_max) {
        mark(lf.labels[i]);
      }
    }
  }
}

TrackingSensorKind kindOf(const sim::SensorSpec& spec) {
  return spec.type == sim::SensorType::kLaser ? TrackingSensorKind::kLaser2D
                                              : TrackingSensorKind::kDepthCamera;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

}  // namespace

// ---- scenes ----------------------------------------------------------------------------------

double BaseMotion::velocityAt(double t) const noexcept {
  if (speed == 0.0 || move_time <= 0.0) return 0.0;
  const double period = 2.0 * (move_time + stop_time);
  double phase = std::fmod(t, period);
  if (phase < 0.0) phase += period;
  if (phase < move_time) return speed;
  if (phase < move_time + stop_time) return 0.0;
  if (phase < 2.0 * move_time + stop_time) return -speed;
  return 0.0;
}

const std::vector<EvalScene>& evalScenes() {
  static const std::vector<EvalScene> scenes = [] {
    std::vector<EvalScene> s(5);
    s[0].name = "nominal";
    s[0].file = "scenes/tracking_nominal.yaml";
    s[0].duration = 12.0;
    s[1].name = "crowded";
    s[1].file = "scenes/tracking_crowded.yaml";
    s[1].duration = 12.0;
    s[2].name = "crossings";
    s[2].file = "scenes/tracking_crossings.yaml";
    s[2].duration = 12.0;
    s[3].name = "handover";
    s[3].file = "scenes/tracking_handover.yaml";
    s[3].duration = 14.0;
    s[4].name = "stop_and_go";
    s[4].file = "scenes/tracking_stop_and_go.yaml";
    s[4].duration = 14.0;
    s[4].base_motion = BaseMotion{0.3, 3.0, 2.0};
    return s;
  }();
  return scenes;
}

const EvalScene& evalScene(const std::string& name) {
  for (const EvalScene& s : evalScenes()) {
    if (s.name == name) return s;
  }
  std::string names;
  for (const EvalScene& s : evalScenes()) names += (names.empty() ? "" : ", ") + s.name;
  throw UnknownNameError("no evaluation scene '" + name + "' (scenes: " + names + ")");
}

sim::Scene variedScene(const sim::Scene& scene, std::uint64_t seed) {
  sim::Scene s = scene;
  if (seed == 0) return s;
  Rng rng(0x5eedULL * 1000003ULL + seed);
  for (sim::SensorSpec& sensor : s.sensors) sensor.seed = 1000 * seed + sensor.seed;
  s.robot.seed = 1000 * seed + s.robot.seed;
  const double speed_factor = rng.uniform(0.92, 1.08);
  const auto scale = [&](std::vector<sim::Waypoint>& path) {
    for (sim::Waypoint& w : path) w.speed = std::min(sim::kMaxPersonSpeed, w.speed * speed_factor);
  };
  for (sim::PersonSpec& p : s.people) {
    p.start += Eigen::Vector2d(rng.uniform(-0.15, 0.15), rng.uniform(-0.15, 0.15));
    p.start_time += rng.uniform(0.0, 0.8);
    scale(p.path);
  }
  for (sim::TrolleySpec& t : s.trolleys) {
    t.start += Eigen::Vector2d(rng.uniform(-0.15, 0.15), rng.uniform(-0.15, 0.15));
    scale(t.path);
  }
  return s;
}

std::vector<StaticFootprint> staticFootprints(const sim::Scene& scene) {
  std::vector<StaticFootprint> out;
  for (const sim::ObjectSpec& o : scene.objects) {
    if (o.kind == sim::ObjectKind::kFloor) continue;
    const Eigen::Matrix3d R = o.world_T_object.linear();
    StaticFootprint f;
    if (o.shape.type == ShapeType::kBox && std::abs(R(2, 2) - 1.0) < 1e-9) {
      f.center = o.world_T_object.translation().head<2>();
      f.size = o.shape.box_size.head<2>();
      f.yaw = std::atan2(R(1, 0), R(0, 0));
    } else {
      const std::vector<Eigen::Vector2d> outline = sim::floorOutline(o.shape, o.world_T_object);
      Eigen::AlignedBox2d box;
      for (const Eigen::Vector2d& p : outline) box.extend(p);
      if (box.isEmpty()) continue;
      f.center = box.center();
      f.size = box.sizes();
    }
    out.push_back(f);
  }
  return out;
}

double polygonDistance(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  if (poly.empty()) return kInf;
  if (poly.size() == 1) return (poly[0] - p).norm();
  bool inside = poly.size() >= 3;
  double best = kInf;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[(i + 1) % poly.size()];
    const Eigen::Vector2d ab = b - a;
    const double cross = ab.x() * (p.y() - a.y()) - ab.y() * (p.x() - a.x());
    if (cross < 0.0) inside = false;
    const double len2 = ab.squaredNorm();
    const double u = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (a + u * ab - p).norm());
  }
  return inside ? 0.0 : best;
}

// ---- scores ----------------------------------------------------------------------------------

double HorizonFigures::coverage() const noexcept {
  return samples > 0 ? static_cast<double>(inside) / static_cast<double>(samples) : kNaN;
}
double HorizonFigures::meanAreaRatio() const noexcept {
  return samples > 0 ? area_ratio_sum / static_cast<double>(samples) : kNaN;
}
namespace {
double medianOf(std::vector<float> v) {
  if (v.empty()) return kNaN;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  return v[mid];
}
}  // namespace
double HorizonFigures::medianAreaRatio() const { return medianOf(area_ratios); }
double HorizonFigures::ellipseCoverage() const noexcept {
  return samples > 0 ? static_cast<double>(inside_ellipse) / static_cast<double>(samples) : kNaN;
}
double HorizonFigures::medianEllipseAreaRatio() const { return medianOf(ellipse_area_ratios); }

double TrackerScore::velocityRmse() const noexcept {
  return velocity_samples > 0 ? std::sqrt(velocity_sq_error / static_cast<double>(velocity_samples))
                              : kNaN;
}
double TrackerScore::laggedTruthRmse() const noexcept {
  return velocity_samples > 0
             ? std::sqrt(lagged_truth_sq_error / static_cast<double>(velocity_samples))
             : kNaN;
}
double TrackerScore::splitRmse(int i) const noexcept {
  if (i < 0 || i >= 3 || split_samples[i] == 0) return kNaN;
  return std::sqrt(split_sq_error[i] / static_cast<double>(split_samples[i]));
}
double TrackerScore::laggedTruthF1(int i) const noexcept {
  if (i < 0 || i >= kLags) return kNaN;
  const double d = 2.0 * static_cast<double>(lag_tp[i]) + static_cast<double>(lag_fp[i] + lag_fn[i]);
  return d > 0.0 ? 2.0 * static_cast<double>(lag_tp[i]) / d : kNaN;
}
double TrackerScore::movingF1() const noexcept {
  const double d =
      2.0 * static_cast<double>(moving_tp) + static_cast<double>(moving_fp + moving_fn);
  return d > 0.0 ? 2.0 * static_cast<double>(moving_tp) / d : kNaN;
}
void TrackerScore::merge(const TrackerScore& o) {
  velocity_samples += o.velocity_samples;
  velocity_sq_error += o.velocity_sq_error;
  lagged_truth_sq_error += o.lagged_truth_sq_error;
  for (int i = 0; i < 3; ++i) {
    split_samples[i] += o.split_samples[i];
    split_sq_error[i] += o.split_sq_error[i];
  }
  for (int i = 0; i < kLags; ++i) {
    lag_tp[i] += o.lag_tp[i];
    lag_fp[i] += o.lag_fp[i];
    lag_fn[i] += o.lag_fn[i];
  }
  moving_tp += o.moving_tp;
  moving_fp += o.moving_fp;
  moving_fn += o.moving_fn;
  moving_tn += o.moving_tn;
  if (horizons.size() < o.horizons.size()) horizons.resize(o.horizons.size());
  for (std::size_t k = 0; k < o.horizons.size(); ++k) {
    HorizonFigures& h = horizons[k];
    h.horizon = o.horizons[k].horizon;
    h.samples += o.horizons[k].samples;
    h.inside += o.horizons[k].inside;
    h.area_ratio_sum += o.horizons[k].area_ratio_sum;
    h.area_ratios.insert(h.area_ratios.end(), o.horizons[k].area_ratios.begin(),
                         o.horizons[k].area_ratios.end());
    h.inside_ellipse += o.horizons[k].inside_ellipse;
    h.ellipse_area_ratios.insert(h.ellipse_area_ratios.end(),
                                 o.horizons[k].ellipse_area_ratios.begin(),
                                 o.horizons[k].ellipse_area_ratios.end());
  }
  for (int i = 0; i < 2; ++i) {
    bound_pairs[i].insert(bound_pairs[i].end(), o.bound_pairs[i].begin(), o.bound_pairs[i].end());
  }
  laser_ms.insert(laser_ms.end(), o.laser_ms.begin(), o.laser_ms.end());
  depth_ms.insert(depth_ms.end(), o.depth_ms.begin(), o.depth_ms.end());
  tracks_created += o.tracks_created;
  stats.frames_processed += o.stats.frames_processed;
  stats.frames_invalid += o.stats.frames_invalid;
  stats.frames_stale += o.stats.frames_stale;
  stats.tracks_created += o.stats.tracks_created;
  stats.births_dropped += o.stats.births_dropped;
  stats.late_updates_skipped += o.stats.late_updates_skipped;
  stats.points_robot += o.stats.points_robot;
  stats.points_inserted += o.stats.points_inserted;
}

// ---- bound of the predicted area -------------------------------------------------------------

namespace {

/// The smallest x with at least ceil(share n) of the values <= x.
double shareQuantile(std::vector<double> v, double share) {
  if (v.empty()) return kNaN;
  const auto need = static_cast<std::size_t>(std::ceil(share * static_cast<double>(v.size())));
  const std::size_t i = std::min(v.size() - 1, need == 0 ? 0 : need - 1);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(i), v.end());
  return v[i];
}

double medianOfDoubles(std::vector<double> v) {
  if (v.empty()) return kNaN;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  return v[mid];
}

/// A footprint about the origin (a pair's error is the true centre relative to the prediction).
FootprintAt pairFootprint(double body_radius, const Eigen::Vector2d& axes,
                          double orientation) {
  FootprintAt f;
  f.center = Eigen::Vector2d::Zero();
  f.body_radius = body_radius;
  f.semi_axes = axes;
  f.orientation = orientation;
  f.radius = body_radius + std::max(axes.x(), axes.y());
  return f;
}

/// Smallest parameter x in [0, 1e3] (bisection) with at least ceil(share n) pairs inside
/// make(pair, x); +inf if even 1e3 does not reach it. make must grow with x.
template <typename Make>
double fitParameter(const std::vector<PredictionPair>& pairs, double share, Make make) {
  const auto need = static_cast<std::int64_t>(std::ceil(share * static_cast<double>(pairs.size())));
  const auto enough = [&](double x) {
    std::int64_t in = 0;
    for (const PredictionPair& p : pairs) {
      if (footprintContainsDisc(make(p, x), p.error, p.true_radius)) ++in;
    }
    return in >= need;
  };
  double lo = 0.0, hi = 0.05;
  if (enough(lo)) return 0.0;
  while (!enough(hi)) {
    lo = hi;
    hi *= 2.0;
    if (hi > 1e3) return kInf;
  }
  for (int i = 0; i < 30; ++i) {
    const double mid = 0.5 * (lo + hi);
    (enough(mid) ? hi : lo) = mid;
  }
  return hi;
}

template <typename Make>
ShapeBound evaluateShape(const std::string& name, const std::vector<PredictionPair>& pairs,
                         double share, Make make, double aspect = 1.0) {
  ShapeBound b;
  b.shape = name;
  b.aspect = aspect;
  b.parameter = fitParameter(pairs, share, make);
  std::int64_t in = 0;
  std::vector<double> ratios;
  ratios.reserve(pairs.size());
  for (const PredictionPair& p : pairs) {
    const FootprintAt f = make(p, b.parameter);
    if (footprintContainsDisc(f, p.error, p.true_radius)) ++in;
    ratios.push_back(footprintArea(f) / (kPi * p.true_radius * p.true_radius));
  }
  b.coverage = pairs.empty() ? kNaN : static_cast<double>(in) / static_cast<double>(pairs.size());
  b.median_area_ratio = medianOfDoubles(ratios);
  return b;
}

double velocityAngle(const PredictionPair& p) {
  return p.velocity.norm() > 1e-9 ? std::atan2(p.velocity.y(), p.velocity.x()) : 0.0;
}

}  // namespace

PredictionBound predictionBound(const std::vector<PredictionPair>& pairs, double share) {
  PredictionBound b;
  b.pairs = static_cast<std::int64_t>(pairs.size());
  if (pairs.empty()) return b;
  std::vector<double> err, along, across, body_minus_true;
  std::int64_t below = 0;
  for (const PredictionPair& p : pairs) {
    err.push_back(p.error.norm());
    const double a = velocityAngle(p);
    const Eigen::Vector2d u(std::cos(a), std::sin(a));
    along.push_back(std::abs(p.error.dot(u)));
    across.push_back(std::abs(p.error.x() * u.y() - p.error.y() * u.x()));
    body_minus_true.push_back(p.body_radius - p.true_radius);
    if (p.body_radius < p.true_radius) ++below;
  }
  b.error_median = medianOfDoubles(err);
  b.error_p95 = shareQuantile(err, share);
  b.along_p95 = shareQuantile(along, share);
  b.across_p95 = shareQuantile(across, share);
  b.body_minus_true_median = medianOfDoubles(body_minus_true);
  b.body_below_true = static_cast<double>(below) / static_cast<double>(pairs.size());
  std::int64_t in_tracker = 0, in_true_radius = 0, in_true_centre = 0;
  for (const PredictionPair& p : pairs) {
    const Eigen::Vector2d& axes = p.semi_axes;
    const double angle = p.orientation;
    if (footprintContainsDisc(pairFootprint(p.body_radius, axes, angle), p.error, p.true_radius))
      ++in_tracker;
    if (footprintContainsDisc(pairFootprint(p.true_radius, axes, angle), p.error, p.true_radius))
      ++in_true_radius;
    if (footprintContainsDisc(pairFootprint(p.body_radius, axes, angle), Eigen::Vector2d::Zero(),
                              p.true_radius))
      ++in_true_centre;
  }
  const auto n = static_cast<double>(pairs.size());
  b.tracker_coverage = static_cast<double>(in_tracker) / n;
  b.true_radius_coverage = static_cast<double>(in_true_radius) / n;
  b.true_centre_coverage = static_cast<double>(in_true_centre) / n;

  const Eigen::Vector2d none = Eigen::Vector2d::Zero();
  b.shapes.push_back(evaluateShape("disc r_true + s", pairs, share,
                                   [&](const PredictionPair& p, double x) {
                                     return pairFootprint(p.true_radius + x, none, 0.0);
                                   }));
  b.shapes.push_back(evaluateShape("disc r_body + s", pairs, share,
                                   [&](const PredictionPair& p, double x) {
                                     return pairFootprint(p.body_radius + x, none, 0.0);
                                   }));
  b.shapes.push_back(evaluateShape(
      "disc r_body + k sqrt(lambda_max)", pairs, share, [&](const PredictionPair& p, double x) {
        Eigen::Vector2d axes;
        double angle = 0.0;
        covarianceEllipse(p.covariance, x, axes, angle);
        return pairFootprint(p.body_radius + axes.x(), none, 0.0);
      }));
  b.shapes.push_back(evaluateShape(
      "r_body + k-sigma ellipse", pairs, share, [&](const PredictionPair& p, double x) {
        Eigen::Vector2d axes;
        double angle = 0.0;
        covarianceEllipse(p.covariance, x, axes, angle);
        return pairFootprint(p.body_radius, axes, angle);
      }));
  b.shapes.push_back(evaluateShape(
      "r_true + k-sigma ellipse", pairs, share, [&](const PredictionPair& p, double x) {
        Eigen::Vector2d axes;
        double angle = 0.0;
        covarianceEllipse(p.covariance, x, axes, angle);
        return pairFootprint(p.true_radius, axes, angle);
      }));
  b.shapes.push_back(evaluateShape("tracker's ellipse, r_body + m", pairs, share,
                                   [&](const PredictionPair& p, double x) {
                                     return pairFootprint(p.body_radius + x, p.semi_axes,
                                                          p.orientation);
                                   }));
  // The best of velocity-aligned ellipses (semi-axes aspect x along, x across) about a disc.
  const auto best_velocity_ellipse = [&](const char* name, const std::vector<PredictionPair>& ps,
                                         double PredictionPair::*radius) {
    ShapeBound best;
    best.median_area_ratio = kInf;
    for (double aspect : {0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0}) {
      ShapeBound v = evaluateShape(
          name, ps, share,
          [&](const PredictionPair& p, double x) {
            return pairFootprint(p.*radius, Eigen::Vector2d(aspect * x, x), velocityAngle(p));
          },
          aspect);
      if (v.median_area_ratio < best.median_area_ratio) best = v;
    }
    return best;
  };
  b.shapes.push_back(
      best_velocity_ellipse("r_body + velocity ellipse", pairs, &PredictionPair::body_radius));

  // The constant-velocity oracle: its error in place of the tracker's, the true radius, the
  // velocity direction of the track (the truth's would be the same within the gate).
  std::vector<PredictionPair> oracle = pairs;
  std::vector<double> oracle_err;
  for (PredictionPair& p : oracle) {
    p.error = p.oracle_error;
    oracle_err.push_back(p.error.norm());
  }
  b.oracle_error_median = medianOfDoubles(oracle_err);
  b.oracle_error_p95 = shareQuantile(oracle_err, share);
  b.shapes.push_back(evaluateShape("CV oracle: disc r_true + s", oracle, share,
                                   [&](const PredictionPair& p, double x) {
                                     return pairFootprint(p.true_radius + x, none, 0.0);
                                   }));
  b.shapes.push_back(best_velocity_ellipse("CV oracle: r_true + velocity ellipse", oracle,
                                           &PredictionPair::true_radius));
  return b;
}

std::string toText(const PredictionBound& b) {
  std::ostringstream o;
  char line[256];
  std::snprintf(line, sizeof(line),
                "    %lld pairs; |centre error| median %.3f m, p95 %.3f m (along / across the "
                "velocity p95 %.3f / %.3f m); r_body - r_true median %+.3f m, r_body < r_true in "
                "%.1f %%\n",
                static_cast<long long>(b.pairs), b.error_median, b.error_p95, b.along_p95,
                b.across_p95, b.body_minus_true_median, 100.0 * b.body_below_true);
  o << line;
  std::snprintf(line, sizeof(line),
                "    constant-velocity oracle (true position and velocity now): |centre error| "
                "median %.3f m, p95 %.3f m\n",
                b.oracle_error_median, b.oracle_error_p95);
  o << line;
  std::snprintf(line, sizeof(line),
                "    the tracker's area (r_body + k-sigma ellipse) contains %.3f; with r_true for "
                "r_body %.3f; about the true centre %.3f\n",
                b.tracker_coverage, b.true_radius_coverage, b.true_centre_coverage);
  o << line;
  for (const ShapeBound& s : b.shapes) {
    std::snprintf(line, sizeof(line),
                  "    %-34s parameter %7.3f aspect %4.2f: inside %.3f, median area ratio %.2f\n",
                  s.shape.c_str(), s.parameter, s.aspect, s.coverage, s.median_area_ratio);
    o << line;
  }
  return o.str();
}

std::string toJson(const PredictionBound& b) {
  std::ostringstream o;
  o << "{\"pairs\": " << b.pairs << ", \"error_median\": " << number(b.error_median)
    << ", \"error_p95\": " << number(b.error_p95) << ", \"along_p95\": " << number(b.along_p95)
    << ", \"across_p95\": " << number(b.across_p95)
    << ", \"oracle_error_median\": " << number(b.oracle_error_median)
    << ", \"oracle_error_p95\": " << number(b.oracle_error_p95)
    << ", \"body_minus_true_median\": " << number(b.body_minus_true_median)
    << ", \"body_below_true\": " << number(b.body_below_true)
    << ", \"tracker_coverage\": " << number(b.tracker_coverage)
    << ", \"true_radius_coverage\": " << number(b.true_radius_coverage)
    << ", \"true_centre_coverage\": " << number(b.true_centre_coverage) << ", \"shapes\": [";
  for (std::size_t i = 0; i < b.shapes.size(); ++i) {
    const ShapeBound& s = b.shapes[i];
    o << (i ? ", " : "") << "{\"shape\": \"" << s.shape << "\", \"parameter\": "
      << number(s.parameter) << ", \"aspect\": " << number(s.aspect)
      << ", \"coverage\": " << number(s.coverage)
      << ", \"median_area_ratio\": " << number(s.median_area_ratio) << "}";
  }
  o << "]}";
  return o.str();
}

// ---- one run ---------------------------------------------------------------------------------

RunRecord runScene(const EvalScene& spec, std::uint64_t seed, const RunOptions& opt) {
  SAFEMANIP_CHECK(std::isfinite(opt.step) && opt.step > 0.0, InvalidArgumentError,
                  "RunOptions::step must be > 0, got ", opt.step);
  SAFEMANIP_CHECK(std::isfinite(opt.eval_period) && opt.eval_period > 0.0, InvalidArgumentError,
                  "RunOptions::eval_period must be > 0, got ", opt.eval_period);
  SAFEMANIP_CHECK(opt.camera_decimation >= 1, InvalidArgumentError,
                  "RunOptions::camera_decimation must be >= 1, got ", opt.camera_decimation);
  const auto wall_start = std::chrono::steady_clock::now();

  sim::Scene scene = variedScene(sim::loadScene(resourcePath(spec.file)), seed);
  const int dec = opt.camera_decimation;
  for (sim::SensorSpec& s : scene.sensors) {
    if (s.type != sim::SensorType::kDepthCamera || dec == 1) continue;
    CameraIntrinsics& k = s.camera.intrinsics;
    k.width /= dec;
    k.height /= dec;
    k.fx /= dec;
    k.fy /= dec;
    k.cx = (k.cx + 0.5) / dec - 0.5;
    k.cy = (k.cy + 0.5) / dec - 0.5;
  }
  sim::SimWorld world(scene);
  const RobotModel& model = world.model();
  sim::SimRobot& robot = world.robot();

  std::vector<TrackingSensor> sensors;
  for (const sim::SensorSpec& s : scene.sensors) {
    TrackingSensor t;
    t.id = s.id;
    t.kind = kindOf(s);
    sensors.push_back(t);
  }
  TrackerOptions options[2] = {opt.tracker, opt.baseline};
  for (TrackerOptions& o : options) o.depth_stride = std::max(1, o.depth_stride / dec);
  std::unique_ptr<Tracker> trackers[2];
  const std::vector<StaticFootprint> statics = staticFootprints(scene);
  for (int w = 0; w < 2; ++w) {
    trackers[w] = std::make_unique<Tracker>(sensors, options[w], robot.modelPtr());
    trackers[w]->setStaticFootprints(statics);
  }

  RunRecord rec;
  rec.scene = spec.name;
  rec.seed = seed;
  rec.spec = spec;
  rec.duration = opt.duration > 0.0 ? opt.duration : spec.duration;
  for (const sim::ObjectSpec& o : scene.objects) {
    if (o.kind == sim::ObjectKind::kFloor) continue;
    rec.static_outlines.push_back(sim::floorOutline(o.shape, o.world_T_object));
    rec.static_names.push_back(o.name);
  }

  const std::size_t people = world.people().size();
  const std::size_t bodies = people + world.trolleys().size();
  std::vector<double> last_seen(bodies, -kInf);
  std::vector<char> seen(bodies, 0);
  KinematicsData odom_data = model.makeData();
  Eigen::VectorXd command = Eigen::VectorXd::Zero(model.numJoints());
  Eigen::VectorXd q_odom;
  AssignmentSolver solver;
  ObstaclePredictions predictions;
  const MotOptions& mot = opt.mot;

  const auto steps = static_cast<long>(std::llround(rec.duration / opt.step));
  double next_eval = opt.eval_start;
  for (long k = 0; k < steps; ++k) {
    if (robot.hasPlanarBase()) {
      command[robot.baseXJoint()] = spec.base_motion.velocityAt(world.time());
    }
    const Status st = world.step(opt.step, command);
    SAFEMANIP_CHECK(st != Status::kInvalidInput, InvalidArgumentError,
                    "simulator step rejected at t = ", world.time());
    std::vector<sim::LabelledFrame> frames = world.pollSensors();
    if (!frames.empty()) {
      // The robot as the odometry reports it: kinematics for the self-filter, sensor poses.
      q_odom = robot.position();
      const sim::BaseOdometry& odom = robot.odometry();
      if (robot.hasPlanarBase()) {
        q_odom[robot.baseXJoint()] = odom.pose.x();
        q_odom[robot.baseYJoint()] = odom.pose.y();
        q_odom[robot.baseYawJoint()] = odom.pose.z();
      }
      model.forwardKinematics(q_odom, odom_data);
      const Eigen::Isometry3d odom_T_true =
          odom.world_T_base() * robot.exactOdometry().world_T_base().inverse();
      for (const sim::LabelledFrame& lf : frames) {
        std::fill(seen.begin(), seen.end(), 0);
        markVisible(lf, people, seen);
        const bool laser = std::holds_alternative<LaserScan>(lf.frame);
        const SensorHeader& header =
            laser ? std::get<LaserScan>(lf.frame).header : std::get<DepthImage>(lf.frame).header;
        for (std::size_t b = 0; b < bodies; ++b) {
          if (seen[b]) last_seen[b] = std::max(last_seen[b], header.stamp);
        }
        const Eigen::Isometry3d world_T_sensor = odom_T_true * header.world_T_sensor;
        FrameContext ctx;
        ctx.kinematics = &odom_data;
        ctx.attached = &robot.attachedObjects();
        ctx.world_T_sensor = &world_T_sensor;
        for (int w = 0; w < 2; ++w) {
          const auto t0 = std::chrono::steady_clock::now();
          trackers[w]->processFrame(lf.frame, ctx);
          const double ms =
              std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                  .count();
          (laser ? rec.score[w].laser_ms : rec.score[w].depth_ms).push_back(ms);
        }
        (laser ? rec.laser_frames : rec.depth_frames) += 1;
      }
    }

    const double t = world.time();
    if (t + 1e-9 < next_eval) continue;
    next_eval += opt.eval_period;

    EvalFrame frame;
    frame.time = t;
    frame.robot_pose = robot.exactOdometry().pose;
    const sim::GroundTruth truth = world.truth();
    for (std::size_t b = 0; b < bodies; ++b) {
      const sim::BodyTruth& bt = truth.bodies[b];
      EvalBody e;
      e.name = bt.name;
      e.is_person = bt.is_person;
      e.position = bt.position;
      e.velocity = bt.velocity;
      e.radius = bt.footprint_radius;
      e.in_area = spec.inArea(bt.position);
      e.visible = t - last_seen[b] <= opt.eval_period + 1e-9;
      frame.bodies.push_back(e);
    }
    for (int w = 0; w < 2; ++w) {
      Tracker& tracker = *trackers[w];
      TrackerScore& score = rec.score[w];
      tracker.predict(t, predictions);
      for (const ObstaclePrediction& ob : predictions.obstacles) {
        const Track* track = tracker.findTrack(ob.track_id);
        if (track == nullptr || !track->confirmed()) continue;
        CvState state;
        if (tracker.trackStateAt(ob.track_id, t, state) != Status::kSuccess) continue;
        EvalTrack et;
        et.id = ob.track_id;
        et.position = state.position();
        et.velocity = state.velocity();
        et.moving = track->moving;
        et.in_area = spec.inArea(et.position) && et.position.allFinite();
        if (opt.record_picture) et.footprints = ob.footprints;
        frame.tracks[w].push_back(et);
      }
      // Pairs of counted truths and in-area tracks for velocity, classification, prediction.
      std::vector<int> rows, cols;
      for (std::size_t b = 0; b < bodies; ++b) {
        if (frame.bodies[b].in_area) rows.push_back(static_cast<int>(b));
      }
      for (std::size_t j = 0; j < frame.tracks[w].size(); ++j) {
        if (frame.tracks[w][j].in_area) cols.push_back(static_cast<int>(j));
      }
      Eigen::MatrixXd cost(static_cast<Eigen::Index>(rows.size()),
                           static_cast<Eigen::Index>(cols.size()));
      for (std::size_t i = 0; i < rows.size(); ++i) {
        for (std::size_t j = 0; j < cols.size(); ++j) {
          const double d = (frame.bodies[static_cast<std::size_t>(rows[i])].position -
                            frame.tracks[w][static_cast<std::size_t>(cols[j])].position)
                               .norm();
          cost(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
              d < mot.match_threshold ? d : kInf;
        }
      }
      if (solver.solve(cost) != Status::kSuccess) continue;
      for (std::size_t i = 0; i < rows.size(); ++i) {
        const int j = solver.colOf(static_cast<int>(i));
        if (j == AssignmentSolver::kUnmatched) continue;
        const auto b = static_cast<std::size_t>(rows[i]);
        const EvalBody& body = frame.bodies[b];
        const EvalTrack& et =
            frame.tracks[w][static_cast<std::size_t>(cols[static_cast<std::size_t>(j)])];
        score.velocity_sq_error += (et.velocity - body.velocity).squaredNorm();
        {
          int situation = 2;
          if (!body.visible) {
            situation = 0;
          } else {
            for (std::size_t back = 1; back <= 5 && back <= rec.frames.size(); ++back) {
              const Eigen::Vector2d& then = rec.frames[rec.frames.size() - back].bodies[b].velocity;
              if ((then - body.velocity).norm() > 0.3) situation = 1;
            }
          }
          ++score.split_samples[situation];
          score.split_sq_error[situation] += (et.velocity - body.velocity).squaredNorm();
        }
        if (!rec.frames.empty()) {
          score.lagged_truth_sq_error +=
              (rec.frames.back().bodies[b].velocity - body.velocity).squaredNorm();
        }
        ++score.velocity_samples;
        const bool truly_moving = body.velocity.norm() >= opt.moving_speed_threshold;
        if (truly_moving && et.moving) ++score.moving_tp;
        if (!truly_moving && et.moving) ++score.moving_fp;
        if (truly_moving && !et.moving) ++score.moving_fn;
        if (!truly_moving && !et.moving) ++score.moving_tn;
        for (int l = 0; l < TrackerScore::kLags; ++l) {
          const auto lag = static_cast<std::size_t>(TrackerScore::kLagFrames[l]);
          if (rec.frames.size() < lag) continue;
          const bool then_moving = rec.frames[rec.frames.size() - lag].bodies[b].velocity.norm() >=
                                   opt.moving_speed_threshold;
          if (truly_moving && then_moving) ++score.lag_tp[l];
          if (!truly_moving && then_moving) ++score.lag_fp[l];
          if (truly_moving && !then_moving) ++score.lag_fn[l];
        }
        const ObstaclePrediction* ob = nullptr;
        for (const ObstaclePrediction& o : predictions.obstacles) {
          if (o.track_id == et.id) ob = &o;
        }
        if (ob == nullptr) continue;
        if (score.horizons.size() < ob->footprints.size())
          score.horizons.resize(ob->footprints.size());
        for (std::size_t f = 0; f < ob->footprints.size(); ++f) {
          const FootprintAt& fp = ob->footprints[f];
          Eigen::Vector2d c;
          double r = 0.0;
          trueFootprint(world, b, fp.time, c, r);
          HorizonFigures& h = score.horizons[f];
          h.horizon = std::round((fp.time - t) * 1000.0) / 1000.0;
          ++h.samples;
          if ((fp.center - c).norm() + r <= fp.radius) ++h.inside;
          const double ratio = r > 0.0 ? (fp.radius * fp.radius) / (r * r) : kInf;
          h.area_ratio_sum += ratio;
          h.area_ratios.push_back(static_cast<float>(ratio));
          if (footprintContainsDisc(fp, c, r)) ++h.inside_ellipse;
          h.ellipse_area_ratios.push_back(
              static_cast<float>(r > 0.0 ? footprintArea(fp) / (kPi * r * r) : kInf));
          const int bound_index = f == 0 ? 0 : (std::abs(h.horizon - 0.5) < 1e-6 ? 1 : -1);
          if (bound_index >= 0) {
            PredictionPair pair;
            pair.error = c - fp.center;
            pair.true_radius = r;
            pair.body_radius = fp.body_radius;
            pair.covariance = fp.covariance;
            pair.semi_axes = fp.semi_axes;
            pair.orientation = fp.orientation;
            pair.velocity = ob->velocity;
            pair.oracle_error = c - (body.position + body.velocity * (fp.time - t));
            score.bound_pairs[bound_index].push_back(pair);
          }
        }
      }
    }
    rec.frames.push_back(std::move(frame));
  }
  for (int w = 0; w < 2; ++w) {
    rec.score[w].stats = trackers[w]->stats();
    rec.score[w].tracks_created = trackers[w]->stats().tracks_created;
  }
  for (const PlacedShape& ps : robot.placedShapes()) {
    rec.robot_outlines.push_back(sim::floorOutline(*ps.shape, ps.world_T_shape));
  }
  rec.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return rec;
}

// ---- metrics over runs -----------------------------------------------------------------------

MotMetrics scoreRuns(const std::vector<const RunRecord*>& runs, int which, bool visible_only,
                     const MotOptions& options) {
  SAFEMANIP_CHECK(which == 0 || which == 1, InvalidArgumentError,
                  "scoreRuns: tracker index must be 0 or 1, got ", which);
  MotAccumulator acc(options);
  std::vector<ObjectId> truth_ids, hyp_ids;
  std::vector<bool> ignored;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const RunRecord& run = *runs[r];
    const ObjectId base = static_cast<ObjectId>(r) << kRunShift;
    for (const EvalFrame& f : run.frames) {
      truth_ids.clear();
      hyp_ids.clear();
      ignored.clear();
      std::vector<const EvalTrack*> tracks;
      for (const EvalTrack& t : f.tracks[which]) {
        if (!t.in_area) continue;
        tracks.push_back(&t);
        hyp_ids.push_back(base + static_cast<ObjectId>(t.id));
      }
      const std::size_t nb = f.bodies.size(), ns = run.static_outlines.size();
      Eigen::MatrixXd d(static_cast<Eigen::Index>(nb + ns),
                        static_cast<Eigen::Index>(tracks.size()));
      for (std::size_t b = 0; b < nb; ++b) {
        truth_ids.push_back(base + static_cast<ObjectId>(b) + 1);
        const EvalBody& body = f.bodies[b];
        ignored.push_back(!body.in_area || (visible_only && !body.visible));
        for (std::size_t j = 0; j < tracks.size(); ++j) {
          d(static_cast<Eigen::Index>(b), static_cast<Eigen::Index>(j)) =
              (body.position - tracks[j]->position).norm();
        }
      }
      for (std::size_t s = 0; s < ns; ++s) {
        truth_ids.push_back(base + kStaticIdBase + static_cast<ObjectId>(s));
        ignored.push_back(true);
        for (std::size_t j = 0; j < tracks.size(); ++j) {
          d(static_cast<Eigen::Index>(nb + s), static_cast<Eigen::Index>(j)) =
              polygonDistance(run.static_outlines[s], tracks[j]->position);
        }
      }
      acc.addFrame(truth_ids, hyp_ids, d, ignored);
    }
  }
  return acc.compute();
}

std::vector<SwitchEvent> switchEvents(const RunRecord& run, int which, const MotOptions& options) {
  SAFEMANIP_CHECK(which == 0 || which == 1, InvalidArgumentError,
                  "switchEvents: tracker index must be 0 or 1, got ", which);
  const double threshold = options.match_threshold;
  std::vector<SwitchEvent> events;
  if (run.frames.empty()) return events;
  const std::size_t nb = run.frames.front().bodies.size();
  std::vector<std::uint64_t> last_track(nb, 0);  // 0: never matched
  std::vector<double> last_time(nb, 0.0);
  std::vector<int> last_frame(nb, -1);
  AssignmentSolver solver;
  for (std::size_t k = 0; k < run.frames.size(); ++k) {
    const EvalFrame& f = run.frames[k];
    std::vector<const EvalTrack*> tracks;
    for (const EvalTrack& t : f.tracks[which]) {
      if (t.in_area) tracks.push_back(&t);
    }
    const auto findTrack = [&](std::uint64_t id) -> int {
      for (std::size_t j = 0; j < tracks.size(); ++j) {
        if (tracks[j]->id == id) return static_cast<int>(j);
      }
      return -1;
    };
    const auto dist = [&](std::size_t b, std::size_t j) {
      return (f.bodies[b].position - tracks[j]->position).norm();
    };
    std::vector<int> match(nb, -1);
    std::vector<bool> used(tracks.size(), false);
    // Keep the previous correspondences that are still within the threshold.
    for (std::size_t b = 0; b < nb; ++b) {
      if (!f.bodies[b].in_area || last_track[b] == 0 || last_frame[b] != static_cast<int>(k) - 1) {
        continue;
      }
      const int j = findTrack(last_track[b]);
      if (j >= 0 && !used[static_cast<std::size_t>(j)] && dist(b, static_cast<std::size_t>(j)) <
                                                              threshold) {
        match[b] = j;
        used[static_cast<std::size_t>(j)] = true;
      }
    }
    // The rest by optimal assignment.
    std::vector<std::size_t> rows, cols;
    for (std::size_t b = 0; b < nb; ++b) {
      if (f.bodies[b].in_area && match[b] < 0) rows.push_back(b);
    }
    for (std::size_t j = 0; j < tracks.size(); ++j) {
      if (!used[j]) cols.push_back(j);
    }
    Eigen::MatrixXd cost(static_cast<Eigen::Index>(rows.size()),
                         static_cast<Eigen::Index>(cols.size()));
    for (std::size_t r = 0; r < rows.size(); ++r) {
      for (std::size_t c = 0; c < cols.size(); ++c) {
        const double d = dist(rows[r], cols[c]);
        cost(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = d < threshold ? d : kInf;
      }
    }
    AssignmentOptions ao;
    ao.mode = AssignmentMode::kMaxMatchesMinCost;
    if (!rows.empty() && !cols.empty() && solver.solve(cost, ao) == Status::kSuccess) {
      for (std::size_t r = 0; r < rows.size(); ++r) {
        const int c = solver.colOf(static_cast<int>(r));
        if (c >= 0) match[rows[r]] = static_cast<int>(cols[static_cast<std::size_t>(c)]);
      }
    }
    // Switches.
    for (std::size_t b = 0; b < nb; ++b) {
      if (match[b] < 0) continue;
      const EvalTrack& now = *tracks[static_cast<std::size_t>(match[b])];
      if (last_track[b] != 0 && now.id != last_track[b]) {
        SwitchEvent e;
        e.seed = run.seed;
        e.time = f.time;
        e.last_time = last_time[b];
        e.body = f.bodies[b].name;
        e.old_track = last_track[b];
        e.new_track = now.id;
        e.new_distance = dist(b, static_cast<std::size_t>(match[b]));
        e.body_speed = f.bodies[b].velocity.norm();
        e.track_speed = now.velocity.norm();
        e.nearest_body = kInf;
        for (std::size_t c = 0; c < nb; ++c) {
          if (c != b) {
            e.nearest_body =
                std::min(e.nearest_body, (f.bodies[c].position - f.bodies[b].position).norm());
          }
        }
        const int old_j = findTrack(e.old_track);
        e.old_distance = old_j >= 0 ? dist(b, static_cast<std::size_t>(old_j)) : kNaN;
        if (old_j >= 0) {
          int holder = -1;
          for (std::size_t c = 0; c < nb; ++c) {
            if (c != b && match[c] == old_j) holder = static_cast<int>(c);
          }
          if (holder >= 0) {
            e.other_body = f.bodies[static_cast<std::size_t>(holder)].name;
            e.cause = last_track[static_cast<std::size_t>(holder)] == now.id ? "exchange" : "taken";
          } else {
            e.cause = "drift";
          }
        } else {
          bool unseen = false;
          const int from = std::max(last_frame[b], 0);
          for (int i = from + 1; i <= static_cast<int>(k); ++i) {
            unseen = unseen || !run.frames[static_cast<std::size_t>(i)].bodies[b].visible;
          }
          e.cause = unseen ? "occlusion" : "deleted";
        }
        events.push_back(std::move(e));
      }
      last_track[b] = now.id;
      last_time[b] = f.time;
      last_frame[b] = static_cast<int>(k);
    }
  }
  return events;
}

SceneFigures sceneFigures(const std::vector<RunRecord>& runs, const MotOptions& options) {
  SceneFigures f;
  if (runs.empty()) return f;
  f.scene = runs.front().scene;
  f.seeds = static_cast<int>(runs.size());
  f.duration = runs.front().duration;
  std::vector<const RunRecord*> ptrs;
  for (const RunRecord& r : runs) {
    ptrs.push_back(&r);
    f.wall_seconds += r.wall_seconds;
  }
  for (int w = 0; w < 2; ++w) {
    f.all[w] = scoreRuns(ptrs, w, false, options);
    f.visible[w] = scoreRuns(ptrs, w, true, options);
    f.mota_min[w] = kInf;
    f.mota_max[w] = -kInf;
    for (const RunRecord& r : runs) {
      f.score[w].merge(r.score[w]);
      const double mota = scoreRuns({&r}, w, false, options).mota;
      if (std::isfinite(mota)) {
        f.mota_min[w] = std::min(f.mota_min[w], mota);
        f.mota_max[w] = std::max(f.mota_max[w], mota);
      }
    }
  }
  return f;
}

// ---- output ----------------------------------------------------------------------------------

std::string toJson(const SceneFigures& f) {
  std::ostringstream o;
  o << "{\"scene\": \"" << f.scene << "\", \"seeds\": " << f.seeds
    << ", \"duration\": " << number(f.duration) << ", \"wall_seconds\": " << number(f.wall_seconds)
    << ", \"trackers\": {";
  for (int w = 0; w < 2; ++w) {
    const TrackerScore& s = f.score[w];
    o << (w ? ", " : "") << '"' << (w == 0 ? "features" : "baseline") << "\": {";
    o << "\"all\": " << toJson(f.all[w]) << ", \"visible\": " << toJson(f.visible[w]);
    o << ", \"mota_min_seed\": " << number(f.mota_min[w])
      << ", \"mota_max_seed\": " << number(f.mota_max[w]);
    o << ", \"velocity_rmse\": " << number(s.velocityRmse())
      << ", \"velocity_rmse_truth_0.1s_late\": " << number(s.laggedTruthRmse())
      << ", \"velocity_samples\": " << s.velocity_samples;
    o << ", \"moving\": {\"tp\": " << s.moving_tp << ", \"fp\": " << s.moving_fp
      << ", \"fn\": " << s.moving_fn << ", \"tn\": " << s.moving_tn
      << ", \"f1\": " << number(s.movingF1()) << "}";
    o << ", \"velocity_split\": {";
    static const char* const kSplit[] = {"not_visible", "changing", "steady"};
    for (int i = 0; i < 3; ++i) {
      o << (i ? ", " : "") << "\"" << kSplit[i] << "\": {\"samples\": " << s.split_samples[i]
        << ", \"rmse\": " << number(s.splitRmse(i)) << "}";
    }
    o << "}";
    o << ", \"moving_f1_truth_late\": {";
    for (int l = 0; l < TrackerScore::kLags; ++l) {
      o << (l ? ", " : "") << "\"" << number(0.1 * TrackerScore::kLagFrames[l])
        << "\": " << number(s.laggedTruthF1(l));
    }
    o << "}";
    o << ", \"prediction\": [";
    for (std::size_t k = 0; k < s.horizons.size(); ++k) {
      const HorizonFigures& h = s.horizons[k];
      o << (k ? ", " : "") << "{\"horizon\": " << number(h.horizon)
        << ", \"samples\": " << h.samples << ", \"coverage\": " << number(h.coverage())
        << ", \"area_ratio_mean\": " << number(h.meanAreaRatio())
        << ", \"area_ratio_median\": " << number(h.medianAreaRatio())
        << ", \"ellipse_coverage\": " << number(h.ellipseCoverage())
        << ", \"ellipse_area_ratio_median\": " << number(h.medianEllipseAreaRatio()) << "}";
    }
    o << "]";
    o << ", \"bound_0.0\": " << toJson(predictionBound(s.bound_pairs[0]))
      << ", \"bound_0.5\": " << toJson(predictionBound(s.bound_pairs[1]));
    o << ", \"laser_update_ms\": {\"frames\": " << s.laser_ms.size()
      << ", \"p50\": " << number(percentile(s.laser_ms, 0.5))
      << ", \"p99\": " << number(percentile(s.laser_ms, 0.99)) << "}";
    o << ", \"depth_update_ms\": {\"frames\": " << s.depth_ms.size()
      << ", \"p50\": " << number(percentile(s.depth_ms, 0.5))
      << ", \"p99\": " << number(percentile(s.depth_ms, 0.99)) << "}";
    o << ", \"tracks_created\": " << s.tracks_created;
    o << ", \"tracker_stats\": {\"frames_processed\": " << s.stats.frames_processed
      << ", \"frames_invalid\": " << s.stats.frames_invalid
      << ", \"frames_stale\": " << s.stats.frames_stale
      << ", \"births_dropped\": " << s.stats.births_dropped
      << ", \"points_robot\": " << s.stats.points_robot
      << ", \"points_inserted\": " << s.stats.points_inserted << "}}";
  }
  o << "}}";
  return o.str();
}

namespace {

const HorizonFigures* horizonAt(const TrackerScore& s, double horizon) {
  for (const HorizonFigures& h : s.horizons) {
    if (std::abs(h.horizon - horizon) < 1e-6) return &h;
  }
  return nullptr;
}

}  // namespace

std::string table(const SceneFigures& f) {
  std::ostringstream o;
  char line[256];
  std::snprintf(line, sizeof(line), "scene %s: %d seeds x %.1f s simulated, %.1f s wall\n",
                f.scene.c_str(), f.seeds, f.duration, f.wall_seconds);
  o << line;
  std::snprintf(line, sizeof(line), "  %-34s %12s %12s   %s\n", "", "features", "baseline",
                "target");
  o << line;
  const auto row = [&](const char* name, double a, double b, const char* target,
                       const char* fmt = "%12.3f") {
    char fa[32], fb[32];
    std::snprintf(fa, sizeof(fa), fmt, a);
    std::snprintf(fb, sizeof(fb), fmt, b);
    if (!std::isfinite(a)) std::snprintf(fa, sizeof(fa), "%12s", "-");
    if (!std::isfinite(b)) std::snprintf(fb, sizeof(fb), "%12s", "-");
    std::snprintf(line, sizeof(line), "  %-34s %s %s   %s\n", name, fa, fb, target);
    o << line;
  };
  const auto count = [&](const char* name, std::int64_t a, std::int64_t b, const char* target) {
    row(name, static_cast<double>(a), static_cast<double>(b), target, "%12.0f");
  };
  const bool nominal = f.scene == "nominal", crowded = f.scene == "crowded";
  const bool idsw = f.scene == "crossings" || f.scene == "handover";
  row("MOTA (all)", f.all[0].mota, f.all[1].mota, nominal ? ">= 0.95" : (crowded ? ">= 0.85" : ""));
  row("MOTA (visible)", f.visible[0].mota, f.visible[1].mota, "");
  row("MOTA worst / best seed (all)", f.mota_min[0], f.mota_min[1], "");
  row("", f.mota_max[0], f.mota_max[1], "");
  row("MOTP [m] (all)", f.all[0].motp, f.all[1].motp, "<= 0.08");
  row("HOTA (all)", f.all[0].hota, f.all[1].hota, nominal ? ">= 0.80" : "");
  row("HOTA (visible)", f.visible[0].hota, f.visible[1].hota, "");
  row("DetA / AssA (all)", f.all[0].deta, f.all[1].deta, "");
  row("", f.all[0].assa, f.all[1].assa, "");
  row("IDF1 (all)", f.all[0].idf1, f.all[1].idf1, "");
  count("ID switches (all)", f.all[0].id_switches, f.all[1].id_switches,
        idsw ? "features <= 0.7 x baseline" : "");
  count("ID switches (visible)", f.visible[0].id_switches, f.visible[1].id_switches, "");
  count("FP / FN (all)", f.all[0].false_positives, f.all[1].false_positives, "");
  count("", f.all[0].false_negatives, f.all[1].false_negatives, "");
  count("truth points (all / visible)", f.all[0].truth_points, f.visible[0].truth_points, "");
  count("fragmentations (all)", f.all[0].fragmentations, f.all[1].fragmentations, "");
  count("mostly / partly tracked / lost", f.all[0].mostly_tracked, f.all[1].mostly_tracked, "");
  count("", f.all[0].partly_tracked, f.all[1].partly_tracked, "");
  count("", f.all[0].mostly_lost, f.all[1].mostly_lost, "");
  row("velocity RMSE [m/s]", f.score[0].velocityRmse(), f.score[1].velocityRmse(), "<= 0.15");
  row("velocity RMSE, truth 0.1 s late", f.score[0].laggedTruthRmse(),
      f.score[1].laggedTruthRmse(), "(oracle)");
  row("velocity RMSE, body not visible", f.score[0].splitRmse(0), f.score[1].splitRmse(0), "");
  row("  ... visible, velocity changing", f.score[0].splitRmse(1), f.score[1].splitRmse(1), "");
  row("  ... visible, steady", f.score[0].splitRmse(2), f.score[1].splitRmse(2), "");
  count("  samples (features): not visible", f.score[0].split_samples[0], f.score[0].split_samples[1],
        "changing");
  count("  samples (features): steady", f.score[0].split_samples[2], 0, "");
  row("moving / static F1", f.score[0].movingF1(), f.score[1].movingF1(), ">= 0.95");
  for (int l = 0; l < TrackerScore::kLags; ++l) {
    char name[64];
    std::snprintf(name, sizeof(name), "moving F1, truth %.1f s late",
                  0.1 * TrackerScore::kLagFrames[l]);
    row(name, f.score[0].laggedTruthF1(l), f.score[1].laggedTruthF1(l), "(oracle)");
  }
  const HorizonFigures* h0 = horizonAt(f.score[0], 0.5);
  const HorizonFigures* h1 = horizonAt(f.score[1], 0.5);
  row("inside predicted area @ 0.5 s", h0 ? h0->coverage() : kNaN, h1 ? h1->coverage() : kNaN,
      ">= 0.95");
  row("area / footprint @ 0.5 s (median)", h0 ? h0->medianAreaRatio() : kNaN,
      h1 ? h1->medianAreaRatio() : kNaN, "<= 2.5");
  row("area / footprint @ 0.5 s (mean)", h0 ? h0->meanAreaRatio() : kNaN,
      h1 ? h1->meanAreaRatio() : kNaN, "");
  row("inside ellipse area @ 0.5 s", h0 ? h0->ellipseCoverage() : kNaN,
      h1 ? h1->ellipseCoverage() : kNaN, ">= 0.95");
  row("ellipse area / footprint @ 0.5 s", h0 ? h0->medianEllipseAreaRatio() : kNaN,
      h1 ? h1->medianEllipseAreaRatio() : kNaN, "<= 2.5 (median)");
  row("laser update p50 / p99 [ms]", percentile(f.score[0].laser_ms, 0.5),
      percentile(f.score[1].laser_ms, 0.5), "");
  row("", percentile(f.score[0].laser_ms, 0.99), percentile(f.score[1].laser_ms, 0.99), "");
  row("depth update p50 / p99 [ms]", percentile(f.score[0].depth_ms, 0.5),
      percentile(f.score[1].depth_ms, 0.5), "");
  row("", percentile(f.score[0].depth_ms, 0.99), percentile(f.score[1].depth_ms, 0.99), "");
  o << "  prediction over the horizon (features): horizon [s] / inside / median area ratio\n   ";
  for (const HorizonFigures& h : f.score[0].horizons) {
    std::snprintf(line, sizeof(line), " %.1f:%.3f/%.2f", h.horizon, h.coverage(),
                  h.medianAreaRatio());
    o << line;
  }
  o << "\n  the same with the ellipse areas (body disc + k-sigma ellipse):\n   ";
  for (const HorizonFigures& h : f.score[0].horizons) {
    std::snprintf(line, sizeof(line), " %.1f:%.3f/%.2f", h.horizon, h.ellipseCoverage(),
                  h.medianEllipseAreaRatio());
    o << line;
  }
  o << "\n  bound of the predicted area (features, 95 % of the pairs; oracle shapes fitted "
       "afterwards), horizon 0:\n"
    << toText(predictionBound(f.score[0].bound_pairs[0])) << "  horizon 0.5 s:\n"
    << toText(predictionBound(f.score[0].bound_pairs[1]));
  o << '\n';
  return o.str();
}

// ---- picture ---------------------------------------------------------------------------------

namespace {

const char* const kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf",
                                "#e377c2", "#8c564b", "#bcbd22", "#7f7f7f", "#393b79", "#637939"};
constexpr int kPaletteSize = 12;

struct Canvas {
  double scale = 50.0;        // px / m
  double x0 = 0.0, y1 = 0.0;  // world x of the left edge, world y of the top edge
  double offset_px = 0.0;     // panel offset
  double px(double x) const { return offset_px + (x - x0) * scale; }
  double py(double y) const { return (y1 - y) * scale + 34.0; }
};

void polyline(std::ostringstream& s, const Canvas& c, const std::vector<Eigen::Vector2d>& pts,
              const char* colour, double width, const char* extra = "") {
  if (pts.size() < 2) return;
  s << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"" << width << "\" "
    << extra << " points=\"";
  for (const Eigen::Vector2d& p : pts) s << c.px(p.x()) << ',' << c.py(p.y()) << ' ';
  s << "\"/>\n";
}

void circle(std::ostringstream& s, const Canvas& c, const Eigen::Vector2d& p, double r,
            const char* stroke, const char* fill, double opacity) {
  s << "<circle cx=\"" << c.px(p.x()) << "\" cy=\"" << c.py(p.y()) << "\" r=\"" << r * c.scale
    << "\" stroke=\"" << stroke << "\" fill=\"" << fill << "\" fill-opacity=\"" << opacity
    << "\" stroke-opacity=\"" << std::min(1.0, 3.0 * opacity + 0.2) << "\"/>\n";
}

void arrow(std::ostringstream& s, const Canvas& c, const Eigen::Vector2d& p,
           const Eigen::Vector2d& v, const char* colour) {
  if (!v.allFinite() || v.norm() < 1e-3) return;
  const Eigen::Vector2d q = p + v;  // one second of travel
  s << "<line x1=\"" << c.px(p.x()) << "\" y1=\"" << c.py(p.y()) << "\" x2=\"" << c.px(q.x())
    << "\" y2=\"" << c.py(q.y()) << "\" stroke=\"" << colour
    << "\" stroke-width=\"2\" marker-end=\"url(#arrow)\"/>\n";
}

void text(std::ostringstream& s, const Canvas& c, const Eigen::Vector2d& p, const std::string& t,
          const char* colour, int size = 11) {
  s << "<text x=\"" << c.px(p.x()) + 4 << "\" y=\"" << c.py(p.y()) - 4 << "\" font-size=\"" << size
    << "\" font-family=\"sans-serif\" fill=\"" << colour << "\">" << t << "</text>\n";
}

void background(std::ostringstream& s, const Canvas& c, const RunRecord& run) {
  for (const auto& outline : run.static_outlines) {
    s << "<polygon fill=\"#c8b89a\" stroke=\"#8a7a5a\" points=\"";
    for (const Eigen::Vector2d& p : outline) s << c.px(p.x()) << ',' << c.py(p.y()) << ' ';
    s << "\"/>\n";
  }
  for (const auto& outline : run.robot_outlines) {
    s << "<polygon fill=\"#9ab0c8\" fill-opacity=\"0.6\" stroke=\"#4a6080\" points=\"";
    for (const Eigen::Vector2d& p : outline) s << c.px(p.x()) << ',' << c.py(p.y()) << ' ';
    s << "\"/>\n";
  }
  std::vector<Eigen::Vector2d> base_trail;  // the robot's true base path (driving scenes)
  for (const EvalFrame& f : run.frames) base_trail.push_back(f.robot_pose.head<2>());
  polyline(s, c, base_trail, "#4a6080", 2.0, "stroke-dasharray=\"2,2\"");
  const Eigen::Vector2d& a = run.spec.area_min;
  const Eigen::Vector2d& b = run.spec.area_max;
  s << "<rect x=\"" << c.px(a.x()) << "\" y=\"" << c.py(b.y()) << "\" width=\""
    << (b.x() - a.x()) * c.scale << "\" height=\"" << (b.y() - a.y()) * c.scale
    << "\" fill=\"none\" stroke=\"#444\" stroke-dasharray=\"6,4\"/>\n";
}

}  // namespace

std::string renderTrackSvg(const RunRecord& run, double snapshot_period) {
  Canvas c;
  const double margin = 0.6;
  c.x0 = run.spec.area_min.x() - margin;
  c.y1 = run.spec.area_max.y() + margin;
  const double w_m = run.spec.area_max.x() - run.spec.area_min.x() + 2 * margin;
  const double h_m = run.spec.area_max.y() - run.spec.area_min.y() + 2 * margin;
  const double panel = w_m * c.scale;
  const double width = 2 * panel + 20, height = h_m * c.scale + 60;
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
    << "\" viewBox=\"0 0 " << width << ' ' << height << "\">\n";
  s << "<defs><marker id=\"arrow\" viewBox=\"0 0 10 10\" refX=\"9\" refY=\"5\" markerWidth=\"6\" "
       "markerHeight=\"6\" orient=\"auto-start-reverse\"><path d=\"M 0 0 L 10 5 L 0 10 z\" "
       "fill=\"#333\"/></marker></defs>\n";
  s << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  const double t_end = run.frames.empty() ? 0.0 : run.frames.back().time;
  const double t_begin = run.frames.empty() ? 0.0 : run.frames.front().time;
  char title[256];
  std::snprintf(title, sizeof(title), "%s, seed %llu, t = %.1f .. %.1f s", run.scene.c_str(),
                static_cast<unsigned long long>(run.seed), t_begin, t_end);
  s << "<text x=\"10\" y=\"14\" font-size=\"13\" font-family=\"sans-serif\">" << title
    << ": ground truth (left), tracks with features (right)</text>\n";
  s << "<text x=\"10\" y=\"27\" font-size=\"11\" font-family=\"sans-serif\">arrows: 1 s of "
       "travel; discs: footprints (left), predicted areas at +0.5 s and +1 s (right), faint every "
       "snapshot; dashed: tracked area</text>\n";

  // Each panel is clipped to its own rectangle (large predicted discs stay inside).
  for (int p = 0; p < 2; ++p) {
    s << "<clipPath id=\"panel" << p << "\"><rect x=\"" << p * (panel + 20)
      << "\" y=\"34\" width=\"" << panel << "\" height=\"" << h_m * c.scale << "\"/></clipPath>\n";
  }

  // Left panel: the truth.
  c.offset_px = 0.0;
  s << "<g clip-path=\"url(#panel0)\">\n";
  background(s, c, run);
  const std::size_t nb = run.frames.empty() ? 0 : run.frames.front().bodies.size();
  for (std::size_t b = 0; b < nb; ++b) {
    std::vector<Eigen::Vector2d> trail;
    for (const EvalFrame& f : run.frames) trail.push_back(f.bodies[b].position);
    const char* colour = run.frames.front().bodies[b].is_person ? "#555" : "#a05a00";
    polyline(s, c, trail, colour, 1.5);
    for (const EvalFrame& f : run.frames) {
      const double phase = std::fmod(f.time - t_begin, snapshot_period);
      if (phase < 0.05 || snapshot_period - phase < 0.05) {
        circle(s, c, f.bodies[b].position, f.bodies[b].radius, colour, colour, 0.06);
      }
    }
    const EvalBody& last = run.frames.back().bodies[b];
    circle(s, c, last.position, last.radius, colour, last.visible ? colour : "none", 0.25);
    arrow(s, c, last.position, last.velocity, "#333");
    text(s, c, last.position, last.name + (last.visible ? "" : " (unseen)"), "#222");
  }

  s << "</g>\n";

  // Right panel: the tracks of the tracker with features.
  c.offset_px = panel + 20;
  s << "<g clip-path=\"url(#panel1)\">\n";
  background(s, c, run);
  for (std::size_t b = 0; b < nb; ++b) {
    std::vector<Eigen::Vector2d> trail;
    for (const EvalFrame& f : run.frames) trail.push_back(f.bodies[b].position);
    polyline(s, c, trail, "#bbb", 1.0, "stroke-dasharray=\"3,3\"");
  }
  std::vector<std::uint64_t> ids;
  for (const EvalFrame& f : run.frames) {
    for (const EvalTrack& t : f.tracks[0]) {
      if (std::find(ids.begin(), ids.end(), t.id) == ids.end()) ids.push_back(t.id);
    }
  }
  for (const std::uint64_t id : ids) {
    const char* colour = kPalette[id % kPaletteSize];
    std::vector<Eigen::Vector2d> trail;
    const EvalTrack* last = nullptr;
    bool alive_at_end = false;
    for (const EvalFrame& f : run.frames) {
      for (const EvalTrack& t : f.tracks[0]) {
        if (t.id != id) continue;
        trail.push_back(t.position);
        last = &t;
        alive_at_end = &f == &run.frames.back();
        const double phase = std::fmod(f.time - t_begin, snapshot_period);
        if ((phase < 0.05 || snapshot_period - phase < 0.05) && t.footprints.size() > 5) {
          circle(s, c, t.footprints[5].center, t.footprints[5].radius, colour, colour, 0.05);
        }
      }
    }
    polyline(s, c, trail, colour, 2.0);
    if (last == nullptr) continue;
    if (alive_at_end) {
      for (const FootprintAt& fp : last->footprints) {
        const double h = fp.time - t_end;
        if (std::abs(h - 0.5) < 1e-6 || std::abs(h - 1.0) < 1e-6) {
          circle(s, c, fp.center, fp.radius, colour, colour, h < 0.75 ? 0.18 : 0.08);
        }
      }
      arrow(s, c, last->position, last->velocity, colour);
    }
    text(s, c, last->position, "#" + std::to_string(id) + (last->moving ? "" : " (static)"), colour,
         alive_at_end ? 12 : 9);
  }
  s << "</g>\n</svg>\n";
  return s.str();
}

void writeTrackSvg(const std::string& path, const RunRecord& run, double snapshot_period) {
  std::ofstream out(path);
  SAFEMANIP_CHECK(out.good(), FileError, path, ": cannot open for writing");
  out << renderTrackSvg(run, snapshot_period);
  SAFEMANIP_CHECK(out.good(), FileError, path, ": write failed");
}

}  // namespace safemanip::eval
