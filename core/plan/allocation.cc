#include "core/plan/allocation.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "core/plan/min_cost_flow.h"

namespace swan::plan {

double TransitionCost(const State3& from, const State3& to, double align_weight) {
  const Eigen::Vector3d jump = to.p - from.p;
  const double dist = jump.norm();  // eq. 10
  if (dist < 1e-9) return 0.0;
  const Eigen::Vector3d dir = jump / dist;
  // eq. 11-12: ||v|| (1 - v.d / ||v||) = ||v|| - v.d, which is 0 for v = 0.
  const double align_out = from.v.norm() - from.v.dot(dir);
  const double align_in = to.v.norm() - to.v.dot(dir);
  return dist + align_weight * (align_out + align_in);  // eq. 13
}

bool TransitionFeasible(const SegmentEnds& from, const SegmentEnds& to, const Limits& limits) {
  const double dt = to.start_s - from.end_s;
  if (!(dt > 0.0)) return false;
  if ((to.start.p - from.end.p).norm() > limits.speed_mps * dt) return false;  // quick reject
  return WithinLimits(SamplePeaks(QuinticHermite(from.end, to.start, dt)), limits);
}

Expected<Allocation> AllocateDrones(const std::vector<SegmentEnds>& segments, int drone_count,
                                    const AllocationParams& params) {
  if (drone_count < 0) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "drone count " + std::to_string(drone_count) + " is negative");
  }
  Allocation out;
  if (segments.empty()) return out;
  double show_begin = segments.front().start_s;
  double show_end = segments.front().end_s;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const auto& s = segments[i];
    if (!(std::isfinite(s.start_s) && std::isfinite(s.end_s) && s.start_s < s.end_s)) {
      return MakeError(ErrorCode::kInvalidArgument,
                       "segment " + std::to_string(i) + " has an empty or non-finite time span");
    }
    show_begin = std::min(show_begin, s.start_s);
    show_end = std::max(show_end, s.end_s);
  }
  // Pre-assignment of segments that span the whole formation time.
  constexpr double kSpanTolerance = 1e-9;
  std::vector<int> flow_segments;
  for (int i = 0; i < static_cast<int>(segments.size()); ++i) {
    const auto& s = segments[static_cast<std::size_t>(i)];
    if (s.start_s <= show_begin + kSpanTolerance && s.end_s >= show_end - kSpanTolerance) {
      out.drones.push_back({i});
    } else {
      flow_segments.push_back(i);
    }
  }
  out.pre_assigned = static_cast<int>(out.drones.size());
  const int k_avail = std::max(0, drone_count - out.pre_assigned);
  const int trivial_deficit = std::max(0, out.pre_assigned - drone_count);
  const int n = static_cast<int>(flow_segments.size());
  if (n == 0) {
    out.drone_deficit = trivial_deficit;
    return out;
  }

  // Candidate transition arcs D_i -> A_j: every pair that passes the quick reject (distance
  // within v_max * dt), ranked by cost. With pruning, an arc is kept when it is among the k
  // cheapest feasible arcs leaving its D node or among the k cheapest entering its A node; the
  // second side keeps a late-starting segment reachable when its predecessors prefer others.
  // Feasibility (the quintic check of eq. 9) is evaluated lazily, once per pair.
  struct Candidate {
    int to;  // index into flow_segments
    double cost_m;
    signed char feasible;  // -1 unknown, 0 no, 1 yes
    bool kept;
  };
  std::vector<int> by_start(static_cast<std::size_t>(n));
  std::iota(by_start.begin(), by_start.end(), 0);
  auto seg = [&](int local) -> const SegmentEnds& {
    return segments[static_cast<std::size_t>(flow_segments[static_cast<std::size_t>(local)])];
  };
  std::stable_sort(by_start.begin(), by_start.end(),
                   [&](int a, int b) { return seg(a).start_s < seg(b).start_s; });
  std::vector<std::vector<Candidate>> pools(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const SegmentEnds& from = seg(i);
    auto first = std::upper_bound(by_start.begin(), by_start.end(), from.end_s,
                                  [&](double t, int j) { return t < seg(j).start_s; });
    auto& pool = pools[static_cast<std::size_t>(i)];
    for (auto it = first; it != by_start.end(); ++it) {
      const SegmentEnds& to = seg(*it);
      const double dt = to.start_s - from.end_s;
      if ((to.start.p - from.end.p).norm() > params.transition_limits.speed_mps * dt) continue;
      pool.push_back({*it, TransitionCost(from.end, to.start, params.align_weight), -1, false});
    }
    std::sort(pool.begin(), pool.end(), [](const Candidate& a, const Candidate& b) {
      return a.cost_m < b.cost_m || (a.cost_m == b.cost_m && a.to < b.to);
    });
  }
  auto feasible = [&](int i, Candidate& c) {
    if (c.feasible < 0) {
      c.feasible = TransitionFeasible(seg(i), seg(c.to), params.transition_limits) ? 1 : 0;
    }
    return c.feasible == 1;
  };
  const int k = params.candidates_per_end;
  // Outgoing side.
  for (int i = 0; i < n; ++i) {
    int taken = 0;
    for (Candidate& c : pools[static_cast<std::size_t>(i)]) {
      if (k > 0 && taken >= k) break;
      if (!feasible(i, c)) continue;
      c.kept = true;
      ++taken;
    }
  }
  // Incoming side (only needed when pruning).
  if (k > 0) {
    struct Incoming {
      double cost_m;
      int from;
      std::size_t slot;
    };
    std::vector<std::vector<Incoming>> incoming(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      const auto& pool = pools[static_cast<std::size_t>(i)];
      for (std::size_t q = 0; q < pool.size(); ++q) {
        incoming[static_cast<std::size_t>(pool[q].to)].push_back({pool[q].cost_m, i, q});
      }
    }
    for (auto& in : incoming) {
      std::sort(in.begin(), in.end(), [](const Incoming& a, const Incoming& b) {
        return a.cost_m < b.cost_m || (a.cost_m == b.cost_m && a.from < b.from);
      });
      int taken = 0;
      for (const Incoming& e : in) {
        if (taken >= k) break;
        Candidate& c = pools[static_cast<std::size_t>(e.from)][e.slot];
        if (!feasible(e.from, c)) continue;
        c.kept = true;
        ++taken;
      }
    }
  }
  std::vector<std::vector<Candidate>> arcs(static_cast<std::size_t>(n));
  double max_cost_m = 0.0;
  for (int i = 0; i < n; ++i) {
    for (const Candidate& c : pools[static_cast<std::size_t>(i)]) {
      if (!c.kept) continue;
      arcs[static_cast<std::size_t>(i)].push_back(c);
      max_cost_m = std::max(max_cost_m, c.cost_m);
    }
    out.transition_arcs += arcs[static_cast<std::size_t>(i)].size();
    pools[static_cast<std::size_t>(i)].clear();
    pools[static_cast<std::size_t>(i)].shrink_to_fit();
  }

  auto to_units = [&](double metres) {
    return static_cast<std::int64_t>(std::llround(metres / params.cost_unit_m));
  };
  // M exceeds the largest possible sum of transition costs (at most n arcs with flow), so one
  // takeoff fewer always wins: the flow first minimises the drones used.
  const std::int64_t max_units = to_units(max_cost_m);
  const std::int64_t penalty = static_cast<std::int64_t>(n) * max_units + 1;
  out.takeoff_penalty = penalty;

  FlowNetwork net;
  const int source = 0;
  const int sink = 1;
  auto a_node = [](int local) { return 2 + 2 * local; };
  auto d_node = [](int local) { return 3 + 2 * local; };
  net.node_count = 2 + 2 * n;
  const std::int64_t k_star = static_cast<std::int64_t>(k_avail) + n;
  net.supply.assign(static_cast<std::size_t>(net.node_count), 0);
  net.supply[source] = k_star;
  net.supply[sink] = -k_star;                            // K* + |D| - |A|, with |D| = |A|
  std::vector<std::pair<int, int>> transition_arc_ends;  // (i, j) per transition arc
  for (int i = 0; i < n; ++i) {
    net.supply[static_cast<std::size_t>(a_node(i))] = -1;
    net.supply[static_cast<std::size_t>(d_node(i))] = 1;
  }
  for (int i = 0; i < n; ++i) {
    for (const Candidate& c : arcs[static_cast<std::size_t>(i)]) {
      net.arcs.push_back({d_node(i), a_node(c.to), 1, to_units(c.cost_m)});
      transition_arc_ends.emplace_back(i, c.to);
    }
  }
  const std::size_t first_takeoff = net.arcs.size();
  for (int j = 0; j < n; ++j) net.arcs.push_back({source, a_node(j), 1, penalty});
  for (int i = 0; i < n; ++i) net.arcs.push_back({d_node(i), sink, 1, 0});
  const std::size_t bypass = net.arcs.size();
  net.arcs.push_back({source, sink, k_star, 0});

  const FlowSolution flow = SolveMinCostFlow(net);
  if (!flow.feasible) {
    return MakeError(ErrorCode::kInternal,
                     "the relaxed allocation flow is infeasible, which cannot happen; please "
                     "report this bug");
  }
  out.flow_cost = flow.total_cost;
  std::vector<int> next(static_cast<std::size_t>(n), -1);
  for (std::size_t a = 0; a < transition_arc_ends.size(); ++a) {
    if (flow.arc_flow[a] > 0) {
      next[static_cast<std::size_t>(transition_arc_ends[a].first)] = transition_arc_ends[a].second;
      ++out.transitions;
      out.transition_cost += net.arcs[a].cost;
    }
  }
  // Trace each unit of flow from the source: takeoff -> segment -> transitions -> landing.
  std::vector<int> starts;
  for (int j = 0; j < n; ++j) {
    if (flow.arc_flow[first_takeoff + static_cast<std::size_t>(j)] > 0) starts.push_back(j);
  }
  std::stable_sort(starts.begin(), starts.end(), [&](int a, int b) {
    return seg(a).start_s < seg(b).start_s || (seg(a).start_s == seg(b).start_s && a < b);
  });
  for (int j : starts) {
    std::vector<int> chain;
    for (int cur = j; cur >= 0; cur = next[static_cast<std::size_t>(cur)]) {
      chain.push_back(flow_segments[static_cast<std::size_t>(cur)]);
    }
    out.drones.push_back(std::move(chain));
  }
  // K_miss = K* - K_avail - f(s_g, t_g), never negative (the reference's can be).
  const std::int64_t grounded = flow.arc_flow[bypass];
  out.drone_deficit =
      trivial_deficit + static_cast<int>(std::max<std::int64_t>(0, k_star - k_avail - grounded));
  return out;
}

}  // namespace swan::plan
