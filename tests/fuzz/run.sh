#!/usr/bin/env bash
# Builds the fuzz targets (tests/fuzz/CMakeLists.txt, in build-fuzz/) and runs each for
# SECONDS (default 15) on a scratch copy of its seed corpus, so the committed corpus never grows.
# Exits non-zero on any finding: a crash, an uncaught exception, an ASan/UBSan/LSan report, a
# timeout (an input over 10 s) or running out of memory; the input is kept under
# build-fuzz/findings/<target>/.
#   usage: tests/fuzz/run.sh [SECONDS] [TARGET...]
# With FUZZ_RUNS=N in the environment each target instead runs exactly N inputs from seed 1:
# the same inputs on every machine, as CI wants (tools/run_tests.sh).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
seconds="${1:-15}"
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(drawing motion image flo)
build="$root/build-fuzz"

cmake -S "$root/tests/fuzz" -B "$build" -DCMAKE_CXX_COMPILER="${CXX_FUZZ:-clang++-14}" >/dev/null
cmake --build "$build" -j"$(nproc)" >/dev/null

scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
status=0
for t in "${targets[@]}"; do
  corpus="$scratch/$t"
  findings="$build/findings/$t"
  mkdir -p "$findings"
  cp -r "$root/tests/fuzz/corpus/$t" "$corpus"
  dict=()
  [ -f "$root/tests/fuzz/$t.dict" ] && dict=(-dict="$root/tests/fuzz/$t.dict")
  budget=(-max_total_time="$seconds")
  [ -n "${FUZZ_RUNS:-}" ] && budget=(-runs="$FUZZ_RUNS" -seed=1)
  echo "== fuzz_$t: ${budget[*]}"
  if ! "$build/fuzz_$t" "$corpus" "${dict[@]}" "${budget[@]}" -timeout=10 -rss_limit_mb=2048 \
      -print_final_stats=1 -artifact_prefix="$findings/" >"$scratch/$t.log" 2>&1; then
    status=1
    tail -n 60 "$scratch/$t.log"
    echo "!! fuzz_$t: finding, input kept in $findings/"
  else
    grep -E '^stat::(number_of_executed_units|peak_rss_mb)|^Done' "$scratch/$t.log" || true
  fi
done
exit $status
