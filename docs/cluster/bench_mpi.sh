#!/bin/bash
# The MPI benchmarks of BENCHMARKS.md ("External mode on MPI"): each scene on 1 and 2 ranks,
# one line per run with the wall time and its shares. Usage: bench_mpi.sh BRIDGE WORKDIR
set -euo pipefail
B=$1; W=$2
mkdir -p "$W"; cd "$W"
python3 "$(dirname "$0")/bench_scenes.py" .
uptime
runs=("settling --set time.end=0.05 --set output.vtk=false"
      "consolidation --set time.end=0.05 --set output.vtk=false"
      "dry-bed.json" "wet-bed-10.json" "wet-bed-17.json" "wet-bed-25.json")
for r in "${runs[@]}"; do
  for np in 1 2; do
    name=$(echo "$r" | cut -d' ' -f1 | sed 's/.json//')
    $B run --external $r --np $np --out "run-$name-$np" --overwrite --no-record --progress off > /dev/null
    python3 - "run-$name-$np" "$name" "$np" <<'PY'
import json, sys
d, name, np = sys.argv[1:]
j = json.load(open(d + "/summary.json"))
m = j["metrics"]
w = j["wall_seconds"]
lig = m.get("seconds_liggghts", 0); foam = m.get("seconds_openfoam", 0)
ex = m.get("seconds_exchange", 0); files = m.get("seconds_exchange_files", 0)
other = w - lig - foam - ex
print(f"{name}\tnp={np}\tparticles={j.get('particles')}\texchanges={j.get('exchanges')}\twall={w:.2f}"
      f"\tliggghts={lig:.2f} ({100*lig/w:.0f}%)\topenfoam={foam:.2f} ({100*foam/w:.0f}%)"
      f"\texchange={ex:.3f} ({100*ex/w:.1f}%)\texchange_files={files:.3f}\tother={other:.2f} ({100*other/w:.0f}%)",
      flush=True)
PY
  done
done
uptime
