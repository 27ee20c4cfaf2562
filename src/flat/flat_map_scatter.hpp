// SPDX-License-Identifier: BSD-3-Clause
// What FlatCar6D and FlatUnicycle4D share: both have ξ = (p_x, p_y, v_x, v_y, …), a λ that is
// the identity on the positions, and a θ = atan2(v_y, v_x) that breaks down at low speed.
// Private to src/models (not installed).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <iomanip>
#include <sstream>
#include <string>

#include "flat_dual.hpp"
#include "flinq/core/check.hpp"
#include "flinq/core/jet.hpp"
#include "flinq/core/types.hpp"
#include "flinq/flat/flat_model.hpp"

namespace flinq::flat_model_internal {

// (v_x, v_y) in ξ, which lists the positions first, then their derivatives.
constexpr int kVx = 2, kVy = 3;

/// Throws unless xi has n entries, z has k and `out` is sized as CreateMapDerivatives() sizes it.
inline void CheckMapDerivativesArguments(const char* model, const VectorCRef& xi,
                                         const VectorCRef& z, const FlatMapDerivatives& out, int n,
                                         int k) {
  FLINQ_THROW_UNLESS(xi.size() == n && z.size() == k && out.HasShape(n, k),
                     model << "::MapDerivatives: xi must have " << n << " entries, z " << k
                           << ", and out must come from CreateMapDerivatives()");
}

/// IsSingular of these models: an entry of ξ (called names[i]) is not finite, or the speed
/// ‖(v_x, v_y)‖ is below min_speed, where θ and M⁻¹ are undefined or ill-conditioned.
template <std::size_t N>
bool SpeedIsSingular(const VectorCRef& xi, const std::array<const char*, N>& names,
                     double min_speed, std::string* reason) {
  for (int i = 0; i < static_cast<int>(N); ++i) {
    if (std::isfinite(xi(i))) continue;
    if (reason != nullptr) {
      std::ostringstream message;
      message << names[i] << " is " << xi(i)
              << (i == kVx || i == kVy ? ", so the speed is undefined"
                                       : ": the flat state is not finite");
      *reason = message.str();
    }
    return true;
  }
  const double speed = std::hypot(xi(kVx), xi(kVy));
  if (speed >= min_speed) return false;
  if (reason != nullptr) {
    // As many digits as it takes for the speed not to print as the threshold it is below.
    const auto text = [](double value, int digits) {
      std::ostringstream out;
      out << std::setprecision(digits) << value;
      return out.str();
    };
    int digits = 6;
    while (digits < 17 && text(speed, digits) == text(min_speed, digits)) ++digits;
    std::ostringstream message;
    message << "speed " << text(speed, digits) << " m/s is below the singularity threshold "
            << min_speed << " m/s: the feedback linearization is undefined";
    *reason = message.str();
  }
  return true;
}

/// Writes λ's positions and its identity rows: ξ_0, ξ_1 enter only x_0, x_1, linearly, so the
/// derivatives leave them out.
inline void ScatterPositions(const VectorCRef& xi, FlatMapDerivatives& out) {
  out.x.head<2>() = xi.head<2>();
  out.dx_dxi.setZero();
  out.dx_dxi(0, 0) = 1.0;
  out.dx_dxi(1, 1) = 1.0;
  out.du_dxi.setZero();
}

/// Writes λ, u and their first and second derivatives into `out` for a model with n = F + 2
/// states and K inputs: x_tail[p] is λ_{p+2} and u[q] is u_q, as jets whose variable j < F is
/// ξ_{j+2} and whose last K variables are z.
template <int F, int K>
void Scatter(const VectorCRef& xi, const std::array<Jet<F + K>, F>& x_tail,
             const std::array<Jet<F + K>, K>& u, FlatMapDerivatives& out) {
  ScatterPositions(xi, out);
  for (int p = 0; p < F; ++p) {
    out.x(p + 2) = x_tail[p].v;
    out.dx_dxi.block<1, F>(p + 2, 2) = x_tail[p].g.template head<F>().transpose();
  }
  for (int q = 0; q < K; ++q) {
    out.u(q) = u[q].v;
    out.du_dxi.block<1, F>(q, 2) = u[q].g.template head<F>().transpose();
    out.du_dz.row(q) = u[q].g.template tail<K>().transpose();
  }
  out.d2x_dxi2[0].setZero();
  out.d2x_dxi2[1].setZero();
  for (int p = 0; p < F; ++p) {
    out.d2x_dxi2[p + 2].setZero();
    out.d2x_dxi2[p + 2].bottomRightCorner<F, F>() = x_tail[p].h.template topLeftCorner<F, F>();
  }
  for (int q = 0; q < K; ++q) {
    out.d2u_dxi2[q].setZero();
    out.d2u_dxi2[q].bottomRightCorner<F, F>() = u[q].h.template topLeftCorner<F, F>();
    out.d2u_dzdxi[q].setZero();
    out.d2u_dzdxi[q].rightCols<F>() = u[q].h.template bottomLeftCorner<K, F>();
  }
}

/// The first-order members only (x, u, ∂λ/∂ξ, ∂u/∂ξ), from duals in ξ's F nonlinear entries,
/// and ∂u/∂z given as values.
template <int F, int K>
void ScatterJacobians(const VectorCRef& xi, const std::array<Dual<F>, F>& x_tail,
                      const std::array<Dual<F>, K>& u, const Eigen::Matrix<double, K, K>& du_dz,
                      FlatMapDerivatives& out) {
  ScatterPositions(xi, out);
  for (int p = 0; p < F; ++p) {
    out.x(p + 2) = x_tail[p].v;
    out.dx_dxi.block<1, F>(p + 2, 2) = x_tail[p].g.transpose();
  }
  for (int q = 0; q < K; ++q) {
    out.u(q) = u[q].v;
    out.du_dxi.block<1, F>(q, 2) = u[q].g.transpose();
  }
  out.du_dz = du_dz;
}

}  // namespace flinq::flat_model_internal
