#!/usr/bin/env bash
# The whole test suite as CI runs it (README.md's test command, .ci/run), in stages that each
# stop the run when they fail:
#   1. the Release build (build/) and every test, validation layers on;
#   2. every libFuzzer target (tests/fuzz) on the same 4000 inputs from seed 1, so that CI sees
#      the same run on every machine (a long run is `bash tests/fuzz/run.sh 600`).
# The sanitizer build (-DROTOWARP_SANITIZE=ON, tests/sanitizer/README.md) is not a stage yet:
# its build and suite take longer than CI's budget on two cores.
set -euo pipefail
cd "$(dirname "$0")/.."
stage() { printf '\n== run_tests: %s (%s)\n' "$1" "$(date -u +%H:%M:%S)"; }

stage "Release build and tests"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2
ctest --test-dir build --output-on-failure -j2

stage "fuzz targets, 4000 inputs each"
FUZZ_RUNS=4000 bash tests/fuzz/run.sh
stage "done"
