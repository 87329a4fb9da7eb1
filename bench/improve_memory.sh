#!/bin/bash
# Time and peak memory of `hexflow improve` (its defaults) on perturbed grids, the figures of the
# README's table: hexflow generate grid --n N --binary, then improve under GNU time.
#   bench/improve_memory.sh [BUILD_DIR] [N ...]       (default: build, N = 20 40 63 100)
# Extra options for improve go in IMPROVE_ARGS (e.g. IMPROVE_ARGS="--max-seconds 600").
# Prints one line per grid: N, hexes, inverted before, seconds (all, flow stage, optimize stage),
# peak resident set (GNU time's maximum RSS, which it gives in KiB; here in MB of 10^6 bytes) and
# bytes per hex, worst and average scaled Jacobian after. Needs /usr/bin/time (Debian: time).
set -euo pipefail
build=${1:-build}
shift || true
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(20 40 63 100)
hexflow="$build/drivers/hexflow"
[ -x "$hexflow" ] || { echo "improve_memory.sh: $hexflow not found (build first)" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "improve_memory.sh: /usr/bin/time missing (apt-get install time)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
printf '%5s %10s %9s %9s %9s %9s %9s %11s %9s %9s\n' N hexes inverted seconds flow_s optim_s peak_MB bytes/hex worst_sj avg_sj
for n in "${sizes[@]}"; do
  "$hexflow" generate grid --n "$n" --binary "$work/g.vtk" > /dev/null
  # shellcheck disable=SC2086
  /usr/bin/time -f '%e %M' -o "$work/time" "$hexflow" improve "$work/g.vtk" "$work/o.vtk" \
    --report "$work/r.json" --quiet ${IMPROVE_ARGS:-} > /dev/null 2>&1 || true
  read -r secs kb < "$work/time"
  python3 - "$n" "$secs" "$kb" "$work/r.json" <<'EOF'
import json, sys
n, secs, kb, path = int(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
r = json.load(open(path))
hexes = r["quality_before"]["elements"]
sj = r["quality_after"]["scaled_jacobian"]
stage = {st["name"]: st["seconds"] for st in r["stages"]}
print(f'{n:5d} {hexes:10d} {r["quality_before"]["inverted"]:9d} {secs:9.1f} '
      f'{stage.get("flow", 0):9.1f} {stage.get("optimize", 0):9.1f} '
      f'{kb * 1024 / 1e6:9.0f} {kb * 1024 / hexes:11.0f} {sj["worst"]:9.6f} {sj["average"]:9.6f}')
EOF
  rm -f "$work/g.vtk" "$work/o.vtk" "$work/r.json"
done
