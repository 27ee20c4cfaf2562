// SPDX-License-Identifier: BSD-3-Clause
// The flinq command-line tool. Exit codes: 0 success, 1 solver did not converge, 2 bad input.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <sstream>
#include <string>

#include "commands.hpp"
#include "flinq/core/check.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "flinq: Nash equilibria of N-player general-sum differential games by iterative LQ\n"
      "games, with and without feedback linearization."};
  app.set_version_flag("--version", std::string("flinq ") + FLINQ_VERSION);
  app.require_subcommand(0, 1);
  // Before the commands are added: each copies it. Every error starts with "error: ".
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return std::string("error: ") + e.what() + " (--help lists the options)\n";
  });
  flinq::cli::AddListCommand(app);
  flinq::cli::AddSolveCommand(app);
  flinq::cli::AddSweepCommand(app);
  flinq::cli::AddReportCommand(app);
  flinq::cli::AddReproduceCommand(app);
  flinq::cli::AddMpcCommand(app);
  flinq::cli::AddSimulateCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a command's own exit status
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? flinq::cli::kExitOk : flinq::cli::kExitInvalidInput;
  } catch (const flinq::InvalidArgument& e) {
    // One line per problem (a scenario file's are listed together), each an error.
    std::istringstream problems(e.what());
    for (std::string line; std::getline(problems, line);) std::cerr << "error: " << line << "\n";
    return flinq::cli::kExitInvalidInput;
  } catch (const std::exception& e) {
    std::cerr << "error: internal: " << e.what() << "\n";
    return 3;
  }
  if (app.get_subcommands().empty()) {
    std::cerr << app.help() << "error: no command given\n";
    return flinq::cli::kExitInvalidInput;
  }
  return flinq::cli::kExitOk;
}
