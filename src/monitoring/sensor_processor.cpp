// One sensor's processing: input checks, ray classification with the self-filter, and the
// dispatch to the set kernels of depth images and laser scans (point clouds give P only).

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "safemanip/core/error.hpp"
#include "safemanip/core/robot_geometry.hpp"
#include "safemanip/monitoring/sensor_sets.hpp"
#include "sensor_kernels.hpp"

namespace safemanip {

// ---- SensorVoxelSets ----------------------------------------------------------------------------

SensorVoxelSets::SensorVoxelSets(const VoxelGridSpec& grid) : grid_(grid) {
  grid_.validate();
  bits_.assign(grid_.numVoxels(), 0);
}

std::size_t SensorVoxelSets::count(std::uint8_t mask) const noexcept {
  std::size_t n = 0;
  for (const std::uint8_t b : bits_) n += (b & mask) == mask ? 1 : 0;
  return n;
}

void SensorVoxelSets::clear() noexcept {
  std::fill(bits_.begin(), bits_.end(), std::uint8_t{0});
}

// ---- SensorProcessor ----------------------------------------------------------------------------

namespace {

bool sameGrid(const VoxelGridSpec& a, const VoxelGridSpec& b) noexcept {
  return a.origin == b.origin && a.resolution == b.resolution && a.size == b.size;
}

bool finitePose(const Eigen::Isometry3d& T) noexcept { return T.matrix().allFinite(); }

// A sphere that holds a padded robot shape, attached object or grasp target (world frame [m]).
struct Sphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.0;
  // For a padded sphere or capsule link shape (or attached object): its axis segment [a, b]
  // (world frame) and the square of its padded radius less kSurelyInsideMargin; a point this
  // close to the segment lies inside the padded shape by more than the classifier's rounding,
  // so the classifier labels it robot. inner2 < 0: no such shortcut.
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double inner2 = -1.0;
  // For a padded box, cylinder or capsule link shape (or attached object): a box (half extents
  // `half` in the shape frame, slack included) that holds the padded shape, tighter than the
  // sphere when the shape is long or flat. has_box false: the sphere alone bounds the shape.
  bool has_box = false;
  Eigen::Isometry3d world_T_shape = Eigen::Isometry3d::Identity();
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
};

// Margin of the surely-inside shortcut [m]: far above the rounding of the classifier's float
// pre-checks (which carry 1e-5 m of slack) and of its double distance test.
constexpr double kSurelyInsideMargin = 1e-4;

// Squared distance of p from the segment [a, b].
inline double segmentDistance2(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                               const Eigen::Vector3d& b) noexcept {
  const Eigen::Vector3d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0.0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).squaredNorm();
}

// Slack on the pre-selecting spheres: they only choose the rays that the exact classifier tests.
inline double slackRadius(double r) noexcept { return r * 1.001 + 1e-4; }

}  // namespace

struct SensorProcessor::Impl {
  const RobotModel* model = nullptr;
  VoxelGridSpec grid;
  SensorProcessingOptions options;
  RobotPointClassifier classifier;
  std::vector<std::vector<double>> link_radius;  // bounding radius per link collision geometry
  std::vector<Sphere> target_spheres;
  std::vector<PlacedShape> placed;
  std::vector<Sphere> spheres;  // this frame's robot and grasp-target spheres
  detail::SetScratch scratch;

  Impl(const RobotModel& m, const VoxelGridSpec& g, const SensorProcessingOptions& o)
      : model(&m),
        grid(g),
        options(o),
        classifier(m, PointClassifierOptions{o.self_filter_padding}) {}

  void sizeRays(std::size_t n, int width, int height) {
    if (scratch.classes.size() < n) scratch.classes.resize(n);
    if (scratch.tested.size() < n) scratch.tested.resize(n);
    scratch.all.resize(width, height);
    scratch.obstacle.resize(width, height);
    scratch.robot.resize(width, height);
  }

  // The bounding spheres of this frame's padded robot shapes and of the grasp targets.
  void collectSpheres(const KinematicsData& data, const AttachedObjects* attached) noexcept {
    placeRobotShapes(*model, data, attached, placed);
    spheres.clear();
    const double extra = options.self_filter_padding;
    for (const PlacedShape& p : placed) {
      double r = 0.0;
      if (p.attached < 0) {
        r = link_radius[static_cast<std::size_t>(p.link)][static_cast<std::size_t>(p.geometry)];
      } else {
        const Shape& shape = *p.shape;
        switch (shape.type) {
          case ShapeType::kSphere: r = shape.radius; break;
          case ShapeType::kBox: r = 0.5 * shape.box_size.norm(); break;
          case ShapeType::kCylinder: r = std::hypot(shape.radius, 0.5 * shape.length); break;
          case ShapeType::kCapsule: r = shape.radius + 0.5 * shape.length; break;
          case ShapeType::kMesh:
            if (shape.mesh) {
              for (const Eigen::Vector3d& v : shape.mesh->vertices) r = std::max(r, v.norm());
            }
            break;
        }
      }
      if (spheres.size() < spheres.capacity()) {
        Sphere sp;
        sp.center = p.world_T_shape.translation();
        sp.radius = slackRadius(r + p.padding + extra);
        const Shape& shape = *p.shape;
        if (shape.type == ShapeType::kSphere || shape.type == ShapeType::kCapsule) {
          const double half = shape.type == ShapeType::kCapsule ? 0.5 * shape.length : 0.0;
          sp.a = p.world_T_shape * Eigen::Vector3d(0.0, 0.0, -half);
          sp.b = p.world_T_shape * Eigen::Vector3d(0.0, 0.0, half);
          const double inner = shape.radius + p.padding + extra - kSurelyInsideMargin;
          sp.inner2 = inner > 0.0 ? inner * inner : -1.0;
        }
        const double pad = p.padding + extra;
        if (shape.type == ShapeType::kBox || shape.type == ShapeType::kCylinder ||
            shape.type == ShapeType::kCapsule) {
          Eigen::Vector3d h;
          if (shape.type == ShapeType::kBox) {
            h = 0.5 * shape.box_size + Eigen::Vector3d::Constant(pad);
          } else {
            const double cap = shape.type == ShapeType::kCapsule ? shape.radius : 0.0;
            h = Eigen::Vector3d(shape.radius + pad, shape.radius + pad,
                                0.5 * shape.length + cap + pad);
          }
          sp.has_box = true;
          sp.world_T_shape = p.world_T_shape;
          for (int a = 0; a < 3; ++a) sp.half[a] = slackRadius(h[a]);
        }
        spheres.push_back(sp);
      }
    }
    for (const Sphere& s : target_spheres) {
      if (spheres.size() < spheres.capacity()) spheres.push_back(s);
    }
  }

  bool isRobotPoint(const Eigen::Vector3d& p_world) const noexcept {
    return classifier.classifyPoint(p_world) != PointLabel::kOther;
  }

  static RayClass rangeClass(double d, double range_min, double range_max) noexcept {
    if (std::isnan(d) || d <= 0.0 || d < range_min || d == -std::numeric_limits<double>::infinity()) {
      return RayClass::kInvalid;
    }
    if (d > range_max) return RayClass::kNoReturn;  // +inf included
    return RayClass::kObstacle;
  }

  void classifyImage(const DepthImage& image, const Eigen::Isometry3d& world_T_sensor) noexcept {
    const CameraIntrinsics& K = image.intrinsics;
    const int W = K.width, H = K.height;
    const std::size_t n = image.depth.size();
    RayClass* cls = scratch.classes.data();
    {
      // rangeClass without branches (the compiler vectorizes it): valid (> 0, >= range_min, not
      // NaN) pixels are kObstacle (2) or, beyond range_max, kNoReturn (1); others kInvalid (0).
      static_assert(static_cast<int>(RayClass::kInvalid) == 0 &&
                        static_cast<int>(RayClass::kNoReturn) == 1 &&
                        static_cast<int>(RayClass::kObstacle) == 2,
                    "ray class encoding");
      const double rmin = image.range_min, rmax = image.range_max;
      const float* dep = image.depth.data();
      std::uint8_t* out = reinterpret_cast<std::uint8_t*>(cls);
      for (std::size_t i = 0; i < n; ++i) {
        const double d = dep[i];
        const unsigned valid = (d > 0.0) & (d >= rmin);
        const unsigned beyond = d > rmax;
        out[i] = static_cast<std::uint8_t>(valid * (2u - beyond));
      }
    }
    // Self-filter: only pixels whose point lies in the bounding sphere of a padded shape can be
    // robot; those go through the exact classifier, every other measured pixel is an obstacle.
    std::memset(scratch.tested.data(), 0, n);
    const Eigen::Isometry3d sensor_T_world = world_T_sensor.inverse();
    for (const Sphere& sw : spheres) {
      const Eigen::Vector3d c = sensor_T_world * sw.center;
      const Eigen::Vector3d seg_a = sensor_T_world * sw.a, seg_b = sensor_T_world * sw.b;
      const double r = sw.radius;
      double zmin = std::max(c.z() - r, image.range_min), zmax = c.z() + r;
      // The shape's box in the sensor frame (shape_T_sensor) and its axis-aligned bounds there.
      Eigen::Isometry3d shape_T_sensor = Eigen::Isometry3d::Identity();
      Eigen::Vector3d box_lo = Eigen::Vector3d::Zero(), box_hi = Eigen::Vector3d::Zero();
      if (sw.has_box) {
        const Eigen::Isometry3d sensor_T_shape = sensor_T_world * sw.world_T_shape;
        shape_T_sensor = sensor_T_shape.inverse();
        const Eigen::Vector3d ext = sensor_T_shape.linear().cwiseAbs() * sw.half;
        box_lo = sensor_T_shape.translation() - ext;
        box_hi = sensor_T_shape.translation() + ext;
        zmin = std::max(zmin, box_lo.z());
        zmax = std::min(zmax, box_hi.z());
      }
      if (zmax < image.range_min || zmin > zmax) continue;
      int u0 = 0, u1 = W - 1, v0 = 0, v1 = H - 1;
      if (c.z() - r > 1e-3) {
        // The sphere lies in front of the camera: its points' x / z (and y / z) lie between the
        // slopes of the two tangents from the camera centre to the sphere's projection into the
        // x-z (y-z) plane, m = (c_x c_z -+ r sqrt(c_x^2 + c_z^2 - r^2)) / (c_z^2 - r^2). The
        // rectangle is widened by a pixel on each side (rounding).
        const double den = c.z() * c.z() - r * r;
        const double sx = r * std::sqrt(std::max(c.x() * c.x() + den, 0.0));
        const double sy = r * std::sqrt(std::max(c.y() * c.y() + den, 0.0));
        const double xl = (c.x() * c.z() - sx) / den, xh = (c.x() * c.z() + sx) / den;
        const double yl = (c.y() * c.z() - sy) / den, yh = (c.y() * c.z() + sy) / den;
        const double ul = K.fx * xl + K.cx - 1.0, uh = K.fx * xh + K.cx + 1.0;
        const double vl = K.fy * yl + K.cy - 1.0, vh = K.fy * yh + K.cy + 1.0;
        if (uh < 0.0 || vh < 0.0 || ul > W - 1 || vl > H - 1) continue;
        u0 = std::max(0, static_cast<int>(std::ceil(ul)));
        u1 = std::min(W - 1, static_cast<int>(std::floor(uh)));
        v0 = std::max(0, static_cast<int>(std::ceil(vl)));
        v1 = std::min(H - 1, static_cast<int>(std::floor(vh)));
      } else if (zmin > 1e-3) {
        // The sphere reaches the camera plane, but only its part at depth >= zmin (range_min:
        // nearer pixels are invalid) can hold candidates; x / z over the box [c - r, c + r] cut
        // to z >= zmin bounds their projection (extremes at its corners).
        const double xl = std::min((c.x() - r) / zmin, (c.x() - r) / zmax);
        const double xh = std::max((c.x() + r) / zmin, (c.x() + r) / zmax);
        const double yl = std::min((c.y() - r) / zmin, (c.y() - r) / zmax);
        const double yh = std::max((c.y() + r) / zmin, (c.y() + r) / zmax);
        const double ul = K.fx * xl + K.cx - 1.0, uh = K.fx * xh + K.cx + 1.0;
        const double vl = K.fy * yl + K.cy - 1.0, vh = K.fy * yh + K.cy + 1.0;
        if (uh < 0.0 || vh < 0.0 || ul > W - 1 || vl > H - 1) continue;
        u0 = std::max(0, static_cast<int>(std::ceil(std::max(ul, -1.0))));
        u1 = std::min(W - 1, static_cast<int>(std::floor(std::min(uh, static_cast<double>(W)))));
        v0 = std::max(0, static_cast<int>(std::ceil(std::max(vl, -1.0))));
        v1 = std::min(H - 1, static_cast<int>(std::floor(std::min(vh, static_cast<double>(H)))));
      }
      if (sw.has_box && zmin > 1e-3) {
        // The part of the box's bounds at depth [zmin, zmax]: x / z and y / z take their extremes
        // at its corners; the rectangle (widened by a pixel) cuts the sphere's.
        const double xl = std::min(box_lo.x() / zmin, box_lo.x() / zmax);
        const double xh = std::max(box_hi.x() / zmin, box_hi.x() / zmax);
        const double yl = std::min(box_lo.y() / zmin, box_lo.y() / zmax);
        const double yh = std::max(box_hi.y() / zmin, box_hi.y() / zmax);
        const double ul = K.fx * xl + K.cx - 1.0, uh = K.fx * xh + K.cx + 1.0;
        const double vl = K.fy * yl + K.cy - 1.0, vh = K.fy * yh + K.cy + 1.0;
        if (uh < 0.0 || vh < 0.0 || ul > W - 1 || vl > H - 1) continue;
        u0 = std::max(u0, static_cast<int>(std::ceil(std::max(ul, -1.0))));
        u1 = std::min(u1, static_cast<int>(std::floor(std::min(uh, static_cast<double>(W)))));
        v0 = std::max(v0, static_cast<int>(std::ceil(std::max(vl, -1.0))));
        v1 = std::min(v1, static_cast<int>(std::floor(std::min(vh, static_cast<double>(H)))));
        if (u0 > u1 || v0 > v1) continue;
      }
      const double r2 = r * r;
      // Per row (ray directions w = (x, y_v, 1), x = (u - cx) / fx) the rays that pass within r
      // of c are those with (|c|^2 - r^2) |w|^2 - (c.w)^2 <= 0, a quadratic A x^2 - 2 a b x +
      // (C k - b^2) <= 0 with A = c_y^2 + c_z^2 - r^2 > 0 for a sphere in front of the camera:
      // an interval of u, widened by a pixel (rounding). Rows where the quadratic has no root
      // hold no pixel of the sphere. Near-degenerate cases keep the rectangle's row.
      const bool in_front = c.z() - r > 1e-3;
      const double C = c.squaredNorm() - r2;
      const double A = c.y() * c.y() + c.z() * c.z() - r2;
      const bool row_intervals = in_front && A > 1e-3 * c.squaredNorm();
      for (int v = v0; v <= v1; ++v) {
        const double ry = (v - K.cy) / K.fy;
        const std::size_t row = static_cast<std::size_t>(v) * static_cast<std::size_t>(W);
        int ru0 = u0, ru1 = u1;
        if (row_intervals) {
          const double k = ry * ry + 1.0;
          const double a = c.x(), b = c.y() * ry + c.z();
          const double disc = a * a * b * b - A * (C * k - b * b);
          if (disc < 0.0) continue;
          const double sq = std::sqrt(disc);
          const double xl = (a * b - sq) / A, xh = (a * b + sq) / A;
          const double ul = K.fx * xl + K.cx, uh = K.fx * xh + K.cx;
          const double pad = 1.0 + 1e-6 * (std::abs(ul) + std::abs(uh));
          if (uh + pad < static_cast<double>(u0) || ul - pad > static_cast<double>(u1)) continue;
          ru0 = std::max(u0, static_cast<int>(std::floor(ul - pad)));
          ru1 = std::min(u1, static_cast<int>(std::ceil(uh + pad)));
        }
        for (int u = ru0; u <= ru1; ++u) {
          const std::size_t idx = row + static_cast<std::size_t>(u);
          if (cls[idx] != RayClass::kObstacle || scratch.tested[idx] != 0) continue;
          const double d = image.depth[idx];
          if (d < zmin || d > zmax) continue;
          const Eigen::Vector3d p((u - K.cx) / K.fx * d, ry * d, d);
          if ((p - c).squaredNorm() > r2) continue;
          if (sw.has_box) {
            const Eigen::Vector3d q = shape_T_sensor * p;
            if (std::abs(q.x()) > sw.half.x() || std::abs(q.y()) > sw.half.y() ||
                std::abs(q.z()) > sw.half.z()) {
              continue;  // outside this shape's box (another shape may still hold it)
            }
          }
          scratch.tested[idx] = 1;
          if (sw.inner2 >= 0.0 && segmentDistance2(p, seg_a, seg_b) <= sw.inner2) {
            cls[idx] = RayClass::kRobot;  // surely inside: the classifier says robot
            continue;
          }
          if (isRobotPoint(world_T_sensor * p)) cls[idx] = RayClass::kRobot;
        }
      }
    }
  }

  void classifyScan(const LaserScan& scan, const Eigen::Isometry3d& world_T_sensor) noexcept {
    const std::size_t n = scan.ranges.size();
    RayClass* cls = scratch.classes.data();
    for (std::size_t i = 0; i < n; ++i) {
      const double r = scan.ranges[i];
      cls[i] = rangeClass(r, scan.range_min, scan.range_max);
      if (cls[i] != RayClass::kObstacle) continue;
      const double a = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
      if (isRobotPoint(world_T_sensor * Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.0))) {
        cls[i] = RayClass::kRobot;
      }
    }
  }

  void count(std::size_t n, SensorFrameStats& stats) const noexcept {
    // Branch-free sums in blocks of 32-bit counters (the compiler vectorizes the inner loop).
    stats = {};
    stats.rays = n;
    const std::uint8_t* cls = reinterpret_cast<const std::uint8_t*>(scratch.classes.data());
    constexpr std::size_t kBlock = 1u << 16;
    for (std::size_t b = 0; b < n; b += kBlock) {
      const std::size_t e = std::min(n, b + kBlock);
      std::uint32_t invalid = 0, no_return = 0, obstacle = 0;
      for (std::size_t i = b; i < e; ++i) {
        const std::uint8_t c = cls[i];
        invalid += c == static_cast<std::uint8_t>(RayClass::kInvalid) ? 1u : 0u;
        no_return += c == static_cast<std::uint8_t>(RayClass::kNoReturn) ? 1u : 0u;
        obstacle += c == static_cast<std::uint8_t>(RayClass::kObstacle) ? 1u : 0u;
      }
      stats.invalid += invalid;
      stats.no_return += no_return;
      stats.obstacle += obstacle;
    }
    stats.robot = n - stats.invalid - stats.no_return - stats.obstacle;
  }
};

SensorProcessor::SensorProcessor(const RobotModel& model, const VoxelGridSpec& grid,
                                 const SensorProcessingOptions& options) {
  grid.validate();
  SAFEMANIP_CHECK(std::isfinite(options.self_filter_padding) && options.self_filter_padding >= 0.0,
                  InvalidArgumentError,
                  "SensorProcessor: self_filter_padding must be finite and >= 0, got ",
                  options.self_filter_padding, " m");
  const RangeNoiseBound& nb = options.noise;
  SAFEMANIP_CHECK(std::isfinite(nb.constant) && nb.constant >= 0.0 && std::isfinite(nb.linear) &&
                      nb.linear >= 0.0 && std::isfinite(nb.quadratic) && nb.quadratic >= 0.0,
                  InvalidArgumentError,
                  "SensorProcessor: the noise bound must be finite and >= 0, got constant ",
                  nb.constant, " m, linear ", nb.linear, ", quadratic ", nb.quadratic, " 1/m");
  impl_ = std::make_unique<Impl>(model, grid, options);
  Impl& im = *impl_;
  std::size_t shapes = 0;
  for (const LinkInfo& link : model.links()) {
    std::vector<double> r;
    for (const CollisionGeometry& geom : link.collision) r.push_back(geom.shape.boundingRadius());
    shapes += r.size();
    im.link_radius.push_back(std::move(r));
  }
  im.placed.reserve(shapes + 16);
  im.spheres.reserve(shapes + 16);
  const std::size_t corners = static_cast<std::size_t>(grid.size.x() + 1) *
                              static_cast<std::size_t>(grid.size.y() + 1);
  for (auto& layer : im.scratch.layer) {
    for (auto& c : layer) c.resize(corners);
  }
  const std::size_t rows = static_cast<std::size_t>(grid.size.y()) *
                           static_cast<std::size_t>(grid.size.z());
  im.scratch.row_lo.resize(rows);
  im.scratch.row_hi.resize(rows);
}

SensorProcessor::~SensorProcessor() = default;
SensorProcessor::SensorProcessor(SensorProcessor&&) noexcept = default;
SensorProcessor& SensorProcessor::operator=(SensorProcessor&&) noexcept = default;

const SensorProcessingOptions& SensorProcessor::options() const noexcept {
  return impl_->options;
}

void SensorProcessor::setGraspTargets(const std::vector<GraspTarget>& targets) {
  impl_->classifier.setGraspTargets(targets);  // validates
  impl_->target_spheres.clear();
  for (const GraspTarget& t : targets) {
    impl_->target_spheres.push_back(
        {t.world_T_shape.translation(), slackRadius(t.shape.boundingRadius() + t.padding)});
  }
  impl_->spheres.reserve(impl_->placed.capacity() + targets.size());
}

void SensorProcessor::prepare(const AttachedObjects& attached) {
  impl_->classifier.prepare(attached);
  impl_->placed.reserve(impl_->placed.capacity() + attached.objects().size());
  impl_->spheres.reserve(impl_->placed.capacity() + impl_->target_spheres.size());
}

Status SensorProcessor::process(const SensorFrame& frame, const KinematicsData& robot_at_stamp,
                                const AttachedObjects* attached,
                                const Eigen::Isometry3d& world_T_sensor,
                                const Eigen::Isometry3d& grid_T_world, SensorVoxelSets& out,
                                std::vector<RayClass>* ray_classes) noexcept {
  Impl& im = *impl_;
  const bool grid_ok = sameGrid(out.grid(), im.grid);
  if (grid_ok) out.clear();
  out.contributes_free_space = false;
  out.stats = {};
  out.stamp = headerOf(frame).stamp;
  const auto reject = [&]() noexcept {
    if (ray_classes != nullptr) ray_classes->clear();
    return Status::kInvalidInput;
  };
  if (!grid_ok || !finitePose(world_T_sensor) || !finitePose(grid_T_world)) return reject();
  if (checkFrame(frame) != Status::kSuccess) return reject();
  if (im.classifier.setConfiguration(robot_at_stamp, attached) != Status::kSuccess) {
    return reject();
  }
  const Eigen::Isometry3d grid_T_sensor = grid_T_world * world_T_sensor;
  std::size_t n = 0;
  try {
    if (const auto* image = std::get_if<DepthImage>(&frame)) {
      n = image->depth.size();
      im.sizeRays(n, image->intrinsics.width, image->intrinsics.height);
      im.collectSpheres(robot_at_stamp, attached);
      im.classifyImage(*image, world_T_sensor);
      detail::depthImageSets(*image, im.options.noise, grid_T_sensor, im.scratch, out);
      out.contributes_free_space = true;
    } else if (const auto* scan = std::get_if<LaserScan>(&frame)) {
      n = scan->ranges.size();
      im.sizeRays(n, static_cast<int>(n), 1);
      im.classifyScan(*scan, world_T_sensor);
      const bool slice_free =
          im.options.planar_free_space == PlanarScanFreeSpace::kSliceCertifiesVoxelLessConservative;
      detail::laserScanSets(*scan, im.options.noise, grid_T_sensor, slice_free, im.scratch, out);
      out.contributes_free_space = slice_free;
    } else if (const auto* cloud = std::get_if<PointCloud>(&frame)) {
      n = cloud->points.size();
      im.sizeRays(n, static_cast<int>(std::max<std::size_t>(n, 1)), 1);
      for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d p = cloud->points[i].cast<double>();
        RayClass c = RayClass::kInvalid;
        if (p.allFinite() && p.squaredNorm() > 0.0) {
          const Eigen::Vector3d pw = world_T_sensor * p;
          c = im.isRobotPoint(pw) ? RayClass::kRobot : RayClass::kObstacle;
          if (c == RayClass::kObstacle) detail::markPoint(im.grid, grid_T_world * pw, out.bits());
        }
        im.scratch.classes[i] = c;
      }
      out.contributes_free_space = false;  // no ray structure: no V, no F
    }
  } catch (...) {
    // Only the first frame of a new size allocates; without memory the frame is dropped.
    out.clear();
    out.contributes_free_space = false;
    return reject();
  }
  im.count(n, out.stats);
  if (ray_classes != nullptr) {
    try {
      ray_classes->resize(n);
    } catch (...) {
      ray_classes->clear();
      return Status::kSuccess;
    }
    std::copy(im.scratch.classes.begin(), im.scratch.classes.begin() + static_cast<std::ptrdiff_t>(n),
              ray_classes->begin());
  }
  return Status::kSuccess;
}

}  // namespace safemanip
