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
  Matrix RM;  // R_j M⁻¹, k × k
  Matrix RG;  // R_j ∂u/∂ξ, k × n
  Matrix HJ;  // H_j ∂λ/∂ξ, k × nx
};

struct TransformedCostData final : CostData {
  std::unique_ptr<CostData> inner;
  Vector x, u, zero_z;
  StageQuadratic quadratic;  // of the x-space cost
  Matrix QJ;                 // Q ∂λ/∂ξ, nx × nx
  std::vector<PlayerScratch> players;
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
    data->players.push_back({flat_->player(j).CreateMapDerivatives(), Matrix::Zero(k, k),
                             Matrix::Zero(k, n), Matrix::Zero(k, d.nx())});
  }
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

/// Q̃ = JᵀQJ + Σ_p l_p ∇²λ_p (the sum only with `exact`) and l̃ = Jᵀl with J = ∂λ/∂ξ block
/// diagonal.
void TransformStateTerms(const GameDims& d, const MatrixCRef& Q, const VectorCRef& l, bool exact,
                         TransformedCostData& w, MatrixRef Q_out, VectorRef l_out) {
  for (int j = 0; j < d.num_players(); ++j) {
    const int o = d.state_offset(j), n = d.state_dim(j);
    w.QJ.middleCols(o, n).noalias() = Q.middleCols(o, n) * w.players[j].maps.dx_dxi;
  }
  for (int i = 0; i < d.num_players(); ++i) {
    const int o = d.state_offset(i), n = d.state_dim(i);
    const FlatMapDerivatives& maps = w.players[i].maps;
    Q_out.middleRows(o, n).noalias() = maps.dx_dxi.transpose() * w.QJ.middleRows(o, n);
    l_out.segment(o, n).noalias() = maps.dx_dxi.transpose() * l.segment(o, n);
    if (!exact) continue;
    for (int p = 0; p < n; ++p) Q_out.block(o, o, n, n) += l(o + p) * maps.d2x_dxi2[p];
  }
}

}  // namespace

void TransformedCost::QuadraticizeStage(double t, const VectorCRef& xi, const VectorCRef& z,
                                        StageQuadratic& out, CostData& data) const {
  TransformedCostData& w = Cast(data);
  const GameDims& d = dims();
  for (int j = 0; j < d.num_players(); ++j) {
    const int o = d.state_offset(j), n = d.state_dim(j);
    const int c = d.input_offset(j), k = d.input_dim(j);
    FlatMapDerivatives& maps = w.players[j].maps;
    flat_->player(j).MapDerivatives(xi.segment(o, n), z.segment(c, k), maps);
    w.x.segment(o, n) = maps.x;
    w.u.segment(c, k) = maps.u;
  }
  const bool exact = curvature_ == TransformCurvature::kExact;
  const StageQuadratic& q = w.quadratic;
  cost_->QuadraticizeStage(t, w.x, w.u, w.quadratic, *w.inner);
  TransformStateTerms(d, q.Q, q.l, exact, w, out.Q, out.l);

  for (int j = 0; j < d.num_players(); ++j) {
    if (!cost_->ReadsInput(j)) continue;
    const int o = d.state_offset(j), n = d.state_dim(j);
    PlayerScratch& s = w.players[j];
    const FlatMapDerivatives& maps = s.maps;
    const Matrix& M_inv = maps.du_dz;
    // u_j is affine in z_j: R̃ = M⁻ᵀRM⁻¹, r̃ = M⁻ᵀr, and the x–u cross term maps to M⁻ᵀH J.
    s.RM.noalias() = q.R[j] * M_inv;
    out.R[j].noalias() = M_inv.transpose() * s.RM;
    out.r[j].noalias() = M_inv.transpose() * q.r[j];
    for (int l = 0; l < d.num_players(); ++l) {
      const int ol = d.state_offset(l), nl = d.state_dim(l);
      s.HJ.middleCols(ol, nl).noalias() = q.H[j].middleCols(ol, nl) * w.players[l].maps.dx_dxi;
    }
    out.H[j].noalias() = M_inv.transpose() * s.HJ;
    if (drop_control_state_terms_) continue;

    // u_j also depends on ξ_j: first-order terms through ∂u/∂ξ, second-order ones through
    // ∇²u, and the mixed ones through ∂²u/∂z∂ξ.
    const Matrix& G = maps.du_dxi;
    out.l.segment(o, n).noalias() += G.transpose() * q.r[j];
    s.RG.noalias() = q.R[j] * G;
    out.Q.block(o, o, n, n).noalias() += G.transpose() * s.RG;
    out.H[j].middleCols(o, n).noalias() += M_inv.transpose() * s.RG;
    for (int m = 0; exact && m < d.input_dim(j); ++m) {
      out.Q.block(o, o, n, n) += q.r[j](m) * maps.d2u_dxi2[m];
      out.H[j].middleCols(o, n) += q.r[j](m) * maps.d2u_dzdxi[m];
    }
    // The x–u cross term of the x-space cost, differentiated through u(ξ) and λ(ξ).
    out.Q.middleRows(o, n).noalias() += G.transpose() * s.HJ;
    out.Q.middleCols(o, n).noalias() += s.HJ.transpose() * G;
  }
}

void TransformedCost::QuadraticizeTerminal(double t, const VectorCRef& xi, MatrixRef Q, VectorRef l,
                                           CostData& data) const {
  TransformedCostData& w = Cast(data);
  const GameDims& d = dims();
  for (int j = 0; j < d.num_players(); ++j) {
    const int o = d.state_offset(j), n = d.state_dim(j);
    FlatMapDerivatives& maps = w.players[j].maps;
    flat_->player(j).MapDerivatives(xi.segment(o, n),
                                    w.zero_z.segment(d.input_offset(j), d.input_dim(j)), maps);
    w.x.segment(o, n) = maps.x;
  }
  StageQuadratic& q = w.quadratic;
  cost_->QuadraticizeTerminal(t, w.x, q.Q, q.l, *w.inner);
  TransformStateTerms(d, q.Q, q.l, curvature_ == TransformCurvature::kExact, w, Q, l);
}

}  // namespace flinq
