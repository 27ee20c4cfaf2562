// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/models/control_affine_dynamics.hpp"

#include "flinq/core/check.hpp"

namespace flinq {

ControlAffineDynamics::ControlAffineDynamics(int state_dim, int input_dim)
    : state_dim_(state_dim), input_dim_(input_dim) {
  FLINQ_THROW_UNLESS(state_dim > 0, "state dimension must be positive, got " << state_dim);
  FLINQ_THROW_UNLESS(input_dim > 0, "input dimension must be positive, got " << input_dim);
}

void ControlAffineDynamics::EvaluateAndLinearize(const VectorCRef& x, const VectorCRef& u,
                                                 VectorRef xdot, MatrixRef fx, MatrixRef fu) const {
  Evaluate(x, u, xdot);
  Linearize(x, u, fx, fu);
}

bool ControlAffineDynamics::MultiplyStateJacobian(const double* /*fx*/, const double* /*m*/,
                                                  int /*cols*/, double* /*out*/) const {
  return false;
}

}  // namespace flinq
