#!/bin/sh
# Regenerates the example reports of docs/examples/ (all but hopper-native-vs-external,
# which has its own make.sh): two sweeps, analytic comparisons of single runs from them, and
# native against external on consolidation and settling (time.end = 0.25 s). About 10
# minutes on this project's 2-core machine when idle (the settling sweep's 1 mm cells at
# interval 10 take most of it); external mode needs `bridge setup external`.
#
#   docs/examples/make.sh [BRIDGE]
#
# BRIDGE defaults to target/release/bridge. The runs go to $OUT (default a temporary folder);
# with RESUME=1 and the same $OUT, the runs already there are kept and only the reports are
# written again (`bridge sweep --resume`; the native/external runs are not repeated).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
bridge=${1:-target/release/bridge}
# The runs work in $OUT: make a relative path absolute first.
case $bridge in /*) ;; *) bridge="$(cd "$(dirname "$bridge")" && pwd)/$(basename "$bridge")" ;; esac
out=${OUT:-$(mktemp -d)}
mkdir -p "$out"
cd "$out"
resume=""
[ "${RESUME:-}" = 1 ] && resume="--resume"
copy() { # copy REPORT_DIR EXAMPLE
  rm -rf "$here/$2"
  mkdir -p "$here/$2"
  cp "$1"/report.html "$1"/report.md "$1"/*.svg "$here/$2/"
  for f in comparison.json sweep.csv sweep.json; do
    [ -f "$1/$f" ] && cp "$1/$f" "$here/$2/"
  done
  echo "wrote $here/$2"
}
"$bridge" sweep consolidation --vary coupling.interval=5,10,20,50 \
  --vary coupling.void_fraction=divided,centre --record --jobs 1 $resume --out cons
copy cons sweep-consolidation
div=$(ls -d cons/runs/native-*interval_10_void_fraction_divided)
cen=$(ls -d cons/runs/native-*interval_10_void_fraction_centre)
"$bridge" compare "$div" --analytic --out r-cad && copy r-cad consolidation-analytic-divided
"$bridge" compare "$cen" --analytic --out r-cac && copy r-cac consolidation-analytic-centre
"$bridge" compare "$div" "$cen" --out r-cdc && copy r-cdc consolidation-divided-vs-centre
"$bridge" sweep settling --vary coupling.interval=10,50,100 --vary coupling.void_fraction=divided,centre \
  --vary 'fluid.cells=[10,5,15],[20,10,30]' --jobs 1 $resume --out settle
copy settle sweep-settling
div=$(ls -d settle/runs/native-*interval_50_void_fraction_divided_cells__20_10_30_)
cen=$(ls -d settle/runs/native-*interval_50_void_fraction_centre_cells__20_10_30_)
"$bridge" compare "$div" --analytic --out r-sad && copy r-sad settling-analytic-divided
"$bridge" compare "$cen" --analytic --out r-sac && copy r-sac settling-analytic-centre
mkdir -p nvx
for m in native external; do
  [ -n "$resume" ] && [ -f nvx/settle-$m/summary.json ] && continue
  "$bridge" run consolidation --$m --no-record --progress off --out nvx/cons-$m --overwrite > /dev/null
  "$bridge" run settling --$m --no-record --progress off --set time.end=0.25 --out nvx/settle-$m --overwrite > /dev/null
done
"$bridge" compare nvx/cons-native nvx/cons-external --out r-cnx && copy r-cnx consolidation-native-vs-external
"$bridge" compare nvx/settle-native nvx/settle-external --out r-snx && copy r-snx settling-native-vs-external
