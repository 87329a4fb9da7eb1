#!/usr/bin/env bash
# Builds the consumer project (tests/install/consumer) against the package installed in PREFIX,
# improves MESH with it and with the installed `hexflow improve MESH OUT` (same default
# options), and requires the two outputs to be identical bytes. Also checks that the installed
# CLI reports the CMake project version.
# Arguments: PREFIX SOURCE_DIR MESH VERSION.
set -euo pipefail
prefix=$1; src=$2; mesh=$3; version=$4
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
cmake -S "$src/tests/install/consumer" -B "$work/build" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/build" -j2 >/dev/null
"$work/build/consumer" "$mesh" "$work/library.vtk"
"$prefix/bin/hexflow" improve "$mesh" "$work/cli.vtk" --quiet
if ! cmp "$work/library.vtk" "$work/cli.vtk"; then
  echo "the consumer's mesh differs from hexflow improve's" >&2
  exit 1
fi
echo "consumer output equals hexflow improve output: $(wc -c <"$work/cli.vtk") bytes"
got=$("$prefix/bin/hexflow" --version)
if [ "$got" != "hexflow $version" ]; then
  echo "hexflow --version printed '$got', expected 'hexflow $version'" >&2
  exit 1
fi
