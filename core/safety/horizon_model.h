// The prediction model of the safety filter: the identified Crazyflie closed-loop model (the
// paper's eq. 15; reference implementation §1.7) lifted over the MPC horizon, with the reference
// input parameterised as a degree-10 Bernstein polynomial per axis (AxSwarm, reference §2.1).
//
// Per axis the state is s = (p, v) (m, m/s) and the input u = (r, dr/dt), the reference position
// and its analytic time derivative at the MPC step. At the model's fixed rate of 8 Hz:
//   p+ = p + dt v
//   v+ = k_p (r - p) + k_v v + k_rv dr/dt             (the B, A rows of eq. 15)
//   a  = c_p (r - p) + c_v v + c_rv dr/dt             (A', B': the acceleration the model predicts)
// The axes are decoupled and x, y share one model, so every matrix here is per axis: the
// 33-variable problem of AxSwarm splits into three 11-variable blocks.
//
// Input continuity (eq. 16e) fixes the reference's value, first and second derivative at the start
// of the horizon, which for a Bernstein polynomial fixes exactly its first three coefficients
// c0, c1, c2. The solver eliminates them: the free variables are y = (c3 .. c10), and every
// predicted quantity is affine in y: q = G y + G_fix c_fix + G_state s0.
#pragma once

#include <Eigen/Core>
#include <array>

namespace swan::safety {

// The MPC rate of the identified model (Hz); the model is only valid at this rate.
inline constexpr double kModelRateHz = 8.0;
inline constexpr double kModelDtS = 1.0 / kModelRateHz;
inline constexpr int kBernsteinDegree = 10;
inline constexpr int kCoefficientCount = kBernsteinDegree + 1;
inline constexpr int kFixedCount = 3;                               // c0, c1, c2 (eq. 16e)
inline constexpr int kFreeCount = kCoefficientCount - kFixedCount;  // 8

using FreeVector = Eigen::Matrix<double, kFreeCount, 1>;
using FreeMatrix = Eigen::Matrix<double, kFreeCount, kFreeCount>;
using CoeffVector = Eigen::Matrix<double, kCoefficientCount, 1>;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using FreeRows = Eigen::Matrix<double, Eigen::Dynamic, kFreeCount, Eigen::RowMajor>;

// Coefficients of one axis of the closed-loop model (see the file comment).
struct AxisModel {
  double k_p = 0.0;
  double k_v = 0.0;
  double k_rv = 0.0;
  double c_p = 0.0;
  double c_v = 0.0;
  double c_rv = 0.0;
};

// The identified 8 Hz Crazyflie model (x and y share index 0; z is index 1).
std::array<AxisModel, 2> CrazyflieClosedLoopModel();

// Bernstein basis of `kBernsteinDegree` over [0, duration_s]: the `derivative`-th time derivative
// (0, 1, 2) of every basis polynomial at local time t_s.
CoeffVector BernsteinBasis(double t_s, double duration_s, int derivative);

// The reference's coefficients c0, c1, c2 from its value, rate and second rate at t = 0.
Eigen::Vector3d FixedCoefficients(double r, double dr, double ddr, double duration_s);

// The matrix S with (S c) the coefficients of t -> r_c(t + shift_s) over the same interval
// (the warm start shifted in time; exact for polynomials of the degree).
Eigen::Matrix<double, kCoefficientCount, kCoefficientCount> ShiftMatrix(double duration_s,
                                                                        double shift_s);

// One axis's lifted model over K steps: rows k = 0 .. K of position and velocity, rows
// k = 0 .. K-1 of the model acceleration and of the reference's second derivative (nodes at
// t_k = k dt, the polynomial spans [0, (K-1) dt]). Each quantity q_k = free.row(k) y +
// fixed.row(k) c_fix + state.row(k) s0.
struct LiftedQuantity {
  FreeRows free;    // rows x kFreeCount
  RowMatrix fixed;  // rows x kFixedCount
  RowMatrix state;  // rows x 2 (p0, v0)
};

struct LiftedAxis {
  LiftedQuantity position;      // K + 1 rows
  LiftedQuantity velocity;      // K + 1 rows
  LiftedQuantity acceleration;  // K rows (model acceleration a_k, eq. 15 A', B')
  LiftedQuantity input_accel;   // K rows (d^2 r / dt^2 at the nodes: input smoothness, 16a)
};

// horizon_steps = K >= 4.
LiftedAxis LiftAxis(const AxisModel& model, int horizon_steps);

// The reference polynomial's span for a horizon of K steps: (K - 1) dt.
inline double PolynomialDurationS(int horizon_steps) { return (horizon_steps - 1) * kModelDtS; }

}  // namespace swan::safety
