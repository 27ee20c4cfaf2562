// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/models/discretization.hpp"

#include <cmath>

#include "flinq/core/check.hpp"

namespace flinq {
namespace {

// One RK4 substep x_sub ← x_sub + h/6 (k1 + 2k2 + 2k3 + k4) with u held constant.
void Rk4Substep(const ControlAffineDynamics& model, double h, const VectorCRef& u,
                StepWorkspace& ws) {
  model.Evaluate(ws.x_sub, u, ws.k[0]);
  ws.stage_x = ws.x_sub + (0.5 * h) * ws.k[0];
  model.Evaluate(ws.stage_x, u, ws.k[1]);
  ws.stage_x = ws.x_sub + (0.5 * h) * ws.k[1];
  model.Evaluate(ws.stage_x, u, ws.k[2]);
  ws.stage_x = ws.x_sub + h * ws.k[2];
  model.Evaluate(ws.stage_x, u, ws.k[3]);
  ws.x_sub += (h / 6.0) * (ws.k[0] + 2.0 * ws.k[1] + 2.0 * ws.k[2] + ws.k[3]);
}

// Jacobians of RK4 stage `s` (1..3) evaluated at stage_x = x_sub + c·h·k[s−1]:
//   kx[s] = Fx (I + c h kx[s−1]),  ku[s] = Fx (c h ku[s−1]) + Fu.
// The factors are formed in A_tmp and the products scaled afterwards so that every product
// has plain operands, which Eigen evaluates without a heap temporary.
// N, M: the state and input sizes fixed at compile time (a car, a unicycle), or Dynamic.
template <int N, int M>
void Rk4StageJacobians(const ControlAffineDynamics& model, int s, double ch, const VectorCRef& u,
                       StepWorkspace& ws) {
  using Square = Eigen::Map<Eigen::Matrix<double, N, N>>;
  using Tall = Eigen::Map<Eigen::Matrix<double, N, M>>;
  const Eigen::Index n = ws.fx.rows(), m = ws.fu.cols();
  model.Evaluate(ws.stage_x, u, ws.k[s]);
  model.Linearize(ws.stage_x, u, ws.fx, ws.fu);
  Square A_tmp(ws.A_tmp.data(), n, n), fx(ws.fx.data(), n, n), kx(ws.kx[s].data(), n, n);
  Tall fu(ws.fu.data(), n, m), ku(ws.ku[s].data(), n, m);
  A_tmp = ch * Square(ws.kx[s - 1].data(), n, n);
  A_tmp.diagonal().array() += 1.0;
  kx.noalias() = fx * A_tmp;
  ku.noalias() = fx * Tall(ws.ku[s - 1].data(), n, m);
  ku *= ch;
  ku += fu;
}

void Rk4StageJacobians(const ControlAffineDynamics& model, int s, double ch, const VectorCRef& u,
                       StepWorkspace& ws) {
  const Eigen::Index n = ws.fx.rows(), m = ws.fu.cols();
  if (n == 6 && m == 2) return Rk4StageJacobians<6, 2>(model, s, ch, u, ws);
  if (n == 4 && m == 2) return Rk4StageJacobians<4, 2>(model, s, ch, u, ws);
  Rk4StageJacobians<Eigen::Dynamic, Eigen::Dynamic>(model, s, ch, u, ws);
}

// Jacobians of one substep, A_sub = ∂x_sub⁺/∂x_sub and B_sub = ∂x_sub⁺/∂u, and the substep
// itself. The stage Jacobians are with respect to the substep's initial state.
void LinearizeSubstep(const ControlAffineDynamics& model, Integrator integrator, double h,
                      const VectorCRef& u, StepWorkspace& ws) {
  if (integrator == Integrator::kEuler) {
    model.Evaluate(ws.x_sub, u, ws.k[0]);
    model.Linearize(ws.x_sub, u, ws.fx, ws.fu);
    ws.A_sub = h * ws.fx;
    ws.A_sub.diagonal().array() += 1.0;
    ws.B_sub = h * ws.fu;
    ws.x_sub += h * ws.k[0];
    return;
  }
  model.Evaluate(ws.x_sub, u, ws.k[0]);
  model.Linearize(ws.x_sub, u, ws.kx[0], ws.ku[0]);
  ws.stage_x = ws.x_sub + (0.5 * h) * ws.k[0];
  Rk4StageJacobians(model, 1, 0.5 * h, u, ws);
  ws.stage_x = ws.x_sub + (0.5 * h) * ws.k[1];
  Rk4StageJacobians(model, 2, 0.5 * h, u, ws);
  ws.stage_x = ws.x_sub + h * ws.k[2];
  Rk4StageJacobians(model, 3, h, u, ws);
  const double w = h / 6.0;
  ws.A_sub = w * (ws.kx[0] + 2.0 * ws.kx[1] + 2.0 * ws.kx[2] + ws.kx[3]);
  ws.A_sub.diagonal().array() += 1.0;
  ws.B_sub = w * (ws.ku[0] + 2.0 * ws.ku[1] + 2.0 * ws.ku[2] + ws.ku[3]);
  ws.x_sub += w * (ws.k[0] + 2.0 * ws.k[1] + 2.0 * ws.k[2] + ws.k[3]);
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
  for (int s = 0; s < discretization.substeps; ++s) {
    if (discretization.integrator == Integrator::kEuler) {
      model.Evaluate(ws.x_sub, u, ws.k[0]);
      ws.x_sub += h * ws.k[0];
    } else {
      Rk4Substep(model, h, u, ws);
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
  const double h = discretization.dt / discretization.substeps;
  ws.x_sub = x;
  for (int s = 0; s < discretization.substeps; ++s) {
    LinearizeSubstep(model, discretization.integrator, h, u, ws);
    if (s == 0) {
      A = ws.A_sub;
      B = ws.B_sub;
      continue;
    }
    // Chain rule through the substeps: A ← A_sub A, B ← A_sub B + B_sub.
    ws.A_tmp.noalias() = ws.A_sub * A;
    A = ws.A_tmp;
    ws.B_tmp.noalias() = ws.A_sub * B;
    B = ws.B_tmp + ws.B_sub;
  }
  x_next = ws.x_sub;
}

}  // namespace flinq
