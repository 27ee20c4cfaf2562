// SPDX-License-Identifier: BSD-3-Clause
// Sweep directories in the report (docs/sweep_format.md): read and checked into what the HTML
// shows and the page's data, and their sections' HTML.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "flinq/report/paper.hpp"
#include "json_read.hpp"

namespace flinq::report_detail {

/// A single solve summarized in summary.json ("reference") or monte_carlo.json ("nominal").
struct SolveSummary {
  std::string status;
  int iterations{0};
  std::optional<double> time, eta0, epsilon, tolerance, min_distance;
};

struct SolverStats {
  std::string name;
  int samples{0}, completed{0}, successes{0};
  std::optional<double> time_mean, time_std;
  SolveSummary reference;
  int csv_rows{0}, csv_successes{0};
};

struct PlayerInfo {
  std::string name, model, lane;
};

/// One solver's Monte Carlo summary (monte_carlo.json).
struct MonteCarloSolver {
  std::string name;
  int samples{0}, completed{0}, successes{0};
  std::optional<double> p50, p90, p99;
  std::map<std::string, int> statuses;
  SolveSummary nominal;  ///< empty status when absent
  int csv_rows{0}, csv_successes{0};
};

struct MonteCarloInfo {
  int samples{0};
  std::optional<unsigned long long> seed;
  double sigma{0.0}, position_m{0.0}, heading_rad{0.0}, speed_mps{0.0};
  std::vector<double> speed_floors;
  std::optional<std::pair<int, int>> shard;
  bool interrupted{false};
  std::vector<MonteCarloSolver> solvers;
};

struct Game {
  bool has_pairs{false};  ///< the directory holds an (η0, ε) sweep (summary.json)
  std::optional<MonteCarloInfo> monte_carlo;  ///< and/or Monte Carlo runs (monte_carlo.json)
  std::string directory, name, id, description, metric;
  /// The section's heading: the game's name, and the runs' convergence protocol when the
  /// sweep states one (summary.json "protocol").
  std::string title;
  double q_star{1.0}, dt{0.1};
  int horizon{1}, samples{0};
  std::optional<unsigned long long> seed;
  std::optional<std::pair<int, int>> shard;
  bool interrupted{false};
  std::vector<PlayerInfo> players;
  std::vector<SolverStats> solvers;
  const PaperGame* paper{nullptr};  ///< the paper's game, when this is one of them
  Json data;                        ///< this game's entry of the page's data blob
};

/// Reads one sweep directory; throws InvalidArgument naming the file and the problem.
Game ReadGame(const std::string& directory, std::set<std::string>& used_ids);

/// The game's section: text, tables and the SVG containers that the page's script fills.
std::string GameSection(const Game& game, int index);

}  // namespace flinq::report_detail
