// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/flat/transformed_cost.hpp"

#include <utility>
#include <vector>

#include "flinq/core/check.hpp"

namespace flinq {
namespace {

/// Per-player scratch: map derivatives and products of the player's sizes (n_j, k_j).
struct PlayerScratch {
  FlatMapDerivatives maps;
  Matrix JtQ;  // (∂λ/∂ξ)ᵀ Q's rows of the player, n × nx (of which the non-position rows)
  Matrix RM;   // R_j M⁻¹, k × k
  Matrix RG;   // R_j ∂u/∂ξ, k × n
  Matrix HJ;   // H_j ∂λ/∂ξ, k × nx
};

struct TransformedCostData final : CostData {
  std::unique_ptr<CostData> inner;
  Vector x, u, zero_z;
  StageQuadratic quadratic;  // of the x-space cost
  Matrix QJ;                 // Q ∂λ/∂ξ, nx × nx
  std::vector<PlayerScratch> players;
  // mapped[j]: player j's map derivatives are current. A player whose inputs the cost does
  // not read and whose x-space derivatives touch only its positions keeps ∂λ/∂ξ = I there
  // (λ is the identity on positions), so its maps are not evaluated at all.
  std::vector<char> mapped;
};

TransformedCostData& Cast(CostData& data) { return static_cast<TransformedCostData&>(data); }

}  // namespace

TransformedCost::TransformedCost(std::shared_ptr<const PlayerCostModel> cost,
                                 std::shared_ptr<const FlatJointDynamics> flat,
                                 bool drop_control_state_terms, TransformCurvature curvature)
    : cost_(std::move(cost)),
      flat_(std::move(flat)),
      drop_control_state_terms_(drop_control_state_terms),
      curvature_(curvature) {
  FLINQ_THROW_UNLESS(cost_ != nullptr, "transformed cost: the x-space cost is null");
  FLINQ_THROW_UNLESS(flat_ != nullptr, "transformed cost: the flat system is null");
  FLINQ_THROW_UNLESS(cost_->dims() == flat_->dims(),
                     "transformed cost: the x-space cost was built for other game dimensions");
}

std::unique_ptr<CostData> TransformedCost::CreateData() const {
  const GameDims& d = dims();
  auto data = std::make_unique<TransformedCostData>();
  data->inner = cost_->CreateData();
  data->x = Vector::Zero(d.nx());
  data->u = Vector::Zero(d.nu());
  data->zero_z = Vector::Zero(d.nu());
  data->quadratic = StageQuadratic(d);
  data->QJ = Matrix::Zero(d.nx(), d.nx());
  for (int j = 0; j < d.num_players(); ++j) {
    const int n = d.state_dim(j), k = d.input_dim(j);
    data->players.push_back({flat_->player(j).CreateMapDerivatives(), Matrix::Zero(n, d.nx()),
                             Matrix::Zero(k, k), Matrix::Zero(k, n), Matrix::Zero(k, d.nx())});
  }
  data->mapped.assign(d.num_players(), 0);
  return data;
}

double TransformedCost::StageCost(double t, const VectorCRef& xi, const VectorCRef& z,
                                  CostData& data) const {
  TransformedCostData& w = Cast(data);
  flat_->FromFlatState(xi, w.x);
  flat_->LinearizingControls(xi, z, w.u);
  return cost_->StageCost(t, w.x, w.u, *w.inner);
}

double TransformedCost::TerminalCost(double t, const VectorCRef& xi, CostData& data) const {
  TransformedCostData& w = Cast(data);
  flat_->FromFlatState(xi, w.x);
  return cost_->TerminalCost(t, w.x, *w.inner);
}

namespace {

// λ is the identity on a player's first two entries (the positions).
constexpr int kNumPositions = 2;

/// True when the x-space derivatives reach player j's non-position entries.
bool ReachesBeyondPositions(const GameDims& d, int j, const StageQuadratic& q, bool has_inputs) {
  const int o = d.state_offset(j) + kNumPositions, m = d.state_dim(j) - kNumPositions;
  if (!q.l.segment(o, m).isZero(0.0) || !q.Q.middleRows(o, m).isZero(0.0)) return true;
  for (int i = 0; has_inputs && i < d.num_players(); ++i) {
    if (!q.H[i].middleCols(o, m).isZero(0.0)) return true;
  }
  return false;
}

/// Q̃ = JᵀQJ + Σ_p l_p ∇²λ_p (the sum only with `exact`) and l̃ = Jᵀl, J = ∂λ/∂ξ block
/// diagonal, with J's block taken as I for the players that are not `mapped`. Each block is
/// diag(I, T) (FlatMapDerivatives), so only the non-position rows and columns change.
void TransformStateTerms(const GameDims& d, const MatrixCRef& Q, const VectorCRef& l, bool exact,
                         TransformedCostData& w, MatrixRef Q_out, VectorRef l_out) {
  Q_out = Q;
  l_out = l;
  for (int j = 0; j < d.num_players(); ++j) {
    if (!w.mapped[j]) continue;
    const int o = d.state_offset(j) + kNumPositions, m = d.state_dim(j) - kNumPositions;
    PlayerScratch& s = w.players[j];
    const FlatMapDerivatives& maps = s.maps;
    const auto T = maps.dx_dxi.bottomRightCorner(m, m);
    auto QT = w.QJ.leftCols(m);
    QT.noalias() = Q_out.middleCols(o, m).lazyProduct(T);
    Q_out.middleCols(o, m) = QT;
    auto TtQ = s.JtQ.topRows(m);
    TtQ.noalias() = T.transpose().lazyProduct(Q_out.middleRows(o, m));
    Q_out.middleRows(o, m) = TtQ;
    l_out.segment(o, m).noalias() = T.transpose().lazyProduct(l.segment(o, m));
    if (!exact) continue;
    const int n = d.state_dim(j), o0 = d.state_offset(j);
    for (int p = kNumPositions; p < n; ++p) {
      Q_out.block(o0, o0, n, n) += l(o0 + p) * maps.d2x_dxi2[p];
    }
  }
}

}  // namespace

void TransformedCost::MapPlayer(int j, const VectorCRef& xi, const VectorCRef& z,
                                CostData& data) const {
  TransformedCostData& w = Cast(data);
  const GameDims& d = dims();
  const int o = d.state_offset(j), n = d.state_dim(j);
  const int c = d.input_offset(j), k = d.input_dim(j);
  FlatMapDerivatives& maps = w.players[j].maps;
  if (curvature_ == TransformCurvature::kExact) {
    flat_->player(j).MapDerivatives(xi.segment(o, n), z.segment(c, k), maps);
  } else {
    flat_->player(j).MapJacobians(xi.segment(o, n), z.segment(c, k), maps);
  }
  w.x.segment(o, n) = maps.x;
  w.u.segment(c, k) = maps.u;
  w.mapped[j] = 1;
}

void TransformedCost::QuadraticizeStage(double t, const VectorCRef& xi, const VectorCRef& z,
                                        StageQuadratic& out, CostData& data) const {
  TransformedCostData& w = Cast(data);
  const GameDims& d = dims();
  const bool exact = curvature_ == TransformCurvature::kExact;
  // u_j is needed (and depends on all of ξ_j) only where the cost reads it.
  for (int j = 0; j < d.num_players(); ++j) {
    w.mapped[j] = 0;
    if (cost_->ReadsInput(j)) {
      MapPlayer(j, xi, z, data);
    } else {
      const int o = d.state_offset(j), n = d.state_dim(j);
      flat_->player(j).FromFlatState(xi.segment(o, n), w.x.segment(o, n));
    }
  }
  const StageQuadratic& q = w.quadratic;
  cost_->QuadraticizeStage(t, w.x, w.u, w.quadratic, *w.inner);
  for (int j = 0; j < d.num_players(); ++j) {
    if (!w.mapped[j] && ReachesBeyondPositions(d, j, q, true)) MapPlayer(j, xi, z, data);
  }
  TransformStateTerms(d, q.Q, q.l, exact, w, out.Q, out.l);

  for (int j = 0; j < d.num_players(); ++j) {
    if (!cost_->ReadsInput(j)) continue;
    const int o = d.state_offset(j) + kNumPositions, m = d.state_dim(j) - kNumPositions;
    PlayerScratch& s = w.players[j];
    const FlatMapDerivatives& maps = s.maps;
    const Matrix& M_inv = maps.du_dz;
    // u_j is affine in z_j: R̃ = M⁻ᵀRM⁻¹, r̃ = M⁻ᵀr, and the x–u cross term maps to M⁻ᵀH J.
    s.RM.noalias() = q.R[j].lazyProduct(M_inv);
    out.R[j].noalias() = M_inv.transpose().lazyProduct(s.RM);
    out.r[j].noalias() = M_inv.transpose().lazyProduct(q.r[j]);
    s.HJ = q.H[j];
    for (int l = 0; l < d.num_players(); ++l) {
      if (!w.mapped[l]) continue;
      const int ol = d.state_offset(l) + kNumPositions, ml = d.state_dim(l) - kNumPositions;
      s.HJ.middleCols(ol, ml).noalias() =
          q.H[j].middleCols(ol, ml).lazyProduct(w.players[l].maps.dx_dxi.bottomRightCorner(ml, ml));
    }
    out.H[j].noalias() = M_inv.transpose().lazyProduct(s.HJ);
    if (drop_control_state_terms_) continue;

    // u_j also depends on ξ_j (not on its positions): first-order terms through ∂u/∂ξ,
    // second-order ones (exact only) through ∇²u and the mixed ∂²u/∂z∂ξ.
    const auto G = maps.du_dxi.rightCols(m);
    out.l.segment(o, m).noalias() += G.transpose().lazyProduct(q.r[j]);
    auto RG = s.RG.rightCols(m);
    RG.noalias() = q.R[j].lazyProduct(G);
    out.Q.block(o, o, m, m).noalias() += G.transpose().lazyProduct(RG);
    out.H[j].middleCols(o, m).noalias() += M_inv.transpose().lazyProduct(RG);
    const int o0 = d.state_offset(j), n = d.state_dim(j);
    for (int c = 0; exact && c < d.input_dim(j); ++c) {
      out.Q.block(o0, o0, n, n) += q.r[j](c) * maps.d2u_dxi2[c];
      out.H[j].middleCols(o0, n) += q.r[j](c) * maps.d2u_dzdxi[c];
    }
    // The x–u cross term of the x-space cost, differentiated through u(ξ) and λ(ξ).
    out.Q.middleRows(o, m).noalias() += G.transpose().lazyProduct(s.HJ);
    out.Q.middleCols(o, m).noalias() += s.HJ.transpose().lazyProduct(G);
  }
}

void TransformedCost::QuadraticizeTerminal(double t, const VectorCRef& xi, MatrixRef Q, VectorRef l,
                                           CostData& data) const {
  TransformedCostData& w = Cast(data);
  const GameDims& d = dims();
  for (int j = 0; j < d.num_players(); ++j) {
    w.mapped[j] = 0;
    const int o = d.state_offset(j), n = d.state_dim(j);
    flat_->player(j).FromFlatState(xi.segment(o, n), w.x.segment(o, n));
  }
  StageQuadratic& q = w.quadratic;
  cost_->QuadraticizeTerminal(t, w.x, q.Q, q.l, *w.inner);
  for (int j = 0; j < d.num_players(); ++j) {
    if (ReachesBeyondPositions(d, j, q, false)) MapPlayer(j, xi, w.zero_z, data);
  }
  TransformStateTerms(d, q.Q, q.l, curvature_ == TransformCurvature::kExact, w, Q, l);
}

}  // namespace flinq
