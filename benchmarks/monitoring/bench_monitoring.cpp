// Monitoring benchmarks: the workspace monitor's fused update, its distance query and its
// end-to-end latency on the simulated use case (share/safemanip/scenes/use_case.yaml), each
// beside its baseline in this executable.
//
// Frames: one second of the use case (t in (2 s, 3 s], a co-worker crossing behind the robot,
// which stands in front of workbench A) rendered once before timing: 30 frames of each Kinect
// (640 x 480, 30 Hz) and 25 scans of each SICK S300 (541 beams, 25 Hz). Every case uses these
// frames, cycled. The monitor caches a sensor's sets while its frame does not change, so every
// timed update is given four new frames (re-stamped copies, a new stamp and sequence each
// cycle): a full update processes all of them.
//
// Fused update (WorkspaceMonitor, default options: a 4 m x 4 m x 2.5 m volume at 5 cm, 320,000
// voxels; per-sensor self-filter, P / O / R / V / F sets, fusion, robot voxels, statistics):
//   BM_FusedUpdate_PaperSensors            2 Kinects + 2 S300, one cycle = pushJointState +
//                                          4 addFrame + update
//   BM_FusedUpdate_PaperSensors_2Threads   the same with WorkspaceMonitorOptions::threads = 2
//   BM_FusedUpdate_DepthCameras/N          2 S300 + N depth cameras (N = 1, 2, 4; cameras 3 and
//                                          4 are the two Kinects' frames again under their own
//                                          ids, configured as extra sensors with the same
//                                          mounts); /2 is the paper's set
//   BM_FusedUpdate_DepthCameras_2Threads/N the same with 2 threads
//   BM_FusedUpdate_KinectFrame             one Kinect alone (to compare with the per-frame
//                                          OctoMap figures)
// Their baselines, the same points at the same resolution (5 cm) into a new octomap::OcTree
// per cycle:
//   BM_OctomapInsertPointCloud_PaperSensors             insertPointCloud (default ray casting)
//   BM_OctomapInsertPointCloudDiscretized_PaperSensors  insertPointCloud(..., discretize = true)
//   BM_OctomapInsertPointCloud_KinectFrame, BM_OctomapInsertPointCloudDiscretized_KinectFrame
// What the baselines get: every valid return of each frame (finite, within the sensor's
// [range_min, range_max]: 0.8 m to 4 m depth for the Kinect, 0.1 m to 29.5 m for the S300) as a
// point in the base frame, computed before timing, with the frame's sensor origin; no-return
// and invalid rays are dropped, and there is no self-filter (the robot's own points are
// inserted as obstacles). All points lie within the sensor's maximum range already, so
// maxrange = -1 crops nothing further. The baselines thus do less than the monitor: no
// projection from the raw frame, no self-filter, no occlusion sets, no fusion.
//
// Distance (the 10-DoF demonstrator in the snapshot's base frame):
//   BM_MonitorDistance_Query/0        WorkspaceMonitor::distance on a snapshot whose distance
//                                     fields are built (both results: obstacles and obstacles
//                                     + unknown), at the snapshot's configuration
//   BM_MonitorDistance_Query/1        the same cycling 64 seeded arm configurations
//   BM_MonitorDistance_FirstQuery     the first distance() of each new snapshot (builds the
//                                     two distance fields, then queries)
//   BM_FclOctreeDistance_SameModel/0,1  baseline: the snapshot as VoxelObstacleModel::toOcTree
//                                     in an fcl::OcTree, fcl::distance of every robot shape
//                                     against it (occupied and occluded voxels are its
//                                     occupied leaves: the monitor's "obstacles" result);
//                                     counters fcl_minus_monitor_*: the arm's FCL distance
//                                     minus the monitor's, where FCL's is below 0.3 m
// The platform's padded box reaches below the volume's floor (z = 0), where the monitor's
// fields count space as obstacle, so its distance there is 0; the agreement is taken over the
// arm (LinkGroup::kManipulator).
//
// Latency (BM_MonitorLatency_PaperSensors_RealTime/threads, and _CpuTimeline: the same replay on a
// virtual clock advanced by the CPU time of each update): the frames replayed in real time
// (frame i is delivered at wall time w0 + t_i for its stamp t_i), every arrival triggers an
// update, frames arriving during an update are added before the next one. The latency of frame
// i is w_publish - (w0 + t_i) for the first snapshot that includes it, i.e. the wall time from
// the arrival of the frame that triggered that update to the snapshot's publication plus
// frame i's age at fusion (t_fusion - t_i).
//
// Per-call times are taken with a steady clock (manual timing); medians and 99th percentiles
// are counters (ms or us) over the iterations of a run.
#include <benchmark/benchmark.h>
#include <fcl/fcl.h>
#include <octomap/OcTree.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "common/sim_monitoring.hpp"
#include "safemanip/collision/voxel_distance.hpp"
#include "safemanip/collision/voxel_obstacle_model.hpp"
#include "safemanip/core/random.hpp"
#include "safemanip/core/resources.hpp"
#include "safemanip/monitoring/workspace_monitor.hpp"
#include "safemanip/sim/scene.hpp"
#include "safemanip/sim/sim_world.hpp"

namespace {

using namespace safemanip;
using Clock = std::chrono::steady_clock;

constexpr double kDt = 1.0 / 150.0;      // simulation step: divides 1/25 s and 1/30 s
constexpr double kStart = 2.0;           // recorded window (kStart, kStart + kWindow] [s]
constexpr double kWindow = 1.0;          // a multiple of both sensor periods
constexpr double kCycle = 1.0 / 30.0;    // one fused update per Kinect period [s]
constexpr std::size_t kNumConfigs = 64;  // seeded arm configurations of the distance cases
constexpr int kWarmup = 5;               // untimed cycles before timing (buffers sized)
constexpr double kAgreementRange = 0.3;  // FCL and monitor distances compared below this [m]

// Recording order of the paper's sensors.
enum SensorSlot : std::size_t { kLaserFront = 0, kLaserRear = 1, kKinectLeft = 2, kKinectRight = 3 };
const std::vector<std::string> kPaperSensors = {"laser_front", "laser_rear", "kinect_left",
                                                "kinect_right"};

SensorHeader& mutableHeader(SensorFrame& frame) {
  return std::visit([](auto& f) -> SensorHeader& { return f.header; }, frame);
}

// One second of frames of the paper's sensors, their OctoMap point clouds, and the robot.
struct Recording {
  std::shared_ptr<const RobotModel> model;
  Eigen::VectorXd q;  // the standing robot's configuration (world frame, planar base)
  Eigen::Isometry3d base_T_world = Eigen::Isometry3d::Identity();
  std::vector<MonitoredSensor> sensors;           // kPaperSensors order
  std::vector<std::vector<SensorFrame>> frames;   // per sensor, in stamp order
  std::vector<std::vector<octomap::Pointcloud>> clouds;  // valid returns, base frame
  std::vector<std::vector<octomap::point3d>> origins;   // sensor origins, base frame
};

// The valid returns of a frame as base-frame points.
void toCloud(const SensorFrame& frame, const Eigen::Isometry3d& base_T_world,
             octomap::Pointcloud& cloud, octomap::point3d& origin) {
  const SensorHeader& h = headerOf(frame);
  const Eigen::Isometry3d base_T_sensor = base_T_world * h.world_T_sensor;
  const Eigen::Vector3d o = base_T_sensor.translation();
  origin = octomap::point3d(static_cast<float>(o.x()), static_cast<float>(o.y()),
                            static_cast<float>(o.z()));
  const auto push = [&](const Eigen::Vector3d& p_sensor) {
    const Eigen::Vector3d p = base_T_sensor * p_sensor;
    cloud.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  };
  if (const auto* image = std::get_if<DepthImage>(&frame)) {
    const CameraIntrinsics& k = image->intrinsics;
    for (int v = 0; v < k.height; ++v) {
      for (int u = 0; u < k.width; ++u) {
        const double z = image->at(u, v);
        if (!std::isfinite(z) || z < image->range_min || z > image->range_max) continue;
        push(z * k.ray(u, v));
      }
    }
  } else if (const auto* scan = std::get_if<LaserScan>(&frame)) {
    for (std::size_t i = 0; i < scan->ranges.size(); ++i) {
      const double r = scan->ranges[i];
      if (!std::isfinite(r) || r < scan->range_min || r > scan->range_max) continue;
      push(r * scan->beamDirection(i));
    }
  }
}

Recording& recording() {
  static Recording rec = [] {
    Recording r;
    const sim::Scene scene = sim::loadScene(resourcePath("scenes/use_case.yaml"));
    sim::SimWorld world(scene);
    r.model = world.robot().modelPtr();
    r.sensors = testing::monitoredSensorsFor(scene, kPaperSensors);
    // monitoredSensorsFor keeps the scene's order; put them in kPaperSensors order.
    std::vector<MonitoredSensor> ordered;
    for (const std::string& id : kPaperSensors) {
      for (const MonitoredSensor& m : r.sensors) {
        if (m.id == id) ordered.push_back(m);
      }
    }
    r.sensors = ordered;
    r.frames.resize(kPaperSensors.size());
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(world.model().numJoints());
    const int skip = static_cast<int>(std::lround(kStart / kDt));
    for (int i = 0; i < skip; ++i) world.step(kDt, zero);
    world.pollSensors();  // the frames due so far: rendered once, not recorded
    const int steps = static_cast<int>(std::lround(kWindow / kDt));
    for (int i = 0; i < steps; ++i) {
      world.step(kDt, zero);
      for (sim::LabelledFrame& f : world.pollSensors()) {
        const std::string& id = headerOf(f.frame).sensor_id;
        for (std::size_t s = 0; s < kPaperSensors.size(); ++s) {
          if (kPaperSensors[s] == id) r.frames[s].push_back(std::move(f.frame));
        }
      }
    }
    r.q = world.robot().position();
    r.base_T_world = worldTBase(*r.model, r.q).inverse();
    r.clouds.resize(r.frames.size());
    r.origins.resize(r.frames.size());
    for (std::size_t s = 0; s < r.frames.size(); ++s) {
      r.clouds[s].resize(r.frames[s].size());
      r.origins[s].resize(r.frames[s].size());
      for (std::size_t k = 0; k < r.frames[s].size(); ++k) {
        toCloud(r.frames[s][k], r.base_T_world, r.clouds[s][k], r.origins[s][k]);
      }
    }
    return r;
  }();
  return rec;
}

// Median and 99th percentile (nearest rank) of `values`, scaled, as counters <name>_p50 / _p99.
void reportPercentiles(benchmark::State& state, std::vector<double> values, const std::string& name) {
  if (values.empty()) return;
  std::sort(values.begin(), values.end());
  const auto at = [&](double f) {
    const auto rank = static_cast<std::size_t>(std::ceil(f * static_cast<double>(values.size())));
    return values[std::min(values.size() - 1, rank == 0 ? 0 : rank - 1)];
  };
  state.counters[name + "_p50"] = at(0.5);
  state.counters[name + "_p99"] = at(0.99);
}

double msBetween(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// CPU time of the process (all its threads) [ms]: on a machine shared with other jobs the wall
// time includes time the scheduler gave to others.
double processCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

// A monitor fed with re-stamped recorded frames, one new frame per sensor and cycle.
struct MonitorRig {
  struct Source {
    std::size_t slot;    // recording sensor
    std::string id;      // monitor sensor id
    double age;          // fusion time minus the frame's stamp [s], < kCycle
    std::size_t offset;  // frame index offset (copies of a Kinect show other moments)
  };
  std::vector<Source> sources;
  std::unique_ptr<WorkspaceMonitor> monitor;
  MonitorSnapshot snapshot;
  double t = 100.0;  // the monitor's clock [s]
  std::size_t cycle = 0;
  std::uint64_t sequence = 0;

  MonitorRig(std::vector<Source> s, int threads) : sources(std::move(s)) {
    Recording& rec = recording();
    std::vector<MonitoredSensor> configs;
    for (const Source& src : sources) {
      MonitoredSensor m = rec.sensors[src.slot];
      m.id = src.id;
      configs.push_back(m);
    }
    WorkspaceMonitorOptions options;
    options.threads = threads;
    monitor = std::make_unique<WorkspaceMonitor>(rec.model, configs, options);
    monitor->pushJointState(t, rec.q);
  }

  // Paper sensors plus `extra_cameras` copies of the Kinects (0, 1 or 2), or only the left
  // Kinect.
  static std::vector<Source> paper(int cameras) {
    std::vector<Source> s = {{kLaserFront, "laser_front", 0.010, 0},
                             {kLaserRear, "laser_rear", 0.030, 0}};
    if (cameras >= 1) s.push_back({kKinectLeft, "kinect_left", 0.0, 0});
    if (cameras >= 2) s.push_back({kKinectRight, "kinect_right", 1.0 / 60.0, 0});
    if (cameras >= 3) s.push_back({kKinectLeft, "kinect_left_copy", 0.0, 15});
    if (cameras >= 4) s.push_back({kKinectRight, "kinect_right_copy", 1.0 / 60.0, 15});
    return s;
  }
  static std::vector<Source> kinectOnly() { return {{kKinectLeft, "kinect_left", 0.0, 0}}; }

  // Adds a recorded frame under `id` and `stamp` (restoring the recording afterwards).
  Status add(SensorFrame& frame, const std::string& id, double stamp) {
    SensorHeader& h = mutableHeader(frame);
    const double old_stamp = h.stamp;
    const std::uint64_t old_sequence = h.sequence;
    const bool rename = h.sensor_id != id;
    std::string old_id;
    if (rename) {
      old_id = h.sensor_id;
      h.sensor_id = id;
    }
    h.stamp = stamp;
    h.sequence = ++sequence;
    const Status s = monitor->addFrame(frame);
    h.stamp = old_stamp;
    h.sequence = old_sequence;
    if (rename) h.sensor_id = old_id;
    return s;
  }

  // One cycle: the joint state, a new frame of every sensor, update(). Returns the update's
  // status (kInvalidInput if a frame was rejected); `update_ms` receives the update's time.
  Status run(double* update_ms = nullptr) {
    Recording& rec = recording();
    t += kCycle;
    monitor->pushJointState(t, rec.q);
    for (const Source& src : sources) {
      std::vector<SensorFrame>& frames = rec.frames[src.slot];
      SensorFrame& f = frames[(cycle + src.offset) % frames.size()];
      if (add(f, src.id, t - src.age) != Status::kSuccess) return Status::kInvalidInput;
    }
    ++cycle;
    const Clock::time_point t0 = Clock::now();
    const Status s = monitor->update(snapshot);
    if (update_ms != nullptr) *update_ms = msBetween(t0, Clock::now());
    return s;
  }

  // Checks that the last snapshot fused every sensor, fresh and uncorrupted.
  bool healthy() const {
    if (snapshot.status != Status::kSuccess || snapshot.sensors.size() != sources.size()) return false;
    for (const SensorHealth& h : snapshot.sensors) {
      if (!h.used || h.stale || h.corrupt) return false;
    }
    return true;
  }
};

// ---- fused update -------------------------------------------------------------------------------

void fusedUpdate(benchmark::State& state, std::vector<MonitorRig::Source> sources, int threads) {
  MonitorRig rig(std::move(sources), threads);
  for (int i = 0; i < kWarmup; ++i) rig.run();
  if (!rig.healthy()) {
    state.SkipWithError("the monitor did not fuse every sensor");
    return;
  }
  std::vector<double> cycle_ms, cpu_ms, update_ms;
  std::size_t rays = 0;
  for (auto _ : state) {
    double u = 0.0;
    const double c0 = processCpuMs();
    const Clock::time_point t0 = Clock::now();
    const Status s = rig.run(&u);
    const Clock::time_point t1 = Clock::now();
    cpu_ms.push_back(processCpuMs() - c0);
    if (s != Status::kSuccess || !rig.healthy()) {
      state.SkipWithError("update failed");
      break;
    }
    benchmark::DoNotOptimize(rig.snapshot.model.get());
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
    cycle_ms.push_back(msBetween(t0, t1));
    update_ms.push_back(u);
    for (const SensorHealth& h : rig.snapshot.sensors) rays += h.stats.rays;
  }
  reportPercentiles(state, cycle_ms, "ms");
  reportPercentiles(state, cpu_ms, "cpu_ms");
  reportPercentiles(state, update_ms, "update_ms");
  const VoxelObstacleModel& m = *rig.snapshot.model;
  state.counters["rays"] = static_cast<double>(rays) / static_cast<double>(std::max<std::size_t>(cycle_ms.size(), 1));
  state.counters["occupied"] = static_cast<double>(m.count(VoxelLabel::kOccupied));
  state.counters["occluded"] = static_cast<double>(m.count(VoxelLabel::kOccluded));
  state.counters["free"] = static_cast<double>(m.count(VoxelLabel::kFree));
  state.counters["unknown_fraction"] = rig.snapshot.unknown_fraction;
}

void BM_FusedUpdate_PaperSensors(benchmark::State& state) {
  fusedUpdate(state, MonitorRig::paper(2), 1);
}
BENCHMARK(BM_FusedUpdate_PaperSensors)->UseManualTime()->Iterations(300)->Unit(benchmark::kMillisecond);

void BM_FusedUpdate_PaperSensors_2Threads(benchmark::State& state) {
  fusedUpdate(state, MonitorRig::paper(2), 2);
}
BENCHMARK(BM_FusedUpdate_PaperSensors_2Threads)->UseManualTime()->Iterations(300)->Unit(benchmark::kMillisecond);

void BM_FusedUpdate_DepthCameras(benchmark::State& state) {
  fusedUpdate(state, MonitorRig::paper(static_cast<int>(state.range(0))), 1);
}
BENCHMARK(BM_FusedUpdate_DepthCameras)->Arg(1)->Arg(2)->Arg(4)->UseManualTime()->Iterations(150)->Unit(benchmark::kMillisecond);

void BM_FusedUpdate_DepthCameras_2Threads(benchmark::State& state) {
  fusedUpdate(state, MonitorRig::paper(static_cast<int>(state.range(0))), 2);
}
BENCHMARK(BM_FusedUpdate_DepthCameras_2Threads)->Arg(1)->Arg(2)->Arg(4)->UseManualTime()->Iterations(150)->Unit(benchmark::kMillisecond);

void BM_FusedUpdate_KinectFrame(benchmark::State& state) {
  fusedUpdate(state, MonitorRig::kinectOnly(), 1);
}
BENCHMARK(BM_FusedUpdate_KinectFrame)->UseManualTime()->Iterations(300)->Unit(benchmark::kMillisecond);

// ---- OctoMap baselines --------------------------------------------------------------------------

void octomapInsert(benchmark::State& state, const std::vector<std::size_t>& slots, bool discretize) {
  Recording& rec = recording();
  std::vector<double> ms, cpu_ms;
  std::size_t cycle = 0, points = 0, nodes = 0;
  for (auto _ : state) {
    auto tree = std::make_unique<octomap::OcTree>(0.05);
    const double c0 = processCpuMs();
    const Clock::time_point t0 = Clock::now();
    for (std::size_t slot : slots) {
      const std::size_t k = cycle % rec.clouds[slot].size();
      tree->insertPointCloud(rec.clouds[slot][k], rec.origins[slot][k], -1.0, false, discretize);
    }
    const Clock::time_point t1 = Clock::now();
    cpu_ms.push_back(processCpuMs() - c0);
    benchmark::DoNotOptimize(tree->size());
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
    ms.push_back(msBetween(t0, t1));
    for (std::size_t slot : slots) points += rec.clouds[slot][cycle % rec.clouds[slot].size()].size();
    nodes += tree->size();
    ++cycle;
  }
  reportPercentiles(state, ms, "ms");
  reportPercentiles(state, cpu_ms, "cpu_ms");
  state.counters["points"] = static_cast<double>(points) / static_cast<double>(std::max<std::size_t>(cycle, 1));
  state.counters["tree_nodes"] = static_cast<double>(nodes) / static_cast<double>(std::max<std::size_t>(cycle, 1));
}

const std::vector<std::size_t> kPaperSlots = {kLaserFront, kLaserRear, kKinectLeft, kKinectRight};

void BM_OctomapInsertPointCloud_PaperSensors(benchmark::State& state) {
  octomapInsert(state, kPaperSlots, false);
}
BENCHMARK(BM_OctomapInsertPointCloud_PaperSensors)->UseManualTime()->Iterations(8)->Unit(benchmark::kMillisecond);

void BM_OctomapInsertPointCloudDiscretized_PaperSensors(benchmark::State& state) {
  octomapInsert(state, kPaperSlots, true);
}
BENCHMARK(BM_OctomapInsertPointCloudDiscretized_PaperSensors)->UseManualTime()->Iterations(30)->Unit(benchmark::kMillisecond);

void BM_OctomapInsertPointCloud_KinectFrame(benchmark::State& state) {
  octomapInsert(state, {kKinectLeft}, false);
}
BENCHMARK(BM_OctomapInsertPointCloud_KinectFrame)->UseManualTime()->Iterations(10)->Unit(benchmark::kMillisecond);

void BM_OctomapInsertPointCloudDiscretized_KinectFrame(benchmark::State& state) {
  octomapInsert(state, {kKinectLeft}, true);
}
BENCHMARK(BM_OctomapInsertPointCloudDiscretized_KinectFrame)->UseManualTime()->Iterations(30)->Unit(benchmark::kMillisecond);

// ---- distance -----------------------------------------------------------------------------------

// The snapshot's configuration and 63 seeded arm configurations (platform at the base origin),
// as snapshots sharing one model (the monitor builds the distance fields once for it).
// Only configurations whose robot bounds lie inside the monitored volume and inside the region of
// the snapshot's distance fields, with every arm link frame at least 0.25 m above the floor, are
// kept: outside them the fields count the space as obstacle, which FCL's octree does not.
std::vector<MonitorSnapshot> probes(const MonitorSnapshot& snapshot, bool many) {
  std::vector<MonitorSnapshot> out(1, snapshot);
  if (!many) return out;
  const RobotModel& model = *recording().model;
  RobotVoxelDistance bounds_of(model);
  KinematicsData data = model.makeData();
  model.forwardKinematics(baseFrameConfiguration(model, snapshot.configuration), data);
  const Eigen::AlignedBox3d own = bounds_of.robotBounds(data, nullptr);
  const VoxelGridSpec& g = snapshot.model->grid();
  Eigen::AlignedBox3d allowed(own.min().array() - WorkspaceMonitorOptions{}.distance_range,
                              own.max().array() + WorkspaceMonitorOptions{}.distance_range);
  allowed = allowed.intersection(Eigen::AlignedBox3d(g.origin, g.maxCorner()));
  allowed.min().z() = own.min().z();  // the platform's padded box reaches below the floor
  const auto arm_above_floor = [&] {
    for (int l = 0; l < model.numLinks(); ++l) {
      if (linkGroup(model, l) == LinkGroup::kManipulator &&
          data.world_T_link[static_cast<std::size_t>(l)].translation().z() < 0.25) {
        return false;
      }
    }
    return true;
  };
  Rng rng(41);
  Eigen::VectorXd q = snapshot.configuration;
  while (out.size() < kNumConfigs) {
    model.sampleUniform(rng, q);
    for (std::size_t j = 0; j < model.joints().size(); ++j) {
      const auto jj = static_cast<Eigen::Index>(j);
      if (model.joints()[j].planar_base) q[jj] = snapshot.configuration[jj];
    }
    model.forwardKinematics(baseFrameConfiguration(model, q), data);
    if (!allowed.contains(bounds_of.robotBounds(data, nullptr)) || !arm_above_floor()) continue;
    out.push_back(snapshot);
    out.back().configuration = q;
  }
  return out;
}

void BM_MonitorDistance_Query(benchmark::State& state) {
  MonitorRig rig(MonitorRig::paper(2), 1);
  for (int i = 0; i < kWarmup; ++i) rig.run();
  MonitorDistance d;
  if (!rig.healthy() || rig.monitor->distance(rig.snapshot, d) != Status::kSuccess) {
    state.SkipWithError("no snapshot or distance");
    return;
  }
  const std::vector<MonitorSnapshot> configs = probes(rig.snapshot, state.range(0) != 0);
  std::vector<double> us;
  us.reserve(1 << 20);
  std::size_t i = 0;
  double sum = 0.0, sum_arm = 0.0, sum_unknown = 0.0;
  for (auto _ : state) {
    const MonitorSnapshot& probe = configs[i++ % configs.size()];
    const Clock::time_point t0 = Clock::now();
    const Status s = rig.monitor->distance(probe, d);
    const Clock::time_point t1 = Clock::now();
    if (s != Status::kSuccess) {
      state.SkipWithError("distance failed");
      break;
    }
    const double nearest = d.obstacles.minimum.distance;
    benchmark::DoNotOptimize(nearest);
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
    if (us.size() < us.capacity()) us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    sum += nearest;
    sum_arm += d.obstacles.manipulator_minimum.distance;
    sum_unknown += d.including_unknown.manipulator_minimum.distance;
  }
  reportPercentiles(state, us, "us");
  const double n = static_cast<double>(std::max<std::size_t>(i, 1));
  state.counters["distance_m"] = sum / n;
  state.counters["arm_distance_m"] = sum_arm / n;
  state.counters["arm_including_unknown_m"] = sum_unknown / n;
}
BENCHMARK(BM_MonitorDistance_Query)->Arg(0)->Arg(1)->UseManualTime()->MinTime(0.5)->Unit(benchmark::kMicrosecond);

void BM_MonitorDistance_FirstQuery(benchmark::State& state) {
  MonitorRig rig(MonitorRig::paper(2), 1);
  for (int i = 0; i < kWarmup; ++i) rig.run();
  MonitorDistance d;
  std::vector<double> ms, cpu_ms;
  for (auto _ : state) {
    if (rig.run() != Status::kSuccess || !rig.healthy()) {  // a new snapshot, not timed
      state.SkipWithError("update failed");
      break;
    }
    const double c0 = processCpuMs();
    const Clock::time_point t0 = Clock::now();
    const Status s = rig.monitor->distance(rig.snapshot, d);
    const Clock::time_point t1 = Clock::now();
    cpu_ms.push_back(processCpuMs() - c0);
    if (s != Status::kSuccess || d.sequence != rig.snapshot.sequence) {
      state.SkipWithError("distance failed");
      break;
    }
    const double nearest = d.obstacles.minimum.distance;
    benchmark::DoNotOptimize(nearest);
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
    ms.push_back(msBetween(t0, t1));
  }
  reportPercentiles(state, ms, "ms");
  reportPercentiles(state, cpu_ms, "cpu_ms");
}
BENCHMARK(BM_MonitorDistance_FirstQuery)->UseManualTime()->Iterations(100)->Unit(benchmark::kMillisecond);

// FCL geometry of a robot shape (the demonstrator has primitives only).
std::shared_ptr<fcl::CollisionGeometryd> fclGeometry(const Shape& shape) {
  switch (shape.type) {
    case ShapeType::kSphere: return std::make_shared<fcl::Sphered>(shape.radius);
    case ShapeType::kBox: return std::make_shared<fcl::Boxd>(shape.box_size);
    case ShapeType::kCylinder: return std::make_shared<fcl::Cylinderd>(shape.radius, shape.length);
    case ShapeType::kCapsule: return std::make_shared<fcl::Capsuled>(shape.radius, shape.length);
    case ShapeType::kMesh: break;
  }
  return nullptr;
}

void BM_FclOctreeDistance_SameModel(benchmark::State& state) {
  MonitorRig rig(MonitorRig::paper(2), 1);
  for (int i = 0; i < kWarmup; ++i) rig.run();
  if (!rig.healthy()) {
    state.SkipWithError("no snapshot");
    return;
  }
  const RobotModel& model = *recording().model;
  const std::vector<MonitorSnapshot> configs = probes(rig.snapshot, state.range(0) != 0);
  // The monitor's obstacle distances for the same configurations (for the agreement counter).
  std::vector<double> monitor_distance;
  MonitorDistance d;
  for (const MonitorSnapshot& p : configs) {
    if (rig.monitor->distance(p, d) != Status::kSuccess) {
      state.SkipWithError("distance failed");
      return;
    }
    monitor_distance.push_back(d.obstacles.manipulator_minimum.distance);
  }
  // Forward kinematics in the base frame (what distance() does), before timing.
  std::vector<KinematicsData> kinematics;
  for (const MonitorSnapshot& p : configs) {
    kinematics.push_back(model.makeData());
    model.forwardKinematics(baseFrameConfiguration(model, p.configuration), kinematics.back());
  }
  std::shared_ptr<const octomap::OcTree> octree(rig.snapshot.model->toOcTree());
  auto tree = std::make_shared<fcl::OcTreed>(octree);
  fcl::CollisionObjectd octree_object(tree);
  octree_object.computeAABB();
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> shapes;
  std::vector<int> shape_link;
  std::vector<Eigen::Isometry3d> link_T_shape;
  std::vector<double> padding;
  std::vector<char> arm;  // the shape belongs to a manipulator link
  for (int l = 0; l < model.numLinks(); ++l) {
    const LinkInfo& info = model.links()[static_cast<std::size_t>(l)];
    for (const CollisionGeometry& g : info.collision) {
      auto geometry = fclGeometry(g.shape);
      if (!geometry) continue;
      shapes.push_back(std::make_unique<fcl::CollisionObjectd>(geometry));
      shape_link.push_back(l);
      link_T_shape.push_back(g.link_T_shape);
      padding.push_back(info.padding);
      arm.push_back(linkGroup(model, l) == LinkGroup::kManipulator ? 1 : 0);
    }
  }
  std::vector<double> ms;
  std::size_t i = 0;
  double gap_min = std::numeric_limits<double>::infinity(), gap_max = -gap_min;
  double sum = 0.0, sum_arm = 0.0;
  std::size_t compared = 0;
  for (auto _ : state) {
    const std::size_t c = i++ % configs.size();
    const KinematicsData& data = kinematics[c];
    const Clock::time_point t0 = Clock::now();
    double nearest = std::numeric_limits<double>::infinity(), nearest_arm = nearest;
    for (std::size_t k = 0; k < shapes.size(); ++k) {
      const Eigen::Isometry3d pose =
          data.world_T_link[static_cast<std::size_t>(shape_link[k])] * link_T_shape[k];
      shapes[k]->setTransform(pose.linear(), pose.translation());
      shapes[k]->computeAABB();
      fcl::DistanceRequestd request(true);
      fcl::DistanceResultd result;
      fcl::distance(shapes[k].get(), &octree_object, request, result);
      nearest = std::min(nearest, result.min_distance - padding[k]);
      if (arm[k] != 0) nearest_arm = std::min(nearest_arm, result.min_distance - padding[k]);
    }
    const Clock::time_point t1 = Clock::now();
    benchmark::DoNotOptimize(nearest);
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
    ms.push_back(msBetween(t0, t1));
    // Agreement where both are exact: near obstacles (the monitor's fields end at their
    // region's boundary, which counts as obstacle, so far distances are capped there).
    if (nearest_arm < kAgreementRange) {
      gap_min = std::min(gap_min, nearest_arm - monitor_distance[c]);
      gap_max = std::max(gap_max, nearest_arm - monitor_distance[c]);
      ++compared;
    }
    sum += nearest;
    sum_arm += nearest_arm;
  }
  reportPercentiles(state, ms, "ms");
  state.counters["distance_m"] = sum / static_cast<double>(std::max<std::size_t>(i, 1));
  state.counters["arm_distance_m"] = sum_arm / static_cast<double>(std::max<std::size_t>(i, 1));
  state.counters["compared"] = static_cast<double>(compared);
  state.counters["fcl_minus_monitor_min_m"] = gap_min;
  state.counters["fcl_minus_monitor_max_m"] = gap_max;
  state.counters["octree_leaves"] = static_cast<double>(octree->getNumLeafNodes());
}
BENCHMARK(BM_FclOctreeDistance_SameModel)->Arg(0)->Arg(1)->UseManualTime()->Iterations(64)->Unit(benchmark::kMillisecond);

// ---- latency ------------------------------------------------------------------------------------

// The replay of the recorded frames (see the file comment). With `cpu_timeline` the wall clock
// is replaced by a virtual one that advances by the process CPU time of each addFrame + update
// and jumps to the next arrival when idle: the latency on an otherwise idle core, unaffected by
// other jobs on the machine (one thread only).
void monitorLatency(benchmark::State& state, int threads, bool cpu_timeline) {
  constexpr int kLaps = 3;  // replays of the recorded second
  Recording& rec = recording();
  struct Event {
    double stamp;
    std::size_t slot, index;
  };
  std::vector<Event> events;
  for (int lap = 0; lap < kLaps; ++lap) {
    for (std::size_t s = 0; s < rec.frames.size(); ++s) {
      for (std::size_t k = 0; k < rec.frames[s].size(); ++k) {
        events.push_back({headerOf(rec.frames[s][k]).stamp + lap * kWindow, s, k});
      }
    }
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const Event& a, const Event& b) { return a.stamp < b.stamp; });
  const double t_first = events.front().stamp;
  const auto arrival_ms = [&](const Event& ev) { return (ev.stamp - t_first) * 1e3; };
  for (auto _ : state) {
    MonitorRig rig({{kLaserFront, "laser_front", 0, 0},
                    {kLaserRear, "laser_rear", 0, 0},
                    {kKinectLeft, "kinect_left", 0, 0},
                    {kKinectRight, "kinect_right", 0, 0}},
                   threads);
    // Warm-up on the first lap's frames (sizes the buffers), not timed; the replay's stamps
    // follow on the monitor's clock.
    const double warm_shift = rig.t + 1.0 - t_first;
    const double shift = warm_shift + 2.0 * kWindow;
    for (std::size_t e = 0; e < events.size() / kLaps; ++e) {
      const Event& ev = events[e];
      rig.monitor->pushJointState(ev.stamp + warm_shift, rec.q);
      rig.add(rec.frames[ev.slot][ev.index], kPaperSensors[ev.slot], ev.stamp + warm_shift);
      rig.monitor->update(rig.snapshot);
    }
    if (!rig.healthy()) {
      state.SkipWithError("the warm-up did not fuse every sensor");
      return;
    }
    std::vector<double> latency_ms, update_ms, age_ms;
    std::size_t updates = 0, e = 0, rejected = 0, dropped = 0;
    const Clock::time_point w0 = Clock::now() + std::chrono::milliseconds(20);
    double virtual_ms = 0.0;
    const auto now_ms = [&] { return cpu_timeline ? virtual_ms : msBetween(w0, Clock::now()); };
    while (e < events.size()) {
      const double next = arrival_ms(events[e]);
      if (cpu_timeline) {
        virtual_ms = std::max(virtual_ms, next);
      } else {
        std::this_thread::sleep_until(w0 + std::chrono::duration_cast<Clock::duration>(
                                               std::chrono::duration<double, std::milli>(next)));
      }
      const double now = now_ms();
      const double c0 = processCpuMs();
      const std::size_t batch = e;
      while (e < events.size() && arrival_ms(events[e]) <= now) {
        const Event& ev = events[e];
        rig.monitor->pushJointState(ev.stamp + shift, rec.q);  // equal stamps: rejected, harmless
        if (rig.add(rec.frames[ev.slot][ev.index], kPaperSensors[ev.slot], ev.stamp + shift) !=
            Status::kSuccess) {
          ++rejected;
        }
        ++e;
      }
      const double u0 = now_ms();
      const double uc0 = processCpuMs();
      const Status s = rig.monitor->update(rig.snapshot);
      const double uc1 = processCpuMs();
      if (cpu_timeline) virtual_ms += uc1 - c0;
      const double published = now_ms();
      if (s != Status::kSuccess) {
        state.SkipWithError("update failed");
        return;
      }
      ++updates;
      update_ms.push_back(cpu_timeline ? uc1 - uc0 : published - u0);
      for (std::size_t j = batch; j < e; ++j) {
        // A frame followed by a newer one of its sensor in the same batch was never fused.
        bool superseded = false;
        for (std::size_t later = j + 1; later < e; ++later) {
          superseded = superseded || events[later].slot == events[j].slot;
        }
        if (superseded) {
          ++dropped;
          continue;
        }
        latency_ms.push_back(published - arrival_ms(events[j]));
        age_ms.push_back((rig.snapshot.stamp - (events[j].stamp + shift)) * 1e3);
      }
    }
    state.SetIterationTime(now_ms() * 1e-3);
    reportPercentiles(state, latency_ms, "latency_ms");
    reportPercentiles(state, update_ms, "update_ms");
    reportPercentiles(state, age_ms, "age_at_fusion_ms");
    state.counters["latency_max_ms"] = *std::max_element(latency_ms.begin(), latency_ms.end());
    state.counters["frames_fused"] = static_cast<double>(latency_ms.size());
    state.counters["frames_dropped"] = static_cast<double>(dropped);
    state.counters["updates"] = static_cast<double>(updates);
    state.counters["rejected"] = static_cast<double>(rejected);
  }
}

void BM_MonitorLatency_PaperSensors_RealTime(benchmark::State& state) {
  monitorLatency(state, static_cast<int>(state.range(0)), false);
}
BENCHMARK(BM_MonitorLatency_PaperSensors_RealTime)->ArgName("threads")->Arg(1)->Arg(2)->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_MonitorLatency_PaperSensors_CpuTimeline(benchmark::State& state) {
  monitorLatency(state, 1, true);
}
BENCHMARK(BM_MonitorLatency_PaperSensors_CpuTimeline)->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
