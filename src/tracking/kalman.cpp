#include "safemanip/tracking/kalman.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>

namespace safemanip {
namespace {

bool finite(const Eigen::Vector2d& v) noexcept { return v.allFinite(); }

}  // namespace

double chiSquare2Quantile(double p) noexcept {
  if (!(p >= 0.0 && p < 1.0)) return std::numeric_limits<double>::quiet_NaN();
  return -2.0 * std::log1p(-p);
}

CvState ConstantVelocityKalman::initialize(double stamp, const Eigen::Vector2d& z,
                                           const Eigen::Matrix2d& R, double sigma_v) noexcept {
  CvState s;
  s.stamp = stamp;
  s.x << z, 0.0, 0.0;
  s.P.setZero();
  s.P.topLeftCorner<2, 2>() = R;
  s.P.bottomRightCorner<2, 2>() = Eigen::Matrix2d::Identity() * (sigma_v * sigma_v);
  return s;
}

Eigen::Matrix4d ConstantVelocityKalman::transition(double dt) noexcept {
  Eigen::Matrix4d F = Eigen::Matrix4d::Identity();
  F(0, 2) = dt;
  F(1, 3) = dt;
  return F;
}

Eigen::Matrix4d ConstantVelocityKalman::processNoise(double dt) const noexcept {
  const double dt2 = dt * dt;
  const double a = q_ * dt2 * dt / 3.0;
  const double b = q_ * dt2 / 2.0;
  const double c = q_ * dt;
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
  Q(0, 0) = Q(1, 1) = a;
  Q(0, 2) = Q(2, 0) = Q(1, 3) = Q(3, 1) = b;
  Q(2, 2) = Q(3, 3) = c;
  return Q;
}

Status ConstantVelocityKalman::predict(const CvState& in, double stamp,
                                       CvState& out) const noexcept {
  if (!std::isfinite(stamp) || !std::isfinite(in.stamp) || !in.x.allFinite() ||
      !in.P.allFinite() || !(q_ >= 0.0) || !std::isfinite(q_)) {
    return Status::kInvalidInput;
  }
  const double dt = stamp - in.stamp;
  const Eigen::Matrix4d F = transition(dt);
  if (dt >= 0.0) {
    const Eigen::Matrix4d P = F * in.P * F.transpose() + processNoise(dt);
    out.x = F * in.x;
    out.P = 0.5 * (P + P.transpose());
  } else {
    out.x = F * in.x;  // retrodicted mean; covariance kept (see the header)
    out.P = in.P;
  }
  out.stamp = stamp;
  return Status::kSuccess;
}

Status ConstantVelocityKalman::innovation(const CvState& predicted, const Eigen::Vector2d& z,
                                          const Eigen::Matrix2d& R, CvInnovation& out) noexcept {
  if (!finite(z) || !R.allFinite() || !predicted.x.allFinite() || !predicted.P.allFinite()) {
    return Status::kInvalidInput;
  }
  const Eigen::Vector2d y = z - predicted.x.head<2>();
  const Eigen::Matrix2d S = predicted.P.topLeftCorner<2, 2>() + R;
  const double det = S(0, 0) * S(1, 1) - S(0, 1) * S(1, 0);
  if (!(det > 0.0) || !(S(0, 0) > 0.0)) return Status::kInvalidInput;
  Eigen::Matrix2d Si;
  Si << S(1, 1), -S(0, 1), -S(1, 0), S(0, 0);
  Si /= det;
  out.y = y;
  out.S = S;
  out.mahalanobis2 = y.dot(Si * y);
  return Status::kSuccess;
}

Status ConstantVelocityKalman::update(CvState& state, const Eigen::Vector2d& z,
                                      const Eigen::Matrix2d& R) noexcept {
  CvInnovation inn;
  const Status s = innovation(state, z, R, inn);
  if (s != Status::kSuccess) return s;
  const Eigen::Matrix2d& S = inn.S;
  const double det = S(0, 0) * S(1, 1) - S(0, 1) * S(1, 0);
  Eigen::Matrix2d Si;
  Si << S(1, 1), -S(0, 1), -S(1, 0), S(0, 0);
  Si /= det;
  const Eigen::Matrix<double, 4, 2> K = state.P.leftCols<2>() * Si;  // P H^T S^-1
  Eigen::Matrix4d IKH = Eigen::Matrix4d::Identity();
  IKH.leftCols<2>() -= K;  // I - K H with H = [I 0]
  const Eigen::Matrix4d P = IKH * state.P * IKH.transpose() + K * R * K.transpose();
  state.x += K * inn.y;
  state.P = 0.5 * (P + P.transpose());
  return Status::kSuccess;
}

double ConstantVelocityKalman::velocityStatistic(const CvState& state) noexcept {
  const Eigen::Matrix2d Pv = state.P.bottomRightCorner<2, 2>();
  const double det = Pv(0, 0) * Pv(1, 1) - Pv(0, 1) * Pv(1, 0);
  if (!(det > 0.0) || !std::isfinite(det)) return std::numeric_limits<double>::quiet_NaN();
  Eigen::Matrix2d Pi;
  Pi << Pv(1, 1), -Pv(0, 1), -Pv(1, 0), Pv(0, 0);
  Pi /= det;
  const Eigen::Vector2d v = state.x.tail<2>();
  return v.dot(Pi * v);
}

}  // namespace safemanip
