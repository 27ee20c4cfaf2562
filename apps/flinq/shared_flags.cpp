// SPDX-License-Identifier: BSD-3-Clause
#include "shared_flags.hpp"

#include <algorithm>
#include <cstdlib>
#include <optional>
#include <sstream>

#include "flinq/core/check.hpp"
#include "flinq/scenarios/bundled.hpp"

namespace flinq::cli {
namespace {

enum class ValueKind { kNumber, kChoice, kSwitch };

// One option of the file (docs/scenarios.md): its path there, its value as --help shows it,
// and what it does. Integers are read as numbers; the loader checks that they are integers.
struct FileOption {
  const char* path;
  ValueKind kind;
  const char* value;
  const char* help;
};

// The flag of each is its key with '-' for '_'. Defaults are the game's.
const FileOption kFileOptions[] = {
    {"flat.formulation", ValueKind::kChoice, "transform|direct",
     "transform: every player's costs transformed exactly to the flat\n"
     "coordinates, so that both solvers solve the identical game (the file's\n"
     "flat_costs are dropped, unread); direct: each player's flat_costs as\n"
     "written (the file must have them; its drop_control_state_terms is dropped)"},
    {"flat.drop_control_state_terms", ValueKind::kSwitch, "",
     "with the transform, ignore the state dependence of u(x, z)\n(docs/algorithm.md)"},
    {"solver.eta0", ValueKind::kNumber, "NUMBER", "initial step size eta0 in (0, 1]"},
    {"solver.epsilon", ValueKind::kNumber, "NUMBER", "trust region radius epsilon, L-infinity"},
    {"solver.trust_region_dims", ValueKind::kChoice, "all|positions",
     "what the trust region measures: every state, or every player's px, py"},
    {"flat.solver.trust_region_in_x", ValueKind::kSwitch, "",
     "flat solver: measure the trust region on the nonlinear state x = lambda(xi)"},
    {"solver.tolerance", ValueKind::kNumber, "NUMBER",
     "convergence tolerance on the L-infinity change of the state trajectory"},
    {"solver.convergence_test", ValueKind::kChoice, "stationarity|trajectory_change",
     "stationarity: converged also needs every player stationary;\n"
     "trajectory_change: the paper's test alone (docs/algorithm.md)"},
    {"solver.stationarity_tolerance", ValueKind::kNumber, "NUMBER",
     "bound on every player's stationarity measure, a relative first-order\n"
     "gain of its cost (docs/algorithm.md)"},
    {"solver.step_growth", ValueKind::kNumber, "NUMBER",
     ">= 1: growth of the step after an un-backtracked one; 1 restarts every\n"
     "iteration at eta0 (the paper)"},
    {"solver.stall_window", ValueKind::kNumber, "INT",
     "iterations in which the best stationarity must fall by the factor\n"
     "--stall-decrease, else status stalled; 0 never stops early"},
    {"solver.stall_decrease", ValueKind::kNumber, "NUMBER", "factor in (0, 1) of the stall test"},
    {"solver.stall_damping", ValueKind::kNumber, "INT",
     "stalls met by raising a persistent damping of every LQ step (d = 0.1, 1,\n"
     "10, ...) instead of ending the solve; 0: the first stall ends it"},
    {"solver.saddle_escapes", ValueKind::kNumber, "INT",
     "restarts of a solve that stops at a saddle or first stalls, each from a unilateral\n"
     "deviation the certificate finds there (docs/algorithm.md); 0: a saddle ends it"},
    {"solver.max_iterations", ValueKind::kNumber, "INT", "maximum number of iterations"},
    {"solver.max_backtracks", ValueKind::kNumber, "INT", "maximum backtracks of one line search"},
    {"solver.step_decay", ValueKind::kNumber, "NUMBER",
     "factor in (0, 1) by which a backtrack shrinks the step"},
    {"solver.control_regularization", ValueKind::kNumber, "NUMBER",
     ">= 0, added to each player's own input Hessian R_ii in the LQ step until the\n"
     "solve first converges, then dropped (docs/algorithm.md, polishing)"},
    {"solver.adaptive_damping", ValueKind::kSwitch, "",
     "retry a singular LQ step with Levenberg-Marquardt damping instead of\n"
     "ending the solve (docs/algorithm.md)"},
    {"solver.convexify_steps", ValueKind::kSwitch, "",
     "retry an LQ step that is nonconvex for a player (no minimum of its stage\n"
     "problem) up the damping ladder until it is convex (docs/algorithm.md)"},
    {"solver.damp_overlong_steps", ValueKind::kSwitch, "",
     "damp the LQ steps after one cut twice by the trust region that set no new\n"
     "best stationarity; undamp after full steps (docs/algorithm.md)"},
    {"solver.max_time_s", ValueKind::kNumber, "SECONDS",
     "wall-clock budget; when it runs out the solve ends with status\n"
     "time_limit and returns the iterate closest to stationarity"},
};

std::string FlagName(const std::string& path) {
  std::string flag = "--" + path.substr(path.rfind('.') + 1);
  std::replace(flag.begin(), flag.end(), '_', '-');
  return flag;
}

// The whole text as a number (strtod's syntax), or nullopt.
std::optional<double> ReadNumber(const std::string& text) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size()) return std::nullopt;
  return value;
}

// A check of a flag's value, worded as the loader words the file's ("must be …, got …").
CLI::Validator NumberCheck(bool positive) {
  return CLI::Validator(
      [positive](std::string& text) -> std::string {
        const std::optional<double> value = ReadNumber(text);
        if (value && (!positive || *value > 0.0)) return "";
        return std::string(positive ? "must be a positive number" : "must be a number") +
               ", got \"" + text + "\"";
      },
      positive ? "POSITIVE" : "");
}

}  // namespace

void AddScenarioFlags(CLI::App& command, ScenarioOverrides& overrides,
                      const std::vector<std::string>& except) {
  for (const FileOption& option : kFileOptions) {
    const std::string path = option.path, flag = FlagName(path);
    const std::string key = path.substr(path.rfind('.') + 1);
    if (std::find(except.begin(), except.end(), key) != except.end()) continue;
    std::string help =
        std::string(option.help) + "\n(the file's " + path + "; default: the game's)";
    if (option.kind == ValueKind::kSwitch) {
      help += "; " + flag + "=false turns it off";
      command.add_flag_function(
          flag,
          [&overrides, path, flag](std::int64_t count) {
            overrides.push_back({path, count > 0, flag});
          },
          help);
      continue;
    }
    // The number's range, and the choice, are the loader's to check: as in the file.
    const bool number = option.kind == ValueKind::kNumber;
    CLI::Option* added = command.add_option_function<std::string>(
        flag,
        [&overrides, path, flag, number](const std::string& text) {
          if (number) {
            overrides.push_back({path, *ReadNumber(text), flag});
          } else {
            overrides.push_back({path, text, flag});
          }
        },
        help);
    if (number) added->check(NumberCheck(false));
    added->type_name(option.value);
  }
}

CLI::Validator PositiveValue() { return NumberCheck(true); }

CLI::Validator OneOf(const std::vector<std::string>& choices) {
  std::string quoted;
  for (const std::string& choice : choices)
    quoted += (quoted.empty() ? "\"" : ", \"") + choice + "\"";
  return CLI::Validator(
      [choices, quoted](std::string& text) -> std::string {
        if (std::find(choices.begin(), choices.end(), text) != choices.end()) return "";
        return "must be one of " + quoted + ", got \"" + text + "\"";
      },
      "");
}

void AddSolverFlag(CLI::App& command, std::string& solver, bool list) {
  const char* help =
      list ? "comma-separated list of solvers: baseline (iterative LQ games on the nonlinear\n"
             "dynamics), flat (in feedback-linearized coordinates, the paper's Algorithm 1)"
           : "baseline: iterative LQ games on the nonlinear dynamics; flat: in\n"
             "feedback-linearized coordinates (the paper's Algorithm 1)";
  command.add_option("--solver", solver, help)
      ->type_name(list ? "LIST" : "baseline|flat")
      ->capture_default_str();
}

SolverKind ParseSolver(const std::string& text) {
  FLINQ_THROW_UNLESS(text == "baseline" || text == "flat",
                     "--solver: must be baseline or flat, got \"" << text << "\"");
  return ParseSolverKind(text);
}

std::vector<SolverKind> ParseSolverList(const std::string& text) {
  std::vector<SolverKind> solvers;
  std::stringstream names(text);
  for (std::string name; std::getline(names, name, ',');) {
    const SolverKind kind = ParseSolver(name);
    FLINQ_THROW_UNLESS(std::find(solvers.begin(), solvers.end(), kind) == solvers.end(),
                       "--solver: names " << name << " twice in \"" << text << "\"");
    solvers.push_back(kind);
  }
  FLINQ_THROW_UNLESS(!solvers.empty(), "--solver: must name at least one solver");
  return solvers;
}

ScenarioSource LoadGame(const std::string& name_or_path, const ScenarioOverrides& overrides) {
  const ScenarioText game = ReadScenarioText(name_or_path);
  Scenario nominal = ParseScenario(game.text, game.source, overrides);
  return {OverrideScenarioText(game.text, game.source, overrides), game.source, std::move(nominal)};
}

}  // namespace flinq::cli
