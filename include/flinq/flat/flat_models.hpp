// SPDX-License-Identifier: BSD-3-Clause
// A model's flat counterpart, built from what the model declares (its FlatCounterpart).
#pragma once

#include <memory>

#include "flinq/flat/flat_model.hpp"
#include "flinq/models/control_affine_dynamics.hpp"

namespace flinq {

/// The flat model that `dynamics` names as its counterpart (FlatUnicycle4D for Unicycle4D,
/// FlatCar6D with the same inter-axle length for Car6D), at its default min_speed. Throws
/// InvalidArgument, naming `player` and the model, for dynamics without one, or whose
/// counterpart flinq does not have or lacks a parameter.
std::shared_ptr<const FlatModel> MakeFlatModel(const ControlAffineDynamics& dynamics, int player);

}  // namespace flinq
