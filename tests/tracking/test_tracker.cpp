// The multi-sensor tracker on synthetic frames whose truth is known exactly: laser scans of
// discs (exact ray-circle intersections) and point clouds of rings (3D sensors).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <Eigen/Eigenvalues>
#include <map>
#include <memory>

#include "common/allocation_counter.hpp"
#include "safemanip/core/error.hpp"
#include "safemanip/core/random.hpp"
#include "safemanip/core/resources.hpp"
#include "safemanip/core/urdf_model.hpp"
#include "safemanip/tracking/footprint_area.hpp"
#include "safemanip/tracking/tracker.hpp"

namespace safemanip {
namespace {

/// A vertical cylinder standing on the floor: centre, radius, top height.
struct Disc {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  double r = 0.1;
  double top = 1.7;
};

/// A laser 0.3 m above the floor at (0, -2) looking along +y, 541 beams over 270 degrees.
Eigen::Isometry3d laserPose(double x = 0.0, double y = -2.0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, 0.3);
  T.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

LaserScan scanOf(const std::string& id, double t, const std::vector<Disc>& discs,
                 const Eigen::Isometry3d& pose = laserPose()) {
  LaserScan s;
  s.header.stamp = t;
  s.header.sensor_id = id;
  s.header.world_T_sensor = pose;
  s.angle_min = -0.75 * M_PI;
  s.angle_increment = 0.5 * M_PI / 180.0;
  s.range_min = 0.05;
  s.range_max = 10.0;
  s.scan_time = 0.04;
  s.ranges.assign(541, std::numeric_limits<float>::infinity());
  const Eigen::Vector2d o = pose.translation().head<2>();
  for (std::size_t i = 0; i < s.ranges.size(); ++i) {
    const Eigen::Vector2d d = (pose.linear() * s.beamDirection(i)).head<2>().normalized();
    double best = std::numeric_limits<double>::infinity();
    for (const Disc& c : discs) {
      const Eigen::Vector2d oc = o - c.c;
      const double b = oc.dot(d), cc = oc.squaredNorm() - c.r * c.r;
      const double disc = b * b - cc;
      if (disc < 0.0) continue;
      const double tt = -b - std::sqrt(disc);
      if (tt > 0.0) best = std::min(best, tt);
    }
    if (best <= s.range_max) s.ranges[i] = static_cast<float>(best);
  }
  return s;
}

/// Rings of points (36 per ring, every 0.1 m from 0.2 m to the top) around each disc, world frame.
PointCloud cloudOf(const std::string& id, double t, const std::vector<Disc>& discs) {
  PointCloud c;
  c.header.stamp = t;
  c.header.sensor_id = id;
  for (const Disc& d : discs) {
    for (double z = 0.2; z <= d.top + 1e-9; z += 0.1) {
      for (int k = 0; k < 36; ++k) {
        const double a = k * M_PI / 18.0;
        c.points.emplace_back(static_cast<float>(d.c.x() + d.r * std::cos(a)),
                              static_cast<float>(d.c.y() + d.r * std::sin(a)),
                              static_cast<float>(z));
      }
    }
  }
  return c;
}

/// The laser sensor with the surface correction for a disc of radius r (2 r / pi).
TrackingSensor laser(const std::string& id = "laser", double r = 0.1) {
  TrackingSensor s;
  s.id = id;
  s.kind = TrackingSensorKind::kLaser2D;
  s.centroid_offset = 2.0 * r / M_PI;
  return s;
}

TrackingSensor cloud(const std::string& id = "cloud") {
  TrackingSensor s;
  s.id = id;
  s.kind = TrackingSensorKind::kPointCloud3D;
  s.centroid_offset = 0.0;  // full rings: the mean is the centre
  return s;
}

std::vector<const Track*> confirmedTracks(const Tracker& tr) {
  std::vector<const Track*> out;
  for (const Track& t : tr.tracks()) {
    if (t.confirmed()) out.push_back(&t);
  }
  return out;
}

TEST(Tracker, ConstantVelocityTargetGetsItsVelocity) {
  TrackerOptions o;
  o.motion_model = MotionModel::kConstantVelocity;
  Tracker tr({laser()}, o);
  const Eigen::Vector2d p0(-1.5, 1.0), v(0.8, 0.2);
  for (int k = 0; k <= 100; ++k) {
    const double t = k / 25.0;
    ASSERT_EQ(tr.processFrame(scanOf("laser", t, {{p0 + v * t, 0.1, 1.7}})), Status::kSuccess);
  }
  const auto c = confirmedTracks(tr);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(tr.tracks().size(), 1u);
  EXPECT_EQ(c[0]->id, 1u);
  EXPECT_NEAR((c[0]->velocity() - v).norm(), 0.0, 0.05);
  EXPECT_NEAR((c[0]->position() - (p0 + v * 4.0)).norm(), 0.0, 0.03);
  EXPECT_TRUE(c[0]->moving);
  EXPECT_EQ(tr.stats().tracks_created, 1u);
}

TEST(Tracker, BirthConfirmationAndDeletionTimes) {
  TrackerOptions o;  // 3 of 5, coast 1 s
  Tracker tr({laser()}, o);
  const Disc person{{0.5, 1.0}, 0.1, 1.7};
  const Disc ghost{{-1.0, 0.5}, 0.1, 1.7};
  std::uint64_t id = 0;
  for (int k = 0; k <= 80; ++k) {
    const double t = k / 25.0;
    std::vector<Disc> d;
    if (k >= 10 && k <= 50) d.push_back(person);
    if (k == 5) d.push_back(ghost);
    ASSERT_EQ(tr.processFrame(scanOf("laser", t, d)), Status::kSuccess);
    const auto& ts = tr.tracks();
    if (k >= 5 && k <= 7) {
      ASSERT_EQ(ts.size(), 1u) << "frame " << k;  // the ghost, tentative
      EXPECT_FALSE(ts[0].confirmed());
    }
    if (k == 8) {
      EXPECT_TRUE(ts.empty()) << "the ghost can no longer make 3 of 5";
    }
    if (k == 10 || k == 11) {
      ASSERT_EQ(ts.size(), 1u);
      EXPECT_FALSE(ts[0].confirmed()) << "frame " << k;
    }
    if (k == 12) {
      ASSERT_EQ(ts.size(), 1u);
      EXPECT_TRUE(ts[0].confirmed()) << "third hit confirms";
      id = ts[0].id;
      EXPECT_EQ(id, 2u);
    }
    if (k > 12 && k <= 75) {
      ASSERT_EQ(ts.size(), 1u) << "frame " << k;  // coasting up to 1 s after the last hit (t = 2)
      EXPECT_EQ(ts[0].id, id);
    }
    if (k == 76) {
      EXPECT_TRUE(ts.empty()) << "deleted 1 s after its last hit";
    }
  }
  // It comes back: a new id, never a reused one.
  for (int k = 81; k <= 90; ++k) tr.processFrame(scanOf("laser", k / 25.0, {person}));
  ASSERT_EQ(tr.tracks().size(), 1u);
  EXPECT_EQ(tr.tracks()[0].id, 3u);
}

TEST(Tracker, SensorThatStopsLetsTracksCoastThenDie) {
  Tracker tr({laser(), cloud()});
  for (int k = 0; k <= 25; ++k)
    tr.processFrame(scanOf("laser", k / 25.0, {{{0.5, 1.0}, 0.1, 1.7}}));
  ASSERT_EQ(confirmedTracks(tr).size(), 1u);
  // The laser stops; the other sensor sees nothing (an empty cloud is a valid frame).
  for (int k = 1; k <= 29; ++k) {
    PointCloud c = cloudOf("cloud", 1.0 + k / 30.0, {});
    ASSERT_EQ(tr.processFrame(c), Status::kSuccess);
  }
  EXPECT_EQ(tr.tracks().size(), 1u) << "still coasting at t = 1.97";
  ASSERT_EQ(tr.advanceTo(2.0), Status::kSuccess);
  EXPECT_EQ(tr.tracks().size(), 1u);
  ASSERT_EQ(tr.advanceTo(2.01), Status::kSuccess);
  EXPECT_TRUE(tr.tracks().empty());
  EXPECT_EQ(tr.advanceTo(std::nan("")), Status::kInvalidInput);
}

TEST(Tracker, OutOfOrderAndLateFrames) {
  Tracker tr({laser("a"), laser("b")});
  const Eigen::Vector2d p0(-1.0, 1.0), v(0.5, 0.0);
  auto at = [&](double t) { return std::vector<Disc>{{p0 + v * t, 0.1, 1.7}}; };
  for (int k = 0; k <= 50; ++k) tr.processFrame(scanOf("a", k / 25.0, at(k / 25.0)));
  ASSERT_EQ(tr.tracks().size(), 1u);
  const Track before = tr.tracks()[0];
  EXPECT_DOUBLE_EQ(before.last_update, 2.0);
  // Sensor b's frame captured at 1.9 arrives now (latency 0.1 s): no update, no new track.
  ASSERT_EQ(tr.processFrame(scanOf("b", 1.9, at(1.9))), Status::kSuccess);
  ASSERT_EQ(tr.tracks().size(), 1u);
  EXPECT_DOUBLE_EQ(tr.tracks()[0].last_update, 2.0);
  EXPECT_TRUE(tr.tracks()[0].state.x.isApprox(before.state.x));
  EXPECT_EQ(tr.tracks()[0].hits, before.hits);
  EXPECT_EQ(tr.stats().late_updates_skipped, 1u);
  // b's next frame, newer than the track: it updates.
  ASSERT_EQ(tr.processFrame(scanOf("b", 2.02, at(2.02))), Status::kSuccess);
  EXPECT_DOUBLE_EQ(tr.tracks()[0].last_update, 2.02);
  EXPECT_EQ(tr.tracks()[0].hits, before.hits + 1);
  // Out of order within one sensor, and too old: stale.
  EXPECT_EQ(tr.processFrame(scanOf("a", 1.98, at(1.98))), Status::kStaleInput);
  EXPECT_EQ(tr.processFrame(scanOf("b", 2.02, at(2.02))), Status::kStaleInput);
  EXPECT_EQ(tr.processFrame(scanOf("b", 2.02 - 0.6 + 0.7, at(2.1))), Status::kSuccess);
  Tracker tr2({laser("a"), laser("b")});
  tr2.processFrame(scanOf("a", 3.0, at(3.0)));
  EXPECT_EQ(tr2.processFrame(scanOf("b", 2.4, at(2.4))), Status::kStaleInput);  // > 0.5 s old
  EXPECT_EQ(tr2.stats().frames_stale, 1u);
  EXPECT_EQ(tr.tracks().size(), 1u);
}

TEST(Tracker, NonFiniteAndMalformedInputNeverCrash) {
  TrackerOptions o;
  o.motion_model = MotionModel::kConstantVelocity;  // the velocity check below is the CV's
  Tracker tr({laser(), cloud()}, o);
  const Eigen::Vector2d p0(-1.0, 1.0), v(0.5, 0.0);
  for (int k = 0; k <= 50; ++k) {
    const double t = k / 25.0;
    LaserScan s = scanOf("laser", t, {{p0 + v * t, 0.1, 1.7}});
    for (std::size_t i = k % 3; i < s.ranges.size(); i += 3) s.ranges[i] = std::nanf("");
    ASSERT_EQ(tr.processFrame(s), Status::kSuccess);
  }
  ASSERT_EQ(confirmedTracks(tr).size(), 1u);
  EXPECT_NEAR((tr.tracks()[0].velocity() - v).norm(), 0.0, 0.08);
  // Point clouds with NaN and infinite points: those points are skipped.
  PointCloud c = cloudOf("cloud", 2.01, {{p0 + v * 2.01, 0.2, 1.7}});
  c.points[0] = Eigen::Vector3f(std::nanf(""), 0.f, 1.f);
  c.points[1] = Eigen::Vector3f(std::numeric_limits<float>::infinity(), 0.f, 1.f);
  EXPECT_EQ(tr.processFrame(c), Status::kSuccess);
  // Whole-frame errors: rejected, nothing changed.
  const std::uint64_t hits = tr.tracks()[0].hits;
  LaserScan bad = scanOf("laser", 2.1, {{p0 + v * 2.1, 0.1, 1.7}});
  bad.header.world_T_sensor.translation().x() = std::nan("");
  EXPECT_EQ(tr.processFrame(bad), Status::kInvalidInput);
  bad = scanOf("nobody", 2.1, {});
  EXPECT_EQ(tr.processFrame(bad), Status::kInvalidInput);
  PointCloud wrong = cloudOf("laser", 2.1, {});  // a cloud from the laser
  EXPECT_EQ(tr.processFrame(wrong), Status::kInvalidInput);
  LaserScan empty = scanOf("laser", 2.1, {});
  empty.ranges.clear();
  EXPECT_EQ(tr.processFrame(empty), Status::kInvalidInput);
  LaserScan nan_stamp = scanOf("laser", std::nan(""), {});
  EXPECT_EQ(tr.processFrame(nan_stamp), Status::kInvalidInput);
  const Eigen::Isometry3d nan_pose(Eigen::Translation3d(std::nan(""), 0.0, 0.0));
  FrameContext ctx;
  ctx.world_T_sensor = &nan_pose;
  EXPECT_EQ(tr.processFrame(scanOf("laser", 2.1, {}), ctx), Status::kInvalidInput);
  EXPECT_EQ(tr.stats().frames_invalid, 6u);
  EXPECT_EQ(tr.tracks()[0].hits, hits);
  ObstaclePredictions pred;
  EXPECT_EQ(tr.predict(std::nan(""), pred), Status::kInvalidInput);
  // An all-NaN scan is a valid frame without hypotheses.
  LaserScan blind = scanOf("laser", 2.1, {});
  std::fill(blind.ranges.begin(), blind.ranges.end(), std::nanf(""));
  EXPECT_EQ(tr.processFrame(blind), Status::kSuccess);
  EXPECT_TRUE(tr.lastHypotheses().empty());
}

TEST(Tracker, MovingStaticClassification) {
  const std::uint64_t seed = 11;
  Rng rng(seed);
  // Bodies of r = 0.2 m (a disc of a leg's size would be measured as a lone leg, with
  // single_leg_sigma), the standing one where the walking one never occludes it.
  Tracker tr({laser("laser", 0.2)});
  const Eigen::Vector2d still(2.0, 1.5), p0(-1.5, 0.5), v(0.6, 0.0);
  int frames = 0, static_ok = 0, moving_ok = 0;
  for (int k = 0; k <= 100; ++k) {
    const double t = k / 25.0;
    // The standing person sways by up to +-1.5 cm.
    const Eigen::Vector2d sway(0.015 * (2 * rng.uniform01() - 1),
                               0.015 * (2 * rng.uniform01() - 1));
    tr.processFrame(scanOf("laser", t, {{still + sway, 0.2, 1.7}, {p0 + v * t, 0.2, 1.7}}));
    if (t < 1.0) continue;
    const auto c = confirmedTracks(tr);
    ASSERT_EQ(c.size(), 2u) << "seed " << seed << " frame " << k;
    ++frames;
    for (const Track* x : c) {
      if ((x->position() - still).norm() < 0.2) static_ok += x->moving ? 0 : 1;
      if ((x->position() - (p0 + v * t)).norm() < 0.2) moving_ok += x->moving ? 1 : 0;
    }
  }
  EXPECT_EQ(static_ok, frames) << "seed " << seed;
  EXPECT_EQ(moving_ok, frames) << "seed " << seed;
  // The test itself: 0.1 m/s with a tight covariance is moving by chi-square but below the
  // minimum speed.
  CvState s;
  s.x << 0, 0, 0.1, 0.0;
  s.P = Eigen::Matrix4d::Identity() * 1e-4;
  EXPECT_FALSE(tr.isMoving(s));
  s.x(2) = 0.3;
  EXPECT_TRUE(tr.isMoving(s));
  s.P = Eigen::Matrix4d::Identity() * 0.1;  // 0.3 m/s with sigma 0.32 m/s: not significant
  EXPECT_FALSE(tr.isMoving(s));
}

/// A target walks at 0.8 m/s, is hidden for `gap` seconds while it walks on, reappears, walks
/// until 5 s and then stands. Returns per update after the reappearance whether the track is
/// moving, and the time after the stop by which it is static for good (NaN: never).
struct MovingTrace {
  std::vector<bool> moving_after_gap;  ///< Updates in [reappearance, stop)
  double static_after_stop = std::numeric_limits<double>::quiet_NaN();
};
MovingTrace movingThroughAGap(double exit_significance, double gap) {
  TrackerOptions o;
  o.motion_model = MotionModel::kConstantVelocity;
  o.moving_significance = 0.05;
  o.moving_exit_significance = exit_significance;
  // Measured like a depth camera's whole-body component (sigma 0.15 m): 0.8 m/s is then
  // significant at 5 % in the steady state (statistic about 7.1 > 5.99), but not for about a
  // second after a 1 s gap (about 5.1 to 5.4).
  TrackingSensor sensor = cloud();
  sensor.measurement_sigma = 0.15;
  Tracker tr({sensor}, o);
  const Eigen::Vector2d p0(-2.0, 0.5), v(0.8, 0.0);
  const double hide = 2.0, stop = 5.0;
  MovingTrace trace;
  for (int k = 0; k <= 270; ++k) {
    const double t = k / 30.0;
    const bool hidden = t > hide && t < hide + gap;
    const Eigen::Vector2d p = p0 + v * std::min(t, stop);
    EXPECT_EQ(tr.processFrame(cloudOf("cloud", t, hidden ? std::vector<Disc>{}
                                                         : std::vector<Disc>{{p, 0.2, 1.7}})),
              Status::kSuccess);
    const auto c = confirmedTracks(tr);
    if (hidden || c.size() != 1) continue;
    if (t >= hide + gap && t < stop) trace.moving_after_gap.push_back(c[0]->moving);
    if (t >= stop) {
      if (c[0]->moving) {
        trace.static_after_stop = std::numeric_limits<double>::quiet_NaN();
      } else if (std::isnan(trace.static_after_stop)) {
        trace.static_after_stop = t - stop;
      }
    }
  }
  return trace;
}

TEST(Tracker, MovingHysteresisKeepsAWalkerMovingThroughAnOcclusion) {
  // After 1 s hidden, the velocity's covariance has grown (q t = 0.3 m^2/s^2) and the updates
  // find 0.8 m/s no longer significant at 5 %: without hysteresis the walker is static for a
  // while, with it (exit test at 50 %: statistic > 1.39) it stays moving; it becomes static
  // within 0.6 s of the stop (later than without, by the looser exit test).
  const MovingTrace with = movingThroughAGap(0.5, 1.0);
  const MovingTrace without = movingThroughAGap(0.05, 1.0);
  ASSERT_GT(with.moving_after_gap.size(), 50u);
  ASSERT_EQ(with.moving_after_gap.size(), without.moving_after_gap.size());
  EXPECT_EQ(std::count(with.moving_after_gap.begin(), with.moving_after_gap.end(), false), 0);
  EXPECT_GT(std::count(without.moving_after_gap.begin(), without.moving_after_gap.end(), false),
            10);
  EXPECT_LE(with.static_after_stop, 0.6);  // measured 0.37 s (without: 0.10 s)
  EXPECT_LE(without.static_after_stop, with.static_after_stop);
  // The baseline keeps the test as it was: 5 %, no hysteresis.
  EXPECT_EQ(TrackerOptions().baseline().moving_significance, 0.05);
  EXPECT_EQ(TrackerOptions().baseline().moving_exit_significance, 0.05);
}

TEST(Tracker, ImmTracksWalkingAndStandingTarget) {
  // The IMM tracker on a pair of legs that walks at 0.8 m/s for 4 s and then stands
  // for 2 s (noise-free scans; a leg pair is measured with the laser's sigma, 5 cm): while
  // walking its velocity is within 15 % (the standing mode's share pulls it towards zero,
  // ImmParameters::standing_sojourn), 0.3 s after the stop it has dropped below 0.1 m/s and the
  // track is not moving, and it stays put.
  TrackerOptions o;
  o.motion_model = MotionModel::kImm;
  Tracker tr({laser()}, o);
  const Eigen::Vector2d p0(-1.5, 1.0), v(0.8, 0.0);
  for (int k = 0; k <= 150; ++k) {
    const double t = k / 25.0;
    const Eigen::Vector2d p = p0 + v * std::min(t, 4.0);
    const Eigen::Vector2d leg(0.0, 0.12);
    ASSERT_EQ(tr.processFrame(scanOf("laser", t, {{p + leg, 0.06, 1.7}, {p - leg, 0.06, 1.7}})),
              Status::kSuccess);
    const auto c = confirmedTracks(tr);
    if (k == 100) {
      ASSERT_EQ(c.size(), 1u);
      EXPECT_NEAR((c[0]->velocity() - v).norm(), 0.0, 0.15 * v.norm()) << c[0]->velocity();
      EXPECT_TRUE(c[0]->moving);
      EXPECT_GT(c[0]->imm.mu(kImmWalking), 0.5);
    }
    if (k == 108 || k == 150) {
      ASSERT_EQ(c.size(), 1u);
      EXPECT_LT(c[0]->velocity().norm(), 0.1) << "t " << t;
      EXPECT_FALSE(c[0]->moving) << "t " << t;
      EXPECT_GT(c[0]->imm.mu(kImmStanding), 0.5) << "t " << t;
      EXPECT_NEAR((c[0]->position() - (p0 + v * 4.0)).norm(), 0.0, 0.05) << "t " << t;
    }
  }
  EXPECT_EQ(tr.stats().tracks_created, 1u);
  // The baseline keeps the constant-velocity filter.
  EXPECT_EQ(tr.options().baseline().motion_model, MotionModel::kConstantVelocity);
}

TEST(Tracker, PredictionContainsTheTrueFootprint) {
  constexpr double kPi = 3.14159265358979323846;
  // A ring of radius 0.25 m moving at constant velocity, its measured position noisy
  // (Gaussian, sigma 3 cm per axis, a fixed seed). At 0.5 s ahead the true footprint disc lies
  // inside the predicted disc in >= 95 % of the frames, and the covariance enlargement adds at
  // most 1.5 times the body disc's area.
  const std::uint64_t seed = 7;
  Rng rng(seed);
  TrackerOptions o;
  o.cloud_sigma = 0.03;
  o.min_body_radius = 0.0;
  o.body_radius_margin = 0.0;  // the body radius as measured
  o.motion_model = MotionModel::kConstantVelocity;
  o.acceleration_noise = 0.02;  // the target does not accelerate
  Tracker tr({cloud()}, o);
  const Eigen::Vector2d p0(-2.5, -1.0), v(0.9, 0.4);
  const double r_true = 0.25;
  int n = 0, inside = 0, inside_ellipse = 0;
  double area_ratio_max = 0.0;
  for (int k = 0; k <= 180; ++k) {
    const double t = k / 30.0;
    const Eigen::Vector2d noise(0.03 * rng.normal(), 0.03 * rng.normal());
    ASSERT_EQ(tr.processFrame(cloudOf("cloud", t, {{p0 + v * t + noise, r_true, 1.7}})),
              Status::kSuccess);
    if (t < 2.0) continue;  // the filter settles
    ObstaclePredictions pred;
    ASSERT_EQ(tr.predict(t, pred), Status::kSuccess);
    ASSERT_EQ(pred.obstacles.size(), 1u) << "seed " << seed;
    ASSERT_EQ(pred.obstacles[0].footprints.size(), 11u);
    const FootprintAt& f = pred.obstacles[0].footprints[5];
    EXPECT_NEAR(f.time, t + 0.5, 1e-12);
    EXPECT_NEAR(f.height, 1.7, 0.01);
    const Eigen::Vector2d truth = p0 + v * (t + 0.5);
    ++n;
    if ((truth - f.center).norm() + r_true <= f.radius) ++inside;
    // The tighter area: the body disc plus the k-sigma ellipse of the covariance (eigenvalues
    // from Eigen's solver), inside the disc; it must contain the truth as often.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(f.covariance);
    EXPECT_NEAR(f.semi_axes.x(), o.k_sigma * std::sqrt(eig.eigenvalues()(1)), 1e-9);
    EXPECT_NEAR(f.semi_axes.y(), o.k_sigma * std::sqrt(std::max(0.0, eig.eigenvalues()(0))), 1e-9);
    if (eig.eigenvalues()(1) - eig.eigenvalues()(0) > 1e-6 * eig.eigenvalues()(1)) {
      // The major axis along the eigenvector of the larger eigenvalue (any axis for a circle).
      EXPECT_NEAR(std::abs(std::cos(f.orientation) * eig.eigenvectors()(0, 1) +
                           std::sin(f.orientation) * eig.eigenvectors()(1, 1)),
                  1.0, 1e-6);
    }
    EXPECT_NEAR(f.body_radius, tr.tracks()[0].body_radius, 1e-12);
    EXPECT_NEAR(f.radius, f.body_radius + f.semi_axes.x(), 1e-12);
    EXPECT_LE(footprintArea(f), kPi * f.radius * f.radius + 1e-12);
    if (footprintContainsDisc(f, truth, r_true)) ++inside_ellipse;
    // The enlargement's share of the area: predicted disc against the estimated body disc.
    const double body = tr.tracks()[0].body_radius;
    EXPECT_NEAR(body, r_true, 0.06) << "seed " << seed;
    area_ratio_max = std::max(area_ratio_max, (f.radius * f.radius) / (body * body));
  }
  EXPECT_GE(inside, 0.95 * n) << "seed " << seed << ": " << inside << " of " << n;
  EXPECT_GE(inside_ellipse, 0.95 * n) << "seed " << seed << ": " << inside_ellipse << " of " << n;
  EXPECT_LE(area_ratio_max, 2.5) << "seed " << seed;
}

/// Two people (1.9 m and 1.4 m tall, seen by a 3D sensor) stand 0.78 m apart, disappear for
/// 0.9 s (occluded) while each walks 0.6 m along x past the other, and reappear standing.
/// Without velocity to go by, position alone prefers the crossed pairing (0.5 m + 0.5 m against
/// 0.6 m + 0.6 m): the baseline swaps the ids; the height term (1.5 m/m x 0.5 m per pair) keeps
/// them.
std::map<char, std::uint64_t> occludedCrossing(bool features, std::uint64_t* ids_before) {
  TrackerOptions o;
  o.use_features = features;
  Tracker tr({cloud()}, o);
  const Eigen::Vector2d a0(-0.3, 0.25), a1(0.3, 0.25), b0(0.3, -0.25), b1(-0.3, -0.25);
  std::map<char, std::uint64_t> owner;
  for (int k = 0; k <= 90; ++k) {
    const double t = k / 30.0;
    const bool hidden = k > 45 && k < 72;  // t in (1.5, 2.4)
    const Disc a{k <= 45 ? a0 : a1, 0.2, 1.9}, b{k <= 45 ? b0 : b1, 0.2, 1.4};
    const PointCloud c = hidden ? cloudOf("cloud", t, {}) : cloudOf("cloud", t, {a, b});
    EXPECT_EQ(tr.processFrame(c), Status::kSuccess);
    if (k == 45) {
      for (const Track& x : tr.tracks()) {
        if (x.confirmed()) (x.position().x() < 0 ? ids_before[0] : ids_before[1]) = x.id;
      }
    }
    if (k == 90) {
      for (const Track& x : tr.tracks()) {
        if (!x.confirmed()) continue;
        if ((x.position() - a.c).norm() < 0.1) owner['a'] = x.id;
        if ((x.position() - b.c).norm() < 0.1) owner['b'] = x.id;
      }
    }
  }
  return owner;
}

TEST(Tracker, FeatureTermKeepsIdsWhereTheBaselineSwaps) {
  std::uint64_t before[2] = {0, 0};
  const auto with = occludedCrossing(true, before);
  ASSERT_EQ(with.size(), 2u);
  ASSERT_NE(before[0], before[1]);
  EXPECT_EQ(with.at('a'), before[0]);
  EXPECT_EQ(with.at('b'), before[1]);
  std::uint64_t before_b[2] = {0, 0};
  const auto base = occludedCrossing(false, before_b);
  ASSERT_EQ(base.size(), 2u);
  EXPECT_EQ(base.at('a'), before_b[1]) << "the baseline swaps";
  EXPECT_EQ(base.at('b'), before_b[0]);
}

TEST(Tracker, MergeAndSeparateKeepsTwoTracks) {
  Tracker tr({laser()});
  // Two people converge, walk side by side 0.3 m apart (one blob with the 0.15 m link
  // distance) for 1.5 s, and separate.
  auto ya = [](double t) {
    return t < 1.0 ? 1.0 - 0.85 * t : t < 2.5 ? 0.15 : 0.15 + 0.85 * (t - 2.5);
  };
  std::size_t most = 0;
  for (int k = 0; k <= 100; ++k) {
    const double t = k / 25.0;
    const double x = -1.5 + 0.6 * t;
    tr.processFrame(scanOf("laser", t, {{{x, ya(t)}, 0.1, 1.7}, {{x, -ya(t)}, 0.1, 1.7}}));
    most = std::max(most, tr.tracks().size());
  }
  EXPECT_LE(most, 3u);
  const auto c = confirmedTracks(tr);
  ASSERT_EQ(c.size(), 2u);
  const double x = -1.5 + 0.6 * 4.0, y = 0.15 + 0.85 * 1.5;
  const bool first_up = c[0]->position().y() > 0;
  EXPECT_NEAR((c[first_up ? 0 : 1]->position() - Eigen::Vector2d(x, y)).norm(), 0.0, 0.1);
  EXPECT_NEAR((c[first_up ? 1 : 0]->position() - Eigen::Vector2d(x, -y)).norm(), 0.0, 0.1);
}

TEST(Tracker, LegPairBecomesOnePersonHypothesisAtTheMidpoint) {
  // Two legs (r = 0.07 m) 0.6 m apart along the laser's view direction's normal, and a third,
  // lone leg 2 m away: two hypotheses, the pair at the midpoint of the legs' corrected
  // centroids (each leg's centroid is exact to about a cell: the offset 2 r / pi undoes the
  // near-side bias), the lone leg alone.
  const double r = 0.07;
  Tracker tr({laser("laser", r)});
  const Eigen::Vector2d a(-0.3, 1.0), b(0.3, 1.0), lone(2.0, 1.0);
  ASSERT_EQ(tr.processFrame(scanOf("laser", 0.0, {{a, r, 1.7}, {b, r, 1.7}, {lone, r, 1.7}})),
            Status::kSuccess);
  const std::vector<Hypothesis>& h = tr.lastHypotheses();
  ASSERT_EQ(h.size(), 2u);
  const Hypothesis& pair = h[0].parts == 2 ? h[0] : h[1];
  const Hypothesis& single = h[0].parts == 2 ? h[1] : h[0];
  EXPECT_EQ(pair.parts, 2);
  EXPECT_EQ(single.parts, 1);
  EXPECT_NEAR(pair.centroid.x(), 0.0, 0.03);
  EXPECT_NEAR(pair.centroid.y(), 1.0, 0.03);
  EXPECT_NEAR((single.centroid - lone).norm(), 0.0, 0.03);
  // The pair's disc covers both legs: radius >= half the distance plus a leg radius.
  EXPECT_GE(pair.radius, 0.3 + r - 0.03);
  ASSERT_EQ(tr.tracks().size(), 2u);

  // Without grouping the same scan gives three hypotheses and three tracks.
  TrackerOptions o;
  o.group_person_parts = false;
  o.birth_gate = o.split_radius;
  Tracker raw({laser("laser", r)}, o);
  raw.processFrame(scanOf("laser", 0.0, {{a, r, 1.7}, {b, r, 1.7}, {lone, r, 1.7}}));
  EXPECT_EQ(raw.lastHypotheses().size(), 3u);
  EXPECT_EQ(raw.tracks().size(), 3u);
}

TEST(Tracker, LegsNearestToDifferentTracksAreNotPaired) {
  // Two people side by side, legs 0.4 m apart: tracks at -0.6 and 0.4. Then both step wide
  // (legs 0.6 m apart): A's right leg (-0.3) and B's left leg (0.1) are 0.4 m apart, each
  // other's nearest, but nearest to different tracks: the pairs stay A's and B's.
  const double r = 0.07;
  Tracker tr({laser("laser", r)});
  auto legs = [&](double a0, double a1, double b0, double b1) {
    return std::vector<Disc>{
        {{a0, 1.0}, r, 1.7}, {{a1, 1.0}, r, 1.7}, {{b0, 1.0}, r, 1.7}, {{b1, 1.0}, r, 1.7}};
  };
  for (int k = 0; k < 10; ++k)
    tr.processFrame(scanOf("laser", k / 25.0, legs(-0.8, -0.4, 0.2, 0.6)));
  ASSERT_EQ(confirmedTracks(tr).size(), 2u);
  tr.processFrame(scanOf("laser", 10 / 25.0, legs(-0.9, -0.3, 0.1, 0.7)));
  const std::vector<Hypothesis>& h = tr.lastHypotheses();
  ASSERT_EQ(h.size(), 2u);
  const double x0 = std::min(h[0].centroid.x(), h[1].centroid.x());
  const double x1 = std::max(h[0].centroid.x(), h[1].centroid.x());
  EXPECT_NEAR(x0, -0.6, 0.03);
  EXPECT_NEAR(x1, 0.4, 0.03);
  EXPECT_EQ(h[0].parts, 2);
  EXPECT_EQ(h[1].parts, 2);
  EXPECT_EQ(tr.tracks().size(), 2u);

  // Without the track context (leg_track_radius 0) the inner legs pair up at -0.1.
  TrackerOptions o;
  o.leg_track_radius = 0.0;
  Tracker blind({laser("laser", r)}, o);
  for (int k = 0; k < 10; ++k)
    blind.processFrame(scanOf("laser", k / 25.0, legs(-0.8, -0.4, 0.2, 0.6)));
  blind.processFrame(scanOf("laser", 10 / 25.0, legs(-0.9, -0.3, 0.1, 0.7)));
  int inner = 0;
  for (const Hypothesis& q : blind.lastHypotheses()) {
    if (q.parts == 2 && std::abs(q.centroid.x() + 0.1) < 0.03) ++inner;
  }
  EXPECT_EQ(inner, 1);
}

/// Where a person who stands until t0 and then speeds up at a (until speed v_max) is at time t
/// along a unit direction u from p0 (trapezoidal start, by hand): s = a (t - t0)^2 / 2 while
/// accelerating, then s_acc + v_max (t - t0 - v_max / a).
struct AcceleratingPerson {
  Eigen::Vector2d p0, u;
  double t0 = 0.4, a = 1.4, v_max = 1.2;
  double speed(double t) const { return std::clamp(a * (t - t0), 0.0, v_max); }
  Eigen::Vector2d at(double t) const {
    const double tau = std::max(0.0, t - t0), ta = v_max / a;
    const double s = tau <= ta ? 0.5 * a * tau * tau : 0.5 * a * ta * ta + v_max * (tau - ta);
    return p0 + s * u;
  }
  Eigen::Vector2d velocity(double t) const { return speed(t) * u; }
};

TEST(Tracker, TwoPeopleStandingCloseStartTwoTracksAndKeepThem) {
  // Two people stand 0.65 m apart, 3 m in front of the laser, each with the legs together
  // (two discs r = 0.07 m, centres 0.16 m apart: one component about 0.3 m wide, wider than
  // one leg). From t0 = 0.4 s they walk off at right angles (A along +y, B along +x) at
  // 1.4 m/s^2 up to 1.2 m/s (reached at 0.4 + 1.2 / 1.4 = 1.257 s), as the crossings scene's
  // carl and eva do. Two components that are each wider than one leg are two people: two
  // hypotheses at the people's centres, never one at their midpoint.
  // The second person gets a track once the first one's track is beyond the birth gate
  // (0.7 m): by hand, |A(t) - B(t)| = sqrt((0.65 + s)^2 + s^2) with s = 0.7 (t - t0)^2 reaches
  // 0.7 m at s = 0.048 m, t = 0.66 s; confirmed 3 frames later. From 0.9 s on both people have
  // their tracks within 0.1 m, the same ids to the end, and once at constant speed (1.6 s on)
  // velocities within 0.15 m/s of the truth.
  const double r = 0.07;
  const AcceleratingPerson A{{-0.325, 1.0}, {0.0, 1.0}};
  const AcceleratingPerson B{{0.325, 1.0}, {1.0, 0.0}};
  auto discs = [&](double t) {
    std::vector<Disc> d;
    for (const Eigen::Vector2d& c : {A.at(t), B.at(t)}) {
      d.push_back({c + Eigen::Vector2d(-0.08, 0.0), r, 1.7});
      d.push_back({c + Eigen::Vector2d(0.08, 0.0), r, 1.7});
    }
    return d;
  };
  auto nearestTo = [](const std::vector<const Track*>& c, const Eigen::Vector2d& p) {
    const Track* best = nullptr;
    for (const Track* q : c) {
      if (best == nullptr || (q->position() - p).norm() < (best->position() - p).norm()) best = q;
    }
    return best;
  };
  Tracker tr({laser("laser", r)});
  std::uint64_t id_a = 0, id_b = 0;
  for (int k = 0; k <= 50; ++k) {  // 0 .. 2.0 s at 25 Hz
    const double t = k / 25.0;
    SCOPED_TRACE("t = " + std::to_string(t));
    ASSERT_EQ(tr.processFrame(scanOf("laser", t, discs(t))), Status::kSuccess);
    const std::vector<Hypothesis>& h = tr.lastHypotheses();
    ASSERT_EQ(h.size(), 2u);
    if (k == 0) {
      // The premise: two single components, each wider than one leg, 0.65 m apart.
      for (const Hypothesis& q : h) {
        EXPECT_EQ(q.parts, 1);
        EXPECT_GE(q.radius, tr.options().single_leg_radius);
      }
      EXPECT_NEAR((h[0].centroid - h[1].centroid).norm(), 0.65, 0.03);
    }
    const auto c = confirmedTracks(tr);
    if (k >= 2 && k <= 15) {
      // Standing (and 0.2 s into the start): one track, on a person, not between them.
      ASSERT_EQ(c.size(), 1u);
      EXPECT_LT(std::min((c[0]->position() - A.at(t)).norm(),
                         (c[0]->position() - B.at(t)).norm()),
                0.05);
    }
    if (t < 0.9 - 1e-9) continue;
    ASSERT_EQ(c.size(), 2u);
    ASSERT_EQ(tr.tracks().size(), 2u);
    for (auto [person, id] :
         {std::pair<const AcceleratingPerson*, std::uint64_t*>{&A, &id_a}, {&B, &id_b}}) {
      const Track* best = nearestTo(c, person->at(t));
      EXPECT_LT((best->position() - person->at(t)).norm(), 0.1);
      if (*id == 0) *id = best->id;
      EXPECT_EQ(best->id, *id);
      if (t >= 1.6) {
        EXPECT_LT((best->velocity() - person->velocity(t)).norm(), 0.15);
      }
    }
  }
  EXPECT_NE(id_a, id_b);
  EXPECT_EQ(tr.stats().tracks_created, 2u);

  // The rule before (pair_wide_components, as the baseline keeps it): the two people are one
  // leg pair at their midpoint (0, 1), and one track stands between them.
  TrackerOptions o;
  o.pair_wide_components = true;
  EXPECT_TRUE(TrackerOptions().baseline().pair_wide_components);
  Tracker old({laser("laser", r)}, o);
  for (int k = 0; k <= 9; ++k) old.processFrame(scanOf("laser", k / 25.0, discs(k / 25.0)));
  ASSERT_EQ(old.lastHypotheses().size(), 1u);
  EXPECT_EQ(old.lastHypotheses()[0].parts, 2);
  EXPECT_NEAR((old.lastHypotheses()[0].centroid - Eigen::Vector2d(0.0, 1.0)).norm(), 0.0, 0.03);
  ASSERT_EQ(old.tracks().size(), 1u);
  EXPECT_NEAR((old.tracks()[0].position() - Eigen::Vector2d(0.0, 1.0)).norm(), 0.0, 0.03);
}

TEST(Tracker, TorsoOfA3DSensorAbsorbsTheLegsItStandsOn) {
  // A 3D sensor sees a torso (r = 0.16 m, 1.0 m .. 1.7 m) and two legs (r = 0.07 m, up to
  // 0.8 m) 0.4 m in front of and behind it, apart from the torso by more than the cluster link:
  // one hypothesis at the torso's centre (the legs do not move it), height 1.7 m.
  PointCloud c;
  c.header.stamp = 0.0;
  c.header.sensor_id = "cloud";
  auto ring = [&](const Eigen::Vector2d& p, double rr, double z0, double z1) {
    for (double z = z0; z <= z1 + 1e-9; z += 0.1) {
      for (int k = 0; k < 36; ++k) {
        const double an = k * M_PI / 18.0;
        c.points.emplace_back(static_cast<float>(p.x() + rr * std::cos(an)),
                              static_cast<float>(p.y() + rr * std::sin(an)), static_cast<float>(z));
      }
    }
  };
  const Eigen::Vector2d torso(1.0, 2.0);
  ring(torso, 0.16, 1.0, 1.7);
  ring(torso + Eigen::Vector2d(0.45, 0.0), 0.07, 0.2, 0.8);
  ring(torso - Eigen::Vector2d(0.45, 0.0), 0.07, 0.2, 0.8);
  Tracker tr({cloud()});
  ASSERT_EQ(tr.processFrame(c), Status::kSuccess);
  const std::vector<Hypothesis>& h = tr.lastHypotheses();
  ASSERT_EQ(h.size(), 1u);
  EXPECT_EQ(h[0].parts, 3);
  EXPECT_NEAR((h[0].centroid - torso).norm(), 0.0, 0.02);
  EXPECT_NEAR(h[0].height, 1.7, 0.051);
  EXPECT_EQ(tr.tracks().size(), 1u);
}

TEST(Tracker, DuplicateTrackOfOneBodyIsDeletedAndTheOlderIdKept) {
  // Two discs 0.6 m apart (across the direction of motion) walk at 0.5 m/s and close the gap
  // within 0.6 s until they coincide (grouping off, two confirmed tracks): one blob, which
  // both tracks share (merge rule). They then move alike, and the younger is deleted once it
  // has duplicated the older for duplicate_time; the older id stays.
  TrackerOptions o;
  o.group_person_parts = false;
  o.birth_gate = o.split_radius;
  Tracker tr({laser("laser", 0.1)}, o);
  std::uint64_t older = 0;
  for (int k = 0; k <= 60; ++k) {
    const double t = k / 25.0;
    const Eigen::Vector2d c(-1.0 + 0.5 * t, 1.0);
    const double gap = k < 10 ? 0.3 : std::max(0.0, 0.3 - 0.02 * (k - 10));
    std::vector<Disc> d{{c + Eigen::Vector2d(0.0, -gap), 0.1, 1.7}};
    if (gap > 0.0) d.push_back({c + Eigen::Vector2d(0.0, gap), 0.1, 1.7});
    tr.processFrame(scanOf("laser", t, d));
    if (k == 9) {
      ASSERT_EQ(confirmedTracks(tr).size(), 2u);
      older = std::min(tr.tracks()[0].id, tr.tracks()[1].id);
    }
  }
  ASSERT_EQ(tr.tracks().size(), 1u);
  EXPECT_EQ(tr.tracks()[0].id, older);
}

TEST(Tracker, TrackCapAndStaticMap) {
  TrackerOptions o;
  o.max_tracks = 4;
  Tracker tr({laser()}, o);
  std::vector<Disc> d;
  // Eight bodies wider than a leg (r = 0.3 m), 0.9 m apart: more than the birth gate, so
  // neither leg pairing nor the birth gate joins them.
  for (int i = 0; i < 8; ++i) d.push_back({{-3.15 + 0.9 * i, 1.5}, 0.3, 1.7});
  for (int k = 0; k <= 25; ++k) tr.processFrame(scanOf("laser", k / 25.0, d));
  EXPECT_EQ(tr.tracks().size(), 4u);
  EXPECT_EQ(confirmedTracks(tr).size(), 4u);
  EXPECT_GT(tr.stats().births_dropped, 0u);

  // A target on a workbench of the static map is not tracked.
  Tracker ts({laser()});
  ts.setStaticFootprints({{Eigen::Vector2d(0.5, 1.0), Eigen::Vector2d(0.6, 0.4), 0.0}});
  for (int k = 0; k <= 25; ++k)
    ts.processFrame(scanOf("laser", k / 25.0, {{{0.5, 1.0}, 0.1, 1.7}}));
  EXPECT_TRUE(ts.tracks().empty());
}

TEST(Tracker, PersonStandingStillForTenMinutesAmongWalkers) {
  // 10 simulated minutes at 12.5 Hz: one person stands, one walks a loop, clutter blinks.
  const std::uint64_t seed = 3;
  Rng rng(seed);
  Tracker tr({laser()});
  const Eigen::Vector2d still(-1.0, 1.5);
  std::uint64_t still_id = 0;
  std::size_t most = 0;
  for (int k = 0; k <= 7500; ++k) {
    const double t = k / 12.5;
    std::vector<Disc> d{{still, 0.1, 1.7},
                        {{1.0 + 0.8 * std::cos(0.5 * t), 2.0 + 0.8 * std::sin(0.5 * t)}, 0.1, 1.7}};
    if (rng.uniform01() < 0.2) d.push_back({{4.0 * rng.uniform01() - 2.0, 3.5}, 0.05, 1.0});
    ASSERT_NE(tr.processFrame(scanOf("laser", t, d)), Status::kInvalidInput);
    most = std::max(most, tr.tracks().size());
    if (k == 50) {
      for (const Track& x : tr.tracks()) {
        if ((x.position() - still).norm() < 0.1) still_id = x.id;
      }
    }
  }
  ASSERT_NE(still_id, 0u);
  const Track* s = tr.findTrack(still_id);
  ASSERT_NE(s, nullptr) << "seed " << seed;
  EXPECT_FALSE(s->moving);
  EXPECT_LE(most, 8u) << "seed " << seed;
}

TEST(Tracker, NoAllocationAfterWarmUp) {
  Tracker tr({laser(), cloud()});
  auto discs = [](double t) {
    return std::vector<Disc>{{{-1.0 + 0.5 * t, 1.0}, 0.1, 1.7}, {{1.0, 1.0 - 0.3 * t}, 0.2, 1.5}};
  };
  std::vector<LaserScan> scans;
  std::vector<PointCloud> clouds;
  for (int k = 0; k < 80; ++k) {
    scans.push_back(scanOf("laser", k / 25.0, discs(k / 25.0)));
    clouds.push_back(cloudOf("cloud", k / 25.0 + 0.01, discs(k / 25.0 + 0.01)));
  }
  std::vector<SensorFrame> frames;
  for (int k = 0; k < 80; ++k) {
    frames.emplace_back(scans[static_cast<std::size_t>(k)]);
    frames.emplace_back(clouds[static_cast<std::size_t>(k)]);
  }
  ObstaclePredictions pred;
  for (int k = 0; k < 60; ++k) {
    tr.processFrame(frames[static_cast<std::size_t>(k)]);
    tr.predict(k / 50.0, pred);
  }
  ASSERT_EQ(confirmedTracks(tr).size(), 2u);
  const long before = test::allocationCount();
  for (std::size_t k = 60; k < frames.size(); ++k) {
    ASSERT_EQ(tr.processFrame(frames[k]), Status::kSuccess);
    ASSERT_EQ(tr.predict(static_cast<double>(k) / 50.0, pred), Status::kSuccess);
  }
  EXPECT_EQ(test::allocationCount() - before, 0);
}

TEST(Tracker, SelfFilterRemovesRobotPoints) {
  UrdfOptions uo;
  uo.planar_base = true;
  uo.tip_link = "tcp";
  const auto model = UrdfRobotModel::fromFile(resourcePath("robots/omnirob_lwr4.urdf"), uo);
  KinematicsData data = model->makeData();
  Eigen::VectorXd q = model->neutralConfiguration();
  ASSERT_EQ(model->forwardKinematics(q, data), Status::kSuccess);
  Tracker tr({laser()}, {}, model);
  // The laser 1.5 m in front of the platform (at the origin) looks at it and at a person.
  const Eigen::Isometry3d pose = laserPose(0.0, -1.5);
  FrameContext ctx;
  ctx.kinematics = &data;
  for (int k = 0; k <= 10; ++k) {
    ASSERT_EQ(
        tr.processFrame(
            scanOf("laser", k / 25.0, {{{1.2, 0.0}, 0.1, 1.7}, {{0.0, 0.0}, 0.3, 0.7}}, pose), ctx),
        Status::kSuccess);
  }
  EXPECT_GT(tr.stats().points_robot, 0u);
  ASSERT_EQ(tr.tracks().size(), 1u);
  EXPECT_NEAR(tr.tracks()[0].position().x(), 1.2, 0.05);
  // Without kinematics: processed, unfiltered, and said so.
  EXPECT_EQ(tr.processFrame(scanOf("laser", 0.5, {}, pose)), Status::kApproximate);
}

TEST(Tracker, RejectsBadOptions) {
  TrackerOptions o;
  o.gate_probability = 1.5;
  try {
    Tracker tr({laser()}, o);
    FAIL() << "accepted";
  } catch (const InvalidArgumentError& e) {
    EXPECT_NE(std::string(e.what()).find("gate_probability"), std::string::npos) << e.what();
  }
  o = TrackerOptions{};
  o.confirm_window = 2;  // < confirm_hits
  EXPECT_THROW(Tracker({laser()}, o), InvalidArgumentError);
  TrackingSensor s = laser();
  s.measurement_sigma = -1.0;
  EXPECT_THROW(Tracker({s}), InvalidArgumentError);
  EXPECT_THROW(Tracker({laser(), laser()}), InvalidArgumentError);
  Tracker tr({laser()});
  EXPECT_THROW(tr.setGraspTargets({}), InvalidArgumentError);  // no robot model
  EXPECT_TRUE(TrackerOptions{}.baseline().use_features == false);
}

}  // namespace
}  // namespace safemanip
