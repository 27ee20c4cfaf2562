// SPDX-License-Identifier: BSD-3-Clause
// A self-contained HTML page (inline CSS, JS and SVG; nothing fetched) that shows sweep
// directories as the paper's §VI figures (top-down view, (η0, ε) scatter, q histograms,
// times) and result files of `flinq solve -o` (trajectories over time, convergence).
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

namespace flinq {

struct ReportPolyline {
  std::string name;
  std::vector<std::array<double, 2>> points;
};

/// The road of a solved game: carried by result files, looked up for the other inputs.
struct SceneGeometry {
  std::vector<ReportPolyline> polylines;
  std::vector<std::string> lanes;  ///< each player's lane ("" if none), in the game's order
  std::string description;
  std::string unavailable;  ///< why there is no geometry ("" when there is)
};

/// The geometry of the game a result file names: its "scenario" and "source" fields.
using GeometryLookup =
    std::function<SceneGeometry(const std::string& scenario, const std::string& source)>;

/// Reads each input, a sweep directory (docs/sweep_format.md) or a result file of
/// `flinq solve -o`, and returns one self-contained HTML page. Results of one game share a
/// section. Throws InvalidArgument naming the file and the problem when an input is
/// incomplete or malformed.
std::string RenderHtmlReport(const std::vector<std::string>& inputs,
                             const GeometryLookup& geometry = nullptr);

/// The same, written to `output_path` (nothing is written when an input is refused).
void WriteHtmlReport(const std::vector<std::string>& inputs, const std::string& output_path,
                     const GeometryLookup& geometry = nullptr);

}  // namespace flinq
