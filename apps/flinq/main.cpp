// SPDX-License-Identifier: BSD-3-Clause
// The flinq command-line tool. Exit codes: 0 success, 1 solver did not converge, 2 bad input.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "commands.hpp"
#include "flinq/core/check.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "flinq: Nash equilibria of N-player general-sum differential games by iterative LQ\n"
      "games, with and without feedback linearization."};
  app.set_version_flag("--version", std::string("flinq ") + FLINQ_VERSION);
  app.require_subcommand(0, 1);
  flinq::cli::AddListCommand(app);
  flinq::cli::AddSolveCommand(app);
  flinq::cli::AddSweepCommand(app);
  flinq::cli::AddReportCommand(app);
  flinq::cli::AddReproduceCommand(app);
  flinq::cli::AddMpcCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a command's own exit status
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? flinq::cli::kExitOk : flinq::cli::kExitInvalidInput;
  } catch (const flinq::InvalidArgument& e) {
    std::cerr << "error: " << e.what() << "\n";
    return flinq::cli::kExitInvalidInput;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << "\n";
    return 3;
  }
  if (app.get_subcommands().empty()) std::cout << app.help();
  return 0;
}
