// A plain C++ front end to LEMON's network simplex (min-cost flow with integer costs).
//
// LEMON 1.3 does not compile as C++20 and clashes with macros of other libraries, so its only
// user is min_cost_flow.cc, compiled as C++17 with LEMON's headers first. This header uses the
// standard library only.
#pragma once

#include <cstdint>
#include <vector>

namespace swan::plan {

struct FlowArc {
  int from = 0;
  int to = 0;
  std::int64_t capacity = 1;  // >= 0
  std::int64_t cost = 0;      // any sign; exact integers
};

struct FlowNetwork {
  int node_count = 0;
  // Net supply per node (positive: the node emits flow, negative: it absorbs flow); sums to 0.
  std::vector<std::int64_t> supply;
  std::vector<FlowArc> arcs;
};

struct FlowSolution {
  // False when no flow meets the supplies within the capacities; the rest is then empty.
  bool feasible = false;
  std::int64_t total_cost = 0;
  std::vector<std::int64_t> arc_flow;  // one per arc, in FlowNetwork::arcs order
};

// Solves min sum cost * flow subject to capacities and flow conservation (out - in = supply) with
// LEMON's NetworkSimplex (exact on integers, deterministic for the same network). Asserts that
// the network is well formed (node indices in range, supplies summing to zero).
FlowSolution SolveMinCostFlow(const FlowNetwork& network);

}  // namespace swan::plan
