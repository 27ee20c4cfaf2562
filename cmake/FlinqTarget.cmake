# Helpers shared by every flinq target: warnings, sanitizers, and one library per layer.

function(flinq_set_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
    if(FLINQ_WARNINGS_AS_ERRORS)
      target_compile_options(${target} PRIVATE -Werror)
    endif()
  endif()
  if(FLINQ_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                             -fno-sanitize-recover=all)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
  # Coverage feedback for libFuzzer in every target, so that it sees the library's branches;
  # the sanitizer runtime provides the callbacks in the binaries that are not fuzzers.
  if(FLINQ_BUILD_FUZZERS)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endfunction()

# flinq_add_library(<layer> sources...) defines flinq_<layer> and its alias flinq::<layer>.
function(flinq_add_library layer)
  add_library(flinq_${layer} ${ARGN})
  add_library(flinq::${layer} ALIAS flinq_${layer})
  set_target_properties(flinq_${layer} PROPERTIES EXPORT_NAME ${layer})
  target_include_directories(flinq_${layer} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(flinq_${layer} PUBLIC cxx_std_17)
  flinq_set_warnings(flinq_${layer})
  if(FLINQ_SANITIZE)
    target_link_options(flinq_${layer} INTERFACE -fsanitize=address,undefined)
  endif()
endfunction()
