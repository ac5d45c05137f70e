#include "safemanip/collision/collision_world.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "fcl_conversions.hpp"
#include "safemanip/core/error.hpp"
#include "shape_distance.hpp"

namespace safemanip {

using detail::Aabb;
using detail::Bvh;
using detail::PairDistance;
using detail::Prim;
using detail::PrimKind;
using Eigen::Isometry3d;
using Eigen::Vector3d;

const char* toString(ObjectRole role) noexcept {
  switch (role) {
    case ObjectRole::kObstacle: return "obstacle";
    case ObjectRole::kGraspTarget: return "grasp target";
    case ObjectRole::kAttached: return "attached";
  }
  return "unknown";
}

namespace {

bool isRigid(const Isometry3d& pose) {
  if (!pose.matrix().allFinite()) return false;
  const Eigen::Matrix3d R = pose.linear();
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6 &&
         R.determinant() > 0.0;
}

void checkPose(const Isometry3d& pose, const std::string& what) {
  SAFEMANIP_CHECK(isRigid(pose), InvalidArgumentError, what,
                  ": pose must be finite and rigid (orthonormal rotation), got\n", pose.matrix());
}

// Prune rule for the per-link minimum: nodes whose lower bound cannot beat `cur`; while the link
// penetrates (cur <= 0), overlapping nodes are still visited in search of a deeper contact.
inline bool pruneDistance(double lb, double cur) { return cur > 0.0 ? lb >= cur : lb > 0.0; }

Status shapeToPrim(const Shape& shape, const Isometry3d& pose, double padding, Prim& prim) {
  if (shape.type == ShapeType::kMesh && shape.mesh == nullptr) return Status::kInvalidInput;
  detail::makePrim(shape, pose, padding, prim);
  return Status::kSuccess;
}

}  // namespace

Status shapeDistance(const Shape& a, const Isometry3d& world_T_a, double padding_a,
                     const Shape& b, const Isometry3d& world_T_b, double padding_b,
                     ShapeDistance& out) noexcept {
  Prim pa, pb;
  if (shapeToPrim(a, world_T_a, padding_a, pa) != Status::kSuccess ||
      shapeToPrim(b, world_T_b, padding_b, pb) != Status::kSuccess) {
    return Status::kInvalidInput;
  }
  std::shared_ptr<fcl::CollisionGeometryd> ga, gb;
  detail::MeshBvh ma, mb;
  try {
    if (pa.kind == PrimKind::kConvex) ga = detail::toFclGeometry(a);
    if (pb.kind == PrimKind::kConvex) gb = detail::toFclGeometry(b);
    if (pa.kind == PrimKind::kMesh) ma.build(*a.mesh);
    if (pb.kind == PrimKind::kMesh) mb.build(*b.mesh);
  } catch (...) {
    return Status::kInvalidInput;
  }
  pa.fcl_geometry = ga.get();
  pb.fcl_geometry = gb.get();
  if (pa.kind == PrimKind::kMesh) {
    pa.mesh_bvh = &ma;
    detail::updateAabb(pa);
  }
  if (pb.kind == PrimKind::kMesh) {
    pb.mesh_bvh = &mb;
    detail::updateAabb(pb);
  }
  PairDistance d;
  detail::primDistance(pa, pb, d);
  out.distance = d.distance;
  out.point_a = d.point_a;
  out.point_b = d.point_b;
  out.normal = d.normal;
  return Status::kSuccess;
}

// ---- CollisionData ---------------------------------------------------------------------------------

struct CollisionData::Impl {
  std::vector<Prim> prims;  // robot prims in the world frame, one per placed shape
  // Prepared mesh geometry per placed shape: FCL geometry of convex meshes (penetration
  // fallback), triangle BVHs of non-convex ones. Rebuilt when the mesh changes (warm-up).
  struct MeshEntry {
    const Mesh* mesh = nullptr;
    std::shared_ptr<fcl::CollisionGeometryd> geometry;
    std::unique_ptr<detail::MeshBvh> bvh;
  };
  std::vector<MeshEntry> meshes;
};

CollisionData::CollisionData() : impl_(std::make_unique<Impl>()) {}
CollisionData::~CollisionData() = default;
CollisionData::CollisionData(CollisionData&&) noexcept = default;
CollisionData& CollisionData::operator=(CollisionData&&) noexcept = default;

namespace {

// Whether robot shapes i and j may touch.
bool pairAllowed(const PlacedShape& a, const PlacedShape& b, const AttachedObjects& att,
                 const AllowedCollisionMatrix& acm) {
  if (a.attached < 0 && b.attached < 0) return acm.allowed(a.link, b.link);
  if (a.attached >= 0 && b.attached >= 0) return a.link == b.link;
  const PlacedShape& obj = a.attached >= 0 ? a : b;
  const PlacedShape& lnk = a.attached >= 0 ? b : a;
  if (obj.link == lnk.link) return true;
  return acm.attachedAllowed(att.objects()[static_cast<std::size_t>(obj.attached)].name, lnk.link);
}

}  // namespace

// ---- CollisionWorld::Impl ----------------------------------------------------------------------

struct CollisionWorld::Impl {
  // Up to this many objects are searched by a linear scan instead of the object tree.
  static constexpr std::size_t kLinearObjects = 32;

  struct ObjectSlot {
    WorldObject info;
    Prim prim;  // world frame, unpadded
    std::shared_ptr<fcl::CollisionGeometryd> fcl;  // convex meshes (penetration fallback)
    detail::MeshBvh mesh_bvh;                      // non-convex meshes
  };
  struct OctreeSlot {
    WorldOctree info;
    std::vector<Aabb> boxes;  // octree frame
    Bvh bvh;
    Isometry3d octree_T_world = Isometry3d::Identity();
    bool identity = true;
  };
  struct Entry {
    bool octree = false;
    int slot = -1;  // -1: removed
  };

  std::vector<Entry> entries;  // by id
  std::vector<std::unique_ptr<ObjectSlot>> objects;
  std::vector<std::unique_ptr<OctreeSlot>> octrees;
  Bvh object_bvh;
  std::vector<int> object_bvh_slots;  // BVH item -> object slot
  AttachedObjects attached;

  const Entry* entry(int id) const {
    if (id < 0 || id >= static_cast<int>(entries.size())) return nullptr;
    const Entry& e = entries[static_cast<std::size_t>(id)];
    return e.slot < 0 ? nullptr : &e;
  }
  ObjectSlot* objectSlot(int id) const {
    const Entry* e = entry(id);
    if (e == nullptr || e->octree) return nullptr;
    return objects[static_cast<std::size_t>(e->slot)].get();
  }
  OctreeSlot* octreeSlot(int id) const {
    const Entry* e = entry(id);
    if (e == nullptr || !e->octree) return nullptr;
    return octrees[static_cast<std::size_t>(e->slot)].get();
  }
  ObjectSlot& requireObject(int id, const char* what) const {
    ObjectSlot* s = objectSlot(id);
    SAFEMANIP_CHECK(s != nullptr, UnknownNameError, what, ": no world object with id ", id,
                    (entry(id) != nullptr ? " (it is an octree)" : ""));
    return *s;
  }
  bool nameTaken(const std::string& name) const {
    for (const auto& o : objects) {
      if (o && o->info.name == name) return true;
    }
    for (const auto& o : octrees) {
      if (o && o->info.name == name) return true;
    }
    return false;
  }

  void rebuildObjectBvh() {
    std::vector<Aabb> boxes;
    object_bvh_slots.clear();
    for (std::size_t i = 0; i < objects.size(); ++i) {
      if (!objects[i]) continue;
      boxes.push_back(objects[i]->prim.aabb);
      object_bvh_slots.push_back(static_cast<int>(i));
    }
    object_bvh.build(boxes, 1);  // one object per leaf: objects are visited nearest-first
  }

  void rebuildAttached() {
    AttachedObjects next;
    for (const auto& o : objects) {
      if (!o || o->info.role != ObjectRole::kAttached) continue;
      AttachedObject a;
      a.name = o->info.name;
      a.link = o->info.link;
      a.link_T_object = o->info.link_T_object;
      a.shape = o->info.shape;
      a.padding = o->info.padding;
      next.attach(std::move(a));
    }
    // Replace contents through the public operations so that the version keeps growing.
    std::vector<std::string> old_names;
    for (const AttachedObject& a : attached.objects()) old_names.push_back(a.name);
    for (const std::string& n : old_names) attached.detach(n);
    for (const AttachedObject& a : next.objects()) attached.attach(a);
  }

  void updatePrim(ObjectSlot& s) {
    s.prim.fcl_geometry = s.fcl.get();
    s.prim.mesh_bvh = s.mesh_bvh.mesh != nullptr ? &s.mesh_bvh : nullptr;
    detail::makePrim(s.info.shape, s.info.world_T_object, 0.0, s.prim);
  }

  // Converts an octree into obstacle boxes (octree frame).
  static void buildOctreeBoxes(const octomap::OcTree& tree, UnknownSpace unknown,
                               std::vector<Aabb>& boxes, std::size_t& occupied,
                               std::size_t& unknown_count) {
    boxes.clear();
    occupied = unknown_count = 0;
    const octomap::OcTreeNode* root = tree.getRoot();
    if (root == nullptr) return;
    Aabb bounds;
    tree.getMetricMin(bounds.lo.x(), bounds.lo.y(), bounds.lo.z());
    tree.getMetricMax(bounds.hi.x(), bounds.hi.y(), bounds.hi.z());
    // Leaf faces lie on the voxel grid; OctoMap computes them from float coordinates, so snap
    // them back (otherwise unknown slivers of 1e-9 m appear at the bounds).
    const double res = tree.getResolution();
    bounds.lo = (bounds.lo / res).array().round() * res;
    bounds.hi = (bounds.hi / res).array().round() * res;
    const bool count_unknown = unknown != UnknownSpace::kFreeLessConservative;
    struct Item {
      const octomap::OcTreeNode* node;
      Vector3d center;
      unsigned depth;
    };
    std::vector<Item> stack;
    stack.push_back({root, Vector3d::Zero(), 0U});
    const unsigned max_depth = tree.getTreeDepth();
    while (!stack.empty()) {
      const Item it = stack.back();
      stack.pop_back();
      const double size = tree.getNodeSize(it.depth);
      if (!tree.nodeHasChildren(it.node)) {
        if (tree.isNodeOccupied(it.node)) {
          Aabb b;
          b.lo = it.center.array() - 0.5 * size;
          b.hi = it.center.array() + 0.5 * size;
          boxes.push_back(b);
          ++occupied;
        }
        continue;
      }
      if (it.depth >= max_depth) continue;
      const double q = 0.25 * size;
      for (unsigned i = 0; i < 8; ++i) {
        const Vector3d cc = it.center + Vector3d((i & 1U) ? q : -q, (i & 2U) ? q : -q,
                                                 (i & 4U) ? q : -q);
        if (tree.nodeChildExists(it.node, i)) {
          stack.push_back({tree.getNodeChild(it.node, i), cc, it.depth + 1});
        } else if (count_unknown) {
          Aabb b;
          b.lo = (cc.array() - q).max(bounds.lo.array());
          b.hi = (cc.array() + q).min(bounds.hi.array());
          if ((b.lo.array() < b.hi.array()).all()) {
            boxes.push_back(b);
            ++unknown_count;
          }
        }
      }
    }
  }

  void setOctreeTree(OctreeSlot& s, std::shared_ptr<const octomap::OcTree> tree) {
    s.info.tree = std::move(tree);
    buildOctreeBoxes(*s.info.tree, s.info.options.unknown_space, s.boxes,
                     s.info.num_occupied_boxes, s.info.num_unknown_boxes);
    s.bvh.build(s.boxes);
  }

  // ---- query helpers ---------------------------------------------------------------------------

  // Places the robot and builds its prims. Returns kInvalidInput on inconsistent input.
  static Status prepare(const RobotModel& model, const KinematicsData& data,
                        const AttachedObjects& attached, std::vector<PlacedShape>& shapes,
                        CollisionData::Impl& impl) {
    const int num_links = model.numLinks();
    if (static_cast<int>(data.world_T_link.size()) != num_links) return Status::kInvalidInput;
    for (const AttachedObject& a : attached.objects()) {
      if (a.link < 0 || a.link >= num_links) return Status::kInvalidInput;
      if (a.shape.type == ShapeType::kMesh && a.shape.mesh == nullptr) {
        return Status::kInvalidInput;
      }
    }
    placeRobotShapes(model, data, &attached, shapes);
    impl.prims.resize(shapes.size());
    if (impl.meshes.size() < shapes.size()) impl.meshes.resize(shapes.size());
    for (std::size_t i = 0; i < shapes.size(); ++i) {
      const PlacedShape& ps = shapes[i];
      if (ps.shape == nullptr || !ps.world_T_shape.matrix().allFinite() ||
          !(ps.padding >= 0.0)) {
        return Status::kInvalidInput;
      }
      if (ps.shape->type == ShapeType::kMesh && ps.shape->mesh == nullptr) {
        return Status::kInvalidInput;
      }
      Prim& p = impl.prims[i];
      p.fcl_geometry = nullptr;
      p.mesh_bvh = nullptr;
      if (ps.shape->type == ShapeType::kMesh) {
        CollisionData::Impl::MeshEntry& e = impl.meshes[i];
        const Mesh* mesh = ps.shape->mesh.get();
        if (e.mesh != mesh) {
          e.geometry.reset();
          e.bvh.reset();
          e.mesh = mesh;
          try {
            if (mesh->convex) {
              e.geometry = detail::toFclGeometry(*ps.shape);
            } else {
              e.bvh = std::make_unique<detail::MeshBvh>();
              e.bvh->build(*mesh);
            }
          } catch (...) {
            // Left unprepared: the kernels then report contact (conservative).
            e.geometry.reset();
            e.bvh.reset();
          }
        }
        p.fcl_geometry = e.geometry.get();
        p.mesh_bvh = e.bvh.get();
      }
      detail::makePrim(*ps.shape, ps.world_T_shape, ps.padding, p);
    }
    return Status::kSuccess;
  }

  // Visits the obstacles near robot prim `rp` (world frame). `cur()` returns the current bound
  // for pruning; `visit(pair, source, id)` handles one computed pair distance and returns false
  // to stop. `only_id` restricts to one object or octree whatever its role (-1: all obstacles).
  template <typename Cur, typename Prune, typename Visit>
  void forNearObstacles(const Prim& rp, bool objects_on, bool octrees_on,
                        int only_id, Cur&& cur, Prune&& prune, Visit&& visit) const {
    bool stop = false;
    const Entry* only = only_id >= 0 ? entry(only_id) : nullptr;
    if (objects_on && (only == nullptr || !only->octree)) {
      // One object: its lower bounds, then the exact distance.
      auto handle = [&](const ObjectSlot& s, double aabb_lb) {
        if (prune(aabb_lb, cur())) return true;
        if (!detail::closedFormPair(rp, s.prim) && prune(detail::primLowerBound(rp, s.prim), cur())) {
          return true;
        }
        PairDistance d;
        detail::primDistance(rp, s.prim, d);
        if (!visit(d, ObstacleSource::kWorldObject, s.info.id)) {
          stop = true;
          return false;
        }
        return true;
      };
      auto relevant = [&](const ObjectSlot& s) {
        return only != nullptr ? s.info.id == only_id : s.info.role == ObjectRole::kObstacle;
      };
      if (object_bvh_slots.size() <= kLinearObjects) {
        // Few objects: bounds of all, then nearest-first by selection (cheaper than the tree).
        struct Candidate {
          double lb;
          int slot;
        };
        Candidate c[kLinearObjects];
        std::size_t n = 0;
        for (int slot : object_bvh_slots) {
          const ObjectSlot& s = *objects[static_cast<std::size_t>(slot)];
          if (!relevant(s)) continue;
          c[n++] = {detail::aabbDistance(rp.aabb, s.prim.aabb), slot};
        }
        while (n > 0 && !stop) {
          std::size_t best = 0;
          for (std::size_t k = 1; k < n; ++k) {
            if (c[k].lb < c[best].lb) best = k;
          }
          const Candidate next = c[best];
          c[best] = c[--n];
          if (prune(next.lb, cur())) break;  // the nearest bound left: all others pruned too
          if (!handle(*objects[static_cast<std::size_t>(next.slot)], next.lb)) break;
        }
      } else {
        object_bvh.traverse(
            [&](const Aabb& box) { return detail::aabbDistance(rp.aabb, box); },
            [&](double lb) { return stop || prune(lb, cur()); },
            [&](int item) {
              const ObjectSlot& s =
                  *objects[static_cast<std::size_t>(object_bvh_slots[static_cast<std::size_t>(item)])];
              if (!relevant(s)) return true;
              return handle(s, detail::aabbDistance(rp.aabb, s.prim.aabb));
            });
      }
    }
    if (!octrees_on || stop) return;
    for (const auto& op : octrees) {
      if (!op || stop) continue;
      const OctreeSlot& s = *op;
      if (only != nullptr) {
        if (s.info.id != only_id) continue;
      } else if (s.info.role != ObjectRole::kObstacle) {
        continue;
      }
      Prim local_storage;
      const Prim* local = &rp;
      if (!s.identity) {
        detail::transformPrim(rp, s.octree_T_world, local_storage);
        local = &local_storage;
      }
      const Eigen::Matrix3d R = s.info.world_T_octree.linear();
      const Vector3d t = s.info.world_T_octree.translation();
      s.bvh.traverse(
          [&](const Aabb& box) { return detail::aabbDistance(local->aabb, box); },
          [&](double lb) { return stop || prune(lb, cur()); },
          [&](int item) {
            const Aabb& box = s.boxes[static_cast<std::size_t>(item)];
            if (prune(detail::aabbDistance(local->aabb, box), cur())) return true;
            Prim voxel;
            detail::makeAlignedBoxPrim(box.center(), 0.5 * (box.hi - box.lo), voxel);
            if (!detail::closedFormPair(*local, voxel) && prune(detail::primLowerBound(*local, voxel), cur())) {
              return true;
            }
            PairDistance d;
            detail::primDistance(*local, voxel, d);
            if (!s.identity) {
              d.point_a = R * d.point_a + t;
              d.point_b = R * d.point_b + t;
              d.normal = R * d.normal;
            }
            if (!visit(d, ObstacleSource::kOctree, s.info.id)) {
              stop = true;
              return false;
            }
            return true;
          });
    }
  }

  // Self pairs with one cap (caps == nullptr) or one cap per pair.
  Status selfPairs(const RobotModel& model, const KinematicsData& data,
                   const AttachedObjects* attached_in, const AllowedCollisionMatrix& acm,
                   double cap, const double* caps, std::size_t num_caps,
                   std::vector<ShapePairDistance>& out, CollisionData& scratch) const {
    out.clear();
    if (acm.numLinks() != model.numLinks()) return Status::kInvalidInput;
    const AttachedObjects& att = attached_in != nullptr ? *attached_in : attached;
    CollisionData::Impl& impl = *scratch.impl_;
    const Status st = prepare(model, data, att, scratch.shapes_, impl);
    if (st != Status::kSuccess) return st;
    const std::size_t n = impl.prims.size();
    std::size_t k = 0;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = i + 1; j < n; ++j) {
        const PlacedShape& a = scratch.shapes_[i];
        const PlacedShape& b = scratch.shapes_[j];
        if (a.link == b.link && a.attached < 0 && b.attached < 0) continue;
        if (pairAllowed(a, b, att, acm)) continue;
        if (caps != nullptr && k >= num_caps) {
          out.clear();
          return Status::kInvalidInput;
        }
        const double limit = caps != nullptr ? caps[k] : cap;
        ++k;
        ShapePairDistance p;
        p.link_a = a.link;
        p.attached_a = a.attached;
        p.link_b = b.link;
        p.attached_b = b.attached;
        const Prim& pa = impl.prims[i];
        const Prim& pb = impl.prims[j];
        double lb = detail::aabbDistance(pa.aabb, pb.aabb);
        if (lb < limit && !detail::closedFormPair(pa, pb)) {
          lb = std::max(lb, detail::primLowerBound(pa, pb));
        }
        if (lb >= limit && lb > 0.0) {
          p.distance = lb;
          p.exact = false;
        } else {
          PairDistance d;
          detail::primDistance(pa, pb, d);
          p.distance = d.distance;
          p.exact = true;
        }
        out.push_back(p);
      }
    }
    if (caps != nullptr && k != num_caps) {
      out.clear();
      return Status::kInvalidInput;
    }
    return Status::kSuccess;
  }

  Status distanceImpl(const RobotModel& model, const KinematicsData& data,
                      const AttachedObjects* attached_in, const DistanceRequest& request,
                      RobotDistanceResult& result, CollisionData& scratch, int only_id) const {
    const AttachedObjects& att = attached_in != nullptr ? *attached_in : attached;
    if (!(request.max_distance >= 0.0)) return Status::kInvalidInput;
    result.reset(model.numLinks());
    CollisionData::Impl& impl = *scratch.impl_;
    const Status st = prepare(model, data, att, scratch.shapes_, impl);
    if (st != Status::kSuccess) return st;
    const double cap = request.max_distance;
    for (std::size_t i = 0; i < impl.prims.size(); ++i) {
      const PlacedShape& ps = scratch.shapes_[i];
      const Prim& rp = impl.prims[i];
      LinkDistance& slot = result.links[static_cast<std::size_t>(ps.link)];
      auto cur = [&]() { return std::min(slot.distance, cap); };
      forNearObstacles(
          rp, request.include_objects, request.include_octrees, only_id, cur,
          [](double lb, double c) { return pruneDistance(lb, c); },
          [&](const PairDistance& d, ObstacleSource source, int id) {
            if (d.distance < slot.distance && d.distance <= cap) {
              slot.distance = d.distance;
              slot.point_on_robot = d.point_a;
              slot.point_on_obstacle = d.point_b;
              slot.source = source;
              slot.index = id;
              slot.attached = ps.attached;
            }
            return true;
          });
    }
    result.finalize(model);
    return Status::kSuccess;
  }
};

// ---- CollisionWorld ------------------------------------------------------------------------------

CollisionWorld::CollisionWorld() : impl_(std::make_unique<Impl>()) {}
CollisionWorld::~CollisionWorld() = default;
CollisionWorld::CollisionWorld(CollisionWorld&&) noexcept = default;
CollisionWorld& CollisionWorld::operator=(CollisionWorld&&) noexcept = default;

int CollisionWorld::addObject(const std::string& name, const Shape& shape,
                              const Isometry3d& world_T_object, ObjectRole role) {
  SAFEMANIP_CHECK(!name.empty(), InvalidArgumentError, "addObject: the object name is empty");
  SAFEMANIP_CHECK(!impl_->nameTaken(name), InvalidArgumentError, "addObject: the name '", name,
                  "' is already used by another object or octree");
  SAFEMANIP_CHECK(role != ObjectRole::kAttached, InvalidArgumentError, "addObject '", name,
                  "': add it as an obstacle or grasp target, then use attachToLink");
  checkPose(world_T_object, "addObject '" + name + "'");
  auto slot = std::make_unique<Impl::ObjectSlot>();
  try {
    if (shape.type == ShapeType::kMesh && shape.mesh != nullptr && !shape.mesh->convex) {
      slot->mesh_bvh.build(*shape.mesh);
    } else {
      slot->fcl = detail::toFclGeometry(shape);  // validates the sizes
    }
  } catch (const ModelError& e) {
    throw ModelError("addObject '" + name + "': " + e.what());
  }
  const int id = static_cast<int>(impl_->entries.size());
  slot->info.id = id;
  slot->info.name = name;
  slot->info.shape = shape;
  slot->info.world_T_object = world_T_object;
  slot->info.role = role;
  impl_->updatePrim(*slot);
  impl_->objects.push_back(std::move(slot));
  impl_->entries.push_back({false, static_cast<int>(impl_->objects.size()) - 1});
  impl_->rebuildObjectBvh();
  return id;
}

int CollisionWorld::addOctree(const std::string& name, std::shared_ptr<const octomap::OcTree> tree,
                              const OctreeOptions& options, const Isometry3d& world_T_octree,
                              ObjectRole role) {
  SAFEMANIP_CHECK(!name.empty(), InvalidArgumentError, "addOctree: the octree name is empty");
  SAFEMANIP_CHECK(!impl_->nameTaken(name), InvalidArgumentError, "addOctree: the name '", name,
                  "' is already used by another object or octree");
  SAFEMANIP_CHECK(tree != nullptr, InvalidArgumentError, "addOctree '", name, "': null tree");
  SAFEMANIP_CHECK(role != ObjectRole::kAttached, InvalidArgumentError, "addOctree '", name,
                  "': an octree cannot be attached to a link");
  checkPose(world_T_octree, "addOctree '" + name + "'");
  auto slot = std::make_unique<Impl::OctreeSlot>();
  const int id = static_cast<int>(impl_->entries.size());
  slot->info.id = id;
  slot->info.name = name;
  slot->info.world_T_octree = world_T_octree;
  slot->info.options = options;
  slot->info.role = role;
  slot->octree_T_world = world_T_octree.inverse(Eigen::Isometry);
  slot->identity = world_T_octree.matrix() == Eigen::Matrix4d::Identity();
  impl_->setOctreeTree(*slot, std::move(tree));
  impl_->octrees.push_back(std::move(slot));
  impl_->entries.push_back({true, static_cast<int>(impl_->octrees.size()) - 1});
  return id;
}

void CollisionWorld::updateOctree(int id, std::shared_ptr<const octomap::OcTree> tree) {
  Impl::OctreeSlot* s = impl_->octreeSlot(id);
  SAFEMANIP_CHECK(s != nullptr, UnknownNameError, "updateOctree: no octree with id ", id);
  SAFEMANIP_CHECK(tree != nullptr, InvalidArgumentError, "updateOctree '", s->info.name,
                  "': null tree");
  impl_->setOctreeTree(*s, std::move(tree));
}

void CollisionWorld::remove(int id) {
  const Impl::Entry* e = impl_->entry(id);
  SAFEMANIP_CHECK(e != nullptr, UnknownNameError, "remove: no object or octree with id ", id);
  Impl::Entry& entry = impl_->entries[static_cast<std::size_t>(id)];
  if (entry.octree) {
    impl_->octrees[static_cast<std::size_t>(entry.slot)].reset();
  } else {
    const bool was_attached =
        impl_->objects[static_cast<std::size_t>(entry.slot)]->info.role == ObjectRole::kAttached;
    impl_->objects[static_cast<std::size_t>(entry.slot)].reset();
    impl_->rebuildObjectBvh();
    if (was_attached) impl_->rebuildAttached();
  }
  entry.slot = -1;
}

void CollisionWorld::setPose(int id, const Isometry3d& world_T_object) {
  Impl::ObjectSlot& s = impl_->requireObject(id, "setPose");
  SAFEMANIP_CHECK(s.info.role != ObjectRole::kAttached, InvalidArgumentError, "setPose '",
                  s.info.name, "': the object is attached to a link; detach it first");
  checkPose(world_T_object, "setPose '" + s.info.name + "'");
  s.info.world_T_object = world_T_object;
  impl_->updatePrim(s);
  impl_->rebuildObjectBvh();
}

void CollisionWorld::setRole(int id, ObjectRole role) {
  const Impl::Entry* e = impl_->entry(id);
  SAFEMANIP_CHECK(e != nullptr, UnknownNameError, "setRole: no object or octree with id ", id);
  SAFEMANIP_CHECK(role != ObjectRole::kAttached, InvalidArgumentError,
                  "setRole: use attachToLink to attach object ", id);
  if (e->octree) {
    impl_->octrees[static_cast<std::size_t>(e->slot)]->info.role = role;
    return;
  }
  Impl::ObjectSlot& s = *impl_->objects[static_cast<std::size_t>(e->slot)];
  const bool was_attached = s.info.role == ObjectRole::kAttached;
  s.info.role = role;
  s.info.link = -1;
  if (was_attached) impl_->rebuildAttached();
}

void CollisionWorld::attachToLink(int id, int link, const Isometry3d& link_T_object,
                                  double padding) {
  const Impl::Entry* e = impl_->entry(id);
  SAFEMANIP_CHECK(e != nullptr, UnknownNameError, "attachToLink: no object with id ", id);
  SAFEMANIP_CHECK(!e->octree, InvalidArgumentError, "attachToLink: id ", id,
                  " is an octree, which cannot be attached");
  Impl::ObjectSlot& s = *impl_->objects[static_cast<std::size_t>(e->slot)];
  SAFEMANIP_CHECK(link >= 0, InvalidArgumentError, "attachToLink '", s.info.name,
                  "': invalid link index ", link);
  SAFEMANIP_CHECK(padding >= 0.0 && std::isfinite(padding), InvalidArgumentError,
                  "attachToLink '", s.info.name, "': padding must be finite and >= 0, got ",
                  padding);
  checkPose(link_T_object, "attachToLink '" + s.info.name + "'");
  s.info.role = ObjectRole::kAttached;
  s.info.link = link;
  s.info.link_T_object = link_T_object;
  s.info.padding = padding;
  impl_->rebuildAttached();
}

void CollisionWorld::attachAtCurrentPose(int id, const RobotModel& model,
                                         const KinematicsData& data, std::string_view link,
                                         double padding) {
  const Impl::ObjectSlot& s = impl_->requireObject(id, "attachAtCurrentPose");
  const int l = model.linkIndex(link);
  SAFEMANIP_CHECK(static_cast<int>(data.world_T_link.size()) == model.numLinks(),
                  InvalidArgumentError, "attachAtCurrentPose '", s.info.name,
                  "': kinematics data is not sized for model '", model.name(), "'");
  const Isometry3d& world_T_link = data.world_T_link[static_cast<std::size_t>(l)];
  checkPose(world_T_link, "attachAtCurrentPose '" + s.info.name + "': link pose");
  const Isometry3d world_T_object =
      s.info.role == ObjectRole::kAttached
          ? Isometry3d(data.world_T_link[static_cast<std::size_t>(s.info.link)] *
                       s.info.link_T_object)
          : s.info.world_T_object;
  attachToLink(id, l, world_T_link.inverse(Eigen::Isometry) * world_T_object, padding);
}

void CollisionWorld::detach(int id, const Isometry3d& world_T_object, ObjectRole role) {
  Impl::ObjectSlot& s = impl_->requireObject(id, "detach");
  SAFEMANIP_CHECK(s.info.role == ObjectRole::kAttached, InvalidArgumentError, "detach '",
                  s.info.name, "': the object is not attached");
  SAFEMANIP_CHECK(role != ObjectRole::kAttached, InvalidArgumentError, "detach '", s.info.name,
                  "': the new role must be obstacle or grasp target");
  checkPose(world_T_object, "detach '" + s.info.name + "'");
  s.info.role = role;
  s.info.link = -1;
  s.info.world_T_object = world_T_object;
  impl_->updatePrim(s);
  impl_->rebuildObjectBvh();
  impl_->rebuildAttached();
}

void CollisionWorld::detachAtCurrentPose(int id, const KinematicsData& data, ObjectRole role) {
  const Impl::ObjectSlot& s = impl_->requireObject(id, "detachAtCurrentPose");
  SAFEMANIP_CHECK(s.info.role == ObjectRole::kAttached, InvalidArgumentError,
                  "detachAtCurrentPose '", s.info.name, "': the object is not attached");
  SAFEMANIP_CHECK(s.info.link >= 0 && s.info.link < static_cast<int>(data.world_T_link.size()),
                  InvalidArgumentError, "detachAtCurrentPose '", s.info.name,
                  "': kinematics data has no link ", s.info.link);
  detach(id, data.world_T_link[static_cast<std::size_t>(s.info.link)] * s.info.link_T_object,
         role);
}

int CollisionWorld::findId(std::string_view name) const noexcept {
  for (const auto& o : impl_->objects) {
    if (o && o->info.name == name) return o->info.id;
  }
  for (const auto& o : impl_->octrees) {
    if (o && o->info.name == name) return o->info.id;
  }
  return -1;
}

int CollisionWorld::id(std::string_view name) const {
  const int i = findId(name);
  SAFEMANIP_CHECK(i >= 0, UnknownNameError, "no world object or octree named '", name, "'");
  return i;
}

bool CollisionWorld::isOctree(int id) const noexcept {
  const Impl::Entry* e = impl_->entry(id);
  return e != nullptr && e->octree;
}

bool CollisionWorld::contains(int id) const noexcept { return impl_->entry(id) != nullptr; }

const WorldObject& CollisionWorld::object(int id) const {
  return impl_->requireObject(id, "object").info;
}

const WorldOctree& CollisionWorld::octree(int id) const {
  const Impl::OctreeSlot* s = impl_->octreeSlot(id);
  SAFEMANIP_CHECK(s != nullptr, UnknownNameError, "octree: no octree with id ", id);
  return s->info;
}

ObjectRole CollisionWorld::role(int id) const {
  const Impl::Entry* e = impl_->entry(id);
  SAFEMANIP_CHECK(e != nullptr, UnknownNameError, "role: no object or octree with id ", id);
  return e->octree ? impl_->octrees[static_cast<std::size_t>(e->slot)]->info.role
                   : impl_->objects[static_cast<std::size_t>(e->slot)]->info.role;
}

std::vector<int> CollisionWorld::ids() const {
  std::vector<int> out;
  for (std::size_t i = 0; i < impl_->entries.size(); ++i) {
    if (impl_->entries[i].slot >= 0) out.push_back(static_cast<int>(i));
  }
  return out;
}

const AttachedObjects& CollisionWorld::attachedObjects() const noexcept {
  return impl_->attached;
}

CollisionData CollisionWorld::makeData(const RobotModel& model) const {
  CollisionData d;
  std::size_t n = 8;
  for (const LinkInfo& l : model.links()) n += l.collision.size();
  d.shapes_.reserve(n);
  d.impl_->prims.reserve(n);
  d.impl_->meshes.reserve(n);
  return d;
}

Status CollisionWorld::checkCollision(const RobotModel& model, const KinematicsData& data,
                                      const AttachedObjects* attached,
                                      const CollisionRequest& request, CollisionResult& result,
                                      CollisionData& scratch) const noexcept {
  result.clear();
  const AttachedObjects& att = attached != nullptr ? *attached : impl_->attached;
  CollisionData::Impl& impl = *scratch.impl_;
  const Status st = Impl::prepare(model, data, att, scratch.shapes_, impl);
  if (st != Status::kSuccess) return st;
  bool stop = false;
  for (std::size_t i = 0; i < impl.prims.size() && !stop; ++i) {
    const PlacedShape& ps = scratch.shapes_[i];
    impl_->forNearObstacles(
        impl.prims[i], true, true, -1, []() { return 0.0; },
        [&](double lb, double) { return stop || lb > 0.0; },
        [&](const PairDistance& d, ObstacleSource source, int id) {
          if (!(d.distance <= 0.0)) return true;
          result.collision = true;
          ++result.num_contacts;
          if (result.contacts.size() < request.max_contacts) {
            Contact c;
            c.link = ps.link;
            c.attached = ps.attached;
            c.source = source;
            c.index = id;
            c.point_on_robot = d.point_a;
            c.point_on_obstacle = d.point_b;
            c.position = 0.5 * (d.point_a + d.point_b);
            c.normal = d.normal;
            c.depth = -d.distance;
            if (c.depth < 0.0) c.depth = 0.0;
            result.contacts.push_back(c);
          }
          if (request.stop_at_first) stop = true;
          return !stop;
        });
  }
  return Status::kSuccess;
}


Status CollisionWorld::checkSelfCollision(const RobotModel& model, const KinematicsData& data,
                                          const AttachedObjects* attached,
                                          const AllowedCollisionMatrix& acm,
                                          const CollisionRequest& request,
                                          CollisionResult& result,
                                          CollisionData& scratch) const noexcept {
  result.clear();
  if (acm.numLinks() != model.numLinks()) return Status::kInvalidInput;
  const AttachedObjects& att = attached != nullptr ? *attached : impl_->attached;
  CollisionData::Impl& impl = *scratch.impl_;
  const Status st = Impl::prepare(model, data, att, scratch.shapes_, impl);
  if (st != Status::kSuccess) return st;
  const std::size_t n = impl.prims.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const PlacedShape& a = scratch.shapes_[i];
      const PlacedShape& b = scratch.shapes_[j];
      if (a.link == b.link && a.attached < 0 && b.attached < 0) continue;
      if (pairAllowed(a, b, att, acm)) continue;
      if (detail::aabbDistance(impl.prims[i].aabb, impl.prims[j].aabb) > 0.0) continue;
      PairDistance d;
      detail::primDistance(impl.prims[i], impl.prims[j], d);
      if (!(d.distance <= 0.0)) continue;
      result.collision = true;
      ++result.num_contacts;
      if (result.contacts.size() < request.max_contacts) {
        Contact c;
        c.link = a.link;
        c.attached = a.attached;
        c.source = ObstacleSource::kRobot;
        c.index = b.link;
        c.other_attached = b.attached;
        c.point_on_robot = d.point_a;
        c.point_on_obstacle = d.point_b;
        c.position = 0.5 * (d.point_a + d.point_b);
        c.normal = d.normal;
        c.depth = std::max(-d.distance, 0.0);
        result.contacts.push_back(c);
      }
      if (request.stop_at_first) return Status::kSuccess;
    }
  }
  return Status::kSuccess;
}

Status CollisionWorld::computeDistance(const RobotModel& model, const KinematicsData& data,
                                       const AttachedObjects* attached,
                                       const DistanceRequest& request, RobotDistanceResult& result,
                                       CollisionData& scratch) const noexcept {
  return impl_->distanceImpl(model, data, attached, request, result, scratch, -1);
}

Status CollisionWorld::computeObjectDistance(const RobotModel& model, const KinematicsData& data,
                                             const AttachedObjects* attached, int id,
                                             const DistanceRequest& request,
                                             RobotDistanceResult& result,
                                             CollisionData& scratch) const noexcept {
  const Impl::Entry* e = impl_->entry(id);
  if (e == nullptr) return Status::kInvalidInput;
  if (!e->octree &&
      impl_->objects[static_cast<std::size_t>(e->slot)]->info.role == ObjectRole::kAttached) {
    return Status::kInvalidInput;
  }
  DistanceRequest r = request;
  r.include_objects = r.include_octrees = true;
  return impl_->distanceImpl(model, data, attached, r, result, scratch, id);
}

Status CollisionWorld::computeSelfDistance(const RobotModel& model, const KinematicsData& data,
                                           const AttachedObjects* attached,
                                           const AllowedCollisionMatrix& acm,
                                           const DistanceRequest& request,
                                           RobotDistanceResult& result,
                                           CollisionData& scratch) const noexcept {
  if (acm.numLinks() != model.numLinks()) return Status::kInvalidInput;
  if (!(request.max_distance >= 0.0)) return Status::kInvalidInput;
  result.reset(model.numLinks());
  const AttachedObjects& att = attached != nullptr ? *attached : impl_->attached;
  CollisionData::Impl& impl = *scratch.impl_;
  const Status st = Impl::prepare(model, data, att, scratch.shapes_, impl);
  if (st != Status::kSuccess) return st;
  const double cap = request.max_distance;
  const std::size_t n = impl.prims.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const PlacedShape& a = scratch.shapes_[i];
      const PlacedShape& b = scratch.shapes_[j];
      if (a.link == b.link && a.attached < 0 && b.attached < 0) continue;
      if (pairAllowed(a, b, att, acm)) continue;
      LinkDistance& la = result.links[static_cast<std::size_t>(a.link)];
      LinkDistance& lb = result.links[static_cast<std::size_t>(b.link)];
      const double cur = std::min(std::max(la.distance, lb.distance), cap);
      if (pruneDistance(detail::aabbDistance(impl.prims[i].aabb, impl.prims[j].aabb), cur)) {
        continue;
      }
      PairDistance d;
      detail::primDistance(impl.prims[i], impl.prims[j], d);
      if (!(d.distance <= cap)) continue;
      if (d.distance < la.distance) {
        la.distance = d.distance;
        la.point_on_robot = d.point_a;
        la.point_on_obstacle = d.point_b;
        la.source = ObstacleSource::kRobot;
        la.index = b.link;
        la.attached = a.attached;
      }
      if (d.distance < lb.distance) {
        lb.distance = d.distance;
        lb.point_on_robot = d.point_b;
        lb.point_on_obstacle = d.point_a;
        lb.source = ObstacleSource::kRobot;
        lb.index = a.link;
        lb.attached = b.attached;
      }
    }
  }
  result.finalize(model);
  return Status::kSuccess;
}

Status CollisionWorld::computeSelfPairDistances(const RobotModel& model, const KinematicsData& data,
                                                const AttachedObjects* attached,
                                                const AllowedCollisionMatrix& acm,
                                                double max_distance,
                                                std::vector<ShapePairDistance>& out,
                                                CollisionData& scratch) const noexcept {
  if (!(max_distance >= 0.0)) {
    out.clear();
    return Status::kInvalidInput;
  }
  return impl_->selfPairs(model, data, attached, acm, max_distance, nullptr, 0, out, scratch);
}

Status CollisionWorld::computeSelfPairDistances(const RobotModel& model, const KinematicsData& data,
                                                const AttachedObjects* attached,
                                                const AllowedCollisionMatrix& acm,
                                                const std::vector<double>& max_distance,
                                                std::vector<ShapePairDistance>& out,
                                                CollisionData& scratch) const noexcept {
  for (double m : max_distance) {
    if (!(m >= 0.0)) {
      out.clear();
      return Status::kInvalidInput;
    }
  }
  return impl_->selfPairs(model, data, attached, acm, 0.0, max_distance.data(),
                          max_distance.size(), out, scratch);
}

}  // namespace safemanip
