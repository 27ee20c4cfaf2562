// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/report/paper.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "assets.hpp"

namespace flinq {

const std::vector<PaperGame>& PaperGames() {
  static const std::vector<PaperGame> games = [] {
    std::vector<PaperGame> out;
    const nlohmann::json data = nlohmann::json::parse(report_detail::ReportAsset("paper.json"));
    for (const nlohmann::json& g : data.at("games")) {
      PaperGame game;
      game.name = g.at("name").get<std::string>();
      game.dt = g.at("dt").get<double>();
      game.horizon = g.at("horizon").get<int>();
      game.players = g.at("players").get<std::vector<std::string>>();
      for (const auto& [solver, time] : g.at("solve_time_s").items()) {
        game.solve_time[solver] = {time.at("mean").get<double>(), time.at("sd").get<double>()};
      }
      out.push_back(std::move(game));
    }
    return out;
  }();
  return games;
}

const PaperGame* FindPaperGame(const std::string& name, double dt, int horizon,
                               const std::vector<std::string>& players) {
  for (const PaperGame& game : PaperGames()) {
    if (game.name == name && std::abs(game.dt - dt) < 1e-12 && game.horizon == horizon &&
        game.players == players) {
      return &game;
    }
  }
  return nullptr;
}

}  // namespace flinq
