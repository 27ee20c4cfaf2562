// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/models/joint_dynamics.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "flinq/core/check.hpp"
#include "flinq/models/linear_dynamics.hpp"

namespace flinq {
namespace {

struct PlayerScratch {
  StepWorkspace ws;
  Vector x_next;  // LinearizeStep's state output, which Linearize discards
  // Non-null for a discrete-time LinearDynamics player, resolved once instead of every step.
  const LinearDynamics* discrete_linear{nullptr};
};

struct JointDynamicsData final : DiscreteDynamicsData {
  std::vector<PlayerScratch> players;
};

const LinearDynamics* AsDiscreteLinear(const ControlAffineDynamics& model) {
  const auto* linear = dynamic_cast<const LinearDynamics*>(&model);
  return linear != nullptr && linear->is_discrete() ? linear : nullptr;
}

// Runs before the base class is constructed, so every check happens here.
GameDims ValidatedDims(const std::vector<std::shared_ptr<const ControlAffineDynamics>>& players,
                       const Discretization& discretization) {
  FLINQ_THROW_UNLESS(!players.empty(), "JointDynamics needs at least one player");
  for (std::size_t i = 0; i < players.size(); ++i) {
    FLINQ_THROW_UNLESS(players[i] != nullptr, "JointDynamics: player " << i << " is null");
  }
  discretization.Validate();
  const double dt = discretization.dt;
  std::vector<int> state_dims, input_dims;
  for (std::size_t i = 0; i < players.size(); ++i) {
    if (const LinearDynamics* linear = AsDiscreteLinear(*players[i])) {
      FLINQ_THROW_UNLESS(std::abs(linear->discrete_dt() - dt) <= 1e-12 * std::max(1.0, dt),
                         "JointDynamics: player " << i << " is discrete-time with dt "
                                                  << linear->discrete_dt()
                                                  << " but the problem's dt is " << dt);
    }
    state_dims.push_back(players[i]->state_dim());
    input_dims.push_back(players[i]->input_dim());
  }
  return GameDims(std::move(state_dims), std::move(input_dims));
}

}  // namespace

JointDynamics::JointDynamics(std::vector<std::shared_ptr<const ControlAffineDynamics>> players,
                             Discretization discretization)
    : DiscreteDynamics(ValidatedDims(players, discretization), discretization.dt),
      players_(std::move(players)),
      discretization_(discretization) {
  for (const auto& model : players_) {
    all_linear_ = all_linear_ && dynamic_cast<const LinearDynamics*>(model.get()) != nullptr;
  }
}

std::unique_ptr<DiscreteDynamicsData> JointDynamics::CreateData() const {
  auto data = std::make_unique<JointDynamicsData>();
  data->players.reserve(players_.size());
  for (const auto& model : players_) {
    PlayerScratch scratch;
    scratch.ws = StepWorkspace(model->state_dim(), model->input_dim());
    scratch.x_next = Vector::Zero(model->state_dim());
    scratch.discrete_linear = AsDiscreteLinear(*model);
    data->players.push_back(std::move(scratch));
  }
  return data;
}

void JointDynamics::Step(const VectorCRef& x, const VectorCRef& u, VectorRef x_next,
                         DiscreteDynamicsData& data) const {
  eigen_assert(x.size() == dims().nx() && u.size() == dims().nu() && x_next.size() == x.size());
  // data comes from CreateData(); a checked cast would cost a lookup on every step.
  auto& joint = static_cast<JointDynamicsData&>(data);
  const GameDims& d = dims();
  for (int i = 0; i < num_players(); ++i) {
    PlayerScratch& scratch = joint.players[i];
    const VectorCRef xi = x.segment(d.state_offset(i), d.state_dim(i));
    const VectorCRef ui = u.segment(d.input_offset(i), d.input_dim(i));
    if (scratch.discrete_linear != nullptr) {
      // Through x_sub so that x_next may alias x, as for IntegrateStep.
      scratch.ws.x_sub.noalias() = scratch.discrete_linear->discrete_A() * xi;
      scratch.ws.x_sub.noalias() += scratch.discrete_linear->discrete_B() * ui;
      x_next.segment(d.state_offset(i), d.state_dim(i)) = scratch.ws.x_sub;
    } else {
      IntegrateStep(*players_[i], discretization_, xi, ui,
                    x_next.segment(d.state_offset(i), d.state_dim(i)), scratch.ws);
    }
  }
}

// Writes only player i's diagonal block of A and player i's rows × player i's columns of B;
// every other entry is structurally zero and left untouched, so callers pass matrices zeroed
// once (see DiscreteDynamics::Linearize).
void JointDynamics::Linearize(const VectorCRef& x, const VectorCRef& u, MatrixRef A, MatrixRef B,
                              DiscreteDynamicsData& data) const {
  eigen_assert(x.size() == dims().nx() && u.size() == dims().nu());
  eigen_assert(A.rows() == dims().nx() && A.cols() == dims().nx());
  eigen_assert(B.rows() == dims().nx() && B.cols() == dims().nu());
  auto& joint = static_cast<JointDynamicsData&>(data);
  const GameDims& d = dims();
  for (int i = 0; i < num_players(); ++i) {
    PlayerScratch& scratch = joint.players[i];
    const int xo = d.state_offset(i), n = d.state_dim(i);
    const int uo = d.input_offset(i), m = d.input_dim(i);
    if (scratch.discrete_linear != nullptr) {
      A.block(xo, xo, n, n) = scratch.discrete_linear->discrete_A();
      B.block(xo, uo, n, m) = scratch.discrete_linear->discrete_B();
    } else {
      LinearizeStep(*players_[i], discretization_, x.segment(xo, n), u.segment(uo, m),
                    scratch.x_next, A.block(xo, xo, n, n), B.block(xo, uo, n, m), scratch.ws);
    }
  }
}

std::optional<PositionDims> JointDynamics::position(int player) const {
  const std::optional<PositionDims> own = players_.at(player)->position();
  if (!own) return std::nullopt;
  return own->Shifted(dims().state_offset(player));
}

}  // namespace flinq
