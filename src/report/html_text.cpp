// SPDX-License-Identifier: BSD-3-Clause
#include "html_text.hpp"

#include <cctype>
#include <cstdio>

namespace flinq::report_detail {

std::string Escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string Fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  return buffer;
}

std::string Short(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.4g", value);
  return buffer;
}

std::string FixedOrDash(const std::optional<double>& value, int decimals) {
  return value ? Fixed(*value, decimals) : std::string(kDash);
}

std::string MeanSd(std::optional<double> mean, std::optional<double> sd, int count) {
  if (!mean || count < 1) return kDash;
  return Fixed(*mean, 4) + " ± " + (sd && count >= 2 ? Fixed(*sd, 4) : std::string(kDash));
}

std::string SettingsText(const std::optional<double>& eta0, const std::optional<double>& epsilon,
                         const std::optional<double>& tolerance, const char* separator) {
  std::string settings;
  if (eta0) settings += "η0 = " + Short(*eta0);
  if (epsilon) settings += (settings.empty() ? "" : ", ") + std::string("ε = ") + Short(*epsilon);
  if (tolerance) {
    settings += (settings.empty() ? "" : separator) + std::string("tolerance ") + Short(*tolerance);
  }
  return settings;
}

std::string SolverClass(const std::string& solver) {
  if (solver == "baseline" || solver == "flat") return "solver-" + solver;
  return "solver-other";
}

std::string SolverTitle(const std::string& solver) {
  if (solver == "baseline") return "baseline <small>(nonlinear dynamics)</small>";
  if (solver == "flat") return "flat <small>(feedback linearized, ours)</small>";
  return Escape(solver);
}

std::string SectionId(const std::string& game, std::set<std::string>& used) {
  std::string id = "game-";
  for (unsigned char c : game) id += (std::isalnum(c) || c == '_' || c == '-') ? char(c) : '-';
  std::string unique = id;
  for (int n = 2; used.count(unique); ++n) unique = id + "-" + std::to_string(n);
  used.insert(unique);
  return unique;
}

std::string ScriptSafeJson(const nlohmann::json& data) {
  const std::string text = data.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    if (c == '<') {
      out += "\\u003c";
    } else if (c == '>') {
      out += "\\u003e";
    } else if (c == '&') {
      out += "\\u0026";
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace flinq::report_detail
