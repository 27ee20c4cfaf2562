cmake_minimum_required(VERSION 3.25)
project(flinq VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Iterative LQ games, with and without feedback linearization")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FLINQ_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FLINQ_BUILD_BENCHMARKS "Build the Google Benchmark programs in bench/" OFF)
option(FLINQ_CHECK_MALLOC "Make Eigen assert on heap allocation inside hot loops" OFF)
option(FLINQ_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(FLINQ_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FLINQ_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang, with FLINQ_SANITIZE)" OFF)
option(FLINQ_NATIVE_ARCH "Compile for the building machine's CPU (-march=native): AVX/FMA kernels" ON)

include(GNUInstallDirs)
include(cmake/FlinqTarget.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)

flinq_add_library(core
  src/core/game_dims.cpp
  src/core/jacobian_sparsity.cpp
  src/core/percentile.cpp
  src/core/thread_clock.cpp
)
target_link_libraries(flinq_core PUBLIC Eigen3::Eigen)
# PUBLIC: Eigen's alignment of fixed-size members depends on the instruction set, so every
# translation unit that shares flinq types must be compiled for the same one. AVX-512 is left
# out: the per-stage matrices are too small to gain from it, and GCC 12 warns falsely
# (-Wmaybe-uninitialized) inside Eigen's AVX-512 kernels.
if(FLINQ_NATIVE_ARCH)
  target_compile_options(flinq_core PUBLIC -march=native -mno-avx512f)
endif()
if(FLINQ_CHECK_MALLOC)
  target_compile_definitions(flinq_core PUBLIC EIGEN_RUNTIME_NO_MALLOC)
endif()

flinq_add_library(models
  src/models/control_affine_dynamics.cpp
  src/models/unicycle_4d.cpp
  src/models/car_6d.cpp
  src/models/linear_dynamics.cpp
  src/models/discretization.cpp
  src/models/discrete_dynamics.cpp
  src/models/joint_dynamics.cpp
)
target_link_libraries(flinq_models PUBLIC flinq::core)

flinq_add_library(costs
  src/costs/polyline.cpp
  src/costs/cost_term.cpp
  src/costs/player_cost.cpp
  src/costs/basic_terms.cpp
  src/costs/geometric_terms.cpp
)
target_link_libraries(flinq_costs PUBLIC flinq::core)

flinq_add_library(lq
  src/lq/lq_game.cpp
  src/lq/lq_game_solver.cpp
)
target_link_libraries(flinq_lq PUBLIC flinq::costs)
# The textbook dense solver, the tests' independent check of LqGameSolver: a target of its own,
# so that the CLI (`--target flinq`, README's main job) does not compile it.
flinq_add_library(lq_dense src/lq/dense_lq_game_solver.cpp)
target_link_libraries(flinq_lq_dense PUBLIC flinq::lq)

flinq_add_library(solver
  src/solver/game_builder.cpp
  src/solver/game_problem.cpp
  src/solver/ilq_options.cpp
  src/solver/ilq_results.cpp
  src/solver/ilq_solver.cpp
  src/solver/nash_certificate.cpp
  src/solver/stationarity.cpp
)
target_link_libraries(flinq_solver PUBLIC flinq::models flinq::costs flinq::lq)

flinq_add_library(flat
  src/flat/flat_model.cpp
  src/flat/flat_unicycle_4d.cpp
  src/flat/flat_car_6d.cpp
  src/flat/flat_joint_dynamics.cpp
  src/flat/flat_models.cpp
  src/flat/transformed_cost.cpp
  src/flat/flat_game.cpp
  src/flat/flat_state_distance.cpp
)
target_link_libraries(flinq_flat PUBLIC flinq::solver)

find_package(nlohmann_json 3.10 REQUIRED)

# The bundled games are compiled in, so `flinq solve intersection` works from any directory.
set(FLINQ_SCENARIO_FILES intersection overtaking roundabout two_unicycles)
set(FLINQ_BUNDLED_ENTRIES "")
foreach(name IN LISTS FLINQ_SCENARIO_FILES)
  set(file ${PROJECT_SOURCE_DIR}/scenarios/${name}.json)
  file(READ ${file} text)
  string(APPEND FLINQ_BUNDLED_ENTRIES "      {\"${name}\", R\"flinq_json(${text})flinq_json\"},\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${file})
endforeach()
configure_file(cmake/bundled_scenarios.cpp.in ${PROJECT_BINARY_DIR}/generated/bundled_scenarios.cpp
               @ONLY)

flinq_add_library(scenarios
  src/scenarios/two_unicycles.cpp
  src/scenarios/circle_crossing.cpp
  src/scenarios/scenario_loader.cpp
  src/scenarios/json_reader.cpp
  src/scenarios/model_registry.cpp
  src/scenarios/term_registry.cpp
  src/scenarios/solver_options.cpp
  src/scenarios/relative_quadratic_cost.cpp
  src/scenarios/game_assembly.cpp
  src/scenarios/bundled.cpp
  ${PROJECT_BINARY_DIR}/generated/bundled_scenarios.cpp
)
target_link_libraries(flinq_scenarios PUBLIC flinq::flat PRIVATE nlohmann_json::nlohmann_json)

# The sweep files' CSV columns and reader, shared by their writers and the report.
flinq_add_library(io
  src/io/csv.cpp
  src/io/text_file.cpp
  src/io/json_file.cpp
)
target_link_libraries(flinq_io PUBLIC flinq::core nlohmann_json::nlohmann_json)

flinq_add_library(experiments
  src/experiments/solve.cpp
  src/experiments/quality.cpp
  src/experiments/sweep.cpp
  src/experiments/monte_carlo.cpp
  src/experiments/campaign.cpp
  src/experiments/road.cpp
)
find_package(Threads REQUIRED)
target_link_libraries(flinq_experiments PRIVATE Threads::Threads)
target_link_libraries(flinq_experiments PUBLIC flinq::scenarios nlohmann_json::nlohmann_json)
target_link_libraries(flinq_experiments PRIVATE flinq::io)

# Receding-horizon game planning and its closed-loop simulation (docs/mpc.md).
flinq_add_library(mpc
  src/mpc/receding_horizon.cpp
  src/mpc/closed_loop.cpp
  src/mpc/mpc_json.cpp
  src/mpc/rollout.cpp
  src/mpc/saved_solve.cpp
  src/mpc/simulate.cpp
  src/mpc/simulate_json.cpp
)
target_link_libraries(flinq_mpc PUBLIC flinq::experiments PRIVATE flinq::io Threads::Threads
                      nlohmann_json::nlohmann_json)
install(TARGETS flinq_mpc EXPORT flinqTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})

# The report's page (style, scripts) and the paper's numbers are files under assets/report/,
# compiled in like the bundled games: C++ writes only the data.
set(FLINQ_REPORT_ASSET_FILES report.css common.js road.js plots.js sweep.js solve.js main.js
    paper.json closed_loop.js)
set(FLINQ_REPORT_ASSET_ENTRIES "")
foreach(name IN LISTS FLINQ_REPORT_ASSET_FILES)
  set(file ${PROJECT_SOURCE_DIR}/assets/report/${name})
  file(READ ${file} text)
  string(FIND "${text}" ")flinq_asset" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "${file} contains ')flinq_asset', the end of its raw string literal")
  endif()
  string(APPEND FLINQ_REPORT_ASSET_ENTRIES "      {\"${name}\", R\"flinq_asset(${text})flinq_asset\"},\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${file})
endforeach()
configure_file(cmake/report_assets.cpp.in ${PROJECT_BINARY_DIR}/generated/report_assets.cpp @ONLY)

# The report reads sweep directories and result files only: it needs no solver.
flinq_add_library(report
  src/report/html_report.cpp
  src/report/closed_loop_report.cpp
  src/report/html_text.cpp
  src/report/json_read.cpp
  src/report/paper.cpp
  src/report/solve_report.cpp
  src/report/road.cpp
  src/report/sweep_html.cpp
  src/report/sweep_reader.cpp
  ${PROJECT_BINARY_DIR}/generated/report_assets.cpp
)
target_include_directories(flinq_report PRIVATE ${PROJECT_SOURCE_DIR}/src/report)
target_link_libraries(flinq_report PUBLIC flinq::core PRIVATE flinq::io nlohmann_json::nlohmann_json)

add_executable(flinq
  apps/flinq/main.cpp
  apps/flinq/solve_command.cpp
  apps/flinq/result_output.cpp
  apps/flinq/shared_flags.cpp
  apps/flinq/reproduce_command.cpp
  apps/flinq/sweep_command.cpp
  apps/flinq/report_command.cpp
  apps/flinq/mpc_command.cpp
  apps/flinq/simulate_command.cpp
)
target_link_libraries(flinq PRIVATE flinq::experiments flinq::report CLI11::CLI11)
target_link_libraries(flinq PRIVATE flinq::mpc)
flinq_set_warnings(flinq)
target_compile_definitions(flinq PRIVATE FLINQ_VERSION="${PROJECT_VERSION}")
# The CLI's own code parses flags and prints what the libraries computed, once per command; at
# -O3 CLI11's header-only code alone costs each of its files about 5 s of CPU (README's main
# job). -O1 keeps the warnings that need the optimizer's analysis.
target_compile_options(flinq PRIVATE $<$<CONFIG:Release>:-O1>)

install(TARGETS flinq_core flinq_models flinq_costs flinq_lq flinq_lq_dense flinq_solver flinq_flat flinq_scenarios flinq_io flinq_experiments flinq_report
        EXPORT flinqTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS flinq RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/flinq DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT flinqTargets NAMESPACE flinq:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/flinq)
# The same targets for a project that uses the build tree: -Dflinq_DIR=<this build directory>
# finds flinqConfig.cmake below, which includes this file beside it.
export(EXPORT flinqTargets NAMESPACE flinq:: FILE ${PROJECT_BINARY_DIR}/flinqTargets.cmake)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/flinqConfig.cmake.in
  ${PROJECT_BINARY_DIR}/flinqConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/flinq)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/flinqConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/flinqConfig.cmake ${PROJECT_BINARY_DIR}/flinqConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/flinq)

if(FLINQ_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FLINQ_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(FLINQ_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
# The Python module (python/, docs/python.md). AUTO builds it when a Python 3 with NumPy and
# pybind11 are found, ON requires them.
set(FLINQ_BUILD_PYTHON AUTO CACHE STRING "Build the Python module: AUTO, ON or OFF")
if(FLINQ_BUILD_PYTHON)
  add_subdirectory(python)
endif()
