// SPDX-License-Identifier: BSD-3-Clause
// A two-player game built in code: two unicycles cross at right angles, one driving east and
// one north a metre further from the crossing, each wanting its goal, its lane and its speed,
// and room from the other. Solved
// with the iterative LQ game solver, then certified: each player's best unilateral deviation.
// Exit code 0 when the solve converged and the certificate holds, 1 otherwise.
#include <iomanip>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "flinq/costs/basic_terms.hpp"
#include "flinq/costs/geometric_terms.hpp"
#include "flinq/costs/player_cost.hpp"
#include "flinq/models/joint_dynamics.hpp"
#include "flinq/models/unicycle_4d.hpp"
#include "flinq/solver/ilq_solver.hpp"
#include "flinq/solver/nash_certificate.hpp"

namespace {

using flinq::Unicycle4D;

struct Player {
  std::string name;
  double heading;      // rad: 0 drives east, π/2 north
  double start;        // m before the crossing
  double lane_offset;  // m off the player's lane axis at the start
};

constexpr double kDt = 0.1;         // s
constexpr int kHorizon = 50;        // steps: 5 s
constexpr double kGoal = 5.0;       // m past the crossing
constexpr double kSpeed = 2.0;      // m/s, initial and nominal
constexpr double kClearance = 2.0;  // m below which the proximity cost acts

}  // namespace

int main() {
  const std::vector<Player> players = {{"east", 0.0, 5.0, 0.3},
                                       {"north", flinq::kPi / 2, 6.0, -0.3}};

  auto unicycle = std::make_shared<Unicycle4D>();
  auto problem = std::make_shared<flinq::GameProblem>();
  problem->dynamics = std::make_shared<flinq::JointDynamics>(
      std::vector<std::shared_ptr<const flinq::ControlAffineDynamics>>{unicycle, unicycle},
      flinq::Discretization{kDt, flinq::Integrator::kRk4, 1});
  problem->horizon = kHorizon;
  const flinq::GameDims& dims = problem->dynamics->dims();
  problem->initial_state = flinq::Vector::Zero(dims.nx());

  for (int i = 0; i < 2; ++i) {
    // Joint-state indices of this player's and the other player's states.
    const int o = dims.state_offset(i);
    const int other = dims.state_offset(1 - i);
    const int px = o + Unicycle4D::kPx, py = o + Unicycle4D::kPy;
    const bool east = i == 0;
    const int along = east ? px : py;   // the axis the player drives along
    const int across = east ? py : px;  // the axis its lane keeps at 0

    problem->initial_state(along) = -players[i].start;
    problem->initial_state(across) = players[i].lane_offset;
    problem->initial_state(o + Unicycle4D::kTheta) = players[i].heading;
    problem->initial_state(o + Unicycle4D::kV) = kSpeed;

    auto cost = std::make_shared<flinq::PlayerCost>(dims);
    cost->AddStateTerm(std::make_shared<flinq::FinalTimeCost>(  // the goal, in the last second
        std::make_shared<flinq::QuadraticCost>("goal", 10.0, std::vector<int>{along}, kGoal),
        kHorizon * kDt - 1.0));
    cost->AddStateTerm(
        std::make_shared<flinq::QuadraticCost>("lane", 1.0, std::vector<int>{across}));
    cost->AddStateTerm(std::make_shared<flinq::QuadraticCost>(
        "speed", 1.0, std::vector<int>{o + Unicycle4D::kV}, kSpeed));
    cost->AddStateTerm(std::make_shared<flinq::ProximityCost>(
        "proximity", 20.0, flinq::PositionDims{px, py},
        flinq::PositionDims{other + Unicycle4D::kPx, other + Unicycle4D::kPy}, kClearance));
    cost->AddControlTerm(i, std::make_shared<flinq::QuadraticCost>(
                                "omega", 10.0, std::vector<int>{Unicycle4D::kOmega}));
    cost->AddControlTerm(i, std::make_shared<flinq::QuadraticCost>(
                                "accel", 1.0, std::vector<int>{Unicycle4D::kAccel}));
    problem->costs.push_back(cost);
  }

  flinq::IlqSolver solver(problem, flinq::IlqOptions{});
  const flinq::IlqResults& result = solver.Solve();
  std::cout << "solve: " << flinq::ToString(result.status) << " after " << result.iterations
            << " iterations, " << std::fixed << std::setprecision(1) << 1e3 * result.solve_time_s
            << " ms\n";

  flinq::NashCertifier certifier(problem, flinq::CertificateOptions{});
  const flinq::CertificateResults& certificate = certifier.Certify(result);
  std::cout << "certificate: " << flinq::ToString(certificate.status) << "\n";

  const flinq::Trajectory& path = result.trajectory;
  for (int i = 0; i < 2; ++i) {
    const int o = dims.state_offset(i);
    const flinq::PlayerCertificate& c = certificate.players[i];
    std::cout << std::setprecision(2) << "  " << std::setw(6) << players[i].name << " ends at ("
              << path.states(o + Unicycle4D::kPx, kHorizon) << ", "
              << path.states(o + Unicycle4D::kPy, kHorizon) << ") m, cost "
              << result.player_costs(i) << ", best deviation saves " << std::scientific
              << c.relative_nash_gap << " of it" << std::fixed << "\n";
  }
  return result.converged() && certificate.certified ? 0 : 1;
}
