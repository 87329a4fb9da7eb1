#!/usr/bin/env bash
# Sets HexFlow up on Debian 12: installs the Debian packages that are missing (apt-get update only
# when something is missing), then configures and builds everything (library, hexflow, tests,
# benchmarks) in build/ (Release). Safe to run again: it rebuilds only what changed.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(g++ cmake make pkg-config
  libeigen3-dev libceres-dev libopenmesh-dev catch2 libcli11-dev nlohmann-json3-dev libfmt-dev
  # real readers that the interoperability tests check our files against
  python3 python3-meshio python3-vtk9 gmsh
  # the libFuzzer harnesses of the readers (scripts/fuzz.sh): clang, its fuzzer and sanitizer
  # runtimes, and its OpenMP
  clang libclang-rt-14-dev libomp-dev)

missing=()
for p in "${PACKAGES[@]}"; do
  [[ $p == \#* ]] && continue
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing missing Debian packages: ${missing[*]}" >&2
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

JOBS=${HEXFLOW_JOBS:-$(nproc)}
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$JOBS"
