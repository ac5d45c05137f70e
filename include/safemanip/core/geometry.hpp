#pragma once
/// @file
/// Collision shapes of robot links, attached objects and world objects.
///
/// Conventions (as FCL and URDF): boxes are centred on their frame; cylinders and capsules are
/// centred on their frame with their axis along local z.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

namespace safemanip {

/// A triangle mesh in its own frame [m]. Convex meshes allow faster distance queries.
struct Mesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;  ///< Vertex indices, counter-clockwise seen from outside.
  bool convex = false;                     ///< True if the vertices span a convex hull.
  std::string source;                      ///< File it was loaded from, for messages.
};

/// The kinds of collision shape.
enum class ShapeType { kSphere, kBox, kCylinder, kCapsule, kMesh };

/// Name of a shape type, e.g. "box".
const char* toString(ShapeType type) noexcept;

/// One primitive or mesh shape.
struct Shape {
  ShapeType type = ShapeType::kSphere;
  /// Sphere, cylinder and capsule radius [m].
  double radius = 0.0;
  /// Cylinder length and capsule length between the centres of its end spheres [m].
  double length = 0.0;
  /// Box edge lengths [m] (full extents along x, y, z).
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();
  /// Mesh (shared, immutable), for ShapeType::kMesh.
  std::shared_ptr<const Mesh> mesh;

  static Shape sphere(double radius);
  static Shape box(double sx, double sy, double sz);
  static Shape box(const Eigen::Vector3d& size) { return box(size.x(), size.y(), size.z()); }
  static Shape cylinder(double radius, double length);
  static Shape capsule(double radius, double length);
  static Shape fromMesh(std::shared_ptr<const Mesh> mesh);

  /// Radius of the smallest sphere about the shape's frame origin that contains the shape [m].
  double boundingRadius() const;

  /// Largest distance of any point of the shape (placed at `world_T_shape`) from the line through
  /// `point` with unit direction `axis`, all in world coordinates [m]. Exact for spheres, boxes,
  /// capsules and meshes (a convex function of the point attains its maximum at a vertex or an
  /// end sphere); an upper bound for cylinders (end disc centre distance + radius).
  double maxDistanceFromAxis(const Eigen::Isometry3d& world_T_shape, const Eigen::Vector3d& point,
                             const Eigen::Vector3d& axis) const;

  /// Calls f(x, r) with world points x and radii r such that the largest distance of the shape
  /// (placed at `world_T_shape`) from any line is the largest distance of an x from it plus its r
  /// (what maxDistanceFromAxis evaluates): a sphere's centre and radius, a capsule's or cylinder's
  /// end centres and radius, a box's corners and a mesh's vertices with radius 0. One pass over
  /// the points serves several axes at once.
  template <class F>
  void forEachAxisDistancePoint(const Eigen::Isometry3d& world_T_shape, F&& f) const {
    switch (type) {
      case ShapeType::kSphere:
        f(world_T_shape.translation(), radius);
        return;
      case ShapeType::kCapsule:
      case ShapeType::kCylinder: {
        const Eigen::Vector3d h = 0.5 * length * world_T_shape.linear().col(2);
        f(Eigen::Vector3d(world_T_shape.translation() + h), radius);
        f(Eigen::Vector3d(world_T_shape.translation() - h), radius);
        return;
      }
      case ShapeType::kBox:
        for (int i = 0; i < 8; ++i) {
          const Eigen::Vector3d corner(((i & 1) ? 0.5 : -0.5) * box_size.x(),
                                       ((i & 2) ? 0.5 : -0.5) * box_size.y(),
                                       ((i & 4) ? 0.5 : -0.5) * box_size.z());
          f(Eigen::Vector3d(world_T_shape * corner), 0.0);
        }
        return;
      case ShapeType::kMesh:
        if (mesh) {
          for (const Eigen::Vector3d& v : mesh->vertices) f(Eigen::Vector3d(world_T_shape * v), 0.0);
        }
        return;
    }
  }
};

/// A shape placed in a link (or object) frame.
struct CollisionGeometry {
  Shape shape;
  Eigen::Isometry3d link_T_shape = Eigen::Isometry3d::Identity();
  std::string name;  ///< Optional name, e.g. from the URDF collision element.
};

/// Loads a mesh file (STL, OBJ, DAE, PLY and every other format assimp reads), scaled
/// component-wise by `scale` and merged into one triangle mesh.
/// @throws FileError if the file is missing, cannot be parsed or holds no triangles.
std::shared_ptr<const Mesh> loadMesh(const std::string& path,
                                     const Eigen::Vector3d& scale = Eigen::Vector3d::Ones());

/// True if every vertex of `mesh` lies on or behind the plane of each triangle (within `tolerance`
/// [m]), i.e. the mesh is the boundary of a convex body.
bool isConvex(const Mesh& mesh, double tolerance = 1e-9);

}  // namespace safemanip
