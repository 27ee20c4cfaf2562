// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/models/discretization.hpp"

#include <cmath>

#include "flinq/core/check.hpp"
#include "sized_ref.hpp"

namespace flinq {
namespace {

// The workspace's vectors and matrices as Eigen maps with the state and input sizes N, M fixed
// at compile time (a car, a unicycle) or Dynamic: at a player's few states, runtime-sized
// expressions cost more in size checks and loop set-up than in arithmetic.
template <int N, int M>
struct Sized {
  using Vec = Eigen::Map<Eigen::Matrix<double, N, 1>>;
  using Square = Eigen::Map<Eigen::Matrix<double, N, N>>;
  using Tall = Eigen::Map<Eigen::Matrix<double, N, M>>;
  static Vec V(Vector& v) { return Vec(v.data(), v.size()); }
  static Square S(Matrix& a) { return Square(a.data(), a.rows(), a.cols()); }
  static Tall T(Matrix& b) { return Tall(b.data(), b.rows(), b.cols()); }
};

// One RK4 substep x_sub ← x_sub + h/6 (k1 + 2k2 + 2k3 + k4) with u held constant.
template <int N>
void Rk4Substep(const ControlAffineDynamics& model, double h, const VectorCRef& u,
                StepWorkspace& ws) {
  using Z = Sized<N, Eigen::Dynamic>;
  auto x_sub = Z::V(ws.x_sub), stage_x = Z::V(ws.stage_x);
  auto k0 = Z::V(ws.k[0]), k1 = Z::V(ws.k[1]), k2 = Z::V(ws.k[2]), k3 = Z::V(ws.k[3]);
  model.Evaluate(ws.x_sub, u, ws.k[0]);
  stage_x = x_sub + (0.5 * h) * k0;
  model.Evaluate(ws.stage_x, u, ws.k[1]);
  stage_x = x_sub + (0.5 * h) * k1;
  model.Evaluate(ws.stage_x, u, ws.k[2]);
  stage_x = x_sub + h * k2;
  model.Evaluate(ws.stage_x, u, ws.k[3]);
  x_sub += (h / 6.0) * (k0 + 2.0 * k1 + 2.0 * k2 + k3);
}

// Jacobians of RK4 stage `s` (1..3) evaluated at stage_x = x_sub + c·h·k[s−1]:
//   kx[s] = Fx (I + c h kx[s−1]),  ku[s] = Fx (c h ku[s−1]) + Fu.
// The factors are formed in A_tmp and the products scaled afterwards so that every product
// has plain operands, which Eigen evaluates without a heap temporary.
template <int N, int M>
void Rk4StageJacobians(const ControlAffineDynamics& model, int s, double ch, const VectorCRef& u,
                       StepWorkspace& ws) {
  using Z = Sized<N, M>;
  model.EvaluateAndLinearize(ws.stage_x, u, ws.k[s], ws.fx, ws.fu);
  auto A_tmp = Z::S(ws.A_tmp), fx = Z::S(ws.fx), kx = Z::S(ws.kx[s]);
  auto fu = Z::T(ws.fu), ku = Z::T(ws.ku[s]);
  A_tmp = ch * Z::S(ws.kx[s - 1]);
  A_tmp.diagonal().array() += 1.0;
  // The model's own product skips fx's structural zeros (the same values, a third of the
  // instructions for a car); the others multiply densely.
  const int n = static_cast<int>(ws.A_tmp.cols()), m = static_cast<int>(ws.ku[s].cols());
  if (!model.MultiplyStateJacobian(ws.fx.data(), ws.A_tmp.data(), n, ws.kx[s].data())) {
    kx.noalias() = fx * A_tmp;
  }
  if (!model.MultiplyStateJacobian(ws.fx.data(), ws.ku[s - 1].data(), m, ws.ku[s].data())) {
    ku.noalias() = fx * Z::T(ws.ku[s - 1]);
  }
  ku *= ch;
  ku += fu;
}

// Jacobians of one substep, A_sub = ∂x_sub⁺/∂x_sub and B_sub = ∂x_sub⁺/∂u, and the substep
// itself. The stage Jacobians are with respect to the substep's initial state.
template <int N, int M>
void LinearizeSubstep(const ControlAffineDynamics& model, Integrator integrator, double h,
                      const VectorCRef& u, StepWorkspace& ws) {
  using Z = Sized<N, M>;
  auto x_sub = Z::V(ws.x_sub), stage_x = Z::V(ws.stage_x);
  auto A_sub = Z::S(ws.A_sub);
  auto B_sub = Z::T(ws.B_sub);
  if (integrator == Integrator::kEuler) {
    model.EvaluateAndLinearize(ws.x_sub, u, ws.k[0], ws.fx, ws.fu);
    A_sub = h * Z::S(ws.fx);
    A_sub.diagonal().array() += 1.0;
    B_sub = h * Z::T(ws.fu);
    x_sub += h * Z::V(ws.k[0]);
    return;
  }
  auto k0 = Z::V(ws.k[0]), k1 = Z::V(ws.k[1]), k2 = Z::V(ws.k[2]), k3 = Z::V(ws.k[3]);
  model.EvaluateAndLinearize(ws.x_sub, u, ws.k[0], ws.kx[0], ws.ku[0]);
  stage_x = x_sub + (0.5 * h) * k0;
  Rk4StageJacobians<N, M>(model, 1, 0.5 * h, u, ws);
  stage_x = x_sub + (0.5 * h) * k1;
  Rk4StageJacobians<N, M>(model, 2, 0.5 * h, u, ws);
  stage_x = x_sub + h * k2;
  Rk4StageJacobians<N, M>(model, 3, h, u, ws);
  const double w = h / 6.0;
  A_sub = w * (Z::S(ws.kx[0]) + 2.0 * Z::S(ws.kx[1]) + 2.0 * Z::S(ws.kx[2]) + Z::S(ws.kx[3]));
  A_sub.diagonal().array() += 1.0;
  B_sub = w * (Z::T(ws.ku[0]) + 2.0 * Z::T(ws.ku[1]) + 2.0 * Z::T(ws.ku[2]) + Z::T(ws.ku[3]));
  x_sub += w * (k0 + 2.0 * k1 + 2.0 * k2 + k3);
}

template <int N, int M>
void LinearizeSized(const ControlAffineDynamics& model, const Discretization& discretization,
                    const VectorCRef& x, const VectorCRef& u, VectorRef x_next, MatrixRef A,
                    MatrixRef B, StepWorkspace& ws) {
  using Z = Sized<N, M>;
  auto A_out = SizedRef<N, N>(A);
  auto B_out = SizedRef<N, M>(B);
  const double h = discretization.dt / discretization.substeps;
  ws.x_sub = x;
  for (int s = 0; s < discretization.substeps; ++s) {
    LinearizeSubstep<N, M>(model, discretization.integrator, h, u, ws);
    if (s == 0) {
      A_out = Z::S(ws.A_sub);
      B_out = Z::T(ws.B_sub);
      continue;
    }
    // Chain rule through the substeps: A ← A_sub A, B ← A_sub B + B_sub.
    auto A_tmp = Z::S(ws.A_tmp);
    auto B_tmp = Z::T(ws.B_tmp);
    A_tmp.noalias() = Z::S(ws.A_sub) * A_out;
    A_out = A_tmp;
    B_tmp.noalias() = Z::S(ws.A_sub) * B_out;
    B_out = B_tmp + Z::T(ws.B_sub);
  }
  x_next = ws.x_sub;
}

}  // namespace

void Discretization::Validate() const {
  FLINQ_THROW_UNLESS(std::isfinite(dt) && dt > 0.0, "dt must be positive and finite, got " << dt);
  FLINQ_THROW_UNLESS(substeps >= 1, "substeps must be >= 1, got " << substeps);
  FLINQ_THROW_UNLESS(integrator == Integrator::kEuler || integrator == Integrator::kRk4,
                     "integrator must be Euler or RK4, got value " << static_cast<int>(integrator));
}

StepWorkspace::StepWorkspace(int nx, int nu) {
  FLINQ_THROW_UNLESS(nx > 0 && nu > 0,
                     "StepWorkspace needs positive dimensions, got nx=" << nx << " nu=" << nu);
  for (int s = 0; s < 4; ++s) {
    k[s] = Vector::Zero(nx);
    kx[s] = Matrix::Zero(nx, nx);
    ku[s] = Matrix::Zero(nx, nu);
  }
  stage_x = Vector::Zero(nx);
  x_sub = Vector::Zero(nx);
  fx = Matrix::Zero(nx, nx);
  fu = Matrix::Zero(nx, nu);
  A_sub = Matrix::Zero(nx, nx);
  B_sub = Matrix::Zero(nx, nu);
  A_tmp = Matrix::Zero(nx, nx);
  B_tmp = Matrix::Zero(nx, nu);
}

void IntegrateStep(const ControlAffineDynamics& model, const Discretization& discretization,
                   const VectorCRef& x, const VectorCRef& u, VectorRef x_next, StepWorkspace& ws) {
  eigen_assert(discretization.substeps >= 1);
  eigen_assert(x.size() == model.state_dim() && u.size() == model.input_dim());
  eigen_assert(ws.x_sub.size() == model.state_dim());
  const double h = discretization.dt / discretization.substeps;
  // Work on a copy so that x_next may alias x.
  ws.x_sub = x;
  const bool car = x.size() == 6, unicycle = x.size() == 4;
  for (int s = 0; s < discretization.substeps; ++s) {
    if (discretization.integrator == Integrator::kEuler) {
      model.Evaluate(ws.x_sub, u, ws.k[0]);
      ws.x_sub += h * ws.k[0];
    } else if (car) {
      Rk4Substep<6>(model, h, u, ws);
    } else if (unicycle) {
      Rk4Substep<4>(model, h, u, ws);
    } else {
      Rk4Substep<Eigen::Dynamic>(model, h, u, ws);
    }
  }
  x_next = ws.x_sub;
}

void LinearizeStep(const ControlAffineDynamics& model, const Discretization& discretization,
                   const VectorCRef& x, const VectorCRef& u, VectorRef x_next, MatrixRef A,
                   MatrixRef B, StepWorkspace& ws) {
  eigen_assert(discretization.substeps >= 1);
  eigen_assert(x.size() == model.state_dim() && u.size() == model.input_dim());
  eigen_assert(A.rows() == model.state_dim() && A.cols() == model.state_dim());
  eigen_assert(B.rows() == model.state_dim() && B.cols() == model.input_dim());
  eigen_assert(ws.x_sub.size() == model.state_dim());
  const Eigen::Index n = x.size(), m = u.size();
  if (n == 6 && m == 2) return LinearizeSized<6, 2>(model, discretization, x, u, x_next, A, B, ws);
  if (n == 4 && m == 2) return LinearizeSized<4, 2>(model, discretization, x, u, x_next, A, B, ws);
  LinearizeSized<Eigen::Dynamic, Eigen::Dynamic>(model, discretization, x, u, x_next, A, B, ws);
}

}  // namespace flinq
