// bench_tracking: per-frame cost of the tracker (Tracker::processFrame) on one core, with the
// position-only baseline beside it in this executable.
//
// The input is live: the crowded evaluation scene (share/safemanip/scenes/tracking_crowded.yaml,
// 13 people and 2 trolleys, the demonstrator's two SICK S300 at 25 Hz and two Kinects at 30 Hz
// with 640 x 480 pixels, decimated into the grid by the tracker's depth_stride) runs in the
// simulator; after a 3 s warm-up (every frame processed, about 15 confirmed tracks) every frame
// is still processed, but only the frames of the benchmark's sensor kind are timed (manual
// timing: the simulator's rendering is not measured). Each iteration is one frame. Times are the
// thread's CPU time (CLOCK_THREAD_CPUTIME_ID): the shared build machines are loaded, and wall
// times there include preemption; the wall-clock p99 is reported beside it (wall_p99_ms).
//
//   BM_LaserScanUpdate/features   one S300 scan (541 beams) into the tracker with features
//   BM_LaserScanUpdate/baseline   the same frames into the position-only baseline
//   BM_DepthFrameUpdate/features  one Kinect frame (307,200 pixels, stride 4: 19,200 points)
//   BM_DepthFrameUpdate/baseline
// Counters: p50_ms and p99_ms of the per-frame CPU times, wall_p99_ms, tracks = mean number of
// confirmed tracks at the timed frames, hypotheses = mean hypotheses per timed frame.
//
// Targets (issue): laser scan p50 <= 1 ms and p99 <= 3 ms with 15 tracks; depth frame <= 5 ms.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <memory>
#include <variant>
#include <vector>

#include "safemanip/core/resources.hpp"
#include "safemanip/sim/sim_world.hpp"
#include "safemanip/tracking/tracker.hpp"
#include "tracking/tracking_eval.hpp"

namespace {

using namespace safemanip;

/// CPU time of the calling thread [s].
double cpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// The simulator and one tracker, stepped frame by frame.
class LiveRun {
 public:
  explicit LiveRun(bool features)
      : world_(sim::loadScene(resourcePath("scenes/tracking_crowded.yaml"))),
        data_(world_.model().makeData()),
        command_(Eigen::VectorXd::Zero(world_.model().numJoints())) {
    std::vector<TrackingSensor> sensors;
    for (std::size_t i = 0; i < world_.numSensors(); ++i) {
      TrackingSensor s;
      s.id = world_.sensorSpec(i).id;
      s.kind = world_.sensorSpec(i).type == sim::SensorType::kLaser
                   ? TrackingSensorKind::kLaser2D
                   : TrackingSensorKind::kDepthCamera;
      sensors.push_back(s);
    }
    TrackerOptions options;
    if (!features) options = options.baseline();
    tracker_ = std::make_unique<Tracker>(sensors, options, world_.robot().modelPtr());
    tracker_->setStaticFootprints(eval::staticFootprints(world_.scene()));
    while (world_.time() < 3.0) step(false, nullptr);
  }

  /// Steps until a frame of the wanted kind has been processed; returns its processFrame time
  /// [s] (several due at once: the first one's).
  double next(bool laser, int& tracks, int& hypotheses, double& wall) {
    double seconds = -1.0;
    while (seconds < 0.0) step(laser, &seconds);
    wall = wall_;
    tracks = 0;
    for (const Track& t : tracker_->tracks()) tracks += t.confirmed() ? 1 : 0;
    hypotheses = hypotheses_;
    return seconds;
  }

 private:
  void step(bool laser, double* seconds) {
    world_.step(1.0 / 150.0, command_);
    std::vector<sim::LabelledFrame> frames = world_.pollSensors();
    if (frames.empty()) return;
    world_.model().forwardKinematics(world_.robot().position(), data_);
    for (const sim::LabelledFrame& lf : frames) {
      FrameContext ctx;
      ctx.kinematics = &data_;
      ctx.attached = &world_.robot().attachedObjects();
      const bool is_laser = std::holds_alternative<LaserScan>(lf.frame);
      const auto w0 = std::chrono::steady_clock::now();
      const double c0 = cpuSeconds();
      tracker_->processFrame(lf.frame, ctx);
      const double s = cpuSeconds() - c0;
      const double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
      if (seconds != nullptr && *seconds < 0.0 && is_laser == laser) {
        *seconds = s;
        wall_ = w;
        hypotheses_ = static_cast<int>(tracker_->lastHypotheses().size());
      }
    }
  }

  sim::SimWorld world_;
  KinematicsData data_;
  Eigen::VectorXd command_;
  std::unique_ptr<Tracker> tracker_;
  int hypotheses_ = 0;
  double wall_ = 0.0;
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

void runUpdates(benchmark::State& state, bool features, bool laser) {
  LiveRun run(features);
  std::vector<double> samples, walls;
  double tracks_sum = 0.0, hyp_sum = 0.0;
  for (auto _ : state) {
    int tracks = 0, hypotheses = 0;
    double wall = 0.0;
    const double s = run.next(laser, tracks, hypotheses, wall);
    state.SetIterationTime(s);
    samples.push_back(s * 1e3);
    walls.push_back(wall * 1e3);
    tracks_sum += tracks;
    hyp_sum += hypotheses;
  }
  const double n = static_cast<double>(std::max<std::size_t>(1, samples.size()));
  state.counters["p50_ms"] = percentile(samples, 0.50);
  state.counters["p99_ms"] = percentile(samples, 0.99);
  state.counters["wall_p99_ms"] = percentile(walls, 0.99);
  state.counters["tracks"] = tracks_sum / n;
  state.counters["hypotheses"] = hyp_sum / n;
}

void BM_LaserScanUpdate(benchmark::State& state, bool features) {
  runUpdates(state, features, true);
}
void BM_DepthFrameUpdate(benchmark::State& state, bool features) {
  runUpdates(state, features, false);
}

BENCHMARK_CAPTURE(BM_LaserScanUpdate, features, true)
    ->UseManualTime()
    ->Iterations(500)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LaserScanUpdate, baseline, false)
    ->UseManualTime()
    ->Iterations(500)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DepthFrameUpdate, features, true)
    ->UseManualTime()
    ->Iterations(300)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DepthFrameUpdate, baseline, false)
    ->UseManualTime()
    ->Iterations(300)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
