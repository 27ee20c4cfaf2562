// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/models/flat_model.hpp"

namespace flinq {

FlatMapDerivatives FlatModel::CreateMapDerivatives() const {
  const int n = state_dim(), k = input_dim();
  FlatMapDerivatives out;
  out.x = Vector::Zero(n);
  out.u = Vector::Zero(k);
  out.dx_dxi = Matrix::Zero(n, n);
  out.d2x_dxi2.assign(n, Matrix::Zero(n, n));
  out.du_dxi = Matrix::Zero(k, n);
  out.du_dz = Matrix::Zero(k, k);
  out.d2u_dxi2.assign(k, Matrix::Zero(n, n));
  out.d2u_dzdxi.assign(k, Matrix::Zero(k, n));
  return out;
}

}  // namespace flinq
