// Conflict checks between a candidate manoeuvre and the trajectories already committed, for the
// planner's greedy assembly. Positions are sampled on one time grid; a coarse spatial hash per
// time chunk finds the drones near a candidate, so a query costs O(samples x neighbours) rather
// than O(samples x drones).
//
// Two drones conflict at a sample time when their normalised envelope distance
// ||(p_i - p_j) ./ envelope|| is below 1 (VehiclePreset::Envelope(), optionally scaled). This is a
// planning heuristic on samples; the continuous-time guarantee is the safety stage's.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <unordered_map>
#include <vector>

namespace swan::plan {

using PositionFn = std::function<Eigen::Vector3d(double t_s)>;

struct Conflict {
  int other_drone = -1;
  double time_s = 0.0;
  double normalised_distance = 0.0;
};

class ConflictIndex {
 public:
  // Time grid t_k = k * sample_s over [0, end_s], for `drones` drones.
  ConflictIndex(int drones, double end_s, double sample_s, const Eigen::Vector3d& envelope_m);

  // Records drone `drone`'s positions over [t0, t1] (the grid samples inside it).
  void Commit(int drone, double t0, double t1, const PositionFn& position);
  // The first conflict (in time) of `drone` flying `position` over [t0, t1] against what is
  // committed for the other drones; nullopt when clear.
  // Drones in `ignore` (sorted) are skipped.
  [[nodiscard]] std::optional<Conflict> FirstConflict(int drone, double t0, double t1,
                                                      const PositionFn& position,
                                                      const std::vector<int>& ignore = {}) const;
  // The drones other than `drone` whose committed position at the grid sample nearest to t is in
  // conflict with point p, sorted. A manoeuvre that joins the formation at p inherits these
  // conflicts from the formation itself (segments spaced inside the envelope), which no bump or
  // stagger can remove; the safety filter resolves them.
  [[nodiscard]] std::vector<int> ConflictsAt(int drone, double t, const Eigen::Vector3d& p) const;

 private:
  static constexpr int kChunkSamples = 12;
  [[nodiscard]] std::pair<int, int> SampleRange(double t0, double t1) const;
  [[nodiscard]] long long CellKey(int cx, int cy, int cz) const;
  [[nodiscard]] Eigen::Vector3i CellOf(const Eigen::Vector3d& p) const;

  int drones_;
  double sample_s_;
  int samples_;
  Eigen::Vector3d inv_envelope_;
  double cell_m_;
  std::vector<Eigen::Vector3f> positions_;  // [sample * drones + drone]; NaN where uncommitted
  std::vector<std::unordered_map<long long, std::vector<int>>> chunks_;
  mutable std::vector<int> stamp_;
  mutable int stamp_counter_ = 0;
};

}  // namespace swan::plan
