#!/usr/bin/env bash
# Fuzzes every mesh reader with libFuzzer (ASan + UBSan) for SECONDS each (default 60):
#   scripts/fuzz.sh [SECONDS]
# Configures a clang build in build-fuzz/ (CC=clang CXX=clang++, -DHEXFLOW_FUZZ=ON, -Werror),
# builds the harnesses of tests/fuzz/ and runs each on a copy of its seed corpus (tests/fuzz/corpus/<format>/,
# grown in build-fuzz/corpus/<format>/ from run to run). Fails (exit 1) when a harness finds a
# crash, a sanitizer report, a leak (but those of tests/fuzz/lsan.supp), a timeout or an out-of-memory input; the input is left in
# build-fuzz/findings/<format>/ (replay it with build-fuzz/tests/fuzz/fuzz_<format> FILE).
# Environment: HEXFLOW_JOBS (build jobs, default nproc), HEXFLOW_FUZZ_FORMATS (default all).
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH=${1:-60}
FORMATS=${HEXFLOW_FUZZ_FORMATS:-"vtk vtu gmsh medit mfem off ply obj inp exodus"}
JOBS=${HEXFLOW_JOBS:-$(nproc)}
B=build-fuzz

CC=clang CXX=clang++ cmake -S . -B "$B" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHEXFLOW_FUZZ=ON -DHEXFLOW_WERROR=ON \
  -DHEXFLOW_BUILD_TESTS=OFF -DHEXFLOW_BUILD_BENCH=OFF >/dev/null
targets=()
for f in $FORMATS; do targets+=("fuzz_$f"); done
cmake --build "$B" -j"$JOBS" --target "${targets[@]}"

# Leaks inside libraries we cannot change are suppressed, each named with its reason.
export LSAN_OPTIONS="suppressions=$PWD/tests/fuzz/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
status=0
for f in $FORMATS; do
  corpus="$B/corpus/$f"
  findings="$B/findings/$f"
  mkdir -p "$corpus" "$findings"
  cp -n tests/fuzz/corpus/"$f"/* "$corpus"/ 2>/dev/null || true
  log="$B/fuzz_$f.log"
  echo "fuzz: $f for ${SECONDS_EACH}s" >&2
  if "$B/tests/fuzz/fuzz_$f" "$corpus" -max_total_time="$SECONDS_EACH" -rss_limit_mb=2048 \
      -malloc_limit_mb=2048 -max_len=65536 -timeout=10 -print_final_stats=1 \
      -artifact_prefix="$findings/" >"$log" 2>&1; then
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
    echo "fuzz: $f: no finding in $runs runs" >&2
  else
    echo "fuzz: $f: FOUND a failing input (see $log and $findings/)" >&2
    tail -40 "$log" >&2
    status=1
  fi
done
exit $status
