// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/flat/flat_model.hpp"

namespace flinq {
namespace {

bool MatrixHasShape(const Matrix& m, int rows, int cols) {
  return m.rows() == rows && m.cols() == cols;
}

}  // namespace

bool FlatMapDerivatives::HasShape(int n, int k) const {
  if (x.size() != n || u.size() != k || !MatrixHasShape(dx_dxi, n, n) ||
      !MatrixHasShape(du_dxi, k, n) || !MatrixHasShape(du_dz, k, k) ||
      static_cast<int>(d2x_dxi2.size()) != n || static_cast<int>(d2u_dxi2.size()) != k ||
      static_cast<int>(d2u_dzdxi.size()) != k) {
    return false;
  }
  for (const Matrix& m : d2x_dxi2) {
    if (!MatrixHasShape(m, n, n)) return false;
  }
  for (int q = 0; q < k; ++q) {
    if (!MatrixHasShape(d2u_dxi2[q], n, n) || !MatrixHasShape(d2u_dzdxi[q], k, n)) return false;
  }
  return true;
}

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

void FlatModel::FlatInput(const VectorCRef& x, const VectorCRef& u, VectorRef z) const {
  // Fixed capacity keeps this allocation-free; flat models have at most 4 inputs.
  const int k = input_dim();
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 4, 4> M(k, k);
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 4, 1> m(k);
  Decoupling(x, M, m);
  z.noalias() = M * u;
  z += m;
}

}  // namespace flinq
