#!/usr/bin/env bash
# Installs flinq's build and test dependencies from Debian 12 packages (run as root).
set -euo pipefail
packages=(cmake g++ make libeigen3-dev libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev
          nlohmann-json3-dev chromium
          # result files (tests/cli/cli_test.sh) and scenario files (the scenario-schema test)
          # are validated against their JSON Schemas (draft 2020-12)
          python3 python3-jsonschema
          # the sanitizer build and the fuzzers: clang, its ASan/UBSan/libFuzzer runtimes,
          # and llvm-symbolizer for readable reports
          clang-14 libclang-rt-14-dev llvm-14)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq "${missing[@]}"
fi
