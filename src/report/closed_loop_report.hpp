// SPDX-License-Identifier: BSD-3-Clause
// Closed-loop runs of `flinq mpc -o` (docs/mpc.md) in the report: read into the page's data
// (executed paths, every recorded plan, per-replan latency, iterations and status) and their
// section's HTML; assets/report/closed_loop.js draws them.
#pragma once

#include <set>
#include <string>

#include "flinq/report/html_report.hpp"
#include "json_read.hpp"

namespace flinq::report_detail {

/// The file's JSON when it is a closed-loop file ("format": "flinq-mpc-1"), else null.
Json ReadIfClosedLoop(const std::string& path);

struct ClosedLoopGroup {
  std::string file, name, id, source, description, geometry_note;
  Json summary;  ///< the file's summary, as the table shows it
  Json data;     ///< this section's entry of the page's data blob
};

/// Throws InvalidArgument naming the file and the JSON path of the problem.
ClosedLoopGroup ReadClosedLoop(const std::string& path, const Json& file,
                               const GeometryLookup& geometry, std::set<std::string>& used_ids);

std::string ClosedLoopSection(const ClosedLoopGroup& group, int index);

}  // namespace flinq::report_detail
