#!/bin/sh
# PNG screenshots of the example reports (docs/examples/*/report.html) into
# docs/screenshots/, 1200 px wide, the top 1500 px of each page (the verdict and the first
# plots), with Debian's chromium in headless mode.
#
#   docs/examples/screenshots.sh
set -eu
here=$(cd "$(dirname "$0")" && pwd)
shots="$here/../screenshots"
mkdir -p "$shots"
profile=$(mktemp -d)
for r in "$here"/*/report.html; do
  name=$(basename "$(dirname "$r")")
  chromium --headless --no-sandbox --disable-gpu --hide-scrollbars --user-data-dir="$profile" \
    --window-size=1200,1500 --screenshot="$shots/$name.png" "file://$r" 2>/dev/null
  echo "wrote docs/screenshots/$name.png"
done
rm -rf "$profile"
