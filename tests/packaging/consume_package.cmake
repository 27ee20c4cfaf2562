# Builds examples/cpp, a project of its own, against flinq's package config and runs its
# programs: the check that `find_package(flinq)` works for a user (README.md, "Use flinq from
# your own CMake project"). Run by CTest as
#   cmake -DMODE=install|build_tree -DFLINQ_BUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=...
#         -DCXX_COMPILER=... [-DCXX_LAUNCHER=...] -DBUILD_TYPE=... -DPROGRAMS=a,b -P this file
# MODE install installs the build (which must be complete) under WORK_DIR and points
# CMAKE_PREFIX_PATH at it; MODE build_tree points flinq_DIR at the build directory itself.

foreach(var MODE FLINQ_BUILD_DIR SOURCE_DIR WORK_DIR CXX_COMPILER BUILD_TYPE PROGRAMS)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "consume_package.cmake: -D${var}=... is required")
  endif()
endforeach()

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT code EQUAL 0)
    message(FATAL_ERROR "${what} failed (${code}):\n${out}")
  endif()
endfunction()

string(REPLACE "," ";" PROGRAMS "${PROGRAMS}")
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/stage/flinq)
if(MODE STREQUAL "install")
  # DESTDIR keeps every file under WORK_DIR, also those with an absolute destination (the
  # Python package goes where the system's python3 looks, outside any --prefix).
  run("cmake --install" ${CMAKE_COMMAND} -E env DESTDIR=${WORK_DIR}/stage
      ${CMAKE_COMMAND} --install ${FLINQ_BUILD_DIR} --prefix /flinq)
  set(find_flinq -DCMAKE_PREFIX_PATH=${prefix})
  set(expected_config_dir ${prefix})
elseif(MODE STREQUAL "build_tree")
  set(find_flinq -Dflinq_DIR=${FLINQ_BUILD_DIR})
  set(expected_config_dir ${FLINQ_BUILD_DIR})
else()
  message(FATAL_ERROR "consume_package.cmake: MODE must be install or build_tree, got ${MODE}")
endif()

set(build ${WORK_DIR}/examples)
set(launcher "")
if(CXX_LAUNCHER)
  set(launcher -DCMAKE_CXX_COMPILER_LAUNCHER=${CXX_LAUNCHER})
endif()
run("configuring examples/cpp" ${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples/cpp -B ${build}
    ${find_flinq} -DCMAKE_CXX_COMPILER=${CXX_COMPILER} ${launcher} -DCMAKE_BUILD_TYPE=${BUILD_TYPE}
    -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_EXPORT_COMPILE_COMMANDS=ON)

# The package found must be the one under test, and its headers the installed ones.
file(STRINGS ${build}/CMakeCache.txt found REGEX "^flinq_DIR:")
string(FIND "${found}" "${expected_config_dir}" at)
if(NOT at GREATER -1)
  message(FATAL_ERROR "find_package(flinq) found ${found}, not the package in ${expected_config_dir}")
endif()
run("building ${PROGRAMS}" ${CMAKE_COMMAND} --build ${build} --target ${PROGRAMS})
if(MODE STREQUAL "install")
  file(READ ${build}/compile_commands.json commands)
  string(FIND "${commands}" "${SOURCE_DIR}/include" at)
  if(at GREATER -1)
    message(FATAL_ERROR "the examples compiled against ${SOURCE_DIR}/include, not the installed headers")
  endif()
endif()

# Each program's exit code (0: converged) and the words that say so.
set(expected_crossing_unicycles "solve: converged" "certificate: certified")
set(expected_receding_horizon "every plan converged")
set(expected_readme_library "solve: converged")
foreach(program IN LISTS PROGRAMS)
  execute_process(COMMAND ${build}/${program} RESULT_VARIABLE code OUTPUT_VARIABLE out
                  ERROR_VARIABLE out)
  message("${program}:\n${out}")
  if(NOT code EQUAL 0)
    message(FATAL_ERROR "${program} exited with ${code}")
  endif()
  foreach(words IN LISTS expected_${program})
    string(FIND "${out}" "${words}" at)
    if(at EQUAL -1)
      message(FATAL_ERROR "${program} did not print \"${words}\"")
    endif()
  endforeach()
  if(NOT expected_${program})
    message(FATAL_ERROR "consume_package.cmake: no expected output for ${program}")
  endif()
endforeach()
