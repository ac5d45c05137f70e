// Constant-velocity Kalman filter against hand-computed numbers.
#include <gtest/gtest.h>

#include <cmath>

#include "safemanip/tracking/kalman.hpp"

namespace safemanip {
namespace {

TEST(ChiSquare2, QuantilesMatchTables) {
  // Tabulated chi-square quantiles with 2 degrees of freedom.
  EXPECT_NEAR(chiSquare2Quantile(0.95), 5.991, 1e-3);
  EXPECT_NEAR(chiSquare2Quantile(0.99), 9.210, 1e-3);
  EXPECT_NEAR(chiSquare2Quantile(0.999), 13.816, 1e-3);
  EXPECT_TRUE(std::isnan(chiSquare2Quantile(1.0)));
}

TEST(ConstantVelocityKalman, PredictAndUpdateMatchHandComputation) {
  // One axis by hand: P0 = diag(0.01, 1), dt = 1, q = 1.
  // F P F^T = [[0.01 + 1, 1], [1, 1]]; Q = [[1/3, 1/2], [1/2, 1]];
  // P- = [[1.343333, 1.5], [1.5, 2]].
  ConstantVelocityKalman kf(1.0);
  CvState s = ConstantVelocityKalman::initialize(2.0, Eigen::Vector2d(0.0, 0.0),
                                                 Eigen::Matrix2d::Identity() * 0.01, 1.0);
  CvState p;
  ASSERT_EQ(kf.predict(s, 3.0, p), Status::kSuccess);
  const double ppp = 0.01 + 1.0 + 1.0 / 3.0, ppv = 1.5, pvv = 2.0;
  EXPECT_NEAR(p.P(0, 0), ppp, 1e-12);
  EXPECT_NEAR(p.P(0, 2), ppv, 1e-12);
  EXPECT_NEAR(p.P(2, 2), pvv, 1e-12);
  EXPECT_NEAR(p.P(1, 1), ppp, 1e-12);
  EXPECT_NEAR(p.P(0, 1), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(p.stamp, 3.0);

  // Update with z = (1, 0), R = 0.01 I: S = ppp + 0.01, K = (ppp, ppv) / S per axis.
  const double S = ppp + 0.01;
  const double kp = ppp / S, kv = ppv / S;
  CvInnovation inn;
  ASSERT_EQ(ConstantVelocityKalman::innovation(p, Eigen::Vector2d(1.0, 0.0),
                                               Eigen::Matrix2d::Identity() * 0.01, inn),
            Status::kSuccess);
  EXPECT_NEAR(inn.mahalanobis2, 1.0 / S, 1e-12);
  ASSERT_EQ(ConstantVelocityKalman::update(p, Eigen::Vector2d(1.0, 0.0),
                                           Eigen::Matrix2d::Identity() * 0.01),
            Status::kSuccess);
  EXPECT_NEAR(p.x(0), kp, 1e-12);
  EXPECT_NEAR(p.x(2), kv, 1e-12);
  EXPECT_NEAR(p.x(1), 0.0, 1e-12);
  EXPECT_NEAR(p.x(3), 0.0, 1e-12);
  // P+ = (I - K H) P-: pp = ppp (1 - kp), pv = ppv (1 - kp), vv = pvv - kv ppv.
  EXPECT_NEAR(p.P(0, 0), ppp * (1.0 - kp), 1e-12);
  EXPECT_NEAR(p.P(0, 2), ppv * (1.0 - kp), 1e-12);
  EXPECT_NEAR(p.P(2, 2), pvv - kv * ppv, 1e-12);
}

TEST(ConstantVelocityKalman, RetrodictionMovesMeanOnly) {
  ConstantVelocityKalman kf(1.0);
  CvState s;
  s.stamp = 5.0;
  s.x << 1.0, 2.0, 0.5, -1.0;
  CvState b;
  ASSERT_EQ(kf.predict(s, 4.0, b), Status::kSuccess);
  EXPECT_NEAR(b.x(0), 0.5, 1e-12);
  EXPECT_NEAR(b.x(1), 3.0, 1e-12);
  EXPECT_TRUE(b.P.isApprox(s.P));
}

TEST(ConstantVelocityKalman, RejectsNonFiniteInput) {
  ConstantVelocityKalman kf(1.0);
  CvState s;
  CvState out = s;
  out.x(0) = 7.0;
  EXPECT_EQ(kf.predict(s, std::nan(""), out), Status::kInvalidInput);
  EXPECT_EQ(out.x(0), 7.0);
  EXPECT_EQ(ConstantVelocityKalman::update(s, Eigen::Vector2d(std::nan(""), 0.0),
                                           Eigen::Matrix2d::Identity()),
            Status::kInvalidInput);
  EXPECT_EQ(s.x(0), 0.0);
  EXPECT_EQ(ConstantVelocityKalman::update(s, Eigen::Vector2d(0.0, 0.0), Eigen::Matrix2d::Zero() -
                                                                            s.P.topLeftCorner<2, 2>()),
            Status::kInvalidInput);
}

TEST(ConstantVelocityKalman, VelocityStatistic) {
  CvState s;
  s.x << 0.0, 0.0, 0.3, 0.4;
  s.P = Eigen::Matrix4d::Identity() * 0.01;
  // v^T P^-1 v = 0.25 / 0.01.
  EXPECT_NEAR(ConstantVelocityKalman::velocityStatistic(s), 25.0, 1e-9);
}

}  // namespace
}  // namespace safemanip
