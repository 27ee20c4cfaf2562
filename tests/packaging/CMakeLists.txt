# examples/cpp, a CMake project of its own, built against flinq's package config: from an
# install of this build (under the test's directory, not the system) and from this build tree.
set(consume_package_args -DFLINQ_BUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER} -DCXX_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
    -DBUILD_TYPE=${CMAKE_BUILD_TYPE})
add_test(NAME package_install
         COMMAND ${CMAKE_COMMAND} ${consume_package_args} -DMODE=install
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install
                 -DPROGRAMS=crossing_unicycles,receding_horizon
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consume_package.cmake)
add_test(NAME package_build_tree
         COMMAND ${CMAKE_COMMAND} ${consume_package_args} -DMODE=build_tree
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/build_tree -DPROGRAMS=crossing_unicycles
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consume_package.cmake)
set_tests_properties(package_install package_build_tree PROPERTIES TIMEOUT 120)
