#include "safemanip/monitoring/calibration.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <variant>

#include "safemanip/core/error.hpp"
#include "safemanip/core/random.hpp"
#include "safemanip/core/robot_geometry.hpp"

namespace safemanip {

namespace {

constexpr double kTiny = 1e-15;

// ---- closest points on shapes -------------------------------------------------------------------

SurfacePoint sphereLike(const Eigen::Vector3d& centre, double radius, const Eigen::Vector3d& p,
                        const Eigen::Vector3d& fallback_normal) noexcept {
  SurfacePoint s;
  const Eigen::Vector3d d = p - centre;
  const double n = d.norm();
  s.normal = n > kTiny ? Eigen::Vector3d(d / n) : fallback_normal;
  s.point = centre + radius * s.normal;
  s.signed_distance = n - radius;
  return s;
}

SurfacePoint boxPoint(const Eigen::Vector3d& half, const Eigen::Vector3d& p) noexcept {
  SurfacePoint s;
  const Eigen::Vector3d c = p.cwiseMax(-half).cwiseMin(half);
  const Eigen::Vector3d d = p - c;
  const double n = d.norm();
  if (n > 0.0) {  // outside: the clamped point is the closest (face, edge or corner)
    s.point = c;
    s.normal = d / n;
    s.signed_distance = n;
    return s;
  }
  // Inside or on the surface: the nearest face.
  int axis = 0;
  double best = half.x() - std::abs(p.x());
  for (int i = 1; i < 3; ++i) {
    const double gap = half[i] - std::abs(p[i]);
    if (gap < best) {
      best = gap;
      axis = i;
    }
  }
  const double sign = p[axis] >= 0.0 ? 1.0 : -1.0;
  s.point = p;
  s.point[axis] = sign * half[axis];
  s.normal = Eigen::Vector3d::Zero();
  s.normal[axis] = sign;
  s.signed_distance = -best;
  return s;
}

SurfacePoint cylinderPoint(double radius, double half_length, const Eigen::Vector3d& p) noexcept {
  SurfacePoint s;
  const double rho = std::hypot(p.x(), p.y());
  const Eigen::Vector2d radial =
      rho > kTiny ? Eigen::Vector2d(p.x() / rho, p.y() / rho) : Eigen::Vector2d(1.0, 0.0);
  const double az = std::abs(p.z());
  const double zsign = p.z() >= 0.0 ? 1.0 : -1.0;
  const Eigen::Vector3d side_normal(radial.x(), radial.y(), 0.0);
  if (az <= half_length && rho <= radius) {  // inside or on the surface
    const double to_side = radius - rho;
    const double to_cap = half_length - az;
    if (to_side <= to_cap) {
      s.point = Eigen::Vector3d(radius * radial.x(), radius * radial.y(), p.z());
      s.normal = side_normal;
      s.signed_distance = -to_side;
    } else {
      s.point = Eigen::Vector3d(p.x(), p.y(), zsign * half_length);
      s.normal = Eigen::Vector3d(0.0, 0.0, zsign);
      s.signed_distance = -to_cap;
    }
    return s;
  }
  if (az <= half_length) {  // beside the side wall
    s.point = Eigen::Vector3d(radius * radial.x(), radius * radial.y(), p.z());
    s.normal = side_normal;
    s.signed_distance = rho - radius;
    return s;
  }
  if (rho <= radius) {  // above or below a cap
    s.point = Eigen::Vector3d(p.x(), p.y(), zsign * half_length);
    s.normal = Eigen::Vector3d(0.0, 0.0, zsign);
    s.signed_distance = az - half_length;
    return s;
  }
  // Beyond the rim.
  s.point = Eigen::Vector3d(radius * radial.x(), radius * radial.y(), zsign * half_length);
  const Eigen::Vector3d d = p - s.point;
  const double n = d.norm();
  s.normal = d / n;  // n > 0: the point is outside both the side and the cap
  s.signed_distance = n;
  return s;
}

// Closest point on triangle (a, b, c) to p (Ericson, Real-Time Collision Detection, 5.1.5);
// `face` tells whether it lies in the interior of the face (not on an edge or vertex).
Eigen::Vector3d closestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                  const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                  bool& face) noexcept {
  face = false;
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + (d1 / (d1 - d3)) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }
  const double sum = va + vb + vc;
  if (!(sum > 0.0)) return a;  // degenerate triangle: the region tests above decide
  face = true;
  return a + ab * (vb / sum) + ac * (vc / sum);
}

SurfacePoint meshPoint(const Mesh& mesh, const Eigen::Vector3d& p) noexcept {
  SurfacePoint s;
  s.signed_distance = std::numeric_limits<double>::infinity();
  double best = std::numeric_limits<double>::infinity();
  const int nv = static_cast<int>(mesh.vertices.size());
  for (const Eigen::Vector3i& t : mesh.triangles) {
    if (t.minCoeff() < 0 || t.maxCoeff() >= nv) continue;
    const Eigen::Vector3d& a = mesh.vertices[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3d& b = mesh.vertices[static_cast<std::size_t>(t[1])];
    const Eigen::Vector3d& c = mesh.vertices[static_cast<std::size_t>(t[2])];
    bool face = false;
    const Eigen::Vector3d q = closestOnTriangle(p, a, b, c, face);
    const Eigen::Vector3d d = p - q;
    const double dist = d.norm();
    if (!(dist < best)) continue;
    best = dist;
    Eigen::Vector3d fn = (b - a).cross(c - a);
    const double area2 = fn.norm();
    fn = area2 > kTiny ? Eigen::Vector3d(fn / area2) : Eigen::Vector3d::Zero();
    s.point = q;
    if (face && area2 > kTiny) {
      s.normal = fn;
      s.signed_distance = fn.dot(d);
    } else if (dist > kTiny) {
      const double sign = fn.dot(d) < 0.0 ? -1.0 : 1.0;
      s.normal = sign * d / dist;
      s.signed_distance = sign * dist;
    } else {
      s.normal = area2 > kTiny ? fn : Eigen::Vector3d::UnitZ();
      s.signed_distance = 0.0;
    }
  }
  return s;
}

// ---- the registration problem ---------------------------------------------------------------------

// One robot shape in the mount frame of one observation.
struct MountShape {
  const Shape* shape = nullptr;
  Eigen::Isometry3d shape_T_mount = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d mount_R_shape = Eigen::Matrix3d::Identity();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // shape origin in the mount frame [m]
  double bounding_radius = 0.0;                     // [m]
};

struct ObservationData {
  std::vector<MountShape> shapes;
  std::vector<Eigen::Vector3d> points;  // sensor frame [m]
};

// The nearest robot surface to the mount-frame point m, if within `gate` [m]: residual r
// (signed distance) and outward unit normal in the mount frame.
bool nearestSurface(const std::vector<MountShape>& shapes, const Eigen::Vector3d& m, double gate,
                    double& r, Eigen::Vector3d& normal) noexcept {
  double best = gate;
  bool found = false;
  for (const MountShape& s : shapes) {
    if ((m - s.centre).norm() - s.bounding_radius >= best) continue;
    const SurfacePoint sp = closestSurfacePoint(*s.shape, s.shape_T_mount * m);
    const double a = std::abs(sp.signed_distance);
    if (a < best) {
      best = a;
      found = true;
      r = sp.signed_distance;
      normal = s.mount_R_shape * sp.normal;
    }
  }
  return found;
}

double robustWeight(const CalibrationOptions& o, double r) noexcept {
  const double a = std::abs(r);
  if (o.loss == CalibrationLoss::kHuber) return a <= o.robust_scale ? 1.0 : o.robust_scale / a;
  const double u = r / o.robust_scale;
  return 1.0 / (1.0 + u * u);
}

bool rigid(const Eigen::Isometry3d& T) noexcept {
  return T.matrix().allFinite() &&
         (T.linear() * T.linear().transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <
             1e-6 &&
         T.linear().determinant() > 0.0;
}

void validate(const CalibrationOptions& o) {
  const char* p = "calibrateSensorExtrinsics: CalibrationOptions::";
  SAFEMANIP_CHECK(o.stride >= 1, InvalidArgumentError, p, "stride = ", o.stride, " (must be >= 1)");
  SAFEMANIP_CHECK(std::isfinite(o.initial_gate) && o.initial_gate > 0.0, InvalidArgumentError, p,
                  "initial_gate = ", o.initial_gate, " m (must be finite and > 0)");
  SAFEMANIP_CHECK(std::isfinite(o.final_gate) && o.final_gate > 0.0 &&
                      o.final_gate <= o.initial_gate,
                  InvalidArgumentError, p, "final_gate = ", o.final_gate,
                  " m (must be > 0 and <= initial_gate = ", o.initial_gate, " m)");
  SAFEMANIP_CHECK(o.gate_shrink > 0.0 && o.gate_shrink <= 1.0, InvalidArgumentError, p,
                  "gate_shrink = ", o.gate_shrink, " (must be in (0, 1])");
  SAFEMANIP_CHECK(std::isfinite(o.robust_scale) && o.robust_scale > 0.0, InvalidArgumentError, p,
                  "robust_scale = ", o.robust_scale, " m (must be finite and > 0)");
  SAFEMANIP_CHECK(o.loss == CalibrationLoss::kHuber || o.loss == CalibrationLoss::kCauchy,
                  InvalidArgumentError, p, "loss = ", static_cast<int>(o.loss), " (unknown)");
  SAFEMANIP_CHECK(o.max_iterations >= 1, InvalidArgumentError, p,
                  "max_iterations = ", o.max_iterations, " (must be >= 1)");
  SAFEMANIP_CHECK(std::isfinite(o.translation_tolerance) && o.translation_tolerance >= 0.0,
                  InvalidArgumentError, p, "translation_tolerance = ", o.translation_tolerance,
                  " m (must be finite and >= 0)");
  SAFEMANIP_CHECK(std::isfinite(o.rotation_tolerance) && o.rotation_tolerance >= 0.0,
                  InvalidArgumentError, p, "rotation_tolerance = ", o.rotation_tolerance,
                  " rad (must be finite and >= 0)");
  SAFEMANIP_CHECK(std::isfinite(o.max_step_translation) && o.max_step_translation > 0.0,
                  InvalidArgumentError, p, "max_step_translation = ", o.max_step_translation,
                  " m (must be finite and > 0)");
  SAFEMANIP_CHECK(std::isfinite(o.max_step_rotation) && o.max_step_rotation > 0.0,
                  InvalidArgumentError, p, "max_step_rotation = ", o.max_step_rotation,
                  " rad (must be finite and > 0)");
  SAFEMANIP_CHECK(o.min_inliers >= 6, InvalidArgumentError, p, "min_inliers = ", o.min_inliers,
                  " (must be >= 6)");
  SAFEMANIP_CHECK(o.degeneracy_threshold > 0.0 && o.degeneracy_threshold < 1.0,
                  InvalidArgumentError, p, "degeneracy_threshold = ", o.degeneracy_threshold,
                  " (must be in (0, 1))");
}

// Valid points of a frame in the sensor frame [m], decimated by `stride`.
void extractPoints(const SensorFrame& frame, int stride, std::vector<Eigen::Vector3d>& out) {
  out.clear();
  const std::size_t k = static_cast<std::size_t>(stride);
  if (const auto* image = std::get_if<DepthImage>(&frame)) {
    const CameraIntrinsics& in = image->intrinsics;
    for (int v = 0; v < in.height; v += stride) {
      for (int u = 0; u < in.width; u += stride) {
        const double z = image->at(u, v);
        if (!std::isfinite(z) || !(z > 0.0) || z < image->range_min || z > image->range_max) {
          continue;
        }
        out.push_back(in.ray(u, v) * z);
      }
    }
  } else if (const auto* scan = std::get_if<LaserScan>(&frame)) {
    for (std::size_t i = 0; i < scan->ranges.size(); i += k) {
      const double r = scan->ranges[i];
      if (!std::isfinite(r) || !(r > 0.0) || r < scan->range_min || r > scan->range_max) continue;
      out.push_back(scan->beamDirection(i) * r);
    }
  } else {
    const auto& cloud = std::get<PointCloud>(frame);
    for (std::size_t i = 0; i < cloud.points.size(); i += k) {
      const Eigen::Vector3d p = cloud.points[i].cast<double>();
      if (p.allFinite()) out.push_back(p);
    }
  }
}

// Point m of the mount frame after the update (v, w) that rotates about c by w and shifts by v.
Eigen::Isometry3d applyUpdate(const Eigen::Isometry3d& X, const Eigen::Vector3d& c,
                              const Eigen::Vector3d& v, const Eigen::Vector3d& w) {
  const double angle = w.norm();
  const Eigen::Matrix3d R = angle > 0.0 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix()
                                        : Eigen::Matrix3d::Identity();
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  // Re-orthonormalise so that rounding does not accumulate over the iterations.
  out.linear() = Eigen::Quaterniond(R * X.linear()).normalized().toRotationMatrix();
  out.translation() = R * (X.translation() - c) + c + v;
  return out;
}

// Weighted normal equations of the inliers at estimate X, rotations about the inliers' centroid
// and scaled by their spread.
struct NormalEquations {
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double scale = 1.0;  // [m]
  std::size_t inliers = 0;
  double sum_r2 = 0.0;
  std::vector<std::size_t> per_observation;
};

struct Inlier {
  Eigen::Vector3d m;
  Eigen::Vector3d n;
  double r;
};

NormalEquations buildNormalEquations(const std::vector<ObservationData>& obs,
                                     const Eigen::Isometry3d& X, double gate,
                                     const CalibrationOptions& o, std::vector<Inlier>& scratch) {
  NormalEquations ne;
  ne.per_observation.assign(obs.size(), 0);
  scratch.clear();
  for (std::size_t k = 0; k < obs.size(); ++k) {
    for (const Eigen::Vector3d& p : obs[k].points) {
      Inlier in;
      in.m = X * p;
      if (!nearestSurface(obs[k].shapes, in.m, gate, in.r, in.n)) continue;
      scratch.push_back(in);
      ++ne.per_observation[k];
    }
  }
  ne.inliers = scratch.size();
  if (scratch.empty()) return ne;
  for (const Inlier& in : scratch) ne.centroid += in.m;
  ne.centroid /= static_cast<double>(scratch.size());
  double spread = 0.0;
  for (const Inlier& in : scratch) spread += (in.m - ne.centroid).squaredNorm();
  ne.scale = std::max(std::sqrt(spread / static_cast<double>(scratch.size())), 1e-3);
  for (const Inlier& in : scratch) {
    Eigen::Matrix<double, 6, 1> J;
    J.head<3>() = in.n;
    J.tail<3>() = (in.m - ne.centroid).cross(in.n) / ne.scale;
    const double w = robustWeight(o, in.r);
    ne.H.noalias() += w * J * J.transpose();
    ne.g += w * J * in.r;
    ne.sum_r2 += in.r * in.r;
  }
  return ne;
}

std::string describeDirection(const Eigen::Matrix<double, 6, 1>& d) {
  char buf[200];
  std::snprintf(buf, sizeof(buf), "translation [%.3f %.3f %.3f], rotation [%.3f %.3f %.3f]", d[0],
                d[1], d[2], d[3], d[4], d[5]);
  return buf;
}

}  // namespace

SurfacePoint closestSurfacePoint(const Shape& shape, const Eigen::Vector3d& point) noexcept {
  switch (shape.type) {
    case ShapeType::kSphere:
      return sphereLike(Eigen::Vector3d::Zero(), shape.radius, point, Eigen::Vector3d::UnitZ());
    case ShapeType::kCapsule: {
      const double h = 0.5 * shape.length;
      const Eigen::Vector3d axis_point(0.0, 0.0, std::clamp(point.z(), -h, h));
      return sphereLike(axis_point, shape.radius, point, Eigen::Vector3d::UnitX());
    }
    case ShapeType::kBox:
      return boxPoint(0.5 * shape.box_size, point);
    case ShapeType::kCylinder:
      return cylinderPoint(shape.radius, 0.5 * shape.length, point);
    case ShapeType::kMesh:
      if (shape.mesh) return meshPoint(*shape.mesh, point);
      break;
  }
  SurfacePoint none;
  none.signed_distance = std::numeric_limits<double>::infinity();
  return none;
}

CalibrationResult calibrateSensorExtrinsics(const RobotModel& model, const SensorMount& initial,
                                            const std::vector<CalibrationObservation>& observations,
                                            const CalibrationOptions& options) {
  validate(options);
  SAFEMANIP_CHECK(!observations.empty(), InvalidArgumentError,
                  "calibrateSensorExtrinsics: no observations (need at least one)");
  SAFEMANIP_CHECK(rigid(initial.mount_T_sensor), InvalidArgumentError,
                  "calibrateSensorExtrinsics: the initial mount_T_sensor is not a finite rigid "
                  "transform");
  const int mount_link = initial.onRobot() ? model.linkIndex(initial.link) : -1;

  // Per observation: the robot's shapes in the mount frame and the sensor's valid points.
  std::vector<ObservationData> obs(observations.size());
  KinematicsData data = model.makeData();
  std::vector<PlacedShape> placed;
  std::vector<Eigen::Vector3d> all_points;
  Rng rng(options.seed);
  const Eigen::Isometry3d X0 = initial.mount_T_sensor;
  std::size_t candidates = 0;
  for (std::size_t k = 0; k < observations.size(); ++k) {
    const CalibrationObservation& ob = observations[k];
    SAFEMANIP_CHECK(ob.q.size() == model.numJoints(), InvalidArgumentError,
                    "calibrateSensorExtrinsics: observation ", k, ": the configuration has ",
                    ob.q.size(), " entries, the model '", model.name(), "' has ",
                    model.numJoints(), " joints");
    for (int j = 0; j < model.numJoints(); ++j) {
      SAFEMANIP_CHECK(std::isfinite(ob.q[j]), InvalidArgumentError,
                      "calibrateSensorExtrinsics: observation ", k, ": joint '",
                      model.joints()[static_cast<std::size_t>(j)].name, "' = ", ob.q[j],
                      " (not finite)");
    }
    std::string why;
    SAFEMANIP_CHECK(checkFrame(ob.frame, &why) == Status::kSuccess, InvalidArgumentError,
                    "calibrateSensorExtrinsics: observation ", k, " (sensor '",
                    headerOf(ob.frame).sensor_id, "'): ", why);
    SAFEMANIP_CHECK(model.forwardKinematics(ob.q, data) == Status::kSuccess, InvalidArgumentError,
                    "calibrateSensorExtrinsics: observation ", k,
                    ": forward kinematics rejected the configuration");
    const Eigen::Isometry3d mount_T_world =
        mount_link >= 0 ? data.world_T_link[static_cast<std::size_t>(mount_link)].inverse()
                        : Eigen::Isometry3d::Identity();
    placeRobotShapes(model, data, &ob.attached, placed);
    ObservationData& od = obs[k];
    for (const PlacedShape& ps : placed) {
      MountShape ms;
      ms.shape = ps.shape;
      const Eigen::Isometry3d mount_T_shape = mount_T_world * ps.world_T_shape;
      ms.shape_T_mount = mount_T_shape.inverse();
      ms.mount_R_shape = mount_T_shape.linear();
      ms.centre = mount_T_shape.translation();
      ms.bounding_radius = ps.shape->boundingRadius();
      od.shapes.push_back(ms);
    }
    // Candidates: valid points near the robot at the initial guess, a seeded subset of them.
    extractPoints(ob.frame, options.stride, all_points);
    double r = 0.0;
    Eigen::Vector3d n;
    for (const Eigen::Vector3d& p : all_points) {
      if (nearestSurface(od.shapes, X0 * p, 2.0 * options.initial_gate, r, n)) {
        od.points.push_back(p);
      }
    }
    const std::size_t limit = options.max_points_per_observation;
    if (limit > 0 && od.points.size() > limit) {
      for (std::size_t i = 0; i < limit; ++i) {  // partial Fisher-Yates
        const std::size_t j = i + static_cast<std::size_t>(rng.index(od.points.size() - i));
        std::swap(od.points[i], od.points[j]);
      }
      od.points.resize(limit);
    }
    candidates += od.points.size();
  }

  CalibrationResult result;
  result.mount_T_sensor = X0;
  result.points_used = candidates;
  result.inliers_per_observation.assign(observations.size(), 0);

  Eigen::Isometry3d X = X0;
  double gate = options.initial_gate;
  bool converged = false;
  bool degenerate = false;
  std::vector<Inlier> scratch;
  for (int it = 1; it <= options.max_iterations; ++it) {
    const NormalEquations ne = buildNormalEquations(obs, X, gate, options, scratch);
    if (ne.inliers < options.min_inliers) {
      std::ostringstream msg;
      msg << "too few inliers: " << ne.inliers << " points within " << gate
          << " m of the robot surface at iteration " << it << " (minimum " << options.min_inliers
          << "; " << candidates << " candidate points)";
      result.status = Status::kNoSolution;
      result.message = msg.str();
      result.iterations = it - 1;
      result.inliers = ne.inliers;
      result.inliers_per_observation = ne.per_observation;
      return result;
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(ne.H);
    const Eigen::Matrix<double, 6, 1>& lambda = eig.eigenvalues();  // ascending
    const double lmax = lambda[5];
    Eigen::Matrix<double, 6, 1> step = Eigen::Matrix<double, 6, 1>::Zero();
    degenerate = !(lmax > 0.0);
    for (int i = 0; i < 6 && lmax > 0.0; ++i) {
      if (lambda[i] <= options.degeneracy_threshold * lmax) {
        degenerate = true;
        continue;  // an unconstrained direction keeps its value
      }
      const Eigen::Matrix<double, 6, 1> vi = eig.eigenvectors().col(i);
      step -= vi * (vi.dot(ne.g) / lambda[i]);
    }
    Eigen::Vector3d v = step.head<3>();
    Eigen::Vector3d w = step.tail<3>() / ne.scale;
    const double shrink = std::min({1.0, options.max_step_translation / std::max(v.norm(), kTiny),
                                    options.max_step_rotation / std::max(w.norm(), kTiny)});
    v *= shrink;
    w *= shrink;
    X = applyUpdate(X, ne.centroid, v, w);
    result.iterations = it;
    if (gate <= options.final_gate && v.norm() <= options.translation_tolerance &&
        w.norm() <= options.rotation_tolerance) {
      converged = true;
      break;
    }
    gate = std::max(options.final_gate, gate * options.gate_shrink);
  }

  // Statistics at the estimate with the final gate.
  const NormalEquations ne = buildNormalEquations(obs, X, options.final_gate, options, scratch);
  result.inliers = ne.inliers;
  result.inliers_per_observation = ne.per_observation;
  if (ne.inliers < options.min_inliers) {
    std::ostringstream msg;
    msg << "too few inliers at the estimate: " << ne.inliers << " points within "
        << options.final_gate << " m of the robot surface (minimum " << options.min_inliers << ")";
    result.status = Status::kNoSolution;
    result.message = msg.str();
    return result;
  }
  result.mount_T_sensor = X;
  result.rms_residual = std::sqrt(ne.sum_r2 / static_cast<double>(ne.inliers));
  result.correction_translation = (X.translation() - X0.translation()).norm();
  result.correction_rotation =
      Eigen::AngleAxisd(X0.linear().transpose() * X.linear()).angle();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(ne.H);
  const double lmax = eig.eigenvalues()[5];
  result.conditioning = lmax > 0.0 ? std::max(0.0, eig.eigenvalues()[0]) / lmax : 0.0;
  std::ostringstream msg;
  if (degenerate || result.conditioning <= options.degeneracy_threshold) {
    msg << "degenerate geometry: the points leave a direction unconstrained (eigenvalue ratio "
        << result.conditioning << " <= degeneracy_threshold " << options.degeneracy_threshold
        << "; weakest direction in the mount frame, rotations about the points' centroid: "
        << describeDirection(eig.eigenvectors().col(0))
        << "); unconstrained directions keep the initial guess";
  }
  if (!converged) {
    if (msg.tellp() > 0) msg << "; ";
    msg << "not converged within max_iterations = " << options.max_iterations;
  }
  result.message = msg.str();
  result.status = result.message.empty() ? Status::kSuccess : Status::kApproximate;
  return result;
}

}  // namespace safemanip
