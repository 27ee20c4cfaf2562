// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/costs/player_cost.hpp"

#include <limits>
#include <utility>

#include "flinq/core/check.hpp"

namespace flinq {
namespace {

// The start a term that depends on it sees without data (CostTerm::depends_on_start).
constexpr double kNoStart = std::numeric_limits<double>::quiet_NaN();

/// The start parameters of a PlayerCost's state terms (NaN for the terms that ignore it).
struct PlayerCostData final : CostData {
  std::vector<double> starts;
};

const double* StartsOf(CostData& data) {
  // data comes from CreateData(); a checked cast would cost a lookup on every evaluation.
  return static_cast<PlayerCostData&>(data).starts.data();
}

}  // namespace

StageQuadratic::StageQuadratic(const GameDims& dims)
    : Q(Matrix::Zero(dims.nx(), dims.nx())), l(Vector::Zero(dims.nx())) {
  const int n = dims.num_players();
  R.reserve(n);
  r.reserve(n);
  H.reserve(n);
  for (int j = 0; j < n; ++j) {
    const int k = dims.input_dim(j);
    R.push_back(Matrix::Zero(k, k));
    r.push_back(Vector::Zero(k));
    H.push_back(Matrix::Zero(k, dims.nx()));
  }
}

void StageQuadratic::SetZero() {
  Q.setZero();
  l.setZero();
  for (auto& m : R) m.setZero();
  for (auto& v : r) v.setZero();
  for (auto& m : H) m.setZero();
}

PlayerCost::PlayerCost(GameDims dims)
    : dims_(std::move(dims)), reads_input_(dims_.num_players(), 0), reads_state_(dims_.nx(), 0) {
  FLINQ_THROW_UNLESS(dims_.num_players() > 0, "PlayerCost: the game has no players");
}

PlayerCost& PlayerCost::AddStateTerm(std::shared_ptr<const CostTerm> term) {
  FLINQ_THROW_UNLESS(term != nullptr, "AddStateTerm: term must not be null");
  FLINQ_THROW_UNLESS(term->required_dim() <= dims_.nx(),
                     "state term '" << term->name() << "' reads " << term->required_dim()
                                    << " entries but the joint state has nx = " << dims_.nx());
  depends_on_start_.push_back(term->depends_on_start() ? 1 : 0);
  for (int e = 0; e < term->required_dim(); ++e) reads_state_[e] |= term->Reads(e) ? 1 : 0;
  state_terms_.push_back({std::move(term)});
  return *this;
}

PlayerCost& PlayerCost::AddControlTerm(int player, std::shared_ptr<const CostTerm> term) {
  FLINQ_THROW_UNLESS(term != nullptr, "AddControlTerm: term must not be null");
  FLINQ_THROW_UNLESS(player >= 0 && player < dims_.num_players(),
                     "control term '" << term->name() << "': player " << player
                                      << " out of range, the game has " << dims_.num_players()
                                      << " players");
  FLINQ_THROW_UNLESS(term->required_dim() <= dims_.input_dim(player),
                     "control term '" << term->name() << "' reads " << term->required_dim()
                                      << " entries but player " << player
                                      << "'s input has k = " << dims_.input_dim(player));
  FLINQ_THROW_UNLESS(!term->depends_on_start(),
                     "control term '" << term->name()
                                      << "' depends on the start state, which inputs do not have");
  reads_input_[player] = 1;
  control_terms_.push_back({player, std::move(term)});
  return *this;
}

bool PlayerCost::ReadsInput(int j) const {
  return j >= 0 && j < dims_.num_players() && reads_input_[j] != 0;
}

bool PlayerCost::ReadsState(int index) const {
  return index >= 0 && index < dims_.nx() && reads_state_[index] != 0;
}

std::unique_ptr<CostData> PlayerCost::CreateData() const {
  auto data = std::make_unique<PlayerCostData>();
  data->starts.assign(state_terms_.size(), std::numeric_limits<double>::quiet_NaN());
  return data;
}

void PlayerCost::Start(const VectorCRef& x0, CostData& data) const {
  eigen_assert(x0.size() == dims_.nx());
  auto& starts = static_cast<PlayerCostData&>(data).starts;
  for (std::size_t e = 0; e < state_terms_.size(); ++e) {
    if (depends_on_start_[e]) starts[e] = state_terms_[e].term->StartParameter(x0);
  }
}

double PlayerCost::StateSum(double t, const VectorCRef& x, const double* starts) const {
  double total = 0.0;
  for (std::size_t e = 0; e < state_terms_.size(); ++e) {
    const CostTerm& term = *state_terms_[e].term;
    total += depends_on_start_[e] ? term.EvaluateAtStart(starts ? starts[e] : kNoStart, t, x)
                                  : term.Evaluate(t, x);
  }
  return total;
}

void PlayerCost::AddStateDerivatives(double t, const VectorCRef& x, const double* starts,
                                     VectorRef l, MatrixRef Q) const {
  for (std::size_t e = 0; e < state_terms_.size(); ++e) {
    const CostTerm& term = *state_terms_[e].term;
    if (depends_on_start_[e]) {
      term.AddDerivativesAtStart(starts ? starts[e] : kNoStart, t, x, l, Q);
    } else {
      term.AddDerivatives(t, x, l, Q);
    }
  }
}

double PlayerCost::Stage(double t, const VectorCRef& x, const VectorCRef& u,
                         const double* starts) const {
  eigen_assert(x.size() == dims_.nx() && u.size() == dims_.nu());
  double total = StateSum(t, x, starts);
  for (const auto& entry : control_terms_) {
    const int j = entry.player;
    total += entry.term->Evaluate(t, u.segment(dims_.input_offset(j), dims_.input_dim(j)));
  }
  return total;
}

void PlayerCost::Quadratic(double t, const VectorCRef& x, const VectorCRef& u,
                           const double* starts, StageQuadratic& out) const {
  eigen_assert(x.size() == dims_.nx() && u.size() == dims_.nu());
  eigen_assert(static_cast<int>(out.R.size()) == dims_.num_players());
  // Blocks of players whose input is never read are left as they are: StageQuadratic(dims)
  // creates them zero and nothing here writes them, so the solver can skip them entirely.
  out.Q.setZero();
  out.l.setZero();
  for (int j = 0; j < dims_.num_players(); ++j) {
    if (!reads_input_[j]) continue;
    out.R[j].setZero();
    out.r[j].setZero();
    // Terms depend on x or on one u_j, never on both, so the cross term is zero.
    out.H[j].setZero();
  }
  AddStateDerivatives(t, x, starts, out.l, out.Q);
  for (const auto& entry : control_terms_) {
    const int j = entry.player;
    entry.term->AddDerivatives(t, u.segment(dims_.input_offset(j), dims_.input_dim(j)), out.r[j],
                               out.R[j]);
  }
}

void PlayerCost::Gradient(double t, const VectorCRef& x, const VectorCRef& u, int own,
                          const double* starts, StageQuadratic& out) const {
  eigen_assert(x.size() == dims_.nx() && u.size() == dims_.nu());
  eigen_assert(static_cast<int>(out.R.size()) == dims_.num_players());
  out.l.setZero();
  for (int j = 0; j < dims_.num_players(); ++j) {
    if (reads_input_[j]) out.r[j].setZero();
  }
  if (reads_input_[own]) out.R[own].setZero();
  for (std::size_t e = 0; e < state_terms_.size(); ++e) {
    const CostTerm& term = *state_terms_[e].term;
    if (depends_on_start_[e]) {
      term.AddGradientAtStart(starts ? starts[e] : kNoStart, t, x, out.l);
    } else {
      term.AddGradient(t, x, out.l);
    }
  }
  for (const auto& entry : control_terms_) {
    const int j = entry.player;
    const auto u_j = u.segment(dims_.input_offset(j), dims_.input_dim(j));
    if (j == own) {
      entry.term->AddDerivatives(t, u_j, out.r[j], out.R[j]);
    } else {
      entry.term->AddGradient(t, u_j, out.r[j]);
    }
  }
}

void PlayerCost::Terminal(double t, const VectorCRef& x, const double* starts, MatrixRef Q,
                          VectorRef l) const {
  eigen_assert(x.size() == dims_.nx() && Q.rows() == dims_.nx() && Q.cols() == dims_.nx() &&
               l.size() == dims_.nx());
  Q.setZero();
  l.setZero();
  AddStateDerivatives(t, x, starts, l, Q);
}

double PlayerCost::StageCost(double t, const VectorCRef& x, const VectorCRef& u) const {
  return Stage(t, x, u, nullptr);
}

double PlayerCost::TerminalCost(double t, const VectorCRef& x) const {
  eigen_assert(x.size() == dims_.nx());
  return StateSum(t, x, nullptr);
}

void PlayerCost::QuadraticizeStage(double t, const VectorCRef& x, const VectorCRef& u,
                                   StageQuadratic& out) const {
  Quadratic(t, x, u, nullptr, out);
}

void PlayerCost::QuadraticizeTerminal(double t, const VectorCRef& x, MatrixRef Q,
                                      VectorRef l) const {
  Terminal(t, x, nullptr, Q, l);
}

double PlayerCost::StageCost(double t, const VectorCRef& x, const VectorCRef& u,
                             CostData& data) const {
  return Stage(t, x, u, StartsOf(data));
}

double PlayerCost::TerminalCost(double t, const VectorCRef& x, CostData& data) const {
  eigen_assert(x.size() == dims_.nx());
  return StateSum(t, x, StartsOf(data));
}

void PlayerCost::QuadraticizeStage(double t, const VectorCRef& x, const VectorCRef& u,
                                   StageQuadratic& out, CostData& data) const {
  Quadratic(t, x, u, StartsOf(data), out);
}

void PlayerCost::QuadraticizeTerminal(double t, const VectorCRef& x, MatrixRef Q, VectorRef l,
                                      CostData& data) const {
  Terminal(t, x, StartsOf(data), Q, l);
}

void PlayerCost::QuadraticizeStageGradient(double t, const VectorCRef& x, const VectorCRef& u,
                                           int own, StageQuadratic& out, CostData& data) const {
  Gradient(t, x, u, own, StartsOf(data), out);
}

}  // namespace flinq
