#include "safemanip/tracking/assignment.hpp"

#include <cmath>
#include <new>
#include <utility>

#include "safemanip/core/error.hpp"

namespace safemanip {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

AssignmentSolver::AssignmentSolver(int max_rows, int max_cols) { reserve(max_rows, max_cols); }

void AssignmentSolver::reserve(int max_rows, int max_cols) {
  SAFEMANIP_CHECK(max_rows >= 0 && max_cols >= 0, InvalidArgumentError,
                  "AssignmentSolver::reserve: negative size ", max_rows, " x ", max_cols);
  if (!grow(max_rows, max_cols)) throw std::bad_alloc();
}

bool AssignmentSolver::grow(int rows, int cols) noexcept {
  const auto r = static_cast<std::size_t>(rows);
  const auto c = static_cast<std::size_t>(cols);
  const std::size_t n = r < c ? r : c;
  const std::size_t m = r < c ? c : r;
  try {
    if (row_to_col_.capacity() < r) row_to_col_.reserve(r);
    if (col_to_row_.capacity() < c) col_to_row_.reserve(c);
    if (work_.size() < n * m) work_.resize(n * m);
    if (u_.size() < n) {
      u_.resize(n);
      col4row_.resize(n);
      sr_.resize(n);
    }
    if (v_.size() < m) {
      v_.resize(m);
      shortest_.resize(m);
      path_.resize(m);
      row4col_.resize(m);
      remaining_.resize(m);
      sc_.resize(m);
    }
  } catch (...) {
    return false;
  }
  return true;
}

Status AssignmentSolver::solve(const Eigen::Ref<const Eigen::MatrixXd>& cost,
                               const AssignmentOptions& options) noexcept {
  if (cost.rows() > std::numeric_limits<int>::max() ||
      cost.cols() > std::numeric_limits<int>::max()) {
    return Status::kInvalidInput;
  }
  return solveImpl(
      static_cast<int>(cost.rows()), static_cast<int>(cost.cols()),
      [&cost](int i, int j) { return cost(i, j); }, options);
}

Status AssignmentSolver::solve(const double* cost, int rows, int cols,
                               const AssignmentOptions& options) noexcept {
  if (rows < 0 || cols < 0) return Status::kInvalidInput;
  if (cost == nullptr && rows > 0 && cols > 0) return Status::kInvalidInput;
  const auto stride = static_cast<std::size_t>(cols);
  return solveImpl(
      rows, cols,
      [cost, stride](int i, int j) {
        return cost[static_cast<std::size_t>(i) * stride + static_cast<std::size_t>(j)];
      },
      options);
}

template <typename At>
Status AssignmentSolver::solveImpl(int rows, int cols, const At& at,
                                   const AssignmentOptions& options) noexcept {
  if (std::isnan(options.gate) || std::isnan(options.unmatched_cost)) return Status::kInvalidInput;
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      const double c = at(i, j);
      if (std::isnan(c) || c == -kInf) return Status::kInvalidInput;
    }
  }
  if (!grow(rows, cols)) return Status::kInvalidInput;

  // Reduction to a complete problem with lexicographic costs (see the file comment).
  // kMaxMatchesMinCost: allowed pairs cost (0, c), forbidden ones (1, 0); minimising first the
  // number of forbidden pairs in a full matching maximises the number of allowed ones.
  // kMinCostWithUnmatchedCost: sum(matched c) + u * (#unmatched rows + #unmatched cols) equals
  // sum(matched (c - 2u)) + u * (rows + cols), so pairs with c < 2u cost (0, c - 2u) and all
  // others (0, 0), i.e. "unmatched"; every partial matching extends to a full one with zeros.
  const double two_u = 2.0 * options.unmatched_cost;
  const bool lexicographic = options.mode == AssignmentMode::kMaxMatchesMinCost || !(two_u < kInf);
  const auto allowed = [&options](double c) { return c < kInf && c <= options.gate; };
  const auto counts = [&](double c) {  // is the pair a match when the kernel uses it?
    return allowed(c) && (lexicographic || c < two_u);
  };

  const bool transposed = rows > cols;
  const int n = transposed ? cols : rows;
  const int m = transposed ? rows : cols;
  const auto un = static_cast<std::size_t>(n);
  const auto um = static_cast<std::size_t>(m);
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < m; ++b) {
      const double c = transposed ? at(b, a) : at(a, b);
      Lex& w = work_[static_cast<std::size_t>(a) * um + static_cast<std::size_t>(b)];
      if (lexicographic) {
        w = allowed(c) ? Lex{0.0, c} : Lex{1.0, 0.0};
      } else {
        w = counts(c) ? Lex{0.0, c - two_u} : Lex{0.0, 0.0};
      }
    }
  }
  runLsap(n, m);

  rows_ = rows;
  cols_ = cols;
  row_to_col_.assign(static_cast<std::size_t>(rows), kUnmatched);
  col_to_row_.assign(static_cast<std::size_t>(cols), kUnmatched);
  matches_ = 0;
  matched_cost_ = 0.0;
  for (std::size_t a = 0; a < un; ++a) {
    const int b = col4row_[a];
    const int i = transposed ? b : static_cast<int>(a);
    const int j = transposed ? static_cast<int>(a) : b;
    const double c = at(i, j);
    if (!counts(c)) continue;
    row_to_col_[static_cast<std::size_t>(i)] = j;
    col_to_row_[static_cast<std::size_t>(j)] = i;
    ++matches_;
    matched_cost_ += c;
  }
  return Status::kSuccess;
}

void AssignmentSolver::runLsap(int n, int m) noexcept {
  const auto un = static_cast<std::size_t>(n);
  const auto um = static_cast<std::size_t>(m);
  const Lex inf{kInf, kInf};
  const auto less = [](const Lex& a, const Lex& b) {
    return a.k < b.k || (a.k == b.k && a.c < b.c);
  };
  const auto equal = [](const Lex& a, const Lex& b) { return a.k == b.k && a.c == b.c; };
  const auto add = [](const Lex& a, const Lex& b) { return Lex{a.k + b.k, a.c + b.c}; };
  const auto sub = [](const Lex& a, const Lex& b) { return Lex{a.k - b.k, a.c - b.c}; };

  for (std::size_t a = 0; a < un; ++a) {
    u_[a] = Lex{};
    col4row_[a] = kUnmatched;
  }
  for (std::size_t b = 0; b < um; ++b) {
    v_[b] = Lex{};
    row4col_[b] = kUnmatched;
  }

  for (int cur_row = 0; cur_row < n; ++cur_row) {
    // Dijkstra over the columns from cur_row on reduced costs (all >= 0 by the duals).
    Lex min_val{};
    std::size_t num_remaining = um;
    for (std::size_t it = 0; it < um; ++it) remaining_[it] = static_cast<int>(um - it - 1);
    for (std::size_t a = 0; a < un; ++a) sr_[a] = 0;
    for (std::size_t b = 0; b < um; ++b) {
      sc_[b] = 0;
      shortest_[b] = inf;
    }
    int sink = kUnmatched;
    auto i = static_cast<std::size_t>(cur_row);
    while (sink == kUnmatched) {
      std::size_t index = 0;
      Lex lowest = inf;
      sr_[i] = 1;
      for (std::size_t it = 0; it < num_remaining; ++it) {
        const auto j = static_cast<std::size_t>(remaining_[it]);
        const Lex r = sub(sub(add(min_val, work_[i * um + j]), u_[i]), v_[j]);
        if (less(r, shortest_[j])) {
          path_[j] = static_cast<int>(i);
          shortest_[j] = r;
        }
        if (less(shortest_[j], lowest) ||
            (equal(shortest_[j], lowest) && row4col_[j] == kUnmatched)) {
          lowest = shortest_[j];
          index = it;
        }
      }
      // The problem is complete and finite, so a column is always reached.
      min_val = lowest;
      const auto j = static_cast<std::size_t>(remaining_[index]);
      if (row4col_[j] == kUnmatched) {
        sink = static_cast<int>(j);
      } else {
        i = static_cast<std::size_t>(row4col_[j]);
      }
      sc_[j] = 1;
      remaining_[index] = remaining_[--num_remaining];
    }

    // Dual update.
    u_[static_cast<std::size_t>(cur_row)] = add(u_[static_cast<std::size_t>(cur_row)], min_val);
    for (std::size_t a = 0; a < un; ++a) {
      if (sr_[a] != 0 && a != static_cast<std::size_t>(cur_row)) {
        const auto b = static_cast<std::size_t>(col4row_[a]);
        u_[a] = add(u_[a], sub(min_val, shortest_[b]));
      }
    }
    for (std::size_t b = 0; b < um; ++b) {
      if (sc_[b] != 0) v_[b] = sub(v_[b], sub(min_val, shortest_[b]));
    }

    // Augment along the path back to cur_row.
    auto j = static_cast<std::size_t>(sink);
    while (true) {
      const int r = path_[j];
      row4col_[j] = r;
      const int previous = col4row_[static_cast<std::size_t>(r)];
      col4row_[static_cast<std::size_t>(r)] = static_cast<int>(j);
      if (r == cur_row) break;
      j = static_cast<std::size_t>(previous);
    }
  }
}

}  // namespace safemanip
