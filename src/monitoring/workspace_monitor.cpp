#include "safemanip/monitoring/workspace_monitor.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <limits>
#include <mutex>
#include <thread>

#include "safemanip/core/error.hpp"
#include "sensor_kernels.hpp"

namespace safemanip {

namespace {

// Index of the link the planar base moves (the child of the last planar-base joint), or -1.
int planarBaseLink(const RobotModel& model) {
  int link = -1;
  for (const JointInfo& j : model.joints()) {
    if (j.planar_base) link = j.child_link;
  }
  return link;
}

// Runs job(i) for i in [0, n) on the caller and `workers` threads. Dispatch does not allocate.
class WorkerPool {
 public:
  explicit WorkerPool(int threads) {
    for (int t = 1; t < threads; ++t) workers_.emplace_back([this] { loop(); });
  }
  ~WorkerPool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      quit_ = true;
    }
    wake_.notify_all();
    for (std::thread& w : workers_) w.join();
  }
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  template <typename Job>
  void run(std::size_t n, Job& job) noexcept {
    if (workers_.empty() || n <= 1) {
      for (std::size_t i = 0; i < n; ++i) job(i);
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      job_ = &job;
      call_ = [](void* j, std::size_t i) { (*static_cast<Job*>(j))(i); };
      n_ = n;
      next_.store(0);
      pending_ = workers_.size();
      ++generation_;
    }
    wake_.notify_all();
    work();
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return pending_ == 0; });
  }

 private:
  void work() noexcept {
    for (std::size_t i = next_.fetch_add(1); i < n_; i = next_.fetch_add(1)) call_(job_, i);
  }
  void loop() {
    std::uint64_t seen = 0;
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return quit_ || generation_ != seen; });
        if (quit_) return;
        seen = generation_;
      }
      work();
      {
        std::lock_guard<std::mutex> lock(mutex_);
        --pending_;
      }
      done_.notify_one();
    }
  }

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  bool quit_ = false;
  std::uint64_t generation_ = 0;
  std::size_t pending_ = 0;
  void* job_ = nullptr;
  void (*call_)(void*, std::size_t) = nullptr;
  std::size_t n_ = 0;
  std::atomic<std::size_t> next_{0};
};

bool sameIsometry(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) noexcept {
  return a.matrix() == b.matrix();
}

}  // namespace

Eigen::VectorXd baseFrameConfiguration(const RobotModel& model,
                                       const Eigen::Ref<const Eigen::VectorXd>& q) {
  Eigen::VectorXd out = q;
  const auto& joints = model.joints();
  for (std::size_t j = 0; j < joints.size() && static_cast<Eigen::Index>(j) < out.size(); ++j) {
    if (joints[j].planar_base) out[static_cast<Eigen::Index>(j)] = 0.0;
  }
  return out;
}

Eigen::Isometry3d worldTBase(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q) {
  const int link = planarBaseLink(model);
  if (link < 0) return Eigen::Isometry3d::Identity();
  KinematicsData data = model.makeData();
  if (model.forwardKinematics(q, data) != Status::kSuccess) {
    return Eigen::Isometry3d::Identity();
  }
  // The base link's pose with the planar joints at zero is its fixed offset from the root;
  // world_T_base is the motion the planar joints add to it.
  KinematicsData zero = model.makeData();
  if (model.forwardKinematics(baseFrameConfiguration(model, q), zero) != Status::kSuccess) {
    return Eigen::Isometry3d::Identity();
  }
  const auto l = static_cast<std::size_t>(link);
  return data.world_T_link[l] * zero.world_T_link[l].inverse();
}

struct WorkspaceMonitor::Impl {
  struct Sensor {
    MonitoredSensor config;
    std::unique_ptr<SensorProcessor> processor;
    SensorFrame frame;
    bool has_frame = false;
    bool corrupt = false;
    Status last_status = Status::kSuccess;
    std::uint64_t accepted = 0;
    std::uint64_t rejected = 0;
    // Results of the last processing and what they were computed for.
    SensorVoxelSets sets;
    bool sets_contribute_free = false;
    Status process_status = Status::kNoSolution;
    std::vector<RayClass> classes;
    KinematicsData data;
    Eigen::VectorXd q;
    std::string mount_link;
    int mount_index = -1;
    bool cached = false;
    double cached_stamp = std::numeric_limits<double>::quiet_NaN();
    std::uint64_t cached_sequence = 0;
    Eigen::Isometry3d cached_grid_T_world = Eigen::Isometry3d::Identity();
    std::uint64_t cached_objects = 0;
    // Of this update.
    bool in_update = false;
    bool stale = false;

    Sensor(const RobotModel& model, const VoxelGridSpec& grid, MonitoredSensor c)
        : config(std::move(c)),
          processor(std::make_unique<SensorProcessor>(model, grid, config.processing)),
          sets(grid),
          data(model.makeData()),
          q(Eigen::VectorXd::Zero(model.numJoints())) {}
  };

  Impl(std::shared_ptr<const RobotModel> m, std::vector<MonitoredSensor> sensor_configs,
       const WorkspaceMonitorOptions& o)
      : model(std::move(m)),
        options(o),
        grid(VoxelGridSpec::around(o.volume_center, o.volume_extent, o.resolution)),
        history(*model, o.history_capacity, o.history_tolerance),
        pool(grid, o.num_buffers),
        fusion(grid),
        robot_marker(*model, robotMarkerOptions(grid)),
        fused_data(model->makeData()),
        base_data(model->makeData()),
        q_fused(Eigen::VectorXd::Zero(model->numJoints())),
        q_base_update(Eigen::VectorXd::Zero(model->numJoints())),
        q_base_distance(Eigen::VectorXd::Zero(model->numJoints())),
        obstacle_field(grid),
        unknown_field(grid),
        robot_distance(*model),
        distance_data(model->makeData()),
        workers(o.threads) {
    sensors.reserve(sensor_configs.size());
    for (const MonitoredSensor& c : sensor_configs) sensors.emplace_back(*model, grid, c);
    configs = std::move(sensor_configs);
    inputs.reserve(sensors.size());
    base_link = planarBaseLink(*model);
  }

  static PointClassifierOptions robotMarkerOptions(const VoxelGridSpec& g) {
    PointClassifierOptions po;
    po.extra_padding = 0.5 * g.resolution;
    return po;
  }

  int sensorIndex(const std::string& id) const noexcept {
    for (std::size_t i = 0; i < sensors.size(); ++i) {
      if (sensors[i].config.id == id) return static_cast<int>(i);
    }
    return -1;
  }

  // Pose of the sensor of frame `header` at its capture time, from the robot's FK in `data`.
  bool sensorPose(Sensor& s, const SensorHeader& header, Eigen::Isometry3d& world_T_sensor) {
    const SensorMount& mount = header.mount;
    if (!mount.onRobot()) {
      world_T_sensor = mount.mount_T_sensor;
      return true;
    }
    if (s.mount_index < 0 || s.mount_link != mount.link) {
      s.mount_index = model->findLink(mount.link);
      s.mount_link = mount.link;
    }
    if (s.mount_index < 0) return false;
    world_T_sensor = s.data.world_T_link[static_cast<std::size_t>(s.mount_index)] *
                     mount.mount_T_sensor;
    return true;
  }

  void processSensor(std::size_t i) noexcept {
    Sensor& s = sensors[i];
    if (!s.in_update) return;
    const SensorHeader& header = headerOf(s.frame);
    if (s.cached && s.cached_stamp == header.stamp && s.cached_sequence == header.sequence &&
        sameIsometry(s.cached_grid_T_world, grid_T_world) && s.cached_objects == objects_version) {
      return;
    }
    s.cached = false;
    if (history.at(header.stamp, s.q) != Status::kSuccess ||
        model->forwardKinematics(s.q, s.data) != Status::kSuccess) {
      s.in_update = false;  // the joint state of its time is gone: it cannot be placed
      s.process_status = Status::kStaleInput;
      return;
    }
    Eigen::Isometry3d world_T_sensor;
    if (!sensorPose(s, header, world_T_sensor)) {
      s.in_update = false;
      s.process_status = Status::kInvalidInput;
      return;
    }
    s.process_status = s.processor->process(s.frame, s.data, &attached, world_T_sensor,
                                            grid_T_world, s.sets, &s.classes);
    s.sets_contribute_free = s.sets.contributes_free_space;
    s.cached = true;
    s.cached_stamp = header.stamp;
    s.cached_sequence = header.sequence;
    s.cached_grid_T_world = grid_T_world;
    s.cached_objects = objects_version;
  }

  std::shared_ptr<const RobotModel> model;
  WorkspaceMonitorOptions options;
  VoxelGridSpec grid;
  JointStateHistory history;
  VoxelModelPool pool;
  FusionWorkspace fusion;
  RobotPointClassifier robot_marker;
  std::vector<PlacedShape> marker_shapes;  // scratch of markRobotVoxelsNear
  KinematicsData fused_data, base_data;
  Eigen::VectorXd q_fused;
  Eigen::VectorXd q_base_update, q_base_distance;  // scratch: configurations in the base frame
  Eigen::Isometry3d grid_T_world = Eigen::Isometry3d::Identity();
  std::vector<Sensor> sensors;
  std::vector<MonitoredSensor> configs;
  std::vector<FusionInput> inputs;
  AttachedObjects attached;
  std::uint64_t objects_version = 0;  // attached objects and grasp targets
  std::uint64_t sequence = 0;
  int base_link = -1;
  // distance()
  VoxelDistanceField obstacle_field, unknown_field;
  std::uint64_t field_sequence = 0;
  const VoxelObstacleModel* field_model = nullptr;
  RobotVoxelDistance robot_distance;
  KinematicsData distance_data;
  WorkerPool workers;
};

WorkspaceMonitor::WorkspaceMonitor(std::shared_ptr<const RobotModel> model,
                                   std::vector<MonitoredSensor> sensors,
                                   const WorkspaceMonitorOptions& options) {
  SAFEMANIP_CHECK(model != nullptr, InvalidArgumentError, "WorkspaceMonitor: the robot model is null");
  SAFEMANIP_CHECK(!sensors.empty(), InvalidArgumentError, "WorkspaceMonitor: no sensors given");
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    const MonitoredSensor& s = sensors[i];
    SAFEMANIP_CHECK(!s.id.empty(), InvalidArgumentError, "WorkspaceMonitor: sensor ", i,
                    " has an empty id");
    for (std::size_t j = 0; j < i; ++j) {
      SAFEMANIP_CHECK(sensors[j].id != s.id, InvalidArgumentError,
                      "WorkspaceMonitor: duplicate sensor id '", s.id, "'");
    }
    SAFEMANIP_CHECK(std::isfinite(s.staleness_limit) && s.staleness_limit > 0.0,
                    InvalidArgumentError, "WorkspaceMonitor: sensor '", s.id,
                    "': staleness_limit must be positive and finite, got ", s.staleness_limit);
  }
  SAFEMANIP_CHECK(options.num_buffers >= 2, InvalidArgumentError,
                  "WorkspaceMonitor: num_buffers must be at least 2, got ", options.num_buffers);
  SAFEMANIP_CHECK(options.threads >= 1, InvalidArgumentError,
                  "WorkspaceMonitor: threads must be at least 1, got ", options.threads);
  SAFEMANIP_CHECK(std::isfinite(options.fusion.person_speed) && options.fusion.person_speed >= 0.0,
                  InvalidArgumentError, "WorkspaceMonitor: fusion.person_speed must be >= 0, got ",
                  options.fusion.person_speed);
  SAFEMANIP_CHECK(std::isfinite(options.distance_range) && options.distance_range > 0.0,
                  InvalidArgumentError, "WorkspaceMonitor: distance_range must be positive, got ",
                  options.distance_range);
  impl_ = std::make_unique<Impl>(std::move(model), std::move(sensors), options);
}

WorkspaceMonitor::~WorkspaceMonitor() = default;

const RobotModel& WorkspaceMonitor::model() const noexcept { return *impl_->model; }
const VoxelGridSpec& WorkspaceMonitor::grid() const noexcept { return impl_->grid; }

const std::vector<MonitoredSensor>& WorkspaceMonitor::sensors() const noexcept {
  return impl_->configs;
}

Status WorkspaceMonitor::pushJointState(double stamp,
                                        const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  return impl_->history.push(stamp, q);
}

void WorkspaceMonitor::setAttachedObjects(const AttachedObjects& attached) {
  impl_->attached = attached;
  for (auto& s : impl_->sensors) s.processor->prepare(attached);
  impl_->robot_marker.prepare(attached);
  impl_->robot_distance.prepare(attached);
  ++impl_->objects_version;
}

void WorkspaceMonitor::setGraspTargets(const std::vector<GraspTarget>& targets) {
  for (auto& s : impl_->sensors) s.processor->setGraspTargets(targets);
  ++impl_->objects_version;
}

Status WorkspaceMonitor::addFrame(const SensorFrame& frame) noexcept {
  Impl& m = *impl_;
  const SensorHeader& header = headerOf(frame);
  const int index = m.sensorIndex(header.sensor_id);
  if (index < 0) return Status::kInvalidInput;
  Impl::Sensor& s = m.sensors[static_cast<std::size_t>(index)];
  Status status = checkFrame(frame);
  if (status == Status::kSuccess && s.has_frame && !(header.stamp > headerOf(s.frame).stamp)) {
    status = Status::kStaleInput;
  }
  if (status == Status::kSuccess &&
      (m.history.empty() || header.stamp < m.history.oldest() - m.options.history_tolerance ||
       header.stamp > m.history.newest() + m.options.history_tolerance)) {
    status = Status::kStaleInput;
  }
  s.last_status = status;
  if (status != Status::kSuccess) {
    ++s.rejected;
    if (status == Status::kInvalidInput) s.corrupt = true;
    return status;
  }
  try {
    s.frame = frame;  // reuses the stored vectors' capacity for frames of the same kind
  } catch (...) {
    ++s.rejected;
    s.last_status = Status::kInvalidInput;
    return s.last_status;
  }
  s.has_frame = true;
  s.corrupt = false;
  ++s.accepted;
  return Status::kSuccess;
}

Status WorkspaceMonitor::update(MonitorSnapshot& out) noexcept {
  Impl& m = *impl_;
  // Fusion time: the newest stored frame's capture time.
  double t_fusion = -std::numeric_limits<double>::infinity();
  for (const auto& s : m.sensors) {
    if (s.has_frame) t_fusion = std::max(t_fusion, headerOf(s.frame).stamp);
  }
  if (!std::isfinite(t_fusion)) {
    out.status = Status::kNoSolution;
    return out.status;
  }
  if (m.history.at(t_fusion, m.q_fused) != Status::kSuccess ||
      m.model->forwardKinematics(m.q_fused, m.fused_data) != Status::kSuccess) {
    out.status = Status::kStaleInput;
    return out.status;
  }
  // The grid frame: the base at fusion time.
  Eigen::Isometry3d world_T_base = Eigen::Isometry3d::Identity();
  Eigen::VectorXd& q_base = m.q_base_update;
  q_base = m.q_fused;
  const auto& joints = m.model->joints();
  for (std::size_t j = 0; j < joints.size(); ++j) {
    if (joints[j].planar_base) q_base[static_cast<Eigen::Index>(j)] = 0.0;
  }
  if (m.model->forwardKinematics(q_base, m.base_data) != Status::kSuccess) {
    out.status = Status::kInvalidInput;
    return out.status;
  }
  if (m.base_link >= 0) {
    const auto l = static_cast<std::size_t>(m.base_link);
    world_T_base = m.fused_data.world_T_link[l] * m.base_data.world_T_link[l].inverse();
  }
  m.grid_T_world = world_T_base.inverse();

  VoxelModelWriter writer;
  if (m.pool.acquire(writer) != Status::kSuccess) {
    out.status = Status::kNoSolution;
    return out.status;
  }

  // Per-sensor sets, in parallel.
  for (auto& s : m.sensors) {
    s.in_update = s.has_frame;
    s.stale = s.has_frame && t_fusion - headerOf(s.frame).stamp > s.config.staleness_limit;
  }
  auto job = [&m](std::size_t i) { m.processSensor(i); };
  m.workers.run(m.sensors.size(), job);

  // Fusion.
  m.inputs.clear();
  for (auto& s : m.sensors) {
    if (!s.in_update) continue;
    s.sets.contributes_free_space =
        s.sets_contribute_free && !s.stale && !s.corrupt && s.process_status == Status::kSuccess;
    FusionInput in;
    in.sets = &s.sets;
    in.age = std::max(0.0, t_fusion - headerOf(s.frame).stamp);
    m.inputs.push_back(in);
  }
  VoxelObstacleModel& model = writer.model();
  m.robot_marker.setConfiguration(m.base_data, &m.attached);
  detail::markRobotVoxelsNear(m.robot_marker, *m.model, m.base_data, &m.attached,
                              Impl::robotMarkerOptions(m.grid).extra_padding, m.marker_shapes,
                              model);
  const Status fused = fuse(m.inputs, m.options.fusion, m.fusion, model);
  if (fused != Status::kSuccess) {
    writer.release();
    out.status = fused;
    return out.status;
  }
  ++m.sequence;
  model.setStamp(t_fusion, m.sequence);

  // Statistics.
  std::size_t unknown = 0, shadow = 0;
  const std::uint8_t* cells = model.rawCells();
  for (std::size_t i = 0, n = model.numVoxels(); i < n; ++i) {
    const std::uint8_t c = cells[i];
    if ((c & VoxelObstacleModel::kRobotFlag) != 0 ||
        VoxelObstacleModel::decodeLabel(c) != VoxelLabel::kUnknown) {
      continue;
    }
    ++unknown;
    if ((c & VoxelObstacleModel::kRobotShadowFlag) != 0) ++shadow;
  }
  const double n = static_cast<double>(model.numVoxels());

  out.model = writer.publish();
  out.world_T_base = world_T_base;
  out.configuration = m.q_fused;
  out.stamp = t_fusion;
  out.sequence = m.sequence;
  out.unknown_fraction = static_cast<double>(unknown) / n;
  out.robot_shadow_fraction = static_cast<double>(shadow) / n;
  try {
    out.sensors.resize(m.sensors.size());
    for (std::size_t i = 0; i < m.sensors.size(); ++i) {
      const auto& s = m.sensors[i];
      SensorHealth& h = out.sensors[i];
      h.id = s.config.id;
      h.used = s.in_update;
      h.stale = s.stale || (s.has_frame && !s.in_update);
      h.corrupt = s.corrupt;
      h.stamp = s.has_frame ? headerOf(s.frame).stamp : std::numeric_limits<double>::quiet_NaN();
      h.last_status = s.last_status;
      h.frames_accepted = s.accepted;
      h.frames_rejected = s.rejected;
      h.stats = s.in_update ? s.sets.stats : SensorFrameStats{};
    }
  } catch (...) {
    // Only the first call sizes these; nothing to report beyond the model then.
  }
  out.status = Status::kSuccess;
  return out.status;
}

Status WorkspaceMonitor::distance(const MonitorSnapshot& snapshot, MonitorDistance& out) noexcept {
  Impl& m = *impl_;
  if (!snapshot.model || snapshot.configuration.size() != m.model->numJoints()) {
    return Status::kInvalidInput;
  }
  Eigen::VectorXd& q = m.q_base_distance;
  q = snapshot.configuration;
  const auto& joints = m.model->joints();
  for (std::size_t j = 0; j < joints.size(); ++j) {
    if (joints[j].planar_base) q[static_cast<Eigen::Index>(j)] = 0.0;
  }
  if (m.model->forwardKinematics(q, m.distance_data) != Status::kSuccess) {
    return Status::kInvalidInput;
  }
  const VoxelObstacleModel& model = *snapshot.model;
  if (m.field_model != &model || m.field_sequence != model.sequence()) {
    Eigen::AlignedBox3d region = m.robot_distance.robotBounds(m.distance_data, &m.attached);
    if (region.isEmpty()) return Status::kInvalidInput;
    const Eigen::Vector3d margin = Eigen::Vector3d::Constant(m.options.distance_range);
    region = Eigen::AlignedBox3d(region.min() - margin, region.max() + margin);
    const Eigen::AlignedBox3d whole(model.grid().origin, model.grid().maxCorner());
    region = region.intersection(whole);
    // The obstacle field covers the whole grid: a region build counts the region's boundary as
    // obstacle, which would put an obstacle at the volume's floor under the platform. Under the
    // unknown-space policy the outside of the grid is obstacle anyway, so a region suffices.
    const Status s1 = m.obstacle_field.build(model, UnknownSpace::kFreeLessConservative);
    const Status s2 =
        region.isEmpty() ? m.unknown_field.build(model, UnknownSpace::kObstacleOutsideRobotShadow)
                         : m.unknown_field.build(model, UnknownSpace::kObstacleOutsideRobotShadow,
                                                 region);
    if (s1 != Status::kSuccess || s2 != Status::kSuccess) {
      m.field_model = nullptr;
      return Status::kInvalidInput;
    }
    m.field_model = &model;
    m.field_sequence = model.sequence();
  }
  VoxelDistanceRequest request;
  Status s = m.robot_distance.computeDistance(m.obstacle_field, m.distance_data, &m.attached,
                                              request, out.obstacles);
  if (s != Status::kSuccess) return s;
  s = m.robot_distance.computeDistance(m.unknown_field, m.distance_data, &m.attached, request,
                                       out.including_unknown);
  out.sequence = model.sequence();
  return s;
}

const std::vector<RayClass>& WorkspaceMonitor::lastRayClasses(std::size_t sensor) const {
  SAFEMANIP_CHECK(sensor < impl_->sensors.size(), InvalidArgumentError,
                  "WorkspaceMonitor::lastRayClasses: sensor index ", sensor, " out of range (",
                  impl_->sensors.size(), " sensors)");
  return impl_->sensors[sensor].classes;
}

const SensorVoxelSets& WorkspaceMonitor::lastSensorSets(std::size_t sensor) const {
  SAFEMANIP_CHECK(sensor < impl_->sensors.size(), InvalidArgumentError,
                  "WorkspaceMonitor::lastSensorSets: sensor index ", sensor, " out of range (",
                  impl_->sensors.size(), " sensors)");
  return impl_->sensors[sensor].sets;
}

}  // namespace safemanip
