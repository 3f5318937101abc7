// One drone's MPC problem at one step (the paper's eq. 16) and its solver: alternating
// minimisation / ADMM with closed-form projections, as in AxSwarm (reference implementation §2.4),
// restructured for speed.
//
// Problem, per drone, over the horizon k = 0 .. K (t_k = t_i + k dt, dt = 1/8 s):
//   minimise   w_track sum_{s in S} |p_s - Gamma(t_s)|^2          (tracking, the cost form of 16c)
//            + w_smooth sum_k |a_k|^2 + w_input sum_k |r''(t_k)|^2  (16a)
//   subject to the closed-loop model (15, 16b) from the current state (16d), exact input
//   continuity (16e: eliminated, see horizon_model.h), and for the controllable rows
//   k >= first_constrained_step:
//     |p_s - Gamma(t_s)| <= tracking_tolerance_m for the waypoints s in S (16c, with tolerance)
//     |v_k| <= v_max, |v_z,k| <= v_z,max                                     (16f)
//     f_min <= |a_k + g e_z| <= f_max                                          (16g)
//     |(p_{k+1} - 2 p_k + p_{k-1}) / dt^2| <= a_max   (the acceleration of the exported C^2 fit
//                                                      through the predicted positions)
//     box_min <= p_k <= box_max                                              (flight volume)
//     n_jk . (q_k - qhat_j,k) >= t_jk for every neighbour j (16h, separating planes: the
//                                                      default, see below)
//     or |diag(1/e) (p_k - phat_j,k)| >= 1                 (16h, AxSwarm's ellipsoid form)
//   where q = diag(1/e) p (e = the envelope times the safety factor), phat_j are the
//   neighbours' predictions from the previous MPC step (Jacobi) and phat_i this drone's own.
//
// Collision avoidance as separating half-spaces (16h made convex and pairwise consistent;
// SolverSettings::separating_planes). AxSwarm keeps each drone outside the neighbours' ellipsoids
// around phat_j; that set is not convex (ADMM projections onto it oscillate between sides when
// several neighbours surround a drone), and since both drones of a pair move while each avoids
// the other's old prediction, the two new plans can still meet. Instead, in envelope-normalised
// coordinates, the pair (i, j) at row k is split by a plane between the two previous
// predictions qhat_i,k and qhat_j,k with unit normal n along d = qhat_i,k - qhat_j,k (turned
// about +z, below); g = n . d. Drone i keeps n . (q_i,k - qhat_j,k) >= t_i and drone j the same
// with -n and t_j, where t_i + t_j = g + 2 h: then n . (q_i,k - q_j,k) >= 2 h whatever the two
// solves return, so the pair is clear (2 h = 1 plus twice a margin for the solver tolerance)
// at every row: the Jacobi scheme is safe by construction, and between two rows the drones stay
// in their convex half-spaces too. Normally the plane passes through the midpoint, t = g/2 + h.
// Where exactly one of the two rows is extrapolated past the horizon of that drone's last solve
// (Neighbour::trusted_rows), the extrapolated drone takes t = 2 h (all the room) and the other
// t = g (it keeps to its prediction): a plan that fell back to its previous one several steps
// in a row has a shifted tail that runs off, and a midpoint plane there would hold it to that.
// Predictions already closer than 2 h (g < 1, e.g. at the start) get h = g/2 plus
// DroneProblem::separation_growth: the pair must move apart by that much per step; a second
// solve with no growth keeps the previous plan feasible (recursive feasibility), which makes
// that plan the safe fallback of a failed solve (safety_filter.h). A plane perpendicular to d
// deadlocks drones flying exactly head-on, so the normal turns about +z by up to kTurnRad (as
// far as the previous plan stays clear of it, n . d >= 1): both drones slide to their right,
// and in a crossing of many they circle past each other. At the first step, where the
// predictions are the references, the plane of the last row before an overlap holds for the
// rows after it (the drones stop short of a conflict rather than being split through it).
//
// The waypoints S are the steps whose global index is a multiple of waypoint_interval_steps.
//
// Solver. The cost is per axis, and in the free variables y (8 per axis) every constraint is
// affine, G y + c, followed by a set the value must lie in (a ball, a shell, a box, the outside of
// a ball). ADMM in scaled form: y <- argmin cost + rho/2 sum |G y + c - z + u|^2 (an 8 x 8
// Cholesky solve per axis; x and y share the matrix), z <- Proj(G y + c + u) (closed form, per
// row), u <- u + G y + c - z. rho follows the schedule rho_init * rho_growth^i up to rho_max; the
// Cholesky factors for each rho of the schedule are built once per waypoint pattern and shared by
// every drone without active neighbours (most drones), and once per solve otherwise.
// The solve starts with the unconstrained minimiser (the cost alone): when it already satisfies
// every constraint it is the solution (early exit). Otherwise ADMM starts from the warm start
// (the previous step's solution shifted in time) and stops when every constraint is satisfied to
// within constraint_tolerance, or after max_iterations (status kNotConverged).
//
// Two rho schedules. The fast one (rho_init 10, x3 per iteration, 1e5 after 10 iterations)
// solves the common cases in a few iterations. With many neighbours and the ellipsoid form it
// fails: the collision sets are not convex, and once rho is large the iterate is pinned to the
// projections chosen in the first iterations, which then cycle. Measured on the 50-drone crossing
// (CrossingPlan(50, 3, 8)): 63 of the 100 solves of step 0 (20 neighbours each) ended 0.07 to 0.97
// (normalised) inside a neighbour after 1000 iterations while Ipopt found feasible points for the
// same problems; the gentle schedule (1, x1.1, 1e4) converged on 5 of 6 of them in about 300
// iterations. The filter therefore solves a failed drone-step again with the gentle schedule
// (DroneProblem::gentle).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <limits>
#include <span>
#include <vector>

#include "core/safety/horizon_model.h"

namespace swan::safety {

struct SolverSettings {
  int horizon_steps = 50;
  int waypoint_interval_steps = 2;
  int first_constrained_step = 3;
  double tracking_weight = 1e3;
  double smoothness_weight = 10.0;
  double input_smoothness_weight = 10.0;
  double tracking_tolerance_m = 0.1;
  double max_speed_mps = 1.0;
  double max_vertical_speed_mps = 1.0;
  double max_accel_mps2 = 1.0;
  double min_thrust_mps2 = 0.0;
  double max_thrust_mps2 = 20.0;
  Eigen::Vector3d box_min_m = Eigen::Vector3d::Constant(-1e3);
  Eigen::Vector3d box_max_m = Eigen::Vector3d::Constant(1e3);
  // Semi-axes of the avoidance ellipsoid (the preset envelope times the safety factor).
  Eigen::Vector3d envelope_m = Eigen::Vector3d::Constant(0.3);
  // true: collision avoidance as separating half-spaces (see above); false: AxSwarm's form,
  // |diag(1/e) (p_k - phat_j,k)| >= 1 (outside the neighbour's ellipsoid, not convex).
  bool separating_planes = false;
  double rho_init = 10.0;
  double rho_growth = 3.0;
  double rho_max = 1e5;
  int max_iterations = 200;
  // The gentle schedule of a rescue solve (DroneProblem::gentle): rho grows slowly from a small
  // value, so the projections onto the collision constraints (not convex) can still change sides
  // while the cost matters (see the file comment).
  double gentle_rho_init = 1.0;
  double gentle_rho_growth = 1.1;
  double gentle_rho_max = 1e4;
  int gentle_max_iterations = 3000;
  double constraint_tolerance = 0.01;
};

// A neighbour's predicted positions phat_j,k for k = 0 .. K, aligned with this drone's horizon.
struct Neighbour {
  int drone = -1;
  const Eigen::Vector3d* prediction = nullptr;  // K + 1 positions
  // Rows k > this of the prediction are extrapolated past the horizon of the neighbour's last
  // solve (separating planes give them less weight, see drone_solver.cc).
  int trusted_rows = std::numeric_limits<int>::max();
};

struct DroneProblem {
  int drone = 0;
  int step = 0;  // the global MPC step index i (selects the waypoint pattern)
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  // Per axis (rows x, y, z): c0, c1, c2 fixed by input continuity.
  Eigen::Matrix<double, 3, kFixedCount> fixed = Eigen::Matrix<double, 3, kFixedCount>::Zero();
  // Per axis: the free coefficients to warm-start ADMM from.
  Eigen::Matrix<double, 3, kFreeCount> warm = Eigen::Matrix<double, 3, kFreeCount>::Zero();
  // Gamma(t_i + k dt), k = 0 .. K.
  const Eigen::Vector3d* reference = nullptr;
  std::span<const Neighbour> neighbours;
  // This drone's own prediction from the previous step, aligned like the neighbours' (K + 1
  // positions): the other half of every separating plane. Required when there are neighbours.
  const Eigen::Vector3d* own_prediction = nullptr;
  int own_trusted_rows = std::numeric_limits<int>::max();
  // false: the waypoints stay in the cost but their tolerance is not a constraint (the relaxed
  // solve that puts safety before tracking).
  bool enforce_waypoints = true;
  // false: no previous plan (the first step); ADMM starts from the unconstrained minimiser.
  bool has_warm = true;
  // true: ADMM follows the gentle rho schedule (SolverSettings::gentle_*), for a second attempt
  // after the fast schedule did not converge.
  bool gentle = false;
  // Separating planes: how much closer than the envelope two previous predictions may ask to
  // move apart per step (see drone_solver.cc); 0 keeps the previous plan feasible.
  double separation_growth = 0.05;
};

enum class SolveStatus { kUnconstrained, kConverged, kNotConverged };

struct DroneSolution {
  SolveStatus status = SolveStatus::kNotConverged;
  int iterations = 0;
  // The largest constraint violation left (in each constraint's units; <= tolerance on success).
  double max_violation = 0.0;
  Eigen::Matrix<double, 3, kFreeCount> free = Eigen::Matrix<double, 3, kFreeCount>::Zero();
  std::vector<Eigen::Vector3d> positions;   // predicted p_k, k = 0 .. K
  std::vector<Eigen::Vector3d> velocities;  // predicted v_k, k = 0 .. K
  double cost = 0.0;
};

// The same problem written out explicitly (for the Ipopt reference): the cost is, per axis a,
// 1/2 y_a^T hessian_a y_a + gradient_a^T y_a, plus `constant`; a norm row requires
// lower_sq <= |(g_x^T y_x, g_y^T y_y, g_z^T y_z) + c|^2 <= upper_sq, a linear row
// lower <= g^T y_axis + c <= upper. Infinite bounds are +-infinity.
struct ExplicitProblem {
  struct NormRow {
    std::array<FreeVector, 3> g;
    Eigen::Vector3d c;
    double lower_sq;
    double upper_sq;
  };
  struct LinearRow {
    int axis;
    FreeVector g;
    double c;
    double lower;
    double upper;
  };
  // lower <= g_x^T y_x + g_y^T y_y + g_z^T y_z + c (the separating half-spaces).
  struct CoupledRow {
    std::array<FreeVector, 3> g;
    double c;
    double lower;
  };
  std::array<FreeMatrix, 3> hessian;
  std::array<FreeVector, 3> gradient;
  double constant = 0.0;
  std::vector<NormRow> norms;
  std::vector<LinearRow> linear;
  std::vector<CoupledRow> coupled;
};

// Scratch memory for one thread; contents never carry between solves (results do not depend on
// which workspace a solve uses).
struct SolverWorkspace {
  using Rows3 = Eigen::Matrix<double, Eigen::Dynamic, 3>;
  Rows3 pos_off, vel_off, acc_off, dacc_off, input_off;
  Rows3 pos, vel, acc, dacc;
  Rows3 z_box, u_box, z_wp, u_wp, z_vel, u_vel, z_acc, u_acc, z_dacc, u_dacc;
  Rows3 z_col, u_col;  // (K + 1) rows per neighbour, stacked
  // Per neighbour row: the half-space n . h >= offset in h = diag(1/e) (p_k - phat_j,k).
  Rows3 col_normal;
  Eigen::VectorXd col_offset;
  Rows3 t_pos, t_vel, t_acc, t_dacc;
  std::array<FreeVector, 3> g0;
  std::array<FreeVector, 3> y;
};

class HorizonSolver {
 public:
  // settings must be valid (checked by SafetyParams::Validate upstream); asserts otherwise.
  explicit HorizonSolver(const SolverSettings& settings);
  ~HorizonSolver();
  HorizonSolver(const HorizonSolver&) = delete;
  HorizonSolver& operator=(const HorizonSolver&) = delete;

  [[nodiscard]] const SolverSettings& Settings() const { return settings_; }
  [[nodiscard]] int HorizonSteps() const { return settings_.horizon_steps; }
  // Thread-safe (const); `workspace` must be used by one thread at a time.
  [[nodiscard]] DroneSolution Solve(const DroneProblem& problem, SolverWorkspace& workspace) const;
  // The predicted trajectory for given free coefficients (status kNotConverged, 0 iterations).
  [[nodiscard]] DroneSolution Predict(const DroneProblem& problem,
                                      const Eigen::Matrix<double, 3, kFreeCount>& free) const;
  // The objective of eq. 16a plus tracking for given free coefficients (for comparisons with
  // the Ipopt reference), and the predicted trajectory.
  [[nodiscard]] double Cost(const DroneProblem& problem,
                            const Eigen::Matrix<double, 3, kFreeCount>& free) const;
  [[nodiscard]] ExplicitProblem Explicit(const DroneProblem& problem) const;
  // The largest violation of any constraint of `problem` by the free coefficients `free`,
  // in each constraint's units (0 when feasible).
  [[nodiscard]] double MaxViolation(const DroneProblem& problem,
                                    const Eigen::Matrix<double, 3, kFreeCount>& free) const;
  // Lifted matrices per model (0: x and y, 1: z).
  [[nodiscard]] const LiftedAxis& Lifted(int model) const { return lifted_[model]; }
  // The waypoint steps k (0 .. K) of the horizon starting at global step `step`.
  [[nodiscard]] std::vector<int> WaypointSteps(int step) const;

 private:
  struct Pattern {
    std::vector<int> waypoints;    // cost rows k in [1, K]
    std::vector<int> constrained;  // waypoint rows k >= first_constrained_step
    std::array<FreeMatrix, 2> q0;
    std::array<FreeMatrix, 2> m_wp;
    std::array<Eigen::LLT<FreeMatrix>, 2> unconstrained;
    // Per level of the rho schedule, without neighbours, waypoints enforced.
    std::vector<std::array<Eigen::LLT<FreeMatrix>, 2>> admm;
  };
  enum class Mode { kMeasure, kInit, kUpdate };
  DroneSolution Finish(SolverWorkspace& ws, SolveStatus status, int iterations,
                       double violation) const;
  void ComputeOffsets(const DroneProblem& problem, SolverWorkspace& ws) const;
  void Evaluate(SolverWorkspace& ws) const;
  // Returns the largest violation of the current values; kInit also sets z = Proj(value), u = 0;
  // kUpdate does the ADMM z and u updates.
  double Project(const DroneProblem& problem, const Pattern& pattern, SolverWorkspace& ws,
                 Mode mode) const;
  [[nodiscard]] const Pattern& PatternFor(int step) const;
  [[nodiscard]] FreeMatrix Hessian(const Pattern& pattern, int model, double rho, int neighbours,
                                   bool waypoints) const;

  SolverSettings settings_;
  std::array<LiftedAxis, 2> lifted_;
  std::array<FreeRows, 2> dacc_free_;  // the second difference of positions / dt^2, K rows
  std::array<FreeMatrix, 2> m_rest_;   // box + speed + thrust + acceleration Grams
  std::array<FreeMatrix, 2> m_col_;    // one neighbour's Gram before the 1/e^2 scaling
  std::vector<Pattern> patterns_;
  std::vector<double> rho_schedule_;
  std::vector<double> gentle_schedule_;
};

}  // namespace swan::safety
