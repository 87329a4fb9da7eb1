#!/usr/bin/env bash
# Sets HexFlow up on Debian 12: installs the Debian packages that are missing (apt-get update only
# when something is missing), then configures and builds everything (library, hexflow, tests,
# benchmarks, the Python module) in build/ (Release), and makes `import hexflow` work for the
# system's python3 (/usr/bin/python3) from any folder: a file hexflow.pth in its site-packages
# (/usr/local/lib/python3.11/dist-packages) puts build/python on sys.path. Safe to run again: it
# rebuilds only what changed.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(g++ cmake make pkg-config
  libeigen3-dev libceres-dev libopenmesh-dev catch2 libcli11-dev nlohmann-json3-dev libfmt-dev
  # real readers that the interoperability tests check our files against
  python3 python3-meshio python3-vtk9 gmsh
  # headless Chromium renders the HTML report of `compare` in its screenshot test
  chromium
  # Exodus II (mesh/io/exodus.cpp) and meshio's Exodus reader (netCDF4)
  libexodusii-dev libnetcdf-dev python3-netcdf4
  # the Python module hexflow (python/) and its tests
  python3-dev pybind11-dev python3-pybind11 python3-numpy python3-pytest
  # clang, for the libFuzzer harnesses of the readers (scripts/fuzz.sh) and the ASan + UBSan
  # -Werror build (scripts/sanitize.sh): clang (clang++), its fuzzer and sanitizer runtimes, and
  # its OpenMP (libomp-dev: LLVM's omp.h and libomp)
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

# import hexflow: build/python holds the package (python/CMakeLists.txt); point the system
# python3's site-packages at it.
PY=/usr/bin/python3
if [ -f build/python/hexflow/__init__.py ]; then
  site=$("$PY" -c "import site; print(site.getsitepackages()[0])")
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO mkdir -p "$site"
  echo "$(pwd)/build/python" | $SUDO tee "$site/hexflow.pth" >/dev/null
  "$PY" -c "import hexflow" && echo "setup: import hexflow works for $PY (via $site/hexflow.pth)" >&2
  first=$(command -v python3 || true)
  if [ -n "$first" ] && [ "$(readlink -f "$first")" != "$(readlink -f "$PY")" ] &&
     ! "$first" -c "import hexflow" 2>/dev/null; then
    echo "setup: note: python3 on PATH is $first, not $PY; run the module with $PY" >&2
  fi
fi
