// SPDX-License-Identifier: BSD-3-Clause
// The report's files under assets/report/ (style sheet, scripts, the paper's numbers), compiled
// in at build time by cmake/report_assets.cpp.in, so the page needs nothing at run time.
#pragma once

#include <string>

namespace flinq::report_detail {

/// The text of assets/report/`name`; throws InvalidArgument for an unknown name.
const std::string& ReportAsset(const std::string& name);

}  // namespace flinq::report_detail
