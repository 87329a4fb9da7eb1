#!/bin/sh
# gmsh's all-hex meshes of the CAD-like parts in bench/geo/ (a stepped torus, a bent pipe, a
# flange with holes), made with gmsh -3 -setnumber Mesh.SubdivisionAlgorithm 2 -setnumber
# Mesh.RecombineAll 1, then bench/real_meshes.sh on them: inverted, worst and average scaled
# Jacobian, worst condition number, seconds, and whether 1 and 2 threads give the same bytes.
# Usage: bench/gmsh_meshes.sh HEXFLOW OUTDIR [GEO...] (default: every bench/geo/*.geo; extra
# improve options in $IMPROVE_OPTS). The flange alone takes tens of minutes.
set -eu
exe=$1; out=$2; shift 2
here=$(cd "$(dirname "$0")" && pwd)
command -v gmsh >/dev/null || { echo "gmsh_meshes.sh: gmsh is not installed (apt-get install gmsh)" >&2; exit 2; }
mkdir -p "$out"
[ $# -eq 0 ] && set -- "$here"/geo/*.geo
n=$#
for g in "$@"; do  # the .msh paths are appended, the .geo ones shifted off after the loop
  b=$(basename "$g" .geo)
  gmsh "$g" -3 -setnumber Mesh.SubdivisionAlgorithm 2 -setnumber Mesh.RecombineAll 1 \
    -o "$out/$b.msh" > "$out/$b.gmsh.log" 2>&1 < /dev/null
  set -- "$@" "$out/$b.msh"
done
shift "$n"
exec sh "$here/real_meshes.sh" "$exe" "$out" "$@"
