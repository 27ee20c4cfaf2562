// SPDX-License-Identifier: BSD-3-Clause
// Second-order forward-mode jets: primitives against analytic derivatives, compositions against
// central finite differences of values and of the jets' own gradients.
#include "flinq/core/jet.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <ostream>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "support/alloc_counter.hpp"
#include "support/finite_difference.hpp"
#include "support/random.hpp"

namespace flinq {
namespace {

using testing::NumericalGradient;
using testing::NumericalJacobian;
using testing::RelativeError;
using testing::UniformVector;

constexpr int kNumPoints = 25;
constexpr double kExactTol = 1e-14;
constexpr double kAnalyticTol = 1e-12;
constexpr double kFiniteDifferenceTol = 1e-7;

using Jet1 = Jet<1>;
using Jet2 = Jet<2>;
using Jet3 = Jet<3>;

// The double counterpart of flinq::square, so the generic expressions below run on doubles.
double square(double x) { return x * x; }

TEST(Jet, VariableAndConstantAreSeeded) {
  const Jet3 x = Jet3::Variable(1.5, 1);
  EXPECT_EQ(x.v, 1.5);
  EXPECT_EQ(x.g, Eigen::Vector3d(0.0, 1.0, 0.0));
  EXPECT_TRUE(x.h.isZero(0.0));
  const Jet3 c = Jet3::Constant(-2.0);
  EXPECT_EQ(c.v, -2.0);
  EXPECT_TRUE(c.g.isZero(0.0));
  EXPECT_TRUE(c.h.isZero(0.0));
}

struct UnaryCase {
  std::string name;
  std::function<Jet1(const Jet1&)> jet;
  std::function<double(double)> f, df, d2f;
  double lo, hi;
};

std::vector<UnaryCase> UnaryCases() {
  return {
      {"sin", [](const Jet1& a) { return sin(a); }, [](double x) { return std::sin(x); },
       [](double x) { return std::cos(x); }, [](double x) { return -std::sin(x); }, -4.0, 4.0},
      {"cos", [](const Jet1& a) { return cos(a); }, [](double x) { return std::cos(x); },
       [](double x) { return -std::sin(x); }, [](double x) { return -std::cos(x); }, -4.0, 4.0},
      {"atan", [](const Jet1& a) { return atan(a); }, [](double x) { return std::atan(x); },
       [](double x) { return 1.0 / (1.0 + x * x); },
       [](double x) { return -2.0 * x / ((1.0 + x * x) * (1.0 + x * x)); }, -3.0, 3.0},
      {"sqrt", [](const Jet1& a) { return sqrt(a); }, [](double x) { return std::sqrt(x); },
       [](double x) { return 0.5 / std::sqrt(x); },
       [](double x) { return -0.25 * std::pow(x, -1.5); }, 0.1, 5.0},
      {"square", [](const Jet1& a) { return square(a); }, [](double x) { return x * x; },
       [](double x) { return 2.0 * x; }, [](double) { return 2.0; }, -3.0, 3.0},
      {"inverse", [](const Jet1& a) { return inverse(a); }, [](double x) { return 1.0 / x; },
       [](double x) { return -1.0 / (x * x); }, [](double x) { return 2.0 / (x * x * x); }, 0.3,
       3.0},
      {"double_over_jet", [](const Jet1& a) { return 2.0 / a; }, [](double x) { return 2.0 / x; },
       [](double x) { return -2.0 / (x * x); }, [](double x) { return 4.0 / (x * x * x); }, -3.0,
       -0.3},
      {"unary_minus", [](const Jet1& a) { return -a; }, [](double x) { return -x; },
       [](double) { return -1.0; }, [](double) { return 0.0; }, -3.0, 3.0},
  };
}

TEST(Jet, UnaryPrimitivesMatchAnalyticDerivatives) {
  std::mt19937 rng(11);
  for (const UnaryCase& c : UnaryCases()) {
    std::uniform_real_distribution<double> dist(c.lo, c.hi);
    for (int p = 0; p < kNumPoints; ++p) {
      const double x = dist(rng);
      const Jet1 y = c.jet(Jet1::Variable(x, 0));
      EXPECT_NEAR(y.v, c.f(x), kAnalyticTol) << c.name << " at " << x;
      EXPECT_NEAR(y.g(0), c.df(x), kAnalyticTol * std::max(1.0, std::abs(c.df(x))))
          << c.name << " at " << x;
      EXPECT_NEAR(y.h(0, 0), c.d2f(x), kAnalyticTol * std::max(1.0, std::abs(c.d2f(x))))
          << c.name << " at " << x;
    }
  }
}

TEST(Jet, BinaryPrimitivesMatchAnalyticDerivatives) {
  std::mt19937 rng(12);
  for (int p = 0; p < kNumPoints; ++p) {
    const Vector x = UniformVector(rng, 2, -3.0, 3.0);
    const double a = x(0), b = std::abs(x(1)) + 0.2;
    const Jet2 ja = Jet2::Variable(a, 0), jb = Jet2::Variable(b, 1);

    const Jet2 product = ja * jb;
    EXPECT_NEAR(product.v, a * b, kAnalyticTol);
    EXPECT_LT(RelativeError(product.g, Eigen::Vector2d(b, a)), kAnalyticTol);
    EXPECT_LT(RelativeError(product.h, (Eigen::Matrix2d() << 0, 1, 1, 0).finished()), kAnalyticTol);

    const Jet2 quotient = ja / jb;
    const double b2 = b * b, b3 = b2 * b;
    EXPECT_NEAR(quotient.v, a / b, kAnalyticTol);
    EXPECT_LT(RelativeError(quotient.g, Eigen::Vector2d(1.0 / b, -a / b2)), kAnalyticTol);
    EXPECT_LT(
        RelativeError(quotient.h,
                      (Eigen::Matrix2d() << 0, -1.0 / b2, -1.0 / b2, 2.0 * a / b3).finished()),
        kAnalyticTol);

    // atan2(y, x) with y = a, x = x(1) of either sign: every quadrant.
    const double xs = x(1), r2 = a * a + xs * xs;
    const Jet2 angle = atan2(ja, Jet2::Variable(xs, 1));
    EXPECT_NEAR(angle.v, std::atan2(a, xs), kAnalyticTol);
    EXPECT_LT(RelativeError(angle.g, Eigen::Vector2d(xs / r2, -a / r2)), kAnalyticTol);
    Eigen::Matrix2d atan2_hessian;
    atan2_hessian << -2.0 * a * xs, a * a - xs * xs, a * a - xs * xs, 2.0 * a * xs;
    EXPECT_LT(RelativeError(angle.h, atan2_hessian / (r2 * r2)), kAnalyticTol);
  }
}

TEST(Jet, MixedDoubleOperandsEqualConstantJets) {
  std::mt19937 rng(13);
  const Vector x = UniformVector(rng, 3, 0.5, 2.0);
  // A jet with a nonzero Hessian, so that every term of the mixed rules is exercised.
  const Jet3 a = sin(Jet3::Variable(x(0), 0) * Jet3::Variable(x(1), 1)) + Jet3::Variable(x(2), 2);
  const double d = 2.5;
  const Jet3 c = Jet3::Constant(d);
  const auto expect_equal = [](const Jet3& lhs, const Jet3& rhs, const char* op) {
    EXPECT_NEAR(lhs.v, rhs.v, kExactTol) << op;
    EXPECT_LT(RelativeError(lhs.g, rhs.g), kExactTol) << op;
    EXPECT_LT(RelativeError(lhs.h, rhs.h), kExactTol) << op;
  };
  expect_equal(a + d, a + c, "jet + double");
  expect_equal(d + a, c + a, "double + jet");
  expect_equal(a - d, a - c, "jet - double");
  expect_equal(d - a, c - a, "double - jet");
  expect_equal(a * d, a * c, "jet * double");
  expect_equal(d * a, c * a, "double * jet");
  expect_equal(a / d, a / c, "jet / double");
  expect_equal(d / a, c / a, "double / jet");
  expect_equal(-a, c * 0.0 - a, "unary minus");
}

TEST(Jet, CompoundAssignmentsEqualBinaryOperators) {
  const Jet2 a = cos(Jet2::Variable(0.3, 0)) * Jet2::Variable(1.7, 1);
  const Jet2 b = atan(Jet2::Variable(0.3, 0) - Jet2::Variable(1.7, 1)) + 2.0;
  const auto expect_equal = [](const Jet2& lhs, const Jet2& rhs, const char* op) {
    EXPECT_EQ(lhs.v, rhs.v) << op;
    EXPECT_EQ(lhs.g, rhs.g) << op;
    EXPECT_EQ(lhs.h, rhs.h) << op;
  };
  Jet2 r = a;
  expect_equal(r += b, a + b, "+=");
  r = a;
  expect_equal(r -= b, a - b, "-=");
  r = a;
  expect_equal(r *= b, a * b, "*=");
  r = a;
  expect_equal(r /= b, a / b, "/=");
  r = a;
  expect_equal(r += 1.5, a + 1.5, "+= double");
  r = a;
  expect_equal(r -= 1.5, a - 1.5, "-= double");
  r = a;
  expect_equal(r *= 1.5, a * 1.5, "*= double");
  r = a;
  expect_equal(r /= 1.5, a / 1.5, "/= double");
}

// A function of three variables written once, evaluated with doubles and with Jet<3>.
struct Composition {
  std::string name;
  std::function<double(const Vector&)> value;
  std::function<Jet3(const Vector&)> jet;
};

// Names the case in failure messages instead of dumping its bytes.
void PrintTo(const Composition& c, std::ostream* os) { *os << c.name; }

template <typename F>
Composition MakeComposition(std::string name, F f) {
  return {std::move(name), [f](const Vector& x) { return f(x(0), x(1), x(2)); },
          [f](const Vector& x) {
            return f(Jet3::Variable(x(0), 0), Jet3::Variable(x(1), 1), Jet3::Variable(x(2), 2));
          }};
}

// Domain: x0 in [0.5, 2], x1 and x2 in [-2, 2].
std::vector<Composition> Compositions() {
  return {
      MakeComposition("sums_with_constants",
                      [](const auto& x0, const auto& x1, const auto& x2) {
                        return (3.0 + x0) * (2.0 - x2) - -x1 * (x1 - 0.5) + x2 * 1.5 +
                               (x0 + x1 + 0.25) * (x0 - x2);
                      }),
      MakeComposition("products",
                      [](const auto& x0, const auto& x1, const auto& x2) {
                        return x0 * x1 * x2 * (x0 + x2) * 0.5 - x1 * x1 * x2 * x0;
                      }),
      MakeComposition("quotients",
                      [](const auto& x0, const auto& x1, const auto& x2) {
                        return (x1 * x2 + 1.0) / (x0 * x0 + 0.5) + 3.0 / x0 - x2 / 4.0 +
                               (x1 / x0) / x0;
                      }),
      MakeComposition("sin",
                      [](const auto& x0, const auto& x1, const auto& x2) {
                        using std::sin;
                        return sin(x0 * x1 + x2) * x2;
                      }),
      MakeComposition("cos",
                      [](const auto& x0, const auto& x1, const auto& x2) {
                        using std::cos;
                        return cos(x1 - x0 * x2) * x1;
                      }),
      MakeComposition("atan",
                      [](const auto& x0, const auto& x1, const auto& x2) {
                        using std::atan;
                        return atan(x0 * x1 - x2 * x2);
                      }),
      MakeComposition("atan2_all_quadrants",
                      [](const auto& x0, const auto& x1, const auto& x2) {
                        using std::atan2;
                        return atan2(x1 + 0.5 * x2 * x0, x2 - 0.3 * x0);
                      }),
      MakeComposition("sqrt",
                      [](const auto& x0, const auto& x1, const auto& x2) {
                        using std::sqrt;
                        return sqrt(x0 * x0 + x1 * x1 * x2 * x2 + 0.1);
                      }),
      MakeComposition("square",
                      [](const auto& x0, const auto& x1, const auto& x2) {
                        using std::sin;
                        return square(x1 - x2 * x0) + square(sin(x2));
                      }),
      MakeComposition("deep",
                      [](const auto& x0, const auto& x1, const auto& x2) {
                        using std::atan;
                        using std::atan2;
                        using std::cos;
                        using std::sin;
                        using std::sqrt;
                        return atan2(sin(x0 * x2), cos(x1) + 1.5) * sqrt(square(x1) + x0) /
                               (1.0 + square(atan(x2 - x1)));
                      }),
  };
}

class JetCompositionTest : public ::testing::TestWithParam<Composition> {};

TEST_P(JetCompositionTest, MatchesFiniteDifferences) {
  const Composition& c = GetParam();
  std::mt19937 rng(20240612);
  for (int p = 0; p < kNumPoints; ++p) {
    Vector x = UniformVector(rng, 3, -2.0, 2.0);
    x(0) = 1.25 + 0.375 * x(0);  // the first variable stays in [0.5, 2]
    const Jet3 y = c.jet(x);
    const double value = c.value(x);
    EXPECT_NEAR(y.v, value, kExactTol * std::max(1.0, std::abs(value))) << "point " << p;
    EXPECT_LT(RelativeError(y.g, NumericalGradient(c.value, x)), kFiniteDifferenceTol)
        << "point " << p;
    const auto gradient = [&c](const Vector& xs) -> Vector { return c.jet(xs).g; };
    EXPECT_LT(RelativeError(y.h, NumericalJacobian(gradient, x)), kFiniteDifferenceTol)
        << "point " << p;
    EXPECT_LT(RelativeError(y.h, y.h.transpose()), kExactTol) << "point " << p;
  }
}

std::string CompositionName(const ::testing::TestParamInfo<Composition>& param_info) {
  return param_info.param.name;
}

INSTANTIATE_TEST_SUITE_P(Compositions, JetCompositionTest, ::testing::ValuesIn(Compositions()),
                         CompositionName);

TEST(Jet, DoesNotAllocate) {
  if (!testing::AllocationCountingEnabled()) GTEST_SKIP() << "allocation counting unavailable";
  using Jet6 = Jet<6>;
  std::array<Jet6, 6> x;
  for (int i = 0; i < 6; ++i) x[i] = Jet6::Variable(0.3 + 0.1 * i, i);
  const std::size_t before = testing::AllocationCount();
  const Jet6 y = atan2(sin(x[0] * x[1]), cos(x[2]) + 1.5) * sqrt(square(x[3]) + x[4]) /
                     (1.0 + square(atan(x[5] - x[1]))) -
                 2.0 / x[0];
  const std::size_t after = testing::AllocationCount();
  EXPECT_EQ(after, before);
  EXPECT_TRUE(std::isfinite(y.h.sum()));
}

}  // namespace
}  // namespace flinq
