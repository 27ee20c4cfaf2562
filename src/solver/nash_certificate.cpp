// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/solver/nash_certificate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <tuple>
#include <utility>

#include "flinq/core/check.hpp"

namespace flinq {
namespace {

using Clock = std::chrono::steady_clock;

const GameProblem& Validated(const std::shared_ptr<const GameProblem>& problem) {
  FLINQ_THROW_UNLESS(problem != nullptr, "problem is null");
  problem->Validate();
  return *problem;
}

/// The scale of relative quantities (the gap, the stopping test): |J|, but at least machine
/// epsilon, as the solver's stationarity measure: a player at rounding-level cost has nothing
/// to gain, and one whose cost is exactly 0 stops once the predicted decrease is below
/// tolerance·ε instead of never.
double CostScale(double cost) {
  return std::max(std::abs(cost), std::numeric_limits<double>::epsilon());
}

}  // namespace

void CertificateOptions::Validate() const {
  FLINQ_THROW_UNLESS(max_iterations >= 0,
                     "certificate max_iterations must be >= 0, got " << max_iterations);
  FLINQ_THROW_UNLESS(std::isfinite(tolerance) && tolerance > 0.0,
                     "certificate tolerance must be positive and finite, got " << tolerance);
  FLINQ_THROW_UNLESS(std::isfinite(relative_gap_threshold) && relative_gap_threshold > 0.0,
                     "certificate relative_gap_threshold must be positive and finite, got "
                         << relative_gap_threshold);
  FLINQ_THROW_UNLESS(armijo_fraction > 0.0 && armijo_fraction < 0.5,
                     "certificate armijo_fraction must lie in (0, 0.5), got " << armijo_fraction);
  FLINQ_THROW_UNLESS(max_backtracks >= 0,
                     "certificate max_backtracks must be >= 0, got " << max_backtracks);
  FLINQ_THROW_UNLESS(std::isfinite(min_damping) && min_damping > 0.0,
                     "certificate min_damping must be positive and finite, got " << min_damping);
  FLINQ_THROW_UNLESS(std::isfinite(damping_growth) && damping_growth > 1.0,
                     "certificate damping_growth must be finite and > 1, got " << damping_growth);
  FLINQ_THROW_UNLESS(
      std::isfinite(max_damping) && max_damping >= min_damping,
      "certificate max_damping must be finite and >= min_damping, got " << max_damping);
  FLINQ_THROW_UNLESS(max_time_s > 0.0,
                     "certificate max_time_s must be positive (or infinite), got " << max_time_s);
}

const char* ToString(BestResponseStatus status) {
  switch (status) {
    case BestResponseStatus::kConverged:
      return "converged";
    case BestResponseStatus::kIndefinite:
      return "indefinite";
    case BestResponseStatus::kMaxIterations:
      return "max_iterations";
    case BestResponseStatus::kLineSearchFailed:
      return "line_search_failed";
    case BestResponseStatus::kNumericalFailure:
      return "numerical_failure";
    case BestResponseStatus::kInconclusive:
      return "inconclusive";
  }
  return "unknown";
}

const char* ToString(CertificateStatus status) {
  switch (status) {
    case CertificateStatus::kCertified:
      return "certified";
    case CertificateStatus::kNotCertified:
      return "not_certified";
    case CertificateStatus::kInconclusive:
      return "inconclusive";
  }
  return "unknown";
}

CertificateWorkspace::CertificateWorkspace(const GameProblem& problem)
    : problem_data(problem.CreateData()) {
  const GameDims& d = problem.dims();
  const int K = problem.horizon, nx = d.nx(), nu = d.nu();
  // Models write only their own blocks of A and B, so both start (and stay) zero elsewhere.
  A.assign(K, Matrix::Zero(nx, nx));
  B.assign(K, Matrix::Zero(nx, nu));
  closed_loop_A.assign(K, Matrix::Zero(nx, nx));
  stage.assign(K, StageQuadratic(d));
  terminal_Q = Matrix::Zero(nx, nx);
  terminal_l = Vector::Zero(nx);
  gain.assign(K, Matrix());
  nominal = Trajectory(nx, nu, K);
  trial = nominal;
  V = V_transpose = Qxx = VA = Matrix::Zero(nx, nx);
  v = qx = adjoint = next_adjoint = dx = Vector::Zero(nx);
}

void NashCertifier::SizeWorkspaceFor(int player) {
  CertificateWorkspace& ws = workspace_;
  const GameDims& d = problem_->dims();
  const int nx = d.nx(), m = d.input_dim(player);
  for (Matrix& G : ws.gain) G.resize(m, nx);
  ws.feedforward.resize(m, problem_->horizon);
  ws.Qux.resize(m, nx);
  ws.Quu.resize(m, m);
  ws.VB.resize(nx, m);
  ws.QuuG.resize(m, nx);
  ws.qu.resize(m);
  ws.llt = Eigen::LLT<Matrix>(m);
  ws.eigen = Eigen::SelfAdjointEigenSolver<Matrix>(m);
}

bool NashCertifier::OutOfTime() const { return Clock::now() > deadline_; }

void NashCertifier::Report(int player, const PlayerCertificate& current, double cost,
                           bool finished) const {
  if (!progress_) return;
  CertificateProgress progress;
  progress.player = player;
  progress.num_players = problem_->dims().num_players();
  progress.iterations = current.iterations;
  progress.cost = current.cost;
  progress.best_response_cost = cost;
  progress.elapsed_s = std::chrono::duration<double>(Clock::now() - start_).count();
  progress.finished = finished;
  progress_(progress);
}

NashCertifier::NashCertifier(std::shared_ptr<const GameProblem> problem, CertificateOptions options)
    : problem_(std::move(problem)),
      options_((Validated(problem_), std::move(options))),
      workspace_(*problem_) {
  options_.Validate();
}

void NashCertifier::Validate(const Trajectory& solution, const std::vector<Matrix>& feedback) {
  const GameDims& d = problem_->dims();
  const int K = problem_->horizon;
  FLINQ_THROW_UNLESS(solution.states.rows() == d.nx() && solution.states.cols() == K + 1,
                     "solution states must be " << d.nx() << " x " << K + 1 << ", got "
                                                << solution.states.rows() << " x "
                                                << solution.states.cols());
  FLINQ_THROW_UNLESS(solution.controls.rows() == d.nu() && solution.controls.cols() == K,
                     "solution controls must be " << d.nu() << " x " << K << ", got "
                                                  << solution.controls.rows() << " x "
                                                  << solution.controls.cols());
  FLINQ_THROW_UNLESS(solution.states.allFinite(), "solution states are not all finite");
  FLINQ_THROW_UNLESS(solution.controls.allFinite(), "solution controls are not all finite");
  FLINQ_THROW_UNLESS(static_cast<int>(feedback.size()) == K,
                     "feedback must hold " << K << " gains, got " << feedback.size());
  for (int k = 0; k < K; ++k) {
    FLINQ_THROW_UNLESS(feedback[k].rows() == d.nu() && feedback[k].cols() == d.nx(),
                       "feedback gain " << k << " must be " << d.nu() << " x " << d.nx() << ", got "
                                        << feedback[k].rows() << " x " << feedback[k].cols());
    FLINQ_THROW_UNLESS(feedback[k].allFinite(), "feedback gain " << k << " is not finite");
  }
  // The strategies are certified by their own outcome from the solution's x0 (any initial
  // state: the game's, or a replan's); a trajectory that is not that outcome would make
  // "J_i of the solution" ambiguous.
  Trajectory& rollout = workspace_.trial;
  problem_->Rollout(
      solution.states.col(0), [&](int k, const auto&, Vector& u) { u = solution.controls.col(k); },
      rollout, workspace_.problem_data);
  for (int k = 0; k <= K; ++k) {
    const auto x = rollout.states.col(k);
    const double scale = std::max(1.0, x.cwiseAbs().maxCoeff());
    const double mismatch = (solution.states.col(k) - x).cwiseAbs().maxCoeff();
    FLINQ_THROW_UNLESS(mismatch <= 1e-8 * scale,
                       "solution states are not the rollout of its controls from the initial "
                       "state: step "
                           << k << " differs by " << mismatch);
  }
}

const CertificateResults& NashCertifier::Certify(const Trajectory& solution,
                                                 const std::vector<Matrix>& feedback) {
  start_ = Clock::now();
  // Past ~30 years the budget is no budget (and start + it could overflow the clock).
  deadline_ = options_.max_time_s < 1e9
                  ? start_ + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double>(options_.max_time_s))
                  : Clock::time_point::max();
  Validate(solution, feedback);
  // The game the solution solves is posed from its first state (IlqSolver::Solve).
  problem_->Start(solution.states.col(0), workspace_.problem_data);
  solution_ = solution;
  feedback_ = feedback;
  results_ = CertificateResults{};
  results_.players.reserve(problem_->dims().num_players());
  results_.certified = true;
  results_.relative_gap_threshold = options_.relative_gap_threshold;
  results_.time_budget_s = options_.max_time_s;
  bool proven_not_nash = false, cut_short = false;
  for (int i = 0; i < problem_->dims().num_players(); ++i) {
    results_.players.push_back(BestResponse(i));
    const PlayerCertificate& player = results_.players.back();
    results_.certified = results_.certified && player.certified;
    if (player.status == BestResponseStatus::kInconclusive &&
        !(player.relative_nash_gap > options_.relative_gap_threshold)) {
      cut_short = true;
    } else if (!player.certified) {
      proven_not_nash = true;
    }
    // A NaN gap (a failed player) must not hide behind std::max.
    if (std::isnan(player.relative_nash_gap) || std::isnan(results_.max_relative_gap)) {
      results_.max_relative_gap = std::numeric_limits<double>::quiet_NaN();
    } else {
      results_.max_relative_gap = std::max(results_.max_relative_gap, player.relative_nash_gap);
    }
  }
  results_.status = results_.certified              ? CertificateStatus::kCertified
                    : proven_not_nash || !cut_short ? CertificateStatus::kNotCertified
                                                    : CertificateStatus::kInconclusive;
  results_.time_s = std::chrono::duration<double>(Clock::now() - start_).count();
  return results_;
}

bool NashCertifier::Rollout(int player, const Trajectory& nominal, double step, Trajectory& out) {
  CertificateWorkspace& ws = workspace_;
  const GameDims& d = problem_->dims();
  const int o = d.input_offset(player), m = d.input_dim(player);
  // The others' strategies about the solution, player i's iLQR policy about `nominal`.
  const auto control = [&](int k, const auto& x, Vector& u) {
    ws.dx = x - solution_.states.col(k);
    u = solution_.controls.col(k);
    u.noalias() -= feedback_[k] * ws.dx;
    ws.dx = x - nominal.states.col(k);
    u.segment(o, m) = nominal.controls.col(k).segment(o, m) - step * ws.feedforward.col(k);
    u.segment(o, m).noalias() -= ws.gain[k] * ws.dx;
  };
  return problem_->Rollout(solution_.states.col(0), control, out, ws.problem_data);
}

void NashCertifier::BuildClosedLoopModel(int player, const Trajectory& nominal) {
  CertificateWorkspace& ws = workspace_;
  const PlayerCostModel& cost = *problem_->costs[player];
  const GameDims& d = problem_->dims();
  const int o = d.input_offset(player), m = d.input_dim(player);
  problem_->Linearize(
      nominal, [&](int k) { return std::tie(ws.A[k], ws.B[k]); }, ws.problem_data);
  for (int k = 0; k < problem_->horizon; ++k) {
    // The others play u_j = û_j − P_j (x − x̂): δu_j = −P_j δx, so A − Σ_{j≠i} B_j P_j.
    const Matrix& P = feedback_[k];
    Matrix& F = ws.closed_loop_A[k];
    F = ws.A[k];
    F.noalias() -= ws.B[k] * P;
    F.noalias() += ws.B[k].middleCols(o, m) * P.middleRows(o, m);

    StageQuadratic& q = ws.stage[k];
    problem_->QuadraticizeStage(player, k, nominal, q, ws.problem_data);
    // Exact chain rule of player i's cost through δu_j = −P_j δx.
    for (int j = 0; j < d.num_players(); ++j) {
      if (j == player || !cost.ReadsInput(j)) continue;
      const auto Pj = P.middleRows(d.input_offset(j), d.input_dim(j));
      ws.RP.noalias() = q.R[j] * Pj;
      q.Q.noalias() += Pj.transpose() * ws.RP;
      q.Q.noalias() -= Pj.transpose() * q.H[j];
      q.Q.noalias() -= q.H[j].transpose() * Pj;
      q.l.noalias() -= Pj.transpose() * q.r[j];
    }
  }
  problem_->QuadraticizeTerminal(player, nominal, ws.terminal_Q, ws.terminal_l, ws.problem_data);
}

void NashCertifier::Gradient(int player, Matrix& gradient) {
  CertificateWorkspace& ws = workspace_;
  const GameDims& d = problem_->dims();
  const int o = d.input_offset(player), m = d.input_dim(player);
  gradient.resize(m, problem_->horizon);
  ws.adjoint = ws.terminal_l;
  for (int k = problem_->horizon - 1; k >= 0; --k) {
    const StageQuadratic& q = ws.stage[k];
    gradient.col(k) = q.r[player];
    gradient.col(k).noalias() += ws.B[k].middleCols(o, m).transpose() * ws.adjoint;
    ws.next_adjoint = q.l;
    ws.next_adjoint.noalias() += ws.closed_loop_A[k].transpose() * ws.adjoint;
    std::swap(ws.adjoint, ws.next_adjoint);
  }
}

NashCertifier::PassResult NashCertifier::BackwardPass(int player, double damping, double& slope) {
  CertificateWorkspace& ws = workspace_;
  const GameDims& d = problem_->dims();
  const int o = d.input_offset(player), m = d.input_dim(player);
  Eigen::LLT<Matrix>& llt = ws.llt;
  ws.V = ws.terminal_Q;
  ws.v = ws.terminal_l;
  slope = 0.0;
  for (int k = problem_->horizon - 1; k >= 0; --k) {
    const StageQuadratic& q = ws.stage[k];
    const Matrix& F = ws.closed_loop_A[k];
    const auto Bi = ws.B[k].middleCols(o, m);
    ws.VA.noalias() = ws.V * F;
    ws.VB.noalias() = ws.V * Bi;
    ws.Qxx = q.Q;
    ws.Qxx.noalias() += F.transpose() * ws.VA;
    ws.Qux = q.H[player];
    ws.Qux.noalias() += Bi.transpose() * ws.VA;
    ws.Quu = q.R[player];
    ws.Quu.noalias() += Bi.transpose() * ws.VB;
    ws.qx = q.l;
    ws.qx.noalias() += F.transpose() * ws.v;
    ws.qu = q.r[player];
    ws.qu.noalias() += Bi.transpose() * ws.v;

    if (!ws.Quu.allFinite() || !ws.Qux.allFinite() || !ws.qu.allFinite()) {
      return PassResult::kNotFinite;
    }
    ws.Quu.diagonal().array() += damping;
    llt.compute(ws.Quu);
    if (llt.info() != Eigen::Success) {
      ws.Quu.diagonal().array() -= damping;
      ws.indefinite_stage = k;
      return PassResult::kNotPositiveDefinite;
    }
    ws.gain[k] = llt.solve(ws.Qux);
    ws.feedforward.col(k) = llt.solve(ws.qu);
    ws.Quu.diagonal().array() -= damping;
    const Matrix& G = ws.gain[k];
    const auto dk = ws.feedforward.col(k);
    if (!G.allFinite() || !dk.allFinite()) return PassResult::kNotFinite;

    // The value of the policy δu = −G δx − α d in the model: with damping G is not the
    // minimizer, so the Hessian keeps every term. The gradient is the α = 0 one, which
    // makes `slope` the exact derivative of J_i along the line search.
    ws.V = ws.Qxx;
    ws.QuuG.noalias() = ws.Quu * G;
    ws.V.noalias() += G.transpose() * ws.QuuG;
    ws.V.noalias() -= G.transpose() * ws.Qux;
    ws.V.noalias() -= ws.Qux.transpose() * G;
    ws.V_transpose = ws.V.transpose();
    ws.V += ws.V_transpose;
    ws.V *= 0.5;
    ws.v = ws.qx;
    ws.v.noalias() -= G.transpose() * ws.qu;
    slope -= ws.qu.dot(dk);
  }
  return std::isfinite(slope) ? PassResult::kOk : PassResult::kNotFinite;
}

bool NashCertifier::EscapeAlongNegativeCurvature(int player, double cost, double& trial_cost) {
  CertificateWorkspace& ws = workspace_;
  double slope = 0.0;
  // The undamped pass stops at the last step k whose Hessian is indefinite, with the gains
  // after k written: those steer the deviation's consequences, as in the model's own value.
  if (BackwardPass(player, 0.0, slope) != PassResult::kNotPositiveDefinite) return false;
  const int k = ws.indefinite_stage;
  ws.eigen.compute(ws.Quu);
  if (ws.eigen.info() != Eigen::Success || !(ws.eigen.eigenvalues()(0) < 0.0)) return false;
  for (int j = 0; j <= k; ++j) ws.gain[j].setZero();  // the deviation starts at k: δx_j = 0
  ws.feedforward.setZero();
  const double scale = std::max(1.0, ws.nominal.controls.col(k).cwiseAbs().maxCoeff());
  double step = scale;
  for (int b = 0; b <= options_.max_backtracks; ++b, step *= 0.5) {
    for (const double sign : {1.0, -1.0}) {
      if (OutOfTime()) return false;
      ws.feedforward.col(k) = sign * ws.eigen.eigenvectors().col(0);
      if (!Rollout(player, ws.nominal, step, ws.trial) || !problem_->Admissible(ws.trial)) {
        continue;
      }
      trial_cost = problem_->Cost(player, ws.trial, ws.problem_data);
      if (trial_cost < cost) return true;
    }
  }
  return false;
}

void NashCertifier::UseExactCurvature(int player, const Trajectory& nominal) {
  CertificateWorkspace& ws = workspace_;
  const GameDims& d = problem_->dims();
  const int K = problem_->horizon, nx = d.nx(), nu = d.nu();
  const int o = d.input_offset(player), m = d.input_dim(player), n = nx + m;
  const PlayerCostModel& cost = *problem_->costs[player];
  CostData& cost_data = *ws.problem_data.costs[player];
  // Rare (a Gauss–Newton model found indefinite): the scratch is made here, not kept.
  StageQuadratic q(d);
  Matrix A = Matrix::Zero(nx, nx), B = Matrix::Zero(nx, nu), hessian(n, n), terminal(nx, nx);
  Matrix terminal_hessian(nx, nx);
  Vector x(nx), u(nu), gu(nu), g_plus(n), g_minus(n), w(n);
  // Central differences of an exact gradient: the step balancing truncation and round-off.
  const double relative_step = std::cbrt(std::numeric_limits<double>::epsilon());
  const auto step_of = [&](double entry) { return relative_step * std::max(1.0, std::abs(entry)); };
  // ∇ of H_k = ℓ_i + pᵀΦ in (x, u_i) at w + h e_c, the others on δu_j = −P_j δx.
  const auto hamiltonian_gradient = [&](int k, int c, double h, Vector& g) {
    const Matrix& P = feedback_[k];
    x = nominal.states.col(k);
    u = nominal.controls.col(k);
    if (c < nx) {
      x(c) += h;
      u.noalias() -= h * P.col(c);
      u.segment(o, m) = nominal.controls.col(k).segment(o, m);
    } else {
      u(o + c - nx) += h;
    }
    cost.QuadraticizeStage(problem_->time(k), x, u, q, cost_data);
    problem_->dynamics->Linearize(x, u, A, B, *ws.problem_data.dynamics);
    for (int j = 0; j < d.num_players(); ++j) {
      gu.segment(d.input_offset(j), d.input_dim(j)) = q.r[j];
    }
    gu.noalias() += B.transpose() * ws.adjoint;
    g.head(nx) = q.l;
    g.head(nx).noalias() += A.transpose() * ws.adjoint;
    g.head(nx).noalias() -= P.transpose() * gu;
    g.head(nx).noalias() += P.middleRows(o, m).transpose() * gu.segment(o, m);
    g.tail(m) = gu.segment(o, m);
  };
  // The terminal Hessian, from the terminal gradient.
  for (int c = 0; c < nx; ++c) {
    const double h = step_of(nominal.states(c, K));
    x = nominal.states.col(K);
    x(c) += h;
    cost.QuadraticizeTerminal(problem_->time(K), x, terminal_hessian, g_plus.head(nx), cost_data);
    x(c) -= 2.0 * h;
    cost.QuadraticizeTerminal(problem_->time(K), x, terminal_hessian, g_minus.head(nx), cost_data);
    terminal.col(c) = (g_plus.head(nx) - g_minus.head(nx)) / (2.0 * h);
  }
  ws.terminal_Q = 0.5 * (terminal + terminal.transpose());
  // The adjoint p_{k+1} = ∂J_i/∂x_{k+1} of the model's gradient (Gradient) weights ∇²Φ.
  ws.adjoint = ws.terminal_l;
  for (int k = K - 1; k >= 0; --k) {
    w.head(nx) = nominal.states.col(k);
    w.tail(m) = nominal.controls.col(k).segment(o, m);
    for (int c = 0; c < n; ++c) {
      const double h = step_of(w(c));
      hamiltonian_gradient(k, c, h, g_plus);
      hamiltonian_gradient(k, c, -h, g_minus);
      hessian.col(c) = (g_plus - g_minus) / (2.0 * h);
    }
    StageQuadratic& stage = ws.stage[k];
    stage.Q = 0.5 * (hessian.topLeftCorner(nx, nx) + hessian.topLeftCorner(nx, nx).transpose());
    stage.H[player] =
        0.5 * (hessian.bottomLeftCorner(m, nx) + hessian.topRightCorner(nx, m).transpose());
    stage.R[player] =
        0.5 * (hessian.bottomRightCorner(m, m) + hessian.bottomRightCorner(m, m).transpose());
    ws.next_adjoint = stage.l;
    ws.next_adjoint.noalias() += ws.closed_loop_A[k].transpose() * ws.adjoint;
    std::swap(ws.adjoint, ws.next_adjoint);
  }
}

double NashCertifier::ModelCurvature(int player, const Trajectory& solution,
                                     const std::vector<Matrix>& feedback, const Matrix& direction,
                                     bool exact) {
  const GameDims& d = problem_->dims();
  const int K = problem_->horizon, o = d.input_offset(player), m = d.input_dim(player);
  FLINQ_THROW_UNLESS(player >= 0 && player < d.num_players(), "no player " << player);
  FLINQ_THROW_UNLESS(direction.rows() == m && direction.cols() == K,
                     "direction must be " << m << " x " << K << ", got " << direction.rows()
                                          << " x " << direction.cols());
  deadline_ = Clock::time_point::max();
  Validate(solution, feedback);
  problem_->Start(solution.states.col(0), workspace_.problem_data);
  solution_ = solution;
  feedback_ = feedback;
  CertificateWorkspace& ws = workspace_;
  SizeWorkspaceFor(player);
  ws.nominal = solution_;
  BuildClosedLoopModel(player, ws.nominal);
  if (exact) UseExactCurvature(player, ws.nominal);
  // Σ_k (δx, d_k)ᵀ∇²H_k(δx, d_k) + δx_Kᵀ∇²φ δx_K along δx_{k+1} = F_k δx_k + B_i d_k.
  double curvature = 0.0;
  ws.dx.setZero();
  for (int k = 0; k < K; ++k) {
    const StageQuadratic& q = ws.stage[k];
    const auto dk = direction.col(k);
    curvature +=
        ws.dx.dot(q.Q * ws.dx) + 2.0 * dk.dot(q.H[player] * ws.dx) + dk.dot(q.R[player] * dk);
    ws.next_adjoint = ws.closed_loop_A[k] * ws.dx;
    ws.next_adjoint.noalias() += ws.B[k].middleCols(o, m) * dk;
    std::swap(ws.dx, ws.next_adjoint);
  }
  return curvature + ws.dx.dot(ws.terminal_Q * ws.dx);
}

PlayerCertificate NashCertifier::BestResponse(int player) {
  CertificateWorkspace& ws = workspace_;
  const CertificateOptions& opt = options_;
  PlayerCertificate out;
  SizeWorkspaceFor(player);
  ws.nominal = solution_;
  double cost = problem_->Cost(player, ws.nominal, ws.problem_data);
  out.cost = cost;
  out.best_response_cost = cost;
  out.best_response = ws.nominal;
  auto fail = [&](BestResponseStatus status, std::string why) {
    out.status = status;
    out.message = std::move(why);
    out.nash_gap = out.relative_nash_gap = std::numeric_limits<double>::quiet_NaN();
    Report(player, out, cost, true);
    return out;
  };
  if (!std::isfinite(cost)) return fail(BestResponseStatus::kNumericalFailure, "J_i is not finite");
  BuildClosedLoopModel(player, ws.nominal);
  Gradient(player, out.gradient);
  out.residual = out.gradient.norm();
  if (!std::isfinite(out.residual)) {
    return fail(BestResponseStatus::kNumericalFailure, "the gradient of J_i is not finite");
  }

  const double scale = CostScale(cost);
  auto lower = [&](double damping) {
    const double next = damping / opt.damping_growth;
    return next < opt.min_damping ? 0.0 : next;
  };
  auto raise = [&](double damping) {
    return std::max(opt.min_damping, damping * opt.damping_growth);
  };
  double damping = 0.0;
  // The largest damping whose line search failed at this iterate (−1: none), and whether all
  // its trials were finite and admissible. Lowering the damping to it again would retry the
  // same failing search forever.
  double failed_damping = -1.0;
  bool clean_failure = false;
  bool model_current = true;
  int exact_model_at = -1;  // the iteration whose iterate the exact curvature last checked
  // A step to ws.trial taken: the new iterate's model is built afresh at `next_damping`.
  auto accept = [&](double trial_cost, double next_damping) {
    std::swap(ws.nominal, ws.trial);
    cost = trial_cost;
    model_current = false;
    damping = next_damping;
    failed_damping = -1.0;
    ++out.iterations;
    Report(player, out, cost, false);
  };
  std::ostringstream why;
  for (;;) {
    if (OutOfTime()) {
      why << "the time budget of " << opt.max_time_s << " s ran out after " << out.iterations
          << " iterations";
      out.status = BestResponseStatus::kInconclusive;
      break;
    }
    if (!model_current) {
      BuildClosedLoopModel(player, ws.nominal);
      model_current = true;
    }
    double slope = 0.0;
    const PassResult pass = BackwardPass(player, damping, slope);
    if (pass == PassResult::kNotFinite) {
      why << "the quadratic model of J_i is not finite after " << out.iterations << " iterations";
      out.status = BestResponseStatus::kNumericalFailure;
      break;
    }
    if (pass == PassResult::kNotPositiveDefinite) {
      damping = raise(damping);
      if (damping > opt.max_damping) {
        why << "the input Hessian is not positive definite even with damping " << opt.max_damping;
        out.status = BestResponseStatus::kLineSearchFailed;
        break;
      }
      continue;
    }
    // −slope/2 = ½Σ q_uᵀ(Q_uu + μI)⁻¹q_u is the decrease a full Newton step predicts when
    // μ = 0. It only counts at the least damping that works: heavy damping shrinks every
    // step and would fake stationarity.
    bool stationary = -0.5 * slope <= opt.tolerance * scale;
    while (stationary && damping > 0.0 && lower(damping) > failed_damping) {
      double lower_slope = 0.0;
      if (BackwardPass(player, lower(damping), lower_slope) != PassResult::kOk) break;
      damping = lower(damping);
      slope = lower_slope;
      stationary = -0.5 * slope <= opt.tolerance * scale;
    }
    double undamped_slope = 0.0;
    const bool model_saddle =
        stationary && damping > 0.0 &&
        BackwardPass(player, 0.0, undamped_slope) == PassResult::kNotPositiveDefinite;
    if (model_saddle && out.iterations < opt.max_iterations) {
      // Stationary only with damping, and the undamped model is indefinite: a saddle of the
      // model rather than a minimum, and a deviation along its negative curvature may pay.
      // (Positive definite, the damping is there because a line search failed: below.)
      double trial_cost = cost;
      if (EscapeAlongNegativeCurvature(player, cost, trial_cost)) {
        accept(trial_cost, 0.0);
        continue;
      }
      if (OutOfTime()) continue;  // the loop's head reports it
      if (exact_model_at != out.iterations) {
        // The Gauss–Newton model omits the second derivatives of the dynamics and of the
        // transformed costs' maps; weighted by a large adjoint they can make it indefinite
        // where J_i is not (docs/algorithm.md, "The exact curvature at a saddle"). Ask J_i's
        // own Hessian once per iterate: a minimum of it, a Newton step, or its escape.
        exact_model_at = out.iterations;
        UseExactCurvature(player, ws.nominal);
        model_current = false;
        double exact_slope = 0.0;
        const PassResult exact = BackwardPass(player, 0.0, exact_slope);
        if (exact == PassResult::kOk) {
          damping = 0.0;
          slope = exact_slope;
          stationary = -0.5 * slope <= opt.tolerance * scale;
        } else if (exact == PassResult::kNotPositiveDefinite &&
                   EscapeAlongNegativeCurvature(player, cost, trial_cost)) {
          accept(trial_cost, 0.0);
          continue;
        }
        if (OutOfTime()) continue;
      }
    }
    if (stationary) {
      // Stationary only above a damping whose line search failed: if the undamped model is
      // positive definite, the exact descent slope found no step down to 2^−max_backtracks
      // that lowers J_i, so the decrease the model predicts is below J_i's rounding. That is a
      // minimum when even that decrease, on top of the gap found, leaves the verdict unchanged.
      const bool convex = damping > 0.0 && lower(damping) <= failed_damping &&
                          BackwardPass(player, 0.0, undamped_slope) == PassResult::kOk;
      const bool rounding = convex && clean_failure &&
                            out.cost - cost - 0.5 * undamped_slope <=
                                opt.relative_gap_threshold * CostScale(out.cost);
      if (convex && !rounding) {
        why << "no step lowered J_i after " << out.iterations
            << " iterations though its positive-definite model predicts a decrease of "
            << -0.5 * undamped_slope;
        out.status = BestResponseStatus::kLineSearchFailed;
        break;
      }
      const bool minimum = damping == 0.0 || rounding;
      why << "stationary after " << out.iterations << " iterations (predicted decrease "
          << -0.5 * slope << ")";
      if (rounding) {
        why << ", to J_i's rounding: no step lowered J_i with damping " << failed_damping
            << " (undamped predicted decrease " << -0.5 * undamped_slope << ")";
      } else if (!minimum) {
        why << ", but the input Hessian of step " << ws.indefinite_stage
            << " is not positive definite without damping and no step along its negative"
               " curvature lowered J_i";
      }
      if (minimum && exact_model_at == out.iterations) {
        why << ", a minimum of J_i's exact curvature (its Gauss–Newton model is indefinite)";
      }
      out.status = minimum ? BestResponseStatus::kConverged : BestResponseStatus::kIndefinite;
      break;
    }
    if (out.iterations >= opt.max_iterations) {
      why << "max_iterations reached while the model still predicted a decrease of "
          << -0.5 * slope;
      out.status = BestResponseStatus::kMaxIterations;
      break;
    }

    double step = 1.0, trial_cost = cost;
    bool accepted = false, clean = true;
    bool out_of_time = false;
    for (int b = 0; b <= opt.max_backtracks; ++b, step *= 0.5) {
      if ((out_of_time = OutOfTime())) break;
      if (!Rollout(player, ws.nominal, step, ws.trial) || !problem_->Admissible(ws.trial)) {
        clean = false;
        continue;
      }
      trial_cost = problem_->Cost(player, ws.trial, ws.problem_data);
      clean = clean && std::isfinite(trial_cost);
      accepted =
          std::isfinite(trial_cost) && trial_cost <= cost + opt.armijo_fraction * step * slope;
      if (accepted) break;
    }
    if (out_of_time) continue;  // the loop's head reports it
    if (!accepted) {
      failed_damping = damping;
      clean_failure = clean;
      damping = raise(damping);
      if (damping > opt.max_damping) {
        why << "no descent step even with damping " << opt.max_damping;
        out.status = BestResponseStatus::kLineSearchFailed;
        break;
      }
      continue;
    }
    accept(trial_cost, lower(damping));
  }
  out.message = why.str();
  out.best_response_cost = cost;
  out.best_response = ws.nominal;
  out.nash_gap = out.cost - cost;
  out.relative_nash_gap = out.nash_gap / CostScale(out.cost);
  out.certified = out.status == BestResponseStatus::kConverged &&
                  out.relative_nash_gap <= opt.relative_gap_threshold;
  Report(player, out, cost, true);
  return out;
}

}  // namespace flinq
