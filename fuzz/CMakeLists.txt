# libFuzzer targets (clang only). Each links the property check of fuzz_targets.hpp, which
# tests/fuzz also replays on every kept input in any build.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FLINQ_BUILD_FUZZERS needs clang (libFuzzer), e.g. "
                      "-DCMAKE_CXX_COMPILER=clang++-14; got ${CMAKE_CXX_COMPILER_ID}")
endif()
if(NOT FLINQ_SANITIZE)
  message(FATAL_ERROR "FLINQ_BUILD_FUZZERS needs FLINQ_SANITIZE=ON: a fuzzer without "
                      "AddressSanitizer and UBSan misses most of what it is for")
endif()

# flinq_add_fuzzer(<name> <check source>): the binary fuzz_<name>. Its corpora are read from
# the source tree (scripts/ci-fuzz.sh): fuzz/seeds/<name>, fuzz/corpus-regressions/<name>, and
# for the loader scenarios/.
function(flinq_add_fuzzer name check_source)
  add_executable(fuzz_${name} ${name}_fuzzer.cpp ${check_source})
  target_link_libraries(fuzz_${name} PRIVATE flinq::scenarios flinq::lq_dense nlohmann_json::nlohmann_json)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  flinq_set_warnings(fuzz_${name})
endfunction()

flinq_add_fuzzer(scenario_loader scenario_loader_target.cpp)
flinq_add_fuzzer(random_game random_game_target.cpp)
