#pragma once
/// @file
/// The collision world: static objects and obstacle octrees with run-time roles, and the
/// robot-versus-world queries (collision with contacts, self-collision, per-link minimum
/// distance with nearest points).
///
/// Frese, Zube and Frey, "Workspace monitoring and planning for safe mobile manipulation",
/// Sec. "Collision avoidance": objects change their purpose at run time (obstacle, object to be
/// handled, robot part); distances are needed per link, at least for platform and manipulator.

#include <octomap/OcTree.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "safemanip/collision/allowed_collision_matrix.hpp"
#include "safemanip/collision/distance_result.hpp"
#include "safemanip/core/geometry.hpp"
#include "safemanip/core/robot_geometry.hpp"
#include "safemanip/core/robot_model.hpp"
#include "safemanip/core/status.hpp"

namespace safemanip {

/// What a world object is for at the moment.
enum class ObjectRole : std::uint8_t {
  kObstacle,     ///< Counts in collision and distance queries.
  kGraspTarget,  ///< To be handled: not an obstacle, but queryable (objectDistance).
  kAttached,     ///< Carried by a robot link: part of the robot (see attachedObjects()).
};

/// Name of a role, e.g. "grasp target".
const char* toString(ObjectRole role) noexcept;

/// What an obstacle octree's unknown space (no node) inside its bounds counts as.
enum class UnknownSpace : std::uint8_t {
  /// Unknown cells inside the tree's metric bounding box are obstacles (the safe default for maps
  /// with unexplored parts). Space outside the bounding box is outside the map and not counted.
  kObstacle,
  /// Less conservative: unknown space is free, only occupied leaves count (FCL's behaviour).
  kFreeLessConservative,
  /// Unknown space is obstacle except where a VoxelObstacleModel marks it as lying in the robot's
  /// own sensor shadow (seen by no sensor because the robot itself hides it): the speed
  /// supervisor's policy. For octrees, which carry no shadow marks, the same as kObstacle.
  kObstacleOutsideRobotShadow,
};

/// How an octree enters the world.
struct OctreeOptions {
  UnknownSpace unknown_space = UnknownSpace::kObstacle;
};

/// A static object of the world.
struct WorldObject {
  int id = -1;
  std::string name;
  Shape shape;
  /// Pose in the world (model root) frame; for attached objects the pose where it was last
  /// placed in the world (see attachedObjects() for where it is carried).
  Eigen::Isometry3d world_T_object = Eigen::Isometry3d::Identity();
  ObjectRole role = ObjectRole::kObstacle;
  int link = -1;  ///< Carrying link while attached, else -1.
  Eigen::Isometry3d link_T_object = Eigen::Isometry3d::Identity();  ///< While attached.
  double padding = 0.0;  ///< Padding while attached (as robot part) [m].
};

/// An obstacle octree of the world.
struct WorldOctree {
  int id = -1;
  std::string name;
  std::shared_ptr<const octomap::OcTree> tree;
  Eigen::Isometry3d world_T_octree = Eigen::Isometry3d::Identity();
  OctreeOptions options;
  ObjectRole role = ObjectRole::kObstacle;  ///< kObstacle or kGraspTarget (ignored).
  std::size_t num_occupied_boxes = 0;       ///< Occupied leaves.
  std::size_t num_unknown_boxes = 0;        ///< Unknown cubes counted as obstacle.
};

/// Options of a distance query.
struct DistanceRequest {
  /// Links farther than this (padded distance) from every obstacle may stop early and report
  /// +infinity [m].
  double max_distance = std::numeric_limits<double>::infinity();
  bool include_objects = true;  ///< Static objects with role kObstacle.
  bool include_octrees = true;  ///< Octrees with role kObstacle.
};

/// One contact between the padded robot and an obstacle (or another robot part).
struct Contact {
  int link = -1;      ///< Robot link (for attached objects: the carrying link).
  int attached = -1;  ///< Index into the query's AttachedObjects, or -1 for link geometry.
  ObstacleSource source = ObstacleSource::kNone;
  int index = -1;           ///< Object or octree id; the other link for kRobot.
  int other_attached = -1;  ///< kRobot: attached object index on the other side, or -1.
  Eigen::Vector3d point_on_robot = Eigen::Vector3d::Zero();     ///< Root frame [m].
  Eigen::Vector3d point_on_obstacle = Eigen::Vector3d::Zero();  ///< Root frame [m].
  /// Midpoint of the two witness points, root frame [m].
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  /// Unit normal from the robot towards the obstacle, root frame.
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();
  /// Penetration depth of the padded shapes, >= 0, a lower bound of the true depth [m].
  double depth = 0.0;
};

/// Options of a collision query.
struct CollisionRequest {
  /// At most this many contacts are stored (all are counted).
  std::size_t max_contacts = 16;
  /// Stop at the first contact (collision yes/no only).
  bool stop_at_first = false;
};

/// Result of a collision query. Reserve `contacts` once (reserve()) to keep queries
/// allocation-free.
struct CollisionResult {
  bool collision = false;
  std::vector<Contact> contacts;  ///< The first max_contacts contacts found.
  std::size_t num_contacts = 0;   ///< Contacts found (may exceed contacts.size()).

  void clear() noexcept {
    collision = false;
    contacts.clear();
    num_contacts = 0;
  }
  void reserve(std::size_t n) { contacts.reserve(n); }
};

/// Signed distance between two shapes with nearest points.
struct ShapeDistance {
  /// Padded signed distance [m]; negative: the padded shapes overlap and -distance is a lower
  /// bound of the penetration depth.
  double distance = std::numeric_limits<double>::infinity();
  Eigen::Vector3d point_a = Eigen::Vector3d::Zero();  ///< On the padded shape A, world [m].
  Eigen::Vector3d point_b = Eigen::Vector3d::Zero();  ///< On the padded shape B, world [m].
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();  ///< Unit, from A towards B.
};

/// Signed distance of two shapes placed in the world, with Minkowski paddings [m]: closed forms
/// for sphere / capsule / box pairs (exact, also in penetration), GJK for the other convex pairs
/// (cylinders, convex meshes; the reported distance is GJK's lower bound) and the expanding
/// polytope when they overlap (its depth is a lower bound at every step), and a triangle BVH
/// with GJK per triangle for non-convex meshes. A non-convex mesh is a solid if it is closed
/// (every edge shared by two triangles: a shape inside it penetrates), else a surface.
/// Prepares mesh data on every call (allocates); CollisionWorld caches it instead.
/// @return kInvalidInput for a mesh shape without a valid mesh, kSuccess otherwise.
Status shapeDistance(const Shape& a, const Eigen::Isometry3d& world_T_a, double padding_a,
                     const Shape& b, const Eigen::Isometry3d& world_T_b, double padding_b,
                     ShapeDistance& out) noexcept;

/// Padded distance of one pair of robot shapes (self-distance).
struct ShapePairDistance {
  int link_a = -1;
  int attached_a = -1;  ///< Index into the query's AttachedObjects, or -1 for link geometry.
  int link_b = -1;
  int attached_b = -1;
  /// Exact padded signed distance if `exact`; otherwise a lower bound >= the query's
  /// max_distance (from the shapes' bounding boxes) [m].
  double distance = std::numeric_limits<double>::infinity();
  bool exact = false;
};

class CollisionWorld;

/// Per-thread scratch space of collision queries (model / data split): create one per thread
/// with CollisionWorld::makeData() and reuse it; after the first query with a given robot and
/// set of attached objects, queries do not allocate.
class CollisionData {
 public:
  CollisionData();
  ~CollisionData();
  CollisionData(CollisionData&&) noexcept;
  CollisionData& operator=(CollisionData&&) noexcept;
  CollisionData(const CollisionData&) = delete;
  CollisionData& operator=(const CollisionData&) = delete;

  /// The robot shapes placed by the last query (world frame).
  const std::vector<PlacedShape>& placedShapes() const noexcept { return shapes_; }

  struct Impl;

 private:
  friend class CollisionWorld;
  std::vector<PlacedShape> shapes_;
  std::unique_ptr<Impl> impl_;
};

/// Static objects and obstacle octrees with roles, and the robot queries against them.
///
/// Adding, removing and moving objects is configuration time (it rebuilds the broad phase);
/// role changes are cheap and do not touch the broad phase. Queries are const, noexcept and
/// thread-safe with one CollisionData per thread, and do not allocate after warm-up (the first
/// query with a robot mesh prepares its triangle BVH), except in one degenerate case: when two
/// overlapping convex shapes have a flat Minkowski difference, FCL supplies the contact point.
///
/// Distances are exact for sphere / capsule / box pairs (octree voxels are boxes), GJK lower
/// bounds for cylinders and convex meshes (within ~1e-7 m of exact), and per triangle for
/// non-convex meshes (see shapeDistance). Negative distances are lower bounds of the penetration
/// depth. Obstacle octrees are converted into boxes (occupied leaves, and unknown cubes inside
/// the tree's bounds unless UnknownSpace::kFreeLessConservative) when added: the world does not
/// use FCL's octree distance, whose box-vs-octree results and nearest-point order are wrong in
/// FCL 0.7.
///
/// Queries take the robot model, its forward kinematics and the attached objects; pass
/// `attached == nullptr` to use the world's own attached objects (attachedObjects()).
class CollisionWorld {
 public:
  CollisionWorld();
  ~CollisionWorld();
  CollisionWorld(CollisionWorld&&) noexcept;
  CollisionWorld& operator=(CollisionWorld&&) noexcept;
  CollisionWorld(const CollisionWorld&) = delete;
  CollisionWorld& operator=(const CollisionWorld&) = delete;

  // ---- configuration ---------------------------------------------------------------------------
  /// Adds a static object and returns its id.
  /// @throws InvalidArgumentError for an empty or duplicate name or a non-finite pose,
  /// ModelError for a degenerate shape (size <= 0, mesh without triangles).
  int addObject(const std::string& name, const Shape& shape,
                const Eigen::Isometry3d& world_T_object, ObjectRole role = ObjectRole::kObstacle);
  /// Adds an obstacle octree (snapshotted now: later changes to the tree need updateOctree).
  /// Occupied leaves (isNodeOccupied) are obstacle boxes; with UnknownSpace::kObstacle, every
  /// cube without a node inside the tree's metric bounds is one too.
  /// @throws InvalidArgumentError for an empty or duplicate name, a null tree, a non-finite pose
  /// or a role of kAttached.
  int addOctree(const std::string& name, std::shared_ptr<const octomap::OcTree> tree,
                const OctreeOptions& options = {},
                const Eigen::Isometry3d& world_T_octree = Eigen::Isometry3d::Identity(),
                ObjectRole role = ObjectRole::kObstacle);
  /// Replaces the tree of octree `id` (same options and pose).
  /// @throws UnknownNameError for an unknown id, InvalidArgumentError for a null tree.
  void updateOctree(int id, std::shared_ptr<const octomap::OcTree> tree);
  /// Removes object or octree `id`. @throws UnknownNameError for an unknown id.
  void remove(int id);
  /// Moves a (not attached) object. @throws UnknownNameError, InvalidArgumentError.
  void setPose(int id, const Eigen::Isometry3d& world_T_object);

  // ---- roles (run time, not real time) --------------------------------------------------------
  /// Sets the role of an object or octree to kObstacle or kGraspTarget (an attached object is
  /// detached where it was last placed).
  /// @throws UnknownNameError for an unknown id, InvalidArgumentError for kAttached (use
  /// attachToLink).
  void setRole(int id, ObjectRole role);
  /// Attaches object `id` to link `link` at `link_T_object`; it then moves with the link and
  /// counts as robot, with Minkowski padding `padding` [m].
  /// @throws UnknownNameError for an unknown id, InvalidArgumentError for an octree, a negative
  /// link index or a non-finite pose.
  void attachToLink(int id, int link, const Eigen::Isometry3d& link_T_object,
                    double padding = 0.0);
  /// Attaches object `id` to the link named `link` of `model`, where it is now relative to the
  /// link in the configuration of `data` (a grasp).
  /// @throws UnknownNameError for an unknown id or link name, InvalidArgumentError otherwise.
  void attachAtCurrentPose(int id, const RobotModel& model, const KinematicsData& data,
                           std::string_view link, double padding = 0.0);
  /// Detaches object `id`, placing it at `world_T_object` with role `role` (kObstacle or
  /// kGraspTarget). @throws UnknownNameError, InvalidArgumentError.
  void detach(int id, const Eigen::Isometry3d& world_T_object,
              ObjectRole role = ObjectRole::kObstacle);
  /// Detaches object `id` where its link carries it in the configuration of `data` (a release).
  void detachAtCurrentPose(int id, const KinematicsData& data,
                           ObjectRole role = ObjectRole::kObstacle);

  // ---- inspection -----------------------------------------------------------------------------
  /// Id of an object or octree by name, or -1.
  int findId(std::string_view name) const noexcept;
  /// Id by name. @throws UnknownNameError naming the object.
  int id(std::string_view name) const;
  bool isOctree(int id) const noexcept;
  bool contains(int id) const noexcept;
  /// @throws UnknownNameError for an unknown id or an octree id.
  const WorldObject& object(int id) const;
  /// @throws UnknownNameError for an unknown id or an object id.
  const WorldOctree& octree(int id) const;
  /// Role of an object or octree. @throws UnknownNameError.
  ObjectRole role(int id) const;
  /// Ids of all objects and octrees, ascending.
  std::vector<int> ids() const;
  /// The objects attached to links, as passed with a configuration. Its version changes with
  /// every attach and detach.
  const AttachedObjects& attachedObjects() const noexcept;

  // ---- queries (real time) --------------------------------------------------------------------
  /// Scratch space sized for `model` (with room for a few attached objects).
  CollisionData makeData(const RobotModel& model) const;

  /// Collision of the padded robot (links and attached objects) with every obstacle: contacts
  /// where the padded signed distance is <= 0.
  /// @return kInvalidInput if `data` is not sized for `model`, kSuccess otherwise.
  Status checkCollision(const RobotModel& model, const KinematicsData& data,
                        const AttachedObjects* attached, const CollisionRequest& request,
                        CollisionResult& result, CollisionData& scratch) const noexcept;

  /// Self-collision of the padded robot: every pair of robot shapes on links that `acm` does not
  /// allow (attached objects included; see AllowedCollisionMatrix).
  /// @return kInvalidInput if `acm` is not for a model with model.numLinks() links.
  Status checkSelfCollision(const RobotModel& model, const KinematicsData& data,
                            const AttachedObjects* attached, const AllowedCollisionMatrix& acm,
                            const CollisionRequest& request, CollisionResult& result,
                            CollisionData& scratch) const noexcept;

  /// Minimum padded distance of every link (its shapes and the attached objects it carries) to
  /// the obstacles, with nearest points, and the platform / manipulator / overall minima.
  Status computeDistance(const RobotModel& model, const KinematicsData& data,
                         const AttachedObjects* attached, const DistanceRequest& request,
                         RobotDistanceResult& result, CollisionData& scratch) const noexcept;

  /// As computeDistance, but against the single object or octree `id` whatever its role (e.g.
  /// the gripper's distance to a grasp target).
  /// @return kInvalidInput for an unknown id or an attached object.
  Status computeObjectDistance(const RobotModel& model, const KinematicsData& data,
                               const AttachedObjects* attached, int id,
                               const DistanceRequest& request, RobotDistanceResult& result,
                               CollisionData& scratch) const noexcept;

  /// Minimum padded distance of every link to the other robot links and attached objects that
  /// `acm` does not allow it to touch (source kRobot, index = the other link).
  Status computeSelfDistance(const RobotModel& model, const KinematicsData& data,
                             const AttachedObjects* attached, const AllowedCollisionMatrix& acm,
                             const DistanceRequest& request, RobotDistanceResult& result,
                             CollisionData& scratch) const noexcept;

  /// Padded distance of every pair of robot shapes that `acm` does not allow to touch, in a
  /// fixed order (by shape index: link shapes in link order, then attached objects) that depends
  /// only on the model, the attached set and `acm`. Pairs whose bounding boxes are at least
  /// `max_distance` [m] apart get a box-distance lower bound (>= max_distance) instead of the
  /// exact value.
  /// `out` is reused (no allocation once it has held as many pairs).
  Status computeSelfPairDistances(const RobotModel& model, const KinematicsData& data,
                                  const AttachedObjects* attached,
                                  const AllowedCollisionMatrix& acm, double max_distance,
                                  std::vector<ShapePairDistance>& out,
                                  CollisionData& scratch) const noexcept;
  /// As above with one maximum distance per pair [m], in the order of the pairs (learn it from
  /// a first call: it is fixed for a model, attached set and matrix).
  /// @return kInvalidInput if `max_distance` does not have one entry per pair.
  Status computeSelfPairDistances(const RobotModel& model, const KinematicsData& data,
                                  const AttachedObjects* attached,
                                  const AllowedCollisionMatrix& acm,
                                  const std::vector<double>& max_distance,
                                  std::vector<ShapePairDistance>& out,
                                  CollisionData& scratch) const noexcept;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace safemanip
