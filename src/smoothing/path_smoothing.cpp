#include "safemanip/smoothing/path_smoothing.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

#include "safemanip/core/random.hpp"

namespace safemanip {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Counts checks and answers "is this segment certified collision-free?".
class SegmentChecker {
 public:
  SegmentChecker(const SmoothingContext& context, SmoothingReport& report)
      : context_(context),
        report_(report),
        cache_(context.cache != nullptr ? *context.cache : own_) {
    if (context.cache == nullptr) own_.capacity = kOwnCacheSize;
  }

  bool valid(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    // Later passes and steps ask about the same segments again (a refused removal whose
    // neighbours did not change): answered from the cache.
    for (const SegmentCheckCache::Entry& e : cache_.entries) {
      if ((e.a == a && e.b == b) || (e.a == b && e.b == a)) {
        ++cache_.hits;
        return e.valid;
      }
    }
    ++report_.motion_checks;
    MotionCheckResult r;
    const Status s = context_.validator.checkMotion(a, b, context_.attached, r);
    const bool ok = s == Status::kSuccess && r.valid;
    if (cache_.capacity == 0) return ok;
    if (cache_.entries.size() >= cache_.capacity) cache_.entries.erase(cache_.entries.begin());
    cache_.entries.push_back(SegmentCheckCache::Entry{a, b, ok});
    return ok;
  }

 private:
  static constexpr std::size_t kOwnCacheSize = 256;
  const SmoothingContext& context_;
  SmoothingReport& report_;
  SegmentCheckCache own_;
  SegmentCheckCache& cache_;
};

// Starts a step: verifies the input (if asked) and fills the report's length.
bool beginStep(const SmoothingContext& context, const Path& path, const StepOptions& options,
               SmoothingReport& report) {
  const Status form = checkPathForm(context.model, path);
  if (form != Status::kSuccess) {
    report.status = form;
    return false;
  }
  report.length_before = pathLength(context.model, path);
  report.length_after = report.length_before;
  if (options.verify_input) {
    const Status s = verifyPath(context, path, &report);
    if (s != Status::kSuccess) {
      report.status = s;
      return false;
    }
  }
  return true;
}

void endStep(const SmoothingContext& context, const Path& path, Clock::time_point start,
             SmoothingReport& report) {
  report.length_after = pathLength(context.model, path);
  report.seconds = secondsSince(start);
}

// Runs one step: verifies its input (StepOptions::verify_input), hands the body a checker that
// counts into the report, and fills in the report's length and time however the body ends.
template <class Body>
SmoothingReport runStep(const SmoothingContext& context, Path& path, const StepOptions& options,
                        Body&& body) {
  const auto start = Clock::now();
  SmoothingReport report;
  if (!beginStep(context, path, options, report)) return report;
  SegmentChecker checker(context, report);
  body(checker, report);
  endStep(context, path, start, report);
  return report;
}

// Point at arc length s along the path: segment index and interpolated configuration.
void pointAt(const RobotModel& model, const Path& path, const std::vector<double>& cumulative,
             double s, int& segment, Eigen::VectorXd& q) {
  const int n = static_cast<int>(path.size());
  auto it = std::upper_bound(cumulative.begin(), cumulative.end(), s);
  int i = static_cast<int>(it - cumulative.begin()) - 1;
  i = std::clamp(i, 0, n - 2);
  const double len =
      cumulative[static_cast<std::size_t>(i + 1)] - cumulative[static_cast<std::size_t>(i)];
  const double t =
      len > 0.0 ? std::clamp((s - cumulative[static_cast<std::size_t>(i)]) / len, 0.0, 1.0) : 0.0;
  segment = i;
  q.resize(model.numJoints());
  model.interpolate(path.waypoints[static_cast<std::size_t>(i)],
                    path.waypoints[static_cast<std::size_t>(i + 1)], t, q);
}

}  // namespace

void SmoothingReport::append(const SmoothingReport& other) noexcept {
  status = other.status;
  vertices_removed += other.vertices_removed;
  vertices_added += other.vertices_added;
  vertices_moved += other.vertices_moved;
  length_after = other.length_after;
  motion_checks += other.motion_checks;
  seconds += other.seconds;
  if (first_invalid_segment < 0) first_invalid_segment = other.first_invalid_segment;
}

double pathLength(const RobotModel& model, const Path& path) noexcept {
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    length += model.distance(path.waypoints[i - 1], path.waypoints[i]);
  }
  return length;
}

Status checkPathForm(const RobotModel& model, const Path& path) noexcept {
  if (path.size() < 2) return Status::kInvalidInput;
  for (const Eigen::VectorXd& q : path.waypoints) {
    if (model.checkConfiguration(q) != Status::kSuccess) return Status::kInvalidInput;
  }
  return Status::kSuccess;
}

Status verifyPath(const SmoothingContext& context, const Path& path, SmoothingReport* report) {
  const Status form = checkPathForm(context.model, path);
  if (form != Status::kSuccess) return form;
  StateCheckResult state;
  if (context.validator.checkState(path.waypoints.front(), context.attached, state) !=
          Status::kSuccess ||
      !state.valid) {
    return Status::kInvalidStart;
  }
  if (context.validator.checkState(path.waypoints.back(), context.attached, state) !=
          Status::kSuccess ||
      !state.valid) {
    return Status::kInvalidGoal;
  }
  SmoothingReport local;
  SmoothingReport& r = report != nullptr ? *report : local;
  SegmentChecker checker(context, r);
  for (std::size_t i = 1; i < path.size(); ++i) {
    if (!checker.valid(path.waypoints[i - 1], path.waypoints[i])) {
      r.first_invalid_segment = static_cast<int>(i - 1);
      return Status::kInvalidInput;
    }
  }
  return Status::kSuccess;
}

SmoothingReport removeVertices(const SmoothingContext& context, Path& path,
                               const VertexRemovalOptions& options,
                               const TerminationCondition& termination) {
  return runStep(context, path, options, [&](SegmentChecker& checker, SmoothingReport& report) {
    auto& w = path.waypoints;
    for (int pass = 0; pass < options.max_passes; ++pass) {
      bool changed = false;
      std::size_t i = 1;
      while (i + 1 < w.size()) {
        if (const Status t = termination.check(); t != Status::kSuccess) {
          report.status = t;
          return;
        }
        if (checker.valid(w[i - 1], w[i + 1])) {
          w.erase(w.begin() + static_cast<std::ptrdiff_t>(i));
          ++report.vertices_removed;
          changed = true;
        } else {
          ++i;
        }
      }
      if (!changed) break;
    }
  });
}

SmoothingReport removeIntervals(const SmoothingContext& context, Path& path,
                                const IntervalRemovalOptions& options,
                                const TerminationCondition& termination) {
  return runStep(context, path, options, [&](SegmentChecker& checker, SmoothingReport& report) {
    auto& w = path.waypoints;
    std::size_t i = 0;
    while (i + 2 < w.size()) {
      if (const Status t = termination.check(); t != Status::kSuccess) {
        report.status = t;
        break;
      }
      // Largest k in [1, hi] with w[i] -> w[i + k] certified, found by bisection: lo is known
      // valid (an existing segment), hi + 1 .. known invalid or beyond the end.
      std::size_t lo = 1, hi = w.size() - 1 - i;
      if (checker.valid(w[i], w[i + hi])) {
        lo = hi;
      } else {
        while (hi - lo > 1) {
          const std::size_t mid = lo + (hi - lo) / 2;
          if (checker.valid(w[i], w[i + mid])) {
            lo = mid;
          } else {
            hi = mid;
          }
        }
      }
      if (lo > 1) {
        w.erase(w.begin() + static_cast<std::ptrdiff_t>(i + 1),
                w.begin() + static_cast<std::ptrdiff_t>(i + lo));
        report.vertices_removed += static_cast<int>(lo - 1);
      }
      ++i;
    }
  });
}

SmoothingReport randomShortcuts(const SmoothingContext& context, Path& path,
                                const RandomShortcutOptions& options,
                                const TerminationCondition& termination) {
  return runStep(context, path, options, [&](SegmentChecker& checker, SmoothingReport& report) {
    const RobotModel& model = context.model;
    auto& w = path.waypoints;
    Rng rng(options.seed);
    std::vector<double> cumulative;
    Eigen::VectorXd qa, qb;
    int failures = 0;
    for (int attempt = 0; attempt < options.max_attempts; ++attempt) {
      if (failures >= options.max_consecutive_failures) break;
      if (const Status t = termination.check(); t != Status::kSuccess) {
        report.status = t;
        break;
      }
      const std::size_t n = w.size();
      if (!options.inside_segments) {
        if (n < 3) break;
        std::size_t i = static_cast<std::size_t>(rng.index(n));
        std::size_t k = static_cast<std::size_t>(rng.index(n));
        if (i > k) std::swap(i, k);
        if (k < i + 2) {
          ++failures;
          continue;
        }
        double old_len = 0.0;
        for (std::size_t m = i; m < k; ++m) old_len += model.distance(w[m], w[m + 1]);
        if (old_len - model.distance(w[i], w[k]) < options.min_gain || !checker.valid(w[i], w[k])) {
          ++failures;
          continue;
        }
        w.erase(w.begin() + static_cast<std::ptrdiff_t>(i + 1),
                w.begin() + static_cast<std::ptrdiff_t>(k));
        report.vertices_removed += static_cast<int>(k - i - 1);
        failures = 0;
        continue;
      }
      // Points inside segments, drawn by arc length.
      cumulative.assign(n, 0.0);
      for (std::size_t m = 1; m < n; ++m) {
        cumulative[m] = cumulative[m - 1] + model.distance(w[m - 1], w[m]);
      }
      const double total = cumulative.back();
      if (!(total > 0.0)) break;
      double sa = rng.uniform(0.0, total), sb = rng.uniform(0.0, total);
      if (sa > sb) std::swap(sa, sb);
      int ia = 0, ib = 0;
      pointAt(model, path, cumulative, sa, ia, qa);
      pointAt(model, path, cumulative, sb, ib, qb);
      if (ia == ib) {
        ++failures;
        continue;
      }
      const double old_len = sb - sa;
      if (old_len - model.distance(qa, qb) < options.min_gain || !checker.valid(qa, qb)) {
        ++failures;
        continue;
      }
      // Replace w[ia + 1 .. ib] by qa, qb (drop a point that coincides with a vertex).
      std::vector<Eigen::VectorXd> inserted;
      if (model.distance(qa, w[static_cast<std::size_t>(ia)]) > 1e-12) inserted.push_back(qa);
      if (model.distance(qb, w[static_cast<std::size_t>(ib + 1)]) > 1e-12) inserted.push_back(qb);
      const int removed = ib - ia;
      w.erase(w.begin() + ia + 1, w.begin() + ib + 1);
      w.insert(w.begin() + ia + 1, inserted.begin(), inserted.end());
      const int added = static_cast<int>(inserted.size());
      if (removed >= added) {
        report.vertices_removed += removed - added;
      } else {
        report.vertices_added += added - removed;
      }
      failures = 0;
    }
  });
}

namespace {

// Scratch space of the partial shortcuts.
struct PartialScratch {
  std::vector<double> cumulative, others;
  std::vector<Eigen::VectorXd> piece;  // q_a, the modified vertices between, q_b
  Eigen::VectorXd qa, qb, d;
};

// One partial shortcut of joint j between arc lengths sa < sb; true if applied (false also when
// it would not shorten the path by min_gain, which is then not checked).
bool applyPartialShortcut(const RobotModel& model, SegmentChecker& checker, Path& path, int j,
                          double sa, double sb, double min_gain, PartialScratch& ws,
                          SmoothingReport& report) {
  auto& w = path.waypoints;
  const std::size_t n = w.size();
  const int nj = model.numJoints();
  if (n < 3 || j < 0 || j >= nj || !(sa < sb)) return false;
  ws.cumulative.assign(n, 0.0);
  for (std::size_t m = 1; m < n; ++m) {
    ws.cumulative[m] = ws.cumulative[m - 1] + model.distance(w[m - 1], w[m]);
  }
  int ia = 0, ib = 0;
  pointAt(model, path, ws.cumulative, sa, ia, ws.qa);
  pointAt(model, path, ws.cumulative, sb, ib, ws.qb);
  if (ia == ib) return false;  // on one segment joint j already moves straight
  // The piece q_a, w[ia + 1] .. w[ib], q_b, and the other joints' length along it.
  auto& piece = ws.piece;
  piece.clear();
  piece.push_back(ws.qa);
  for (int m = ia + 1; m <= ib; ++m) piece.push_back(w[static_cast<std::size_t>(m)]);
  piece.push_back(ws.qb);
  ws.others.assign(piece.size(), 0.0);
  ws.d.resize(nj);
  double old_len = 0.0;
  for (std::size_t m = 1; m < piece.size(); ++m) {
    model.difference(piece[m - 1], piece[m], ws.d);
    old_len += ws.d.norm();
    ws.d[j] = 0.0;
    ws.others[m] = ws.others[m - 1] + ws.d.norm();
  }
  model.difference(ws.qa, ws.qb, ws.d);
  const double dj = ws.d[j];
  const double other_len = ws.others.back();
  if (old_len - std::sqrt(other_len * other_len + dj * dj) < min_gain) return false;
  const double last = static_cast<double>(piece.size() - 1);
  for (std::size_t m = 1; m + 1 < piece.size(); ++m) {
    const double f = other_len > 0.0 ? ws.others[m] / other_len : static_cast<double>(m) / last;
    piece[m][j] = ws.qa[j] + f * dj;
    model.normalize(piece[m]);
  }
  for (std::size_t m = 1; m < piece.size(); ++m) {
    if (!checker.valid(piece[m - 1], piece[m])) return false;
  }
  // Replace w[ia + 1 .. ib] by the piece (dropping q_a / q_b where they coincide with a vertex).
  const bool keep_a = model.distance(ws.qa, w[static_cast<std::size_t>(ia)]) > 1e-12;
  const bool keep_b = model.distance(ws.qb, w[static_cast<std::size_t>(ib + 1)]) > 1e-12;
  auto first = piece.begin() + (keep_a ? 0 : 1);
  auto end = piece.end() - (keep_b ? 0 : 1);
  const int removed = ib - ia;
  const int added = static_cast<int>(end - first);
  w.erase(w.begin() + ia + 1, w.begin() + ib + 1);
  w.insert(w.begin() + ia + 1, first, end);
  if (removed >= added) {
    report.vertices_removed += removed - added;
  } else {
    report.vertices_added += added - removed;
  }
  report.vertices_moved += ib - ia;
  return true;
}

}  // namespace

SmoothingReport shortcutJoint(const SmoothingContext& context, Path& path, int joint, double s_a,
                              double s_b, const StepOptions& options) {
  return runStep(context, path, options, [&](SegmentChecker& checker, SmoothingReport& report) {
    if (joint < 0 || joint >= context.model.numJoints() || !std::isfinite(s_a) ||
        !std::isfinite(s_b) || !(s_a < s_b)) {
      report.status = Status::kInvalidInput;
      return;
    }
    PartialScratch ws;
    applyPartialShortcut(context.model, checker, path, joint, s_a, s_b, 1e-12, ws, report);
  });
}

SmoothingReport partialShortcuts(const SmoothingContext& context, Path& path,
                                 const PartialShortcutOptions& options,
                                 const TerminationCondition& termination) {
  return runStep(context, path, options, [&](SegmentChecker& checker, SmoothingReport& report) {
    const RobotModel& model = context.model;
    const int nj = model.numJoints();
    Rng rng(options.seed);
    PartialScratch ws;
    int failures = 0;
    for (int attempt = 0; attempt < options.max_attempts; ++attempt) {
      if (failures >= options.max_consecutive_failures) break;
      if (const Status t = termination.check(); t != Status::kSuccess) {
        report.status = t;
        break;
      }
      if (path.size() < 3) break;
      const double total = pathLength(model, path);
      if (!(total > 0.0)) break;
      double sa = rng.uniform(0.0, total), sb = rng.uniform(0.0, total);
      const int j = static_cast<int>(rng.index(static_cast<std::uint64_t>(nj)));
      if (sa > sb) std::swap(sa, sb);
      if (applyPartialShortcut(model, checker, path, j, sa, sb, options.min_gain, ws, report)) {
        failures = 0;
      } else {
        ++failures;
      }
    }
  });
}

SmoothingReport flattenJointExtrema(const SmoothingContext& context, Path& path,
                                    const JointFlatteningOptions& options,
                                    const TerminationCondition& termination) {
  return runStep(context, path, options, [&](SegmentChecker& checker, SmoothingReport& report) {
    const RobotModel& model = context.model;
    const int nj = model.numJoints();
    auto& w = path.waypoints;
    Eigen::VectorXd d_prev(nj), d_next(nj), candidate(nj);
    std::vector<char> moved(w.size(), 0);
    for (int pass = 0; pass < options.max_passes; ++pass) {
      bool changed = false;
      for (std::size_t i = 1; i + 1 < w.size(); ++i) {
        for (int j = 0; j < nj; ++j) {
          if (const Status t = termination.check(); t != Status::kSuccess) {
            report.status = t;
            return;
          }
          model.difference(w[i - 1], w[i], d_prev);
          model.difference(w[i], w[i + 1], d_next);
          const double a = d_prev[j], b = d_next[j];
          const bool extremum = (a > options.tolerance && b < -options.tolerance) ||
                                (a < -options.tolerance && b > options.tolerance);
          if (!extremum) continue;
          // Fraction of the vertex between its neighbours, measured in the other joints.
          double la = 0.0, lb = 0.0;
          for (int k = 0; k < nj; ++k) {
            if (k == j) continue;
            la += d_prev[k] * d_prev[k];
            lb += d_next[k] * d_next[k];
          }
          la = std::sqrt(la);
          lb = std::sqrt(lb);
          const double frac = la + lb > 0.0 ? la / (la + lb) : 0.5;
          // Straight line from the previous value through the total step a + b (0 when the
          // neighbours agree: the joint is held still).
          candidate = w[i];
          candidate[j] = w[i - 1][j] + frac * (a + b);
          model.normalize(candidate);
          if (!checker.valid(w[i - 1], candidate) || !checker.valid(candidate, w[i + 1])) continue;
          w[i] = candidate;
          if (!moved[i]) {
            moved[i] = 1;
            ++report.vertices_moved;
          }
          changed = true;
        }
      }
      if (!changed) break;
    }
  });
}

int countDirectionReversals(const RobotModel& model, const Path& path, double tolerance) noexcept {
  const int nj = model.numJoints();
  if (path.size() < 3 || nj <= 0) return 0;
  for (const auto& q : path.waypoints) {
    if (q.size() != nj) return 0;
  }
  Eigen::VectorXd d(nj);
  std::vector<int> last_sign(static_cast<std::size_t>(nj), 0);
  int reversals = 0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    model.difference(path.waypoints[i - 1], path.waypoints[i], d);
    for (int j = 0; j < nj; ++j) {
      if (std::abs(d[j]) <= tolerance) continue;
      const int s = d[j] > 0.0 ? 1 : -1;
      int& last = last_sign[static_cast<std::size_t>(j)];
      if (last != 0 && s != last) ++reversals;
      last = s;
    }
  }
  return reversals;
}

SmoothingReport connectSegmentCentres(const SmoothingContext& context, Path& path,
                                      const CentreConnectionOptions& options,
                                      const TerminationCondition& termination) {
  return runStep(context, path, options, [&](SegmentChecker& checker, SmoothingReport& report) {
    const RobotModel& model = context.model;
    auto& w = path.waypoints;
    Eigen::VectorXd m1(model.numJoints()), m2(model.numJoints());
    // Corners whose cut was refused are not tried again (the same cut would be checked).
    std::vector<char> refused(w.size(), 0);
    for (int pass = 0; pass < options.max_passes; ++pass) {
      bool changed = false;
      for (std::size_t i = 1; i + 1 < w.size(); ++i) {
        if (static_cast<int>(w.size()) >= options.max_vertices) break;
        if (const Status t = termination.check(); t != Status::kSuccess) {
          report.status = t;
          return;
        }
        if (refused[i]) continue;
        if (model.distance(w[i - 1], w[i]) < options.min_segment_length ||
            model.distance(w[i], w[i + 1]) < options.min_segment_length) {
          continue;
        }
        model.interpolate(w[i - 1], w[i], 0.5, m1);
        model.interpolate(w[i], w[i + 1], 0.5, m2);
        if (!checker.valid(m1, m2)) {
          refused[i] = 1;
          continue;
        }
        w[i] = m1;
        w.insert(w.begin() + static_cast<std::ptrdiff_t>(i + 1), m2);
        refused.insert(refused.begin() + static_cast<std::ptrdiff_t>(i + 1), 0);
        refused[i] = 0;
        ++report.vertices_added;
        changed = true;
        ++i;  // the new corner at m2 is handled in the next pass
      }
      if (!changed) break;
    }
  });
}

SmoothingPipelineOptions SmoothingPipelineOptions::fast() {
  SmoothingPipelineOptions o;
  o.rounds = 1;
  o.partial.max_attempts = 0;
  return o;
}

SmoothingPipelineOptions SmoothingPipelineOptions::thorough() {
  SmoothingPipelineOptions o;
  o.partial = PartialShortcutOptions{};
  o.partial.max_attempts = 30;
  o.partial.max_consecutive_failures = 10;
  o.centre_connections = true;
  o.min_round_gain = 0.0;
  return o;
}

SmoothingReport smoothPath(const SmoothingContext& context, Path& path,
                           const SmoothingPipelineOptions& options,
                           const TerminationCondition& termination) {
  const auto start = Clock::now();
  SmoothingReport report;
  const Status form = checkPathForm(context.model, path);
  if (form != Status::kSuccess) {
    report.status = form;
    return report;
  }
  report.length_before = pathLength(context.model, path);
  report.length_after = report.length_before;
  // One cache of check answers for all steps of this run (later steps ask about segments
  // earlier ones already checked, e.g. vertex pairs the interval search tried).
  SegmentCheckCache run_cache;
  const SmoothingContext ctx{context.model, context.validator, context.attached,
                             context.cache != nullptr ? context.cache : &run_cache};
  const Status verified = options.verify_input ? verifyPath(ctx, path, &report) : Status::kSuccess;
  if (verified != Status::kSuccess) {
    report.status = verified;
    report.seconds = secondsSince(start);
    return report;
  }
  // The steps poll the earlier of the caller's deadline and the budget; the caller's stop flag
  // is polled between steps, and inside them too when the caller's deadline is the earlier one.
  const TerminationCondition budget = TerminationCondition::after(options.time_budget);
  const TerminationCondition& tc =
      termination.deadline() <= budget.deadline() ? termination : budget;
  auto run = [&](auto&& step) {
    if (report.status != Status::kSuccess) return;
    Status s = termination.check();
    if (s == Status::kSuccess) s = budget.check();
    if (s != Status::kSuccess) {
      report.status = s;
      return;
    }
    SmoothingReport r = step();
    r.length_before = report.length_before;
    report.append(r);
  };
  VertexRemovalOptions removal;
  removal.verify_input = false;
  if (options.interval_removal) {
    IntervalRemovalOptions o;
    o.verify_input = false;
    run([&] { return removeIntervals(ctx, path, o, tc); });
  }
  if (options.vertex_removal) run([&] { return removeVertices(ctx, path, removal, tc); });
  for (int round = 0; round < options.rounds; ++round) {
    const std::size_t size_before = path.size();
    const double length_before = pathLength(context.model, path);
    if (options.shortcuts.max_attempts > 0) {
      RandomShortcutOptions o = options.shortcuts;
      o.verify_input = false;
      o.seed = options.seed * 1000003ULL + static_cast<std::uint64_t>(round);
      run([&] { return randomShortcuts(ctx, path, o, tc); });
    }
    if (options.partial.max_attempts > 0) {
      PartialShortcutOptions o = options.partial;
      o.verify_input = false;
      o.seed = options.seed * 1000033ULL + static_cast<std::uint64_t>(round);
      run([&] { return partialShortcuts(ctx, path, o, tc); });
    }
    if (options.vertex_removal) run([&] { return removeVertices(ctx, path, removal, tc); });
    if (options.centre_connections) {
      CentreConnectionOptions o = options.centres;
      o.verify_input = false;
      run([&] { return connectSegmentCentres(ctx, path, o, tc); });
      if (options.vertex_removal) run([&] { return removeVertices(ctx, path, removal, tc); });
    }
    if (options.joint_flattening) {
      JointFlatteningOptions o = options.flattening;
      o.verify_input = false;
      run([&] { return flattenJointExtrema(ctx, path, o, tc); });
    }
    // A round that changed nothing leaves nothing new for the next one but other seeds.
    const double length_after = pathLength(context.model, path);
    if (path.size() == size_before && length_after == length_before) break;
    if (length_after > (1.0 - options.min_round_gain) * length_before) break;
  }
  report.length_after = pathLength(context.model, path);
  report.seconds = secondsSince(start);
  return report;
}

}  // namespace safemanip
