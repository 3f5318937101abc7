// Minimum-cost assignment (the Hungarian algorithm, in the shortest-augmenting-path form with
// potentials of Jonker and Volgenant / Kuhn-Munkres), used to give drones their ground pads.
#pragma once

#include <vector>

namespace swan::plan {

// `cost` is rows x cols, row-major, rows <= cols, finite. Returns for each row the column it is
// assigned to (distinct columns), minimising the summed cost. O(rows^2 cols). Deterministic.
std::vector<int> SolveAssignment(const std::vector<double>& cost, int rows, int cols);

}  // namespace swan::plan
