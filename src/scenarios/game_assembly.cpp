// SPDX-License-Identifier: BSD-3-Clause
// The games of a valid scenario file: the baseline game on (x, u) and, when every player has a
// flat form and a regular start, the flat game on (ξ, z).
#include "game_assembly.hpp"

#include <cmath>
#include <iomanip>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "flinq/costs/player_cost.hpp"
#include "flinq/flat/flat_joint_dynamics.hpp"
#include "flinq/flat/transformed_cost.hpp"
#include "flinq/models/joint_dynamics.hpp"

namespace flinq::scenario_detail {
namespace {

std::shared_ptr<const PlayerCost> MakePlayerCost(Reader& r, const GameDims& dims, int player,
                                                 const std::vector<ParsedTerm>& terms) {
  auto cost = std::make_shared<PlayerCost>(dims);
  for (const ParsedTerm& term : terms) {
    try {
      if (term.on_input) {
        cost->AddControlTerm(player, term.term);
      } else {
        cost->AddStateTerm(term.term);
      }
    } catch (const InvalidArgument& e) {
      r.Fail(term.path, e.what());
    }
  }
  return cost;
}

// Every digit that tells the number apart from its neighbours, so that a value just below a
// threshold does not print as the threshold.
std::string ExactNumber(double value) {
  std::ostringstream out;
  out << std::setprecision(std::numeric_limits<double>::max_digits10) << value;
  std::string text = out.str();
  // Shortest form that still reads back as the same double.
  for (int digits = 1; digits < std::numeric_limits<double>::max_digits10; ++digits) {
    std::ostringstream shorter;
    shorter << std::setprecision(digits) << value;
    if (std::stod(shorter.str()) == value) return shorter.str();
  }
  return text;
}

// Why ξ(x0) is singular, naming the player and what to change; empty when it is not.
std::string SingularityReason(const FlatJointDynamics& flat, const Vector& x0,
                              const std::vector<PlayerSpec>& players) {
  const GameDims& dims = flat.dims();
  for (int i = 0; i < flat.num_players(); ++i) {
    const FlatModel& model = flat.player(i);
    Vector xi(dims.state_dim(i));
    model.ToFlatState(x0.segment(dims.state_offset(i), dims.state_dim(i)), xi);
    std::string why;
    if (!model.IsSingular(xi, &why)) continue;
    const PlayerSpec& player = players[i];
    const std::string who = "player " + Quote(player.name) + " (" + player.path + ")";
    const double speed = std::hypot(xi(2), xi(3));
    if (std::isfinite(speed)) {
      // The model's own message rounds, e.g. "speed 0.5 m/s is below the threshold 0.5 m/s".
      return who + ": the initial speed v = " + ExactNumber(speed) +
             " m/s is below min_speed = " + ExactNumber(player.model->min_speed) +
             " m/s, where the feedback linearization of " + model.name() +
             " is singular; give a larger initial v or a smaller " + player.path + ".min_speed";
    }
    return who + ": the initial state is singular for " + model.name() + ": " + why;
  }
  return "";
}

}  // namespace

void AssembleGames(Reader& r, const ReadGame& game, Scenario& scenario) {
  const std::vector<PlayerSpec>& players = *game.players;
  std::vector<std::shared_ptr<const ControlAffineDynamics>> models;
  std::vector<std::shared_ptr<const FlatModel>> flat_models;
  Vector x0(game.nx);
  for (const PlayerSpec& player : players) {
    const ModelSpec& model = *player.model;
    models.push_back(model.dynamics);
    if (model.flat != nullptr) flat_models.push_back(model.flat);
    x0.segment(player.offset, player.x0.size()) = player.x0;
    scenario.players.push_back(ScenarioPlayer{player.name, player.model_name, model.states,
                                              model.inputs, model.flat_states, model.flat_inputs,
                                              player.lane});
  }
  auto dynamics = std::make_shared<JointDynamics>(
      std::move(models), Discretization{game.dt, game.integrator, game.substeps});
  // The flat system has the same dims, so one GameDims serves both cost sets.
  const GameDims& dims = dynamics->dims();
  const bool direct = game.direct;
  std::vector<std::shared_ptr<const PlayerCostModel>> costs, flat_costs;
  for (std::size_t i = 0; i < players.size(); ++i) {
    const int index = static_cast<int>(i);
    costs.push_back(MakePlayerCost(r, dims, index, players[i].costs));
    if (direct) flat_costs.push_back(MakePlayerCost(r, dims, index, players[i].flat_costs));
  }
  if (r.failed()) return;

  auto baseline = std::make_shared<GameProblem>();
  baseline->dynamics = dynamics;
  baseline->costs = costs;
  baseline->initial_state = x0;
  baseline->horizon = game.horizon;
  baseline->Validate();
  scenario.baseline = baseline;

  for (const PlayerSpec& player : players) {
    if (player.model->flat != nullptr) continue;
    scenario.flat_unavailable = "player " + Quote(player.name) + " (" + player.path + ") is " +
                                WithArticle(player.model_name) +
                                ", which has no feedback-linearized form; solve the game "
                                "with the baseline solver (flinq solve --solver baseline)";
    return;
  }
  auto flat = std::make_shared<FlatJointDynamics>(flat_models, game.dt);
  scenario.flat_unavailable = SingularityReason(*flat, x0, players);
  if (!scenario.flat_unavailable.empty()) return;
  if (!direct) {
    // Built here rather than by MakeTransformedFlatGame, which would drop each player's
    // min_speed for the default.
    for (const auto& cost : costs) {
      flat_costs.push_back(
          std::make_shared<TransformedCost>(cost, flat, game.drop_control_state_terms));
    }
  }
  try {
    scenario.flat = MakeFlatGame(flat, std::move(flat_costs), x0, game.horizon);
  } catch (const InvalidArgument& e) {
    scenario.flat = FlatGame{};
    scenario.flat_unavailable = e.what();
  }
}

}  // namespace flinq::scenario_detail
