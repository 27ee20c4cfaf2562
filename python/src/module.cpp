// SPDX-License-Identifier: BSD-3-Clause
// flinq._flinq, the extension under the Python package flinq (docs/python.md): converts
// solve_glue's games, solutions and certificates, and planner_glue's plans and closed loops, to
// dicts of NumPy arrays, which the package's Python code wraps in classes. Solves,
// certificates, plans and closed loops run without the GIL.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cstdint>

#include "planner_glue.hpp"
#include "solve_glue.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace flinq::python {
namespace {

struct NativeGame {
  GameHandle game;
};
struct NativeSolution {
  std::shared_ptr<const Solution> solution;
};

/// A matrix with one column per step as a (steps, rows) array: the column-major storage of
/// the one is the row-major storage of the other.
py::array_t<double> ByStep(const Matrix& matrix) {
  py::array_t<double> out({matrix.cols(), matrix.rows()});
  std::copy_n(matrix.data(), matrix.size(), out.mutable_data());
  return out;
}

/// Gains P_k as a (K, rows, cols) array.
py::array_t<double> ByStep(const std::vector<Matrix>& gains, const GameDims& dims) {
  py::array_t<double> out({static_cast<py::ssize_t>(gains.size()),
                           static_cast<py::ssize_t>(dims.nu()),
                           static_cast<py::ssize_t>(dims.nx())});
  auto view = out.mutable_unchecked<3>();
  for (std::size_t k = 0; k < gains.size(); ++k) {
    for (int r = 0; r < dims.nu(); ++r) {
      for (int c = 0; c < dims.nx(); ++c) view(k, r, c) = gains[k](r, c);
    }
  }
  return out;
}

py::dict GameInfo(const NativeGame& native) {
  const Scenario& scenario = native.game->nominal;
  const GameDims& dims = scenario.baseline->dims();
  py::list players;
  for (int i = 0; i < dims.num_players(); ++i) {
    const ScenarioPlayer& p = scenario.players[i];
    players.append(
        py::dict("name"_a = p.name, "model"_a = p.model, "state_names"_a = p.state_names,
                 "input_names"_a = p.input_names, "flat_state_names"_a = p.flat_state_names,
                 "flat_input_names"_a = p.flat_input_names, "state_offset"_a = dims.state_offset(i),
                 "state_dim"_a = dims.state_dim(i), "input_offset"_a = dims.input_offset(i),
                 "input_dim"_a = dims.input_dim(i)));
  }
  return py::dict("name"_a = scenario.name, "description"_a = scenario.description,
                  "source"_a = scenario.source, "text"_a = native.game->text,
                  "dt"_a = scenario.baseline->dt(), "horizon"_a = scenario.baseline->horizon,
                  "initial_time"_a = scenario.baseline->initial_time,
                  "initial_state"_a = scenario.baseline->initial_state, "players"_a = players,
                  "flat_unavailable"_a =
                      scenario.flat.problem ? py::none() : py::cast(scenario.flat_unavailable));
}

py::dict OptionFields(const IlqOptions& o) {
  return py::dict("eta0"_a = o.initial_step, "epsilon"_a = o.trust_region,
                  "tolerance"_a = o.convergence_tolerance,
                  "convergence_test"_a = ToString(o.convergence_test),
                  "stationarity_tolerance"_a = o.stationarity_tolerance,
                  "max_iterations"_a = o.max_iterations, "max_time_s"_a = o.max_time_s);
}

OptionOverrides Overrides(std::optional<double> eta0, std::optional<double> epsilon,
                          std::optional<double> tolerance,
                          std::optional<double> stationarity_tolerance,
                          std::optional<int> max_iterations, std::optional<double> max_time_s,
                          bool paper_protocol) {
  OptionOverrides overrides;
  overrides.eta0 = eta0;
  overrides.epsilon = epsilon;
  overrides.tolerance = tolerance;
  overrides.stationarity_tolerance = stationarity_tolerance;
  overrides.paper_protocol = paper_protocol;
  overrides.max_iterations = max_iterations;
  overrides.max_time_s = max_time_s;
  return overrides;
}

py::dict SolutionFields(const Solution& solution) {
  const SolveOutcome& outcome = solution.outcome;
  const IlqResults& r = outcome.results;
  const GameDims& dims = solution.scenario->baseline->dims();
  const std::size_t entries = r.log.size();
  py::array_t<std::int64_t> iteration(entries), backtracks(entries);
  py::array_t<double> step(entries), change(entries), time_s(entries);
  for (std::size_t p = 0; p < entries; ++p) {
    iteration.mutable_at(p) = r.log[p].iteration;
    backtracks.mutable_at(p) = r.log[p].backtracks;
    step.mutable_at(p) = r.log[p].step_size;
    change.mutable_at(p) = r.log[p].trajectory_change;
    time_s.mutable_at(p) = r.log[p].time_s;
  }
  const PhaseTimes& t = r.phase_times;
  return py::dict(
      "solver"_a = ToString(outcome.solver), "status"_a = ToString(r.status),
      "message"_a = r.message, "iterations"_a = r.iterations,
      "returned_iteration"_a = r.returned_iteration, "saddle_escapes"_a = r.saddle_escapes,
      "failed_iteration"_a = r.failed_iteration >= 0 ? py::cast(r.failed_iteration) : py::none(),
      "solve_time_s"_a = r.solve_time_s,
      "phase_times_s"_a = py::dict("linearize"_a = t.linearize_s,
                                   "quadraticize"_a = t.quadraticize_s, "lq_solve"_a = t.lq_solve_s,
                                   "line_search"_a = t.line_search_s, "costs"_a = t.costs_s),
      "options"_a = OptionFields(outcome.options),
      "initial_state"_a = solution.outcome.initial_state,
      "states"_a = ByStep(outcome.nonlinear.states),
      "controls"_a = ByStep(outcome.nonlinear.controls),
      "solver_states"_a = ByStep(r.trajectory.states),
      "solver_controls"_a = ByStep(r.trajectory.controls),
      "feedback_gains"_a = ByStep(r.feedback, dims), "solver_costs"_a = r.player_costs,
      "costs"_a = outcome.game_costs, "stationarity"_a = r.stationarity,
      "gradient_norms"_a = r.gradient_norms, "minimum_distance"_a = outcome.minimum_distance,
      "log"_a = py::dict("iteration"_a = iteration, "costs"_a = ByStep(r.cost_log),
                         "stationarity"_a = ByStep(r.stationarity_log), "step"_a = step,
                         "backtracks"_a = backtracks, "change"_a = change, "time_s"_a = time_s));
}

py::dict CertificateFields(const Solution& solution, const CertificateResults& certificate) {
  py::list players;
  for (std::size_t i = 0; i < certificate.players.size(); ++i) {
    const PlayerCertificate& p = certificate.players[i];
    players.append(py::dict("name"_a = solution.scenario->players[i].name, "cost"_a = p.cost,
                            "best_response_cost"_a = p.best_response_cost,
                            "nash_gap"_a = p.nash_gap, "relative_nash_gap"_a = p.relative_nash_gap,
                            "residual"_a = p.residual, "iterations"_a = p.iterations,
                            "status"_a = ToString(p.status), "message"_a = p.message,
                            "certified"_a = p.certified));
  }
  return py::dict("certified"_a = certificate.certified,
                  "max_relative_gap"_a = certificate.max_relative_gap,
                  "relative_gap_threshold"_a = certificate.relative_gap_threshold,
                  "time_s"_a = certificate.time_s, "players"_a = players);
}

py::dict PlanFields(const PlanSnapshot& snapshot, const GameDims& dims) {
  const mpc::Plan& plan = snapshot.plan;
  return py::dict("status"_a = mpc::ToString(plan.status),
                  "solve_status"_a = ToString(plan.solve_status), "iterations"_a = plan.iterations,
                  "start_step"_a = plan.start_step, "start_time"_a = plan.start_time,
                  "latency_s"_a = plan.latency_s, "deadline_met"_a = plan.deadline_met,
                  "cpu_time_s"_a = plan.cpu_time_s, "cpu_deadline_met"_a = plan.cpu_deadline_met,
                  "cold_start"_a = plan.cold_start, "message"_a = plan.message,
                  "longest_piece_s"_a = plan.longest_piece_s, "stationarity"_a = plan.stationarity,
                  "states"_a = ByStep(plan.states), "controls"_a = ByStep(snapshot.controls),
                  "solver_states"_a = ByStep(plan.nominal.states),
                  "solver_controls"_a = ByStep(plan.nominal.controls),
                  "feedback_gains"_a = ByStep(plan.feedback, dims));
}

py::dict ClosedLoopFields(const mpc::ClosedLoopRun& run) {
  const std::size_t count = run.replans.size();
  py::array_t<std::int64_t> step(count), iterations(count);
  py::array_t<double> time_s(count), latency_s(count), cpu_time_s(count), stationarity(count),
      longest_piece_s(count);
  py::array_t<bool> deadline_met(count), cpu_deadline_met(count), cold_start(count);
  py::list status, solve_status, message;
  for (std::size_t r = 0; r < count; ++r) {
    const mpc::ReplanRecord& record = run.replans[r];
    step.mutable_at(r) = record.step;
    iterations.mutable_at(r) = record.iterations;
    time_s.mutable_at(r) = record.time_s;
    latency_s.mutable_at(r) = record.latency_s;
    stationarity.mutable_at(r) = record.stationarity;
    deadline_met.mutable_at(r) = record.deadline_met;
    cpu_time_s.mutable_at(r) = record.cpu_time_s;
    cpu_deadline_met.mutable_at(r) = record.cpu_deadline_met;
    cold_start.mutable_at(r) = record.cold_start;
    longest_piece_s.mutable_at(r) = record.longest_piece_s;
    message.append(record.message);
    status.append(mpc::ToString(record.status));
    solve_status.append(ToString(record.solve_status));
  }
  return py::dict(
      "initial_state"_a = run.initial_state, "states"_a = ByStep(run.realized.states),
      "controls"_a = ByStep(run.realized.controls),
      "open_loop_states"_a = ByStep(run.open_loop_states), "realized_costs"_a = run.realized_costs,
      "minimum_distance"_a = run.minimum_distance,
      "open_loop_deviation"_a = run.open_loop_deviation, "aborted"_a = run.aborted,
      "abort_reason"_a = run.abort_reason, "budget_margin_s"_a = run.budget_margin_s,
      "replans"_a =
          py::dict("step"_a = step, "time_s"_a = time_s, "latency_s"_a = latency_s,
                   "iterations"_a = iterations, "status"_a = py::tuple(status),
                   "solve_status"_a = py::tuple(solve_status), "stationarity"_a = stationarity,
                   "deadline_met"_a = deadline_met, "cpu_time_s"_a = cpu_time_s,
                   "cpu_deadline_met"_a = cpu_deadline_met, "cold_start"_a = cold_start,
                   "longest_piece_s"_a = longest_piece_s, "message"_a = py::tuple(message)));
}

}  // namespace
}  // namespace flinq::python

PYBIND11_MODULE(_flinq, m) {
  using namespace flinq;
  using namespace flinq::python;
  m.doc() = "The C++ side of the flinq package; use the package (docs/python.md).";

  // Bad input is a ValueError with the library's message; ScenarioError, whose message names
  // the JSON path, is a subclass of it. Translators registered later are tried first.
  py::register_exception_translator([](std::exception_ptr error) {
    try {
      if (error) std::rethrow_exception(error);
    } catch (const InvalidArgument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  py::register_exception<ScenarioError>(m, "ScenarioError", PyExc_ValueError);

  py::class_<NativeGame>(m, "NativeGame").def("info", &GameInfo);
  py::class_<NativeSolution>(m, "NativeSolution");
  py::class_<Planner>(m, "NativePlanner")
      .def(py::init([](const NativeGame& game, const std::string& solver,
                       const std::string& horizon, const std::string& time_reference,
                       double budget_s, double first_budget_s, std::optional<double> eta0,
                       std::optional<double> epsilon, std::optional<double> tolerance,
                       std::optional<double> stationarity_tolerance,
                       std::optional<int> max_iterations, bool paper_protocol) {
             const PlannerSettings settings{
                 solver, horizon, time_reference, budget_s, first_budget_s,
                 Overrides(eta0, epsilon, tolerance, stationarity_tolerance, max_iterations,
                           std::nullopt, paper_protocol)};
             return std::make_unique<Planner>(game.game, settings);
           }),
           "game"_a, "solver"_a, "horizon"_a, "time_reference"_a, "budget_s"_a,
           "first_budget_s"_a, py::kw_only(), "eta0"_a = py::none(), "epsilon"_a = py::none(),
           "tolerance"_a = py::none(), "stationarity_tolerance"_a = py::none(),
           "max_iterations"_a = py::none(), "paper_protocol"_a = false)
      .def(
          "plan",
          [](Planner& planner, double t, const Vector& x_measured) {
            PlanSnapshot snapshot;
            {
              py::gil_scoped_release release;
              snapshot = planner.Plan(t, x_measured);
            }
            return PlanFields(snapshot, planner.dims());
          },
          "t"_a, "x_measured"_a)
      .def(
          "control",
          [](Planner& planner, double t, const Vector& x) {
            py::gil_scoped_release release;
            return planner.Control(t, x);
          },
          "t"_a, "x"_a)
      .def("options", [](const Planner& planner) { return OptionFields(planner.solver_options()); })
      .def("budget_margin_s", &Planner::budget_margin_s);

  m.def(
      "closed_loop",
      [](const NativeGame& game, const std::string& solver, const std::string& horizon,
         const std::string& time_reference, double budget_s, double first_budget_s,
         const std::optional<Vector>& x0, double duration_s, int replan_every,
         double disturbance, unsigned seed, std::optional<double> eta0,
         std::optional<double> epsilon, std::optional<double> tolerance,
         std::optional<double> stationarity_tolerance, std::optional<int> max_iterations,
         bool paper_protocol) {
        const PlannerSettings settings{
            solver, horizon, time_reference, budget_s, first_budget_s,
            Overrides(eta0, epsilon, tolerance, stationarity_tolerance, max_iterations,
                      std::nullopt, paper_protocol)};
        mpc::ClosedLoopOptions loop;
        loop.duration_s = duration_s;
        loop.replan_every = replan_every;
        loop.disturbance_sigma = disturbance;
        loop.seed = seed;
        loop.record_plans = 0;
        mpc::ClosedLoopRun run;
        {
          py::gil_scoped_release release;
          run = RunClosedLoop(game.game, settings, loop, x0);
        }
        return ClosedLoopFields(run);
      },
      "game"_a, "solver"_a, "horizon"_a, "time_reference"_a, "budget_s"_a, "first_budget_s"_a,
      "x0"_a, "duration_s"_a, "replan_every"_a, "disturbance"_a, "seed"_a, py::kw_only(),
      "eta0"_a = py::none(), "epsilon"_a = py::none(), "tolerance"_a = py::none(),
      "stationarity_tolerance"_a = py::none(), "max_iterations"_a = py::none(),
      "paper_protocol"_a = false);
  m.def("bundled_names", &BundledNames);
  m.def(
      "load_bundled", [](const std::string& name) { return NativeGame{LoadBundled(name)}; },
      "name"_a);
  m.def(
      "load", [](const std::string& name_or_path) { return NativeGame{LoadGame(name_or_path)}; },
      "name_or_path"_a);
  m.def(
      "parse",
      [](const std::string& text, const std::string& source) {
        return NativeGame{ParseGame(text, source)};
      },
      "text"_a, "source"_a);
  m.def(
      "with_options",
      [](const NativeGame& game, const py::dict& options) {
        ScenarioOverrides overrides;
        for (const auto& [key, value] : options) {
          ScenarioOverride o{py::cast<std::string>(key), 0.0, py::cast<std::string>(key)};
          if (py::isinstance<py::bool_>(value)) {
            o.value = value.cast<bool>();
          } else if (py::isinstance<py::int_>(value) || py::isinstance<py::float_>(value)) {
            o.value = value.cast<double>();
          } else if (py::isinstance<py::str>(value)) {
            o.value = value.cast<std::string>();
          } else {
            throw py::type_error(o.name + ": expected a bool, a number or a string, got " +
                                 py::cast<std::string>(py::str(value.get_type())));
          }
          overrides.push_back(std::move(o));
        }
        return NativeGame{WithOptions(game.game, overrides)};
      },
      "game"_a, "options"_a);
  m.def(
      "solve",
      [](const NativeGame& game, const std::string& solver, const std::optional<Vector>& x0,
         const NativeSolution* warm_start, std::optional<double> eta0,
         std::optional<double> epsilon, std::optional<double> tolerance,
         std::optional<double> stationarity_tolerance, std::optional<int> max_iterations,
         std::optional<double> max_time_s, bool paper_protocol) {
        const OptionOverrides overrides = Overrides(eta0, epsilon, tolerance, stationarity_tolerance,
                                                    max_iterations, max_time_s, paper_protocol);
        std::shared_ptr<const Solution> solution;
        {
          py::gil_scoped_release release;
          solution = Solve(game.game, solver, x0, warm_start ? warm_start->solution.get() : nullptr,
                           overrides);
        }
        return py::make_tuple(NativeSolution{solution}, SolutionFields(*solution));
      },
      "game"_a, "solver"_a, "x0"_a = py::none(), "warm_start"_a = py::none(), py::kw_only(),
      "eta0"_a = py::none(), "epsilon"_a = py::none(), "tolerance"_a = py::none(),
      "stationarity_tolerance"_a = py::none(), "max_iterations"_a = py::none(),
      "max_time_s"_a = py::none(), "paper_protocol"_a = false);
  m.def(
      "certify",
      [](const NativeSolution& native, std::optional<int> max_iterations,
         std::optional<double> tolerance, std::optional<double> relative_gap_threshold) {
        CertificateOptions options;
        if (max_iterations) options.max_iterations = *max_iterations;
        if (tolerance) options.tolerance = *tolerance;
        if (relative_gap_threshold) options.relative_gap_threshold = *relative_gap_threshold;
        CertificateResults certificate;
        {
          py::gil_scoped_release release;
          certificate = Certify(*native.solution, options);
        }
        return CertificateFields(*native.solution, certificate);
      },
      "solution"_a, py::kw_only(), "max_iterations"_a = py::none(), "tolerance"_a = py::none(),
      "relative_gap_threshold"_a = py::none());
}
