#!/bin/sh
# The built-in hopper in both modes over several pour seeds: particles left at t = 1 s (on
# the panel, 0 <= z < 0.03 m, and still in the hopper, z >= 0.03 m), particles removed (left
# the domain) and wall time. Writes the table to report-table.md next to this script.
#
#   docs/examples/hopper-native-vs-external/make.sh [BRIDGE] [SEEDS...]
#
# BRIDGE defaults to target/release/bridge, SEEDS to 1 2 3. The runs go to $OUT (default a
# temporary folder).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
bridge=${1:-target/release/bridge}
[ $# -gt 0 ] && shift
seeds=${*:-1 2 3}
out=${OUT:-$(mktemp -d)}
mkdir -p "$out"
table="$here/report-table.md"
echo "| seed | mode | left | on the panel | in the hopper | removed | wall s |" > "$table"
echo "|---|---|---|---|---|---|---|" >> "$table"
for s in $seeds; do
  for mode in native external; do
    dir="$out/$mode-s$s"
    "$bridge" run hopper --"$mode" --threads 1 --no-record --set output.vtk=false \
      --set pour.seed="$s" --out "$dir" --overwrite > "$dir.log" 2>&1 || { cat "$dir.log"; exit 1; }
    json() { sed -n "s/^  \"$1\": \([^,]*\),*$/\1/p" "$dir/summary.json"; }
    # particles_final.csv: id,x,y,z,...: z is the fourth column.
    counts=$(awk -F, 'NR > 1 { if ($4 >= 0.03) h++; else if ($4 >= 0) p++ } END { printf "%d | %d", p, h }' "$dir/particles_final.csv")
    printf "| %s | %s | %s | %s | %s | %.1f |\n" "$s" "$mode" "$(json particles)" "$counts" \
      "$(json removed)" "$(json wall_seconds)" >> "$table"
  done
done
echo "runs in $out; table in $table"
cat "$table"
