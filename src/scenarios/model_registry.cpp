// SPDX-License-Identifier: BSD-3-Clause
// The player models of scenario files (docs/scenarios.md, "Models").
#include <memory>
#include <optional>
#include <string>

#include "flinq/flat/flat_car_6d.hpp"
#include "flinq/flat/flat_unicycle_4d.hpp"
#include "flinq/models/car_6d.hpp"
#include "flinq/models/linear_dynamics.hpp"
#include "flinq/models/unicycle_4d.hpp"
#include "registry.hpp"

namespace flinq::scenario_detail {
namespace {

constexpr double kDefaultMinSpeed = 0.01;        // m/s, FlatUnicycle4D's and FlatCar6D's
constexpr double kDefaultInterAxleLength = 4.0;  // m, Car6D's

std::optional<ModelSpec> ReadCar6D(Reader& r, const Json& player, const std::string& path,
                                   std::optional<double> /*dt*/) {
  const std::size_t problems_before = r.num_problems();
  const double length = r.OptionalNumber(player, path, "inter_axle_length", kDefaultInterAxleLength,
                                         Bound::kPositive);
  const double min_speed =
      r.OptionalNumber(player, path, "min_speed", kDefaultMinSpeed, Bound::kPositive);
  if (r.num_problems() != problems_before) return std::nullopt;
  auto dynamics = std::make_shared<Car6D>(length);
  return ModelSpec{dynamics,
                   std::make_shared<FlatCar6D>(length, min_speed),
                   dynamics->state_names(),
                   dynamics->input_names(),
                   {"px", "py", "vx", "vy", "ax", "ay"},
                   {"zx", "zy"},
                   min_speed};
}

std::optional<ModelSpec> ReadUnicycle4D(Reader& r, const Json& player, const std::string& path,
                                        std::optional<double> /*dt*/) {
  const std::size_t problems_before = r.num_problems();
  const double min_speed =
      r.OptionalNumber(player, path, "min_speed", kDefaultMinSpeed, Bound::kPositive);
  if (r.num_problems() != problems_before) return std::nullopt;
  auto dynamics = std::make_shared<Unicycle4D>();
  return ModelSpec{dynamics,
                   std::make_shared<FlatUnicycle4D>(min_speed),
                   dynamics->state_names(),
                   dynamics->input_names(),
                   {"px", "py", "vx", "vy"},
                   {"zx", "zy"},
                   min_speed};
}

// A linear model with no flat form: the baseline solver's LQ step is exact for it.
ModelSpec LinearSpec(LinearDynamics dynamics, Names states, Names inputs) {
  return ModelSpec{std::make_shared<LinearDynamics>(std::move(dynamics)),
                   nullptr,
                   std::move(states),
                   std::move(inputs),
                   {},
                   {},
                   0.0};
}

// ẋ = A x + B u, or x_{k+1} = A x_k + B u_k with "time": "discrete" (A, B for the file's dt).
std::optional<ModelSpec> ReadLinear(Reader& r, const Json& player, const std::string& path,
                                    std::optional<double> dt) {
  const Json* a_json = r.Field(player, path, "A", true);
  const std::optional<Matrix> A =
      a_json ? r.MatrixValue(*a_json, Join(path, "A"), -1, -1) : std::nullopt;
  if (A && A->rows() != A->cols()) {
    r.Fail(Join(path, "A"), "must be square (n x n for n states), got " +
                                std::to_string(A->rows()) + " x " + std::to_string(A->cols()));
  }
  const Json* b_json = r.Field(player, path, "B", true);
  const int rows = A ? static_cast<int>(A->rows()) : -1;
  const std::optional<Matrix> B =
      b_json ? r.MatrixValue(*b_json, Join(path, "B"), rows, -1) : std::nullopt;
  const auto time =
      r.OptionalChoice(player, path, "time", {"continuous", "discrete"}, "continuous");
  if (!A || !B || !time || A->rows() != A->cols()) return std::nullopt;
  Names states, inputs;
  for (int i = 0; i < A->rows(); ++i) states.push_back("x" + std::to_string(i));
  for (int j = 0; j < B->cols(); ++j) inputs.push_back("u" + std::to_string(j));
  if (*time == "continuous") {
    return LinearSpec(LinearDynamics::Continuous(*A, *B), states, inputs);
  }
  if (!dt) return std::nullopt;  // a discrete map needs the file's dt, whose problem is reported
  return LinearSpec(LinearDynamics::Discrete(*A, *B, *dt), states, inputs);
}

// p̈ = a on a line.
std::optional<ModelSpec> ReadDoubleIntegrator(Reader& /*r*/, const Json& /*player*/,
                                              const std::string& /*path*/,
                                              std::optional<double> /*dt*/) {
  Matrix A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  return LinearSpec(LinearDynamics::Continuous(A, B), {"p", "v"}, {"a"});
}

// (p̈x, p̈y) = (ax, ay) in the plane, so position costs apply.
std::optional<ModelSpec> ReadPointMass(Reader& /*r*/, const Json& /*player*/,
                                       const std::string& /*path*/, std::optional<double> /*dt*/) {
  Matrix A = Matrix::Zero(4, 4), B = Matrix::Zero(4, 2);
  A(0, 2) = A(1, 3) = 1.0;
  B(2, 0) = B(3, 1) = 1.0;
  return LinearSpec(LinearDynamics::Continuous(A, B).WithPosition(PositionDims{0, 1}),
                    {"px", "py", "vx", "vy"}, {"ax", "ay"});
}

}  // namespace

const Names kPlayerKeys = {"name", "model", "initial_state", "costs", "flat_costs"};

// Never destroyed, as static storage must be trivially destructible.
const std::vector<ModelKind>& ModelKinds() {
  static const auto* const kinds = new std::vector<ModelKind>{
      {"Car6D", {"inter_axle_length", "min_speed"}, ReadCar6D},
      {"Unicycle4D", {"min_speed"}, ReadUnicycle4D},
      {"PointMass", {}, ReadPointMass},
      {"DoubleIntegrator", {}, ReadDoubleIntegrator},
      {"Linear", {"A", "B", "time"}, ReadLinear},
  };
  return *kinds;
}

}  // namespace flinq::scenario_detail
