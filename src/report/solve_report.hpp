// SPDX-License-Identifier: BSD-3-Clause
// Result files of `flinq solve -o` in the report: read into the page's data, grouped by game
// (several results of one game overlay), and their sections' HTML.
#pragma once

#include <optional>
#include <set>
#include <string>
#include <vector>

#include "flinq/report/html_report.hpp"
#include "json_read.hpp"

namespace flinq::report_detail {

/// One result file: the table's numbers and, in `data`, what the page's script draws
/// (positions, speeds and inputs over time, the per-iteration log).
struct ResultFile {
  std::string file, scenario, source, solver, status, message;
  std::string certificate;  ///< its certificate.status (flinq solve --certify), else empty
  int iterations{0};
  double dt{0.0};
  int horizon{0};
  std::vector<std::string> players;
  std::optional<double> time, minimum_distance, eta0, epsilon, tolerance;
  std::vector<std::optional<double>> costs;  ///< per player
  std::optional<SceneGeometry> road;  ///< the road the file carries (results since session 10)
  Json data;
};

/// The per-iteration log of `solve`'s "log" (a result file, or a sweep run that stored one) as
/// the page's data: iteration, costs[player], step, change, stationarity (null when no entry
/// has it; one series, or one per player). `where` names `solve` in messages.
Json IterationLog(const Json& solve, int players, const std::string& where);

/// Throws InvalidArgument naming the file and the JSON path of the problem, and when
/// `players` >= 0 and the file has another number of players (`source` says whose).
ResultFile ReadResult(const std::string& path, int players = -1, const char* source = "");

/// The results of one game: one section of the page.
struct SolveGroup {
  std::string name, id, source, description, geometry_note;
  double dt{0.0};
  int horizon{0};
  std::vector<std::string> players, lanes;
  std::vector<ResultFile> results;
  Json data;  ///< this section's entry of the page's data blob
};

/// Groups the results by their game (scenario and source), in the order first seen; the
/// results of one game must have the same time grid and players. `geometry` (may be empty)
/// supplies the lanes that result files do not carry.
std::vector<SolveGroup> GroupResults(std::vector<ResultFile> results,
                                     const GeometryLookup& geometry,
                                     std::set<std::string>& used_ids);

std::string SolveSection(const SolveGroup& group, int index);

}  // namespace flinq::report_detail
