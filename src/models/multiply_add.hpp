// SPDX-License-Identifier: BSD-3-Clause
// One multiply-add rounded as Eigen's fixed-size products round it.
#pragma once

#include <cmath>

namespace flinq {

/// a·b + c as Eigen's packet products compute it: fused (one rounding) where the target has
/// FMA, a product then a sum without it, so that hand-written products that skip structural
/// zeros match Eigen's dense ones bit for bit.
inline double MulAdd(double a, double b, double c) {
#ifdef __FMA__
  return std::fma(a, b, c);
#else
  return a * b + c;
#endif
}

}  // namespace flinq
