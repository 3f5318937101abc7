#include "core/safety/drone_solver.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "core/model/vehicle_preset.h"

namespace swan::safety {
namespace {

constexpr int kAxes = 3;
// Added to the cost Hessian so that its Cholesky factor exists for any weights (it is positive
// definite already: the input-smoothness term has full rank on the free coefficients).
constexpr double kRidge = 1e-9;

// Separating planes turn about +z by up to kTurnRad (8 degrees), as far as the previous plans stay
// clear of the turned plane, so that drones flying at each other (head-on, or jammed in a
// crossing) slide to their right and pass instead of stopping face to face.
constexpr double kTurnRad = 0.14;
// How far the ellipsoid projection turns to the right (see Project), as the tangent of the angle.
constexpr double kTurnRight = 0.25;
// At the first step the predictions are the references: rows closer than this overlap (a
// conflict no plan has resolved yet), and the plane of the last row before it holds from there on.
constexpr double kOverlap = 0.9;
// Added to each drone's half of the envelope, so that two solves that each leave the default
// constraint tolerance still clear the envelope.
constexpr double kPlaneMargin = 0.01;
// Below this normalised distance the two predictions count as coincident.
constexpr double kCoincident = 1e-9;

int ModelOf(int axis) { return axis < 2 ? 0 : 1; }

FreeMatrix Gram(const FreeRows& rows, int begin, int end) {
  FreeMatrix m = FreeMatrix::Zero();
  for (int k = begin; k < end; ++k) m.noalias() += rows.row(k).transpose() * rows.row(k);
  return m;
}

// Projection onto {|v| <= r, |v_z| <= z_max} (a ball cut by a slab): the clamped point if it is
// in the ball, else the ball point if it is in the slab, else the circle where both bind.
Eigen::Vector3d ProjectSpeed(const Eigen::Vector3d& v, double r, double z_max) {
  Eigen::Vector3d clamped = v;
  clamped.z() = std::clamp(v.z(), -z_max, z_max);
  if (clamped.squaredNorm() <= r * r) return clamped;
  const double n = v.norm();
  Eigen::Vector3d ball = v * (r / n);
  if (std::abs(ball.z()) <= z_max) return ball;
  const double horizontal = std::sqrt(std::max(0.0, r * r - z_max * z_max));
  const double h = std::hypot(v.x(), v.y());
  Eigen::Vector3d out = clamped;
  if (h > 0.0) {
    out.x() = v.x() * horizontal / h;
    out.y() = v.y() * horizontal / h;
  }
  return out;
}

double SpeedViolation(const Eigen::Vector3d& v, double r, double z_max) {
  return std::max({0.0, v.norm() - r, std::abs(v.z()) - z_max});
}

// Projection of a onto {f_min <= |a + g e_z| <= f_max} (a spherical shell around -g e_z).
Eigen::Vector3d ProjectThrust(const Eigen::Vector3d& a, double f_min, double f_max) {
  Eigen::Vector3d w = a;
  w.z() += kGravityMps2;
  const double n = w.norm();
  if (n >= f_min && n <= f_max) return a;
  if (n <= 0.0) return Eigen::Vector3d(0.0, 0.0, f_min - kGravityMps2);
  w *= std::clamp(n, f_min, f_max) / n;
  w.z() -= kGravityMps2;
  return w;
}

double ThrustViolation(const Eigen::Vector3d& a, double f_min, double f_max) {
  Eigen::Vector3d w = a;
  w.z() += kGravityMps2;
  const double n = w.norm();
  return std::max({0.0, f_min - n, n - f_max});
}

Eigen::Vector3d ProjectBall(const Eigen::Vector3d& v, const Eigen::Vector3d& centre, double r) {
  const Eigen::Vector3d d = v - centre;
  const double n = d.norm();
  if (n <= r) return v;
  return centre + d * (r / n);
}

}  // namespace

HorizonSolver::HorizonSolver(const SolverSettings& settings) : settings_(settings) {
  const SolverSettings& s = settings_;
  assert(s.horizon_steps >= 4 && s.waypoint_interval_steps >= 1);
  assert(s.first_constrained_step >= 1 && s.first_constrained_step < s.horizon_steps);
  const int k_steps = s.horizon_steps;
  const int kc = s.first_constrained_step;
  const auto models = CrazyflieClosedLoopModel();
  for (int m = 0; m < 2; ++m) {
    lifted_[m] = LiftAxis(models[m], k_steps);
    const LiftedAxis& l = lifted_[m];
    dacc_free_[m] = FreeRows::Zero(k_steps, kFreeCount);
    for (int k = 1; k < k_steps; ++k) {
      dacc_free_[m].row(k) =
          (l.position.free.row(k + 1) - 2.0 * l.position.free.row(k) + l.position.free.row(k - 1)) /
          (kModelDtS * kModelDtS);
    }
    m_col_[m] = Gram(l.position.free, kc, k_steps + 1);
    m_rest_[m] = m_col_[m] + Gram(l.velocity.free, kc, k_steps + 1) +
                 Gram(l.acceleration.free, kc, k_steps) + Gram(dacc_free_[m], kc, k_steps);
  }
  const auto schedule = [](double init, double growth, double max) {
    std::vector<double> out;
    for (double rho = init;; rho *= growth) {
      if (rho >= max || growth <= 1.0) {
        out.push_back(std::min(rho, max));
        break;
      }
      out.push_back(rho);
    }
    return out;
  };
  rho_schedule_ = schedule(s.rho_init, s.rho_growth, s.rho_max);
  gentle_schedule_ = schedule(s.gentle_rho_init, s.gentle_rho_growth, s.gentle_rho_max);
  patterns_.resize(static_cast<std::size_t>(s.waypoint_interval_steps));
  for (int phase = 0; phase < s.waypoint_interval_steps; ++phase) {
    Pattern& p = patterns_[static_cast<std::size_t>(phase)];
    for (int k = 1; k <= k_steps; ++k) {
      if ((phase + k) % s.waypoint_interval_steps != 0) continue;
      p.waypoints.push_back(k);
      if (k >= kc) p.constrained.push_back(k);
    }
    for (int m = 0; m < 2; ++m) {
      const LiftedAxis& l = lifted_[m];
      FreeMatrix track = FreeMatrix::Zero();
      for (int k : p.waypoints) {
        track.noalias() += l.position.free.row(k).transpose() * l.position.free.row(k);
      }
      p.m_wp[m] = FreeMatrix::Zero();
      for (int k : p.constrained) {
        p.m_wp[m].noalias() += l.position.free.row(k).transpose() * l.position.free.row(k);
      }
      // Eq. 16a (predicted acceleration and input smoothness) plus tracking, as 2 w G^T G.
      p.q0[m] =
          2.0 * (s.tracking_weight * track +
                 s.smoothness_weight * l.acceleration.free.transpose() * l.acceleration.free +
                 s.input_smoothness_weight * l.input_accel.free.transpose() * l.input_accel.free);
      p.q0[m].diagonal().array() += kRidge;
      p.unconstrained[m].compute(p.q0[m]);
    }
    for (double rho : rho_schedule_) {
      std::array<Eigen::LLT<FreeMatrix>, 2> level;
      for (int m = 0; m < 2; ++m) level[m].compute(Hessian(p, m, rho, 0, true));
      p.admm.push_back(level);
    }
  }
}

HorizonSolver::~HorizonSolver() = default;

FreeMatrix HorizonSolver::Hessian(const Pattern& pattern, int model, double rho, int neighbours,
                                  bool waypoints) const {
  FreeMatrix m = m_rest_[model];
  if (waypoints) m += pattern.m_wp[model];
  if (neighbours > 0) {
    const double e = settings_.envelope_m[model == 0 ? 0 : 2];
    m += (neighbours / (e * e)) * m_col_[model];
  }
  return pattern.q0[model] + rho * m;
}

const HorizonSolver::Pattern& HorizonSolver::PatternFor(int step) const {
  const int phase = step % settings_.waypoint_interval_steps;
  return patterns_[static_cast<std::size_t>(phase)];
}

std::vector<int> HorizonSolver::WaypointSteps(int step) const { return PatternFor(step).waypoints; }

void HorizonSolver::ComputeOffsets(const DroneProblem& problem, SolverWorkspace& ws) const {
  const int k_steps = settings_.horizon_steps;
  const int n_col = static_cast<int>(problem.neighbours.size()) * (k_steps + 1);
  auto size = [](SolverWorkspace::Rows3& m, int rows) { m.setZero(rows, 3); };
  size(ws.pos_off, k_steps + 1);
  size(ws.vel_off, k_steps + 1);
  size(ws.acc_off, k_steps);
  size(ws.input_off, k_steps);
  size(ws.dacc_off, k_steps);
  size(ws.pos, k_steps + 1);
  size(ws.vel, k_steps + 1);
  size(ws.acc, k_steps);
  size(ws.dacc, k_steps);
  for (auto* m :
       {&ws.z_box, &ws.u_box, &ws.z_wp, &ws.u_wp, &ws.z_vel, &ws.u_vel, &ws.t_pos, &ws.t_vel}) {
    size(*m, k_steps + 1);
  }
  for (auto* m : {&ws.z_acc, &ws.u_acc, &ws.z_dacc, &ws.u_dacc, &ws.t_acc, &ws.t_dacc}) {
    size(*m, k_steps);
  }
  size(ws.z_col, n_col);
  size(ws.u_col, n_col);
  size(ws.col_normal, n_col);
  ws.col_offset.setZero(n_col);
  if (settings_.separating_planes && !problem.neighbours.empty()) {
    assert(problem.own_prediction != nullptr);
    const Eigen::Vector3d inv_e = settings_.envelope_m.cwiseInverse();
    for (std::size_t j = 0; j < problem.neighbours.size(); ++j) {
      const Neighbour& nb = problem.neighbours[j];
      // Per row the plane of that row's predictions while they are clear of each other; from the
      // first row where they overlap on (a conflict the previous plans did not resolve, e.g. in
      // the references that stand in for predictions at the first step) the plane of the last
      // clear row holds for the rest of the horizon, so the drones stop short of the conflict
      // instead of being split through it (rows past the conflict, where the two have swapped
      // sides, would contradict the rows before it). Drones that overlap even at k = 0 take that
      // row's direction, or one fixed by the drone order when they coincide.
      Eigen::Vector3d normal(problem.drone < nb.drone ? -1.0 : 1.0, 0.0, 0.0);
      Eigen::Vector3d mid = Eigen::Vector3d::Zero();
      double half = 0.5 + kPlaneMargin;
      bool have_plane = false;
      bool frozen = false;
      for (int k = 0; k <= k_steps; ++k) {
        const Eigen::Vector3d own = problem.own_prediction[k].cwiseProduct(inv_e);
        const Eigen::Vector3d other = nb.prediction[k].cwiseProduct(inv_e);
        const Eigen::Vector3d d = own - other;
        const double dist = d.norm();
        const bool overlap = problem.has_warm ? false : dist < kOverlap;
        if (overlap && have_plane) frozen = true;
        if (!frozen) {
          Eigen::Vector3d n = dist > kCoincident ? Eigen::Vector3d(d / dist) : normal;
          // Turned about +z by at most kTurnRad, and only as far as the previous plans stay
          // clear of the turned plane (n . d >= 1): the fallback keeps its rows exactly.
          const double turn = dist > 1.0 ? std::min(kTurnRad, std::acos(1.0 / dist)) : 0.0;
          // A rotation about +z by the same angle for both drones maps n to R n and -n to -R n,
          // so the two drones' planes stay one.
          const double c = std::cos(turn);
          const double sn = std::sin(turn);
          n = Eigen::Vector3d(c * n.x() - sn * n.y(), sn * n.x() + c * n.y(), n.z());
          normal = n;
          mid = 0.5 * (own + other);
          // Each drone's share: half the envelope (and the tolerance a converged solve may
          // leave), or, for predictions closer than that, half their distance along n plus a
          // step of DroneProblem::separation_growth, so a pair that starts too close moves apart
          // by that much per MPC step (a second solve without it keeps the previous plan
          // feasible).
          half = std::min(0.5 + kPlaneMargin, 0.5 * normal.dot(d) + problem.separation_growth);
          have_plane = true;
          frozen = overlap;
        }
        if (k < settings_.first_constrained_step) continue;
        const int r = static_cast<int>(j) * (k_steps + 1) + k;
        ws.col_normal.row(r) = normal.transpose();
        // n . (q - mid) >= half with q = other + h, h = diag(1/e) (p - phat_j).
        ws.col_offset[r] = half - normal.dot(other - mid);
        if (frozen || !problem.has_warm) continue;
        // Where exactly one of the two rows is extrapolated (past the horizon of that drone's
        // last solve), the plane moves to the trusted side's limit: the extrapolated drone gets
        // all the room between the two (it must re-plan that row), the trusted one keeps to its
        // own prediction. In h: n . h >= t with t = 2 half (own row extrapolated) or g (own
        // row trusted), g = n . (qhat_i - qhat_j); the pair still keeps 2 half apart.
        const bool own_trusted = k <= problem.own_trusted_rows;
        const bool other_trusted = k <= nb.trusted_rows;
        if (own_trusted == other_trusted) continue;
        ws.col_offset[r] = own_trusted ? normal.dot(own - other) : 2.0 * half;
      }
    }
  }
  for (int a = 0; a < kAxes; ++a) {
    const LiftedAxis& l = lifted_[ModelOf(a)];
    const Eigen::Vector3d c = problem.fixed.row(a).transpose();
    const Eigen::Vector2d s0(problem.position_m[a], problem.velocity_mps[a]);
    ws.pos_off.col(a) = l.position.fixed * c + l.position.state * s0;
    ws.vel_off.col(a) = l.velocity.fixed * c + l.velocity.state * s0;
    ws.acc_off.col(a) = l.acceleration.fixed * c + l.acceleration.state * s0;
    ws.input_off.col(a) = l.input_accel.fixed * c + l.input_accel.state * s0;
    for (int k = 1; k < k_steps; ++k) {
      ws.dacc_off(k, a) = (ws.pos_off(k + 1, a) - 2.0 * ws.pos_off(k, a) + ws.pos_off(k - 1, a)) /
                          (kModelDtS * kModelDtS);
    }
  }
  // The cost's linear term 2 w G^T c (tracking, predicted acceleration, input smoothness).
  const Pattern& pattern = PatternFor(problem.step);
  for (int a = 0; a < kAxes; ++a) {
    const LiftedAxis& l = lifted_[ModelOf(a)];
    FreeVector g = FreeVector::Zero();
    for (int k : pattern.waypoints) {
      g += settings_.tracking_weight * l.position.free.row(k).transpose() *
           (ws.pos_off(k, a) - problem.reference[k][a]);
    }
    g += settings_.smoothness_weight * l.acceleration.free.transpose() * ws.acc_off.col(a);
    g += settings_.input_smoothness_weight * l.input_accel.free.transpose() * ws.input_off.col(a);
    ws.g0[a] = 2.0 * g;
  }
}

void HorizonSolver::Evaluate(SolverWorkspace& ws) const {
  const int k_steps = settings_.horizon_steps;
  for (int a = 0; a < kAxes; ++a) {
    const int m = ModelOf(a);
    const LiftedAxis& l = lifted_[m];
    ws.pos.col(a).noalias() = l.position.free * ws.y[a];
    ws.pos.col(a) += ws.pos_off.col(a);
    ws.vel.col(a).noalias() = l.velocity.free * ws.y[a];
    ws.vel.col(a) += ws.vel_off.col(a);
    ws.acc.col(a).noalias() = l.acceleration.free * ws.y[a];
    ws.acc.col(a) += ws.acc_off.col(a);
    for (int k = 1; k < k_steps; ++k) {
      ws.dacc(k, a) =
          (ws.pos(k + 1, a) - 2.0 * ws.pos(k, a) + ws.pos(k - 1, a)) / (kModelDtS * kModelDtS);
    }
  }
}

double HorizonSolver::Project(const DroneProblem& problem, const Pattern& pattern,
                              SolverWorkspace& ws, Mode mode) const {
  const SolverSettings& s = settings_;
  const int k_steps = s.horizon_steps;
  const int kc = s.first_constrained_step;
  double worst = 0.0;
  // One constraint row: `value` must lie in the set `proj` projects onto.
  auto row = [&](const Eigen::Vector3d& value, auto&& proj, auto&& violation, auto z, auto u) {
    worst = std::max(worst, violation(value));
    if (mode == Mode::kInit) {
      z = proj(value).transpose();
      u.setZero();
    } else if (mode == Mode::kUpdate) {
      const Eigen::Vector3d shifted = value + u.transpose();
      const Eigen::Vector3d projected = proj(shifted);
      z = projected.transpose();
      u = (shifted - projected).transpose();
    }
  };
  auto box_proj = [&](const Eigen::Vector3d& p) -> Eigen::Vector3d {
    return p.cwiseMax(s.box_min_m).cwiseMin(s.box_max_m);
  };
  auto box_viol = [&](const Eigen::Vector3d& p) {
    return std::max((s.box_min_m - p).maxCoeff(), (p - s.box_max_m).maxCoeff());
  };
  auto speed_proj = [&](const Eigen::Vector3d& v) {
    return ProjectSpeed(v, s.max_speed_mps, s.max_vertical_speed_mps);
  };
  auto speed_viol = [&](const Eigen::Vector3d& v) {
    return SpeedViolation(v, s.max_speed_mps, s.max_vertical_speed_mps);
  };
  auto thrust_proj = [&](const Eigen::Vector3d& a) {
    return ProjectThrust(a, s.min_thrust_mps2, s.max_thrust_mps2);
  };
  auto thrust_viol = [&](const Eigen::Vector3d& a) {
    return ThrustViolation(a, s.min_thrust_mps2, s.max_thrust_mps2);
  };
  auto accel_proj = [&](const Eigen::Vector3d& a) {
    return ProjectBall(a, Eigen::Vector3d::Zero(), s.max_accel_mps2);
  };
  auto accel_viol = [&](const Eigen::Vector3d& a) {
    return std::max(0.0, a.norm() - s.max_accel_mps2);
  };

  for (int k = kc; k <= k_steps; ++k) {
    const Eigen::Vector3d p = ws.pos.row(k).transpose();
    const Eigen::Vector3d v = ws.vel.row(k).transpose();
    row(p, box_proj, box_viol, ws.z_box.row(k), ws.u_box.row(k));
    row(v, speed_proj, speed_viol, ws.z_vel.row(k), ws.u_vel.row(k));
    if (k < k_steps) {
      row(Eigen::Vector3d(ws.acc.row(k).transpose()), thrust_proj, thrust_viol, ws.z_acc.row(k),
          ws.u_acc.row(k));
      row(Eigen::Vector3d(ws.dacc.row(k).transpose()), accel_proj, accel_viol, ws.z_dacc.row(k),
          ws.u_dacc.row(k));
    }
  }
  if (problem.enforce_waypoints) {
    for (int k : pattern.constrained) {
      const Eigen::Vector3d centre = problem.reference[k];
      auto proj = [&](const Eigen::Vector3d& p) {
        return ProjectBall(p, centre, s.tracking_tolerance_m);
      };
      auto viol = [&](const Eigen::Vector3d& p) {
        return std::max(0.0, (p - centre).norm() - s.tracking_tolerance_m);
      };
      row(Eigen::Vector3d(ws.pos.row(k).transpose()), proj, viol, ws.z_wp.row(k), ws.u_wp.row(k));
    }
  }
  const Eigen::Vector3d inv_e = s.envelope_m.cwiseInverse();
  for (std::size_t j = 0; j < problem.neighbours.size(); ++j) {
    const Neighbour& nb = problem.neighbours[j];
    if (s.separating_planes) {
      for (int k = kc; k <= k_steps; ++k) {
        const int r = static_cast<int>(j) * (k_steps + 1) + k;
        const Eigen::Vector3d n = ws.col_normal.row(r).transpose();
        const double offset = ws.col_offset[r];
        // Projection onto the half-space {h : n . h >= offset} (n is a unit vector).
        auto proj = [&](const Eigen::Vector3d& h) -> Eigen::Vector3d {
          const double gap = offset - n.dot(h);
          return gap > 0.0 ? Eigen::Vector3d(h + gap * n) : h;
        };
        auto viol = [&](const Eigen::Vector3d& h) { return std::max(0.0, offset - n.dot(h)); };
        const Eigen::Vector3d h =
            (ws.pos.row(k).transpose() - nb.prediction[k]).cwiseProduct(inv_e);
        row(h, proj, viol, ws.z_col.row(r), ws.u_col.row(r));
      }
      continue;
    }
    // The ellipsoid form (AxSwarm): outside the neighbour's ellipsoid around its prediction.
    // Both drones of a pair are pushed apart; when the centres coincide the direction is fixed
    // by the drone order so that the two push in opposite directions.
    const Eigen::Vector3d fallback(problem.drone < nb.drone ? -1.0 : 1.0, 0.0, 0.0);
    // Inside the ellipsoid the target is on its surface, turned slightly to the right of the
    // direction away from the neighbour (about +z): the radial projection alone cannot separate
    // two drones flying exactly head-on (every push is along their common line), and since both
    // drones turn right of each other they pass on opposite sides.
    auto proj = [&](const Eigen::Vector3d& h) -> Eigen::Vector3d {
      const double n = h.norm();
      if (n >= 1.0) return h;
      const Eigen::Vector3d dir = n < 1e-12 ? fallback : Eigen::Vector3d(h / n);
      Eigen::Vector3d right = dir.cross(Eigen::Vector3d::UnitZ());
      if (right.norm() < 1e-6) right = dir.cross(Eigen::Vector3d::UnitX());
      return (dir + kTurnRight * right.normalized()).normalized();
    };
    auto viol = [](const Eigen::Vector3d& h) { return std::max(0.0, 1.0 - h.norm()); };
    for (int k = kc; k <= k_steps; ++k) {
      const Eigen::Vector3d h = (ws.pos.row(k).transpose() - nb.prediction[k]).cwiseProduct(inv_e);
      const int r = static_cast<int>(j) * (k_steps + 1) + k;
      row(h, proj, viol, ws.z_col.row(r), ws.u_col.row(r));
    }
  }
  return worst;
}

double HorizonSolver::Cost(const DroneProblem& problem,
                           const Eigen::Matrix<double, 3, kFreeCount>& free) const {
  SolverWorkspace ws;
  ComputeOffsets(problem, ws);
  for (int a = 0; a < kAxes; ++a) ws.y[a] = free.row(a).transpose();
  Evaluate(ws);
  double cost = 0.0;
  for (int k : PatternFor(problem.step).waypoints) {
    cost += settings_.tracking_weight *
            (ws.pos.row(k).transpose() - problem.reference[k]).squaredNorm();
  }
  cost += settings_.smoothness_weight * ws.acc.squaredNorm();
  for (int a = 0; a < kAxes; ++a) {
    const LiftedAxis& l = lifted_[ModelOf(a)];
    const Eigen::VectorXd input = l.input_accel.free * ws.y[a] + ws.input_off.col(a);
    cost += settings_.input_smoothness_weight * input.squaredNorm();
  }
  return cost;
}

ExplicitProblem HorizonSolver::Explicit(const DroneProblem& problem) const {
  const SolverSettings& s = settings_;
  const int k_steps = s.horizon_steps;
  const int kc = s.first_constrained_step;
  const double inf = std::numeric_limits<double>::infinity();
  SolverWorkspace ws;
  ComputeOffsets(problem, ws);
  const Pattern& pattern = PatternFor(problem.step);
  ExplicitProblem out;
  for (int a = 0; a < kAxes; ++a) {
    out.hessian[a] = pattern.q0[ModelOf(a)];
    out.gradient[a] = ws.g0[a];
  }
  out.constant = Cost(problem, Eigen::Matrix<double, 3, kFreeCount>::Zero());
  auto rows = [&](auto&& free_row, const Eigen::Vector3d& c, const Eigen::Vector3d& scale,
                  double lower_sq, double upper_sq) {
    ExplicitProblem::NormRow r;
    for (int a = 0; a < kAxes; ++a) r.g[a] = free_row(a).transpose() * scale[a];
    r.c = c.cwiseProduct(scale);
    r.lower_sq = lower_sq;
    r.upper_sq = upper_sq;
    out.norms.push_back(r);
  };
  const Eigen::Vector3d one = Eigen::Vector3d::Ones();
  for (int k = kc; k <= k_steps; ++k) {
    auto p_row = [&](int a) { return lifted_[ModelOf(a)].position.free.row(k); };
    auto v_row = [&](int a) { return lifted_[ModelOf(a)].velocity.free.row(k); };
    rows(v_row, ws.vel_off.row(k).transpose(), one, -inf, s.max_speed_mps * s.max_speed_mps);
    for (int a = 0; a < kAxes; ++a) {
      out.linear.push_back(
          {a, p_row(a).transpose(), ws.pos_off(k, a), s.box_min_m[a], s.box_max_m[a]});
    }
    out.linear.push_back({2, v_row(2).transpose(), ws.vel_off(k, 2), -s.max_vertical_speed_mps,
                          s.max_vertical_speed_mps});
    if (k < k_steps) {
      auto a_row = [&](int a) { return lifted_[ModelOf(a)].acceleration.free.row(k); };
      auto d_row = [&](int a) { return dacc_free_[ModelOf(a)].row(k); };
      Eigen::Vector3d thrust = ws.acc_off.row(k).transpose();
      thrust.z() += kGravityMps2;
      rows(a_row, thrust, one, s.min_thrust_mps2 * s.min_thrust_mps2,
           s.max_thrust_mps2 * s.max_thrust_mps2);
      rows(d_row, ws.dacc_off.row(k).transpose(), one, -inf, s.max_accel_mps2 * s.max_accel_mps2);
    }
    for (std::size_t j = 0; j < problem.neighbours.size(); ++j) {
      const Neighbour& nb = problem.neighbours[j];
      if (!s.separating_planes) {
        rows(p_row, ws.pos_off.row(k).transpose() - nb.prediction[k], s.envelope_m.cwiseInverse(),
             1.0, inf);
        continue;
      }
      // n . diag(1/e) (p_k - phat_j,k) >= offset, p_k = free rows y + pos_off.
      const int r = static_cast<int>(j) * (k_steps + 1) + k;
      const Eigen::Vector3d w =
          ws.col_normal.row(r).transpose().cwiseProduct(s.envelope_m.cwiseInverse());
      ExplicitProblem::CoupledRow row;
      for (int a = 0; a < kAxes; ++a) row.g[a] = p_row(a).transpose() * w[a];
      row.c = w.dot(ws.pos_off.row(k).transpose() - nb.prediction[k]);
      row.lower = ws.col_offset[r];
      out.coupled.push_back(row);
    }
  }
  if (problem.enforce_waypoints) {
    for (int k : pattern.constrained) {
      auto p_row = [&](int a) { return lifted_[ModelOf(a)].position.free.row(k); };
      rows(p_row, ws.pos_off.row(k).transpose() - problem.reference[k], one, -inf,
           s.tracking_tolerance_m * s.tracking_tolerance_m);
    }
  }
  return out;
}

double HorizonSolver::MaxViolation(const DroneProblem& problem,
                                   const Eigen::Matrix<double, 3, kFreeCount>& free) const {
  SolverWorkspace ws;
  ComputeOffsets(problem, ws);
  for (int a = 0; a < kAxes; ++a) ws.y[a] = free.row(a).transpose();
  Evaluate(ws);
  return Project(problem, PatternFor(problem.step), ws, Mode::kMeasure);
}

DroneSolution HorizonSolver::Finish(SolverWorkspace& ws, SolveStatus status, int iterations,
                                    double violation) const {
  const int k_steps = settings_.horizon_steps;
  DroneSolution out;
  out.status = status;
  out.iterations = iterations;
  out.max_violation = violation;
  for (int a = 0; a < kAxes; ++a) out.free.row(a) = ws.y[a].transpose();
  out.positions.resize(static_cast<std::size_t>(k_steps + 1));
  out.velocities.resize(static_cast<std::size_t>(k_steps + 1));
  for (int k = 0; k <= k_steps; ++k) {
    out.positions[static_cast<std::size_t>(k)] = ws.pos.row(k).transpose();
    out.velocities[static_cast<std::size_t>(k)] = ws.vel.row(k).transpose();
  }
  return out;
}

DroneSolution HorizonSolver::Predict(const DroneProblem& problem,
                                     const Eigen::Matrix<double, 3, kFreeCount>& free) const {
  SolverWorkspace ws;
  ComputeOffsets(problem, ws);
  for (int a = 0; a < kAxes; ++a) ws.y[a] = free.row(a).transpose();
  Evaluate(ws);
  const double violation = Project(problem, PatternFor(problem.step), ws, Mode::kMeasure);
  return Finish(ws, SolveStatus::kNotConverged, 0, violation);
}

DroneSolution HorizonSolver::Solve(const DroneProblem& problem, SolverWorkspace& ws) const {
  const SolverSettings& s = settings_;
  const int k_steps = s.horizon_steps;
  const Pattern& pattern = PatternFor(problem.step);
  ComputeOffsets(problem, ws);
  auto finish = [&](SolveStatus status, int iterations, double violation) {
    return Finish(ws, status, iterations, violation);
  };

  // Early exit: the minimiser of the cost alone, when it is already feasible.
  for (int a = 0; a < kAxes; ++a) ws.y[a] = pattern.unconstrained[ModelOf(a)].solve(-ws.g0[a]);
  Evaluate(ws);
  const double unconstrained_violation = Project(problem, pattern, ws, Mode::kMeasure);
  if (unconstrained_violation <= s.constraint_tolerance) {
    return finish(SolveStatus::kUnconstrained, 0, unconstrained_violation);
  }

  // ADMM from the warm start.
  if (problem.has_warm) {
    for (int a = 0; a < kAxes; ++a) ws.y[a] = problem.warm.row(a).transpose();
    Evaluate(ws);
  }
  double violation = Project(problem, pattern, ws, Mode::kInit);
  const int neighbours = static_cast<int>(problem.neighbours.size());
  // The shared factors are those of the fast schedule.
  const bool shared = neighbours == 0 && problem.enforce_waypoints && !problem.gentle;
  const std::vector<double>& rhos = problem.gentle ? gentle_schedule_ : rho_schedule_;
  const int max_iterations = problem.gentle ? s.gentle_max_iterations : s.max_iterations;
  std::array<Eigen::LLT<FreeMatrix>, 2> local;
  const Eigen::Vector3d inv_e = s.envelope_m.cwiseInverse();
  double rho_prev = 0.0;
  for (int it = 0; it < max_iterations; ++it) {
    const std::size_t level = std::min<std::size_t>(static_cast<std::size_t>(it), rhos.size() - 1);
    const double rho = rhos[level];
    if (rho != rho_prev) {
      if (rho_prev > 0.0) {
        // Scaled duals: u = lambda / rho.
        const double scale = rho_prev / rho;
        for (auto* u : {&ws.u_box, &ws.u_wp, &ws.u_vel, &ws.u_acc, &ws.u_dacc, &ws.u_col}) {
          *u *= scale;
        }
      }
      if (!shared) {
        for (int m = 0; m < 2; ++m) {
          local[m].compute(Hessian(pattern, m, rho, neighbours, problem.enforce_waypoints));
        }
      }
      rho_prev = rho;
    }
    const auto& factors = shared ? pattern.admm[level] : local;
    // Right-hand side: -g0 + rho sum G^T (z - u - c).
    ws.t_pos = rho * (ws.z_box - ws.u_box - ws.pos_off);
    ws.t_pos.topRows(s.first_constrained_step).setZero();
    if (problem.enforce_waypoints) {
      for (int k : pattern.constrained) {
        ws.t_pos.row(k) += rho * (ws.z_wp.row(k) - ws.u_wp.row(k) - ws.pos_off.row(k));
      }
    }
    for (int j = 0; j < neighbours; ++j) {
      const Neighbour& nb = problem.neighbours[static_cast<std::size_t>(j)];
      for (int k = s.first_constrained_step; k <= k_steps; ++k) {
        const int r = j * (k_steps + 1) + k;
        const Eigen::Vector3d c =
            (ws.pos_off.row(k).transpose() - nb.prediction[k]).cwiseProduct(inv_e);
        const Eigen::Vector3d target =
            ws.z_col.row(r).transpose() - ws.u_col.row(r).transpose() - c;
        ws.t_pos.row(k) += rho * target.cwiseProduct(inv_e).transpose();
      }
    }
    ws.t_vel = rho * (ws.z_vel - ws.u_vel - ws.vel_off);
    ws.t_vel.topRows(s.first_constrained_step).setZero();
    ws.t_acc = rho * (ws.z_acc - ws.u_acc - ws.acc_off);
    ws.t_acc.topRows(s.first_constrained_step).setZero();
    ws.t_dacc = rho * (ws.z_dacc - ws.u_dacc - ws.dacc_off);
    ws.t_dacc.topRows(s.first_constrained_step).setZero();
    for (int a = 0; a < kAxes; ++a) {
      const int m = ModelOf(a);
      const LiftedAxis& l = lifted_[m];
      FreeVector b = -ws.g0[a];
      b.noalias() += l.position.free.transpose() * ws.t_pos.col(a);
      b.noalias() += l.velocity.free.transpose() * ws.t_vel.col(a);
      b.noalias() += l.acceleration.free.transpose() * ws.t_acc.col(a);
      b.noalias() += dacc_free_[m].transpose() * ws.t_dacc.col(a);
      ws.y[a] = factors[m].solve(b);
    }
    Evaluate(ws);
    violation = Project(problem, pattern, ws, Mode::kUpdate);
    if (violation <= s.constraint_tolerance) {
      return finish(SolveStatus::kConverged, it + 1, violation);
    }
  }
  return finish(SolveStatus::kNotConverged, max_iterations, violation);
}

}  // namespace swan::safety
