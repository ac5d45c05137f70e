#include "safemanip/collision/point_classifier.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "local_shape.hpp"
#include "safemanip/core/error.hpp"
#include "safemanip/core/robot_geometry.hpp"

namespace safemanip {

const char* toString(PointLabel label) noexcept {
  switch (label) {
    case PointLabel::kOther:
      return "other";
    case PointLabel::kRobotLink:
      return "robot link";
    case PointLabel::kAttachedObject:
      return "attached object";
    case PointLabel::kGraspTarget:
      return "grasp target";
  }
  return "invalid";
}

namespace {

// A placed shape ready for point tests.
struct PlacedTest {
  detail::LocalShape local;
  Eigen::Isometry3d shape_T_world = Eigen::Isometry3d::Identity();
  Eigen::Vector3f center = Eigen::Vector3f::Zero();  // bounding sphere, world frame
  float radius2 = 0.0f;
  int link = -1;
};

// A group of shapes with one bounding sphere (the shapes of one link).
struct Group {
  Eigen::Vector3f center = Eigen::Vector3f::Zero();
  float radius2 = -1.0f;
  int begin = 0, end = 0;  // range in the test array
};

bool validShape(const Shape& s) {
  switch (s.type) {
    case ShapeType::kSphere:
      return std::isfinite(s.radius) && s.radius > 0.0;
    case ShapeType::kBox:
      return s.box_size.allFinite() && (s.box_size.array() > 0.0).all();
    case ShapeType::kCylinder:
    case ShapeType::kCapsule:
      return std::isfinite(s.radius) && s.radius > 0.0 && std::isfinite(s.length) &&
             s.length >= 0.0 && (s.type == ShapeType::kCapsule || s.length > 0.0);
    case ShapeType::kMesh:
      return s.mesh && !s.mesh->vertices.empty();
  }
  return false;
}

}  // namespace

struct RobotPointClassifier::Impl {
  PointClassifierOptions options;
  std::vector<std::vector<const detail::ConvexPolytope*>> link_polys;
  std::vector<std::unique_ptr<detail::ConvexPolytope>> polys;
  // Kept alive here, so that an address is never reused for another mesh.
  std::vector<std::pair<std::shared_ptr<const Mesh>, std::unique_ptr<detail::ConvexPolytope>>>
      attached_polys;

  std::vector<PlacedShape> placed;
  std::vector<PlacedTest> link_tests;  // link shapes, grouped by link
  std::vector<Group> link_groups;
  std::vector<PlacedTest> attached_tests;  // attached objects
  Eigen::Vector3f robot_lo = Eigen::Vector3f::Zero(), robot_hi = Eigen::Vector3f::Zero();
  bool robot_valid = false;

  std::vector<GraspTarget> targets;  // keeps the shapes (and meshes) alive
  std::vector<std::unique_ptr<detail::ConvexPolytope>> target_polys;
  std::vector<PlacedTest> target_tests;

  const detail::ConvexPolytope* attachedPoly(const Mesh* mesh) const noexcept {
    for (const auto& e : attached_polys) {
      if (e.first.get() == mesh) return e.second.get();
    }
    return nullptr;
  }

  // Local shape and inverse pose of a shape; unprepared meshes become their vertex bounding box.
  static void makeTest(const Shape& shape, const Eigen::Isometry3d& world_T_shape, double padding,
                       const detail::ConvexPolytope* poly, PlacedTest& t) noexcept {
    Eigen::Isometry3d pose = world_T_shape;
    if (shape.type == ShapeType::kMesh && poly == nullptr) {
      Eigen::Vector3d lo = shape.mesh->vertices.front(), hi = lo;
      for (const Eigen::Vector3d& p : shape.mesh->vertices) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      Shape box;
      box.type = ShapeType::kBox;
      box.box_size = (hi - lo).cwiseMax(Eigen::Vector3d::Constant(1e-9));
      t.local = detail::makeLocalShape(box, padding, nullptr);
      pose = world_T_shape * Eigen::Translation3d(0.5 * (lo + hi));
    } else {
      t.local =
          detail::makeLocalShape(shape, padding, shape.type == ShapeType::kMesh ? poly : nullptr);
    }
    t.shape_T_world = pose.inverse();
    const Eigen::Vector3d c = 0.5 * (t.local.lo + t.local.hi);
    const double r =
        std::min(0.5 * (t.local.hi - t.local.lo).norm(), t.local.bounding_radius + c.norm());
    t.center = (pose * c).cast<float>();
    // A little slack for float rounding: the sphere only pre-selects, the exact test decides.
    const float rf = static_cast<float>(r) * 1.0001f + 1e-5f;
    t.radius2 = rf * rf;
  }

  bool inside(const PlacedTest& t, const Eigen::Vector3f& pf,
              const Eigen::Vector3d& pd) const noexcept {
    if ((pf - t.center).squaredNorm() > t.radius2) return false;
    return detail::containsPadded(t.local, t.shape_T_world * pd);
  }
};

RobotPointClassifier::RobotPointClassifier(const RobotModel& model,
                                           const PointClassifierOptions& options)
    : model_(&model), impl_(std::make_unique<Impl>()) {
  SAFEMANIP_CHECK(std::isfinite(options.extra_padding) && options.extra_padding >= 0.0,
                  InvalidArgumentError,
                  "RobotPointClassifier: extra_padding must be finite and >= 0, got ",
                  options.extra_padding, " m");
  impl_->options = options;
  const std::vector<LinkInfo>& links = model.links();
  impl_->link_polys.resize(links.size());
  std::size_t num_shapes = 0;
  for (std::size_t l = 0; l < links.size(); ++l) {
    const std::vector<CollisionGeometry>& geoms = links[l].collision;
    impl_->link_polys[l].assign(geoms.size(), nullptr);
    num_shapes += geoms.size();
    for (std::size_t g = 0; g < geoms.size(); ++g) {
      const Shape& shape = geoms[g].shape;
      if (shape.type != ShapeType::kMesh) continue;
      SAFEMANIP_CHECK(shape.mesh && !shape.mesh->vertices.empty(), ModelError, "link '",
                      links[l].name, "' collision geometry ", g, ": mesh without vertices");
      impl_->polys.push_back(std::make_unique<detail::ConvexPolytope>(detail::convexHull(
          shape.mesh->vertices, "link '" + links[l].name + "' mesh " + shape.mesh->source)));
      impl_->link_polys[l][g] = impl_->polys.back().get();
    }
  }
  impl_->placed.reserve(num_shapes + 16);
  impl_->link_tests.reserve(num_shapes);
  impl_->link_groups.reserve(links.size());
  impl_->attached_tests.reserve(16);
}

RobotPointClassifier::~RobotPointClassifier() = default;
RobotPointClassifier::RobotPointClassifier(RobotPointClassifier&&) noexcept = default;
RobotPointClassifier& RobotPointClassifier::operator=(RobotPointClassifier&&) noexcept = default;

void RobotPointClassifier::prepare(const AttachedObjects& attached) {
  for (const AttachedObject& o : attached.objects()) {
    if (o.shape.type != ShapeType::kMesh) continue;
    SAFEMANIP_CHECK(o.shape.mesh && !o.shape.mesh->vertices.empty(), ModelError,
                    "attached object '", o.name, "': mesh without vertices");
    if (impl_->attachedPoly(o.shape.mesh.get()) != nullptr) continue;
    impl_->attached_polys.emplace_back(
        o.shape.mesh, std::make_unique<detail::ConvexPolytope>(detail::convexHull(
                          o.shape.mesh->vertices, "attached object '" + o.name + "'")));
  }
  impl_->attached_tests.reserve(attached.objects().size());
  impl_->placed.reserve(impl_->placed.capacity() + attached.objects().size());
}

Status RobotPointClassifier::setConfiguration(const KinematicsData& data,
                                              const AttachedObjects* attached) noexcept {
  Impl& im = *impl_;
  im.robot_valid = false;
  im.link_tests.clear();
  im.link_groups.clear();
  im.attached_tests.clear();
  const RobotModel& model = *model_;
  if (data.world_T_link.size() != static_cast<std::size_t>(model.numLinks())) {
    return Status::kInvalidInput;
  }
  for (const Eigen::Isometry3d& T : data.world_T_link) {
    if (!T.matrix().allFinite()) return Status::kInvalidInput;
  }
  if (attached != nullptr) {
    for (const AttachedObject& o : attached->objects()) {
      if (o.link < 0 || o.link >= model.numLinks() || !validShape(o.shape)) {
        return Status::kInvalidInput;
      }
    }
  }
  placeRobotShapes(model, data, attached, im.placed);
  const double extra = im.options.extra_padding;
  // Link shapes grouped by link (placeRobotShapes may order them in any way).
  for (int l = 0; l < model.numLinks(); ++l) {
    Group g;
    g.begin = static_cast<int>(im.link_tests.size());
    for (const PlacedShape& p : im.placed) {
      if (p.attached >= 0 || p.link != l) continue;
      PlacedTest t;
      const detail::ConvexPolytope* poly =
          p.shape->type == ShapeType::kMesh
              ? im.link_polys[static_cast<std::size_t>(l)][static_cast<std::size_t>(p.geometry)]
              : nullptr;
      Impl::makeTest(*p.shape, p.world_T_shape, p.padding + extra, poly, t);
      t.link = l;
      im.link_tests.push_back(t);
    }
    g.end = static_cast<int>(im.link_tests.size());
    if (g.end == g.begin) continue;
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
    Eigen::Vector3f hi = -lo;
    for (int i = g.begin; i < g.end; ++i) {
      const PlacedTest& t = im.link_tests[static_cast<std::size_t>(i)];
      const float r = std::sqrt(t.radius2);
      lo = lo.cwiseMin((t.center.array() - r).matrix());
      hi = hi.cwiseMax((t.center.array() + r).matrix());
    }
    g.center = 0.5f * (lo + hi);
    float r = 0.0f;
    for (int i = g.begin; i < g.end; ++i) {
      const PlacedTest& t = im.link_tests[static_cast<std::size_t>(i)];
      r = std::max(r, (t.center - g.center).norm() + std::sqrt(t.radius2));
    }
    r = r * 1.0001f + 1e-5f;
    g.radius2 = r * r;
    im.link_groups.push_back(g);
  }
  for (const PlacedShape& p : im.placed) {
    if (p.attached < 0) continue;
    PlacedTest t;
    const detail::ConvexPolytope* poly =
        p.shape->type == ShapeType::kMesh ? im.attachedPoly(p.shape->mesh.get()) : nullptr;
    Impl::makeTest(*p.shape, p.world_T_shape, p.padding + extra, poly, t);
    t.link = p.link;
    im.attached_tests.push_back(t);
  }
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = -lo;
  auto extend = [&](const Eigen::Vector3f& c, float r2) {
    const float r = std::sqrt(r2);
    lo = lo.cwiseMin((c.array() - r).matrix());
    hi = hi.cwiseMax((c.array() + r).matrix());
  };
  for (const Group& g : im.link_groups) extend(g.center, g.radius2);
  for (const PlacedTest& t : im.attached_tests) extend(t.center, t.radius2);
  im.robot_lo = lo;
  im.robot_hi = hi;
  im.robot_valid = true;
  return Status::kSuccess;
}

void RobotPointClassifier::setGraspTargets(const std::vector<GraspTarget>& targets) {
  std::vector<std::unique_ptr<detail::ConvexPolytope>> polys;
  std::vector<PlacedTest> tests;
  for (const GraspTarget& g : targets) {
    SAFEMANIP_CHECK(std::isfinite(g.padding) && g.padding >= 0.0, InvalidArgumentError,
                    "grasp target '", g.name, "': padding must be finite and >= 0, got ", g.padding,
                    " m");
    SAFEMANIP_CHECK(g.world_T_shape.matrix().allFinite(), InvalidArgumentError, "grasp target '",
                    g.name, "': pose is not finite");
    if (g.shape.type == ShapeType::kMesh) {
      SAFEMANIP_CHECK(g.shape.mesh && !g.shape.mesh->vertices.empty(), ModelError, "grasp target '",
                      g.name, "': mesh without vertices");
    } else {
      SAFEMANIP_CHECK(validShape(g.shape), InvalidArgumentError, "grasp target '", g.name,
                      "': degenerate ", toString(g.shape.type), " (radius ", g.shape.radius,
                      ", length ", g.shape.length, ", size ", g.shape.box_size.transpose(), ")");
    }
  }
  std::vector<GraspTarget> copy = targets;
  for (const GraspTarget& g : copy) {
    const detail::ConvexPolytope* poly = nullptr;
    if (g.shape.type == ShapeType::kMesh) {
      polys.push_back(std::make_unique<detail::ConvexPolytope>(
          detail::convexHull(g.shape.mesh->vertices, "grasp target '" + g.name + "'")));
      poly = polys.back().get();
    }
    PlacedTest t;
    Impl::makeTest(g.shape, g.world_T_shape, g.padding, poly, t);
    tests.push_back(t);
  }
  impl_->targets = std::move(copy);
  impl_->target_polys = std::move(polys);
  impl_->target_tests = std::move(tests);
}

void RobotPointClassifier::clearGraspTargets() noexcept { impl_->target_tests.clear(); }

bool RobotPointClassifier::robotBounds(Eigen::Vector3d& lo, Eigen::Vector3d& hi) const noexcept {
  if (!impl_->robot_valid) return false;
  lo = impl_->robot_lo.cast<double>();
  hi = impl_->robot_hi.cast<double>();
  return true;
}

PointLabel RobotPointClassifier::classifyPoint(const Eigen::Vector3d& point_world,
                                               int* link) const noexcept {
  const Impl& im = *impl_;
  if (link != nullptr) *link = -1;
  if (!point_world.allFinite()) return PointLabel::kOther;
  const Eigen::Vector3f pf = point_world.cast<float>();
  if (im.robot_valid && (pf.array() >= im.robot_lo.array()).all() &&
      (pf.array() <= im.robot_hi.array()).all()) {
    for (const Group& g : im.link_groups) {
      if ((pf - g.center).squaredNorm() > g.radius2) continue;
      for (int i = g.begin; i < g.end; ++i) {
        const PlacedTest& t = im.link_tests[static_cast<std::size_t>(i)];
        if (im.inside(t, pf, point_world)) {
          if (link != nullptr) *link = t.link;
          return PointLabel::kRobotLink;
        }
      }
    }
    for (const PlacedTest& t : im.attached_tests) {
      if (im.inside(t, pf, point_world)) {
        if (link != nullptr) *link = t.link;
        return PointLabel::kAttachedObject;
      }
    }
  }
  for (const PlacedTest& t : im.target_tests) {
    if (im.inside(t, pf, point_world)) return PointLabel::kGraspTarget;
  }
  return PointLabel::kOther;
}

Status RobotPointClassifier::classify(const std::vector<Eigen::Vector3f>& points_world,
                                      std::vector<PointLabel>& labels,
                                      std::vector<int>* links) const noexcept {
  const std::size_t n = points_world.size();
  labels.resize(n);
  if (links != nullptr) links->resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    int l = -1;
    labels[i] = classifyPoint(points_world[i].cast<double>(), links != nullptr ? &l : nullptr);
    if (links != nullptr) (*links)[i] = l;
  }
  return impl_->robot_valid ? Status::kSuccess : Status::kInvalidInput;
}

Status RobotPointClassifier::classify(const std::vector<Eigen::Vector3f>& points,
                                      const Eigen::Isometry3d& world_T_points,
                                      std::vector<PointLabel>& labels,
                                      std::vector<int>* links) const noexcept {
  const std::size_t n = points.size();
  labels.resize(n);
  if (links != nullptr) links->resize(n);
  if (!world_T_points.matrix().allFinite()) {
    std::fill(labels.begin(), labels.end(), PointLabel::kOther);
    if (links != nullptr) std::fill(links->begin(), links->end(), -1);
    return Status::kInvalidInput;
  }
  for (std::size_t i = 0; i < n; ++i) {
    int l = -1;
    labels[i] =
        classifyPoint(world_T_points * points[i].cast<double>(), links != nullptr ? &l : nullptr);
    if (links != nullptr) (*links)[i] = l;
  }
  return impl_->robot_valid ? Status::kSuccess : Status::kInvalidInput;
}

}  // namespace safemanip
