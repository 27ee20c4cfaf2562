// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/mpc/rollout.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "flinq/experiments/monte_carlo.hpp"
#include "flinq/io/csv.hpp"

namespace flinq::mpc {
namespace {

double Scale(const std::string& state) {
  if (state == "theta") return PerturbationScale::kHeadingRad;
  if (state == "v") return PerturbationScale::kSpeedMps;
  return PerturbationScale::kPositionM;
}

}  // namespace

FlatInputHold::FlatInputHold(const FlatJointDynamics& flat)
    : flat_(flat),
      data_(flat.CreateData()),
      xi_next_(Vector::Zero(flat.dims().nx())),
      u_end_(Vector::Zero(flat.dims().nu())) {}

void FlatInputHold::Input(const VectorCRef& xi, const VectorCRef& z, VectorRef u) {
  flat_.LinearizingControls(xi, z, u);
  flat_.Step(xi, z, xi_next_, *data_);
  if (!xi_next_.allFinite() || !flat_.IsAdmissible(xi_next_)) return;
  flat_.LinearizingControls(xi_next_, z, u_end_);
  u = 0.5 * (u + u_end_);
}

Vector ProcessNoiseScales(const Scenario& scenario) {
  const GameDims& d = scenario.baseline->dims();
  Vector scales = Vector::Zero(d.nx());
  for (int i = 0; i < d.num_players(); ++i) {
    const std::vector<std::string>& names = scenario.players[i].state_names;
    for (const char* state : csv::kPerturbedStates) {
      const auto it = std::find(names.begin(), names.end(), state);
      if (it != names.end()) scales(d.state_offset(i) + (it - names.begin())) = Scale(state);
    }
  }
  return scales;
}

std::string Rollout(const DiscreteDynamics& dynamics, const ProcessNoise& noise,
                    const VectorCRef& x0, int steps, const StepControl& control,
                    Trajectory& realized) {
  const GameDims& d = dynamics.dims();
  realized = Trajectory(d.nx(), d.nu(), steps);
  realized.states.col(0) = x0;
  std::seed_seq seeds{noise.seed, static_cast<unsigned>(noise.run), 0x6d7063u};
  std::mt19937_64 rng(seeds);
  std::normal_distribution<double> normal(0.0, 1.0);
  const auto data = dynamics.CreateData();
  std::string reason;
  int realized_steps = steps;
  for (int k = 0; k < steps; ++k) {
    const auto x = realized.states.col(k);
    auto u = realized.controls.col(k);
    if (!control(k, x, u, reason)) {
      realized_steps = k;
      break;
    }
    dynamics.Step(x, u, realized.states.col(k + 1), *data);
    if (noise.sigma > 0.0) {
      for (int s = 0; s < d.nx(); ++s) {
        realized.states(s, k + 1) += noise.sigma * noise.scales(s) * normal(rng);
      }
    }
    if (!realized.states.col(k + 1).allFinite()) {
      reason = "the state is not finite at step " + std::to_string(k + 1);
      realized_steps = k;
      break;
    }
  }
  if (realized_steps < steps) {
    realized.states.conservativeResize(Eigen::NoChange, realized_steps + 1);
    realized.controls.conservativeResize(Eigen::NoChange, realized_steps);
  }
  return reason;
}

double MaxPositionDeviation(const Scenario& scenario, const Matrix& a, const Matrix& b) {
  const Eigen::Index steps = std::min(a.cols(), b.cols());
  double worst = 0.0;
  for (const PositionDims& p : PlayerPositions(*scenario.baseline->dynamics)) {
    for (Eigen::Index k = 0; k < steps; ++k) {
      worst = std::max(worst, std::hypot(a(p.x, k) - b(p.x, k), a(p.y, k) - b(p.y, k)));
    }
  }
  return worst;
}

Vector RealizedCosts(const Scenario& scenario, const Trajectory& realized) {
  if (realized.horizon() < 1) {
    return Vector::Constant(scenario.baseline->dims().num_players(), std::nan(""));
  }
  GameProblem realized_game = *scenario.baseline;
  realized_game.horizon = realized.horizon();
  // The planner's game, started at the scenario's start whatever the run's (docs/mpc.md).
  return TrajectoryCosts(realized_game, realized, scenario.baseline->initial_state);
}

}  // namespace flinq::mpc
