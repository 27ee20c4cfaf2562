// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/flat/transformed_cost.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

#include "flinq/core/check.hpp"

namespace flinq {
namespace {

// λ is the identity on a player's first two entries (the positions), and neither λ's other
// entries nor u depend on them: ∂λ/∂ξ = diag(I₂, T) and ∂u/∂ξ = [0 G] (FlatMapDerivatives).
// Only a player's m = n − 2 "tail" rows and columns change.
constexpr int kNumPositions = 2;

/// λ(ξ), u(λ(ξ), z) and the players' map derivatives at one point (ξ, z), shared by the
/// transformed costs of one GameData that have the same flat system and curvature
/// (ShareScratch): the N costs of a stage are quadraticized at the same point, so each
/// player's maps are evaluated once per stage, not once per cost that needs them.
struct PointMaps {
  PointMaps(const FlatJointDynamics& flat_system, TransformCurvature order)
      : flat(&flat_system), curvature(order) {
    const GameDims& d = flat_system.dims();
    xi = Vector::Zero(d.nx());
    z = Vector::Zero(d.nu());
    x = Vector::Zero(d.nx());
    u = Vector::Zero(d.nu());
    for (int j = 0; j < d.num_players(); ++j) maps.push_back(flat->player(j).CreateMapDerivatives());
    level.assign(d.num_players(), kNothing);
  }

  // What is current of player j at (xi, z): nothing, its λ in x, or also its u and maps.
  enum Level : char { kNothing, kState, kMaps };

  const FlatJointDynamics* flat;
  TransformCurvature curvature;
  bool valid{false};  // (xi, z) holds a point
  Vector xi, z;
  Vector x, u;
  std::vector<FlatMapDerivatives> maps;
  std::vector<char> level;
};

struct TransformedCostData final : CostData {
  std::unique_ptr<CostData> inner;
  Vector x, u, zero_z;  // the values' λ(ξ) and u (StageCost, TerminalCost, Start)
  std::shared_ptr<PointMaps> point;
  // mapped[j]: this cost's quadratic is transformed through player j's maps. A player whose
  // inputs the cost does not read and whose x-space derivatives touch only its positions
  // keeps ∂λ/∂ξ = I there, so its maps are not needed.
  std::vector<char> mapped;
  // Scratch, sized for the largest player (m tail entries, k inputs) and the joint state.
  Matrix column_strip;  // nx × m: Q's tail columns times T (runtime-sized players)
  Matrix row_strip;     // m × nx: Tᵀ times Q's tail rows (runtime-sized players)
  Matrix HJ;            // k × nx: H ∂λ/∂ξ
  Matrix RG;            // k × m: R G
  Matrix RM;            // k × k: R M⁻¹
  Vector l_tail;        // m: the x-space l of the tail, read by the exact curvature
  Vector r;             // k: the x-space r, read after r̃ overwrites it
};

TransformedCostData& Cast(CostData& data) { return static_cast<TransformedCostData&>(data); }

int TailDim(const GameDims& d, int j) { return d.state_dim(j) - kNumPositions; }
int TailOffset(const GameDims& d, int j) { return d.state_offset(j) + kNumPositions; }

/// n entries from `p` on are zero (±0; a NaN counts as nonzero): the OR of their bit
/// patterns without the sign bit, one vector OR per four entries.
bool AllZero(const double* p, Eigen::Index n) {
  std::uint64_t bits = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    std::uint64_t entry;
    std::memcpy(&entry, p + i, sizeof entry);
    bits |= entry;
  }
  return (bits & ~(std::uint64_t{1} << 63)) == 0;
}

/// Every entry of a column-major block zero; a block of whole columns (outer stride = rows)
/// is one contiguous run. Cheaper on these small blocks than a branch per entry or Eigen's
/// reductions, which do not vectorize over a strided block.
template <typename Derived>
bool IsZero(const Eigen::DenseBase<Derived>& block) {
  static_assert(!Derived::IsRowMajor && Derived::InnerStrideAtCompileTime == 1);
  const Eigen::Index rows = block.rows(), cols = block.cols();
  const Eigen::Index stride = block.derived().outerStride();
  const double* data = block.derived().data();
  if (cols == 1 || stride == rows) return AllZero(data, rows * cols);
  for (Eigen::Index c = 0; c < cols; ++c) {
    if (!AllZero(data + c * stride, rows)) return false;
  }
  return true;
}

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
  const GameDims& d = dims();
  for (int j = 0; j < d.num_players(); ++j) {
    reads_input_.push_back(cost_->ReadsInput(j));
    bool reads_tail = false;
    for (int e = 0; e < TailDim(d, j); ++e) reads_tail |= cost_->ReadsState(TailOffset(d, j) + e);
    reads_tail_.push_back(reads_tail);
  }
}

std::unique_ptr<CostData> TransformedCost::CreateData() const {
  const GameDims& d = dims();
  auto data = std::make_unique<TransformedCostData>();
  data->inner = cost_->CreateData();
  data->x = Vector::Zero(d.nx());
  data->u = Vector::Zero(d.nu());
  data->zero_z = Vector::Zero(d.nu());
  data->point = std::make_shared<PointMaps>(*flat_, curvature_);
  int m = 0, k = 0;
  for (int j = 0; j < d.num_players(); ++j) {
    m = std::max(m, TailDim(d, j));
    k = std::max(k, d.input_dim(j));
  }
  data->mapped.assign(d.num_players(), 0);
  data->column_strip = Matrix::Zero(d.nx(), m);
  data->row_strip = Matrix::Zero(m, d.nx());
  data->HJ = Matrix::Zero(k, d.nx());
  data->RG = Matrix::Zero(k, m);
  data->RM = Matrix::Zero(k, k);
  data->l_tail = Vector::Zero(m);
  data->r = Vector::Zero(k);
  return data;
}

void TransformedCost::ShareScratch(CostData& data, CostData& other) const {
  const auto* earlier = dynamic_cast<const TransformedCostData*>(&other);
  if (earlier != nullptr && earlier->point->flat == flat_.get() &&
      earlier->point->curvature == curvature_) {
    Cast(data).point = earlier->point;
  }
}

void TransformedCost::Start(const VectorCRef& xi0, CostData& data) const {
  TransformedCostData& w = Cast(data);
  flat_->FromFlatState(xi0, w.x);
  cost_->Start(w.x, *w.inner);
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

/// True when the x-space derivatives reach player j's tail: its entries of l, its columns
/// of Q (Q is a Hessian, symmetric, so also its rows) or of the H of an input in `read`
/// (the others' H stay zero, StageQuadratic).
bool ReachesBeyondPositions(const GameDims& d, int j, const MatrixCRef& Q, const VectorCRef& l,
                            const std::vector<Matrix>* H, const std::vector<char>& read) {
  const int o = TailOffset(d, j), m = TailDim(d, j);
  if (!IsZero(l.segment(o, m)) || !IsZero(Q.middleCols(o, m))) return true;
  for (int i = 0; H != nullptr && i < d.num_players(); ++i) {
    if (read[i] && !IsZero((*H)[i].middleCols(o, m))) return true;
  }
  return false;
}

/// The fixed-size part of TransformPlayerState: Q's tail columns times T, four rows at a time
/// (each a 4 × M product in registers), skipping the chunks that are zero (most: the other
/// players' rows are zero but for the positions that proximity terms couple). By Q's symmetry
/// the tail rows outside the tail block are the transposes of the new tail columns; the tail
/// block, Q_tt T after this pass, becomes Tᵀ Q_tt T.
template <int M>
void TransformTailColumnsAndRows(int o, const Eigen::Matrix<double, M, M>& T, MatrixRef Q) {
  constexpr int kChunk = 4;
  const int nx = static_cast<int>(Q.rows());
  const auto in_tail = [o](int row) { return row >= o && row < o + M; };
  int row = 0;
  for (; row + kChunk <= nx; row += kChunk) {
    const Eigen::Matrix<double, kChunk, M> q = Q.block<kChunk, M>(row, o);
    if (AllZero(q.data(), q.size())) continue;
    const Eigen::Matrix<double, kChunk, M> qT = q * T;
    Q.block<kChunk, M>(row, o) = qT;
    if (row + kChunk <= o || row >= o + M) {
      Q.block<M, kChunk>(o, row) = qT.transpose();
    } else {
      for (int i = 0; i < kChunk; ++i) {
        if (!in_tail(row + i)) Q.block<M, 1>(o, row + i) = qT.row(i).transpose();
      }
    }
  }
  for (; row < nx; ++row) {
    const Eigen::Matrix<double, 1, M> q = Q.block<1, M>(row, o);
    if (AllZero(q.data(), q.size())) continue;
    const Eigen::Matrix<double, 1, M> qT = q * T;
    Q.block<1, M>(row, o) = qT;
    if (!in_tail(row)) Q.block<M, 1>(o, row) = qT.transpose();
  }
  auto tail_block = Q.block<M, M>(o, o);
  const Eigen::Matrix<double, M, M> QT = tail_block;
  tail_block.noalias() = T.transpose() * QT;
}

/// In place, Q ← J_jᵀ Q J_j and l ← J_jᵀ l (plus Σ_p l_p ∇²λ_p with `exact`) for J_j =
/// diag(I, T) on player j's block: only Q's tail columns and rows of j change. With M = m
/// known at compile time (a car, a unicycle) by TransformTailColumnsAndRows; otherwise as two
/// dense strips in the scratch.
template <int M>
void TransformPlayerState(const GameDims& d, int j, const FlatMapDerivatives& maps, bool exact,
                          TransformedCostData& w, MatrixRef Q, VectorRef l) {
  const int o = TailOffset(d, j), m = TailDim(d, j);
  const auto T = maps.dx_dxi.bottomRightCorner<M, M>(m, m);
  if constexpr (M != Eigen::Dynamic) {
    TransformTailColumnsAndRows<M>(o, T, Q);
  } else {
    auto columns = w.column_strip.leftCols(m);
    columns.noalias() = Q.middleCols(o, m).lazyProduct(T);
    Q.middleCols(o, m) = columns;
    auto rows = w.row_strip.topRows(m);
    rows.noalias() = T.transpose().lazyProduct(Q.middleRows(o, m));
    Q.middleRows(o, m) = rows;
  }
  auto l_tail = w.l_tail.head<M>(m);
  l_tail = l.segment<M>(o, m);
  l.segment<M>(o, m).noalias() = T.transpose().lazyProduct(l_tail);
  const int o0 = d.state_offset(j), n = d.state_dim(j);
  for (int p = 0; exact && p < m; ++p) {
    Q.block(o0, o0, n, n) += l_tail(p) * maps.d2x_dxi2[kNumPositions + p];
  }
}

/// TransformPlayerState for every mapped player, with the sizes of a car (m = 4) and of a
/// unicycle (m = 2) fixed at compile time.
void TransformStateTerms(const GameDims& d, bool exact, TransformedCostData& w, MatrixRef Q,
                         VectorRef l) {
  for (int j = 0; j < d.num_players(); ++j) {
    if (!w.mapped[j]) continue;
    switch (TailDim(d, j)) {
      case 4:
        TransformPlayerState<4>(d, j, w.point->maps[j], exact, w, Q, l);
        break;
      case 2:
        TransformPlayerState<2>(d, j, w.point->maps[j], exact, w, Q, l);
        break;
      default:
        TransformPlayerState<Eigen::Dynamic>(d, j, w.point->maps[j], exact, w, Q, l);
    }
  }
}

/// The terms of player j's input in place in `out`, which holds the x-space quadratic with
/// its state terms already transformed. u_j is affine in z_j: R̃ = M⁻ᵀRM⁻¹, r̃ = M⁻ᵀr, and
/// the x–u cross term maps to M⁻ᵀH J. Unless `drop`, u_j also depends on ξ_j's tail through
/// G: first-order terms Gᵀr, GᵀRG, M⁻ᵀRG and the cross term's GᵀHJ; with `exact` also the
/// second-order ones through ∇²u and ∂²u/∂z∂ξ. M, K: tail and input sizes, as above.
template <int M, int K>
void TransformInputTerms(const GameDims& d, int j, bool drop, bool exact, TransformedCostData& w,
                         StageQuadratic& out) {
  const int o = TailOffset(d, j), m = TailDim(d, j), k = d.input_dim(j);
  const FlatMapDerivatives& maps = w.point->maps[j];
  const auto M_inv = maps.du_dz.topLeftCorner<K, K>(k, k);
  auto R = out.R[j].topLeftCorner<K, K>(k, k);
  auto r = out.r[j].head<K>(k);
  Matrix& H = out.H[j];
  auto r_x = w.r.head<K>(k);
  r_x = r;
  // PlayerCost never couples x and u; skip the cross term's products where it is zero.
  const bool coupled = !IsZero(H);
  auto HJ = w.HJ.topRows<K>(k);
  if (coupled) {
    HJ = H;
    for (int l = 0; l < d.num_players(); ++l) {
      if (!w.mapped[l]) continue;
      const int ol = TailOffset(d, l), ml = TailDim(d, l);
      HJ.middleCols(ol, ml).noalias() =
          H.middleCols(ol, ml).lazyProduct(w.point->maps[l].dx_dxi.bottomRightCorner(ml, ml));
    }
    H.noalias() = M_inv.transpose().lazyProduct(HJ);
  }
  if (!drop) {
    const auto G = maps.du_dxi.block<K, M>(0, kNumPositions, k, m);
    auto RG = w.RG.topLeftCorner<K, M>(k, m);
    RG.noalias() = R.lazyProduct(G);
    out.l.segment<M>(o, m).noalias() += G.transpose().lazyProduct(r_x);
    out.Q.block<M, M>(o, o, m, m).noalias() += G.transpose().lazyProduct(RG);
    H.middleCols<M>(o, m).noalias() += M_inv.transpose().lazyProduct(RG);
    if (coupled) {
      out.Q.middleRows<M>(o, m).noalias() += G.transpose().lazyProduct(HJ);
      out.Q.middleCols<M>(o, m).noalias() += HJ.transpose().lazyProduct(G);
    }
    const int o0 = d.state_offset(j), n = d.state_dim(j);
    for (int c = 0; exact && c < k; ++c) {
      out.Q.block(o0, o0, n, n) += r_x(c) * maps.d2u_dxi2[c];
      H.middleCols(o0, n) += r_x(c) * maps.d2u_dzdxi[c];
    }
  }
  auto RM = w.RM.topLeftCorner<K, K>(k, k);
  RM.noalias() = R.lazyProduct(M_inv);
  R.noalias() = M_inv.transpose().lazyProduct(RM);
  r.noalias() = M_inv.transpose().lazyProduct(r_x);
}

}  // namespace

namespace {

/// Bit for bit the same vectors (so the maps at one are the maps at the other).
bool SameBits(const Vector& a, const VectorCRef& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

/// Makes (xi, z) the point of `p`; what was evaluated stays current if it was that point.
void MoveTo(PointMaps& p, const VectorCRef& xi, const VectorCRef& z) {
  if (p.valid && SameBits(p.xi, xi) && SameBits(p.z, z)) return;
  p.xi = xi;
  p.z = z;
  p.valid = true;
  std::fill(p.level.begin(), p.level.end(), PointMaps::kNothing);
}

/// Player j's λ(ξ_j) in p.x.
void EvaluateState(int j, PointMaps& p) {
  if (p.level[j] != PointMaps::kNothing) return;
  const GameDims& d = p.flat->dims();
  const int o = d.state_offset(j), n = d.state_dim(j);
  p.flat->player(j).FromFlatState(p.xi.segment(o, n), p.x.segment(o, n));
  p.level[j] = PointMaps::kState;
}

/// Player j's λ(ξ_j) in p.x; without `tail`, where the cost reads none of j's entries past the
/// positions, only those (λ is the identity on them), leaving the rest of p.x as it was.
void EvaluatePositionsOrState(int j, bool tail, PointMaps& p) {
  if (tail) return EvaluateState(j, p);
  const int o = p.flat->dims().state_offset(j);
  p.x.segment<kNumPositions>(o) = p.xi.segment<kNumPositions>(o);
}

/// Player j's map derivatives (first or second order, by p.curvature), with its λ and u.
void EvaluateMaps(int j, PointMaps& p) {
  if (p.level[j] == PointMaps::kMaps) return;
  const GameDims& d = p.flat->dims();
  const int o = d.state_offset(j), n = d.state_dim(j);
  const int c = d.input_offset(j), k = d.input_dim(j);
  FlatMapDerivatives& maps = p.maps[j];
  if (p.curvature == TransformCurvature::kExact) {
    p.flat->player(j).MapDerivatives(p.xi.segment(o, n), p.z.segment(c, k), maps);
  } else {
    p.flat->player(j).MapJacobians(p.xi.segment(o, n), p.z.segment(c, k), maps);
  }
  p.x.segment(o, n) = maps.x;
  p.u.segment(c, k) = maps.u;
  p.level[j] = PointMaps::kMaps;
}

}  // namespace

void TransformedCost::QuadraticizeStage(double t, const VectorCRef& xi, const VectorCRef& z,
                                        StageQuadratic& out, CostData& data) const {
  TransformedCostData& w = Cast(data);
  PointMaps& p = *w.point;
  const GameDims& d = dims();
  const bool exact = curvature_ == TransformCurvature::kExact;
  MoveTo(p, xi, z);
  // u_j is needed (and depends on all of ξ_j) only where the cost reads it.
  for (int j = 0; j < d.num_players(); ++j) {
    w.mapped[j] = reads_input_[j];
    if (reads_input_[j]) {
      EvaluateMaps(j, p);
    } else {
      EvaluatePositionsOrState(j, reads_tail_[j], p);
    }
  }
  // The x-space quadratic is written into `out` and transformed there, block by block.
  cost_->QuadraticizeStage(t, p.x, p.u, out, *w.inner);
  for (int j = 0; j < d.num_players(); ++j) {
    if (!w.mapped[j] && reads_tail_[j] &&
        ReachesBeyondPositions(d, j, out.Q, out.l, &out.H, reads_input_)) {
      EvaluateMaps(j, p);
      w.mapped[j] = 1;
    }
  }
  TransformStateTerms(d, exact, w, out.Q, out.l);
  for (int j = 0; j < d.num_players(); ++j) {
    if (!reads_input_[j]) continue;
    const int m = TailDim(d, j), k = d.input_dim(j);
    if (m == 4 && k == 2) {
      TransformInputTerms<4, 2>(d, j, drop_control_state_terms_, exact, w, out);
    } else if (m == 2 && k == 2) {
      TransformInputTerms<2, 2>(d, j, drop_control_state_terms_, exact, w, out);
    } else {
      TransformInputTerms<Eigen::Dynamic, Eigen::Dynamic>(d, j, drop_control_state_terms_, exact, w,
                                                          out);
    }
  }
}

void TransformedCost::QuadraticizeTerminal(double t, const VectorCRef& xi, MatrixRef Q, VectorRef l,
                                           CostData& data) const {
  TransformedCostData& w = Cast(data);
  PointMaps& p = *w.point;
  const GameDims& d = dims();
  MoveTo(p, xi, w.zero_z);
  for (int j = 0; j < d.num_players(); ++j) {
    w.mapped[j] = 0;
    EvaluatePositionsOrState(j, reads_tail_[j], p);
  }
  cost_->QuadraticizeTerminal(t, p.x, Q, l, *w.inner);
  for (int j = 0; j < d.num_players(); ++j) {
    if (reads_tail_[j] && ReachesBeyondPositions(d, j, Q, l, nullptr, reads_input_)) {
      EvaluateMaps(j, p);
      w.mapped[j] = 1;
    }
  }
  TransformStateTerms(d, curvature_ == TransformCurvature::kExact, w, Q, l);
}

}  // namespace flinq
