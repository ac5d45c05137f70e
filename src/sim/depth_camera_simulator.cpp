#include "safemanip/sim/depth_camera_simulator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include "ray_kernels.hpp"
#include "safemanip/core/error.hpp"
#include "safemanip/core/random.hpp"
#include "safemanip/sim/laser_simulator.hpp"
#include "safemanip/sim/sensor_noise.hpp"
#include "sensor_checks.hpp"

namespace safemanip::sim {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Pixels within this margin [pixels] outside a projected bounding rectangle are still tested, so
/// that rounding in the projection never drops a pixel that the exact test would hit.
constexpr double kPixelMargin = 0.01;
/// Largest raw 11-bit Kinect disparity that carries data (2047 means "no data").
constexpr double kMaxRawDisparity = 2046.0;

/// Rasterizes one primitive into the z-buffer with `kernel`, a ray-shape test in shape frame.
template <typename Kernel>
void rasterOne(int index, double z_min, int u0, int u1, int v0, int v1,
               const Eigen::Vector3d& origin, const Eigen::Vector3d& ax, const Eigen::Vector3d& ay,
               const Eigen::Vector3d& az, const double* xs, const double* ys, int width,
               double* zbuf, std::int32_t* hit, const Kernel& kernel) noexcept {
  for (int v = v0; v <= v1; ++v) {
    const Eigen::Vector3d row = ay * ys[v] + az;
    const std::size_t base = static_cast<std::size_t>(v) * static_cast<std::size_t>(width);
    for (int u = u0; u <= u1; ++u) {
      const std::size_t p = base + static_cast<std::size_t>(u);
      const double zb = zbuf[p];
      if (zb < z_min) continue;  // already something nearer than any point of this shape
      const Eigen::Vector3d d = ax * xs[u] + row;
      double t;
      if (kernel(origin, d, zb, t) && (hit[p] < 0 || t < zb || (t == zb && index < hit[p]))) {
        zbuf[p] = t;
        hit[p] = index;
      }
    }
  }
}

/// Lower and upper pixel index of a projected interval [lo, hi] (pixel coordinates), clamped to
/// [0, n - 1]; empty (first > second) if it misses the image.
std::pair<int, int> pixelRange(double lo, double hi, int n) noexcept {
  lo -= kPixelMargin;
  hi += kPixelMargin;
  int first, last;
  if (!(lo > 0.0)) {
    first = 0;
  } else if (lo > static_cast<double>(n)) {
    first = n;
  } else {
    first = static_cast<int>(std::ceil(lo));
  }
  if (!(hi < static_cast<double>(n - 1))) {
    last = n - 1;
  } else if (hi < 0.0) {
    last = -1;
  } else {
    last = static_cast<int>(std::floor(hi));
  }
  return {first, last};
}

}  // namespace

DepthCameraSimulator::DepthCameraSimulator(SensorSpec spec) : spec_(std::move(spec)) {
  const SensorSpec& s = spec_;
  SAFEMANIP_CHECK(s.type == SensorType::kDepthCamera, InvalidArgumentError, "sensor '", s.id,
                  "': a depth camera simulator needs a sensor of type depth camera");
  const DepthCameraSpec& c = s.camera;
  const CameraIntrinsics& k = c.intrinsics;
  detail::checkField(std::isfinite(k.fx) && k.fx > 0.0, s, "camera.intrinsics.fx", k.fx,
                     "finite and > 0 pixels");
  detail::checkField(std::isfinite(k.fy) && k.fy > 0.0, s, "camera.intrinsics.fy", k.fy,
                     "finite and > 0 pixels");
  detail::checkField(std::isfinite(k.cx), s, "camera.intrinsics.cx", k.cx, "finite");
  detail::checkField(std::isfinite(k.cy), s, "camera.intrinsics.cy", k.cy, "finite");
  detail::checkField(k.width >= 1, s, "camera.intrinsics.width", k.width, ">= 1");
  detail::checkField(k.height >= 1, s, "camera.intrinsics.height", k.height, ">= 1");
  const double pixels = static_cast<double>(k.width) * static_cast<double>(k.height);
  detail::checkField(pixels <= 67108864.0, s, "camera.intrinsics.width * height", pixels,
                     "at most 2^26 pixels");
  detail::checkField(std::isfinite(c.range_min) && c.range_min >= 0.0, s, "camera.range_min",
                     c.range_min, "finite and >= 0 m");
  detail::checkField(std::isfinite(c.range_max) && c.range_max > c.range_min, s, "camera.range_max",
                     c.range_max, "finite and > range_min");
  if (c.quantize_disparity) {
    detail::checkField(std::isfinite(c.disparity_a), s, "camera.disparity_a", c.disparity_a,
                       "finite");
    detail::checkField(std::isfinite(c.disparity_b), s, "camera.disparity_b", c.disparity_b,
                       "finite");
  }
  detail::checkField(c.edge_threshold > 0.0, s, "camera.edge_threshold", c.edge_threshold,
                     "> 0 m, or +infinity to disable");
  detail::checkCommon(s);

  xs_.resize(static_cast<std::size_t>(k.width));
  ys_.resize(static_cast<std::size_t>(k.height));
  for (int u = 0; u < k.width; ++u) xs_[static_cast<std::size_t>(u)] = (u - k.cx) / k.fx;
  for (int v = 0; v < k.height; ++v) ys_[static_cast<std::size_t>(v)] = (v - k.cy) / k.fy;
  const std::size_t n = static_cast<std::size_t>(k.width) * static_cast<std::size_t>(k.height);
  zbuf_.resize(n);
  hit_.resize(n);
}

double DepthCameraSimulator::errorBound(double z) const noexcept {
  const DepthCameraSpec& c = spec_.camera;
  const double zabs = std::abs(z);
  const double nb = spec_.noise.bound(zabs);
  const double zp = zabs + nb;
  double q = 0.0;
  if (c.quantize_disparity && c.disparity_a != 0.0) {
    const double ha = 0.5 * std::abs(c.disparity_a);
    q = zp * ha < 1.0 ? zp * zp * ha / (1.0 - zp * ha) : kInf;
  }
  return nb + q + (zp + q) * 0x1p-23;
}

void DepthCameraSimulator::setUpPrimitives(const RayCaster& world,
                                           const Eigen::Isometry3d& world_T_sensor) noexcept {
  const CameraIntrinsics& k = spec_.camera.intrinsics;
  const Eigen::Matrix3d R_wc = world_T_sensor.linear();
  const Eigen::Matrix3d R_cw = R_wc.transpose();
  const Eigen::Vector3d p_wc = world_T_sensor.translation();
  const std::vector<PreparedPrimitive>& prims = world.primitives();
  prims_.resize(prims.size());
  order_.clear();
  for (std::size_t i = 0; i < prims.size(); ++i) {
    const PreparedPrimitive& p = prims[i];
    FramePrimitive& f = prims_[i];
    const Eigen::Matrix3d R_sc = p.shape_R_world * R_wc;
    f.origin = p.shape_R_world * p_wc + p.shape_p_world;
    f.ax = R_sc.col(0);
    f.ay = R_sc.col(1);
    f.az = R_sc.col(2);
    f.visible = false;

    // The shape's local bounding box in the camera frame.
    const Eigen::Matrix3d R_cs = R_sc.transpose();
    const Eigen::Vector3d c = R_cw * (p.source.world_T_shape * p.local_center - p_wc);
    const Eigen::Vector3d& h = p.local_half_extents;
    const double z_extent = R_cs.row(2).cwiseAbs().dot(h);
    f.z_min = c.z() - z_extent;
    if (!(c.z() + z_extent > kSurfaceTolerance)) continue;  // entirely behind the camera

    // Bounds of the central projection X = x / z, Y = y / z of the box's part in front of the
    // camera: its corners with z > 0, and, where the box crosses the camera plane z = 0, the
    // directions to infinity of the crossing points.
    Eigen::Vector3d corner[8];
    for (int s = 0; s < 8; ++s) {
      const Eigen::Vector3d sign((s & 1) ? 1.0 : -1.0, (s & 2) ? 1.0 : -1.0, (s & 4) ? 1.0 : -1.0);
      corner[s] = c + R_cs * sign.cwiseProduct(h);
    }
    double x_lo = kInf, x_hi = -kInf, y_lo = kInf, y_hi = -kInf;
    const auto unbounded = [&](double x, double y) {
      if (x >= 0.0) x_hi = kInf;
      if (x <= 0.0) x_lo = -kInf;
      if (y >= 0.0) y_hi = kInf;
      if (y <= 0.0) y_lo = -kInf;
    };
    for (int s = 0; s < 8; ++s) {
      const Eigen::Vector3d& q = corner[s];
      if (q.z() > 0.0) {
        const double X = q.x() / q.z(), Y = q.y() / q.z();
        x_lo = std::min(x_lo, X);
        x_hi = std::max(x_hi, X);
        y_lo = std::min(y_lo, Y);
        y_hi = std::max(y_hi, Y);
      } else if (q.z() == 0.0) {
        unbounded(q.x(), q.y());
      }
    }
    for (int s = 0; s < 8; ++s) {
      for (int bit = 1; bit < 8; bit <<= 1) {
        if ((s & bit) != 0) continue;
        const Eigen::Vector3d& a = corner[s];
        const Eigen::Vector3d& b = corner[s | bit];
        if ((a.z() < 0.0 && b.z() > 0.0) || (a.z() > 0.0 && b.z() < 0.0)) {
          const double w = a.z() / (a.z() - b.z());
          unbounded(a.x() + w * (b.x() - a.x()), a.y() + w * (b.y() - a.y()));
        }
      }
    }
    if (!(x_lo <= x_hi) || !(y_lo <= y_hi)) continue;
    const auto [u0, u1] = pixelRange(k.fx * x_lo + k.cx, k.fx * x_hi + k.cx, k.width);
    const auto [v0, v1] = pixelRange(k.fy * y_lo + k.cy, k.fy * y_hi + k.cy, k.height);
    if (u0 > u1 || v0 > v1) continue;
    f.u0 = u0;
    f.u1 = u1;
    f.v0 = v0;
    f.v1 = v1;
    f.visible = true;
    order_.push_back(static_cast<int>(i));
  }
}

void DepthCameraSimulator::rasterize(const RayCaster& world) noexcept {
  // Nearest first, so that the z-buffer test skips most pixels of occluded shapes.
  std::sort(order_.begin(), order_.end(), [this](int a, int b) {
    const double za = prims_[static_cast<std::size_t>(a)].z_min;
    const double zb = prims_[static_cast<std::size_t>(b)].z_min;
    return za < zb || (za == zb && a < b);
  });
  const int width = spec_.camera.intrinsics.width;
  for (const int i : order_) {
    const FramePrimitive& f = prims_[static_cast<std::size_t>(i)];
    const PreparedPrimitive& p = world.primitives()[static_cast<std::size_t>(i)];
    const Shape& s = *p.source.shape;
    const auto run = [&](const auto& kernel) {
      rasterOne(i, f.z_min, f.u0, f.u1, f.v0, f.v1, f.origin, f.ax, f.ay, f.az, xs_.data(),
                ys_.data(), width, zbuf_.data(), hit_.data(), kernel);
    };
    switch (s.type) {
      case ShapeType::kSphere: {
        const double r = s.radius;
        run([r](const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, double& t) {
          return detail::intersectSphere(r, o, d, t_max, t, nullptr);
        });
        break;
      }
      case ShapeType::kBox: {
        const Eigen::Vector3d h = p.local_half_extents;
        run([&h](const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, double& t) {
          return detail::intersectBox(h, o, d, t_max, t, nullptr);
        });
        break;
      }
      case ShapeType::kCylinder: {
        const double r = s.radius, hl = 0.5 * s.length;
        run([r, hl](const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, double& t) {
          return detail::intersectCylinder(r, hl, o, d, t_max, t, nullptr);
        });
        break;
      }
      case ShapeType::kCapsule: {
        const double r = s.radius, hl = 0.5 * s.length;
        run([r, hl](const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, double& t) {
          return detail::intersectCapsule(r, hl, o, d, t_max, t, nullptr);
        });
        break;
      }
      case ShapeType::kMesh: {
        const detail::MeshBvh* mesh = p.mesh;
        run([mesh](const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, double& t) {
          return mesh->intersect(o, d, t_max, t, nullptr);
        });
        break;
      }
    }
  }
}

void DepthCameraSimulator::bruteForce(const RayCaster& world) noexcept {
  const CameraIntrinsics& k = spec_.camera.intrinsics;
  const int n = world.size();
  for (int v = 0; v < k.height; ++v) {
    for (FramePrimitive& f : prims_) f.row = f.ay * ys_[static_cast<std::size_t>(v)] + f.az;
    for (int u = 0; u < k.width; ++u) {
      const std::size_t p = static_cast<std::size_t>(v) * static_cast<std::size_t>(k.width) +
                            static_cast<std::size_t>(u);
      double best = kInf;
      std::int32_t best_i = -1;
      for (int i = 0; i < n; ++i) {
        const FramePrimitive& f = prims_[static_cast<std::size_t>(i)];
        const Eigen::Vector3d d = f.ax * xs_[static_cast<std::size_t>(u)] + f.row;
        double t;
        if (world.intersectLocal(i, f.origin, d, best, t) &&
            (best_i < 0 || t < best || (t == best && i < best_i))) {
          best = t;
          best_i = i;
        }
      }
      zbuf_[p] = best;
      hit_[p] = best_i;
    }
  }
}

void DepthCameraSimulator::perPixelBvh(const RayCaster& world,
                                       const Eigen::Isometry3d& world_T_sensor) noexcept {
  const CameraIntrinsics& k = spec_.camera.intrinsics;
  const Eigen::Matrix3d R_wc = world_T_sensor.linear();
  const Eigen::Vector3d origin = world_T_sensor.translation();
  RayHit hit;
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const std::size_t p = static_cast<std::size_t>(v) * static_cast<std::size_t>(k.width) +
                            static_cast<std::size_t>(u);
      const Eigen::Vector3d d = R_wc * Eigen::Vector3d(xs_[static_cast<std::size_t>(u)],
                                                       ys_[static_cast<std::size_t>(v)], 1.0);
      world.cast(origin, d, kInf, hit, CastMethod::kBvh);
      zbuf_[p] = hit.distance;
      hit_[p] = hit.primitive;
    }
  }
}

Status DepthCameraSimulator::capture(const RayCaster& world,
                                     const Eigen::Isometry3d& world_T_sensor,
                                     std::uint64_t sequence, DepthImage& image,
                                     std::vector<RayLabel>* labels) noexcept {
  if (!detail::isRigid(world_T_sensor) || !std::isfinite(world.time())) {
    return Status::kInvalidInput;
  }
  const DepthCameraSpec& c = spec_.camera;
  const CameraIntrinsics& k = c.intrinsics;
  const NoiseSpec& noise = spec_.noise;
  const std::size_t n = zbuf_.size();

  std::fill(zbuf_.begin(), zbuf_.end(), kInf);
  std::fill(hit_.begin(), hit_.end(), -1);
  setUpPrimitives(world, world_T_sensor);
  switch (method_) {
    case CastMethod::kDefault:
      rasterize(world);
      break;
    case CastMethod::kBruteForce:
      bruteForce(world);
      break;
    case CastMethod::kBvh:
      perPixelBvh(world, world_T_sensor);
      break;
  }

  image.header.stamp = world.time();
  image.header.sensor_id = spec_.id;
  image.header.sequence = sequence;
  image.header.mount = spec_.mount;
  image.header.world_T_sensor = world_T_sensor;
  image.intrinsics = k;
  image.range_min = c.range_min;
  image.range_max = c.range_max;
  image.depth.resize(n);
  if (labels != nullptr) labels->resize(n);

  constexpr float kInfF = std::numeric_limits<float>::infinity();
  constexpr float kNaNF = std::numeric_limits<float>::quiet_NaN();
  const bool quantize = c.quantize_disparity && c.disparity_a != 0.0;
  const double inv_a = quantize ? 1.0 / c.disparity_a : 0.0;
  const double a = c.disparity_a, b = c.disparity_b;
  const double threshold = c.edge_threshold;
  const std::vector<PreparedPrimitive>& prims = world.primitives();
  Rng rng(frameSeed(spec_.seed, sequence));
  const std::size_t w = static_cast<std::size_t>(k.width);
  const std::size_t h = static_cast<std::size_t>(k.height);
  for (std::size_t v = 0; v < h; ++v) {
    for (std::size_t u = 0; u < w; ++u) {
      const std::size_t p = v * w + u;
      const double z = zbuf_[p];
      const std::int32_t i = hit_[p];
      if (labels != nullptr) {
        RayLabel& label = (*labels)[p];
        label = RayLabel{};
        if (i >= 0) {
          const Primitive& src = prims[static_cast<std::size_t>(i)].source;
          label.distance = static_cast<float>(z);
          label.primitive = i;
          label.owner_index = src.owner_index;
          label.part = static_cast<std::int16_t>(src.part);
          label.owner = src.owner;
        }
      }
      if (i < 0) {
        image.depth[p] = kInfF;
        continue;
      }
      // Out of range whatever the noise: no draws.
      if (z > c.range_max && z - errorBound(z) > c.range_max) {
        image.depth[p] = kInfF;
        continue;
      }
      if (z < c.range_min && z + errorBound(z) < c.range_min) {
        image.depth[p] = kNaNF;
        continue;
      }
      const bool edge = (u > 0 && !(std::abs(z - zbuf_[p - 1]) <= threshold)) ||
                        (u + 1 < w && !(std::abs(z - zbuf_[p + 1]) <= threshold)) ||
                        (v > 0 && !(std::abs(z - zbuf_[p - w]) <= threshold)) ||
                        (v + 1 < h && !(std::abs(z - zbuf_[p + w]) <= threshold));
      const bool dropped = noise.dropout > 0.0 && rng.uniform01() < noise.dropout;
      double zm = z + boundedNoise(rng, noise, z);
      bool too_near = !(zm > 0.0);
      if (quantize && !too_near) {
        const double raw = (1.0 / zm - b) * inv_a;
        if (!(raw >= -0.5)) {
          too_near = true;  // nearer than the disparity range reaches: no data
        } else {
          // Round half up (raw >= -0.5 here, so truncation is floor); the clamp keeps the
          // integer conversion defined. Within an ulp of a half either neighbour is as near.
          const double shifted = std::min(raw, kMaxRawDisparity) + 0.5;
          // NOLINTNEXTLINE(bugprone-incorrect-roundings)
          const double level = static_cast<double>(static_cast<long long>(shifted));
          const double den = level * a + b;
          zm = den > 0.0 ? 1.0 / den : kInf;
        }
      }
      if (!too_near && zm > c.range_max) {
        image.depth[p] = kInfF;
      } else if (too_near || zm < c.range_min || edge || dropped) {
        image.depth[p] = kNaNF;
      } else {
        image.depth[p] = static_cast<float>(zm);
      }
    }
  }
  return Status::kSuccess;
}

void toPointCloud(const DepthImage& image, PointCloud& cloud, std::vector<int>* pixel_of_point) {
  const CameraIntrinsics& k = image.intrinsics;
  cloud.header = image.header;
  cloud.points.clear();
  if (pixel_of_point != nullptr) pixel_of_point->clear();
  if (k.width <= 0 || k.height <= 0 ||
      image.depth.size() !=
          static_cast<std::size_t>(k.width) * static_cast<std::size_t>(k.height)) {
    return;
  }
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const int p = v * k.width + u;
      const float z = image.depth[static_cast<std::size_t>(p)];
      if (!(z > 0.0f) || !std::isfinite(z)) continue;
      const Eigen::Vector3d ray = k.ray(u, v);
      cloud.points.emplace_back(static_cast<float>(z * ray.x()), static_cast<float>(z * ray.y()),
                                z);
      if (pixel_of_point != nullptr) pixel_of_point->push_back(p);
    }
  }
}

}  // namespace safemanip::sim

namespace safemanip::sim {

std::array<double, 3> rangeErrorBoundPolynomial(const SensorSpec& sensor) {
  const NoiseSpec& n = sensor.noise;
  std::array<double, 3> c{n.truncation_k * n.sigma_constant, n.truncation_k * n.sigma_linear,
                          n.truncation_k * n.sigma_quadratic};
  const bool laser = sensor.type == SensorType::kLaser;
  const double range_max = laser ? sensor.laser.range_max : sensor.camera.range_max;
  std::optional<LaserSimulator> l;
  std::optional<DepthCameraSimulator> d;
  if (laser) {
    l.emplace(sensor);
  } else {
    d.emplace(sensor);
  }
  // The excess of errorBound over the noise polynomial, per unit of the term it is added to,
  // maximised over a fine sampling of (0, range_max] (the excess is smooth and monotone).
  double excess = 0.0;
  constexpr int kSamples = 2000;
  for (int i = 1; i <= kSamples; ++i) {
    const double z = range_max * static_cast<double>(i) / kSamples;
    const double e = laser ? l->errorBound(z) : d->errorBound(z);
    const double rest = e - (c[0] + c[1] * z + c[2] * z * z);
    excess = std::max(excess, laser ? rest : rest / (z * z));
  }
  if (laser) {
    c[0] += 1.01 * excess + 1e-6;
  } else {
    c[2] += 1.01 * excess;
    c[0] += 1e-6;
  }
  return c;
}

}  // namespace safemanip::sim
