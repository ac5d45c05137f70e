#pragma once
/// @file
/// Geometry of predicted footprints (safemanip::FootprintAt): the area as the Minkowski sum of
/// the body disc and the covariance ellipse, its size, and whether a disc (a true footprint)
/// lies inside it. Used by the evaluation and by consumers that want the tighter ellipse rather
/// than the enclosing disc. All functions are noexcept and allocation-free.

#include <Eigen/Core>

#include "safemanip/core/prediction.hpp"

namespace safemanip {

/// Perimeter of the ellipse with semi-axes a, b >= 0 [m], exact to rounding (Gauss' arithmetic-
/// geometric mean series); 4 a for b = 0, 2 pi a for a circle. NaN for a negative or non-finite
/// axis.
double ellipsePerimeter(double a, double b) noexcept;

/// Signed distance of point p (in the ellipse's own frame: x along the semi-axis a) to the
/// boundary of the ellipse x^2 / a^2 + y^2 / b^2 <= 1 [m]: positive outside, negative inside.
/// Degenerate ellipses (b = 0: the segment [-a, a]; a = b = 0: the origin) have no inside.
/// a and b may come in any order. NaN for non-finite input.
double ellipseSignedDistance(double a, double b, const Eigen::Vector2d& p) noexcept;

/// Semi-axes (major, minor) and orientation [rad] of the ellipse {x : x^T P^-1 x <= k^2} of a
/// symmetric positive semi-definite 2 x 2 covariance P [m^2] (negative eigenvalues, from
/// rounding, count as 0). For a Gaussian position error, the probability that it lies inside
/// is 1 - exp(-k^2 / 2) (k = 2.448: 95 %).
void covarianceEllipse(const Eigen::Matrix2d& P, double k, Eigen::Vector2d& semi_axes,
                       double& orientation) noexcept;

/// True if the footprint's ellipse fields are set (body_radius or a semi-axis positive);
/// otherwise the area is the disc of `radius`.
bool hasEllipse(const FootprintAt& f) noexcept;

/// Area of the footprint [m^2]: pi a b + perimeter(a, b) r + pi r^2 (r = body_radius) with an
/// ellipse, pi radius^2 without.
double footprintArea(const FootprintAt& f) noexcept;

/// Whether the disc of `radius` [m] about `center` (world x-y) lies inside the footprint's area
/// (exact: for the convex ellipse E and r = body_radius, the disc of radius rho about c lies in
/// E + disc(r) iff the signed distance of c to E is at most r - rho). Without an ellipse:
/// |center - f.center| + radius <= f.radius. False for non-finite input.
bool footprintContainsDisc(const FootprintAt& f, const Eigen::Vector2d& center,
                           double radius) noexcept;

}  // namespace safemanip
