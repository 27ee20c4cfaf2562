find_package(GTest REQUIRED)
include(GoogleTest)

add_library(flinq_test_support STATIC
  support/alloc_counter.cpp
)
target_include_directories(flinq_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# Tests find their fixtures and the bundled scenarios from here, not from __FILE__, which is
# relative when the compiler is given a relative path (ccache's base_dir, some generators).
target_compile_definitions(flinq_test_support PUBLIC FLINQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(flinq_test_support PUBLIC flinq::scenarios GTest::gtest)
target_link_libraries(flinq_test_support PUBLIC flinq::lq_dense)
flinq_set_warnings(flinq_test_support)
# Every test executable reuses one precompiled GoogleTest + Eigen preamble: parsing it is about
# half of a small test file's compile time, in both CI builds.
target_precompile_headers(flinq_test_support PRIVATE <gtest/gtest.h> <Eigen/Dense> <memory>
                          <string> <vector>)

# flinq_add_test(<name> sources...): one test executable per folder, discovered by CTest.
function(flinq_add_test name)
  add_executable(${name} ${ARGN})
  target_precompile_headers(${name} REUSE_FROM flinq_test_support)
  target_link_libraries(${name} PRIVATE flinq_test_support GTest::gtest_main)
  flinq_set_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

flinq_add_test(core_test core/game_dims_test.cpp core/jet_test.cpp core/percentile_test.cpp
               core/thread_clock_test.cpp)
flinq_add_test(support_test support/alloc_counter_test.cpp support/finite_difference_test.cpp)
flinq_add_test(models_test
  models/dynamics_jacobian_test.cpp
  models/discretization_test.cpp
  models/joint_dynamics_test.cpp
)
flinq_add_test(costs_test
  costs/polyline_test.cpp
  costs/cost_terms_test.cpp
  costs/player_cost_test.cpp
)
flinq_add_test(lq_test lq/lq_game_solver_test.cpp lq/best_response_test.cpp)
flinq_add_test(solver_test
  solver/ilq_solver_test.cpp
  solver/nomalloc_test.cpp
  solver/options_test.cpp
  solver/nash_certificate_test.cpp
  solver/stationarity_test.cpp
  solver/damping_test.cpp
  solver/time_budget_test.cpp
  solver/game_problem_test.cpp
  solver/game_builder_test.cpp
  solver/lane_swap_test.cpp
  solver/stall_escape_test.cpp
)
flinq_add_test(flat_test
  flat/flat_models_test.cpp
  flat/flat_joint_dynamics_test.cpp
  flat/transformed_cost_test.cpp
  flat/flat_game_test.cpp
)
flinq_add_test(flat_games_test flat/untuned_games_test.cpp)
target_link_libraries(flat_games_test PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(flat_games_test
                           PRIVATE FLINQ_UNTUNED_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios/untuned")
flinq_add_test(scenarios_test
  scenarios/loader_test.cpp
  scenarios/circle_crossing_test.cpp
  scenarios/lq_scenario_test.cpp
  scenarios/loader_limits_test.cpp
)
target_link_libraries(scenarios_test PRIVATE nlohmann_json::nlohmann_json)
add_test(NAME scenario_schema COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/validate_schema.py
                                      ${PROJECT_SOURCE_DIR})
flinq_add_test(experiments_test
  experiments/solve_test.cpp
  experiments/bundled_games_test.cpp
  experiments/sweep_test.cpp
  experiments/certificate_games_test.cpp
  experiments/monte_carlo_test.cpp
  experiments/perturbed_starts_test.cpp
  experiments/sweep_statistics_test.cpp
)
target_link_libraries(experiments_test PRIVATE flinq::experiments nlohmann_json::nlohmann_json)
target_link_libraries(experiments_test PRIVATE flinq::report)
flinq_add_test(mpc_test mpc/receding_horizon_test.cpp mpc/simulate_test.cpp)
target_link_libraries(mpc_test PRIVATE flinq::mpc nlohmann_json::nlohmann_json)
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:flinq>)
add_test(NAME cli_simulate
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/simulate_test.sh $<TARGET_FILE:flinq>)
add_test(NAME cli_reproduce
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/reproduce_test.sh $<TARGET_FILE:flinq>)
flinq_add_test(report_test
  report/html_report_test.cpp
  report/solve_report_test.cpp
  report/csv_test.cpp
  report/closed_loop_report_test.cpp
)
target_link_libraries(report_test PRIVATE flinq::report flinq::io nlohmann_json::nlohmann_json)
add_test(NAME report_browser
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report/report_browser_test.sh $<TARGET_FILE:flinq>)
set_tests_properties(report_browser PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
add_test(NAME report_closed_loop_browser
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report/closed_loop_browser_test.sh $<TARGET_FILE:flinq>)
set_tests_properties(report_closed_loop_browser PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
add_subdirectory(fuzz)
add_subdirectory(packaging)
