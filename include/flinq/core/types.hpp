// SPDX-License-Identifier: BSD-3-Clause
// Scalar and Eigen aliases shared by every layer of flinq.
#pragma once

#include <Eigen/Core>

namespace flinq {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;
/// Read-only view of a vector or a contiguous segment; binds without copying.
using VectorCRef = Eigen::Ref<const Vector>;
/// Writable view of a vector or a contiguous segment.
using VectorRef = Eigen::Ref<Vector>;
using MatrixCRef = Eigen::Ref<const Matrix>;
using MatrixRef = Eigen::Ref<Matrix>;

constexpr double kPi = 3.14159265358979323846;

}  // namespace flinq
