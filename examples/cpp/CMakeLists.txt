# A project of your own that uses flinq (README.md, "Use flinq from your own CMake project").
# Configure it against an installed flinq or against flinq's build directory:
#   cmake -S examples/cpp -B build-examples -DCMAKE_PREFIX_PATH=<flinq's install prefix>
#   cmake -S examples/cpp -B build-examples -Dflinq_DIR=<flinq's build directory>
cmake_minimum_required(VERSION 3.25)
project(flinq_examples LANGUAGES CXX)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(flinq 0.1 REQUIRED)

# A game built in code, solved and certified: needs the solver layer only.
add_executable(crossing_unicycles crossing_unicycles.cpp)
target_link_libraries(crossing_unicycles PRIVATE flinq::solver)

# A bundled game replanned in a receding-horizon loop.
add_executable(receding_horizon receding_horizon.cpp)
target_link_libraries(receding_horizon PRIVATE flinq::mpc)
