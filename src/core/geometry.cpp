#include "safemanip/core/geometry.hpp"

#include <algorithm>
#include <cmath>

#include "safemanip/core/error.hpp"

namespace safemanip {

const char* toString(ShapeType type) noexcept {
  switch (type) {
    case ShapeType::kSphere: return "sphere";
    case ShapeType::kBox: return "box";
    case ShapeType::kCylinder: return "cylinder";
    case ShapeType::kCapsule: return "capsule";
    case ShapeType::kMesh: return "mesh";
  }
  return "unknown";
}

namespace {
void checkSize(double value, const char* what, const char* shape) {
  SAFEMANIP_CHECK(std::isfinite(value) && value > 0.0, ModelError, shape, " ", what,
                  " must be positive and finite, got ", value);
}
}  // namespace

Shape Shape::sphere(double radius) {
  checkSize(radius, "radius", "sphere");
  Shape s;
  s.type = ShapeType::kSphere;
  s.radius = radius;
  return s;
}

Shape Shape::box(double sx, double sy, double sz) {
  checkSize(sx, "size x", "box");
  checkSize(sy, "size y", "box");
  checkSize(sz, "size z", "box");
  Shape s;
  s.type = ShapeType::kBox;
  s.box_size = Eigen::Vector3d(sx, sy, sz);
  return s;
}

Shape Shape::cylinder(double radius, double length) {
  checkSize(radius, "radius", "cylinder");
  checkSize(length, "length", "cylinder");
  Shape s;
  s.type = ShapeType::kCylinder;
  s.radius = radius;
  s.length = length;
  return s;
}

Shape Shape::capsule(double radius, double length) {
  checkSize(radius, "radius", "capsule");
  SAFEMANIP_CHECK(std::isfinite(length) && length >= 0.0, ModelError,
                  "capsule length must be non-negative and finite, got ", length);
  Shape s;
  s.type = ShapeType::kCapsule;
  s.radius = radius;
  s.length = length;
  return s;
}

Shape Shape::fromMesh(std::shared_ptr<const Mesh> mesh) {
  SAFEMANIP_CHECK(mesh != nullptr, ModelError, "mesh shape without a mesh");
  SAFEMANIP_CHECK(!mesh->vertices.empty() && !mesh->triangles.empty(), ModelError, "mesh '",
                  mesh->source, "' is empty (", mesh->vertices.size(), " vertices, ",
                  mesh->triangles.size(), " triangles)");
  const int n = static_cast<int>(mesh->vertices.size());
  for (std::size_t i = 0; i < mesh->triangles.size(); ++i) {
    const Eigen::Vector3i& t = mesh->triangles[i];
    SAFEMANIP_CHECK(t.minCoeff() >= 0 && t.maxCoeff() < n, ModelError, "mesh '", mesh->source,
                    "': triangle ", i, " refers to vertex ", t.maxCoeff(), " of ", n);
  }
  for (std::size_t i = 0; i < mesh->vertices.size(); ++i) {
    SAFEMANIP_CHECK(mesh->vertices[i].allFinite(), ModelError, "mesh '", mesh->source,
                    "': vertex ", i, " is not finite");
  }
  Shape s;
  s.type = ShapeType::kMesh;
  s.mesh = std::move(mesh);
  return s;
}

double Shape::boundingRadius() const {
  switch (type) {
    case ShapeType::kSphere: return radius;
    case ShapeType::kBox: return 0.5 * box_size.norm();
    case ShapeType::kCylinder: return std::hypot(radius, 0.5 * length);
    case ShapeType::kCapsule: return radius + 0.5 * length;
    case ShapeType::kMesh: {
      double r = 0.0;
      for (const Eigen::Vector3d& v : mesh->vertices) r = std::max(r, v.norm());
      return r;
    }
  }
  return 0.0;
}

double Shape::maxDistanceFromAxis(const Eigen::Isometry3d& world_T_shape,
                                  const Eigen::Vector3d& point, const Eigen::Vector3d& axis) const {
  // Distance of x from the line: |(x - point) - ((x - point) . axis) axis|.
  double r = 0.0;
  forEachAxisDistancePoint(world_T_shape, [&](const Eigen::Vector3d& x, double radius_x) {
    const Eigen::Vector3d d = x - point;
    r = std::max(r, (d - d.dot(axis) * axis).norm() + radius_x);
  });
  return r;
}

bool isConvex(const Mesh& mesh, double tolerance) {
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3d n = (mesh.vertices[static_cast<std::size_t>(t[1])] - a)
                                  .cross(mesh.vertices[static_cast<std::size_t>(t[2])] - a);
    const double len = n.norm();
    if (len < 1e-15) continue;  // degenerate triangle: no plane
    const Eigen::Vector3d u = n / len;
    for (const Eigen::Vector3d& v : mesh.vertices) {
      if (u.dot(v - a) > tolerance) return false;
    }
  }
  return !mesh.triangles.empty();
}

}  // namespace safemanip
