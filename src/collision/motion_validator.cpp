#include "safemanip/collision/motion_validator.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "safemanip/core/error.hpp"

namespace safemanip {
namespace {

// Distances and bounds are exact up to rounding; a piece must clear its bound by this much [m].
constexpr double kSlack = 1e-9;

// (e^B - 1 - B) / B^2, accurate for small B.
double growthFactor(double B) {
  if (B < 1e-3) return 0.5 + B / 6.0 + B * B / 24.0;
  return (std::expm1(B) - B) / (B * B);
}

}  // namespace

MotionValidator::MotionValidator(const RobotModel& model, const CollisionWorld& world,
                                 AllowedCollisionMatrix acm, const MotionValidatorOptions& options)
    : model_(model), world_(world), acm_(std::move(acm)), options_(options),
      self_margin_(options.self_clearance.value_or(options.clearance)) {
  SAFEMANIP_CHECK(acm_.numLinks() == model.numLinks(), InvalidArgumentError,
                  "MotionValidator: the allowed-collision matrix has ", acm_.numLinks(),
                  " links, model '", model.name(), "' has ", model.numLinks());
  SAFEMANIP_CHECK(std::isfinite(options.clearance) && options.clearance >= 0.0,
                  InvalidArgumentError, "MotionValidator: clearance must be finite and >= 0, got ",
                  options.clearance);
  SAFEMANIP_CHECK(!options.self_clearance ||
                      (std::isfinite(*options.self_clearance) && *options.self_clearance >= 0.0),
                  InvalidArgumentError,
                  "MotionValidator: self_clearance must be finite and >= 0, got ",
                  options.self_clearance.value_or(0.0));
  SAFEMANIP_CHECK(options.max_depth >= 1 && options.max_depth <= 60, InvalidArgumentError,
                  "MotionValidator: max_depth must be in [1, 60], got ", options.max_depth);
  SAFEMANIP_CHECK(options.max_evaluations >= 2, InvalidArgumentError,
                  "MotionValidator: max_evaluations must be >= 2, got ", options.max_evaluations);
  const std::size_t nj = static_cast<std::size_t>(model.numJoints());
  const std::size_t nl = static_cast<std::size_t>(model.numLinks());
  // Deepest common ancestor of every pair of links (a link is its own ancestor).
  lca_.assign(nl * nl, 0);
  {
    std::vector<int> depth(nl, 0);
    for (std::size_t l = 0; l < nl; ++l) {
      const int p = model.links()[l].parent_link;
      depth[l] = p >= 0 ? depth[static_cast<std::size_t>(p)] + 1 : 0;
    }
    for (std::size_t a = 0; a < nl; ++a) {
      for (std::size_t b = 0; b < nl; ++b) {
        int x = static_cast<int>(a), y = static_cast<int>(b);
        while (x != y) {
          if (depth[static_cast<std::size_t>(x)] >= depth[static_cast<std::size_t>(y)]) {
            x = model.links()[static_cast<std::size_t>(x)].parent_link;
          } else {
            y = model.links()[static_cast<std::size_t>(y)].parent_link;
          }
          if (x < 0 || y < 0) break;  // separate roots cannot happen in a tree; be safe
        }
        lca_[a * nl + b] = (x >= 0 && x == y) ? x : 0;
      }
    }
  }
  sum_lin_.assign(nl, 0.0);
  sum_sq_.assign(nl, 0.0);
  sum_rot_.assign(nl, 0.0);
  joint_kind_.resize(nj);
  for (std::size_t j = 0; j < nj; ++j) {
    const JointInfo& info = model.joints()[j];
    joint_kind_[j] = info.isRotational() ? 0 : (info.planar_base ? 1 : 2);
  }
  kin_ = model.makeData();
  scratch_ = world.makeData(model);
  distance_.reset(model.numLinks());
  const Eigen::Index n = model.numJoints();
  q0_.resize(n);
  q1_.resize(n);
  dq_.resize(n);
  dq_piece_.resize(n);
  bound_a_link_.resize(nl);
  bound_b_link_.resize(nl);
  link_has_shape_.assign(nl, 0);
  // Breadth-first levels hold at most 3 kProbeWidth + 2 nodes, the depth-first rest one more per
  // level below them.
  pool_.resize(3 * kProbeWidth + static_cast<std::size_t>(options.max_depth) + 5);
  for (Node& node : pool_) {
    node.q.resize(n);
    node.r.resize(n);
    node.env.resize(static_cast<Eigen::Index>(nl));
  }
  free_.reserve(pool_.size());
  stack_.reserve(2 * kProbeWidth + static_cast<std::size_t>(options.max_depth) + 2);
  level_.reserve(2 * kProbeWidth);  // swapped with next_
  next_.reserve(2 * kProbeWidth);
}

void MotionValidator::prepareAttached(const AttachedObjects& attached) {
  // Cheap (links + attached objects): redone on every call rather than trusting the address
  // and version of a caller's set.
  const std::vector<LinkInfo>& links = model_.links();
  for (std::size_t l = 0; l < links.size(); ++l) link_has_shape_[l] = links[l].collision.empty() ? 0 : 1;
  for (const AttachedObject& o : attached.objects()) {
    if (o.link >= 0 && o.link < model_.numLinks()) link_has_shape_[static_cast<std::size_t>(o.link)] = 1;
  }
}

int MotionValidator::allocNode() noexcept {
  const int n = free_.back();
  free_.pop_back();
  pool_[static_cast<std::size_t>(n)].refs = 0;
  pool_[static_cast<std::size_t>(n)].invalid = false;
  return n;
}

void MotionValidator::release(int node) noexcept {
  Node& n = pool_[static_cast<std::size_t>(node)];
  if (--n.refs <= 0) free_.push_back(node);
}

Status MotionValidator::evaluate(Node& n, const AttachedObjects& attached, double scale,
                                 MotionCheckResult& result) noexcept {
  ++result.evaluations;
  n.invalid = false;
  const double margin = options_.clearance;
  // How far distances are needed: a node of a piece that is `scale` of the segment long is an end
  // of pieces no longer than that, whose motion bounds are about `scale` times the segment's
  // (doubled for the growth of the bubble radii along the way). Beyond the cap a lower bound is
  // used, which is always sound; the cap only saves work.
  const double factor = scale >= 1.0 ? 1.05 : 2.1 * scale;
  const double cap_env = margin + factor * need_env_ + 1e-3;
  DistanceRequest request = options_.environment;
  request.max_distance = cap_env;
  if (world_.computeDistance(model_, kin_, &attached, request, distance_, scratch_) !=
      Status::kSuccess) {
    return Status::kInvalidInput;
  }
  for (std::size_t l = 0; l < link_has_shape_.size(); ++l) {
    const Eigen::Index li = static_cast<Eigen::Index>(l);
    if (!link_has_shape_[l]) {
      n.env[li] = std::numeric_limits<double>::infinity();
      continue;
    }
    double d = distance_.links[l].distance;
    if (std::isinf(d) && d > 0.0) d = cap_env;  // nothing within the cap: the cap is a lower bound
    result.min_clearance = std::min(result.min_clearance, d);
    n.env[li] = d - margin;
    if (!(n.env[li] > 0.0)) n.invalid = true;
  }
  if (options_.check_self) {
    if (use_pair_caps_) {
      for (std::size_t p = 0; p < pair_caps_.size(); ++p) {
        pair_caps_[p] = self_margin_ + factor * pair_need_[p] + 1e-3;
      }
    }
    // Until the pairs are known (the first evaluation), one cap for all: a pair moves apart at
    // most as fast as its two shapes together.
    const double cap_self = self_margin_ + 2.1 * need_env_ + 1e-3;
    const Status st = use_pair_caps_ ? world_.computeSelfPairDistances(model_, kin_, &attached, acm_,
                                                                      pair_caps_, pairs_, scratch_)
                                     : world_.computeSelfPairDistances(model_, kin_, &attached, acm_,
                                                                      cap_self, pairs_, scratch_);
    if (st != Status::kSuccess) return Status::kInvalidInput;
    if (n.self.size() != pairs_.size()) {
      // Every node at once, so that checks after the first do not allocate.
      for (Node& node : pool_) node.self.resize(pairs_.size());
    }
    if (pair_link_a_.size() != pairs_.size()) {
      pair_link_a_.resize(pairs_.size());
      pair_link_b_.resize(pairs_.size());
      bound_a_pair_.resize(pairs_.size());
      bound_b_pair_.resize(pairs_.size());
    }
    num_pairs_ = pairs_.size();
    for (std::size_t p = 0; p < pairs_.size(); ++p) {
      pair_link_a_[p] = pairs_[p].link_a;
      pair_link_b_[p] = pairs_[p].link_b;
      const double d = pairs_[p].distance;  // exact, or a lower bound beyond the cap
      result.min_clearance = std::min(result.min_clearance, d);
      n.self[p] = d - self_margin_;
      if (!(n.self[p] > 0.0)) n.invalid = true;
    }
  } else {
    num_pairs_ = 0;
  }
  return Status::kSuccess;
}

void MotionValidator::bounds(const Eigen::VectorXd& r, const Eigen::VectorXd& dq,
                             std::vector<double>& link_bound,
                             std::vector<double>& pair_bound) noexcept {
  // The terms of RobotModel::motionBound, summed along the tree: for every link, over the joints
  // that move it (its support): r_j |dq_j| of rotational and |dq_j| of prismatic joints, dq_j^2 of
  // the planar-base translation (x and y add in quadrature), and |dq_j| of rotational joints (B).
  // Supports of a tree nest, so the joints that move one of two links but not both are the two
  // supports minus twice the support of their deepest common ancestor.
  const std::vector<LinkInfo>& links = model_.links();
  const std::size_t nl = links.size();
  double B = 0.0;
  for (std::size_t l = 0; l < nl; ++l) {
    const int parent = links[l].parent_link;
    double lin = 0.0, sq = 0.0, rot = 0.0;
    if (parent >= 0) {
      const std::size_t pl = static_cast<std::size_t>(parent);
      lin = sum_lin_[pl];
      sq = sum_sq_[pl];
      rot = sum_rot_[pl];
    }
    const int j = links[l].parent_joint;
    if (j >= 0) {
      const Eigen::Index jj = j;
      const double d = std::abs(dq[jj]);
      switch (joint_kind_[static_cast<std::size_t>(j)]) {
        case 0:
          lin += r[jj] * d;
          rot += d;
          B += d;
          break;
        case 1:
          sq += d * d;
          break;
        default:
          lin += d;
          break;
      }
    }
    sum_lin_[l] = lin;
    sum_sq_[l] = sq;
    sum_rot_[l] = rot;
  }
  // The whole robot's bound A (= motionBound(r, dq)) over every joint.
  double all_lin = 0.0, all_sq = 0.0;
  for (std::size_t jx = 0; jx < joint_kind_.size(); ++jx) {
    const Eigen::Index jj = static_cast<Eigen::Index>(jx);
    const double d = std::abs(dq[jj]);
    if (joint_kind_[jx] == 0) {
      all_lin += r[jj] * d;
    } else if (joint_kind_[jx] == 1) {
      all_sq += d * d;
    } else {
      all_lin += d;
    }
  }
  const double A = all_lin + std::sqrt(all_sq);
  const double growth = A * growthFactor(B);
  for (std::size_t l = 0; l < link_bound.size(); ++l) {
    link_bound[l] = link_has_shape_[l]
                        ? sum_lin_[l] + std::sqrt(sum_sq_[l]) + sum_rot_[l] * growth
                        : 0.0;
  }
  for (std::size_t p = 0; p < num_pairs_; ++p) {
    const std::size_t a = static_cast<std::size_t>(pair_link_a_[p]);
    const std::size_t b = static_cast<std::size_t>(pair_link_b_[p]);
    const std::size_t c = static_cast<std::size_t>(lca_[a * nl + b]);
    const double lin = std::max(0.0, sum_lin_[a] + sum_lin_[b] - 2.0 * sum_lin_[c]);
    const double sq = std::max(0.0, sum_sq_[a] + sum_sq_[b] - 2.0 * sum_sq_[c]);
    const double rot = std::max(0.0, sum_rot_[a] + sum_rot_[b] - 2.0 * sum_rot_[c]);
    pair_bound[p] = lin + std::sqrt(sq) + rot * growth;
  }
}

bool MotionValidator::certified(const Node& a, const Node& b) noexcept {
  dq_piece_ = (b.t - a.t) * dq_;
  bounds(a.r, dq_piece_, bound_a_link_, bound_a_pair_);
  bounds(b.r, dq_piece_, bound_b_link_, bound_b_pair_);
  for (std::size_t l = 0; l < link_has_shape_.size(); ++l) {
    if (!link_has_shape_[l]) continue;
    const Eigen::Index li = static_cast<Eigen::Index>(l);
    const double D = std::min(bound_a_link_[l], bound_b_link_[l]);
    if (!(a.env[li] + b.env[li] > D + kSlack)) return false;
  }
  for (std::size_t p = 0; p < num_pairs_; ++p) {
    const double D = std::min(bound_a_pair_[p], bound_b_pair_[p]);
    if (!(a.self[p] + b.self[p] > D + kSlack)) return false;
  }
  return true;
}

Status MotionValidator::checkMotion(const Eigen::Ref<const Eigen::VectorXd>& q0,
                                    const Eigen::Ref<const Eigen::VectorXd>& q1,
                                    const AttachedObjects* attached,
                                    MotionCheckResult& result) noexcept {
  result = MotionCheckResult{};
  if (model_.checkConfiguration(q0) != Status::kSuccess ||
      model_.checkConfiguration(q1) != Status::kSuccess) {
    return Status::kInvalidInput;
  }
  const AttachedObjects& att = attached != nullptr ? *attached : world_.attachedObjects();
  for (const AttachedObject& o : att.objects()) {
    if (o.link < 0 || o.link >= model_.numLinks()) return Status::kInvalidInput;
  }
  prepareAttached(att);
  if (options_.check_limits) {
    if (!model_.withinLimits(q0)) {
      result.invalid_at = 0.0;
      return Status::kSuccess;
    }
    if (!model_.withinLimits(q1)) {
      result.invalid_at = 1.0;
      return Status::kSuccess;
    }
  }
  q0_ = q0;
  q1_ = q1;
  model_.difference(q0_, q1_, dq_);

  free_.clear();
  for (int i = static_cast<int>(pool_.size()) - 1; i >= 0; --i) free_.push_back(i);
  stack_.clear();

  // Kinematics and bubble radii of both ends first: they fix how far the distance queries need
  // to look.
  auto kinematics = [&](Node& n) {
    model_.interpolate(q0_, q1_, n.t, n.q);
    if (n.t == 0.0) n.q = q0_;
    if (n.t == 1.0) n.q = q1_;
    if (model_.forwardKinematics(n.q, kin_) != Status::kSuccess) return false;
    return model_.bubbleRadii(kin_, &att, n.r) == Status::kSuccess;
  };
  const int ia = allocNode();
  const int ib = allocNode();
  Node& na = pool_[static_cast<std::size_t>(ia)];
  Node& nb = pool_[static_cast<std::size_t>(ib)];
  na.t = 0.0;
  nb.t = 1.0;
  if (!kinematics(na) || !kinematics(nb)) return Status::kInvalidInput;
  // The self pairs are needed for the caps: a first evaluation learns them.
  num_pairs_ = 0;
  bounds(na.r, dq_, bound_a_link_, bound_a_pair_);
  bounds(nb.r, dq_, bound_b_link_, bound_b_pair_);
  double need_env = 0.0;
  for (std::size_t l = 0; l < bound_a_link_.size(); ++l) {
    need_env = std::max(need_env, std::min(bound_a_link_[l], bound_b_link_[l]));
  }
  // Relative motion of two shapes is at most the sum of their motions.
  need_env_ = need_env;

  // End b first (kinematics already in kin_ is b's), then a.
  use_pair_caps_ = false;
  if (evaluate(nb, att, 1.0, result) != Status::kSuccess) return Status::kInvalidInput;
  // Now the self pairs are known: each needs its distance only up to its own motion bound over
  // the segment (beyond that a box lower bound certifies as well).
  if (options_.check_self) {
    bounds(na.r, dq_, bound_a_link_, bound_a_pair_);
    bounds(nb.r, dq_, bound_b_link_, bound_b_pair_);
    pair_caps_.resize(num_pairs_);
    pair_need_.resize(num_pairs_);
    for (std::size_t p = 0; p < num_pairs_; ++p) {
      pair_need_[p] = std::min(bound_a_pair_[p], bound_b_pair_[p]);
    }
    use_pair_caps_ = true;
  }
  if (!kinematics(na)) return Status::kInvalidInput;
  if (evaluate(na, att, 1.0, result) != Status::kSuccess) return Status::kInvalidInput;
  if (na.invalid) {
    result.invalid_at = 0.0;
    return Status::kSuccess;
  }
  if (nb.invalid) {
    result.invalid_at = 1.0;
    return Status::kSuccess;
  }
  na.refs = nb.refs = 1;
  // Splits piece (a, b) at its midpoint; false when the check ends there (status in `ended`).
  auto split = [&](const Piece& piece, Piece& left, Piece& right, Status& ended) {
    if (piece.depth >= options_.max_depth || result.evaluations >= options_.max_evaluations ||
        free_.empty()) {
      ended = Status::kApproximate;
      return false;
    }
    const Node& a = pool_[static_cast<std::size_t>(piece.a)];
    const Node& b = pool_[static_cast<std::size_t>(piece.b)];
    const double ta = a.t, tb = b.t;
    const int im = allocNode();
    Node& m = pool_[static_cast<std::size_t>(im)];
    m.t = 0.5 * (ta + tb);
    if (!kinematics(m) || evaluate(m, att, 0.5 * (tb - ta), result) != Status::kSuccess) {
      ended = Status::kInvalidInput;
      return false;
    }
    if (m.invalid) {
      result.invalid_at = m.t;
      ended = Status::kSuccess;
      return false;
    }
    m.refs = 2;
    left = {piece.a, im, piece.depth + 1};
    right = {im, piece.b, piece.depth + 1};
    return true;
  };
  // The coarse levels go breadth-first: a colliding segment is refuted at the coarsest level that
  // shows the collision wherever it lies (left to right, a collision near the end would be found
  // only after everything before it had been certified). A valid segment needs the same pieces in
  // any order. Each level is ordered by t, so the certified prefix is known when a check ends.
  level_.clear();
  level_.push_back({ia, ib, 0});
  while (!level_.empty() && level_.size() <= kProbeWidth) {
    next_.clear();
    for (const Piece& piece : level_) {
      const Node& a = pool_[static_cast<std::size_t>(piece.a)];
      const Node& b = pool_[static_cast<std::size_t>(piece.b)];
      if (certified(a, b)) {
        release(piece.a);
        release(piece.b);
        continue;
      }
      Piece left, right;
      Status ended = Status::kSuccess;
      if (!split(piece, left, right, ended)) {
        result.certified_until =
            next_.empty() ? a.t : pool_[static_cast<std::size_t>(next_.front().a)].t;
        return ended;
      }
      next_.push_back(left);
      next_.push_back(right);
    }
    std::swap(level_, next_);
  }
  // The finer levels depth-first, left to right, in memory bounded by the depth: everything left
  // of the piece on top of the stack is certified.
  stack_.clear();
  for (auto it = level_.rbegin(); it != level_.rend(); ++it) stack_.push_back(*it);
  while (!stack_.empty()) {
    const Piece piece = stack_.back();
    stack_.pop_back();
    const Node& a = pool_[static_cast<std::size_t>(piece.a)];
    const Node& b = pool_[static_cast<std::size_t>(piece.b)];
    result.certified_until = a.t;
    if (certified(a, b)) {
      result.certified_until = b.t;
      release(piece.a);
      release(piece.b);
      continue;
    }
    Piece left, right;
    Status ended = Status::kSuccess;
    if (!split(piece, left, right, ended)) return ended;
    stack_.push_back(right);
    stack_.push_back(left);
  }
  result.valid = true;
  result.certified_until = 1.0;
  return Status::kSuccess;
}

Status MotionValidator::checkState(const Eigen::Ref<const Eigen::VectorXd>& q,
                                   const AttachedObjects* attached,
                                   StateCheckResult& result) noexcept {
  result = StateCheckResult{};
  if (model_.checkConfiguration(q) != Status::kSuccess) return Status::kInvalidInput;
  const AttachedObjects& att = attached != nullptr ? *attached : world_.attachedObjects();
  for (const AttachedObject& o : att.objects()) {
    if (o.link < 0 || o.link >= model_.numLinks()) return Status::kInvalidInput;
  }
  prepareAttached(att);
  result.within_limits = model_.withinLimits(q);
  if (model_.forwardKinematics(q, kin_) != Status::kSuccess) return Status::kInvalidInput;
  DistanceRequest request = options_.environment;
  if (world_.computeDistance(model_, kin_, &att, request, distance_, scratch_) !=
      Status::kSuccess) {
    return Status::kInvalidInput;
  }
  result.environment_clearance = distance_.minimum.distance;
  if (options_.check_self) {
    if (world_.computeSelfPairDistances(model_, kin_, &att, acm_,
                                        std::numeric_limits<double>::infinity(), pairs_,
                                        scratch_) != Status::kSuccess) {
      return Status::kInvalidInput;
    }
    for (const ShapePairDistance& p : pairs_) {
      result.self_clearance = std::min(result.self_clearance, p.distance);
    }
  }
  result.valid = (!options_.check_limits || result.within_limits) &&
                 result.environment_clearance > options_.clearance &&
                 result.self_clearance > self_margin_;
  return Status::kSuccess;
}

}  // namespace safemanip
