#include "safemanip/monitoring/joint_state_history.hpp"

#include <cmath>
#include <limits>

#include "safemanip/core/error.hpp"

namespace safemanip {

JointStateHistory::JointStateHistory(const RobotModel& model, std::size_t capacity,
                                     double tolerance)
    : model_(&model), tolerance_(tolerance) {
  SAFEMANIP_CHECK(capacity >= 2, InvalidArgumentError,
                  "JointStateHistory: capacity must be at least 2, got ", capacity);
  SAFEMANIP_CHECK(std::isfinite(tolerance) && tolerance >= 0.0, InvalidArgumentError,
                  "JointStateHistory: tolerance must be finite and >= 0, got ", tolerance);
  stamps_.assign(capacity, 0.0);
  samples_.setZero(model.numJoints(), static_cast<Eigen::Index>(capacity));
}

Status JointStateHistory::push(double stamp, const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  if (q.size() != samples_.rows() || !std::isfinite(stamp) || !q.allFinite()) {
    return Status::kInvalidInput;
  }
  if (size_ > 0 && !(stamp > newest())) return Status::kStaleInput;
  stamps_[head_] = stamp;
  samples_.col(static_cast<Eigen::Index>(head_)) = q;
  head_ = (head_ + 1) % stamps_.size();
  if (size_ < stamps_.size()) ++size_;
  return Status::kSuccess;
}

double JointStateHistory::oldest() const noexcept {
  return size_ == 0 ? std::numeric_limits<double>::quiet_NaN() : stamps_[slot(0)];
}

double JointStateHistory::newest() const noexcept {
  return size_ == 0 ? std::numeric_limits<double>::quiet_NaN() : stamps_[slot(size_ - 1)];
}

Eigen::Ref<const Eigen::VectorXd> JointStateHistory::newestConfiguration() const noexcept {
  return samples_.col(static_cast<Eigen::Index>(slot(size_ - 1)));
}

Status JointStateHistory::at(double stamp, Eigen::Ref<Eigen::VectorXd> q) const noexcept {
  if (q.size() != samples_.rows() || !std::isfinite(stamp)) return Status::kInvalidInput;
  if (size_ == 0) return Status::kStaleInput;
  const double first = oldest();
  const double last = newest();
  if (stamp < first - tolerance_ || stamp > last + tolerance_) return Status::kStaleInput;
  if (stamp <= first) {
    q = samples_.col(static_cast<Eigen::Index>(slot(0)));
    return Status::kSuccess;
  }
  if (stamp >= last) {
    q = samples_.col(static_cast<Eigen::Index>(slot(size_ - 1)));
    return Status::kSuccess;
  }
  // Binary search for the first sample newer than `stamp` (stamps increase strictly).
  std::size_t lo = 0;
  std::size_t hi = size_ - 1;  // stamps_[slot(hi)] > stamp >= stamps_[slot(lo)]
  while (hi - lo > 1) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (stamps_[slot(mid)] <= stamp) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  const double t0 = stamps_[slot(lo)];
  const double t1 = stamps_[slot(hi)];
  const double s = (stamp - t0) / (t1 - t0);
  model_->interpolate(samples_.col(static_cast<Eigen::Index>(slot(lo))),
                      samples_.col(static_cast<Eigen::Index>(slot(hi))), s, q);
  return Status::kSuccess;
}

}  // namespace safemanip
