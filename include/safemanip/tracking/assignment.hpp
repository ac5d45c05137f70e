#pragma once
/// @file
/// Optimal rectangular assignment (linear sum assignment) with forbidden pairs, for data
/// association in tracking and for the matching steps of the tracking metrics.
///
/// Algorithm: the shortest augmenting path method of Jonker and Volgenant ("A shortest augmenting
/// path algorithm for dense and sparse linear assignment problems", Computing 38, 1987) in the
/// rectangular form of Crouse ("On implementing 2D rectangular assignment algorithms", IEEE
/// Trans. Aerospace and Electronic Systems 52(4), 2016): one Dijkstra search per row of the
/// smaller side with dual variables, O(n^2 m) for an n x m matrix with n <= m.
///
/// Forbidden pairs are handled exactly, without a large finite stand-in: both modes are reduced
/// to a complete n x m problem whose costs are lexicographic pairs (number of forbidden pairs
/// used, cost), which the algorithm minimises as it would plain numbers; the pairs that the
/// reduction marks as "not a match" are dropped from the result.

#include <Eigen/Core>
#include <limits>
#include <vector>

#include "safemanip/core/status.hpp"

namespace safemanip {

/// What the solver optimises. A pair (row i, column j) is *allowed* if its cost is finite and
/// not above the gate; a matching uses allowed pairs only, each row and column at most once.
enum class AssignmentMode {
  /// Maximise the number of matched pairs; among the matchings with that many pairs, minimise
  /// the total cost. Rows and columns stay unmatched only when no matching of maximum size can
  /// use them. Without forbidden pairs this is the classic rectangular assignment
  /// (min(rows, cols) pairs of least total cost). CLEAR MOT uses this mode with the match
  /// threshold as the gate (every allowed pair has cost <= threshold).
  kMaxMatchesMinCost,
  /// Minimise the total cost of the matched pairs plus `unmatched_cost` for every row and every
  /// column left unmatched (the non-assignment cost of a tracker's association step). A pair is
  /// worth matching only if its cost is below 2 * unmatched_cost, so this mode may leave a row
  /// and a column unmatched although the pair between them is allowed. With an infinite
  /// unmatched_cost it becomes kMaxMatchesMinCost.
  kMinCostWithUnmatchedCost,
};

/// Options of one solve.
struct AssignmentOptions {
  AssignmentMode mode = AssignmentMode::kMaxMatchesMinCost;
  /// Pairs with a cost above the gate are forbidden (same unit as the costs); +inf for none.
  double gate = std::numeric_limits<double>::infinity();
  /// Cost of leaving one row or one column unmatched, for kMinCostWithUnmatchedCost
  /// (same unit as the costs); ignored by kMaxMatchesMinCost. Must not be NaN.
  double unmatched_cost = std::numeric_limits<double>::infinity();
};

/// Workspace and result of optimal rectangular assignments, reused across calls.
///
/// Costs may be any finite numbers (negative too); +inf marks a forbidden pair; NaN and -inf are
/// invalid input. solve() is noexcept and allocates only when it meets a larger matrix than
/// before (or never, after reserve()); its results stay valid until the next successful
/// solve(). Not thread-safe: one solver per thread.
class AssignmentSolver {
 public:
  /// Marks a row or column without a partner.
  static constexpr int kUnmatched = -1;

  AssignmentSolver() = default;
  /// Sizes the buffers for matrices of up to `max_rows` x `max_cols`, so that solve() never
  /// allocates for them. @throws InvalidArgumentError for negative sizes.
  AssignmentSolver(int max_rows, int max_cols);

  /// Sizes the buffers for matrices of up to `max_rows` x `max_cols`.
  /// @throws InvalidArgumentError for negative sizes.
  void reserve(int max_rows, int max_cols);

  /// Solves the assignment for `cost` (rows x cols, entry (i, j) = cost of pairing row i with
  /// column j). Empty matrices are valid (nothing is matched).
  /// @return kSuccess; kInvalidInput (previous result kept) if `cost` holds NaN or -inf, the
  /// gate or unmatched cost is NaN, or the buffers cannot grow.
  Status solve(const Eigen::Ref<const Eigen::MatrixXd>& cost,
               const AssignmentOptions& options = {}) noexcept;

  /// Same for a row-major array: entry (i, j) at `cost[i * cols + j]`.
  /// @return kInvalidInput (previous result kept) also for negative sizes or a null pointer
  /// with a non-empty size.
  Status solve(const double* cost, int rows, int cols,
               const AssignmentOptions& options = {}) noexcept;

  /// Rows and columns of the last successful solve.
  int rows() const noexcept { return rows_; }
  int cols() const noexcept { return cols_; }
  /// Column matched to each row (kUnmatched if none); size rows().
  const std::vector<int>& rowToCol() const noexcept { return row_to_col_; }
  /// Row matched to each column (kUnmatched if none); size cols().
  const std::vector<int>& colToRow() const noexcept { return col_to_row_; }
  /// Column matched to row i, or kUnmatched.
  int colOf(int row) const noexcept { return row_to_col_[static_cast<std::size_t>(row)]; }
  /// Row matched to column j, or kUnmatched.
  int rowOf(int col) const noexcept { return col_to_row_[static_cast<std::size_t>(col)]; }
  /// Number of matched pairs.
  int matchCount() const noexcept { return matches_; }
  /// Sum of the costs of the matched pairs (without unmatched costs).
  double matchedCost() const noexcept { return matched_cost_; }

 private:
  /// Lexicographic cost: first the number of forbidden pairs used, then the cost.
  struct Lex {
    double k = 0.0;
    double c = 0.0;
  };

  template <typename At>
  Status solveImpl(int rows, int cols, const At& at, const AssignmentOptions& options) noexcept;
  bool grow(int rows, int cols) noexcept;
  /// Runs the shortest augmenting path on work_ (n x m, n <= m, row-major); fills col4row_.
  void runLsap(int n, int m) noexcept;

  int rows_ = 0;
  int cols_ = 0;
  int matches_ = 0;
  double matched_cost_ = 0.0;
  std::vector<int> row_to_col_;
  std::vector<int> col_to_row_;

  // Workspace of the kernel (sized by grow()).
  std::vector<Lex> work_;  ///< n x m reduced problem, row-major
  std::vector<Lex> u_, v_, shortest_;
  std::vector<int> path_, col4row_, row4col_, remaining_;
  std::vector<char> sr_, sc_;
};

}  // namespace safemanip
