// SPDX-License-Identifier: BSD-3-Clause
// A self-contained HTML page (inline CSS, JS and SVG; nothing fetched) that shows sweep
// directories as the paper's §VI figures: top-down view, (η0, ε) scatter, q histograms, times.
#pragma once

#include <string>
#include <vector>

namespace flinq {

/// Reads each sweep directory (docs/sweep_format.md) and writes one self-contained HTML page.
/// Throws InvalidArgument (flinq/core/check.hpp) naming the file and the problem when a
/// directory is incomplete or malformed, or when `output_path` cannot be written.
void WriteHtmlReport(const std::vector<std::string>& sweep_directories,
                     const std::string& output_path);

/// The same, returning the HTML text.
std::string RenderHtmlReport(const std::vector<std::string>& sweep_directories);

}  // namespace flinq
