// SPDX-License-Identifier: BSD-3-Clause
// Small random games from fuzzed bytes. Every choice reads the bytes in order, so that a
// mutation of one byte changes one feature of the game; exhausted bytes read as zero. Each read
// is a statement of its own: the order of evaluation of function arguments is unspecified, and
// a reproducer must build the same game with every compiler.
#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "flinq/core/check.hpp"
#include "flinq/costs/basic_terms.hpp"
#include "flinq/costs/geometric_terms.hpp"
#include "flinq/costs/player_cost.hpp"
#include "flinq/flat/flat_game.hpp"
#include "flinq/lq/dense_lq_game_solver.hpp"
#include "flinq/lq/lq_game_solver.hpp"
#include "flinq/models/joint_dynamics.hpp"
#include "flinq/models/linear_dynamics.hpp"
#include "flinq/models/unicycle_4d.hpp"
#include "flinq/solver/ilq_solver.hpp"
#include "fuzz_targets.hpp"

namespace flinq::fuzz {
namespace {

constexpr int kMaxPlayers = 3;
constexpr int kMaxHorizon = 15;
constexpr int kMaxIterations = 20;
constexpr int kMaxTermsPerPlayer = 4;
constexpr int kExtremeExponents = 150;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  std::uint8_t Byte() { return position_ < size_ ? data_[position_++] : 0; }
  /// An integer in [0, count).
  int Index(int count) { return Byte() % count; }
  bool Flag() { return (Byte() & 1) != 0; }
  /// A number in [lo, hi] on a grid of 65536 values.
  double Uniform(double lo, double hi) {
    const int high = Byte();
    const int low = Byte();
    return lo + (hi - lo) * ((high << 8) | low) / 65535.0;
  }
  /// A number in [0, 1]·10^e with e in [min_exponent, max_exponent], or up to 10^(max + 150)
  /// once SetExtreme(true): weights and targets across many orders of magnitude, where the
  /// numerics are most fragile.
  double Magnitude(int min_exponent, int max_exponent) {
    if (extreme_) max_exponent += kExtremeExponents;
    const int exponent = min_exponent + Index(max_exponent - min_exponent + 1);
    return Uniform(0.0, 1.0) * std::pow(10.0, exponent);
  }
  void SetExtreme(bool extreme) { extreme_ = extreme; }
  double Signed(int min_exponent, int max_exponent) {
    const double value = Magnitude(min_exponent, max_exponent);
    return Flag() ? -value : value;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t position_{0};
  bool extreme_{false};
};

struct RandomGame {
  std::shared_ptr<GameProblem> problem;
  IlqOptions options;
  bool extreme{false};
  bool all_unicycles{true};
  bool all_linear{true};
  bool all_quadratic{true};  ///< every cost term a QuadraticCost (perhaps from a final time on)
  bool solve_flat{false};
  bool drop_control_state_terms{false};
};

std::shared_ptr<const ControlAffineDynamics> ReadModel(ByteReader& bytes, double dt) {
  if (bytes.Flag()) return std::make_shared<Unicycle4D>();
  const int nx = 1 + bytes.Index(4);
  const int nu = 1 + bytes.Index(2);
  Matrix A(nx, nx), B(nx, nu);
  for (int c = 0; c < nx; ++c)
    for (int r = 0; r < nx; ++r) A(r, c) = bytes.Signed(-1, 1);
  for (int c = 0; c < nu; ++c)
    for (int r = 0; r < nx; ++r) B(r, c) = bytes.Signed(-1, 1);
  return std::make_shared<LinearDynamics>(bytes.Flag() ? LinearDynamics::Discrete(A, B, dt)
                                                       : LinearDynamics::Continuous(A, B));
}

std::shared_ptr<const Polyline2> ReadPolyline(ByteReader& bytes) {
  std::vector<Point2> vertices(2 + bytes.Index(2));
  for (Point2& vertex : vertices) {
    vertex.x() = bytes.Uniform(-50.0, 50.0);
    vertex.y() = bytes.Uniform(-50.0, 50.0);
  }
  return std::make_shared<Polyline2>(std::move(vertices));
}

// Positions of player i in the joint state: its first two states, if it has two.
bool HasPosition(const GameDims& dims, int player) { return dims.state_dim(player) >= 2; }
PositionDims PositionOf(const GameDims& dims, int player) {
  return {dims.state_offset(player), dims.state_offset(player) + 1};
}

std::vector<int> ReadDims(ByteReader& bytes, int dim_count, int max_count) {
  std::vector<int> dims;
  const int count = 1 + bytes.Index(max_count);
  for (int i = 0; i < count; ++i) {
    const int dim = bytes.Index(dim_count);
    if (std::find(dims.begin(), dims.end(), dim) == dims.end()) dims.push_back(dim);
  }
  return dims;
}

Side ReadSide(ByteReader& bytes) { return bytes.Flag() ? Side::kAbove : Side::kBelow; }

// One term of player i's cost, or none when the chosen kind does not apply to the game.
void AddTerm(ByteReader& bytes, const GameDims& dims, int player, double final_time,
             PlayerCost& cost, bool& all_quadratic) {
  const double weight = bytes.Magnitude(-2, 4);
  const int nx = dims.nx();
  const int other = bytes.Index(dims.num_players());
  std::shared_ptr<const CostTerm> term;
  bool quadratic = false;
  switch (bytes.Index(9)) {
    case 0: {
      const std::vector<int> on = ReadDims(bytes, nx, 3);
      std::vector<double> nominal;
      for (std::size_t d = 0; d < on.size(); ++d) nominal.push_back(bytes.Signed(0, 2));
      term = std::make_shared<QuadraticCost>("state", weight, on, nominal);
      quadratic = true;
      break;
    }
    case 1: {
      const std::vector<int> on = ReadDims(bytes, dims.input_dim(other), 2);
      const double nominal = bytes.Signed(-1, 1);
      cost.AddControlTerm(other, std::make_shared<QuadraticCost>("input", weight, on, nominal));
      return;
    }
    case 2: {
      const int dim = bytes.Index(nx);
      const double threshold = bytes.Signed(0, 2);
      const Side side = ReadSide(bytes);
      term = std::make_shared<SemiquadraticCost>("bound", weight, dim, threshold, side);
      break;
    }
    case 3:
    case 4: {
      if (nx < 2) return;
      const int a = bytes.Index(nx);
      const int b = (a + 1 + bytes.Index(nx - 1)) % nx;
      const double nominal = bytes.Magnitude(-1, 1);
      if (bytes.Flag()) {
        term = std::make_shared<QuadraticNormCost>("norm", weight, a, b, nominal);
      } else {
        term = std::make_shared<SemiquadraticNormCost>("norm_bound", weight, a, b, nominal,
                                                       ReadSide(bytes));
      }
      break;
    }
    case 5:
      if (!HasPosition(dims, player)) return;
      term = std::make_shared<LaneCenterCost>("lane", weight, ReadPolyline(bytes),
                                              PositionOf(dims, player));
      break;
    case 6: {
      if (!HasPosition(dims, player)) return;
      const auto lane = ReadPolyline(bytes);
      const double offset = bytes.Signed(-1, 1);
      const Side side = ReadSide(bytes);
      term = std::make_shared<LaneBoundaryCost>("boundary", weight, lane, PositionOf(dims, player),
                                                offset, side);
      break;
    }
    case 7: {
      if (!HasPosition(dims, player)) return;
      const auto route = ReadPolyline(bytes);
      const double speed = bytes.Magnitude(-1, 1);
      const double initial_arc_length = bytes.Uniform(0.0, 20.0);
      term = std::make_shared<RouteProgressCost>("route", weight, route, PositionOf(dims, player),
                                                 speed, initial_arc_length);
      break;
    }
    default:
      if (other == player || !HasPosition(dims, player) || !HasPosition(dims, other)) return;
      term = std::make_shared<ProximityCost>("proximity", weight, PositionOf(dims, player),
                                             PositionOf(dims, other), bytes.Magnitude(-1, 1));
      break;
  }
  if (bytes.Flag()) {
    term = std::make_shared<FinalTimeCost>(term, bytes.Uniform(0.0, final_time));
  }
  all_quadratic = all_quadratic && quadratic;
  cost.AddStateTerm(term);
}

// Throws InvalidArgument when the bytes describe no valid game.
RandomGame ReadGame(ByteReader& bytes) {
  RandomGame game;
  // One game in eight has numbers far beyond any physical one: the solver must still not
  // report a non-finite point as converged.
  game.extreme = bytes.Index(8) == 0;
  bytes.SetExtreme(game.extreme);
  const int num_players = 1 + bytes.Index(kMaxPlayers);
  Discretization discretization;
  discretization.dt = bytes.Uniform(0.01, 0.5);
  discretization.integrator = bytes.Flag() ? Integrator::kRk4 : Integrator::kEuler;
  discretization.substeps = 1 + bytes.Index(2);
  std::vector<std::shared_ptr<const ControlAffineDynamics>> players;
  for (int i = 0; i < num_players; ++i) {
    players.push_back(ReadModel(bytes, discretization.dt));
    game.all_unicycles = game.all_unicycles && players.back()->name() == "Unicycle4D";
    game.all_linear = game.all_linear && players.back()->name() == "Linear";
  }
  game.problem = std::make_shared<GameProblem>();
  GameProblem& problem = *game.problem;
  problem.dynamics = std::make_shared<JointDynamics>(players, discretization);
  problem.horizon = 1 + bytes.Index(kMaxHorizon);
  const GameDims& dims = problem.dims();
  problem.initial_state = Vector(dims.nx());
  for (int d = 0; d < dims.nx(); ++d) problem.initial_state(d) = bytes.Signed(-1, 2);

  const double final_time = problem.horizon * discretization.dt;
  for (int i = 0; i < num_players; ++i) {
    auto cost = std::make_shared<PlayerCost>(dims);
    // Effort on the player's own inputs, so that most games are well posed.
    std::vector<int> inputs(dims.input_dim(i));
    for (int j = 0; j < dims.input_dim(i); ++j) inputs[j] = j;
    cost->AddControlTerm(i,
                         std::make_shared<QuadraticCost>("effort", bytes.Magnitude(-3, 1), inputs));
    const int terms = bytes.Index(kMaxTermsPerPlayer + 1);
    for (int t = 0; t < terms; ++t) AddTerm(bytes, dims, i, final_time, *cost, game.all_quadratic);
    problem.costs.push_back(cost);
  }

  IlqOptions& options = game.options;
  options.max_iterations = 1 + bytes.Index(kMaxIterations);
  options.initial_step = bytes.Uniform(0.05, 1.0);
  options.trust_region = bytes.Magnitude(0, 2) + 1e-3;
  options.convergence_tolerance = std::pow(10.0, -bytes.Index(5));
  options.control_regularization = bytes.Flag() ? bytes.Magnitude(-3, 1) : 0.0;
  game.solve_flat = game.all_unicycles && bytes.Flag();
  game.drop_control_state_terms = bytes.Flag();
  return game;
}

std::string CheckResults(const char* solver, const IlqResults& results, int nx, int nu,
                         int horizon) {
  if (!results.converged()) return "";
  const std::string prefix = std::string(solver) + " reported converged with ";
  if (results.trajectory.states.rows() != nx || results.trajectory.states.cols() != horizon + 1 ||
      results.trajectory.controls.rows() != nu || results.trajectory.controls.cols() != horizon) {
    return prefix + "a trajectory of the wrong shape";
  }
  if (!results.trajectory.states.allFinite()) return prefix + "non-finite states";
  if (!results.trajectory.controls.allFinite()) return prefix + "non-finite controls";
  if (!results.player_costs.allFinite()) return prefix + "non-finite player costs";
  for (const Matrix& gain : results.feedback) {
    if (!gain.allFinite()) return prefix + "non-finite feedback gains";
  }
  return "";
}

/// Every J_i along a trajectory, summed anew from the game's costs, and Σ|ℓ| of its terms
/// (the scale of the rounding in the sum).
std::pair<Vector, Vector> CostsAlong(const GameProblem& problem, const Trajectory& trajectory) {
  const int n = problem.dims().num_players(), K = problem.horizon;
  Vector costs = Vector::Zero(n), scale = Vector::Zero(n);
  for (int i = 0; i < n; ++i) {
    const PlayerCostModel& cost = *problem.costs[i];
    const auto data = cost.CreateData();
    for (int k = 0; k <= K; ++k) {
      const double stage = k < K ? cost.StageCost(problem.time(k), trajectory.states.col(k),
                                                  trajectory.controls.col(k), *data)
                                 : cost.TerminalCost(problem.time(K), trajectory.states.col(K), *data);
      costs(i) += stage;
      scale(i) += std::abs(stage);
    }
  }
  return {costs, scale};
}

/// A converged solve's reported J_i must be its trajectory's.
std::string CheckCosts(const char* solver, const GameProblem& problem, const IlqResults& results) {
  if (!results.converged()) return "";
  const auto [costs, scale] = CostsAlong(problem, results.trajectory);
  for (int i = 0; i < costs.size(); ++i) {
    if (!(std::abs(costs(i) - results.player_costs(i)) <= 1e-9 * scale(i))) {
      return std::string(solver) + " reported J_" + std::to_string(i) + " = " +
             std::to_string(results.player_costs(i)) + ", but its trajectory costs " +
             std::to_string(costs(i));
    }
  }
  return "";
}

double MaxAbs(const Matrix& m) { return m.size() > 0 ? m.cwiseAbs().maxCoeff() : 0.0; }

/// The LQ game of `problem` about `nominal` (exact for linear dynamics and quadratic costs).
void BuildLqGame(const GameProblem& problem, const Trajectory& nominal, LqGame& lq) {
  const int n = problem.dims().num_players(), K = problem.horizon;
  const auto step_data = problem.dynamics->CreateData();
  for (int i = 0; i < n; ++i) {
    const auto data = problem.costs[i]->CreateData();
    for (int j = 0; j < n; ++j) lq.reads_input[i][j] = problem.costs[i]->ReadsInput(j);
    for (int k = 0; k < K; ++k) {
      problem.costs[i]->QuadraticizeStage(problem.time(k), nominal.states.col(k),
                                          nominal.controls.col(k), lq.stages[k].costs[i], *data);
    }
    problem.costs[i]->QuadraticizeTerminal(problem.time(K), nominal.states.col(K),
                                           lq.terminal[i].Q, lq.terminal[i].l, *data);
  }
  for (int k = 0; k < K; ++k) {
    problem.dynamics->Linearize(nominal.states.col(k), nominal.controls.col(k), lq.stages[k].A,
                                lq.stages[k].B, *step_data);
  }
}

/// x0 rolled out under u_k = û_k − P_k (x_k − x̂_k) − α_k about `nominal`.
Trajectory Rollout(const GameProblem& problem, const Trajectory& nominal,
                   const FeedbackStrategy& strategy) {
  const auto step_data = problem.dynamics->CreateData();
  Trajectory out = nominal;
  out.states.col(0) = problem.initial_state;
  for (int k = 0; k < problem.horizon; ++k) {
    out.controls.col(k) = nominal.controls.col(k) -
                          strategy.P[k] * (out.states.col(k) - nominal.states.col(k)) -
                          strategy.alpha.col(k);
    problem.dynamics->Step(out.states.col(k), out.controls.col(k), out.states.col(k + 1),
                           *step_data);
  }
  return out;
}

/// An LQ game's feedback Nash equilibrium is exact: the textbook recursion
/// (DenseLqGameSolver) on the game's A_k, B_k and cost quadratics, rolled out from x0. About
/// the zero-input rollout its rounding grows with that rollout's distance from the
/// equilibrium, so it is re-solved about its own answer until that stops moving. IlqSolver
/// with full steps and no trust region must converge to it (its step becomes zero), with the
/// same gains P_k. Skipped where the equilibrium is not unique (a singular S_k), a player's
/// stage problem is not convex, or rounding leaves no exact answer in double (the oracle does
/// not settle, or LqGameSolver's gains differ from it beyond 1e-9).
std::string CheckLqSolution(const GameProblem& problem) {
  const GameDims& dims = problem.dims();
  const int K = problem.horizon, nx = dims.nx(), nu = dims.nu();
  Trajectory equilibrium;
  equilibrium.states = Matrix::Zero(nx, K + 1);
  equilibrium.controls = Matrix::Zero(nu, K);
  equilibrium = Rollout(problem, equilibrium, FeedbackStrategy(nx, nu, K));
  LqGame lq(dims, K);
  FeedbackStrategy exact(nx, nu, K);
  DenseLqGameSolver oracle(dims, K);
  double state_scale = 0.0, change = kInfinity;
  for (int round = 0; round < 4 && !(change <= 1e-12 * state_scale); ++round) {
    BuildLqGame(problem, equilibrium, lq);
    if (oracle.Solve(lq, exact) != LqSolveStatus::kSuccess) return "";
    const Trajectory next = Rollout(problem, equilibrium, exact);
    if (!next.states.allFinite() || !next.controls.allFinite()) return "";
    change = MaxAbs(next.states - equilibrium.states);
    equilibrium = next;
    state_scale = 1.0 + MaxAbs(equilibrium.states);
  }
  if (!(change <= 1e-9 * state_scale)) return "";  // rounding-limited
  LqGameSolver fast(dims, K);
  fast.check_convexity = true;
  FeedbackStrategy fast_strategy(nx, nu, K);
  if (fast.Solve(lq, fast_strategy) != LqSolveStatus::kSuccess || fast.nonconvex_player() >= 0) {
    return "";
  }
  // Where the two recursions differ beyond 1e-9, rounding decides the digits compared below
  // (unstable dynamics: Z_k grows like A^2k and P_k loses digits backwards in time).
  for (int k = 0; k < K; ++k) {
    if (!(MaxAbs(fast_strategy.P[k] - exact.P[k]) <= 1e-9 * (1.0 + MaxAbs(exact.P[k])))) return "";
  }

  IlqOptions options;
  options.initial_step = 1.0;
  options.stationarity_backtracks = 0;
  options.trust_region = kInfinity;
  options.max_iterations = 10;
  // A full step that changes nothing: the relative stationarity test (1e-4 of J_i) can pass
  // a point far from the equilibrium when J_i holds a large part no decision affects.
  options.convergence_test = ConvergenceTest::kTrajectoryChange;
  options.convergence_tolerance = 1e-9 * state_scale;
  IlqSolver solver(std::make_shared<GameProblem>(problem), options);
  const IlqResults& results = solver.Solve();
  const std::string prefix = "IlqSolver with full steps on an LQ game ";
  if (!results.converged()) {
    return prefix + "did not converge: " + ToString(results.status) + ", " + results.message;
  }
  const double state_error = MaxAbs(results.trajectory.states - equilibrium.states);
  const double input_error = MaxAbs(results.trajectory.controls - equilibrium.controls);
  if (!(state_error <= 1e-6 * state_scale) ||
      !(input_error <= 1e-6 * (1.0 + MaxAbs(equilibrium.controls)))) {
    return prefix + "converged " + std::to_string(state_error) + " (states), " +
           std::to_string(input_error) + " (inputs) away from the exact equilibrium";
  }
  for (int k = 0; k < K; ++k) {
    const double gain_error = MaxAbs(results.feedback[k] - exact.P[k]);
    if (!(gain_error <= 1e-6 * (1.0 + MaxAbs(exact.P[k])))) {
      return prefix + "returned gains P_" + std::to_string(k) + " " + std::to_string(gain_error) +
             " away from the exact ones";
    }
  }
  return CheckCosts("IlqSolver (LQ game)", problem, results);
}

}  // namespace

std::string CheckRandomGame(const std::uint8_t* data, std::size_t size) {
  ByteReader bytes(data, size);
  RandomGame game;
  std::unique_ptr<IlqSolver> solver;
  try {
    game = ReadGame(bytes);
    solver = std::make_unique<IlqSolver>(game.problem, game.options);
  } catch (const InvalidArgument&) {
    return "";  // not a valid game: nothing to solve
  }
  const GameDims& dims = game.problem->dims();
  try {
    const IlqResults& results = solver->Solve();
    std::string failure =
        CheckResults("IlqSolver", results, dims.nx(), dims.nu(), game.problem->horizon);
    if (failure.empty()) failure = CheckCosts("IlqSolver", *game.problem, results);
    if (failure.empty() && game.all_linear && game.all_quadratic && !game.extreme) {
      failure = CheckLqSolution(*game.problem);
    }
    if (!failure.empty()) return failure;
  } catch (const std::exception& e) {
    return std::string("IlqSolver::Solve threw: ") + e.what();
  }
  if (!game.solve_flat) return "";

  FlatGame flat;
  try {
    flat = MakeTransformedFlatGame(*game.problem, game.drop_control_state_terms);
  } catch (const InvalidArgument&) {
    return "";  // a singular initial state: no flat game
  }
  try {
    FlatIlqSolver flat_solver(flat, game.options);
    const FlatResults& results = flat_solver.Solve();
    std::string failure =
        CheckResults("FlatIlqSolver", results.flat, dims.nx(), dims.nu(), game.problem->horizon);
    if (failure.empty()) failure = CheckCosts("FlatIlqSolver", *flat.problem, results.flat);
    if (!failure.empty()) return failure;
    if (results.flat.converged() &&
        (!results.nonlinear.states.allFinite() || !results.nonlinear.controls.allFinite())) {
      return "FlatIlqSolver reported converged with a non-finite (x, u) trajectory";
    }
  } catch (const std::exception& e) {
    return std::string("FlatIlqSolver threw: ") + e.what();
  }
  return "";
}

}  // namespace flinq::fuzz
