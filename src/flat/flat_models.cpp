// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/flat/flat_models.hpp"

#include <string>

#include "flinq/core/check.hpp"
#include "flinq/flat/flat_car_6d.hpp"
#include "flinq/flat/flat_unicycle_4d.hpp"

namespace flinq {
namespace {

double Parameter(const FlatCounterpart& counterpart, const std::string& name, int player) {
  const auto it = counterpart.parameters.find(name);
  FLINQ_THROW_UNLESS(it != counterpart.parameters.end(),
                     "player " << player << ": " << counterpart.model << " needs the parameter "
                               << name << ", which the model does not declare");
  return it->second;
}

/// The flat models by name, each built from its declared parameters.
struct FlatModelKind {
  const char* name;
  std::shared_ptr<const FlatModel> (*make)(const FlatCounterpart& counterpart, int player);
};

constexpr FlatModelKind kFlatModelKinds[] = {
    {"FlatUnicycle4D",
     [](const FlatCounterpart& /*counterpart*/, int /*player*/)
         -> std::shared_ptr<const FlatModel> { return std::make_shared<FlatUnicycle4D>(); }},
    {"FlatCar6D",
     [](const FlatCounterpart& counterpart, int player) -> std::shared_ptr<const FlatModel> {
       return std::make_shared<FlatCar6D>(Parameter(counterpart, "inter_axle_length", player));
     }},
};

}  // namespace

std::shared_ptr<const FlatModel> MakeFlatModel(const ControlAffineDynamics& dynamics, int player) {
  const std::optional<FlatCounterpart> counterpart = dynamics.flat_counterpart();
  FLINQ_THROW_UNLESS(counterpart, "player " << player << ": model " << dynamics.name()
                                            << " has no feedback linearization in flinq (flat "
                                               "models exist for Unicycle4D and Car6D)");
  for (const FlatModelKind& kind : kFlatModelKinds) {
    if (counterpart->model == kind.name) return kind.make(*counterpart, player);
  }
  FLINQ_THROW_UNLESS(false, "player " << player << ": model " << dynamics.name()
                                      << " names the flat model " << counterpart->model
                                      << ", which flinq does not have");
  return nullptr;
}

}  // namespace flinq
