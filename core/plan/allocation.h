// Drone allocation: which drone flies which trajectory segment, by the min-cost flow of the
// paper's eq. 9-14 ("Drone Allocation"), solved exactly with LEMON's network simplex.
//
// Segments spanning the whole formation time are pre-assigned, one drone each. The others become
// an activation node A (segment start, demand 1) and a deactivation node D (segment end, supply
// 1). Arcs, all of capacity 1 except the bypass: D_i -> A_j where a transition fits (eq. 9) with
// cost eq. 13, source -> A (takeoff, penalty M), D -> sink (landing, cost 0), source -> sink
// (bypass, grounded drones, cost 0). Costs are integers in units of `cost_unit_m`, rounded to the
// nearest unit (never truncated), so costs that differ by more than a unit order correctly.
#pragma once

#include <cstdint>
#include <vector>

#include "core/common/error.h"
#include "core/plan/quintic.h"

namespace swan::plan {

// A segment's time span (seconds, formation time) and its boundary states (world metres).
struct SegmentEnds {
  double start_s = 0.0;
  double end_s = 0.0;
  State3 start;
  State3 end;
};

struct AllocationParams {
  // w_align of eq. 13 (the reference passes 1.0).
  double align_weight = 1.0;
  // Pruning: a transition arc is kept when it is among the k cheapest feasible arcs leaving its
  // deactivation node or among the k cheapest entering its activation node (0 keeps all).
  int candidates_per_end = 24;
  // Limits a transition quintic over the available time must meet to get an arc (eq. 9); the
  // reference uses 1.0 x the vehicle's limits here and rescales time at the end.
  Limits transition_limits{1.73, 1.73, 2.83};
  // Resolution of the integer costs, metres.
  double cost_unit_m = 1e-6;
};

struct Allocation {
  // One entry per drone that flies: the segment indices it flies, in time order. Pre-assigned
  // segments first (in index order), then the flow's drones ordered by their first segment.
  std::vector<std::vector<int>> drones;
  // K_miss: how many drones beyond `drone_count` the formation needs (0 when the fleet suffices).
  // The plan in `drones` is then the one for drone_count + drone_deficit drones.
  int drone_deficit = 0;
  int pre_assigned = 0;
  int transitions = 0;               // D -> A arcs with flow
  std::int64_t flow_cost = 0;        // total min-cost-flow objective (units of cost_unit_m)
  std::int64_t takeoff_penalty = 0;  // M
  std::int64_t transition_cost = 0;  // the objective without the takeoff penalties
  std::size_t transition_arcs = 0;   // candidate D -> A arcs in the graph
};

// Transition cost c_ij of eq. 10-13 in metres (before integer scaling) for leaving segment end
// `from` and entering segment start `to`; 0 for coincident points (no direction).
double TransitionCost(const State3& from, const State3& to, double align_weight);

// Whether a transition from `from` (at t_end) into `to` (at t_start) is feasible per eq. 9: the
// quintic over exactly t_start - t_end > 0 stays within `limits`.
bool TransitionFeasible(const SegmentEnds& from, const SegmentEnds& to, const Limits& limits);

// Allocates `drone_count` >= 0 drones to `segments` (start_s < end_s each). kInvalidArgument for
// a malformed segment; otherwise always succeeds, reporting a shortfall in drone_deficit
// (the paper's relaxation: the bypass is solved with K*_avail = K_avail + |A|, which is feasible,
// and since M outweighs every transition cost the flow uses the fewest drones possible, so its
// optimum is also the optimum for K_avail whenever K_avail suffices).
Expected<Allocation> AllocateDrones(const std::vector<SegmentEnds>& segments, int drone_count,
                                    const AllocationParams& params);

}  // namespace swan::plan
