#include "core/plan/allocation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "core/common/rng.h"

namespace swan::plan {
namespace {

std::vector<SegmentEnds> RandomSegments(int count, double area_m, double horizon_s,
                                        std::uint64_t seed) {
  Rng rng(seed);
  std::vector<SegmentEnds> out;
  for (int i = 0; i < count; ++i) {
    SegmentEnds s;
    s.start_s = rng.Uniform(0.0, horizon_s * 0.7);
    s.end_s = s.start_s + rng.Uniform(0.5, horizon_s * 0.3);
    for (State3* st : {&s.start, &s.end}) {
      st->p = {rng.Uniform(0.0, area_m), 0.0, rng.Uniform(0.0, area_m)};
      st->v = {rng.Uniform(-0.2, 0.2), 0.0, rng.Uniform(-0.2, 0.2)};
    }
    out.push_back(s);
  }
  return out;
}

AllocationParams FullGraph() {
  AllocationParams p;
  p.candidates_per_end = 0;
  return p;
}

// Exhaustive search over every predecessor choice of every activation (takeoff or a free,
// feasible deactivation): min over assignments of M * takeoffs + sum of integer arc costs.
std::int64_t BruteForceCost(const std::vector<SegmentEnds>& segs, const std::vector<int>& flow_segs,
                            const AllocationParams& params, std::int64_t penalty) {
  const int n = static_cast<int>(flow_segs.size());
  std::vector<char> d_used(static_cast<std::size_t>(n), 0);
  std::int64_t best = std::numeric_limits<std::int64_t>::max();
  std::function<void(int, std::int64_t)> rec = [&](int j, std::int64_t acc) {
    if (j == n) {
      best = std::min(best, acc);
      return;
    }
    const SegmentEnds& to = segs[static_cast<std::size_t>(flow_segs[static_cast<std::size_t>(j)])];
    rec(j + 1, acc + penalty);
    for (int i = 0; i < n; ++i) {
      if (d_used[static_cast<std::size_t>(i)]) continue;
      const SegmentEnds& from =
          segs[static_cast<std::size_t>(flow_segs[static_cast<std::size_t>(i)])];
      if (!TransitionFeasible(from, to, params.transition_limits)) continue;
      d_used[static_cast<std::size_t>(i)] = 1;
      const auto c = static_cast<std::int64_t>(std::llround(
          TransitionCost(from.end, to.start, params.align_weight) / params.cost_unit_m));
      rec(j + 1, acc + c);
      d_used[static_cast<std::size_t>(i)] = 0;
    }
  };
  rec(0, 0);
  return best;
}

void ExpectEverySegmentFlownOnce(const Allocation& a, int segment_count) {
  std::vector<int> flown(static_cast<std::size_t>(segment_count), 0);
  for (const auto& chain : a.drones) {
    for (int s : chain) ++flown[static_cast<std::size_t>(s)];
  }
  for (int s = 0; s < segment_count; ++s) EXPECT_EQ(flown[static_cast<std::size_t>(s)], 1) << s;
}

TEST(AllocationTest, MinCostFlowOptimumEqualsBruteForceOnTinyInstances) {
  for (std::uint64_t seed = 1; seed <= 25; ++seed) {
    const auto segs = RandomSegments(6, 3.0, 10.0, seed);
    const AllocationParams params = FullGraph();
    const auto a = AllocateDrones(segs, 6, params);
    ASSERT_TRUE(a) << a.error().message;
    std::vector<int> flow_segs;
    for (int s = 0; s < 6; ++s) {
      bool pre = false;
      for (int d = 0; d < a->pre_assigned; ++d)
        pre = pre || a->drones[static_cast<std::size_t>(d)][0] == s;
      if (!pre) flow_segs.push_back(s);
    }
    EXPECT_EQ(a->flow_cost, BruteForceCost(segs, flow_segs, params, a->takeoff_penalty)) << seed;
    ExpectEverySegmentFlownOnce(*a, 6);
    // The flow cost splits into takeoffs x M plus the transition costs.
    EXPECT_EQ(a->flow_cost, static_cast<std::int64_t>(a->drones.size() -
                                                      static_cast<std::size_t>(a->pre_assigned)) *
                                    a->takeoff_penalty +
                                a->transition_cost);
  }
}

TEST(AllocationTest, PrunedCandidateGraphHasTheFullGraphOptimum) {
  int pruned_instances = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const auto segs = RandomSegments(80, 6.0, 20.0, 100 + seed);
    AllocationParams pruned;
    pruned.candidates_per_end = AllocationParams{}.candidates_per_end;
    const auto full = AllocateDrones(segs, 80, FullGraph());
    const auto small = AllocateDrones(segs, 80, pruned);
    ASSERT_TRUE(full && small);
    if (small->transition_arcs < full->transition_arcs) ++pruned_instances;
    EXPECT_EQ(small->drones.size(), full->drones.size()) << seed;
    EXPECT_EQ(small->transition_cost, full->transition_cost) << seed;
  }
  EXPECT_GT(pruned_instances, 5);  // the test must actually prune
}

TEST(AllocationTest, ShortFleetReportsTheDroneDeficit) {
  // Four simultaneous segments and nothing else: four drones are needed.
  std::vector<SegmentEnds> segs;
  for (int i = 0; i < 4; ++i) {
    SegmentEnds s;
    s.start_s = 1.0 + 0.1 * i;
    s.end_s = 5.0;
    s.start.p = {static_cast<double>(i), 0, 2};
    s.end.p = s.start.p;
    segs.push_back(s);
  }
  const auto a = AllocateDrones(segs, 3, FullGraph());
  ASSERT_TRUE(a);
  EXPECT_EQ(a->drone_deficit, 1);
  EXPECT_EQ(a->drones.size(), 4u);
  const auto enough = AllocateDrones(segs, 4, FullGraph());
  ASSERT_TRUE(enough);
  EXPECT_EQ(enough->drone_deficit, 0);
}

TEST(AllocationTest, ASegmentThatStartsAfterAnotherEndsReusesTheDrone) {
  std::vector<SegmentEnds> segs(3);
  segs[0] = {0.0, 10.0, {}, {}};  // spans everything: pre-assigned
  segs[1] = {0.0, 3.0, {}, {}};
  segs[2] = {6.0, 10.0, {}, {}};
  segs[0].start.p = segs[0].end.p = {0, 0, 2};
  segs[1].start.p = segs[1].end.p = {2, 0, 2};
  segs[2].start.p = segs[2].end.p = {3, 0, 2};
  const auto a = AllocateDrones(segs, 5, FullGraph());
  ASSERT_TRUE(a);
  EXPECT_EQ(a->pre_assigned, 1);
  ASSERT_EQ(a->drones.size(), 2u);
  EXPECT_EQ(a->drones[1], (std::vector<int>{1, 2}));
  EXPECT_EQ(a->transitions, 1);
  EXPECT_EQ(a->drone_deficit, 0);
}

TEST(AllocationTest, CostsAreRoundedNotTruncated) {
  State3 a;
  State3 b;
  b.p = {0.9999996, 0, 0};
  EXPECT_NEAR(TransitionCost(a, b, 1.0), 0.9999996, 1e-12);
  std::vector<SegmentEnds> segs(2);
  segs[0] = {0.0, 1.0, a, a};
  segs[1] = {5.0, 6.0, b, b};
  const auto alloc = AllocateDrones(segs, 2, FullGraph());
  ASSERT_TRUE(alloc);
  EXPECT_EQ(alloc->transition_cost, 1000000);  // 0.9999996 m in micrometres, rounded
}

}  // namespace
}  // namespace swan::plan
