# examples/cpp, a CMake project of its own, built against flinq's package config: from an
# install of this build (under the test's directory, not the system) and from this build tree.
set(consume_package_args -DFLINQ_BUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER} -DCXX_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
    -DBUILD_TYPE=${CMAKE_BUILD_TYPE})
add_test(NAME package_install
         COMMAND ${CMAKE_COMMAND} ${consume_package_args} -DMODE=install
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install
                 -DPROGRAMS=crossing_unicycles,receding_horizon,readme_library
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consume_package.cmake)
add_test(NAME package_build_tree
         COMMAND ${CMAKE_COMMAND} ${consume_package_args} -DMODE=build_tree
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/build_tree -DPROGRAMS=crossing_unicycles
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consume_package.cmake)
set_tests_properties(package_install package_build_tree PROPERTIES TIMEOUT 120)

# No layer includes a layer above it (docs/architecture.md); the second test shows that the
# check finds each kind of violation in a tree made of them.
add_test(NAME layer_dependencies COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py
                                         ${PROJECT_SOURCE_DIR})
add_test(NAME layer_dependencies_detects_violations
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py
                 ${CMAKE_CURRENT_SOURCE_DIR}/layer_violations)
set_tests_properties(layer_dependencies_detects_violations PROPERTIES PASS_REGULAR_EXPRESSION
  "includes_private.hpp:2: installed header.*includes_solver.cpp:2: core includes flinq/solver.*includes_other_folder.cpp:2: .* is not a file of src/report.*\n3 violation")
