// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/flat/flat_joint_dynamics.hpp"

#include <cmath>
#include <utility>

#include "flinq/core/check.hpp"

namespace flinq {
namespace {

GameDims ValidatedDims(const std::vector<std::shared_ptr<const FlatModel>>& players) {
  FLINQ_THROW_UNLESS(!players.empty(), "a flat game needs at least one player");
  std::vector<int> state_dims, input_dims;
  for (std::size_t i = 0; i < players.size(); ++i) {
    FLINQ_THROW_UNLESS(players[i] != nullptr, "player " << i << ": flat model is null");
    state_dims.push_back(players[i]->state_dim());
    input_dims.push_back(players[i]->input_dim());
  }
  return GameDims(state_dims, input_dims);
}

double Factorial(int n) {
  double f = 1.0;
  for (int m = 2; m <= n; ++m) f *= m;
  return f;
}

}  // namespace

FlatJointDynamics::FlatJointDynamics(std::vector<std::shared_ptr<const FlatModel>> players,
                                     double dt)
    : DiscreteDynamics(ValidatedDims(players), dt), players_(std::move(players)) {
  const GameDims& d = dims();
  A_ = Matrix::Zero(d.nx(), d.nx());
  B_ = Matrix::Zero(d.nx(), d.nu());
  for (int i = 0; i < num_players(); ++i) {
    const int r = players_[i]->relative_degree();
    const int o = d.state_offset(i), c0 = d.input_offset(i);
    // Entry 2·order + axis of ξ_i holds the order-th derivative of output `axis`.
    for (int axis = 0; axis < 2; ++axis) {
      for (int row = 0; row < r; ++row) {
        for (int col = row; col < r; ++col) {
          A_(o + 2 * row + axis, o + 2 * col + axis) =
              std::pow(dt, col - row) / Factorial(col - row);
        }
        B_(o + 2 * row + axis, c0 + axis) = std::pow(dt, r - row) / Factorial(r - row);
      }
    }
    const int heading = players_[i]->dynamics().heading_index();
    if (heading >= 0) heading_rows_.push_back(o + heading);
  }
}

std::unique_ptr<DiscreteDynamicsData> FlatJointDynamics::CreateData() const {
  return std::make_unique<DiscreteDynamicsData>();
}

void FlatJointDynamics::Step(const VectorCRef& xi, const VectorCRef& z, VectorRef xi_next,
                             DiscreteDynamicsData&) const {
  // Player blocks only: A and B are block diagonal.
  const GameDims& d = dims();
  for (int i = 0; i < num_players(); ++i) {
    const int o = d.state_offset(i), n = d.state_dim(i);
    const int c = d.input_offset(i), m = d.input_dim(i);
    xi_next.segment(o, n).noalias() = A_.block(o, o, n, n) * xi.segment(o, n);
    xi_next.segment(o, n).noalias() += B_.block(o, c, n, m) * z.segment(c, m);
  }
}

void FlatJointDynamics::Linearize(const VectorCRef&, const VectorCRef&, MatrixRef A, MatrixRef B,
                                  DiscreteDynamicsData&) const {
  A = A_;
  B = B_;
}

bool FlatJointDynamics::IsAdmissible(const VectorCRef& xi, std::string* reason) const {
  const GameDims& d = dims();
  for (int i = 0; i < num_players(); ++i) {
    std::string why;
    if (players_[i]->IsSingular(xi.segment(d.state_offset(i), d.state_dim(i)),
                                reason ? &why : nullptr)) {
      if (reason)
        *reason = "player " + std::to_string(i) + " (" + players_[i]->name() + "): " + why;
      return false;
    }
  }
  return true;
}

void FlatJointDynamics::ToFlatState(const VectorCRef& x, VectorRef xi) const {
  const GameDims& d = dims();
  for (int i = 0; i < num_players(); ++i) {
    players_[i]->ToFlatState(x.segment(d.state_offset(i), d.state_dim(i)),
                             xi.segment(d.state_offset(i), d.state_dim(i)));
  }
}

void FlatJointDynamics::FromFlatState(const VectorCRef& xi, VectorRef x) const {
  const GameDims& d = dims();
  for (int i = 0; i < num_players(); ++i) {
    players_[i]->FromFlatState(xi.segment(d.state_offset(i), d.state_dim(i)),
                               x.segment(d.state_offset(i), d.state_dim(i)));
  }
}

void FlatJointDynamics::LinearizingControls(const VectorCRef& xi, const VectorCRef& z,
                                            VectorRef u) const {
  const GameDims& d = dims();
  for (int i = 0; i < num_players(); ++i) {
    const int o = d.state_offset(i), n = d.state_dim(i);
    const int c = d.input_offset(i), m = d.input_dim(i);
    // Fixed capacity (flat models have at most 8 states), so no heap allocation.
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 8, 1> x_i(n);
    players_[i]->FromFlatState(xi.segment(o, n), x_i);
    players_[i]->LinearizingControl(x_i, z.segment(c, m), u.segment(c, m));
  }
}

void FlatJointDynamics::FlatInputs(const VectorCRef& x, const VectorCRef& u, VectorRef z) const {
  const GameDims& d = dims();
  for (int i = 0; i < num_players(); ++i) {
    const int o = d.state_offset(i), n = d.state_dim(i);
    const int c = d.input_offset(i), m = d.input_dim(i);
    players_[i]->FlatInput(x.segment(o, n), u.segment(c, m), z.segment(c, m));
  }
}

std::optional<PositionDims> FlatJointDynamics::position(int player) const {
  return players_.at(player)->flat_position().Shifted(dims().state_offset(player));
}

}  // namespace flinq
