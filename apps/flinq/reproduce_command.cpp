// SPDX-License-Identifier: BSD-3-Clause
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "commands.hpp"
#include "flinq/experiments/solve.hpp"
#include "flinq/scenarios/bundled.hpp"

namespace flinq::cli {
namespace {

constexpr const char* kPaperGames[] = {"intersection", "overtaking", "roundabout"};

int RunReproduce(const std::string& directory) {
  std::filesystem::create_directories(directory);
  std::ostringstream table;
  table << "| game | solver | status | iterations | time (ms) | min distance (m) |\n"
        << "|---|---|---|---|---|---|\n";
  bool all_converged = true;
  for (const char* game : kPaperGames) {
    const Scenario scenario = LoadScenario(game);
    for (SolverKind kind : {SolverKind::kBaseline, SolverKind::kFlat}) {
      const SolveOutcome outcome =
          SolveScenario(scenario, kind, ResolveOptions(scenario, kind, OptionOverrides{}));
      const IlqResults& r = outcome.results;
      all_converged = all_converged && r.converged();
      const std::string file = directory + "/" + game + "_" + ToString(kind) + ".json";
      std::ofstream(file) << ResultJson(scenario, outcome);
      char row[256];
      std::snprintf(row, sizeof row, "| %s | %s | %s | %d | %.1f | %.2f |\n", game, ToString(kind),
                    ToString(r.status), r.iterations, 1e3 * r.solve_time_s,
                    outcome.minimum_distance);
      table << row;
      std::printf("%s", row);
    }
  }
  std::ofstream(directory + "/RESULTS.md")
      << "# flinq: the paper's games from their default starts\n\n"
      << "Each game solved once by each algorithm with the game's default options\n"
      << "(`flinq reproduce`); one result JSON per row lies beside this file.\n\n"
      << table.str();
  std::printf("wrote %s/RESULTS.md and one result JSON per solve\n", directory.c_str());
  return all_converged ? kExitOk : kExitNotConverged;
}

}  // namespace

void AddReproduceCommand(CLI::App& app) {
  auto directory = std::make_shared<std::string>("out");
  CLI::App* reproduce = app.add_subcommand(
      "reproduce",
      "Solve the paper's three games (intersection, overtaking, roundabout) with both\n"
      "solvers and write the results and a summary table, RESULTS.md, to a directory.");
  reproduce->add_option("-o,--output", *directory, "output directory")->capture_default_str();
  reproduce->callback([directory] { throw CLI::RuntimeError(RunReproduce(*directory)); });
}

}  // namespace flinq::cli
