// SPDX-License-Identifier: BSD-3-Clause
// The numbers the paper reports (§VI), from one data file: assets/report/paper.json.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace flinq {

struct PaperSolveTime {
  double mean_s{0.0}, sd_s{0.0};  ///< over the successful runs
};

/// One of the paper's games: what identifies it, and its numbers.
struct PaperGame {
  std::string name;
  double dt{0.0};
  int horizon{0};
  std::vector<std::string> players;
  std::map<std::string, PaperSolveTime> solve_time;  ///< by solver ("baseline", "flat")
};

/// The paper's games, in the file's order.
const std::vector<PaperGame>& PaperGames();

/// The paper's game when this one is it: the same name, time grid and players (so that a
/// user's game that only shares the name gets none of the paper's numbers); else nullptr.
const PaperGame* FindPaperGame(const std::string& name, double dt, int horizon,
                               const std::vector<std::string>& players);

}  // namespace flinq
