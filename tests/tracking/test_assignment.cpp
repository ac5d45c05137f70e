// Tests of the optimal rectangular assignment: hand-solved cases, both modes against brute
// force over all partial matchings, invalid input, buffer reuse and a 50 x 50 timing.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "common/allocation_counter.hpp"
#include "common/test_helpers.hpp"
#include "safemanip/core/error.hpp"
#include "safemanip/core/random.hpp"
#include "safemanip/tracking/assignment.hpp"

namespace safemanip {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kU = AssignmentSolver::kUnmatched;

TEST(Assignment, ClassicSquareByHand) {
  // The 6 permutations (column of rows 0, 1, 2) by hand: (0,1,2) 4+0+2 = 6, (0,2,1) 4+5+2 = 11,
  // (1,0,2) 1+2+2 = 5, (1,2,0) 1+5+3 = 9, (2,0,1) 3+2+2 = 7, (2,1,0) 3+0+3 = 6: the minimum is 5.
  Eigen::Matrix3d c;
  c << 4, 1, 3,  //
      2, 0, 5,   //
      3, 2, 2;
  AssignmentSolver s;
  ASSERT_EQ(s.solve(c), Status::kSuccess);
  EXPECT_EQ(s.matchCount(), 3);
  EXPECT_DOUBLE_EQ(s.matchedCost(), 5.0);
  EXPECT_EQ(s.rowToCol(), (std::vector<int>{1, 0, 2}));
  EXPECT_EQ(s.colToRow(), (std::vector<int>{1, 0, 2}));
}

TEST(Assignment, RectangularBothOrientations) {
  // 2 x 3: row 0 prefers column 2 (1), row 1 column 2 too (0.5); best: row0->0 (2) + row1->2
  // (0.5) = 2.5 versus row0->2 (1) + row1->0 (3) = 4, row0->1 (4)+...; column 1 stays free.
  Eigen::MatrixXd c(2, 3);
  c << 2, 4, 1,  //
      3, 6, 0.5;
  AssignmentSolver s;
  ASSERT_EQ(s.solve(c), Status::kSuccess);
  EXPECT_EQ(s.rowToCol(), (std::vector<int>{0, 2}));
  EXPECT_EQ(s.colToRow(), (std::vector<int>{0, kU, 1}));
  EXPECT_DOUBLE_EQ(s.matchedCost(), 2.5);
  const Eigen::MatrixXd ct = c.transpose();
  ASSERT_EQ(s.solve(ct), Status::kSuccess);
  EXPECT_EQ(s.rowToCol(), (std::vector<int>{0, kU, 1}));
  EXPECT_DOUBLE_EQ(s.matchedCost(), 2.5);
}

TEST(Assignment, ForbiddenPairsAndGate) {
  // Row 1 has no allowed partner; rows 0 and 2 both want column 0 only... row 2 may also take
  // column 1. Maximum matching: row0->0, row2->1 (2 matches, cost 1 + 7 = 8), even though
  // row2->0 alone is cheaper (0.5).
  Eigen::Matrix3d c;
  c << 1, kInf, kInf,    //
      kInf, kInf, kInf,  //
      0.5, 7, kInf;
  AssignmentSolver s;
  ASSERT_EQ(s.solve(c), Status::kSuccess);
  EXPECT_EQ(s.rowToCol(), (std::vector<int>{0, kU, 1}));
  EXPECT_EQ(s.matchCount(), 2);
  EXPECT_DOUBLE_EQ(s.matchedCost(), 8.0);
  // A gate of 5 forbids the 7: only one of rows 0 and 2 can have column 0; the cheaper is row 2.
  AssignmentOptions gated;
  gated.gate = 5.0;
  ASSERT_EQ(s.solve(c, gated), Status::kSuccess);
  EXPECT_EQ(s.rowToCol(), (std::vector<int>{kU, kU, 0}));
  EXPECT_DOUBLE_EQ(s.matchedCost(), 0.5);
  // Everything forbidden.
  const Eigen::Matrix2d none = Eigen::Matrix2d::Constant(kInf);
  ASSERT_EQ(s.solve(none), Status::kSuccess);
  EXPECT_EQ(s.matchCount(), 0);
  EXPECT_EQ(s.rowToCol(), (std::vector<int>{kU, kU}));
}

TEST(Assignment, UnmatchedCostModeByHand) {
  // unmatched cost 1 per row and per column: a pair is worth matching only below 2.
  // Pairs (0,0)=1.5 and (1,1)=2.5: matching (0,0) saves 0.5, (1,1) would lose 0.5.
  // Alternative (0,1)=0.2 with (1,0)=1.7: 1.9 < 1.5 + 2 = 3.5 -> both matched is best.
  Eigen::Matrix2d c;
  c << 1.5, 0.2,  //
      1.7, 2.5;
  AssignmentOptions o;
  o.mode = AssignmentMode::kMinCostWithUnmatchedCost;
  o.unmatched_cost = 1.0;
  AssignmentSolver s;
  ASSERT_EQ(s.solve(c, o), Status::kSuccess);
  EXPECT_EQ(s.rowToCol(), (std::vector<int>{1, 0}));
  EXPECT_NEAR(s.matchedCost(), 1.9, 1e-12);
  // Raise (1,0) to 2.1: now only (0,1) pays: 0.2 + 2 unmatched = 2.2 versus 1.5 + 2 (row 1,
  // column 1 unmatched) = 3.5 versus 2.3 for both.
  c(1, 0) = 2.1;
  ASSERT_EQ(s.solve(c, o), Status::kSuccess);
  EXPECT_EQ(s.rowToCol(), (std::vector<int>{1, kU}));
  EXPECT_NEAR(s.matchedCost(), 0.2, 1e-12);
  // The max-matches mode matches both.
  ASSERT_EQ(s.solve(c), Status::kSuccess);
  EXPECT_EQ(s.matchCount(), 2);
  EXPECT_NEAR(s.matchedCost(), 2.3, 1e-12);
}

/// Best objective over all partial matchings of allowed pairs.
struct BruteForce {
  const Eigen::MatrixXd& c;
  AssignmentOptions o;
  std::vector<char> used;
  int best_count = -1;
  double best_cost = kInf;   // matched cost of the best (kMaxMatchesMinCost)
  double best_total = kInf;  // matched + unmatched cost (kMinCostWithUnmatchedCost)

  bool allowed(int i, int j) const { return c(i, j) < kInf && c(i, j) <= o.gate; }

  void run(int row, int count, double cost) {
    if (row == c.rows()) {
      if (count > best_count || (count == best_count && cost < best_cost)) {
        best_count = count;
        best_cost = cost;
      }
      const double total =
          cost + o.unmatched_cost * static_cast<double>(c.rows() + c.cols() - 2 * count);
      best_total = std::min(best_total, total);
      return;
    }
    run(row + 1, count, cost);
    for (int j = 0; j < c.cols(); ++j) {
      if (used[static_cast<std::size_t>(j)] || !allowed(row, j)) continue;
      used[static_cast<std::size_t>(j)] = 1;
      run(row + 1, count + 1, cost + c(row, j));
      used[static_cast<std::size_t>(j)] = 0;
    }
  }
};

/// Checks that the solver's result is a valid matching of allowed pairs with the reported cost.
void expectConsistent(const AssignmentSolver& s, const Eigen::MatrixXd& c,
                      const AssignmentOptions& o, std::uint64_t seed) {
  ASSERT_EQ(s.rowToCol().size(), static_cast<std::size_t>(c.rows())) << "seed " << seed;
  ASSERT_EQ(s.colToRow().size(), static_cast<std::size_t>(c.cols())) << "seed " << seed;
  int count = 0;
  double cost = 0.0;
  for (int i = 0; i < c.rows(); ++i) {
    const int j = s.colOf(i);
    if (j == kU) continue;
    ASSERT_GE(j, 0) << "seed " << seed;
    ASSERT_LT(j, c.cols()) << "seed " << seed;
    EXPECT_EQ(s.rowOf(j), i) << "seed " << seed;
    EXPECT_TRUE(c(i, j) < kInf && c(i, j) <= o.gate) << "seed " << seed;
    ++count;
    cost += c(i, j);
  }
  int col_count = 0;
  for (int j = 0; j < c.cols(); ++j) col_count += s.rowOf(j) != kU ? 1 : 0;
  EXPECT_EQ(col_count, count) << "seed " << seed;
  EXPECT_EQ(s.matchCount(), count) << "seed " << seed;
  EXPECT_NEAR(s.matchedCost(), cost, 1e-9) << "seed " << seed;
}

TEST(Assignment, MatchesBruteForceOnRandomMatrices) {
  AssignmentSolver s;  // one workspace for all sizes: growing and shrinking
  int cases = 0;
  for (std::uint64_t seed = 1; seed <= 600; ++seed) {
    Rng rng(seed);
    // Mostly small; every 10th case up to 7 x 7.
    const int max_side = seed % 10 == 0 ? 8 : 6;
    const auto rows = static_cast<int>(rng.index(static_cast<std::uint64_t>(max_side)));
    const auto cols = static_cast<int>(rng.index(static_cast<std::uint64_t>(max_side)));
    const double forbidden = rng.uniform(0.0, 0.6);
    const bool integer = rng.uniform01() < 0.3;  // many ties
    Eigen::MatrixXd c(rows, cols);
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < cols; ++j) {
        if (rng.uniform01() < forbidden) {
          c(i, j) = kInf;
        } else {
          c(i, j) = integer ? static_cast<double>(rng.index(5)) - 1.0 : rng.uniform(-1.0, 3.0);
        }
      }
    }
    AssignmentOptions o;
    if (rng.uniform01() < 0.3) o.gate = rng.uniform(0.0, 2.0);

    BruteForce bf{c, o, std::vector<char>(static_cast<std::size_t>(cols), 0)};
    bf.run(0, 0, 0.0);
    ASSERT_EQ(s.solve(c, o), Status::kSuccess) << "seed " << seed;
    expectConsistent(s, c, o, seed);
    EXPECT_EQ(s.matchCount(), bf.best_count) << "seed " << seed;
    EXPECT_NEAR(s.matchedCost(), bf.best_cost, 1e-9) << "seed " << seed;

    AssignmentOptions ou = o;
    ou.mode = AssignmentMode::kMinCostWithUnmatchedCost;
    ou.unmatched_cost = rng.uniform(-0.2, 1.5);
    BruteForce bu{c, ou, std::vector<char>(static_cast<std::size_t>(cols), 0)};
    bu.run(0, 0, 0.0);
    ASSERT_EQ(s.solve(c, ou), Status::kSuccess) << "seed " << seed;
    expectConsistent(s, c, ou, seed);
    const double total = s.matchedCost() + ou.unmatched_cost * (rows + cols - 2 * s.matchCount());
    EXPECT_NEAR(total, bu.best_total, 1e-9) << "seed " << seed;

    // Row-major array interface gives the same optimum.
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rm = c;
    ASSERT_EQ(s.solve(rm.data(), rows, cols, o), Status::kSuccess) << "seed " << seed;
    EXPECT_EQ(s.matchCount(), bf.best_count) << "seed " << seed;
    EXPECT_NEAR(s.matchedCost(), bf.best_cost, 1e-9) << "seed " << seed;
    ++cases;
  }
  EXPECT_EQ(cases, 600);
}

TEST(Assignment, InfiniteUnmatchedCostIsMaxMatches) {
  Eigen::Matrix2d c;
  c << 0.0, 10.0,  //
      kInf, 50.0;
  AssignmentOptions o;
  o.mode = AssignmentMode::kMinCostWithUnmatchedCost;  // unmatched_cost defaults to +inf
  AssignmentSolver s;
  ASSERT_EQ(s.solve(c, o), Status::kSuccess);
  EXPECT_EQ(s.rowToCol(), (std::vector<int>{0, 1}));
  EXPECT_DOUBLE_EQ(s.matchedCost(), 50.0);
}

TEST(Assignment, InvalidInputKeepsPreviousResult) {
  AssignmentSolver s;
  Eigen::Matrix2d c;
  c << 1, 2,  //
      2, 1;
  ASSERT_EQ(s.solve(c), Status::kSuccess);
  const std::vector<int> before = s.rowToCol();

  Eigen::Matrix3d bad = Eigen::Matrix3d::Ones();
  bad(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(s.solve(bad), Status::kInvalidInput);
  bad(1, 2) = -kInf;
  EXPECT_EQ(s.solve(bad), Status::kInvalidInput);
  AssignmentOptions o;
  o.gate = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(s.solve(c, o), Status::kInvalidInput);
  o = AssignmentOptions{};
  o.unmatched_cost = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(s.solve(c, o), Status::kInvalidInput);
  const double data[4] = {1, 2, 3, 4};
  EXPECT_EQ(s.solve(data, -1, 2), Status::kInvalidInput);
  EXPECT_EQ(s.solve(data, 2, -3), Status::kInvalidInput);
  EXPECT_EQ(s.solve(nullptr, 2, 2), Status::kInvalidInput);

  EXPECT_EQ(s.rows(), 2);
  EXPECT_EQ(s.cols(), 2);
  EXPECT_EQ(s.rowToCol(), before);
  EXPECT_DOUBLE_EQ(s.matchedCost(), 2.0);

  // Empty problems are valid.
  EXPECT_EQ(s.solve(nullptr, 0, 3), Status::kSuccess);
  EXPECT_EQ(s.matchCount(), 0);
  EXPECT_EQ(s.colToRow(), (std::vector<int>{kU, kU, kU}));
  EXPECT_THROW_WITH(AssignmentSolver(-1, 3), InvalidArgumentError, "negative size", "-1");
}

TEST(Assignment, ReservedBuffersAreReused) {
  AssignmentSolver s(50, 50);
  Rng rng(7);
  Eigen::MatrixXd c = Eigen::MatrixXd::NullaryExpr(50, 50, [&rng]() { return rng.uniform01(); });
  ASSERT_EQ(s.solve(c), Status::kSuccess);
  const int* rows_data = s.rowToCol().data();
  const int* cols_data = s.colToRow().data();
  for (int n = 1; n <= 50; n += 7) {
    ASSERT_EQ(s.solve(c.topLeftCorner(n, 50 - n)), Status::kSuccess);
    EXPECT_EQ(s.matchCount(), std::min(n, 50 - n));
    EXPECT_EQ(s.rowToCol().data(), rows_data);
    EXPECT_EQ(s.colToRow().data(), cols_data);
  }
}

TEST(Assignment, NoAllocationAfterWarmUp) {
  Rng rng(11);
  const Eigen::MatrixXd big = Eigen::MatrixXd::NullaryExpr(
      30, 40, [&rng]() { return rng.uniform01() < 0.3 ? kInf : rng.uniform(0.0, 5.0); });
  const Eigen::MatrixXd tall = big.transpose();
  const Eigen::MatrixXd small = big.topLeftCorner(10, 10);
  AssignmentOptions gated;
  gated.gate = 2.0;
  AssignmentOptions unmatched;
  unmatched.mode = AssignmentMode::kMinCostWithUnmatchedCost;
  unmatched.unmatched_cost = 1.0;

  AssignmentSolver warmed;
  ASSERT_EQ(warmed.solve(big), Status::kSuccess);  // warm-up: sizes the buffers for both shapes
  ASSERT_EQ(warmed.solve(tall), Status::kSuccess);
  AssignmentSolver reserved(40, 40);
  const long before = test::allocationCount();
  for (AssignmentSolver* s : {&warmed, &reserved}) {
    EXPECT_EQ(s->solve(big), Status::kSuccess);
    EXPECT_EQ(s->solve(tall, gated), Status::kSuccess);
    EXPECT_EQ(s->solve(small, unmatched), Status::kSuccess);
    EXPECT_EQ(s->solve(big.data(), 30, 40, unmatched), Status::kSuccess);
  }
  const long after = test::allocationCount();
  void* probe = ::operator new(sizeof(int));  // the counter itself works (a call, not elidable)
  const long after_probe = test::allocationCount();
  ::operator delete(probe);
  EXPECT_EQ(after - before, 0) << "solve() allocated after warm-up";
  EXPECT_EQ(after_probe, after + 1);
}

TEST(Assignment, Timing50x50) {
  // Sanity figure only (no assertion on time): random 50 x 50 with 20 % forbidden pairs.
  AssignmentSolver s(50, 50);
  Rng rng(42);
  Eigen::MatrixXd c = Eigen::MatrixXd::NullaryExpr(
      50, 50, [&rng]() { return rng.uniform01() < 0.2 ? kInf : rng.uniform(0.0, 10.0); });
  ASSERT_EQ(s.solve(c), Status::kSuccess);
  const int reps = 200;
  const auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < reps; ++r) ASSERT_EQ(s.solve(c), Status::kSuccess);
  const auto t1 = std::chrono::steady_clock::now();
  const double us = std::chrono::duration<double, std::micro>(t1 - t0).count() / reps;
  std::printf("[ timing ] 50 x 50 assignment: %.1f us per solve (%d matches)\n", us,
              s.matchCount());
  EXPECT_EQ(s.matchCount(), 50);  // with 80 % of pairs allowed a perfect matching exists
}

}  // namespace
}  // namespace safemanip
