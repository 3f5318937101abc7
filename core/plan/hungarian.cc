#include "core/plan/hungarian.h"

#include <algorithm>
#include <cassert>
#include <limits>

namespace swan::plan {

std::vector<int> SolveAssignment(const std::vector<double>& cost, int rows, int cols) {
  assert(rows <= cols);
  assert(static_cast<long long>(cost.size()) == static_cast<long long>(rows) * cols);
  const double inf = std::numeric_limits<double>::infinity();
  // 1-based arrays; column 0 is the virtual start of each augmenting path.
  std::vector<double> u(static_cast<std::size_t>(rows) + 1, 0.0);
  std::vector<double> v(static_cast<std::size_t>(cols) + 1, 0.0);
  std::vector<int> match(static_cast<std::size_t>(cols) + 1, 0);  // column -> row
  std::vector<int> way(static_cast<std::size_t>(cols) + 1, 0);
  std::vector<double> minv(static_cast<std::size_t>(cols) + 1);
  std::vector<char> used(static_cast<std::size_t>(cols) + 1);
  auto at = [&](int r, int c) {
    return cost[static_cast<std::size_t>(r - 1) * static_cast<std::size_t>(cols) +
                static_cast<std::size_t>(c - 1)];
  };
  // Row reduction and a greedy start: u_i = min_j c_ij with v = 0 is dual feasible (and keeps
  // v <= 0, which the rectangular problem's dual needs); a row whose cheapest column is still free
  // takes it (a tight edge). Only the remaining rows need augmenting paths, which on the planner's
  // geometric costs saves most of the work.
  std::vector<char> row_done(static_cast<std::size_t>(rows) + 1, 0);
  for (int i = 1; i <= rows; ++i) {
    int best = 1;
    for (int j = 2; j <= cols; ++j) {
      if (at(i, j) < at(i, best)) best = j;
    }
    u[static_cast<std::size_t>(i)] = at(i, best);
    if (match[static_cast<std::size_t>(best)] == 0) {
      match[static_cast<std::size_t>(best)] = i;
      row_done[static_cast<std::size_t>(i)] = 1;
    }
  }
  for (int i = 1; i <= rows; ++i) {
    if (row_done[static_cast<std::size_t>(i)]) continue;
    match[0] = i;
    int j0 = 0;
    std::fill(minv.begin(), minv.end(), inf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[static_cast<std::size_t>(j0)] = 1;
      const int i0 = match[static_cast<std::size_t>(j0)];
      double delta = inf;
      int j1 = 0;
      // Raw row and array pointers: this loop is the whole cost of the algorithm.
      const double* row =
          cost.data() + static_cast<std::size_t>(i0 - 1) * static_cast<std::size_t>(cols) - 1;
      const double ui = u[static_cast<std::size_t>(i0)];
      double* pv = v.data();
      double* pmin = minv.data();
      int* pway = way.data();
      const char* pused = used.data();
      for (int j = 1; j <= cols; ++j) {
        if (pused[j]) continue;
        const double cur = row[j] - ui - pv[j];
        if (cur < pmin[j]) {
          pmin[j] = cur;
          pway[j] = j0;
        }
        if (pmin[j] < delta) {
          delta = pmin[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= cols; ++j) {
        if (pused[j]) {
          u[static_cast<std::size_t>(match[static_cast<std::size_t>(j)])] += delta;
          pv[j] -= delta;
        } else {
          pmin[j] -= delta;
        }
      }
      j0 = j1;
    } while (match[static_cast<std::size_t>(j0)] != 0);
    do {
      const int j1 = way[static_cast<std::size_t>(j0)];
      match[static_cast<std::size_t>(j0)] = match[static_cast<std::size_t>(j1)];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> assignment(static_cast<std::size_t>(rows), -1);
  for (int j = 1; j <= cols; ++j) {
    if (match[static_cast<std::size_t>(j)] != 0) {
      assignment[static_cast<std::size_t>(match[static_cast<std::size_t>(j)] - 1)] = j - 1;
    }
  }
  return assignment;
}

}  // namespace swan::plan
