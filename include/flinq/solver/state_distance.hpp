// SPDX-License-Identifier: BSD-3-Clause
// The difference of two states of a problem as its trust region measures it (in the spirit of
// Crocoddyl's StateAbstract::diff).
#pragma once

#include <memory>

#include "flinq/core/types.hpp"

namespace flinq {

/// Scratch of a StateDistance, created once by CreateData() and reused.
struct StateDistanceData {
  virtual ~StateDistanceData() = default;
};

/// a ⊖ b of two states of a problem, entry by entry, in the coordinates its trust region is
/// measured in; a problem without one measures the difference of its own coordinates. The
/// flat game's (FlatStateDistance) measures x = λ(ξ), headings modulo 2π. Immutable; scratch
/// lives in the data; no allocation.
class StateDistance {
 public:
  virtual ~StateDistance() = default;

  virtual std::unique_ptr<StateDistanceData> CreateData() const {
    return std::make_unique<StateDistanceData>();
  }
  /// Writes a ⊖ b (one entry per dim of the measured state) into `difference`.
  virtual void Difference(const VectorCRef& a, const VectorCRef& b, VectorRef difference,
                          StateDistanceData& data) const = 0;
};

}  // namespace flinq
