#!/bin/sh
# The built-in hopper in both modes over several pour seeds: particles left at t = 1 s (on
# the panel, 0 <= z < 0.03 m, and still in the hopper, z >= 0.03 m), particles removed (left
# the domain) and wall time, per seed; their mean ± standard deviation per mode; and the mean
# number through the outlet (below z = 0.04 m or removed) every 0.1 s. Writes it all to
# report-table.md next to this script.
#
#   docs/examples/hopper-native-vs-external/make.sh [BRIDGE] [SEEDS...]
#
# BRIDGE defaults to target/release/bridge, SEEDS to 1 2 3. The runs go to $OUT (default a
# temporary folder).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
bridge=${1:-target/release/bridge}
# The runs work in $OUT: make a relative path absolute first.
case $bridge in /*) ;; *) bridge="$(cd "$(dirname "$bridge")" && pwd)/$(basename "$bridge")" ;; esac
[ $# -gt 0 ] && shift
seeds=${*:-1 2 3}
out=${OUT:-$(mktemp -d)}
mkdir -p "$out"
table="$here/report-table.md"
rows="$out/rows.md"
flow="$out/flow.txt"
: > "$rows"
: > "$flow"
for s in $seeds; do
  for mode in native external; do
    dir="$out/$mode-s$s"
    "$bridge" run hopper --"$mode" --threads 1 --no-record --set output.vtk=false \
      --set pour.seed="$s" --out "$dir" --overwrite > "$dir.log" 2>&1 || { cat "$dir.log"; exit 1; }
    json() { sed -n "s/^  \"$1\": \([^,]*\),*$/\1/p" "$dir/summary.json"; }
    # particles_final.csv: id,x,y,z,...; trace.csv: time,id,x,y,z,...
    counts=$(awk -F, 'NR > 1 { if ($4 >= 0.03) h++; else if ($4 >= 0) p++ } END { printf "%d | %d", p, h }' "$dir/particles_final.csv")
    printf "| %s | %s | %s | %s | %s | %.1f |\n" "$s" "$mode" "$(json particles)" "$counts" \
      "$(json removed)" "$(json wall_seconds)" >> "$rows"
    # Through the outlet at t: below z = 0.04 m now, plus those seen before and gone.
    awk -F, -v mode="$mode" 'NR > 1 {
        t = sprintf("%.2f", $1); if (!(t in n)) { order[++k] = t }
        n[t]++; if ($5 < 0.04) b[t]++; if (!($2 in seen)) { seen[$2] = 1; ever++ }; e[t] = ever
      }
      END { for (i = 1; i <= k; i++) { t = order[i]; if (t + 0 > 0 && substr(t, length(t), 1) == "0")
        printf "%s %s %d\n", mode, t, b[t] + e[t] - n[t] } }' "$dir/trace.csv" >> "$flow"
  done
done
{
  echo "| seed | mode | left | on the panel | in the hopper | removed | wall s |"
  echo "|---|---|---|---|---|---|---|"
  cat "$rows"
  echo
  echo "Mean ± standard deviation over the seeds:"
  echo
  echo "| mode | seeds | left | on the panel | in the hopper | removed |"
  echo "|---|---|---|---|---|---|"
  awk -F'|' '{ m = $3; gsub(/ /, "", m); n[m]++
      for (k = 4; k <= 7; k++) { v = $k + 0; s[m, k] += v; q[m, k] += v * v } }
    END { split("native external", ms, " ")
      for (i = 1; i <= 2; i++) { m = ms[i]; printf "| %s | %d |", m, n[m]
        for (k = 4; k <= 7; k++) { mean = s[m, k] / n[m]
          var = n[m] > 1 ? (q[m, k] - n[m] * mean * mean) / (n[m] - 1) : 0
          printf " %.1f ± %.1f |", mean, sqrt(var > 0 ? var : 0) }
        printf "\n" } }' "$rows"
  echo
  echo "Through the outlet (below z = 0.04 m or removed), mean ± standard deviation over the seeds:"
  echo
  echo "| t (s) | native | external |"
  echo "|---|---|---|"
  awk '{ n[$1, $2]++; s[$1, $2] += $3; q[$1, $2] += $3 * $3; if (!($2 in seen)) { seen[$2] = 1; ts[++k] = $2 } }
    END { for (i = 1; i <= k; i++) { t = ts[i]; printf "| %s |", t
        split("native external", ms, " ")
        for (j = 1; j <= 2; j++) { m = ms[j]; c = n[m, t]; mean = s[m, t] / c
          var = c > 1 ? (q[m, t] - c * mean * mean) / (c - 1) : 0
          printf " %.1f ± %.1f |", mean, sqrt(var > 0 ? var : 0) }
        printf "\n" } }' "$flow"
} > "$table"
echo "runs in $out; table in $table"
cat "$table"
