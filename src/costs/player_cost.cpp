// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/costs/player_cost.hpp"

#include <utility>

#include "flinq/core/check.hpp"

namespace flinq {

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
    : dims_(std::move(dims)), reads_input_(dims_.num_players(), 0) {
  FLINQ_THROW_UNLESS(dims_.num_players() > 0, "PlayerCost: the game has no players");
}

PlayerCost& PlayerCost::AddStateTerm(std::shared_ptr<const CostTerm> term) {
  FLINQ_THROW_UNLESS(term != nullptr, "AddStateTerm: term must not be null");
  FLINQ_THROW_UNLESS(term->required_dim() <= dims_.nx(),
                     "state term '" << term->name() << "' reads " << term->required_dim()
                                    << " entries but the joint state has nx = " << dims_.nx());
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
  reads_input_[player] = 1;
  control_terms_.push_back({player, std::move(term)});
  return *this;
}

bool PlayerCost::ReadsInput(int j) const {
  return j >= 0 && j < dims_.num_players() && reads_input_[j] != 0;
}

double PlayerCost::StageCost(double t, const VectorCRef& x, const VectorCRef& u) const {
  eigen_assert(x.size() == dims_.nx() && u.size() == dims_.nu());
  double total = 0.0;
  for (const auto& entry : state_terms_) total += entry.term->Evaluate(t, x);
  for (const auto& entry : control_terms_) {
    const int j = entry.player;
    total += entry.term->Evaluate(t, u.segment(dims_.input_offset(j), dims_.input_dim(j)));
  }
  return total;
}

double PlayerCost::TerminalCost(double t, const VectorCRef& x) const {
  eigen_assert(x.size() == dims_.nx());
  double total = 0.0;
  for (const auto& entry : state_terms_) total += entry.term->Evaluate(t, x);
  return total;
}

void PlayerCost::QuadraticizeStage(double t, const VectorCRef& x, const VectorCRef& u,
                                   StageQuadratic& out) const {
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
  for (const auto& entry : state_terms_) entry.term->AddDerivatives(t, x, out.l, out.Q);
  for (const auto& entry : control_terms_) {
    const int j = entry.player;
    entry.term->AddDerivatives(t, u.segment(dims_.input_offset(j), dims_.input_dim(j)), out.r[j],
                               out.R[j]);
  }
}

void PlayerCost::QuadraticizeTerminal(double t, const VectorCRef& x, MatrixRef Q,
                                      VectorRef l) const {
  eigen_assert(x.size() == dims_.nx() && Q.rows() == dims_.nx() && Q.cols() == dims_.nx() &&
               l.size() == dims_.nx());
  Q.setZero();
  l.setZero();
  for (const auto& entry : state_terms_) entry.term->AddDerivatives(t, x, l, Q);
}

double PlayerCost::StageCost(double t, const VectorCRef& x, const VectorCRef& u, CostData&) const {
  return StageCost(t, x, u);
}

double PlayerCost::TerminalCost(double t, const VectorCRef& x, CostData&) const {
  return TerminalCost(t, x);
}

void PlayerCost::QuadraticizeStage(double t, const VectorCRef& x, const VectorCRef& u,
                                   StageQuadratic& out, CostData&) const {
  QuadraticizeStage(t, x, u, out);
}

void PlayerCost::QuadraticizeTerminal(double t, const VectorCRef& x, MatrixRef Q, VectorRef l,
                                      CostData&) const {
  QuadraticizeTerminal(t, x, Q, l);
}

}  // namespace flinq
