# The Python package flinq (docs/python.md): the pure-Python flinq/ around the pybind11
# extension flinq._flinq, laid out in ${build}/python/flinq so that PYTHONPATH=build/python
# imports it from the build tree.

if(FLINQ_BUILD_PYTHON STREQUAL "AUTO")
  # An ASan-instrumented extension cannot be loaded into an uninstrumented python.
  if(FLINQ_SANITIZE)
    message(STATUS "Python module: off (FLINQ_SANITIZE)")
    return()
  endif()
  set(requirement QUIET)
else()
  set(requirement REQUIRED)
endif()

# The python3 first on PATH may lack NumPy (e.g. a pyenv shim ahead of Debian's): take the
# first interpreter that imports it, or check the one given with -DPython3_EXECUTABLE.
if(Python3_EXECUTABLE)
  set(candidates ${Python3_EXECUTABLE})
else()
  set(candidates python3 /usr/bin/python3)
endif()
unset(python_with_numpy)
foreach(candidate IN LISTS candidates)
  find_program(python_candidate NAMES ${candidate} NO_CACHE)
  if(python_candidate)
    execute_process(COMMAND ${python_candidate} -c "import numpy"
                    RESULT_VARIABLE numpy_missing OUTPUT_QUIET ERROR_QUIET)
    if(NOT numpy_missing)
      set(python_with_numpy ${python_candidate})
      break()
    endif()
  endif()
  unset(python_candidate)
endforeach()
if(NOT python_with_numpy)
  string(JOIN " or " tried ${candidates})
  set(message "Python module: no ${tried} that imports NumPy (Debian: python3-numpy)")
  if(requirement STREQUAL "REQUIRED")
    message(FATAL_ERROR "${message}")
  endif()
  message(STATUS "${message}")
  return()
endif()
set(Python3_EXECUTABLE ${python_with_numpy} CACHE FILEPATH "The Python of flinq's module")
find_package(Python3 3.9 COMPONENTS Interpreter Development.Module ${requirement})
find_package(pybind11 2.6 CONFIG ${requirement})
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "Python module: off (needs python3-dev and pybind11-dev)")
  return()
endif()
message(STATUS "Python module: on, for ${Python3_EXECUTABLE} (${Python3_VERSION})")

# The extension is a shared library: the static layers it links must be position independent
# (every library of the top directory, so that a new layer needs no line here).
get_property(layers DIRECTORY ${PROJECT_SOURCE_DIR} PROPERTY BUILDSYSTEM_TARGETS)
foreach(layer IN LISTS layers)
  get_target_property(type ${layer} TYPE)
  if(type STREQUAL "STATIC_LIBRARY")
    set_target_properties(${layer} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  endif()
endforeach()

set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/flinq)
# NO_EXTRAS: no LTO or stripping; the solver, in the static libraries, is compiled as for the CLI.
pybind11_add_module(_flinq NO_EXTRAS src/module.cpp src/solve_glue.cpp src/planner_glue.cpp)
target_link_libraries(_flinq PRIVATE flinq::experiments flinq::mpc)
flinq_set_warnings(_flinq)
set_target_properties(_flinq PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})

set(package_files __init__.py builder.py _flinq.pyi py.typed)
set(copied_files "")
foreach(file IN LISTS package_files)
  add_custom_command(OUTPUT ${package_dir}/${file}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/flinq/${file}
            ${package_dir}/${file}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/flinq/${file})
  list(APPEND copied_files ${package_dir}/${file})
endforeach()
add_custom_target(flinq_python_package ALL DEPENDS ${copied_files})
add_dependencies(_flinq flinq_python_package)

# Where this interpreter looks for packages; relative to the prefix when it lies under it,
# so that `cmake --install build --prefix DIR` moves it along.
execute_process(COMMAND ${Python3_EXECUTABLE} -c
                        "import sysconfig; print(sysconfig.get_path('platlib'))"
                OUTPUT_VARIABLE site_dir OUTPUT_STRIP_TRAILING_WHITESPACE)
cmake_path(IS_PREFIX CMAKE_INSTALL_PREFIX "${site_dir}" NORMALIZE site_under_prefix)
if(site_under_prefix)
  cmake_path(RELATIVE_PATH site_dir BASE_DIRECTORY ${CMAKE_INSTALL_PREFIX})
endif()
set(FLINQ_PYTHON_INSTALL_DIR ${site_dir} CACHE PATH "Where cmake --install puts the flinq package")
install(TARGETS _flinq LIBRARY DESTINATION ${FLINQ_PYTHON_INSTALL_DIR}/flinq)
list(TRANSFORM package_files PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/flinq/)
install(FILES ${package_files} DESTINATION ${FLINQ_PYTHON_INSTALL_DIR}/flinq)

if(FLINQ_BUILD_TESTS)
  # pytest exits with 5 when it collected no test: a failure here, as any nonzero exit.
  add_test(NAME python
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_property(TEST python PROPERTY ENVIRONMENT PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}
               FLINQ_CLI=$<TARGET_FILE:flinq> FLINQ_SOURCE_DIR=${PROJECT_SOURCE_DIR})
  set_tests_properties(python PROPERTIES TIMEOUT 600)
endif()
