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

# README.md's "Using the library" snippet as written, its statements in a main() that prints
# the solve's status: the README's code must compile and solve (test package_install).
set(readme ${CMAKE_CURRENT_SOURCE_DIR}/../../README.md)
if(EXISTS ${readme})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${readme})
  file(READ ${readme} text)
  string(FIND "${text}" "## Using the library" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "${readme} has no section \"## Using the library\"")
  endif()
  string(SUBSTRING "${text}" ${at} -1 text)
  string(FIND "${text}" "```cpp\n" open)
  if(open EQUAL -1)
    message(FATAL_ERROR "${readme}: no ```cpp block under \"## Using the library\"")
  endif()
  math(EXPR open "${open} + 7")
  string(SUBSTRING "${text}" ${open} -1 text)
  string(FIND "${text}" "```" close)
  string(SUBSTRING "${text}" 0 ${close} snippet)
  string(REGEX MATCHALL "#include [^\n]*\n" includes "${snippet}")
  string(REPLACE ";" "" includes "${includes}")
  string(REGEX REPLACE "#include [^\n]*\n" "" body "${snippet}")
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/readme_library.cpp
       "// Generated from README.md by examples/cpp/CMakeLists.txt.\n${includes}"
       "#include <iostream>\n#include <memory>\n#include <vector>\n\nint main() {\n${body}"
       "  std::cout << \"solve: \" << flinq::ToString(r.status) << \"\\n\";\n"
       "  return r.converged() ? 0 : 1;\n}\n")
  add_executable(readme_library ${CMAKE_CURRENT_BINARY_DIR}/readme_library.cpp)
  target_link_libraries(readme_library PRIVATE flinq::solver)
endif()
