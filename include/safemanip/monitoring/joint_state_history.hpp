#pragma once
/// @file
/// A bounded history of the robot's joint state, so that a sensor frame can be placed and
/// self-filtered with the configuration the robot had when the frame was captured.

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "safemanip/core/robot_model.hpp"
#include "safemanip/core/status.hpp"

namespace safemanip {

/// A ring buffer of (stamp, configuration) samples with strictly increasing stamps.
///
/// push() and at() are noexcept and do not allocate (the buffer is sized by the constructor).
/// at() interpolates between the two samples around the requested time with the model's
/// interpolate() (continuous joints wrap); times before the oldest or after the newest sample
/// (beyond `tolerance`) are rejected, never extrapolated.
class JointStateHistory {
 public:
  /// @param model the robot (must outlive the history).
  /// @param capacity samples kept, >= 2.
  /// @param tolerance how far outside [oldest, newest] a query may lie and still get the nearest
  ///        sample [s], >= 0 (covers clock jitter between the joint-state and sensor sources).
  /// @throws InvalidArgumentError naming the value.
  JointStateHistory(const RobotModel& model, std::size_t capacity = 512, double tolerance = 1e-3);

  /// Appends a sample.
  /// @return kInvalidInput for a wrong size or non-finite values (nothing stored); kStaleInput
  ///         if `stamp` is not newer than the newest sample (nothing stored); kSuccess.
  Status push(double stamp, const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;

  /// The configuration at `stamp` into `q` (sized to the model's joints by the caller).
  /// @return kStaleInput if the history is empty or `stamp` lies outside it by more than the
  ///         tolerance; kInvalidInput for a wrong size of `q` or a non-finite stamp; kSuccess.
  Status at(double stamp, Eigen::Ref<Eigen::VectorXd> q) const noexcept;

  std::size_t size() const noexcept { return size_; }
  std::size_t capacity() const noexcept { return stamps_.size(); }
  bool empty() const noexcept { return size_ == 0; }
  /// Stamp of the oldest / newest sample (NaN if empty).
  double oldest() const noexcept;
  double newest() const noexcept;
  /// The newest sample (the history must not be empty).
  Eigen::Ref<const Eigen::VectorXd> newestConfiguration() const noexcept;
  void clear() noexcept { size_ = 0; }

 private:
  std::size_t slot(std::size_t age_from_oldest) const noexcept {
    return (head_ + stamps_.size() - size_ + age_from_oldest) % stamps_.size();
  }

  const RobotModel* model_;
  double tolerance_;
  std::vector<double> stamps_;
  Eigen::MatrixXd samples_;  // one column per slot
  std::size_t head_ = 0;     // next slot to write
  std::size_t size_ = 0;
};

}  // namespace safemanip
