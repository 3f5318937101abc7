// LEMON first: OpenCV and SuiteSparse define a MAX macro that breaks LEMON's headers. This file is
// compiled as C++17 (see CMakeLists.txt) and includes nothing else of the project.
// clang-format off
#include <lemon/network_simplex.h>
#include <lemon/smart_graph.h>
// clang-format on

#include "core/plan/min_cost_flow.h"

#include <cassert>
#include <numeric>

namespace swan::plan {

FlowSolution SolveMinCostFlow(const FlowNetwork& network) {
  assert(static_cast<int>(network.supply.size()) == network.node_count);
  assert(std::accumulate(network.supply.begin(), network.supply.end(), std::int64_t{0}) == 0);

  lemon::SmartDigraph graph;
  graph.reserveNode(network.node_count);
  graph.reserveArc(static_cast<int>(network.arcs.size()));
  std::vector<lemon::SmartDigraph::Node> nodes;
  nodes.reserve(static_cast<std::size_t>(network.node_count));
  for (int i = 0; i < network.node_count; ++i) nodes.push_back(graph.addNode());

  lemon::SmartDigraph::ArcMap<std::int64_t> capacity(graph);
  lemon::SmartDigraph::ArcMap<std::int64_t> cost(graph);
  lemon::SmartDigraph::NodeMap<std::int64_t> supply(graph);
  std::vector<lemon::SmartDigraph::Arc> arcs;
  arcs.reserve(network.arcs.size());
  for (const FlowArc& a : network.arcs) {
    assert(a.from >= 0 && a.from < network.node_count && a.to >= 0 && a.to < network.node_count);
    assert(a.capacity >= 0);
    const auto arc = graph.addArc(nodes[static_cast<std::size_t>(a.from)],
                                  nodes[static_cast<std::size_t>(a.to)]);
    capacity[arc] = a.capacity;
    cost[arc] = a.cost;
    arcs.push_back(arc);
  }
  for (int i = 0; i < network.node_count; ++i) {
    supply[nodes[static_cast<std::size_t>(i)]] = network.supply[static_cast<std::size_t>(i)];
  }

  lemon::NetworkSimplex<lemon::SmartDigraph, std::int64_t, std::int64_t> simplex(graph);
  simplex.upperMap(capacity).costMap(cost).supplyMap(supply);
  FlowSolution solution;
  if (simplex.run() != decltype(simplex)::OPTIMAL) return solution;
  solution.feasible = true;
  solution.total_cost = simplex.totalCost<std::int64_t>();
  solution.arc_flow.reserve(arcs.size());
  for (const auto& arc : arcs) solution.arc_flow.push_back(simplex.flow(arc));
  return solution;
}

}  // namespace swan::plan
