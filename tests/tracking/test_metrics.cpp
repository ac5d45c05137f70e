// Tests of the tracking metrics: the published CLEAR MOT / IDF1 worked example, hand-computed
// HOTA cases, the CLEAR MOT rules one by one, input validation and the JSON / summary output.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "common/test_helpers.hpp"
#include "safemanip/core/error.hpp"
#include "safemanip/core/random.hpp"
#include "safemanip/tracking/metrics.hpp"

namespace safemanip {
namespace {

using V2 = Eigen::Vector2d;
using Points = std::vector<Eigen::Vector2d>;
using Ids = std::vector<ObjectId>;

Eigen::MatrixXd matrix(int rows, int cols, std::initializer_list<double> values) {
  Eigen::MatrixXd m(rows, cols);
  auto it = values.begin();
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) m(i, j) = *it++;
  }
  return m;
}

/// The worked example of py-motmetrics' documentation (FACTS section 7).
void addWorkedExample(MotAccumulator& acc) {
  acc.addFrame({1, 2}, {1, 2, 3}, matrix(2, 3, {0.1, kNoMatch, 0.3, 0.5, 0.2, 0.3}));
  acc.addFrame({1, 2}, {1}, matrix(2, 1, {0.2, 0.4}));
  acc.addFrame({1, 2}, {1, 3}, matrix(2, 2, {0.6, 0.2, 0.1, 0.6}));
}

TEST(MotMetrics, PublishedWorkedExample) {
  // "The given distances are the only allowed pairs, no further threshold": threshold +inf.
  MotOptions o;
  o.match_threshold = kNoMatch;
  MotAccumulator acc(o);
  addWorkedExample(acc);
  const MotMetrics m = acc.compute();
  // Frame 0: 1-1 (0.1), 2-2 (0.2), hypothesis 3 false positive. Frame 1: 1-1 kept (0.2), truth 2
  // missed. Frame 2: 1-1 kept (0.6) although 1-3 is closer; 2-3 (0.6) is a switch from 2.
  EXPECT_EQ(m.frames, 3);
  EXPECT_EQ(m.truth_points, 6);
  EXPECT_EQ(m.matches, 5);
  EXPECT_EQ(m.false_positives, 1);
  EXPECT_EQ(m.false_negatives, 1);
  EXPECT_EQ(m.id_switches, 1);
  EXPECT_EQ(m.fragmentations, 1);
  EXPECT_EQ(m.mostly_tracked, 1);
  EXPECT_EQ(m.partly_tracked, 1);
  EXPECT_EQ(m.mostly_lost, 0);
  EXPECT_NEAR(m.mota, 0.5, 1e-12);
  EXPECT_NEAR(m.motp, 0.34, 1e-12);  // (0.1 + 0.2 + 0.2 + 0.6 + 0.6) / 5
  // IDF1: truth 1 <-> hypothesis 1 in all 3 frames, truth 2 <-> hypothesis 3 in frames 0, 2.
  EXPECT_EQ(m.idtp, 5);
  EXPECT_EQ(m.idfp, 1);
  EXPECT_EQ(m.idfn, 1);
  EXPECT_NEAR(m.idf1, 0.833, 1e-3);
  EXPECT_NEAR(m.idf1, 10.0 / 12.0, 1e-12);
}

TEST(MotMetrics, WorkedExampleWithHalfMetreThreshold) {
  // The same frames with the default strict threshold d < 0.5 m (computed by hand):
  // frame 0: allowed 1-1 0.1, 1-3 0.3, 2-2 0.2, 2-3 0.3 -> 1-1, 2-2 (0.3 total), FP 3;
  // frame 1: 1-1 kept, 2-1 (0.4) impossible (hypothesis 1 taken) -> FN 2;
  // frame 2: 1-1 (0.6) no longer allowed -> 1-3 (0.2), 2-1 (0.1): two switches.
  MotAccumulator acc;
  addWorkedExample(acc);
  const MotMetrics m = acc.compute();
  EXPECT_EQ(m.matches, 5);
  EXPECT_EQ(m.false_positives, 1);
  EXPECT_EQ(m.false_negatives, 1);
  EXPECT_EQ(m.id_switches, 2);
  EXPECT_EQ(m.fragmentations, 1);
  EXPECT_NEAR(m.mota, 1.0 - 4.0 / 6.0, 1e-12);
  EXPECT_NEAR(m.motp, (0.1 + 0.2 + 0.2 + 0.2 + 0.1) / 5.0, 1e-12);
  // Allowed co-occurrences: (1,1) 2, (1,3) 2, (2,1) 2, (2,2) 1, (2,3) 1 -> best (1,3)+(2,1) = 4.
  EXPECT_EQ(m.idtp, 4);
  EXPECT_NEAR(m.idf1, 8.0 / 12.0, 1e-12);
}

TEST(MotMetrics, HotaHandComputed) {
  // One truth (id 1) at the origin, d_max = 1 m. Frame 0: hypothesis 1 at 0.22 m (S = 0.78).
  // Frame 1: hypothesis 1 at 0.62 m (S = 0.38) and hypothesis 9 far away (S = 0).
  // Global alignment: each frame contributes S / (S + S - S) = 1 to (1, 1), so A(1,1) = 2 /
  // (2 + 2 - 2) = 1, A(1,9) = 0: truth 1 is matched to hypothesis 1 in both frames.
  // alpha 0.05..0.35 (7 values, S = 0.38 passes): TP 2, FN 0, FP 1 -> DetA 2/3; the pair has
  //   2 matches of 2 + 2 - 2 -> AssA 1; LocA (0.78 + 0.38) / 2 = 0.58.
  // alpha 0.40..0.75 (8 values, only S = 0.78): TP 1, FN 1, FP 2 -> DetA 1/4; AssA = 1 /
  //   (2 + 2 - 1) = 1/3; LocA 0.78.
  // alpha 0.80..0.95 (4 values): TP 0 -> DetA 0, AssA 0, LocA 1 (TrackEval's convention).
  MotAccumulator acc;
  acc.addFrame({1}, Points{V2(0, 0)}, {1}, Points{V2(0.22, 0)});
  acc.addFrame({1}, Points{V2(0, 0)}, {1, 9}, Points{V2(0, 0.62), V2(5, 5)});
  const MotMetrics m = acc.compute();
  const double h_hi = std::sqrt(2.0 / 3.0);
  const double h_mid = std::sqrt(1.0 / 4.0 * 1.0 / 3.0);
  for (int a = 0; a < kHotaAlphaCount; ++a) {
    const auto ua = static_cast<std::size_t>(a);
    if (a < 7) {
      EXPECT_NEAR(m.hota_alpha[ua], h_hi, 1e-12) << "alpha " << hotaAlpha(a);
      EXPECT_NEAR(m.loca_alpha[ua], 0.58, 1e-12) << "alpha " << hotaAlpha(a);
    } else if (a < 15) {
      EXPECT_NEAR(m.hota_alpha[ua], h_mid, 1e-12) << "alpha " << hotaAlpha(a);
      EXPECT_NEAR(m.assa_alpha[ua], 1.0 / 3.0, 1e-12) << "alpha " << hotaAlpha(a);
    } else {
      EXPECT_EQ(m.hota_alpha[ua], 0.0) << "alpha " << hotaAlpha(a);
      EXPECT_EQ(m.loca_alpha[ua], 1.0) << "alpha " << hotaAlpha(a);
    }
  }
  EXPECT_NEAR(m.hota, (7 * h_hi + 8 * h_mid) / 19.0, 1e-12);  // 0.4224
  EXPECT_NEAR(m.deta, (7 * 2.0 / 3.0 + 8 * 0.25) / 19.0, 1e-12);
  EXPECT_NEAR(m.assa, (7 * 1.0 + 8 / 3.0) / 19.0, 1e-12);
  EXPECT_NEAR(m.loca, (7 * 0.58 + 8 * 0.78 + 4 * 1.0) / 19.0, 1e-12);
  EXPECT_NEAR(m.hota, 0.42236, 1e-5);
}

/// Two truths walking in parallel 5 m apart; `hyp_of(frame, truth)` gives the hypothesis id
/// placed exactly on each truth.
template <typename HypOf>
MotMetrics twoWalkers(int frames, HypOf hyp_of) {
  MotAccumulator acc;
  for (int k = 0; k < frames; ++k) {
    const Points truth{V2(0.1 * k, 0.0), V2(0.1 * k, 5.0)};
    acc.addFrame({10, 20}, truth, {hyp_of(k, 0), hyp_of(k, 1)}, truth);
  }
  return acc.compute();
}

TEST(MotMetrics, PerfectTracking) {
  const MotMetrics m = twoWalkers(6, [](int, int t) { return ObjectId{t + 1}; });
  EXPECT_DOUBLE_EQ(m.hota, 1.0);
  EXPECT_DOUBLE_EQ(m.deta, 1.0);
  EXPECT_DOUBLE_EQ(m.assa, 1.0);
  EXPECT_DOUBLE_EQ(m.loca, 1.0);
  EXPECT_DOUBLE_EQ(m.mota, 1.0);
  EXPECT_DOUBLE_EQ(m.motp, 0.0);
  EXPECT_DOUBLE_EQ(m.idf1, 1.0);
  EXPECT_EQ(m.mostly_tracked, 2);
  EXPECT_EQ(m.id_switches, 0);
}

TEST(MotMetrics, IdSwapHalfway) {
  // Hypotheses 1 and 2 exchange their truths after frame 1 of 4. Every pair (truth, hyp) is
  // matched in 2 frames and each id has 4 points: association IoU 2 / (4 + 4 - 2) = 1/3 for
  // all 8 TPs -> AssA 1/3, DetA 1, HOTA sqrt(1/3). CLEAR MOT: two switches -> MOTA 1 - 2/8.
  // IDF1: the best global assignment explains 2 of 4 points per id -> 2*4 / (2*4 + 4 + 4).
  const MotMetrics m = twoWalkers(4, [](int k, int t) { return ObjectId{k < 2 ? t + 1 : 2 - t}; });
  EXPECT_NEAR(m.deta, 1.0, 1e-12);
  EXPECT_NEAR(m.assa, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(m.hota, std::sqrt(1.0 / 3.0), 1e-12);
  EXPECT_NEAR(m.loca, 1.0, 1e-12);
  EXPECT_EQ(m.id_switches, 2);
  EXPECT_NEAR(m.mota, 0.75, 1e-12);
  EXPECT_NEAR(m.idf1, 0.5, 1e-12);
}

TEST(MotMetrics, NewIdHalfway) {
  // Truth 10 is tracked by hypothesis 1 in frames 0-1 and by a new hypothesis 3 in frames 2-3;
  // truth 20 by hypothesis 2 throughout. AssA: pairs (10,1) and (10,3) have IoU 2/(4+2-2) =
  // 1/2 (2 TPs each), (20,2) 4/(4+4-4) = 1 (4 TPs) -> (2*0.5 + 2*0.5 + 4) / 8 = 0.75.
  const MotMetrics m =
      twoWalkers(4, [](int k, int t) { return ObjectId{t == 1 ? 2 : (k < 2 ? 1 : 3)}; });
  EXPECT_NEAR(m.assa, 0.75, 1e-12);
  EXPECT_NEAR(m.hota, std::sqrt(0.75), 1e-12);
  EXPECT_EQ(m.id_switches, 1);
  EXPECT_NEAR(m.mota, 0.875, 1e-12);
  EXPECT_EQ(m.idtp, 6);
  EXPECT_NEAR(m.idf1, 12.0 / 16.0, 1e-12);
}

TEST(MotMetrics, ThresholdIsStrict) {
  MotAccumulator acc;
  acc.addFrame({1}, Points{V2(0, 0)}, {1}, Points{V2(0.5, 0)});   // 0.5 m: no match
  acc.addFrame({1}, Points{V2(0, 0)}, {1}, Points{V2(0.49, 0)});  // 0.49 m: match
  const MotMetrics m = acc.compute();
  EXPECT_EQ(m.matches, 1);
  EXPECT_EQ(m.false_negatives, 1);
  EXPECT_EQ(m.false_positives, 1);
  EXPECT_NEAR(m.motp, 0.49, 1e-12);
}

TEST(MotMetrics, KeepsCorrespondenceOverCloserNewcomer) {
  MotAccumulator acc;
  acc.addFrame({1}, Points{V2(0, 0)}, {1}, Points{V2(0.3, 0)});
  // Hypothesis 2 is closer, but 1-1 is still allowed: kept, 2 is a false positive.
  acc.addFrame({1}, Points{V2(0, 0)}, {1, 2}, Points{V2(0.4, 0), V2(0.05, 0)});
  // Hypothesis 1 leaves the threshold: 1-2 is a switch.
  acc.addFrame({1}, Points{V2(0, 0)}, {1, 2}, Points{V2(0.6, 0), V2(0.05, 0)});
  const MotMetrics m = acc.compute();
  EXPECT_EQ(m.matches, 3);
  EXPECT_EQ(m.false_positives, 2);
  EXPECT_EQ(m.id_switches, 1);
  EXPECT_NEAR(m.motp, (0.3 + 0.4 + 0.05) / 3.0, 1e-12);
}

TEST(MotMetrics, FragmentationsAndTrackedRatios) {
  // Truth 1 present 10 frames, matched in 0-1, 4-5 and 8: 5/10 -> partly tracked, two
  // interruptions followed by a re-match (frames 2 and 6), the final miss (9) is no
  // fragmentation. Truth 2 matched in 8 of 10 (frames 0-7) -> mostly tracked (>= 0.8).
  // Truth 3 matched in 1 of 10 -> mostly lost (< 0.2).
  MotAccumulator acc;
  const std::vector<int> t1 = {1, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  for (int k = 0; k < 10; ++k) {
    Ids hyp_ids;
    Points hyp;
    if (t1[static_cast<std::size_t>(k)] != 0) {
      hyp_ids.push_back(1);
      hyp.push_back(V2(0, 0));
    }
    if (k < 8) {
      hyp_ids.push_back(2);
      hyp.push_back(V2(10, 0));
    }
    if (k == 3) {
      hyp_ids.push_back(3);
      hyp.push_back(V2(20, 0));
    }
    acc.addFrame({1, 2, 3}, Points{V2(0, 0), V2(10, 0), V2(20, 0)}, hyp_ids, hyp);
  }
  const MotMetrics m = acc.compute();
  EXPECT_EQ(m.fragmentations, 2);
  EXPECT_EQ(m.mostly_tracked, 1);
  EXPECT_EQ(m.partly_tracked, 1);
  EXPECT_EQ(m.mostly_lost, 1);
  EXPECT_EQ(m.matches, 5 + 8 + 1);
  EXPECT_EQ(m.false_negatives, 30 - 14);
  EXPECT_EQ(m.false_positives, 0);
  EXPECT_EQ(m.id_switches, 0);
}

TEST(MotMetrics, EmptyFramesAndUndefinedRatios) {
  MotAccumulator empty;
  const MotMetrics e = empty.compute();
  EXPECT_TRUE(std::isnan(e.mota));
  EXPECT_TRUE(std::isnan(e.motp));
  EXPECT_NE(toJson(e).find("\"mota\": null"), std::string::npos);

  MotAccumulator acc;
  acc.addFrame({}, Points{}, {5}, Points{V2(1, 1)});  // only a false positive
  acc.addFrame({1}, Points{V2(0, 0)}, {}, Points{});  // only a miss
  const MotMetrics m = acc.compute();
  EXPECT_EQ(m.false_positives, 1);
  EXPECT_EQ(m.false_negatives, 1);
  EXPECT_NEAR(m.mota, 1.0 - 2.0 / 1.0, 1e-12);
  EXPECT_EQ(m.hota, 0.0);
  EXPECT_EQ(m.mostly_lost, 1);
}

TEST(MotMetrics, IgnoredTruths) {
  MotAccumulator acc;
  // Truth 2 is ignored: hypothesis 2 on it is neither a hit nor a false positive; hypothesis 3
  // on nothing is a false positive.
  acc.addFrame({1, 2}, Points{V2(0, 0), V2(3, 0)}, {1, 2, 3},
               Points{V2(0.1, 0), V2(3.1, 0), V2(6, 0)}, {false, true});
  // One hypothesis between truth 1 and ignored truth 2 (0.2 m apart), nearer to truth 1: the
  // joint matching gives it to truth 1, which is a hit.
  acc.addFrame({1, 2}, Points{V2(0, 0), V2(0.2, 0)}, {1}, Points{V2(0.05, 0)}, {false, true});
  // Nearer to the ignored truth: removed, truth 1 is missed, no false positive.
  acc.addFrame({1, 2}, Points{V2(0, 0), V2(0.2, 0)}, {1}, Points{V2(0.15, 0)}, {false, true});
  const MotMetrics m = acc.compute();
  EXPECT_EQ(m.truth_points, 3);
  EXPECT_EQ(m.truth_ids, 1);
  EXPECT_EQ(m.hypothesis_points, 3);  // 1 and 3 of frame 0, 1 of frame 1
  EXPECT_EQ(m.matches, 2);
  EXPECT_EQ(m.false_positives, 1);
  EXPECT_EQ(m.false_negatives, 1);
  EXPECT_NEAR(m.motp, (0.1 + 0.05) / 2.0, 1e-12);
  EXPECT_THROW_WITH(acc.addFrame({1}, Points{V2(0, 0)}, {}, Points{}, {false, true}),
                    InvalidArgumentError, "frame 3", "2 ignored-truth flags for 1 truth ids");
}

/// Largest sum over one-to-one truth -> hypothesis assignments of co(t, h), by enumeration.
double bruteForceIdtp(const Eigen::MatrixXd& co) {
  std::vector<char> used(static_cast<std::size_t>(co.cols()), 0);
  std::function<double(Eigen::Index)> best = [&](Eigen::Index t) -> double {
    if (t == co.rows()) return 0.0;
    double b = best(t + 1);  // truth t unassigned
    for (Eigen::Index h = 0; h < co.cols(); ++h) {
      if (used[static_cast<std::size_t>(h)]) continue;
      used[static_cast<std::size_t>(h)] = 1;
      b = std::max(b, co(t, h) + best(t + 1));
      used[static_cast<std::size_t>(h)] = 0;
    }
    return b;
  };
  return best(0);
}

TEST(MotMetrics, RandomSequencesInvariantsAndBruteForceIdf1) {
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    Rng rng(seed);
    const int nt = 1 + static_cast<int>(rng.index(4));
    const int nh = 1 + static_cast<int>(rng.index(5));
    MotAccumulator acc;
    MotAccumulator shuffled;  // same frames with the truths and hypotheses in reverse order
    // co(t, h - 100): frames in which truth t and hypothesis h are within 0.5 m.
    Eigen::MatrixXd co = Eigen::MatrixXd::Zero(nt, nh);
    for (int k = 0; k < 12; ++k) {
      Ids tid;
      Ids hid;
      Points tp;
      Points hp;
      for (int t = 0; t < nt; ++t) {
        if (rng.uniform01() < 0.2) continue;  // absent in this frame
        tid.push_back(t);
        tp.push_back(V2(rng.uniform(0.0, 1.5), rng.uniform(0.0, 1.5)));
      }
      for (int h = 0; h < nh; ++h) {
        if (rng.uniform01() < 0.3) continue;
        hid.push_back(100 + h);
        hp.push_back(V2(rng.uniform(0.0, 1.5), rng.uniform(0.0, 1.5)));
      }
      for (std::size_t i = 0; i < tid.size(); ++i) {
        for (std::size_t j = 0; j < hid.size(); ++j) {
          if ((tp[i] - hp[j]).norm() < 0.5) co(tid[i], hid[j] - 100) += 1.0;
        }
      }
      acc.addFrame(tid, tp, hid, hp);
      std::reverse(tid.begin(), tid.end());
      std::reverse(tp.begin(), tp.end());
      std::reverse(hid.begin(), hid.end());
      std::reverse(hp.begin(), hp.end());
      shuffled.addFrame(tid, tp, hid, hp);
    }
    const MotMetrics m = acc.compute();
    const MotMetrics r = shuffled.compute();
    EXPECT_EQ(m.matches + m.false_negatives, m.truth_points) << "seed " << seed;
    EXPECT_EQ(m.matches + m.false_positives, m.hypothesis_points) << "seed " << seed;
    EXPECT_EQ(m.mostly_tracked + m.partly_tracked + m.mostly_lost, m.truth_ids) << "seed " << seed;
    EXPECT_LE(m.id_switches, m.matches) << "seed " << seed;
    if (m.matches > 0) {
      EXPECT_LT(m.motp, 0.5) << "seed " << seed;
    }
    EXPECT_DOUBLE_EQ(static_cast<double>(m.idtp), bruteForceIdtp(co)) << "seed " << seed;
    EXPECT_GE(m.hota, 0.0) << "seed " << seed;
    EXPECT_LE(m.hota, 1.0) << "seed " << seed;
    // Order of the objects within a frame does not matter (no exact ties with random positions).
    EXPECT_EQ(m.matches, r.matches) << "seed " << seed;
    EXPECT_EQ(m.id_switches, r.id_switches) << "seed " << seed;
    EXPECT_EQ(m.fragmentations, r.fragmentations) << "seed " << seed;
    EXPECT_EQ(m.idtp, r.idtp) << "seed " << seed;
    EXPECT_NEAR(m.hota, r.hota, 1e-12) << "seed " << seed;
    EXPECT_NEAR(m.motp, r.motp, 1e-12) << "seed " << seed;
  }
}

TEST(MotMetrics, RejectsBadInput) {
  EXPECT_THROW_WITH(MotAccumulator(MotOptions{0.0}), InvalidArgumentError, "match_threshold", "0");
  MotOptions bad_dmax;
  bad_dmax.hota_max_distance = kNoMatch;
  EXPECT_THROW_WITH(MotAccumulator{bad_dmax}, InvalidArgumentError, "hota_max_distance", "inf");

  MotAccumulator acc;
  acc.addFrame({1}, Points{V2(0, 0)}, {1}, Points{V2(0, 0)});
  acc.addFrame({1}, Points{V2(0, 0)}, {1}, Points{V2(0, 0)});
  EXPECT_THROW_WITH(acc.addFrame({7, 7}, Points{V2(0, 0), V2(1, 1)}, {}, Points{}),
                    InvalidArgumentError, "frame 2", "duplicate truth id 7");
  EXPECT_THROW_WITH(acc.addFrame({1}, Points{V2(0, 0)}, {4, 4}, Points{V2(0, 0), V2(1, 1)}),
                    InvalidArgumentError, "frame 2", "duplicate hypothesis id 4");
  EXPECT_THROW_WITH(acc.addFrame({1}, Points{V2(std::nan(""), 0)}, {}, Points{}),
                    InvalidArgumentError, "frame 2", "truth id 1", "nan");
  EXPECT_THROW_WITH(acc.addFrame({1}, Points{}, {}, Points{}), InvalidArgumentError, "frame 2",
                    "1 truth ids but 0 truth positions");
  EXPECT_THROW_WITH(acc.addFrame({1, 2}, {3}, Eigen::MatrixXd::Zero(1, 1)), InvalidArgumentError,
                    "frame 2", "1 x 1", "2 truth");
  Eigen::MatrixXd d(1, 1);
  d(0, 0) = -0.1;
  EXPECT_THROW_WITH(acc.addFrame({1}, {3}, d), InvalidArgumentError, "frame 2", "-0.1");
  d(0, 0) = std::nan("");
  EXPECT_THROW_WITH(acc.addFrame({1}, {3}, d), InvalidArgumentError, "frame 2", "nan");
  // Rejected frames leave the accumulator unchanged.
  EXPECT_EQ(acc.frameCount(), 2);
  EXPECT_EQ(acc.compute().matches, 2);
}

TEST(MotMetrics, JsonAndSummary) {
  MotOptions o;
  o.match_threshold = kNoMatch;
  MotAccumulator acc(o);
  addWorkedExample(acc);
  const MotMetrics m = acc.compute();
  const std::string json = toJson(m);
  EXPECT_NE(json.find("\"mota\": 0.5,"), std::string::npos) << json;
  EXPECT_NE(json.find("\"motp\": 0.34,"), std::string::npos) << json;
  EXPECT_NE(json.find("\"id_switches\": 1,"), std::string::npos) << json;
  EXPECT_NE(json.find("\"match_threshold\": null,"), std::string::npos) << json;  // +inf
  EXPECT_NE(json.find("\"alphas\": [0.05, 0.1, 0.15"), std::string::npos) << json;
  EXPECT_EQ(json.front(), '{');
  EXPECT_EQ(json.substr(json.size() - 2), "}\n");
  const std::string line = summaryLine(m);
  EXPECT_NE(line.find("MOTA 0.500 MOTP 0.340 m IDF1 0.833"), std::string::npos) << line;
  EXPECT_NE(line.find("FP 1 FN 1 IDSW 1 Frag 1 MT 1 PT 1 ML 0 GT 6 matches 5"), std::string::npos)
      << line;
}

}  // namespace
}  // namespace safemanip
