// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/models/discrete_dynamics.hpp"

#include <cmath>
#include <sstream>
#include <string>
#include <utility>

#include "flinq/core/check.hpp"

namespace flinq {

DiscreteDynamics::DiscreteDynamics(GameDims dims, double dt) : dims_(std::move(dims)), dt_(dt) {
  FLINQ_THROW_UNLESS(dims_.num_players() > 0, "discrete dynamics need at least one player");
  FLINQ_THROW_UNLESS(std::isfinite(dt) && dt > 0.0, "dt must be positive and finite, got " << dt);
}

bool DiscreteDynamics::IsAdmissible(const VectorCRef& x, std::string* reason) const {
  if (x.allFinite()) return true;
  if (reason != nullptr) {
    int index = 0;
    while (index < x.size() && std::isfinite(x(index))) ++index;
    // Name the owning player when x has the joint layout; the index alone otherwise.
    int player = -1;
    if (x.size() == dims_.nx()) {
      for (int i = 0; i < dims_.num_players(); ++i) {
        if (index >= dims_.state_offset(i)) player = i;
      }
    }
    std::ostringstream message;
    if (player >= 0) {
      message << "player " << player << ": state entry " << index - dims_.state_offset(player)
              << " is not finite";
    } else {
      message << "state entry " << index << " is not finite";
    }
    *reason = message.str();
  }
  return false;
}

std::vector<PositionDims> PlayerPositions(const DiscreteDynamics& dynamics) {
  std::vector<PositionDims> positions;
  for (int i = 0; i < dynamics.dims().num_players(); ++i) {
    if (const std::optional<PositionDims> position = dynamics.position(i)) {
      positions.push_back(*position);
    }
  }
  return positions;
}

}  // namespace flinq
