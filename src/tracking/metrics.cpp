#include "safemanip/tracking/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "safemanip/core/error.hpp"
#include "safemanip/tracking/assignment.hpp"

namespace safemanip {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kEps = std::numeric_limits<double>::epsilon();

double ratio(double num, double den) { return den > 0.0 ? num / den : kNaN; }

}  // namespace

MotAccumulator::MotAccumulator(const MotOptions& options) : options_(options) {
  SAFEMANIP_CHECK(options.match_threshold > 0.0, InvalidArgumentError,
                  "MotOptions::match_threshold must be > 0 (may be +inf), got ",
                  options.match_threshold);
  SAFEMANIP_CHECK(options.hota_max_distance > 0.0 && std::isfinite(options.hota_max_distance),
                  InvalidArgumentError,
                  "MotOptions::hota_max_distance must be finite and > 0, got ",
                  options.hota_max_distance);
  SAFEMANIP_CHECK(options.mostly_lost_ratio >= 0.0 &&
                      options.mostly_lost_ratio <= options.mostly_tracked_ratio &&
                      options.mostly_tracked_ratio <= 1.0,
                  InvalidArgumentError,
                  "MotOptions: need 0 <= mostly_lost_ratio <= mostly_tracked_ratio <= 1, got ",
                  options.mostly_lost_ratio, " and ", options.mostly_tracked_ratio);
}

void MotAccumulator::checkIds(const std::vector<ObjectId>& ids, const char* what) const {
  std::set<ObjectId> seen;
  for (const ObjectId id : ids) {
    SAFEMANIP_CHECK(seen.insert(id).second, InvalidArgumentError, "MotAccumulator: frame ",
                    frames_.size(), ": duplicate ", what, " id ", id);
  }
}

void MotAccumulator::addFrame(const std::vector<ObjectId>& truth_ids,
                              const std::vector<Eigen::Vector2d>& truth_positions,
                              const std::vector<ObjectId>& hypothesis_ids,
                              const std::vector<Eigen::Vector2d>& hypothesis_positions,
                              const std::vector<bool>& ignored_truth) {
  const std::size_t frame = frames_.size();
  SAFEMANIP_CHECK(truth_ids.size() == truth_positions.size(), InvalidArgumentError,
                  "MotAccumulator: frame ", frame, ": ", truth_ids.size(), " truth ids but ",
                  truth_positions.size(), " truth positions");
  SAFEMANIP_CHECK(hypothesis_ids.size() == hypothesis_positions.size(), InvalidArgumentError,
                  "MotAccumulator: frame ", frame, ": ", hypothesis_ids.size(),
                  " hypothesis ids but ", hypothesis_positions.size(), " hypothesis positions");
  for (std::size_t i = 0; i < truth_positions.size(); ++i) {
    SAFEMANIP_CHECK(truth_positions[i].allFinite(), InvalidArgumentError, "MotAccumulator: frame ",
                    frame, ": truth id ", truth_ids[i], " has a non-finite position (",
                    truth_positions[i].x(), ", ", truth_positions[i].y(), ")");
  }
  for (std::size_t j = 0; j < hypothesis_positions.size(); ++j) {
    SAFEMANIP_CHECK(hypothesis_positions[j].allFinite(), InvalidArgumentError,
                    "MotAccumulator: frame ", frame, ": hypothesis id ", hypothesis_ids[j],
                    " has a non-finite position (", hypothesis_positions[j].x(), ", ",
                    hypothesis_positions[j].y(), ")");
  }
  Eigen::MatrixXd d(static_cast<Eigen::Index>(truth_ids.size()),
                    static_cast<Eigen::Index>(hypothesis_ids.size()));
  for (Eigen::Index i = 0; i < d.rows(); ++i) {
    for (Eigen::Index j = 0; j < d.cols(); ++j) {
      d(i, j) = (truth_positions[static_cast<std::size_t>(i)] -
                 hypothesis_positions[static_cast<std::size_t>(j)])
                    .norm();
    }
  }
  addDistances(truth_ids, hypothesis_ids, std::move(d), ignored_truth);
}

void MotAccumulator::addFrame(const std::vector<ObjectId>& truth_ids,
                              const std::vector<ObjectId>& hypothesis_ids,
                              const Eigen::MatrixXd& distances,
                              const std::vector<bool>& ignored_truth) {
  const std::size_t frame = frames_.size();
  SAFEMANIP_CHECK(static_cast<std::size_t>(distances.rows()) == truth_ids.size() &&
                      static_cast<std::size_t>(distances.cols()) == hypothesis_ids.size(),
                  InvalidArgumentError, "MotAccumulator: frame ", frame, ": distance matrix is ",
                  distances.rows(), " x ", distances.cols(), " but there are ", truth_ids.size(),
                  " truth and ", hypothesis_ids.size(), " hypothesis ids");
  for (Eigen::Index i = 0; i < distances.rows(); ++i) {
    for (Eigen::Index j = 0; j < distances.cols(); ++j) {
      const double v = distances(i, j);
      SAFEMANIP_CHECK(v >= 0.0, InvalidArgumentError, "MotAccumulator: frame ", frame,
                      ": distance between truth id ", truth_ids[static_cast<std::size_t>(i)],
                      " and hypothesis id ", hypothesis_ids[static_cast<std::size_t>(j)], " is ", v,
                      " (must be >= 0, or +inf for no match)");
    }
  }
  addDistances(truth_ids, hypothesis_ids, distances, ignored_truth);
}

void MotAccumulator::addDistances(std::vector<ObjectId> truth_ids,
                                  std::vector<ObjectId> hypothesis_ids, Eigen::MatrixXd distances,
                                  const std::vector<bool>& ignored_truth) {
  checkIds(truth_ids, "truth");
  checkIds(hypothesis_ids, "hypothesis");
  SAFEMANIP_CHECK(ignored_truth.empty() || ignored_truth.size() == truth_ids.size(),
                  InvalidArgumentError, "MotAccumulator: frame ", frames_.size(), ": ",
                  ignored_truth.size(), " ignored-truth flags for ", truth_ids.size(),
                  " truth ids");
  if (std::find(ignored_truth.begin(), ignored_truth.end(), true) != ignored_truth.end()) {
    removeIgnored(truth_ids, hypothesis_ids, distances, ignored_truth);
  }

  Frame f;
  f.truth.reserve(truth_ids.size());
  f.hypothesis.reserve(hypothesis_ids.size());
  for (const ObjectId id : truth_ids) {
    const auto [it, inserted] = truth_index_.emplace(id, static_cast<int>(truth_index_.size()));
    if (inserted) truth_state_.emplace_back();
    f.truth.push_back(it->second);
  }
  for (const ObjectId id : hypothesis_ids) {
    const auto [it, inserted] =
        hypothesis_index_.emplace(id, static_cast<int>(hypothesis_index_.size()));
    if (inserted) hypothesis_last_match_.push_back(-1);
    f.hypothesis.push_back(it->second);
  }
  f.distance = std::move(distances);

  // CLEAR MOT correspondences of this frame.
  const auto nt = static_cast<int>(f.truth.size());
  const auto nh = static_cast<int>(f.hypothesis.size());
  std::vector<int> truth_match(static_cast<std::size_t>(nt), -1);  // local hypothesis index
  std::vector<char> hyp_taken(static_cast<std::size_t>(nh), 0);
  // 1. Keep the current correspondences that are still allowed.
  for (int i = 0; i < nt; ++i) {
    const int t = f.truth[static_cast<std::size_t>(i)];
    const int h = truth_state_[static_cast<std::size_t>(t)].last_match;
    if (h < 0 || hypothesis_last_match_[static_cast<std::size_t>(h)] != t) continue;
    for (int j = 0; j < nh; ++j) {
      if (f.hypothesis[static_cast<std::size_t>(j)] == h && allowed(f.distance(i, j))) {
        truth_match[static_cast<std::size_t>(i)] = j;
        hyp_taken[static_cast<std::size_t>(j)] = 1;
      }
    }
  }
  // 2. Most matches, then least distance, among the rest.
  std::vector<int> free_rows;
  std::vector<int> free_cols;
  for (int i = 0; i < nt; ++i) {
    if (truth_match[static_cast<std::size_t>(i)] < 0) free_rows.push_back(i);
  }
  for (int j = 0; j < nh; ++j) {
    if (hyp_taken[static_cast<std::size_t>(j)] == 0) free_cols.push_back(j);
  }
  Eigen::MatrixXd cost(static_cast<Eigen::Index>(free_rows.size()),
                       static_cast<Eigen::Index>(free_cols.size()));
  for (std::size_t a = 0; a < free_rows.size(); ++a) {
    for (std::size_t b = 0; b < free_cols.size(); ++b) {
      const double d = f.distance(free_rows[a], free_cols[b]);
      cost(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)) = allowed(d) ? d : kNoMatch;
    }
  }
  AssignmentSolver solver;
  const Status status = solver.solve(cost);
  SAFEMANIP_CHECK(status == Status::kSuccess, InvalidArgumentError, "MotAccumulator: frame ",
                  frames_.size(), ": assignment failed (", toString(status), ")");
  for (std::size_t a = 0; a < free_rows.size(); ++a) {
    const int b = solver.colOf(static_cast<int>(a));
    if (b == AssignmentSolver::kUnmatched) continue;
    truth_match[static_cast<std::size_t>(free_rows[a])] = free_cols[static_cast<std::size_t>(b)];
    hyp_taken[static_cast<std::size_t>(free_cols[static_cast<std::size_t>(b)])] = 1;
  }

  // 3. Events.
  for (int i = 0; i < nt; ++i) {
    TruthState& s = truth_state_[static_cast<std::size_t>(f.truth[static_cast<std::size_t>(i)])];
    ++s.frames_present;
    const int j = truth_match[static_cast<std::size_t>(i)];
    if (j < 0) {
      ++false_negatives_;
      if (s.was_tracked) s.missed_since = true;
      continue;
    }
    const int h = f.hypothesis[static_cast<std::size_t>(j)];
    ++matches_;
    ++s.frames_matched;
    matched_distance_ += f.distance(i, j);
    if (s.last_match >= 0 && s.last_match != h) ++id_switches_;
    if (s.missed_since) ++fragmentations_;
    s.missed_since = false;
    s.was_tracked = true;
    s.last_match = h;
    hypothesis_last_match_[static_cast<std::size_t>(h)] = f.truth[static_cast<std::size_t>(i)];
  }
  for (int j = 0; j < nh; ++j) {
    if (hyp_taken[static_cast<std::size_t>(j)] == 0) ++false_positives_;
  }
  truth_points_ += nt;
  hypothesis_points_ += nh;
  frames_.push_back(std::move(f));
}

void MotAccumulator::removeIgnored(std::vector<ObjectId>& truth_ids,
                                   std::vector<ObjectId>& hypothesis_ids,
                                   Eigen::MatrixXd& distances,
                                   const std::vector<bool>& ignored_truth) const {
  // Match all truths with all hypotheses, then drop the hypotheses on ignored truths and the
  // ignored truths.
  Eigen::MatrixXd cost = distances;
  for (Eigen::Index i = 0; i < cost.rows(); ++i) {
    for (Eigen::Index j = 0; j < cost.cols(); ++j) {
      if (!allowed(cost(i, j))) cost(i, j) = kNoMatch;
    }
  }
  AssignmentSolver solver;
  const Status status = solver.solve(cost);
  SAFEMANIP_CHECK(status == Status::kSuccess, InvalidArgumentError, "MotAccumulator: frame ",
                  frames_.size(), ": assignment failed (", toString(status), ")");
  std::vector<Eigen::Index> keep_rows;
  std::vector<Eigen::Index> keep_cols;
  for (std::size_t i = 0; i < truth_ids.size(); ++i) {
    if (!ignored_truth[i]) keep_rows.push_back(static_cast<Eigen::Index>(i));
  }
  for (std::size_t j = 0; j < hypothesis_ids.size(); ++j) {
    const int i = solver.rowOf(static_cast<int>(j));
    if (i == AssignmentSolver::kUnmatched || !ignored_truth[static_cast<std::size_t>(i)]) {
      keep_cols.push_back(static_cast<Eigen::Index>(j));
    }
  }
  std::vector<ObjectId> t;
  std::vector<ObjectId> h;
  t.reserve(keep_rows.size());
  h.reserve(keep_cols.size());
  Eigen::MatrixXd d(static_cast<Eigen::Index>(keep_rows.size()),
                    static_cast<Eigen::Index>(keep_cols.size()));
  for (std::size_t a = 0; a < keep_rows.size(); ++a) {
    t.push_back(truth_ids[static_cast<std::size_t>(keep_rows[a])]);
    for (std::size_t b = 0; b < keep_cols.size(); ++b) {
      d(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)) =
          distances(keep_rows[a], keep_cols[b]);
    }
  }
  for (const Eigen::Index j : keep_cols) h.push_back(hypothesis_ids[static_cast<std::size_t>(j)]);
  truth_ids = std::move(t);
  hypothesis_ids = std::move(h);
  distances = std::move(d);
}

MotMetrics MotAccumulator::compute() const {
  MotMetrics m;
  m.match_threshold = options_.match_threshold;
  m.hota_max_distance = options_.hota_max_distance;
  m.frames = frameCount();
  m.truth_ids = static_cast<int>(truth_index_.size());
  m.hypothesis_ids = static_cast<int>(hypothesis_index_.size());
  m.truth_points = truth_points_;
  m.hypothesis_points = hypothesis_points_;
  m.matches = matches_;
  m.false_positives = false_positives_;
  m.false_negatives = false_negatives_;
  m.id_switches = id_switches_;
  m.fragmentations = fragmentations_;
  for (const TruthState& s : truth_state_) {
    const double r =
        s.frames_present > 0 ? static_cast<double>(s.frames_matched) / s.frames_present : 0.0;
    if (r >= options_.mostly_tracked_ratio) {
      ++m.mostly_tracked;
    } else if (r < options_.mostly_lost_ratio) {
      ++m.mostly_lost;
    } else {
      ++m.partly_tracked;
    }
  }
  const auto gt = static_cast<double>(truth_points_);
  m.mota = truth_points_ > 0
               ? 1.0 - static_cast<double>(false_negatives_ + false_positives_ + id_switches_) / gt
               : kNaN;
  m.motp = ratio(matched_distance_, static_cast<double>(matches_));
  m.precision = ratio(static_cast<double>(matches_), static_cast<double>(hypothesis_points_));
  m.recall = ratio(static_cast<double>(matches_), gt);
  computeIdentity(m);
  computeHota(m);
  return m;
}

void MotAccumulator::computeIdentity(MotMetrics& m) const {
  // co[t][h]: frames in which truth t and hypothesis h form an allowed pair.
  const auto nt = static_cast<Eigen::Index>(truth_index_.size());
  const auto nh = static_cast<Eigen::Index>(hypothesis_index_.size());
  Eigen::MatrixXd co = Eigen::MatrixXd::Zero(nt, nh);
  for (const Frame& f : frames_) {
    for (Eigen::Index i = 0; i < f.distance.rows(); ++i) {
      for (Eigen::Index j = 0; j < f.distance.cols(); ++j) {
        if (allowed(f.distance(i, j))) {
          co(f.truth[static_cast<std::size_t>(i)], f.hypothesis[static_cast<std::size_t>(j)]) +=
              1.0;
        }
      }
    }
  }
  AssignmentSolver solver;
  const Eigen::MatrixXd cost = -co;
  const Status status = solver.solve(cost);
  SAFEMANIP_CHECK(status == Status::kSuccess, InvalidArgumentError,
                  "MotAccumulator: identity assignment failed (", toString(status), ")");
  m.idtp = static_cast<std::int64_t>(std::llround(-solver.matchedCost()));
  m.idfn = truth_points_ - m.idtp;
  m.idfp = hypothesis_points_ - m.idtp;
  const auto tp = static_cast<double>(m.idtp);
  m.idf1 = ratio(2.0 * tp, 2.0 * tp + static_cast<double>(m.idfp + m.idfn));
  m.idp = ratio(tp, tp + static_cast<double>(m.idfp));
  m.idr = ratio(tp, tp + static_cast<double>(m.idfn));
}

void MotAccumulator::computeHota(MotMetrics& m) const {
  // Follows TrackEval's HOTA.eval_sequence (the authors' reference implementation).
  const auto nt = static_cast<Eigen::Index>(truth_index_.size());
  const auto nh = static_cast<Eigen::Index>(hypothesis_index_.size());
  const double dmax = options_.hota_max_distance;
  const auto similarity = [dmax](const Eigen::MatrixXd& d) {
    return (1.0 - d.array() / dmax).max(0.0).matrix().eval();
  };

  // Global alignment score A(t, h) = potential / (count_t + count_h - potential), where
  // potential sums per frame S / (row sum + column sum - S), a soft count of co-occurrences.
  Eigen::MatrixXd potential = Eigen::MatrixXd::Zero(nt, nh);
  Eigen::VectorXd truth_count = Eigen::VectorXd::Zero(nt);
  Eigen::VectorXd hyp_count = Eigen::VectorXd::Zero(nh);
  for (const Frame& f : frames_) {
    const Eigen::MatrixXd s = similarity(f.distance);
    const Eigen::VectorXd row_sum = s.rowwise().sum();
    const Eigen::RowVectorXd col_sum = s.colwise().sum();
    for (Eigen::Index i = 0; i < s.rows(); ++i) {
      for (Eigen::Index j = 0; j < s.cols(); ++j) {
        const double denom = row_sum(i) + col_sum(j) - s(i, j);
        if (denom > kEps) {
          potential(f.truth[static_cast<std::size_t>(i)],
                    f.hypothesis[static_cast<std::size_t>(j)]) += s(i, j) / denom;
        }
      }
    }
    for (const int t : f.truth) truth_count(t) += 1.0;
    for (const int h : f.hypothesis) hyp_count(h) += 1.0;
  }
  Eigen::MatrixXd global(nt, nh);
  for (Eigen::Index t = 0; t < nt; ++t) {
    for (Eigen::Index h = 0; h < nh; ++h) {
      global(t, h) = potential(t, h) / (truth_count(t) + hyp_count(h) - potential(t, h));
    }
  }

  std::array<double, kHotaAlphaCount> tp{};
  std::array<double, kHotaAlphaCount> fn{};
  std::array<double, kHotaAlphaCount> fp{};
  std::array<double, kHotaAlphaCount> loc{};
  std::vector<Eigen::MatrixXd> match_count(kHotaAlphaCount, Eigen::MatrixXd::Zero(nt, nh));
  AssignmentSolver solver;
  for (const Frame& f : frames_) {
    const auto ft = static_cast<double>(f.truth.size());
    const auto fh = static_cast<double>(f.hypothesis.size());
    if (f.truth.empty() || f.hypothesis.empty()) {
      for (int a = 0; a < kHotaAlphaCount; ++a) {
        fn[static_cast<std::size_t>(a)] += ft;
        fp[static_cast<std::size_t>(a)] += fh;
      }
      continue;
    }
    const Eigen::MatrixXd s = similarity(f.distance);
    Eigen::MatrixXd cost(s.rows(), s.cols());
    for (Eigen::Index i = 0; i < s.rows(); ++i) {
      for (Eigen::Index j = 0; j < s.cols(); ++j) {
        cost(i, j) = -global(f.truth[static_cast<std::size_t>(i)],
                             f.hypothesis[static_cast<std::size_t>(j)]) *
                     s(i, j);
      }
    }
    const Status status = solver.solve(cost);
    SAFEMANIP_CHECK(status == Status::kSuccess, InvalidArgumentError,
                    "MotAccumulator: HOTA assignment failed (", toString(status), ")");
    for (int a = 0; a < kHotaAlphaCount; ++a) {
      const auto ua = static_cast<std::size_t>(a);
      const double alpha = hotaAlpha(a);
      double matched = 0.0;
      for (Eigen::Index i = 0; i < s.rows(); ++i) {
        const int j = solver.colOf(static_cast<int>(i));
        if (j == AssignmentSolver::kUnmatched || !(s(i, j) >= alpha - kEps)) continue;
        matched += 1.0;
        loc[ua] += s(i, j);
        match_count[ua](f.truth[static_cast<std::size_t>(i)],
                        f.hypothesis[static_cast<std::size_t>(j)]) += 1.0;
      }
      tp[ua] += matched;
      fn[ua] += ft - matched;
      fp[ua] += fh - matched;
    }
  }

  m.hota = m.deta = m.assa = m.loca = 0.0;
  for (int a = 0; a < kHotaAlphaCount; ++a) {
    const auto ua = static_cast<std::size_t>(a);
    const Eigen::MatrixXd& mc = match_count[ua];
    // AssA: sum over pairs of (matches of the pair) * (pair's association IoU), per TP.
    double ass = 0.0;
    for (Eigen::Index t = 0; t < nt; ++t) {
      for (Eigen::Index h = 0; h < nh; ++h) {
        if (mc(t, h) > 0.0) {
          ass += mc(t, h) * mc(t, h) / std::max(1.0, truth_count(t) + hyp_count(h) - mc(t, h));
        }
      }
    }
    const double assa = ass / std::max(1.0, tp[ua]);
    const double deta = tp[ua] / std::max(1.0, tp[ua] + fn[ua] + fp[ua]);
    const double loca = std::max(1e-10, loc[ua]) / std::max(1e-10, tp[ua]);
    m.assa_alpha[ua] = assa;
    m.deta_alpha[ua] = deta;
    m.loca_alpha[ua] = loca;
    m.hota_alpha[ua] = std::sqrt(deta * assa);
    m.hota += m.hota_alpha[ua] / kHotaAlphaCount;
    m.deta += deta / kHotaAlphaCount;
    m.assa += assa / kHotaAlphaCount;
    m.loca += loca / kHotaAlphaCount;
  }
}

namespace {

void writeNumber(std::ostringstream& out, double v) {
  if (!std::isfinite(v)) {
    out << "null";
    return;
  }
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.10g", v);
  out << buffer;
}

void writeArray(std::ostringstream& out, const std::array<double, kHotaAlphaCount>& values) {
  out << '[';
  for (std::size_t a = 0; a < values.size(); ++a) {
    if (a > 0) out << ", ";
    writeNumber(out, values[a]);
  }
  out << ']';
}

}  // namespace

std::string toJson(const MotMetrics& m) {
  std::ostringstream out;
  const auto num = [&out](const char* key, double v, bool last = false) {
    out << "  \"" << key << "\": ";
    writeNumber(out, v);
    out << (last ? "\n" : ",\n");
  };
  const auto integer = [&out](const char* key, std::int64_t v) {
    out << "  \"" << key << "\": " << v << ",\n";
  };
  const auto array = [&out](const char* key, const std::array<double, kHotaAlphaCount>& v,
                            bool last = false) {
    out << "  \"" << key << "\": ";
    writeArray(out, v);
    out << (last ? "\n" : ",\n");
  };
  out << "{\n";
  num("match_threshold", m.match_threshold);
  num("hota_max_distance", m.hota_max_distance);
  integer("frames", m.frames);
  integer("truth_ids", m.truth_ids);
  integer("hypothesis_ids", m.hypothesis_ids);
  integer("truth_points", m.truth_points);
  integer("hypothesis_points", m.hypothesis_points);
  integer("matches", m.matches);
  integer("false_positives", m.false_positives);
  integer("false_negatives", m.false_negatives);
  integer("id_switches", m.id_switches);
  integer("fragmentations", m.fragmentations);
  integer("mostly_tracked", m.mostly_tracked);
  integer("partly_tracked", m.partly_tracked);
  integer("mostly_lost", m.mostly_lost);
  num("mota", m.mota);
  num("motp", m.motp);
  num("precision", m.precision);
  num("recall", m.recall);
  integer("idtp", m.idtp);
  integer("idfp", m.idfp);
  integer("idfn", m.idfn);
  num("idf1", m.idf1);
  num("idp", m.idp);
  num("idr", m.idr);
  num("hota", m.hota);
  num("deta", m.deta);
  num("assa", m.assa);
  num("loca", m.loca);
  std::array<double, kHotaAlphaCount> alphas{};
  for (int a = 0; a < kHotaAlphaCount; ++a) alphas[static_cast<std::size_t>(a)] = hotaAlpha(a);
  array("alphas", alphas);
  array("hota_alpha", m.hota_alpha);
  array("deta_alpha", m.deta_alpha);
  array("assa_alpha", m.assa_alpha);
  array("loca_alpha", m.loca_alpha, true);
  out << "}\n";
  return out.str();
}

std::string summaryLine(const MotMetrics& m) {
  char buffer[512];
  std::snprintf(buffer, sizeof(buffer),
                "MOTA %.3f MOTP %.3f m IDF1 %.3f HOTA %.3f (DetA %.3f AssA %.3f LocA %.3f) "
                "FP %lld FN %lld IDSW %lld Frag %lld MT %d PT %d ML %d GT %lld matches %lld "
                "frames %d",
                m.mota, m.motp, m.idf1, m.hota, m.deta, m.assa, m.loca,
                static_cast<long long>(m.false_positives),
                static_cast<long long>(m.false_negatives), static_cast<long long>(m.id_switches),
                static_cast<long long>(m.fragmentations), m.mostly_tracked, m.partly_tracked,
                m.mostly_lost, static_cast<long long>(m.truth_points),
                static_cast<long long>(m.matches), m.frames);
  return buffer;
}

}  // namespace safemanip
