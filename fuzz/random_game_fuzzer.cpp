// SPDX-License-Identifier: BSD-3-Clause
// libFuzzer entry point: a violated property aborts, so libFuzzer keeps the input.
#include <cstdio>
#include <cstdlib>

#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string failure = flinq::fuzz::CheckRandomGame(data, size);
  if (!failure.empty()) {
    std::fprintf(stderr, "flinq fuzz failure: %s\n", failure.c_str());
    std::abort();
  }
  return 0;
}
