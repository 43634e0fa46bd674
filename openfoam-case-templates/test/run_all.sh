#!/usr/bin/env bash
# Run every openfoam-case-templates test (needs setup/setup-openfoam.sh first).
# Cases go to ${BRIDGE_FOAM_TEST_DIR:-/tmp/bridge-foam-tests}. Exit 1 if one fails.
set -u
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
"$here/../setup/setup-openfoam.sh" --check >/dev/null || { echo "ERROR setup incomplete: run setup/setup-openfoam.sh"; exit 1; }
rc=0
for t in test_dambreak.py test_rest.py test_timing.py test_protocol.py; do
    echo "== $t"
    nice -n 10 python3 "$here/$t" || rc=1
done
exit $rc
