// Synthetic ShowPlans for the safety filter's tests and `swan bench safety`: reference
// trajectories with known conflicts, built from quintic smooth steps (C^2, at rest at both ends).
// Deterministic: the same arguments give the same plan.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/model/show_plan.h"

namespace swan::safety {

// One drone moving from `from` to `to` (quintic smooth step) over [begin_s, end_s], at rest
// before and after, over show time [0, duration_s]. Degree 5.
PiecewisePolynomial SmoothMove(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                               double begin_s, double end_s, double duration_s);

// A plan whose drone k follows paths[k], with pads below the start points, one active phase and
// a white LED, for `preset`.
ShowPlan PlanFromPaths(std::vector<PiecewisePolynomial> paths, double duration_s,
                       const std::string& preset);

// `drones` drones evenly on a horizontal circle of radius_m at altitude_m, each flying to the
// opposite point over [1 s, 1 s + move_s]: all of them through the centre at the same time.
ShowPlan CrossingPlan(int drones, double radius_m, double move_s,
                      const std::string& preset = "crazyflie-sim", double altitude_m = 3.0);

// A formation-like benchmark: `drones` drones in a vertical grid (x-z, spacing_m apart) that
// sways as a whole, while every `crossing_every`-th drone flies across the formation to the
// mirrored slot (x -> -x) and back: dense formation flight with crossings. 30 s long.
ShowPlan FormationBenchmarkPlan(int drones, double spacing_m = 0.6, int crossing_every = 10,
                                const std::string& preset = "crazyflie-sim");

}  // namespace swan::safety
