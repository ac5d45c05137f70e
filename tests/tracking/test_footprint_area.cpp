// Geometry of predicted footprints (include/safemanip/tracking/footprint_area.hpp) against
// closed forms, hand computation and brute force.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "safemanip/core/random.hpp"
#include "safemanip/tracking/footprint_area.hpp"

namespace safemanip {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Perimeter of the ellipse as a polygon with n vertices (converges as 1 / n^2).
double polygonPerimeter(double a, double b, int n) {
  double sum = 0.0;
  Eigen::Vector2d prev(a, 0.0);
  for (int i = 1; i <= n; ++i) {
    const double t = 2.0 * kPi * i / n;
    const Eigen::Vector2d p(a * std::cos(t), b * std::sin(t));
    sum += (p - prev).norm();
    prev = p;
  }
  return sum;
}

/// Distance from p to the ellipse boundary by dense sampling, negative inside.
double bruteSignedDistance(double a, double b, const Eigen::Vector2d& p, int n = 50000) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const double t = 2.0 * kPi * i / n;
    best = std::min(best, (Eigen::Vector2d(a * std::cos(t), b * std::sin(t)) - p).norm());
  }
  const double q = (p.x() / a) * (p.x() / a) + (p.y() / b) * (p.y() / b);
  return q < 1.0 ? -best : best;
}

TEST(FootprintArea, EllipsePerimeterClosedForms) {
  EXPECT_NEAR(ellipsePerimeter(1.5, 1.5), 2.0 * kPi * 1.5, 1e-12);
  EXPECT_NEAR(ellipsePerimeter(2.0, 0.0), 8.0, 1e-12);
  EXPECT_NEAR(ellipsePerimeter(0.0, 0.0), 0.0, 1e-15);
  // a = 2, b = 1: 4 a E(sqrt(3) / 2) = 9.688448220547675 (tabulated complete elliptic integral).
  EXPECT_NEAR(ellipsePerimeter(2.0, 1.0), 9.688448220547675, 1e-12);
  EXPECT_NEAR(ellipsePerimeter(1.0, 2.0), 9.688448220547675, 1e-12);
  // Against a fine polygon (error ~ P (2 pi / n)^2 / 24 < 1e-9 at n = 2e5).
  for (const auto& ab : {Eigen::Vector2d(0.31, 0.07), Eigen::Vector2d(1.0, 0.999),
                         Eigen::Vector2d(5.0, 0.01)}) {
    EXPECT_NEAR(ellipsePerimeter(ab.x(), ab.y()), polygonPerimeter(ab.x(), ab.y(), 200000), 1e-8)
        << ab.transpose();
  }
  EXPECT_TRUE(std::isnan(ellipsePerimeter(-1.0, 1.0)));
  EXPECT_TRUE(std::isnan(ellipsePerimeter(std::nan(""), 1.0)));
}

TEST(FootprintArea, SignedDistanceByHandAndBruteForce) {
  // On the axes: outside along x by 1, along y by 0.5; the centre is b deep inside.
  EXPECT_NEAR(ellipseSignedDistance(2.0, 1.0, Eigen::Vector2d(3.0, 0.0)), 1.0, 1e-12);
  EXPECT_NEAR(ellipseSignedDistance(2.0, 1.0, Eigen::Vector2d(0.0, -1.5)), 0.5, 1e-12);
  EXPECT_NEAR(ellipseSignedDistance(2.0, 1.0, Eigen::Vector2d(0.0, 0.0)), -1.0, 1e-12);
  EXPECT_NEAR(ellipseSignedDistance(1.0, 2.0, Eigen::Vector2d(0.0, 0.0)), -1.0, 1e-12);
  // Circle: |p| - r.
  EXPECT_NEAR(ellipseSignedDistance(0.5, 0.5, Eigen::Vector2d(0.3, 0.4)), 0.0, 1e-12);
  EXPECT_NEAR(ellipseSignedDistance(0.5, 0.5, Eigen::Vector2d(0.6, 0.8)), 0.5, 1e-12);
  // Degenerate: a segment and a point have no inside.
  EXPECT_NEAR(ellipseSignedDistance(1.0, 0.0, Eigen::Vector2d(0.5, 0.3)), 0.3, 1e-12);
  EXPECT_NEAR(ellipseSignedDistance(1.0, 0.0, Eigen::Vector2d(1.3, 0.4)), 0.5, 1e-12);
  EXPECT_NEAR(ellipseSignedDistance(0.0, 0.0, Eigen::Vector2d(0.3, 0.4)), 0.5, 1e-12);
  EXPECT_TRUE(std::isnan(ellipseSignedDistance(1.0, 1.0, Eigen::Vector2d(std::nan(""), 0.0))));
  const std::uint64_t seed = 11;
  Rng rng(seed);
  for (int i = 0; i < 40; ++i) {
    const double a = rng.uniform(0.05, 1.5), b = rng.uniform(0.05, 1.5);
    const Eigen::Vector2d p(rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0));
    EXPECT_NEAR(ellipseSignedDistance(a, b, p), bruteSignedDistance(a, b, p), 1e-4)
        << "seed " << seed << " case " << i << ": a " << a << " b " << b << " p "
        << p.transpose();
  }
}

TEST(FootprintArea, CovarianceEllipseAxesAndOrientation) {
  const double angle = 0.3;
  const Eigen::Matrix2d R = Eigen::Rotation2Dd(angle).toRotationMatrix();
  const Eigen::Matrix2d P = R * Eigen::Vector2d(4.0, 1.0).asDiagonal() * R.transpose();
  Eigen::Vector2d axes;
  double orientation = 0.0;
  covarianceEllipse(P, 2.0, axes, orientation);
  EXPECT_NEAR(axes.x(), 4.0, 1e-12);  // 2 sqrt(4)
  EXPECT_NEAR(axes.y(), 2.0, 1e-12);  // 2 sqrt(1)
  EXPECT_NEAR(orientation, angle, 1e-12);
  // Isotropic: a circle; a rank-1 covariance: a segment.
  covarianceEllipse(0.25 * Eigen::Matrix2d::Identity(), 3.0, axes, orientation);
  EXPECT_NEAR(axes.x(), 1.5, 1e-12);
  EXPECT_NEAR(axes.y(), 1.5, 1e-12);
  covarianceEllipse(Eigen::Vector2d(0.0, 0.09).asDiagonal(), 1.0, axes, orientation);
  EXPECT_NEAR(axes.x(), 0.3, 1e-12);
  EXPECT_NEAR(axes.y(), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(orientation), kPi / 2.0, 1e-12);
}

TEST(FootprintArea, AreaOfTheMinkowskiSumAgainstCounting) {
  FootprintAt disc;
  disc.radius = 0.4;
  EXPECT_FALSE(hasEllipse(disc));
  EXPECT_NEAR(footprintArea(disc), kPi * 0.16, 1e-12);
  FootprintAt f;
  f.center = Eigen::Vector2d(1.0, -2.0);
  f.body_radius = 0.5;
  f.semi_axes = Eigen::Vector2d(2.0, 1.0);
  f.orientation = 0.7;
  f.radius = 2.5;
  ASSERT_TRUE(hasEllipse(f));
  // pi a b + P r + pi r^2 = 2 pi + 9.688448220547675 * 0.5 + 0.25 pi.
  const double expected = 2.0 * kPi + 9.688448220547675 * 0.5 + 0.25 * kPi;
  EXPECT_NEAR(footprintArea(f), expected, 1e-12);
  // Counting grid cells whose centre is within body_radius of the ellipse (brute force).
  const double h = 0.01;
  double counted = 0.0;
  for (double x = -3.0; x <= 3.0; x += h) {
    for (double y = -3.0; y <= 3.0; y += h) {
      if (ellipseSignedDistance(2.0, 1.0, Eigen::Vector2d(x, y)) <= 0.5) counted += h * h;
    }
  }
  EXPECT_NEAR(counted, expected, 0.003 * expected);
  // The tighter area is never larger than its enclosing disc.
  EXPECT_LT(footprintArea(f), kPi * f.radius * f.radius);
}

TEST(FootprintArea, DiscContainmentByHandAndBruteForce) {
  FootprintAt f;
  f.center = Eigen::Vector2d(0.5, 0.5);
  f.body_radius = 0.2;
  f.semi_axes = Eigen::Vector2d(1.0, 0.5);
  f.orientation = kPi / 2.0;  // major axis along world y
  f.radius = 1.2;
  // 1.1 m up from the centre: 0.1 m outside the ellipse; fits a disc of 0.2 - 0.1 = 0.1 m.
  EXPECT_TRUE(footprintContainsDisc(f, Eigen::Vector2d(0.5, 1.6), 0.099));
  EXPECT_FALSE(footprintContainsDisc(f, Eigen::Vector2d(0.5, 1.6), 0.101));
  // 0.6 m right of the centre (across the major axis): 0.1 m outside as well.
  EXPECT_TRUE(footprintContainsDisc(f, Eigen::Vector2d(1.1, 0.5), 0.099));
  EXPECT_FALSE(footprintContainsDisc(f, Eigen::Vector2d(1.1, 0.5), 0.101));
  // A disc larger than the body radius: only deep inside the ellipse (0.5 + 0.2 = 0.7 at most).
  EXPECT_TRUE(footprintContainsDisc(f, f.center, 0.699));
  EXPECT_FALSE(footprintContainsDisc(f, f.center, 0.701));
  EXPECT_FALSE(footprintContainsDisc(f, Eigen::Vector2d(std::nan(""), 0.0), 0.1));
  // Without ellipse fields: the disc of `radius`.
  FootprintAt disc;
  disc.center = Eigen::Vector2d(1.0, 1.0);
  disc.radius = 0.5;
  EXPECT_TRUE(footprintContainsDisc(disc, Eigen::Vector2d(1.3, 1.0), 0.199));
  EXPECT_FALSE(footprintContainsDisc(disc, Eigen::Vector2d(1.3, 1.0), 0.201));

  // Random discs against brute force: the disc is inside the (convex) Minkowski sum iff every
  // point of its boundary is within body_radius of some point of the filled ellipse.
  const std::uint64_t seed = 5;
  Rng rng(seed);
  int decided = 0;
  for (int i = 0; i < 60; ++i) {
    FootprintAt g;
    g.center = Eigen::Vector2d(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
    g.semi_axes = Eigen::Vector2d(rng.uniform(0.05, 0.8), rng.uniform(0.05, 0.8));
    g.body_radius = rng.uniform(0.05, 0.4);
    g.orientation = rng.uniform(-kPi, kPi);
    g.radius = g.body_radius + g.semi_axes.maxCoeff();
    const Eigen::Vector2d c = g.center + Eigen::Vector2d(rng.uniform(-1.0, 1.0),
                                                         rng.uniform(-1.0, 1.0));
    const double rho = rng.uniform(0.02, 0.5);
    const Eigen::Matrix2d Rt = Eigen::Rotation2Dd(-g.orientation).toRotationMatrix();
    const double a = g.semi_axes.x(), b = g.semi_axes.y();
    // Largest distance of a boundary point of the disc to the filled ellipse.
    double worst = 0.0;
    for (int j = 0; j < 48; ++j) {
      const double t = 2.0 * kPi * j / 48;
      const Eigen::Vector2d q = Rt * (c + rho * Eigen::Vector2d(std::cos(t), std::sin(t)) -
                                      g.center);
      double d = 0.0;
      if ((q.x() / a) * (q.x() / a) + (q.y() / b) * (q.y() / b) > 1.0) {
        d = std::numeric_limits<double>::infinity();
        for (int k = 0; k < 1500; ++k) {
          const double s = 2.0 * kPi * k / 1500;
          d = std::min(d, (Eigen::Vector2d(a * std::cos(s), b * std::sin(s)) - q).norm());
        }
      }
      worst = std::max(worst, d);
    }
    // Sampling errors are below 2e-3 m (48 boundary points of a disc <= 0.5 m: sagitta 1e-3 m;
    // 1500 of an ellipse <= 0.8 m): decide only cases with a clear margin.
    if (std::abs(worst - g.body_radius) < 0.01) continue;
    ++decided;
    EXPECT_EQ(footprintContainsDisc(g, c, rho), worst <= g.body_radius)
        << "seed " << seed << " case " << i << ": worst " << worst << " body " << g.body_radius;
  }
  EXPECT_GE(decided, 40) << "seed " << seed;
}

}  // namespace
}  // namespace safemanip
