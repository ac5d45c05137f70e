#include "safemanip/tracking/footprint_area.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace safemanip {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Root s of (r0 z0 / (s + r0))^2 + (z1 / (s + 1))^2 - 1 by bisection (Eberly, "Distance from a
/// point to an ellipse, an ellipsoid, or a hyperellipsoid", 2013: the closest point of the
/// ellipse to a point in the first quadrant, z = y / e, r0 = (e0 / e1)^2).
double ellipseRoot(double r0, double z0, double z1, double g) noexcept {
  const double n0 = r0 * z0;
  double s0 = z1 - 1.0;
  double s1 = g < 0.0 ? 0.0 : std::hypot(n0, z1) - 1.0;
  double s = 0.0;
  for (int i = 0; i < 200; ++i) {
    s = 0.5 * (s0 + s1);
    if (s == s0 || s == s1) break;
    const double ratio0 = n0 / (s + r0);
    const double ratio1 = z1 / (s + 1.0);
    const double gs = ratio0 * ratio0 + ratio1 * ratio1 - 1.0;
    if (gs > 0.0) {
      s0 = s;
    } else if (gs < 0.0) {
      s1 = s;
    } else {
      break;
    }
  }
  return s;
}

/// Distance from (y0, y1), y0, y1 >= 0, to the boundary of the ellipse with e0 >= e1 > 0.
double quadrantDistance(double e0, double e1, double y0, double y1) noexcept {
  if (y1 > 0.0) {
    if (y0 > 0.0) {
      const double z0 = y0 / e0, z1 = y1 / e1;
      const double g = z0 * z0 + z1 * z1 - 1.0;
      if (g == 0.0) return 0.0;
      const double r0 = (e0 / e1) * (e0 / e1);
      const double sbar = ellipseRoot(r0, z0, z1, g);
      const double x0 = r0 * y0 / (sbar + r0);
      const double x1 = y1 / (sbar + 1.0);
      return std::hypot(x0 - y0, x1 - y1);
    }
    return std::abs(y1 - e1);
  }
  const double numer0 = e0 * y0;
  const double denom0 = e0 * e0 - e1 * e1;
  if (numer0 < denom0) {
    const double xde0 = numer0 / denom0;
    const double x0 = e0 * xde0;
    const double x1 = e1 * std::sqrt(std::max(0.0, 1.0 - xde0 * xde0));
    return std::hypot(x0 - y0, x1);
  }
  return std::abs(y0 - e0);
}

}  // namespace

double ellipsePerimeter(double a, double b) noexcept {
  if (!std::isfinite(a) || !std::isfinite(b) || a < 0.0 || b < 0.0) return kNaN;
  if (a < b) std::swap(a, b);
  if (a == 0.0) return 0.0;
  if (b == 0.0) return 4.0 * a;
  // P = 2 pi / AGM(a, b) * (a^2 - sum_n 2^(n-1) c_n^2), c_0^2 = a^2 - b^2, c_{n+1} = (a_n - b_n) / 2.
  double an = a, bn = b;
  double sum = 0.5 * (a * a - b * b);
  double weight = 0.5;
  for (int i = 0; i < 64; ++i) {
    const double c = 0.5 * (an - bn);
    weight *= 2.0;
    sum += weight * c * c;
    const double next_a = 0.5 * (an + bn);
    bn = std::sqrt(an * bn);
    an = next_a;
    if (c <= 1e-17 * a) break;
  }
  return 4.0 * kPi / (an + bn) * (a * a - sum);  // AGM(a, b) = (a_N + b_N) / 2
}

double ellipseSignedDistance(double a, double b, const Eigen::Vector2d& p) noexcept {
  if (!std::isfinite(a) || !std::isfinite(b) || !p.allFinite()) return kNaN;
  a = std::abs(a);
  b = std::abs(b);
  double y0 = std::abs(p.x()), y1 = std::abs(p.y());
  if (a < b) {
    std::swap(a, b);
    std::swap(y0, y1);
  }
  if (a == 0.0) return std::hypot(y0, y1);
  if (b == 0.0) return std::hypot(std::max(0.0, y0 - a), y1);
  const double d = quadrantDistance(a, b, y0, y1);
  const double inside = (y0 / a) * (y0 / a) + (y1 / b) * (y1 / b);
  return inside < 1.0 ? -d : d;
}

void covarianceEllipse(const Eigen::Matrix2d& P, double k, Eigen::Vector2d& semi_axes,
                       double& orientation) noexcept {
  const double a = P(0, 0), b = 0.5 * (P(0, 1) + P(1, 0)), d = P(1, 1);
  const double h = 0.5 * (a - d);
  const double root = std::sqrt(h * h + b * b);
  const double l1 = 0.5 * (a + d) + root;
  const double l2 = 0.5 * (a + d) - root;
  semi_axes = Eigen::Vector2d(k * std::sqrt(std::max(0.0, l1)), k * std::sqrt(std::max(0.0, l2)));
  // Eigenvector of l1: angle 0.5 atan2(2 b, a - d).
  orientation = 0.5 * std::atan2(2.0 * b, a - d);
}

bool hasEllipse(const FootprintAt& f) noexcept {
  return f.body_radius > 0.0 || f.semi_axes.x() > 0.0 || f.semi_axes.y() > 0.0;
}

double footprintArea(const FootprintAt& f) noexcept {
  if (!hasEllipse(f)) return kPi * f.radius * f.radius;
  const double a = f.semi_axes.x(), b = f.semi_axes.y(), r = f.body_radius;
  return kPi * a * b + ellipsePerimeter(a, b) * r + kPi * r * r;
}

bool footprintContainsDisc(const FootprintAt& f, const Eigen::Vector2d& center,
                           double radius) noexcept {
  if (!center.allFinite() || !std::isfinite(radius) || !f.center.allFinite()) return false;
  const Eigen::Vector2d d = center - f.center;
  if (!hasEllipse(f)) return d.norm() + radius <= f.radius;
  const double c = std::cos(f.orientation), s = std::sin(f.orientation);
  const Eigen::Vector2d local(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
  const double sd = ellipseSignedDistance(f.semi_axes.x(), f.semi_axes.y(), local);
  return std::isfinite(sd) && sd <= f.body_radius - radius;
}

}  // namespace safemanip
