#!/usr/bin/env bash
# The whole test suite as CI runs it (README.md's test command, .ci/run), in stages that each
# stop the run when they fail:
#   1. the sanitizer build (build-san/: AddressSanitizer, UndefinedBehaviorSanitizer,
#      LeakSanitizer, assertions on; tests/sanitizer/README.md) and every test under it, with
#      the validation layers on;
#   2. every libFuzzer target (tests/fuzz) on the same 4000 inputs from seed 1, so that CI sees
#      the same run on every machine (a long run is `bash tests/fuzz/run.sh 600`).
# One build, not a Release build besides: on two cores the Release build and its suite took
# another 6.5 minutes (CI of b0e5007), which would put CI over its 15. The Release build is
# README.md's main job; its suite is `ctest --test-dir build -j2` after that.
set -euo pipefail
cd "$(dirname "$0")/.."
stage() { printf '\n== run_tests: %s (%s)\n' "$1" "$(date -u +%H:%M:%S)"; }

stage "sanitizer build"
cmake -S . -B build-san -DROTOWARP_SANITIZE=ON
cmake --build build-san -j2
stage "every test under the sanitizers"
ctest --test-dir build-san --output-on-failure -j2

stage "fuzz targets, 4000 inputs each"
FUZZ_RUNS=4000 bash tests/fuzz/run.sh
stage "done"
