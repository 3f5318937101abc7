#include "core/safety/ipopt_reference.h"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <chrono>
#include <cmath>
#include <mutex>

namespace swan::safety {
namespace {

using Ipopt::Index;
using Ipopt::Number;

constexpr Number kInfinity = 2e19;  // Ipopt's "no bound" (above nlp_upper_bound_inf = 1e19)
constexpr int kVars = 3 * kFreeCount;

Number Bound(double v) { return std::isinf(v) ? (v > 0 ? kInfinity : -kInfinity) : v; }

// Variables: y_x, y_y, y_z (8 each). Constraints: the norm rows, the linear rows, then the
// coupled (half-space) rows of ExplicitProblem. The Hessian of the Lagrangian is block diagonal per
// axis.
class DroneNlp : public Ipopt::TNLP {
 public:
  DroneNlp(const ExplicitProblem& p, const Eigen::Matrix<double, 3, kFreeCount>& start)
      : p_(p), start_(start) {}

  Eigen::Matrix<double, 3, kFreeCount> solution = Eigen::Matrix<double, 3, kFreeCount>::Zero();

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = kVars;
    m = static_cast<Index>(p_.norms.size() + p_.linear.size() + p_.coupled.size());
    nnz_jac = static_cast<Index>((p_.norms.size() + p_.coupled.size()) * kVars +
                                 p_.linear.size() * kFreeCount);
    nnz_h = 3 * kFreeCount * (kFreeCount + 1) / 2;
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index /*m*/, Number* g_l,
                       Number* g_u) override {
    for (Index i = 0; i < n; ++i) {
      x_l[i] = -kInfinity;
      x_u[i] = kInfinity;
    }
    Index r = 0;
    for (const auto& row : p_.norms) {
      g_l[r] = Bound(row.lower_sq);
      g_u[r] = Bound(row.upper_sq);
      ++r;
    }
    for (const auto& row : p_.linear) {
      g_l[r] = Bound(row.lower - row.c);
      g_u[r] = Bound(row.upper - row.c);
      ++r;
    }
    for (const auto& row : p_.coupled) {
      g_l[r] = Bound(row.lower - row.c);
      g_u[r] = kInfinity;
      ++r;
    }
    return true;
  }

  bool get_starting_point(Index /*n*/, bool init_x, Number* x, bool /*init_z*/, Number* /*z_L*/,
                          Number* /*z_U*/, Index /*m*/, bool /*init_lambda*/,
                          Number* /*lambda*/) override {
    if (init_x) {
      for (int a = 0; a < 3; ++a) {
        for (int j = 0; j < kFreeCount; ++j) x[a * kFreeCount + j] = start_(a, j);
      }
    }
    return true;
  }

  bool eval_f(Index /*n*/, const Number* x, bool /*new_x*/, Number& f) override {
    f = p_.constant;
    for (int a = 0; a < 3; ++a) {
      const Eigen::Map<const FreeVector> y(x + a * kFreeCount);
      f += 0.5 * y.dot(p_.hessian[a] * y) + p_.gradient[a].dot(y);
    }
    return true;
  }

  bool eval_grad_f(Index /*n*/, const Number* x, bool /*new_x*/, Number* grad) override {
    for (int a = 0; a < 3; ++a) {
      const Eigen::Map<const FreeVector> y(x + a * kFreeCount);
      Eigen::Map<FreeVector>(grad + a * kFreeCount) = p_.hessian[a] * y + p_.gradient[a];
    }
    return true;
  }

  bool eval_g(Index /*n*/, const Number* x, bool /*new_x*/, Index /*m*/, Number* g) override {
    Index r = 0;
    for (const auto& row : p_.norms) g[r++] = Value(row, x).squaredNorm();
    for (const auto& row : p_.linear) {
      g[r++] = row.g.dot(Eigen::Map<const FreeVector>(x + row.axis * kFreeCount));
    }
    for (const auto& row : p_.coupled) {
      double v = 0.0;
      for (int a = 0; a < 3; ++a)
        v += row.g[a].dot(Eigen::Map<const FreeVector>(x + a * kFreeCount));
      g[r++] = v;
    }
    return true;
  }

  bool eval_jac_g(Index /*n*/, const Number* x, bool /*new_x*/, Index /*m*/, Index /*nele*/,
                  Index* i_row, Index* j_col, Number* values) override {
    Index e = 0;
    Index r = 0;
    if (values == nullptr) {
      for (std::size_t c = 0; c < p_.norms.size(); ++c, ++r) {
        for (Index j = 0; j < kVars; ++j, ++e) {
          i_row[e] = r;
          j_col[e] = j;
        }
      }
      for (const auto& row : p_.linear) {
        for (Index j = 0; j < kFreeCount; ++j, ++e) {
          i_row[e] = r;
          j_col[e] = row.axis * kFreeCount + j;
        }
        ++r;
      }
      for (std::size_t c = 0; c < p_.coupled.size(); ++c, ++r) {
        for (Index j = 0; j < kVars; ++j, ++e) {
          i_row[e] = r;
          j_col[e] = j;
        }
      }
      return true;
    }
    for (const auto& row : p_.norms) {
      const Eigen::Vector3d v = Value(row, x);
      for (int a = 0; a < 3; ++a) {
        for (int j = 0; j < kFreeCount; ++j) values[e++] = 2.0 * v[a] * row.g[a][j];
      }
    }
    for (const auto& row : p_.linear) {
      for (int j = 0; j < kFreeCount; ++j) values[e++] = row.g[j];
    }
    for (const auto& row : p_.coupled) {
      for (int a = 0; a < 3; ++a) {
        for (int j = 0; j < kFreeCount; ++j) values[e++] = row.g[a][j];
      }
    }
    return true;
  }

  bool eval_h(Index /*n*/, const Number* /*x*/, bool /*new_x*/, Number obj_factor, Index /*m*/,
              const Number* lambda, bool /*new_lambda*/, Index /*nele*/, Index* i_row, Index* j_col,
              Number* values) override {
    Index e = 0;
    if (values == nullptr) {
      for (int a = 0; a < 3; ++a) {
        for (int i = 0; i < kFreeCount; ++i) {
          for (int j = 0; j <= i; ++j, ++e) {
            i_row[e] = a * kFreeCount + i;
            j_col[e] = a * kFreeCount + j;
          }
        }
      }
      return true;
    }
    for (int a = 0; a < 3; ++a) {
      FreeMatrix h = obj_factor * p_.hessian[a];
      for (std::size_t c = 0; c < p_.norms.size(); ++c) {
        h += (2.0 * lambda[c]) * p_.norms[c].g[a] * p_.norms[c].g[a].transpose();
      }
      for (int i = 0; i < kFreeCount; ++i) {
        for (int j = 0; j <= i; ++j) values[e++] = h(i, j);
      }
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn /*status*/, Index /*n*/, const Number* x,
                         const Number* /*z_L*/, const Number* /*z_U*/, Index /*m*/,
                         const Number* /*g*/, const Number* /*lambda*/, Number /*obj*/,
                         const Ipopt::IpoptData* /*data*/,
                         Ipopt::IpoptCalculatedQuantities* /*cq*/) override {
    for (int a = 0; a < 3; ++a) {
      for (int j = 0; j < kFreeCount; ++j) solution(a, j) = x[a * kFreeCount + j];
    }
  }

 private:
  Eigen::Vector3d Value(const ExplicitProblem::NormRow& row, const Number* x) const {
    Eigen::Vector3d v = row.c;
    for (int a = 0; a < 3; ++a)
      v[a] += row.g[a].dot(Eigen::Map<const FreeVector>(x + a * kFreeCount));
    return v;
  }

  const ExplicitProblem& p_;
  Eigen::Matrix<double, 3, kFreeCount> start_;
};

}  // namespace

// Debian's sequential MUMPS (libdmumps_seq) keeps static state and is not reentrant: two
// Ipopt solves at once from the filter's parallel drones corrupt its heap. One solve at a time.
std::mutex& MumpsMutex() {
  static std::mutex mutex;
  return mutex;
}

Expected<IpoptReferenceResult> SolveWithIpopt(const HorizonSolver& solver,
                                              const DroneProblem& problem) {
  const std::lock_guard lock(MumpsMutex());
  const auto t0 = std::chrono::steady_clock::now();
  const ExplicitProblem explicit_problem = solver.Explicit(problem);
  Ipopt::SmartPtr<DroneNlp> nlp = new DroneNlp(explicit_problem, problem.warm);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetStringValue("linear_solver", "mumps");
  app->Options()->SetNumericValue("tol", 1e-8);
  app->Options()->SetIntegerValue("max_iter", 500);
  if (app->Initialize() != Ipopt::Solve_Succeeded) {
    return MakeError(ErrorCode::kInternal, "Ipopt could not be initialised");
  }
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
  IpoptReferenceResult out;
  out.free = nlp->solution;
  out.solved = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
  const Ipopt::SmartPtr<Ipopt::SolveStatistics> statistics = app->Statistics();
  out.iterations = Ipopt::IsValid(statistics) ? statistics->IterationCount() : 0;
  out.time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  out.cost = solver.Cost(problem, out.free);
  out.max_violation = solver.MaxViolation(problem, out.free);
  return out;
}

}  // namespace swan::safety
