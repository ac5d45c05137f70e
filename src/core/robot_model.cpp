#include "safemanip/core/robot_model.hpp"

#include <algorithm>
#include <cmath>

#include "safemanip/core/error.hpp"
#include "safemanip/core/robot_geometry.hpp"

namespace safemanip {

const char* toString(JointType type) noexcept {
  switch (type) {
    case JointType::kRevolute: return "revolute";
    case JointType::kContinuous: return "continuous";
    case JointType::kPrismatic: return "prismatic";
  }
  return "unknown";
}

double wrapAngle(double angle) noexcept {
  if (angle >= -M_PI && angle < M_PI) return angle;
  double a = std::fmod(angle + M_PI, 2.0 * M_PI);
  if (a < 0.0) a += 2.0 * M_PI;
  a -= M_PI;
  return a >= M_PI ? -M_PI : a;
}

// ---- AttachedObjects ---------------------------------------------------------------------------

void AttachedObjects::attach(AttachedObject object) {
  for (AttachedObject& o : objects_) {
    if (o.name == object.name) {
      o = std::move(object);
      ++version_;
      return;
    }
  }
  objects_.push_back(std::move(object));
  ++version_;
}

bool AttachedObjects::detach(std::string_view name) {
  const auto it = std::find_if(objects_.begin(), objects_.end(),
                               [&](const AttachedObject& o) { return o.name == name; });
  if (it == objects_.end()) return false;
  objects_.erase(it);
  ++version_;
  return true;
}

void AttachedObjects::clear() {
  objects_.clear();
  ++version_;
}

// ---- structure ---------------------------------------------------------------------------------

int RobotModel::findLink(std::string_view name) const noexcept {
  const std::vector<LinkInfo>& l = links();
  for (std::size_t i = 0; i < l.size(); ++i) {
    if (l[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

int RobotModel::findJoint(std::string_view name) const noexcept {
  const std::vector<JointInfo>& j = joints();
  for (std::size_t i = 0; i < j.size(); ++i) {
    if (j[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

int RobotModel::linkIndex(std::string_view name) const {
  const int i = findLink(name);
  SAFEMANIP_CHECK(i >= 0, UnknownNameError, "robot model '", this->name(), "' has no link '", name,
                  "'");
  return i;
}

int RobotModel::jointIndex(std::string_view name) const {
  const int i = findJoint(name);
  SAFEMANIP_CHECK(i >= 0, UnknownNameError, "robot model '", this->name(),
                  "' has no active joint '", name, "'");
  return i;
}

bool RobotModel::jointMovesLink(int joint, int link) const {
  const std::vector<int>& s = linkSupport(link);
  return std::find(s.begin(), s.end(), joint) != s.end();
}

namespace {
template <typename F>
Eigen::VectorXd collect(const std::vector<JointInfo>& joints, F f) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(joints.size()));
  for (std::size_t i = 0; i < joints.size(); ++i) v[static_cast<Eigen::Index>(i)] = f(joints[i]);
  return v;
}
}  // namespace

Eigen::VectorXd RobotModel::lowerLimits() const {
  return collect(joints(), [](const JointInfo& j) { return j.lower; });
}
Eigen::VectorXd RobotModel::upperLimits() const {
  return collect(joints(), [](const JointInfo& j) { return j.upper; });
}
Eigen::VectorXd RobotModel::velocityLimits() const {
  return collect(joints(), [](const JointInfo& j) { return j.max_velocity; });
}
Eigen::VectorXd RobotModel::accelerationLimits() const {
  return collect(joints(), [](const JointInfo& j) { return j.max_acceleration; });
}

KinematicsData RobotModel::makeData() const {
  KinematicsData d;
  d.world_T_link.assign(links().size(), Eigen::Isometry3d::Identity());
  d.joint_axis.assign(joints().size(), Eigen::Vector3d::UnitZ());
  d.joint_origin.assign(joints().size(), Eigen::Vector3d::Zero());
  d.q = neutralConfiguration();
  return d;
}

// ---- Jacobians ---------------------------------------------------------------------------------

Status RobotModel::frameJacobian(const KinematicsData& data, int link,
                                 const Eigen::Isometry3d& link_T_frame, ReferenceFrame frame,
                                 Eigen::Ref<Matrix6Xd> J) const noexcept {
  if (link < 0 || link >= numLinks() || J.cols() != numJoints() ||
      data.world_T_link.size() != links().size()) {
    return Status::kInvalidInput;
  }
  const Eigen::Isometry3d world_T_frame = data.world_T_link[static_cast<std::size_t>(link)] *
                                          link_T_frame;
  const Eigen::Vector3d p = world_T_frame.translation();
  J.setZero();
  const std::vector<JointInfo>& js = joints();
  for (const int j : linkSupport(link)) {
    const Eigen::Vector3d& a = data.joint_axis[static_cast<std::size_t>(j)];
    if (js[static_cast<std::size_t>(j)].isRotational()) {
      J.col(j).head<3>() = a.cross(p - data.joint_origin[static_cast<std::size_t>(j)]);
      J.col(j).tail<3>() = a;
    } else {
      J.col(j).head<3>() = a;
    }
  }
  if (frame == ReferenceFrame::kLocal) {
    const Eigen::Matrix3d Rt = world_T_frame.linear().transpose();
    J.topRows<3>() = Rt * J.topRows<3>();
    J.bottomRows<3>() = Rt * J.bottomRows<3>();
  }
  return Status::kSuccess;
}

Status RobotModel::pointJacobian(const KinematicsData& data, int link,
                                 const Eigen::Vector3d& point_world,
                                 Eigen::Ref<Matrix3Xd> J) const noexcept {
  if (link < 0 || link >= numLinks() || J.cols() != numJoints() || !point_world.allFinite() ||
      data.joint_axis.size() != joints().size()) {
    return Status::kInvalidInput;
  }
  J.setZero();
  const std::vector<JointInfo>& js = joints();
  for (const int j : linkSupport(link)) {
    const Eigen::Vector3d& a = data.joint_axis[static_cast<std::size_t>(j)];
    if (js[static_cast<std::size_t>(j)].isRotational()) {
      J.col(j) = a.cross(point_world - data.joint_origin[static_cast<std::size_t>(j)]);
    } else {
      J.col(j) = a;
    }
  }
  return Status::kSuccess;
}

Status RobotModel::bubbleRadii(const KinematicsData& data, const AttachedObjects* attached,
                               Eigen::Ref<Eigen::VectorXd> r) const noexcept {
  const std::vector<JointInfo>& js = joints();
  const std::vector<LinkInfo>& ls = links();
  if (r.size() != numJoints() || data.world_T_link.size() != ls.size()) {
    return Status::kInvalidInput;
  }
  if (attached != nullptr) {
    for (const AttachedObject& o : attached->objects()) {
      if (o.link < 0 || o.link >= numLinks()) return Status::kInvalidInput;
    }
  }
  for (std::size_t j = 0; j < js.size(); ++j) {
    r[static_cast<Eigen::Index>(j)] = js[j].isRotational() ? 0.0 : 1.0;
  }
  // Every shape once: its points are placed in the world once and measured against the axis of
  // each rotational joint that moves it (the same maxima as maxDistanceFromAxis per joint).
  auto add = [&](const std::vector<int>& support, const Shape& shape,
                 const Eigen::Isometry3d& world_T_shape, double padding) {
    shape.forEachAxisDistancePoint(world_T_shape, [&](const Eigen::Vector3d& x, double radius) {
      for (const int j : support) {
        const std::size_t ju = static_cast<std::size_t>(j);
        if (!js[ju].isRotational()) continue;
        const Eigen::Vector3d d = x - data.joint_origin[ju];
        const Eigen::Vector3d& a = data.joint_axis[ju];
        r[j] = std::max(r[j], (d - d.dot(a) * a).norm() + radius + padding);
      }
    });
  };
  for (std::size_t l = 0; l < ls.size(); ++l) {
    const std::vector<int>& support = linkSupport(static_cast<int>(l));
    const Eigen::Isometry3d& world_T_link = data.world_T_link[l];
    for (const CollisionGeometry& g : ls[l].collision) {
      add(support, g.shape, world_T_link * g.link_T_shape, ls[l].padding);
    }
    if (attached != nullptr) {
      for (const AttachedObject& obj : attached->objects()) {
        if (obj.link == static_cast<int>(l)) {
          add(support, obj.shape, world_T_link * obj.link_T_object, obj.padding);
        }
      }
    }
  }
  return Status::kSuccess;
}

double RobotModel::motionBound(const Eigen::Ref<const Eigen::VectorXd>& r,
                               const Eigen::Ref<const Eigen::VectorXd>& dq) const noexcept {
  const std::vector<JointInfo>& js = joints();
  double bound = 0.0, base_sq = 0.0;
  for (std::size_t i = 0; i < js.size(); ++i) {
    const double d = std::abs(dq[static_cast<Eigen::Index>(i)]);
    if (js[i].isRotational()) {
      bound += r[static_cast<Eigen::Index>(i)] * d;
    } else if (js[i].planar_base) {
      base_sq += d * d;
    } else {
      bound += d;
    }
  }
  return bound + std::sqrt(base_sq);
}

// ---- configuration space -----------------------------------------------------------------------

void RobotModel::difference(const Eigen::Ref<const Eigen::VectorXd>& q_from,
                            const Eigen::Ref<const Eigen::VectorXd>& q_to,
                            Eigen::Ref<Eigen::VectorXd> out) const noexcept {
  const std::vector<JointInfo>& js = joints();
  for (std::size_t i = 0; i < js.size(); ++i) {
    const Eigen::Index k = static_cast<Eigen::Index>(i);
    const double d = q_to[k] - q_from[k];
    out[k] = js[i].type == JointType::kContinuous ? wrapAngle(d) : d;
  }
}

void RobotModel::interpolate(const Eigen::Ref<const Eigen::VectorXd>& q_from,
                             const Eigen::Ref<const Eigen::VectorXd>& q_to, double t,
                             Eigen::Ref<Eigen::VectorXd> out) const noexcept {
  const std::vector<JointInfo>& js = joints();
  for (std::size_t i = 0; i < js.size(); ++i) {
    const Eigen::Index k = static_cast<Eigen::Index>(i);
    if (js[i].type == JointType::kContinuous) {
      out[k] = wrapAngle(q_from[k] + t * wrapAngle(q_to[k] - q_from[k]));
    } else {
      out[k] = q_from[k] + t * (q_to[k] - q_from[k]);
    }
  }
}

double RobotModel::distance(const Eigen::Ref<const Eigen::VectorXd>& q1,
                            const Eigen::Ref<const Eigen::VectorXd>& q2) const noexcept {
  const std::vector<JointInfo>& js = joints();
  double sum = 0.0;
  for (std::size_t i = 0; i < js.size(); ++i) {
    const Eigen::Index k = static_cast<Eigen::Index>(i);
    double d = q2[k] - q1[k];
    if (js[i].type == JointType::kContinuous) d = wrapAngle(d);
    sum += d * d;
  }
  return std::sqrt(sum);
}

bool RobotModel::withinLimits(const Eigen::Ref<const Eigen::VectorXd>& q,
                              double tolerance) const noexcept {
  const std::vector<JointInfo>& js = joints();
  if (q.size() != static_cast<Eigen::Index>(js.size())) return false;
  for (std::size_t i = 0; i < js.size(); ++i) {
    const double v = q[static_cast<Eigen::Index>(i)];
    if (!std::isfinite(v)) return false;
    if (js[i].type == JointType::kContinuous) continue;
    if (v < js[i].lower - tolerance || v > js[i].upper + tolerance) return false;
  }
  return true;
}

void RobotModel::clamp(Eigen::Ref<Eigen::VectorXd> q) const noexcept {
  const std::vector<JointInfo>& js = joints();
  for (std::size_t i = 0; i < js.size(); ++i) {
    double& v = q[static_cast<Eigen::Index>(i)];
    if (js[i].type == JointType::kContinuous) {
      v = wrapAngle(v);
    } else {
      v = std::min(std::max(v, js[i].lower), js[i].upper);
    }
  }
}

void RobotModel::normalize(Eigen::Ref<Eigen::VectorXd> q) const noexcept {
  const std::vector<JointInfo>& js = joints();
  for (std::size_t i = 0; i < js.size(); ++i) {
    if (js[i].type == JointType::kContinuous) {
      q[static_cast<Eigen::Index>(i)] = wrapAngle(q[static_cast<Eigen::Index>(i)]);
    }
  }
}

void RobotModel::sampleUniform(Rng& rng, Eigen::Ref<Eigen::VectorXd> out) const noexcept {
  const std::vector<JointInfo>& js = joints();
  for (std::size_t i = 0; i < js.size(); ++i) {
    out[static_cast<Eigen::Index>(i)] = js[i].type == JointType::kContinuous
                                            ? rng.uniform(-M_PI, M_PI)
                                            : rng.uniform(js[i].lower, js[i].upper);
  }
}

Eigen::VectorXd RobotModel::neutralConfiguration() const {
  const std::vector<JointInfo>& js = joints();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(js.size()));
  for (std::size_t i = 0; i < js.size(); ++i) {
    if (js[i].type != JointType::kContinuous && (js[i].lower > 0.0 || js[i].upper < 0.0)) {
      q[static_cast<Eigen::Index>(i)] = 0.5 * (js[i].lower + js[i].upper);
    }
  }
  return q;
}

// ---- validation --------------------------------------------------------------------------------

Status RobotModel::checkConfiguration(const Eigen::Ref<const Eigen::VectorXd>& q) const noexcept {
  if (q.size() != numJoints() || !q.allFinite()) return Status::kInvalidInput;
  return Status::kSuccess;
}

void RobotModel::validateConfiguration(const Eigen::Ref<const Eigen::VectorXd>& q,
                                       bool require_within_limits) const {
  SAFEMANIP_CHECK(q.size() == numJoints(), InvalidArgumentError, "robot model '", name(),
                  "': configuration has ", q.size(), " entries, the model has ", numJoints(),
                  " joints");
  const std::vector<JointInfo>& js = joints();
  for (std::size_t i = 0; i < js.size(); ++i) {
    const double v = q[static_cast<Eigen::Index>(i)];
    SAFEMANIP_CHECK(std::isfinite(v), InvalidArgumentError, "robot model '", name(), "': joint '",
                    js[i].name, "' (index ", i, ") has the non-finite position ", v);
    if (require_within_limits && js[i].type != JointType::kContinuous) {
      SAFEMANIP_CHECK(v >= js[i].lower && v <= js[i].upper, InvalidArgumentError, "robot model '",
                      name(), "': joint '", js[i].name, "' position ", v, " is outside [",
                      js[i].lower, ", ", js[i].upper, "]");
    }
  }
}

void RobotModel::validateStructure() const {
  const std::vector<JointInfo>& js = joints();
  const std::vector<LinkInfo>& ls = links();
  SAFEMANIP_CHECK(!ls.empty(), ModelError, "robot model '", name(), "' has no links");
  for (std::size_t i = 0; i < js.size(); ++i) {
    const JointInfo& j = js[i];
    SAFEMANIP_CHECK(std::abs(j.axis.norm() - 1.0) < 1e-9, ModelError, "robot model '", name(),
                    "': joint '", j.name, "' axis ", j.axis.transpose(), " is not a unit vector");
    if (j.type != JointType::kContinuous) {
      SAFEMANIP_CHECK(std::isfinite(j.lower) && std::isfinite(j.upper) && j.lower <= j.upper,
                      ModelError, "robot model '", name(), "': joint '", j.name,
                      "' has invalid limits lower=", j.lower, " upper=", j.upper);
    }
    SAFEMANIP_CHECK(std::isfinite(j.max_velocity) && j.max_velocity > 0.0, ModelError,
                    "robot model '", name(), "': joint '", j.name,
                    "' needs a positive velocity limit, got ", j.max_velocity);
    SAFEMANIP_CHECK(std::isfinite(j.max_acceleration) && j.max_acceleration > 0.0, ModelError,
                    "robot model '", name(), "': joint '", j.name,
                    "' needs a positive acceleration limit, got ", j.max_acceleration);
    SAFEMANIP_CHECK(j.child_link >= 0 && j.child_link < numLinks() &&
                        ls[static_cast<std::size_t>(j.child_link)].parent_joint ==
                            static_cast<int>(i),
                    ModelError, "robot model '", name(), "': joint '", j.name,
                    "' and its child link disagree");
  }
  for (std::size_t l = 0; l < ls.size(); ++l) {
    SAFEMANIP_CHECK(ls[l].parent_link < static_cast<int>(l) && (l == 0) == (ls[l].parent_link < 0),
                    ModelError, "robot model '", name(), "': link '", ls[l].name,
                    "' comes before its parent (links must be in topological order)");
    SAFEMANIP_CHECK(std::isfinite(ls[l].padding) && ls[l].padding >= 0.0, ModelError,
                    "robot model '", name(), "': link '", ls[l].name, "' has invalid padding ",
                    ls[l].padding);
  }
}

// ---- robot geometry ----------------------------------------------------------------------------

LinkGroup linkGroup(const RobotModel& model, int link) {
  const std::vector<JointInfo>& js = model.joints();
  for (const int j : model.linkSupport(link)) {
    if (!js[static_cast<std::size_t>(j)].planar_base) return LinkGroup::kManipulator;
  }
  return LinkGroup::kPlatform;
}

void placeRobotShapes(const RobotModel& model, const KinematicsData& data,
                      const AttachedObjects* attached, std::vector<PlacedShape>& out) {
  out.clear();
  const std::vector<LinkInfo>& ls = model.links();
  for (std::size_t l = 0; l < ls.size(); ++l) {
    for (std::size_t g = 0; g < ls[l].collision.size(); ++g) {
      PlacedShape p;
      p.shape = &ls[l].collision[g].shape;
      p.world_T_shape = data.world_T_link[l] * ls[l].collision[g].link_T_shape;
      p.padding = ls[l].padding;
      p.link = static_cast<int>(l);
      p.geometry = static_cast<int>(g);
      out.push_back(p);
    }
  }
  if (attached == nullptr) return;
  for (std::size_t a = 0; a < attached->objects().size(); ++a) {
    const AttachedObject& o = attached->objects()[a];
    if (o.link < 0 || o.link >= model.numLinks()) continue;
    PlacedShape p;
    p.shape = &o.shape;
    p.world_T_shape = data.world_T_link[static_cast<std::size_t>(o.link)] * o.link_T_object;
    p.padding = o.padding;
    p.link = o.link;
    p.attached = static_cast<int>(a);
    out.push_back(p);
  }
}

}  // namespace safemanip
