#include "core/safety/synthetic_plans.h"

#include <cassert>
#include <cmath>

namespace swan::safety {

PiecewisePolynomial SmoothMove(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                               double begin_s, double end_s, double duration_s) {
  assert(0.0 < begin_s && begin_s < end_s && end_s < duration_s);
  const int degree = 5;
  std::vector<double> breaks = {0.0, begin_s, end_s, duration_s};
  std::vector<double> c(3 * 3 * (degree + 1), 0.0);
  const double t = end_s - begin_s;
  const Eigen::Vector3d delta = to - from;
  for (int a = 0; a < 3; ++a) {
    c[static_cast<std::size_t>((0 * 3 + a) * (degree + 1))] = from[a];
    const auto o = static_cast<std::size_t>((1 * 3 + a) * (degree + 1));
    // p = from + delta (10 u^3 - 15 u^4 + 6 u^5), u = tau / t.
    c[o] = from[a];
    c[o + 3] = 10.0 * delta[a] / std::pow(t, 3);
    c[o + 4] = -15.0 * delta[a] / std::pow(t, 4);
    c[o + 5] = 6.0 * delta[a] / std::pow(t, 5);
    c[static_cast<std::size_t>((2 * 3 + a) * (degree + 1))] = to[a];
  }
  return PiecewisePolynomial(degree, std::move(breaks), std::move(c));
}

ShowPlan PlanFromPaths(std::vector<PiecewisePolynomial> paths, double duration_s,
                       const std::string& preset) {
  ShowPlan plan;
  plan.metres_per_pixel = 0.01;
  plan.show.duration_s = duration_s;
  plan.show.vehicle_preset = preset;
  plan.show.plane = ShowPlane::kVertical;
  for (auto& path : paths) {
    DroneTrack track;
    const Eigen::Vector3d start = path.Evaluate(0.0);
    track.pad_m = Eigen::Vector3d(start.x(), start.y(), 0.0);
    track.path = std::move(path);
    track.phases = {PhaseSpan{0.0, duration_s, FlightPhase::kActive}};
    track.leds.keyframes = {LedKeyframe{0.0, {255, 255, 255}}};
    plan.show.drones.push_back(std::move(track));
  }
  return plan;
}

ShowPlan CrossingPlan(int drones, double radius_m, double move_s, const std::string& preset,
                      double altitude_m) {
  std::vector<PiecewisePolynomial> paths;
  const double duration = move_s + 4.0;
  for (int k = 0; k < drones; ++k) {
    const double angle = 2.0 * M_PI * k / drones;
    const Eigen::Vector3d from(radius_m * std::cos(angle), radius_m * std::sin(angle), altitude_m);
    const Eigen::Vector3d to(-from.x(), -from.y(), altitude_m);
    paths.push_back(SmoothMove(from, to, 1.0, 1.0 + move_s, duration));
  }
  return PlanFromPaths(std::move(paths), duration, preset);
}

ShowPlan FormationBenchmarkPlan(int drones, double spacing_m, int crossing_every,
                                const std::string& preset) {
  const double duration = 30.0;
  const int columns = std::max(1, static_cast<int>(std::ceil(std::sqrt(drones * 2.0))));
  std::vector<PiecewisePolynomial> paths;
  for (int k = 0; k < drones; ++k) {
    const int row = k / columns;
    const int col = k % columns;
    const double x = (col - 0.5 * (columns - 1)) * spacing_m;
    const Eigen::Vector3d slot(x, 0.0, 3.0 + row * spacing_m);
    const bool crossing = crossing_every > 0 && k % crossing_every == 0;
    // Sway: the formation moves 1.5 m in +y and back; crossing drones also fly to the
    // mirrored slot and back, passing through the formation.
    const Eigen::Vector3d sway(0.0, 1.5, 0.0);
    const Eigen::Vector3d mirrored(-x, 0.0, slot.z());
    const Eigen::Vector3d target = crossing ? mirrored + sway : slot + sway;
    std::vector<double> breaks = {0.0, 2.0, 14.0, 16.0, 28.0, duration};
    const PiecewisePolynomial out = SmoothMove(slot, target, 2.0, 14.0, 15.0);
    const PiecewisePolynomial back = SmoothMove(target, slot, 1.0, 13.0, 14.0);
    std::vector<double> c;
    auto append_piece = [&](const PiecewisePolynomial& p, int piece) {
      for (int a = 0; a < 3; ++a) {
        for (int j = 0; j <= 5; ++j) c.push_back(p.Coefficient(piece, a, j));
      }
    };
    append_piece(out, 0);   // hold at the slot, [0, 2)
    append_piece(out, 1);   // move out, [2, 14)
    append_piece(out, 2);   // hold, [14, 16)
    append_piece(back, 1);  // move back, [16, 28)
    append_piece(back, 2);  // hold, [28, 30]
    paths.emplace_back(5, std::move(breaks), std::move(c));
  }
  return PlanFromPaths(std::move(paths), duration, preset);
}

}  // namespace swan::safety
