// SPDX-License-Identifier: BSD-3-Clause
// `flinq report INPUT... -o FILE`: sweep directories and result files in one HTML page. Files
// that do not carry their road (sweeps, closed loops, older results) get it from the scenario.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "flinq/report/html_report.hpp"
#include "flinq/scenarios/bundled.hpp"

namespace flinq::cli {
namespace {

constexpr const char* kBundledPrefix = "<bundled>/";

/// The lanes of the game a result file names, from its "source": a bundled game or the
/// scenario file (as it is now; when it no longer matches the result, no lanes).
SceneGeometry LookUpGeometry(const std::string& scenario_name, const std::string& source) {
  SceneGeometry geometry;
  const bool bundled = source.rfind(kBundledPrefix, 0) == 0;
  std::error_code error;
  if (!bundled && !std::filesystem::is_regular_file(source, error)) {
    geometry.unavailable = "the scenario file \"" + source + "\" named by the result is not found";
    return geometry;
  }
  try {
    const Scenario scenario = bundled
                                  ? LoadScenario(source.substr(std::string(kBundledPrefix).size()))
                                  : LoadScenarioFile(source);
    if (scenario.name != scenario_name) {
      geometry.unavailable =
          source + " is now the game \"" + scenario.name + "\", not \"" + scenario_name + "\"";
      return geometry;
    }
    for (const auto& [name, polyline] : scenario.polylines) {
      ReportPolyline line{name, {}};
      for (const Point2& p : polyline->vertices()) line.points.push_back({p.x(), p.y()});
      geometry.polylines.push_back(std::move(line));
    }
    for (const ScenarioPlayer& player : scenario.players) geometry.lanes.push_back(player.lane);
    geometry.description = scenario.description;
  } catch (const InvalidArgument& e) {
    geometry.unavailable = source + " no longer loads: " + e.what();
  }
  return geometry;
}

}  // namespace

void AddReportCommand(CLI::App& app) {
  auto args = std::make_shared<std::pair<std::vector<std::string>, std::string>>();
  args->second = "report.html";
  CLI::App* report = app.add_subcommand(
      "report",
      "Write one self-contained HTML page from sweep directories (flinq sweep -o DIR) and\n"
      "result files (flinq solve -o FILE); results of one game are overlaid.");
  report->add_option("inputs", args->first, "sweep directories and result files")->required();
  report->add_option("-o,--output", args->second, "the HTML file")->capture_default_str();
  report->callback([args] {
    WriteHtmlReport(args->first, args->second, LookUpGeometry);
    std::printf("wrote %s\n", args->second.c_str());
  });
}

}  // namespace flinq::cli
