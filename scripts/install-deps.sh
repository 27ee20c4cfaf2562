#!/usr/bin/env bash
# Installs flinq's dependencies from Debian 12 packages (run as root).
#   bash scripts/install-deps.sh          everything: build, tests, Python module, sanitizers
#   bash scripts/install-deps.sh --main   only what building flinq and `flinq reproduce` need
set -euo pipefail
case "${1:-}" in
  "" | --main) ;;
  *) echo "usage: bash scripts/install-deps.sh [--main]" >&2; exit 2 ;;
esac
packages=(cmake g++ make ninja-build libeigen3-dev libcli11-dev nlohmann-json3-dev)
if [ "${1:-}" != "--main" ]; then
  packages+=(libgtest-dev libgmock-dev libbenchmark-dev chromium
             # result files (tests/cli/cli_test.sh) and scenario files (the scenario-schema
             # test) are validated against their JSON Schemas (draft 2020-12)
             python3-jsonschema
             # the Python module and its tests (docs/python.md)
             pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib
             # the sanitizer build and the fuzzers: clang, its ASan/UBSan/libFuzzer runtimes,
             # and llvm-symbolizer for readable reports
             clang-14 libclang-rt-14-dev llvm-14
             # the coverage report (scripts/coverage.sh, docs/testing.md)
             gcovr)
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq "${missing[@]}"
fi
