// SPDX-License-Identifier: BSD-3-Clause
// The `solver` and `flat.solver` sections of scenario files: each option checked on its own
// by IlqOptions::Validate, so that every bad option is reported with its path.
#include "solver_options.hpp"

#include <algorithm>
#include <functional>
#include <optional>
#include <string>

namespace flinq::scenario_detail {
namespace {

// A solver option read as a number of type T, with where it goes in IlqOptions.
template <typename T>
struct Option {
  const char* key;
  void (*set)(IlqOptions&, T);
};
const Option<double> kNumberOptions[] = {
    {"eta0", [](IlqOptions& o, double v) { o.initial_step = v; }},
    {"epsilon", [](IlqOptions& o, double v) { o.trust_region = v; }},
    {"tolerance", [](IlqOptions& o, double v) { o.convergence_tolerance = v; }},
    {"stationarity_tolerance", [](IlqOptions& o, double v) { o.stationarity_tolerance = v; }},
    {"step_growth", [](IlqOptions& o, double v) { o.step_growth = v; }},
    {"stall_decrease", [](IlqOptions& o, double v) { o.stall_decrease = v; }},
    {"step_decay", [](IlqOptions& o, double v) { o.step_decay = v; }},
    {"control_regularization", [](IlqOptions& o, double v) { o.control_regularization = v; }},
    {"max_time_s", [](IlqOptions& o, double v) { o.max_time_s = v; }},
};
const Option<int> kIntegerOptions[] = {
    {"max_iterations", [](IlqOptions& o, int v) { o.max_iterations = v; }},
    {"max_backtracks", [](IlqOptions& o, int v) { o.max_backtracks = v; }},
    {"stall_window", [](IlqOptions& o, int v) { o.stall_window = v; }},
    {"stall_damping", [](IlqOptions& o, int v) { o.stall_damping = v; }},
    {"saddle_escapes", [](IlqOptions& o, int v) { o.saddle_escapes = v; }},
};

// Applies one option to the defaults, so that IlqOptions::Validate names just that option
// and every bad option is reported, not only the first.
bool ValidOption(Reader& r, const std::string& path, int nx,
                 const std::function<void(IlqOptions&)>& apply) {
  IlqOptions probe;
  apply(probe);
  return ValidateSolverOptions(r, probe, path, nx);
}

// Sets each option of `list` present in `section`, read by `read` and valid on its own.
template <typename T, std::size_t N, typename ReadValue>
void ReadOptionList(Reader& r, const Json& section, const std::string& path, int nx,
                    const Option<T> (&list)[N], ReadValue read, IlqOptions& options) {
  for (const Option<T>& option : list) {
    const Json* value = r.Field(section, path, option.key, false);
    if (value == nullptr) continue;
    const std::string key_path = Join(path, option.key);
    if (const std::optional<T> number = read(*value, key_path)) {
      if (ValidOption(r, key_path, nx, [&](IlqOptions& o) { option.set(o, *number); })) {
        option.set(options, *number);
      }
    }
  }
}

}  // namespace

const Names kSolverKeys = {"eta0",
                           "epsilon",
                           "trust_region_dims",
                           "trust_region_in_x",
                           "tolerance",
                           "convergence_test",
                           "stationarity_tolerance",
                           "step_growth",
                           "stall_window",
                           "stall_decrease",
                           "stall_damping",
                           "saddle_escapes",
                           "max_iterations",
                           "max_backtracks",
                           "step_decay",
                           "control_regularization",
                           "adaptive_damping",
                           "convexify_steps",
                           "damp_overlong_steps",
                           "max_time_s"};

bool ValidateSolverOptions(Reader& r, const IlqOptions& options, const std::string& path, int nx) {
  try {
    options.Validate(std::max(nx, 1));
    return true;
  } catch (const InvalidArgument& e) {
    r.Fail(path, e.what());
    return false;
  }
}

IlqOptions ReadSolverOptions(Reader& r, const Json* section, const std::string& path,
                             IlqOptions options, bool flat,
                             const std::vector<PlayerSpec>& players) {
  int nx = 0;
  for (const PlayerSpec& player : players) {
    if (player.model) nx += static_cast<int>(player.model->states.size());
  }
  if (section == nullptr || !r.Object(*section, path)) return options;
  r.CheckKeys(*section, path, kSolverKeys);
  ReadOptionList(
      r, *section, path, nx, kNumberOptions,
      [&](const Json& v, const std::string& at) { return r.Number(v, at); }, options);
  ReadOptionList(
      r, *section, path, nx, kIntegerOptions,
      [&](const Json& v, const std::string& at) { return r.Integer(v, at); }, options);
  if (const Json* value = r.Field(*section, path, "trust_region_dims", false)) {
    const auto dims = r.Choice(*value, Join(path, "trust_region_dims"), {"all", "positions"});
    if (dims) options.trust_region_dims.clear();
    if (dims == "positions") {
      for (const PlayerSpec& player : players) {
        if (!player.model) continue;
        // Positions in x; a flat model's ξ has them at the same entries (FlatModel).
        const std::optional<PositionDims> position = player.position(false);
        if (!position) {
          r.Fail(Join(path, "trust_region_dims"),
                 "\"positions\" needs every player's px, py, but " + Quote(player.name) + " (" +
                     player.path + ") is " + WithArticle(player.model_name) +
                     ", which has none (use \"all\")");
          break;
        }
        options.trust_region_dims.push_back(position->x);
        options.trust_region_dims.push_back(position->y);
      }
    }
  }
  if (const Json* value = r.Field(*section, path, "convergence_test", false)) {
    const auto test = r.Choice(*value, Join(path, "convergence_test"),
                               {"stationarity", "trajectory_change"});
    if (test) {
      options.convergence_test = *test == "stationarity" ? ConvergenceTest::kStationarity
                                                         : ConvergenceTest::kTrajectoryChange;
    }
  }
  options.adaptive_damping =
      r.OptionalBool(*section, path, "adaptive_damping", options.adaptive_damping);
  options.convexify_steps =
      r.OptionalBool(*section, path, "convexify_steps", options.convexify_steps);
  options.damp_overlong_steps =
      r.OptionalBool(*section, path, "damp_overlong_steps", options.damp_overlong_steps);
  if (section->contains("trust_region_in_x")) {
    if (flat) {
      options.trust_region_in_nonlinear_state =
          r.OptionalBool(*section, path, "trust_region_in_x", false);
    } else {
      r.Fail(Join(path, "trust_region_in_x"),
             "only valid under flat.solver (it concerns the flat solver only)");
    }
  }
  return options;
}

}  // namespace flinq::scenario_detail
