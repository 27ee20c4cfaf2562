// SPDX-License-Identifier: BSD-3-Clause
// Interface of a single player's continuous-time control-affine model ẋ = f(x) + g(x)u.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "flinq/core/position_dims.hpp"
#include "flinq/core/types.hpp"

namespace flinq {

/// A model's feedback linearization as the model states it: which flat model, by name, with
/// which of its parameters. The flat layer builds it (MakeFlatModel), so that models need not
/// know the flat models.
struct FlatCounterpart {
  std::string model;                         ///< the flat model's name(), e.g. "FlatCar6D"
  std::map<std::string, double> parameters;  ///< by name, e.g. inter_axle_length
};

/// One player's dynamics ẋ = f(x) + g(x)u with analytic Jacobians. Immutable after
/// construction; every method writes into caller-owned storage and allocates nothing.
class ControlAffineDynamics {
 public:
  virtual ~ControlAffineDynamics() = default;

  int state_dim() const { return state_dim_; }
  int input_dim() const { return input_dim_; }
  /// Model name as used in scenario files, e.g. "Unicycle4D".
  virtual std::string name() const = 0;
  virtual std::vector<std::string> state_names() const = 0;
  virtual std::vector<std::string> input_names() const = 0;
  /// Index of the heading angle in x (compared modulo 2π), or −1 if there is none.
  virtual int heading_index() const { return -1; }
  /// Indices of the planar position (p_x, p_y) in x, or nullopt for a model without one:
  /// what distances, lanes and proximity costs read.
  virtual std::optional<PositionDims> position() const { return std::nullopt; }
  /// Its feedback linearization, or nullopt for a model that flinq cannot linearize.
  virtual std::optional<FlatCounterpart> flat_counterpart() const { return std::nullopt; }

  /// Drift f(x).
  virtual void Drift(const VectorCRef& x, VectorRef f) const = 0;
  /// Input matrix g(x), state_dim × input_dim.
  virtual void InputMatrix(const VectorCRef& x, MatrixRef g) const = 0;
  /// ẋ = f(x) + g(x)u.
  virtual void Evaluate(const VectorCRef& x, const VectorCRef& u, VectorRef xdot) const = 0;
  /// Jacobians fx = ∂ẋ/∂x and fu = ∂ẋ/∂u = g(x) at (x, u).
  virtual void Linearize(const VectorCRef& x, const VectorCRef& u, MatrixRef fx,
                         MatrixRef fu) const = 0;
  /// Evaluate and Linearize at one (x, u), the same values as the two calls, so that a model
  /// computes what they share (its trigonometry) once. The default makes the two calls.
  virtual void EvaluateAndLinearize(const VectorCRef& x, const VectorCRef& u, VectorRef xdot,
                                    MatrixRef fx, MatrixRef fu) const;
  /// out = fx·m for an fx this model's Linearize wrote and an m of `cols` columns (all three
  /// column-major with state_dim rows, out not overlapping fx or m), skipping the entries of
  /// fx that are zero by the model's structure: the RK4 stage Jacobians' products (a car's fx
  /// has 7 nonzeros of 36). The other terms are summed as a fixed-size Eigen product sums
  /// them — in column order, the first a product, each next one a multiply-add — so the
  /// values are the dense product's for finite m (a skipped 0·x can at most turn a −0 into
  /// +0). Returns false, writing nothing, for a model without such a product: the caller
  /// multiplies.
  virtual bool MultiplyStateJacobian(const double* fx, const double* m, int cols,
                                     double* out) const;

 protected:
  ControlAffineDynamics(int state_dim, int input_dim);

 private:
  int state_dim_{0}, input_dim_{0};
};

}  // namespace flinq
