#include "safemanip/smoothing/time_parameterization.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

namespace safemanip {
namespace {

using Clock = std::chrono::steady_clock;

// Rest-to-rest trapezoidal (or triangular) profile of the normalised coordinate s in [0, 1]
// with velocity limit v and acceleration limit a.
struct Profile {
  double a = 0.0, vp = 0.0, ta = 0.0, T = 0.0;

  static Profile make(double v, double a) {
    Profile p;
    p.a = a;
    if (v * v / a >= 1.0) {  // the velocity limit is never reached: triangular
      p.ta = std::sqrt(1.0 / a);
      p.vp = a * p.ta;
      p.T = 2.0 * p.ta;
    } else {
      p.ta = v / a;
      p.vp = v;
      p.T = 1.0 / v + v / a;
    }
    return p;
  }
  // Time at which s reaches `f` in [0, 1].
  double timeAt(double f) const {
    const double s_acc = 0.5 * a * ta * ta;
    if (f <= 0.0) return 0.0;
    if (f >= 1.0) return T;
    if (f <= s_acc) return std::sqrt(2.0 * f / a);
    if (f <= 1.0 - s_acc) return ta + (f - s_acc) / vp;
    return T - std::sqrt(2.0 * (1.0 - f) / a);
  }
  // The same shape stretched in time by sigma >= 1 (limits scale by 1 / sigma, 1 / sigma^2).
  Profile stretched(double sigma) const {
    Profile p = *this;
    p.a = a / (sigma * sigma);
    p.vp = vp / sigma;
    p.ta = ta * sigma;
    p.T = T * sigma;
    return p;
  }
  // s, ds/dt, d2s/dt2 at time tau from the start.
  void eval(double tau, double& s, double& ds, double& dds) const {
    if (tau <= 0.0) {
      s = ds = dds = 0.0;
    } else if (tau >= T) {
      s = 1.0;
      ds = dds = 0.0;
    } else if (tau < ta) {
      s = 0.5 * a * tau * tau;
      ds = a * tau;
      dds = a;
    } else if (tau <= T - ta) {
      s = 0.5 * a * ta * ta + vp * (tau - ta);
      ds = vp;
      dds = 0.0;
    } else {
      const double r = T - tau;
      s = 1.0 - 0.5 * a * r * r;
      ds = a * r;
      dds = -a;
    }
  }
};

// One joint's motion over one segment: q(t) = q0 + d s(t - t0).
// A move may span several segments in which the joint keeps its direction (it then passes the
// vertices between them without stopping): `bounds` holds s at the end of each segment's part.
struct Move {
  double t0 = 0.0, q0 = 0.0, d = 0.0;
  Profile profile;
  int segment = 0;  // first segment
  std::vector<double> bounds{1.0};
  double end() const { return t0 + profile.T; }
  int lastSegment() const { return segment + static_cast<int>(bounds.size()) - 1; }
  // Segment the joint is on at normalised position s.
  int segmentAt(double s) const {
    const auto it = std::upper_bound(bounds.begin(), bounds.end() - 1, s);
    return segment + static_cast<int>(it - bounds.begin());
  }
};

// The path prepared for timing: unwrapped waypoints without repeated configurations.
struct Prepared {
  std::vector<Eigen::VectorXd> p;   // unwrapped waypoints
  std::vector<Eigen::VectorXd> d;   // segment displacements
  std::vector<Profile> common;      // synchronized profile per segment
  Eigen::VectorXd v, a;             // scaled limits
};

bool optionsValid(const TimeParameterizationOptions& o) {
  return o.velocity_scale > 0.0 && o.velocity_scale <= 1.0 && o.acceleration_scale > 0.0 &&
         o.acceleration_scale <= 1.0 && o.max_knot_spacing > 0.0 &&
         std::isfinite(o.max_knot_spacing) && o.chord_tolerance > 0.0 &&
         o.max_fallback_rounds >= 0 && o.shift_sweeps >= 0 &&
         o.blend_bisection_steps >= 0 && o.blend_bisection_steps <= 60;
}

Prepared prepare(const RobotModel& model, const Path& path,
                 const TimeParameterizationOptions& o) {
  Prepared pr;
  const int nj = model.numJoints();
  pr.v = model.velocityLimits() * o.velocity_scale;
  pr.a = model.accelerationLimits() * o.acceleration_scale;
  pr.p.push_back(path.waypoints.front());
  Eigen::VectorXd dq(nj);
  for (std::size_t i = 1; i < path.size(); ++i) {
    model.difference(path.waypoints[i - 1], path.waypoints[i], dq);
    if (dq.cwiseAbs().maxCoeff() <= 1e-12) continue;
    pr.d.push_back(dq);
    pr.p.push_back(pr.p.back() + dq);
    double vs = std::numeric_limits<double>::infinity(), as = vs;
    for (int j = 0; j < nj; ++j) {
      const double m = std::abs(dq[j]);
      if (m <= 0.0) continue;
      vs = std::min(vs, pr.v[j] / m);
      as = std::min(as, pr.a[j] / m);
    }
    pr.common.push_back(Profile::make(vs, as));
  }
  return pr;
}

// How strictly the joints are coupled at a vertex, c in [0, 1]: 0 interleaves freely, 1
// (kSync) stops all joints there together. In between, a joint may leave vertex i only when
// every joint has covered the fraction c of its move on the segment before, and every move on
// a segment next to the vertex lasts at least c times the segment's synchronized time (its own
// fastest profile stretched): both bring the curve closer to the straight segments.
constexpr double kSync = 1.0;
// Bisection of a vertex's coupling ends when its bracket is this narrow.
constexpr double kCouplingTolerance = 1.0 / 32.0;

// Per-joint moves for the given vertex couplings (level[0] and level[N] are kSync). At a
// free (0) vertex a joint that keeps its direction does not stop: its moves on both sides are one.
std::vector<std::vector<Move>> schedule(const Prepared& pr, const std::vector<double>& level,
                                        double& duration) {
  const int nj = static_cast<int>(pr.v.size());
  const std::size_t ns = pr.d.size();
  std::vector<std::vector<Move>> moves(static_cast<std::size_t>(nj));
  std::vector<double> arrive(static_cast<std::size_t>(nj), 0.0);
  // Per joint: where its part on the previous segment lies (move index or -1 at rest, the s
  // range, the start time when at rest), for the cover rule.
  struct Part {
    int move = -1;
    double s0 = 0.0, s1 = 0.0, rest_time = 0.0;
  };
  std::vector<Part> prev(static_cast<std::size_t>(nj)), cur(static_cast<std::size_t>(nj));
  // Per joint: the segment up to which its current (merged) move is already scheduled.
  std::vector<int> scheduled_until(static_cast<std::size_t>(nj), -1);
  auto partTime = [&](int j, const Part& part, double f) {
    if (part.move < 0) return part.rest_time;
    const Move& m = moves[static_cast<std::size_t>(j)][static_cast<std::size_t>(part.move)];
    return m.t0 + m.profile.timeAt(part.s0 + f * (part.s1 - part.s0));
  };
  for (std::size_t i = 0; i < ns; ++i) {
    const double reach = *std::max_element(arrive.begin(), arrive.end());
    const bool common = level[i] >= kSync && level[i + 1] >= kSync;
    double cover = 0.0;
    if (i > 0 && level[i] < kSync) {
      for (int k = 0; k < nj; ++k) {
        cover = std::max(cover, partTime(k, prev[static_cast<std::size_t>(k)], level[i]));
      }
    }
    for (int j = 0; j < nj; ++j) {
      const auto ju = static_cast<std::size_t>(j);
      const double dj = pr.d[i][j];
      auto& mj = moves[ju];
      if (scheduled_until[ju] >= static_cast<int>(i)) {
        // Inside a merged move: find this segment's part.
        const int mi = static_cast<int>(mj.size()) - 1;
        const Move& m = mj.back();
        const auto part = static_cast<std::size_t>(static_cast<int>(i) - m.segment);
        const double s0 = part == 0 ? 0.0 : m.bounds[part - 1];
        cur[ju] = Part{mi, s0, m.bounds[part], 0.0};
        arrive[ju] = m.t0 + m.profile.timeAt(m.bounds[part]);
        continue;
      }
      const double start = level[i] >= kSync ? reach : std::max(arrive[ju], cover);
      if (common) {
        arrive[ju] = reach + pr.common[i].T;
        if (dj != 0.0) {
          mj.push_back({reach, pr.p[i][j], dj, pr.common[i], static_cast<int>(i), {1.0}});
          cur[ju] = Part{static_cast<int>(mj.size()) - 1, 0.0, 1.0, 0.0};
        } else {
          cur[ju] = Part{-1, 0.0, 0.0, reach};
        }
        continue;
      }
      if (dj == 0.0) {
        arrive[ju] = start;
        cur[ju] = Part{-1, 0.0, 0.0, start};
        continue;
      }
      // Merge the following segments while the joint keeps its direction through level-0
      // vertices.
      std::size_t last = i;
      double total = dj, min_duration = 0.0;
      // Stretching comes from the coupled (not synchronized) ends; a synchronized end only
      // makes the joints wait there.
      auto segMin = [&](std::size_t k) {
        const double a = level[k] < kSync ? level[k] : 0.0;
        const double b = level[k + 1] < kSync ? level[k + 1] : 0.0;
        return std::max(a, b) * pr.common[k].T;
      };
      min_duration = segMin(i);
      while (last + 1 < ns && level[last + 1] <= 0.0 && pr.d[last + 1][j] * dj > 0.0) {
        ++last;
        total += pr.d[last][j];
        min_duration += segMin(last);
      }
      const double m = std::abs(total);
      Profile prof = Profile::make(pr.v[j] / m, pr.a[j] / m);
      if (prof.T < min_duration) prof = prof.stretched(min_duration / prof.T);
      Move mv{start, pr.p[i][j], total, prof, static_cast<int>(i), {}};
      double cum = 0.0;
      for (std::size_t k = i; k <= last; ++k) {
        cum += pr.d[k][j];
        mv.bounds.push_back(k == last ? 1.0 : cum / total);
      }
      mj.push_back(mv);
      scheduled_until[ju] = static_cast<int>(last);
      const Move& placed = mj.back();
      cur[ju] = Part{static_cast<int>(mj.size()) - 1, 0.0, placed.bounds[0], 0.0};
      arrive[ju] = placed.t0 + placed.profile.timeAt(placed.bounds[0]);
    }
    prev = cur;
  }
  duration = 0.0;
  for (const auto& mj : moves) {
    if (!mj.empty()) duration = std::max(duration, mj.back().end());
  }
  duration = std::max(duration, *std::max_element(arrive.begin(), arrive.end()));
  return moves;
}

// Position, velocity and acceleration of every joint at time t; `cursor` speeds up monotone
// queries. Also the lowest and highest segment in motion (or waited for) at t.
void evaluate(const Prepared& pr, const std::vector<std::vector<Move>>& moves, double t,
              std::vector<std::size_t>& cursor, Eigen::VectorXd& q, Eigen::VectorXd& qd,
              Eigen::VectorXd& qdd, int& seg_lo, int& seg_hi) {
  const int nj = static_cast<int>(moves.size());
  const int last_vertex = static_cast<int>(pr.d.size());
  seg_lo = std::numeric_limits<int>::max();
  seg_hi = -1;
  for (int j = 0; j < nj; ++j) {
    const auto& mj = moves[static_cast<std::size_t>(j)];
    std::size_t& c = cursor[static_cast<std::size_t>(j)];
    while (c < mj.size() && mj[c].end() <= t) ++c;
    int seg;
    if (c < mj.size() && mj[c].t0 <= t) {
      const Move& m = mj[c];
      double s, ds, dds;
      m.profile.eval(t - m.t0, s, ds, dds);
      q[j] = m.q0 + m.d * s;
      qd[j] = m.d * ds;
      qdd[j] = m.d * dds;
      seg = m.segmentAt(s);
    } else {
      // At rest at the end of the previous move (or the start).
      if (c > 0) {
        const Move& m = mj[c - 1];
        q[j] = m.q0 + m.d;
        seg = c < mj.size() ? mj[c].segment : last_vertex - 1;
        seg = std::min(seg, m.lastSegment() + 1);
      } else {
        q[j] = pr.p.front()[j];
        seg = mj.empty() ? 0 : mj.front().segment;
        seg = std::min(seg, 0);
      }
      qd[j] = 0.0;
      qdd[j] = 0.0;
    }
    seg_lo = std::min(seg_lo, seg);
    seg_hi = std::max(seg_hi, seg);
  }
}

// Knot times: every phase switch of every move, then filled so that no gap exceeds `h_max`
// and, with `chord` given, the chord deviation bound stays within tolerance.
std::vector<double> switchTimes(const std::vector<std::vector<Move>>& moves, double duration) {
  std::vector<double> t{0.0, duration};
  for (const auto& mj : moves) {
    for (const Move& m : mj) {
      t.push_back(m.t0);
      t.push_back(m.t0 + m.profile.ta);
      t.push_back(m.end() - m.profile.ta);
      t.push_back(m.end());
    }
  }
  std::sort(t.begin(), t.end());
  std::vector<double> out;
  for (double x : t) {
    if (out.empty() || x - out.back() > 1e-9) out.push_back(x);
  }
  if (out.size() > 1 && duration - out.back() < 0.0) out.back() = duration;
  return out;
}

struct Built {
  Trajectory trajectory;
  std::vector<int> seg_lo, seg_hi;  // per knot interval: segments in motion
  std::vector<char> on_path;        // per knot interval: motion on a certified segment
  double max_deviation = 0.0;
};

Built build(const RobotModel& model, const Prepared& pr, const std::vector<double>& sync,
            const TimeParameterizationOptions& o, bool bound_deviation) {
  Built b;
  double duration = 0.0;
  const auto moves = schedule(pr, sync, duration);
  const std::vector<double> base = switchTimes(moves, duration);
  const int nj = model.numJoints();
  std::vector<std::size_t> cursor(static_cast<std::size_t>(nj), 0);
  Eigen::VectorXd q(nj), qd(nj), qdd(nj), r(nj), dev(nj);
  KinematicsData kin = model.makeData();
  int lo = 0, hi = 0;
  auto push = [&](double t) {
    evaluate(pr, moves, t, cursor, q, qd, qdd, lo, hi);
    TrajectoryPoint p;
    p.time = t;
    p.position = q;
    p.velocity = qd;
    p.acceleration = qdd;
    b.trajectory.points.push_back(std::move(p));
  };
  push(0.0);
  for (std::size_t k = 1; k < base.size(); ++k) {
    const double t0 = base[k - 1], t1 = base[k];
    // Accelerations are constant inside (t0, t1): evaluate at the middle without moving the
    // cursors past t0.
    std::vector<std::size_t> probe = cursor;
    int mlo = 0, mhi = 0;
    evaluate(pr, moves, 0.5 * (t0 + t1), probe, q, qd, qdd, mlo, mhi);
    int pieces = static_cast<int>(std::ceil((t1 - t0) / o.max_knot_spacing - 1e-9));
    pieces = std::max(pieces, 1);
    double weight = 0.0;  // sum_j r_j |a_j|: deviation = weight h^2 / 8 (first order)
    if (bound_deviation) {
      const Eigen::VectorXd& q_start = b.trajectory.points.back().position;
      if (model.forwardKinematics(q_start, kin) == Status::kSuccess &&
          model.bubbleRadii(kin, nullptr, r) == Status::kSuccess) {
        weight = model.motionBound(r, qdd.cwiseAbs());
      } else {
        weight = std::numeric_limits<double>::infinity();
      }
      if (weight > 0.0 && std::isfinite(weight)) {
        const double h_tol = std::sqrt(8.0 * o.chord_tolerance / weight);
        pieces = std::max(pieces, static_cast<int>(std::ceil((t1 - t0) / h_tol - 1e-9)));
      }
    }
    const bool on_path = mlo == mhi && sync[static_cast<std::size_t>(mlo)] >= kSync &&
                         sync[static_cast<std::size_t>(mlo + 1)] >= kSync;
    const double h = (t1 - t0) / pieces;
    if (bound_deviation && std::isfinite(weight) && !on_path) {
      b.max_deviation = std::max(b.max_deviation, weight * h * h / 8.0);
    }
    for (int m = 1; m <= pieces; ++m) {
      push(m == pieces ? t1 : t0 + h * m);
      b.seg_lo.push_back(std::min(mlo, lo));
      b.seg_hi.push_back(std::max(mhi, hi));
      b.on_path.push_back(on_path ? 1 : 0);
    }
  }
  return b;
}

// ---- blended path following ---------------------------------------------------------------
//
// The trajectory follows the straight segments (sub-segments of the certified ones) with a
// common path speed and leaves them only in a parabolic blend around each interior vertex q_k:
// from P0 = q_k - beta_k u_{k-1} to P2 = q_k + beta_k u_k (unit directions u in joint space),
// every joint with constant acceleration, which is the quadratic Bezier curve with control
// points P0, q_k, P2. Its corner speed s (path speed at both ends) obeys
// s^2 |u_k[j] - u_{k-1}[j]| / (2 beta_k) <= a_j and s <= the adjacent segments' speed limits.

// One straight part: distance x0 .. x0 + D along segment `seg`, entry / exit path speeds
// u0 / u1, path limits V, A (time-optimal accelerate, cruise, decelerate).
struct StraightPart {
  int seg = 0;
  double x0 = 0.0, D = 0.0, u0 = 0.0, u1 = 0.0, V = 0.0, A = 0.0;
  double vp = 0.0, t_acc = 0.0, t_cruise = 0.0, t_dec = 0.0;

  void solve() {
    vp = std::min(V, std::sqrt(std::max(0.0, (2.0 * A * D + u0 * u0 + u1 * u1) / 2.0)));
    vp = std::max(vp, std::max(u0, u1));
    t_acc = std::max(0.0, (vp - u0) / A);
    t_dec = std::max(0.0, (vp - u1) / A);
    const double d_acc = (vp * vp - u0 * u0) / (2.0 * A), d_dec = (vp * vp - u1 * u1) / (2.0 * A);
    t_cruise = vp > 0.0 ? std::max(0.0, D - d_acc - d_dec) / vp : 0.0;
  }
  double duration() const { return t_acc + t_cruise + t_dec; }
  // Distance from x0, path speed and path acceleration at time tau from the part's start.
  void eval(double tau, double& x, double& xd, double& xdd) const {
    if (tau <= t_acc) {
      x = u0 * tau + 0.5 * A * tau * tau;
      xd = u0 + A * tau;
      xdd = A;
      return;
    }
    const double x_acc = u0 * t_acc + 0.5 * A * t_acc * t_acc;
    if (tau <= t_acc + t_cruise) {
      x = x_acc + vp * (tau - t_acc);
      xd = vp;
      xdd = 0.0;
      return;
    }
    const double r = std::min(tau - t_acc - t_cruise, t_dec);
    x = x_acc + vp * t_cruise + vp * r - 0.5 * A * r * r;
    xd = vp - A * r;
    xdd = -A;
  }
};

struct BlendGeometry {
  std::vector<double> L, V, A;     // per segment: length, path speed and acceleration limits
  std::vector<Eigen::VectorXd> u;  // per segment: unit direction
};

BlendGeometry blendGeometry(const Prepared& pr) {
  BlendGeometry g;
  for (const Eigen::VectorXd& d : pr.d) {
    const double len = d.norm();
    g.L.push_back(len);
    g.u.push_back(d / len);
    double vs = std::numeric_limits<double>::infinity(), as = vs;
    for (Eigen::Index j = 0; j < d.size(); ++j) {
      const double m = std::abs(d[j]) / len;
      if (m <= 0.0) continue;
      vs = std::min(vs, pr.v[j] / m);
      as = std::min(as, pr.a[j] / m);
    }
    g.V.push_back(vs);
    g.A.push_back(as);
  }
  return g;
}

// Largest corner speed of a blend of size beta at interior vertex k (0 for beta = 0).
double cornerSpeed(const BlendGeometry& g, const Prepared& pr, std::size_t k, double beta) {
  if (!(beta > 0.0)) return 0.0;
  double s = std::min(g.V[k - 1], g.V[k]);
  for (Eigen::Index j = 0; j < pr.a.size(); ++j) {
    const double du = std::abs(g.u[k][j] - g.u[k - 1][j]);
    if (du > 1e-12) s = std::min(s, std::sqrt(2.0 * beta * pr.a[j] / du));
  }
  return s;
}

// Corner speeds s (s[0] = s[N] = 0) and straight-part lengths D for blend sizes beta
// (beta[0] = beta[N] = 0): each corner's limit, lowered to what the straight parts between can
// reach by accelerating or braking (forward, then backward).
void cornerSpeeds(const Prepared& pr, const BlendGeometry& g, const std::vector<double>& beta,
                  std::vector<double>& s, std::vector<double>& D) {
  const std::size_t ns = pr.d.size();
  s.assign(ns + 1, 0.0);
  D.assign(ns, 0.0);
  for (std::size_t k = 1; k < ns; ++k) s[k] = cornerSpeed(g, pr, k, beta[k]);
  for (std::size_t i = 0; i < ns; ++i) D[i] = std::max(0.0, g.L[i] - beta[i] - beta[i + 1]);
  for (std::size_t i = 0; i < ns; ++i) {
    s[i + 1] = std::min(s[i + 1], std::sqrt(s[i] * s[i] + 2.0 * g.A[i] * D[i]));
  }
  for (std::size_t i = ns; i-- > 0;) {
    s[i] = std::min(s[i], std::sqrt(s[i + 1] * s[i + 1] + 2.0 * g.A[i] * D[i]));
  }
}

// Duration of the blended trajectory for blend sizes beta [s].
double blendedDuration(const Prepared& pr, const BlendGeometry& g,
                       const std::vector<double>& beta) {
  std::vector<double> s, D;
  cornerSpeeds(pr, g, beta, s, D);
  double t = 0.0;
  for (std::size_t i = 0; i < D.size(); ++i) {
    StraightPart sp;
    sp.D = D[i];
    sp.u0 = s[i];
    sp.u1 = s[i + 1];
    sp.V = g.V[i];
    sp.A = g.A[i];
    sp.solve();
    t += sp.duration();
    if (i + 1 < D.size() && beta[i + 1] > 0.0 && s[i + 1] > 0.0) t += 2.0 * beta[i + 1] / s[i + 1];
  }
  return t;
}

// The blended trajectory for blend sizes beta (beta[0] = beta[N] = 0); its duration in `duration`.
Trajectory buildBlended(const Prepared& pr, const BlendGeometry& g, const std::vector<double>& beta,
                        const TimeParameterizationOptions& o, double& duration) {
  const std::size_t ns = pr.d.size();
  std::vector<double> s, D;
  cornerSpeeds(pr, g, beta, s, D);
  Trajectory tr;
  const Eigen::Index nj = pr.v.size();
  Eigen::VectorXd q(nj), qd(nj), qdd(nj);
  double t_start = 0.0;
  auto push = [&](double t) {
    if (!tr.points.empty() && t <= tr.points.back().time + 1e-12) return;
    TrajectoryPoint p;
    p.time = t;
    p.position = q;
    p.velocity = qd;
    p.acceleration = qdd;
    tr.points.push_back(std::move(p));
  };
  // Knots at a piece's phase switches, filled to at most max_knot_spacing.
  auto sampled = [&](double T, const std::vector<double>& switches, auto&& evalAt) {
    double prev = 0.0;
    for (double sw : switches) {
      const double end = std::min(sw, T);
      if (end <= prev) continue;
      const int pieces = std::max(1, static_cast<int>(std::ceil((end - prev) / o.max_knot_spacing - 1e-9)));
      for (int m = 1; m <= pieces; ++m) {
        const double tau = m == pieces ? end : prev + (end - prev) * m / pieces;
        evalAt(tau);
        push(t_start + tau);
      }
      prev = end;
    }
  };
  q = pr.p.front();
  qd.setZero();
  qdd.setZero();
  push(0.0);
  for (std::size_t i = 0; i < ns; ++i) {
    StraightPart sp;
    sp.seg = static_cast<int>(i);
    sp.x0 = beta[i];
    sp.D = D[i];
    sp.u0 = s[i];
    sp.u1 = s[i + 1];
    sp.V = g.V[i];
    sp.A = g.A[i];
    sp.solve();
    const double T = sp.duration();
    sampled(T, {sp.t_acc, sp.t_acc + sp.t_cruise, T}, [&](double tau) {
      double x, xd, xdd;
      sp.eval(tau, x, xd, xdd);
      q = pr.p[i] + g.u[i] * (sp.x0 + x);
      qd = g.u[i] * xd;
      qdd = g.u[i] * xdd;
    });
    t_start += T;
    const std::size_t k = i + 1;
    if (k < ns && beta[k] > 0.0 && s[k] > 0.0) {
      const double tau_b = 2.0 * beta[k] / s[k];
      const Eigen::VectorXd p0 = pr.p[k] - g.u[k - 1] * beta[k];
      const Eigen::VectorXd v0 = g.u[k - 1] * s[k];
      const Eigen::VectorXd acc = (g.u[k] - g.u[k - 1]) * (s[k] / tau_b);
      sampled(tau_b, {tau_b}, [&](double tau) {
        q = p0 + v0 * tau + 0.5 * tau * tau * acc;
        qd = v0 + acc * tau;
        qdd = acc;
      });
      t_start += tau_b;
    }
  }
  // The goal exactly, at rest.
  if (!tr.points.empty()) {
    tr.points.back().position = pr.p.back();
    tr.points.back().velocity.setZero();
    tr.points.back().acceleration.setZero();
  }
  duration = tr.duration();
  return tr;
}

// Blend sizes bisected per vertex: the largest beta_k (to 2^-steps of the largest, half the
// shorter adjacent segment) whose curve's chords checkMotion certifies.
struct BlendSearch {
  std::vector<double> beta;
  int checks = 0, failed = 0;
  double max_deviation = 0.0;
};

BlendSearch searchBlends(const SmoothingContext& context, const Prepared& pr,
                         const BlendGeometry& g, const TimeParameterizationOptions& o) {
  const RobotModel& model = context.model;
  const std::size_t ns = pr.d.size();
  BlendSearch bs;
  bs.beta.assign(ns + 1, 0.0);
  const Eigen::Index nj = pr.v.size();
  KinematicsData kin = model.makeData();
  Eigen::VectorXd r(nj), rmax(nj), p0(nj), p2(nj), b2(nj), qa(nj), qb(nj);
  MotionCheckResult mr;
  for (std::size_t k = 1; k < ns; ++k) {
    // Half the shorter segment, and no more than the corner needs to be passed at the segments'
    // speed limit: a larger blend would not be faster, only farther from the segments.
    double beta_max = 0.5 * std::min(g.L[k - 1], g.L[k]);
    const double v_corner = std::min(g.V[k - 1], g.V[k]);
    double beta_needed = 0.0;
    for (Eigen::Index j = 0; j < nj; ++j) {
      beta_needed = std::max(beta_needed, v_corner * v_corner *
                                              std::abs(g.u[k][j] - g.u[k - 1][j]) / (2.0 * pr.a[j]));
    }
    if (beta_needed > 1e-9) beta_max = std::min(beta_max, beta_needed);  // else collinear
    if (!(beta_max > 0.0)) continue;
    const Eigen::VectorXd& p1 = pr.p[k];
    auto certified = [&](double beta) {
      p0 = p1 - g.u[k - 1] * beta;
      p2 = p1 + g.u[k] * beta;
      b2 = (g.u[k] - g.u[k - 1]).cwiseAbs() * (2.0 * beta);  // |B''(u)|, constant
      rmax.setZero();
      const Eigen::VectorXd* controls[3] = {&p0, &p1, &p2};
      for (const Eigen::VectorXd* c : controls) {
        if (model.forwardKinematics(*c, kin) != Status::kSuccess ||
            model.bubbleRadii(kin, context.attached, r) != Status::kSuccess) {
          return false;
        }
        rmax = rmax.cwiseMax(r);
      }
      const double w = model.motionBound(rmax, b2);  // chord deviation = w h^2 / 8
      int n = 1;
      if (w > 0.0) n = std::max(1, static_cast<int>(std::ceil(std::sqrt(w / (8.0 * o.chord_tolerance)))));
      const double h = 1.0 / n;
      bs.max_deviation = std::max(bs.max_deviation, w * h * h / 8.0);
      auto at = [&](double uu, Eigen::VectorXd& out) {
        out = (1.0 - uu) * (1.0 - uu) * p0 + 2.0 * uu * (1.0 - uu) * p1 + uu * uu * p2;
      };
      // The chords nearest the vertex first (the curve is farthest from the segments there).
      for (int m = 0; m < n; ++m) {
        const int c = m % 2 == 0 ? n / 2 + m / 2 : n / 2 - (m + 1) / 2;
        if (c < 0 || c >= n) continue;
        at(c * h, qa);
        at((c + 1) * h, qb);
        ++bs.checks;
        if (context.validator.checkMotion(qa, qb, context.attached, mr) != Status::kSuccess ||
            !mr.valid) {
          ++bs.failed;
          return false;
        }
      }
      return true;
    };
    if (certified(beta_max)) {
      bs.beta[k] = beta_max;
      continue;
    }
    double lo = 0.0, hi = beta_max;
    for (int step = 0; step < o.blend_bisection_steps; ++step) {
      const double mid = 0.5 * (lo + hi);
      if (certified(mid)) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    bs.beta[k] = lo;
  }
  // A blend whose corner speed is low (a sharp turn of a joint that is not the segments'
  // slowest) can cost more than stopping at the vertex: keep a blend only where it saves time.
  double best = blendedDuration(pr, g, bs.beta);
  for (std::size_t k = 1; k < ns; ++k) {
    if (!(bs.beta[k] > 0.0)) continue;
    const double kept = bs.beta[k];
    bs.beta[k] = 0.0;
    const double t = blendedDuration(pr, g, bs.beta);
    if (t < best) {
      best = t;
    } else {
      bs.beta[k] = kept;
    }
  }
  return bs;
}

}  // namespace

namespace {

// Synchronized time of one segment with displacement d.
double segmentTime(const Eigen::VectorXd& d, const Eigen::VectorXd& v, const Eigen::VectorXd& a) {
  double vs = std::numeric_limits<double>::infinity(), as = vs;
  for (Eigen::Index j = 0; j < d.size(); ++j) {
    const double m = std::abs(d[j]);
    if (m <= 0.0) continue;
    vs = std::min(vs, v[j] / m);
    as = std::min(as, a[j] / m);
  }
  return std::isfinite(vs) ? Profile::make(vs, as).T : 0.0;
}

}  // namespace

SmoothingReport shiftJointMotions(const SmoothingContext& context, Path& path,
                                  const JointShiftOptions& options,
                                  const TerminationCondition& termination) {
  const auto start = Clock::now();
  SmoothingReport report;
  const RobotModel& model = context.model;
  if (checkPathForm(model, path) != Status::kSuccess || !optionsValid(options.timing) ||
      options.grid < 2 || options.bisection_steps < 0 || options.max_sweeps < 0 ||
      !(options.min_relative_gain >= 0.0)) {
    report.status = Status::kInvalidInput;
    return report;
  }
  report.length_before = pathLength(model, path);
  report.length_after = report.length_before;
  if (options.verify_input) {
    const Status s = verifyPath(context, path, &report);
    if (s != Status::kSuccess) {
      report.status = s;
      report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
      return report;
    }
  }
  const int nj = model.numJoints();
  const Eigen::VectorXd v = model.velocityLimits() * options.timing.velocity_scale;
  const Eigen::VectorXd a = model.accelerationLimits() * options.timing.acceleration_scale;
  auto& w = path.waypoints;
  Eigen::VectorXd dp(nj), dn(nj), tp(nj), tn(nj), candidate(nj);
  MotionCheckResult mr;
  auto certified = [&](const Eigen::VectorXd& q0, const Eigen::VectorXd& q1) {
    ++report.motion_checks;
    return context.validator.checkMotion(q0, q1, context.attached, mr) == Status::kSuccess &&
           mr.valid;
  };
  std::vector<char> moved(w.size(), 0);
  for (int sweep = 0; sweep < options.max_sweeps; ++sweep) {
    bool changed = false;
    for (std::size_t i = 1; i + 1 < w.size(); ++i) {
      for (int j = 0; j < nj; ++j) {
        if (const Status t = termination.check(); t != Status::kSuccess) {
          report.status = t;
          report.length_after = pathLength(model, path);
          report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
          return report;
        }
        model.difference(w[i - 1], w[i], dp);
        model.difference(w[i], w[i + 1], dn);
        const double base = segmentTime(dp, v, a) + segmentTime(dn, v, a);
        // Offsets delta of q_i[j]: the neighbours' values lie at -dp[j] and +dn[j].
        const double lo = std::min({0.0, -dp[j], dn[j]}), hi = std::max({0.0, -dp[j], dn[j]});
        if (!(hi - lo > 1e-12)) continue;
        auto timeAt = [&](double delta) {
          tp = dp;
          tn = dn;
          tp[j] += delta;
          tn[j] -= delta;
          return segmentTime(tp, v, a) + segmentTime(tn, v, a);
        };
        double best = 0.0, best_time = base;
        for (int k = 0; k <= options.grid; ++k) {
          const double delta = lo + (hi - lo) * k / options.grid;
          const double t = timeAt(delta);
          if (t < best_time - 1e-12) {
            best_time = t;
            best = delta;
          }
        }
        if (base - best_time < options.min_relative_gain * base) continue;
        // The largest certified fraction of the shift (bisection towards the old value).
        double f = 1.0, f_ok = 0.0, f_bad = 1.0;
        bool found = false;
        for (int step = 0; step <= options.bisection_steps; ++step) {
          candidate = w[i];
          candidate[j] += f * best;
          model.normalize(candidate);
          if (certified(w[i - 1], candidate) && certified(candidate, w[i + 1])) {
            f_ok = f;
            found = true;
            if (step == 0) break;
          } else {
            f_bad = f;
          }
          f = 0.5 * (f_ok + f_bad);
        }
        if (!found || base - timeAt(f_ok * best) < options.min_relative_gain * base) continue;
        w[i][j] += f_ok * best;
        model.normalize(w[i]);
        if (!moved[i]) {
          moved[i] = 1;
          ++report.vertices_moved;
        }
        changed = true;
      }
    }
    if (!changed) break;
  }
  report.length_after = pathLength(model, path);
  report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return report;
}

double synchronizedDuration(const RobotModel& model, const Path& path,
                            const TimeParameterizationOptions& options) noexcept {
  if (checkPathForm(model, path) != Status::kSuccess || !optionsValid(options)) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  const Prepared pr = prepare(model, path, options);
  double t = 0.0;
  for (const Profile& p : pr.common) t += p.T;
  return t;
}

Status timeSynchronized(const RobotModel& model, const Path& path,
                        const TimeParameterizationOptions& options, Trajectory& out,
                        TimeParameterizationReport* report) {
  const auto start = Clock::now();
  TimeParameterizationReport local;
  TimeParameterizationReport& rep = report != nullptr ? *report : local;
  rep = TimeParameterizationReport{};
  if (checkPathForm(model, path) != Status::kSuccess || !optionsValid(options)) {
    rep.status = Status::kInvalidInput;
    return rep.status;
  }
  const Prepared pr = prepare(model, path, options);
  const std::vector<double> sync(pr.d.size() + 1, kSync);
  Built b = build(model, pr, sync, options, false);
  out = std::move(b.trajectory);
  rep.duration = out.duration();
  rep.knots = static_cast<int>(out.points.size());
  rep.interior_vertices = std::max(0, static_cast<int>(pr.d.size()) - 1);
  rep.synchronized_vertices = rep.interior_vertices;
  rep.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return Status::kSuccess;
}

namespace {

// The blended timing of a verified path (no input check); fills the blend fields of `rep`.
Trajectory blendedTrajectory(const SmoothingContext& context, const Path& path,
                             const TimeParameterizationOptions& options,
                             TimeParameterizationReport& rep) {
  const Prepared pr = prepare(context.model, path, options);
  const BlendGeometry g = blendGeometry(pr);
  const BlendSearch bs = searchBlends(context, pr, g, options);
  rep.motion_checks += bs.checks;
  rep.failed_chords += bs.failed;
  double duration = 0.0;
  Trajectory tr = buildBlended(pr, g, bs.beta, options, duration);
  const std::size_t ns = pr.d.size();
  rep.interior_vertices = std::max(0, static_cast<int>(ns) - 1);
  rep.blended_vertices = 0;
  for (std::size_t k = 1; k < ns; ++k) rep.blended_vertices += bs.beta[k] > 0.0 ? 1 : 0;
  rep.blended_duration = duration;
  rep.max_chord_deviation = std::max(rep.max_chord_deviation, bs.max_deviation);
  return tr;
}

// The checks both path timings start with: the path's form, the options and (if asked) every
// segment; the report's status says what failed.
Status checkTimingInput(const SmoothingContext& context, const Path& path,
                        const TimeParameterizationOptions& options,
                        TimeParameterizationReport& rep) {
  if (checkPathForm(context.model, path) != Status::kSuccess || !optionsValid(options)) {
    rep.status = Status::kInvalidInput;
    return rep.status;
  }
  if (options.verify_input) {
    SmoothingReport sr;
    const Status s = verifyPath(context, path, &sr);
    rep.motion_checks += sr.motion_checks;
    if (s != Status::kSuccess) {
      rep.status = s;
      return s;
    }
  }
  return Status::kSuccess;
}

}  // namespace

Status timeBlended(const SmoothingContext& context, const Path& path,
                   const TimeParameterizationOptions& options, Trajectory& out,
                   TimeParameterizationReport* report) {
  const auto start = Clock::now();
  TimeParameterizationReport local;
  TimeParameterizationReport& rep = report != nullptr ? *report : local;
  rep = TimeParameterizationReport{};
  const RobotModel& model = context.model;
  if (const Status s = checkTimingInput(context, path, options, rep); s != Status::kSuccess) {
    return s;
  }
  Trajectory tr = blendedTrajectory(context, path, options, rep);
  const double sync = synchronizedDuration(model, path, options);
  if (tr.duration() > sync) {
    // Not expected (a blend never slows a corner down); the synchronized timing then.
    timeSynchronized(model, path, options, tr);
    rep.blended_vertices = 0;
  }
  rep.blended = true;
  rep.shifted_synchronized = sync;
  rep.synchronized_vertices = rep.interior_vertices - rep.blended_vertices;
  out = std::move(tr);
  rep.duration = out.duration();
  rep.knots = static_cast<int>(out.points.size());
  rep.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return Status::kSuccess;
}

Status timeInterleaved(const SmoothingContext& context, const Path& path,
                       const TimeParameterizationOptions& options, Trajectory& out,
                       TimeParameterizationReport* report) {
  const auto start = Clock::now();
  TimeParameterizationReport local;
  TimeParameterizationReport& rep = report != nullptr ? *report : local;
  rep = TimeParameterizationReport{};
  const RobotModel& model = context.model;
  if (const Status s = checkTimingInput(context, path, options, rep); s != Status::kSuccess) {
    return s;
  }
  // The paper's shift of joint motion into adjacent segments (certified straight segments),
  // then the interleaving on the shifted path.
  Path shifted = path;
  if (options.shift_joint_motions) {
    JointShiftOptions so;
    so.verify_input = false;  // verified above (or by the caller)
    so.timing = options;
    so.max_sweeps = options.shift_sweeps;
    const SmoothingReport sr = shiftJointMotions(context, shifted, so);
    rep.motion_checks += sr.motion_checks;
    rep.shifted_vertices = sr.vertices_moved;
  }
  const int moved_vertices = rep.shifted_vertices;
  // The bisected interleaving of one path: the fastest verified trajectory and its couplings.
  auto interleave = [&](const Path& input, std::vector<double>& sync_out) -> Built {
    const Prepared pr = prepare(model, input, options);
    const std::size_t ns = pr.d.size();
    // Per vertex: the coupling in use and the bisection bracket (the largest coupling known to
    // fail, -1 if none, and the smallest known to pass).
    std::vector<double> sync(ns + 1, 0.0), fails(ns + 1, -1.0), passes(ns + 1, kSync);
    sync.front() = sync.back() = kSync;
    double sync_duration = 0.0;
    for (const Profile& p : pr.common) sync_duration += p.T;
    Built b, best;
    std::vector<double> best_sync;
    bool have_best = false;
    MotionCheckResult mr;
    std::vector<char> failed_at(ns + 1, 0);
    for (int round = 0; round < options.max_fallback_rounds; ++round) {
      b = build(model, pr, sync, options, true);
      // Coupling never makes it slower than stopping everywhere (that is the fallback below).
      const bool slower = b.trajectory.duration() > sync_duration;
      const auto& pts = b.trajectory.points;
      std::fill(failed_at.begin(), failed_at.end(), 0);
      bool failed = false;
      for (std::size_t k = 0; k + 1 < pts.size() && !slower; ++k) {
        if (b.on_path[k]) continue;
        ++rep.motion_checks;
        const Status s =
            context.validator.checkMotion(pts[k].position, pts[k + 1].position, context.attached, mr);
        if (s == Status::kSuccess && mr.valid) continue;
        failed = true;
        ++rep.failed_chords;
        const int lo = std::max(0, b.seg_lo[k]);
        const int hi = std::min(static_cast<int>(ns) - 1, b.seg_hi[k]);
        for (int v = lo; v <= hi + 1; ++v) failed_at[static_cast<std::size_t>(v)] = 1;
      }
      if (!failed && !slower &&
          (!have_best || b.trajectory.duration() < best.trajectory.duration())) {
        best = std::move(b);
        best_sync = sync;
        have_best = true;
      }
      if (slower) break;
      // Bisect every interior vertex's coupling between the largest failing and the smallest
      // passing value, to within kCouplingTolerance.
      bool changed = false;
      for (std::size_t v = 1; v < ns; ++v) {
        double c = sync[v];
        if (failed_at[v]) {
          fails[v] = c;
          if (passes[v] <= c) passes[v] = kSync;  // a neighbour's change made it fail again
        } else {
          passes[v] = c;
        }
        if (fails[v] < 0.0) continue;  // passes freely
        c = passes[v] - fails[v] <= kCouplingTolerance ? passes[v] : 0.5 * (fails[v] + passes[v]);
        if (c != sync[v]) {
          sync[v] = c;
          changed = true;
        }
      }
      if (!changed) break;  // verified, or failing only where every vertex is synchronized
      ++rep.fallback_rounds;
    }
    if (!have_best) {
      // Every joint stops at every vertex: the straight segments the input check certified.
      std::fill(sync.begin(), sync.end(), kSync);
      best = build(model, pr, sync, options, true);
      best_sync = sync;
    }
    sync_out = best_sync;
    return best;
  };
  std::vector<double> sync;
  Built b = interleave(path, sync);
  rep.shifted_synchronized = synchronizedDuration(model, path, options);
  if (rep.shifted_vertices > 0) {
    // The shift can also take away what the interleaving would have gained on the original
    // corners: keep the faster of both.
    std::vector<double> sync_shifted;
    const double shifted_sync_time = synchronizedDuration(model, shifted, options);
    Built bs = interleave(shifted, sync_shifted);
    if (bs.trajectory.duration() < b.trajectory.duration()) {
      b = std::move(bs);
      sync = std::move(sync_shifted);
      rep.shifted_synchronized = shifted_sync_time;
    } else {
      rep.shifted_vertices = 0;
    }
  }
  const std::size_t ns = sync.size() - 1;
  rep.per_joint_duration = b.trajectory.duration();
  rep.interior_vertices = std::max(0, static_cast<int>(ns) - 1);
  rep.max_chord_deviation = b.max_deviation;
  if (options.blend_vertices && ns > 1) {
    Trajectory blended = blendedTrajectory(context, path, options, rep);
    bool on_shifted = false;
    if (moved_vertices > 0) {
      // The shift moved the slow joints' motion between segments: blending its corners can be
      // faster still (both paths are certified).
      TimeParameterizationReport rs;
      Trajectory bs = blendedTrajectory(context, shifted, options, rs);
      rep.motion_checks += rs.motion_checks;
      rep.failed_chords += rs.failed_chords;
      if (bs.duration() < blended.duration()) {
        blended = std::move(bs);
        on_shifted = true;
        rep.blended_vertices = rs.blended_vertices;
        rep.blended_duration = rs.blended_duration;
        rep.max_chord_deviation = std::max(rep.max_chord_deviation, rs.max_chord_deviation);
      }
    }
    if (blended.duration() < b.trajectory.duration()) {
      out = std::move(blended);
      rep.blended = true;
      rep.shifted_vertices = on_shifted ? moved_vertices : 0;
      rep.shifted_synchronized = synchronizedDuration(model, on_shifted ? shifted : path, options);
      rep.synchronized_vertices = rep.interior_vertices - rep.blended_vertices;
      rep.duration = out.duration();
      rep.knots = static_cast<int>(out.points.size());
      rep.seconds = std::chrono::duration<double>(Clock::now() - start).count();
      return Status::kSuccess;
    }
  }
  out = std::move(b.trajectory);
  rep.duration = out.duration();
  rep.knots = static_cast<int>(out.points.size());
  for (std::size_t v = 1; v < ns; ++v) rep.synchronized_vertices += sync[v] >= kSync ? 1 : 0;
  rep.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return Status::kSuccess;
}

}  // namespace safemanip
