#!/bin/sh
# Before/after figures of `hexflow improve` on real meshes: inverted, worst and average scaled
# Jacobian, worst condition number (valid elements), seconds; each run twice (and on 1 and 2
# threads) to check that the output bytes are the same.
# Usage: bench/real_meshes.sh HEXFLOW OUTDIR [MESH...] (extra improve options in $IMPROVE_OPTS)
# Default meshes: data/pave2.e.vtk data/cub_fru.vtk data/bunny.vtk data/molecule.vtk
# data/ball_noise.vtk and, when
# present, ../shared/data/hexopt/{CAD4,mount2,bunny}.vtk. A mesh X.vtk with an X.obj beside it is
# improved with --surface X.obj (HexOpt's workflow: the hex mesh and its CAD's triangulated surface). The gmsh meshes of bench/geo/*.geo are
# made with: gmsh X.geo -3 -setnumber Mesh.SubdivisionAlgorithm 2 -setnumber Mesh.RecombineAll 1 -o X.msh
set -eu
exe=$1; out=$2; shift 2
here=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out"
if [ $# -eq 0 ]; then
  set -- "$here/data/pave2.e.vtk" "$here/data/cub_fru.vtk" "$here/data/bunny.vtk" "$here/data/molecule.vtk" \
    "$here/data/ball_noise.vtk"
  for m in CAD4 mount2 bunny; do
    f="$here/../shared/data/hexopt/$m.vtk"
    [ -f "$f" ] && set -- "$@" "$f"
  done
fi
printf '| mesh | hexes | inverted before | after | worst SJ before | after | avg SJ before | after | worst cond before | after | seconds | same bytes 1/2 threads |\n'
printf '| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |\n'
for f in "$@"; do
  b=$(basename "$f"); b=${b%.*}
  r="$out/$b.json"
  surf=""
  [ -f "${f%.*}.obj" ] && surf="--surface ${f%.*}.obj"
  OMP_NUM_THREADS=2 "$exe" improve "$f" "$out/$b.2.vtk" --quiet --allow-inverted $surf ${IMPROVE_OPTS:-} --report "$r" || true
  OMP_NUM_THREADS=1 "$exe" improve "$f" "$out/$b.1.vtk" --quiet --allow-inverted $surf ${IMPROVE_OPTS:-} --report "$out/$b.1.json" || true
  same=no; cmp -s "$out/$b.1.vtk" "$out/$b.2.vtk" && same=yes
  python3 - "$r" "$b" "$same" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); b, a = r["quality_before"], r["quality_after"]
wc = lambda q: q["condition"]["worst_valid"]
print("| %s | %d | %d | %d | %.4f | %.4f | %.4f | %.4f | %.4g | %.4g | %.1f | %s |" % (
    sys.argv[2], b["elements"], b["inverted"], a["inverted"], b["scaled_jacobian"]["worst"],
    a["scaled_jacobian"]["worst"], b["scaled_jacobian"]["average"], a["scaled_jacobian"]["average"],
    wc(b), wc(a), r["seconds"], sys.argv[3]))
PY
done
