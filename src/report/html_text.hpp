// SPDX-License-Identifier: BSD-3-Clause
// Text for the report's HTML: escaping, number formats, solver names.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>

namespace flinq::report_detail {

inline constexpr const char* kDash = "—";

std::string Escape(const std::string& text);
std::string Fixed(double value, int decimals);
/// Short, readable: 0.052, 1.5, 12, 0.001 (up to 4 significant digits, no trailing zeros).
std::string Short(double value);
/// Fixed(value, decimals), or a dash without a value.
std::string FixedOrDash(const std::optional<double>& value, int decimals);
/// "0.3982 ± 0.3122"; the sd of fewer than two runs is undefined and shown as a dash.
std::string MeanSd(std::optional<double> mean, std::optional<double> sd, int count = 2);
/// "η0 = 0.1, ε = 5" from whichever is given; `separator` before a tolerance.
std::string SettingsText(const std::optional<double>& eta0, const std::optional<double>& epsilon,
                         const std::optional<double>& tolerance, const char* separator);

/// The table row's class: solver-baseline, solver-flat or solver-other.
std::string SolverClass(const std::string& solver);
/// The solver's name with what it is, as HTML.
std::string SolverTitle(const std::string& solver);

/// A unique section id "game-<name>" of [A-Za-z0-9_-] (other characters replaced).
std::string SectionId(const std::string& game, std::set<std::string>& used);

/// JSON that is safe inside <script>: no "</script>" or "<!--" (\u003c inside strings).
std::string ScriptSafeJson(const nlohmann::json& data);

}  // namespace flinq::report_detail
