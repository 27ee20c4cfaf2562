// SPDX-License-Identifier: BSD-3-Clause
#include "flinq/models/linear_dynamics.hpp"

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "flinq/core/check.hpp"

namespace flinq {
namespace {

// Validated before construction so the messages name A and B rather than a dimension.
void ValidatePair(const Matrix& A, const Matrix& B) {
  FLINQ_THROW_UNLESS(A.size() > 0, "LinearDynamics: A must be non-empty");
  FLINQ_THROW_UNLESS(A.rows() == A.cols(),
                     "LinearDynamics: A must be square, got " << A.rows() << "x" << A.cols());
  FLINQ_THROW_UNLESS(B.cols() > 0, "LinearDynamics: B must have at least one column");
  FLINQ_THROW_UNLESS(B.rows() == A.rows(), "LinearDynamics: B must have "
                                               << A.rows() << " rows to match A, got " << B.rows());
  FLINQ_THROW_UNLESS(A.allFinite(), "LinearDynamics: A has non-finite entries");
  FLINQ_THROW_UNLESS(B.allFinite(), "LinearDynamics: B has non-finite entries");
}

std::vector<std::string> IndexedNames(const char* prefix, int count) {
  std::vector<std::string> names;
  names.reserve(count);
  for (int i = 0; i < count; ++i) names.push_back(prefix + std::to_string(i));
  return names;
}

}  // namespace

LinearDynamics::LinearDynamics(Matrix A, Matrix B)
    : ControlAffineDynamics(static_cast<int>(A.rows()), static_cast<int>(B.cols())),
      A_(std::move(A)),
      B_(std::move(B)) {}

LinearDynamics LinearDynamics::Continuous(const Matrix& A, const Matrix& B) {
  ValidatePair(A, B);
  return LinearDynamics(A, B);
}

LinearDynamics LinearDynamics::Discrete(const Matrix& A, const Matrix& B, double dt) {
  ValidatePair(A, B);
  FLINQ_THROW_UNLESS(std::isfinite(dt) && dt > 0.0,
                     "LinearDynamics: dt must be positive and finite, got " << dt);
  Matrix Ac = (A - Matrix::Identity(A.rows(), A.cols())) / dt;
  Matrix Bc = B / dt;
  LinearDynamics model(std::move(Ac), std::move(Bc));
  model.Ad_ = A;
  model.Bd_ = B;
  model.discrete_dt_ = dt;
  return model;
}

LinearDynamics LinearDynamics::WithPosition(PositionDims position) const {
  const auto is_state = [this](int index) { return index >= 0 && index < state_dim(); };
  FLINQ_THROW_UNLESS(is_state(position.x) && is_state(position.y) && position.x != position.y,
                     "LinearDynamics: position must be two distinct states of "
                         << state_dim() << ", got (" << position.x << ", " << position.y << ")");
  LinearDynamics model = *this;
  model.position_ = position;
  return model;
}

std::vector<std::string> LinearDynamics::state_names() const {
  return IndexedNames("x", state_dim());
}

std::vector<std::string> LinearDynamics::input_names() const {
  return IndexedNames("u", input_dim());
}

void LinearDynamics::Drift(const VectorCRef& x, VectorRef f) const { f.noalias() = A_ * x; }

void LinearDynamics::InputMatrix(const VectorCRef& /*x*/, MatrixRef g) const { g = B_; }

void LinearDynamics::Evaluate(const VectorCRef& x, const VectorCRef& u, VectorRef xdot) const {
  xdot.noalias() = A_ * x;
  xdot.noalias() += B_ * u;
}

void LinearDynamics::Linearize(const VectorCRef& /*x*/, const VectorCRef& /*u*/, MatrixRef fx,
                               MatrixRef fu) const {
  fx = A_;
  fu = B_;
}

}  // namespace flinq
