#!/usr/bin/env bash
# Builds the library, hexflow and the tests with AddressSanitizer and UndefinedBehaviorSanitizer
# (clang, RelWithDebInfo at -O1, -DHEXFLOW_WERROR=ON: any warning of clang fails the build) in
# build-asan/ and runs ctest there. Any finding fails its test: UBSan aborts on the first report
# (-fno-sanitize-recover), and a finding in a hexflow run started by a test exits with code 86
# (ASan) or 87 (UBSan), which no test expects.
# Extra arguments go to ctest (e.g. -R metrics). The benchmarks are not built.
set -euo pipefail
cd "$(dirname "$0")/.."

JOBS=${HEXFLOW_JOBS:-$(nproc)}
SAN="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)

# clang++ (Debian's clang 14, scripts/setup.sh), whose OpenMP is LLVM's libomp (libomp-dev). The
# project enables only CXX, so no C compiler is set. A build-asan/ configured earlier with another
# compiler (gcc before) is configured anew: CMake cannot switch the compiler of a cache.
if [ -f build-asan/CMakeCache.txt ] &&
   ! grep -q '^CMAKE_CXX_COMPILER:[A-Z]*=.*clang++$' build-asan/CMakeCache.txt; then
  rm -rf build-asan/CMakeCache.txt build-asan/CMakeFiles
fi
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER=clang++ -DHEXFLOW_WERROR=ON \
  -DCMAKE_CXX_FLAGS="$SAN" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g -DNDEBUG" \
  -DCMAKE_EXE_LINKER_FLAGS="$SAN" -DCMAKE_SHARED_LINKER_FLAGS="$SAN" \
  -DHEXFLOW_BUILD_BENCH=OFF -DHEXFLOW_BUILD_PYTHON=OFF "${launcher[@]}" >/dev/null
nice -n 10 cmake --build build-asan -j"$JOBS"

# Leak checking is on. The OpenMP thread pools (clang's libomp, and libgomp, which Debian's
# libceres brings along) are still reachable at exit, which LeakSanitizer does not report; should
# a libomp or libgomp frame show up as a leak, add leak:libomp (leak:libgomp) to a suppressions
# file (LSAN_OPTIONS=suppressions=...) rather than turning detect_leaks off.
export ASAN_OPTIONS="exitcode=86:abort_on_error=0:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
export UBSAN_OPTIONS="exitcode=87:halt_on_error=1:print_stacktrace=1"
# The downstream-project install test builds a separate project against the installed package;
# it checks packaging, not memory, and is run by the normal build.
# Not here: the slow label (the same code paths as faster tests, minutes under ASan), the
# install tests (packaging), the memory and time limits of the bad-input replay (ASan's own
# memory and speed; the readers are fuzzed under ASan by scripts/fuzz.sh instead).
# Nor the tests of Ceres' GradientChecker: its ProbeResults hold Eigen matrices allocated inside
# Debian's libceres (built without ASan, where Eigen relies on malloc's 16-byte alignment) and
# freed in the test (built with ASan, where Eigen 3.4 switches to its own aligned allocator when
# __SANITIZE_ADDRESS__ is defined): ASan reports the mismatch as a heap-buffer-overflow in
# handmade_aligned_free. gcc defines that macro with -fsanitize=address; clang 14 does not (it
# answers __has_feature(address_sanitizer) instead), so with clang 14 Eigen keeps plain malloc
# on both sides and these tests pass here, but a compiler that defines the macro brings the
# mismatch back. The energies they check run under ASan in every optimiser test.
ctest --test-dir build-asan --output-on-failure -j2 -LE slow -E '^install\.|< 2 s CPU, < 200 MB|GradientChecker' "$@"
