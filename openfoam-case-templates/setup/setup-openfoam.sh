#!/usr/bin/env bash
# setup-openfoam.sh: install OpenFOAM v1912 + LIGGGHTS from Debian, fetch the
# OpenFOAM headers/wmake from Debian's source package, and build the coupled
# solver bridgeInterFoam into a cache.
#
#   setup-openfoam.sh           install/build what is missing (idempotent)
#   setup-openfoam.sh --check   report what is found/missing, install nothing,
#                               exit 1 if anything is missing
#
# Cache: ${BRIDGE_CACHE:-$HOME/.cache/bridge}/openfoam-v1912/
#   src/                  Debian source tarball + private apt lists
#   OpenFOAM-v1912/       unpacked src/ wmake/ bin/ etc/ META-INFO (headers)
#   build/bridgeInterFoam copy of the solver sources, wmake objects
#   bin/bridgeInterFoam   the solver
#   env.sh                run-time environment (source it, or read KEY=VALUE)
# The last line of stdout is "solver: /path/to/bridgeInterFoam".
#
# The system's apt configuration is never modified: the deb-src entry lives in
# a private sources file and private lists directory inside the cache.
# Compiles run under nice with one job (WM_NCOMPPROCS=1 unless set).

set -euo pipefail

CHECK=0
case "${1:-}" in
    --check) CHECK=1 ;;
    "") ;;
    -h|--help) sed -n '2,22p' "$0"; exit 0 ;;
    *) echo "ERROR unknown option: $1" >&2; exit 2 ;;
esac

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
SOLVER_SRC="$(cd "$HERE/../solver/bridgeInterFoam" && pwd)"
CACHE_ROOT="${BRIDGE_CACHE:-$HOME/.cache/bridge}"
CACHE="$CACHE_ROOT/openfoam-v1912"
FOAM_TREE="$CACHE/OpenFOAM-v1912"
SOLVER_BIN="$CACHE/bin/bridgeInterFoam"
STAMP="$CACHE/bin/bridgeInterFoam.stamp"
RUNTIME_PROJECT_DIR=/usr/share/openfoam
export WM_NCOMPPROCS="${WM_NCOMPPROCS:-1}"

log() { echo "[setup-openfoam] $*" >&2; }

solver_hash() {
    ( cd "$SOLVER_SRC" && find . -type f \( -name '*.C' -o -name '*.H' -o -path './Make/files' -o -path './Make/options' \) \
        | LC_ALL=C sort | xargs sha256sum ) | sha256sum | cut -d' ' -f1
}

have_pkg() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }

# ---------------------------------------------------------------- check ----
check() {
    local missing=0
    if have_pkg openfoam && [ -x /usr/bin/interFoam ] && [ -x /usr/bin/blockMesh ] \
        && [ -x /usr/bin/setAlphaField ] && [ -d "$RUNTIME_PROJECT_DIR/etc" ]; then
        echo "found:   openfoam binaries ($(dpkg-query -W -f='${Version}' openfoam), /usr/bin/interFoam)"
    else
        echo "missing: openfoam binaries (apt package openfoam)"; missing=1
    fi
    if have_pkg liggghts && [ -x /usr/bin/liggghts ]; then
        echo "found:   liggghts ($(dpkg-query -W -f='${Version}' liggghts), /usr/bin/liggghts)"
    else
        echo "missing: liggghts (apt package liggghts)"; missing=1
    fi
    if [ -f "$FOAM_TREE/src/OpenFOAM/lnInclude/fvCFD.H" ] || [ -f "$FOAM_TREE/src/finiteVolume/lnInclude/fvCFD.H" ]; then
        echo "found:   headers + lnInclude ($FOAM_TREE)"
    else
        echo "missing: OpenFOAM headers/lnInclude ($FOAM_TREE)"; missing=1
    fi
    if [ -x "$FOAM_TREE/wmake/wmake" ] && ls "$FOAM_TREE"/platforms/tools/*/wmkdep* >/dev/null 2>&1; then
        echo "found:   wmake ($FOAM_TREE/wmake)"
    else
        echo "missing: wmake tools ($FOAM_TREE/wmake)"; missing=1
    fi
    if [ -x "$SOLVER_BIN" ] && [ -f "$STAMP" ] && [ "$(cat "$STAMP")" = "$(solver_hash)" ]; then
        echo "found:   solver $SOLVER_BIN (up to date with $SOLVER_SRC)"
    elif [ -x "$SOLVER_BIN" ]; then
        echo "missing: solver build is stale ($SOLVER_BIN older than $SOLVER_SRC)"; missing=1
    else
        echo "missing: solver $SOLVER_BIN"; missing=1
    fi
    if [ -f "$CACHE/env.sh" ]; then
        echo "found:   $CACHE/env.sh"
    else
        echo "missing: $CACHE/env.sh"; missing=1
    fi
    return $missing
}

if [ "$CHECK" = 1 ]; then
    if check; then echo "solver: $SOLVER_BIN"; exit 0; else exit 1; fi
fi

# ------------------------------------------------------------- packages ----
if have_pkg openfoam && have_pkg liggghts; then
    log "openfoam and liggghts already installed"
else
    log "apt-get install openfoam liggghts"
    if [ "$(id -u)" = 0 ]; then SUDO=""; else SUDO="sudo"; fi
    export DEBIAN_FRONTEND=noninteractive
    if ! $SUDO apt-get install -y --no-install-recommends openfoam liggghts >&2; then
        $SUDO apt-get update >&2
        $SUDO apt-get install -y --no-install-recommends openfoam liggghts >&2
    fi
fi
for tool in g++ make; do
    command -v "$tool" >/dev/null || { echo "ERROR $tool is required to build the solver (apt-get install g++ make)" >&2; exit 1; }
done

mkdir -p "$CACHE/src" "$CACHE/bin" "$CACHE/build"

# ------------------------------------------------------- source package ----
# Build a private deb-src list from the system's own Debian entry.
debian_src_entry() {
    local codename uri="" key=""
    codename="$(. /etc/os-release && echo "${VERSION_CODENAME:-bookworm}")"
    # deb822 files first (Types/URIs/Suites/Components/Signed-By stanzas)
    local f
    for f in /etc/apt/sources.list.d/*.sources; do
        [ -f "$f" ] || continue
        local out
        out="$(awk -v cn="$codename" '
            function flush() {
                if (types ~ /(^| )deb( |$)/ && suites ~ ("(^| )" cn "( |$)") && comps ~ /(^| )main( |$)/ && uris !~ /security/ && uris != "")
                    { split(uris, u, " "); print u[1] "|" key; found=1; exit }
                types=""; uris=""; suites=""; comps=""; key=""
            }
            /^[[:space:]]*$/ { flush(); next }
            /^[[:space:]]*#/ { next }
            /^Types:/      { sub(/^Types:[[:space:]]*/, "");      types=$0 }
            /^URIs:/       { sub(/^URIs:[[:space:]]*/, "");       uris=$0 }
            /^Suites:/     { sub(/^Suites:[[:space:]]*/, "");     suites=$0 }
            /^Components:/ { sub(/^Components:[[:space:]]*/, ""); comps=$0 }
            /^Signed-By:/  { sub(/^Signed-By:[[:space:]]*/, "");  key=$0 }
            END { if (!found) flush() }' "$f")"
        if [ -n "$out" ]; then uri="${out%%|*}"; key="${out#*|}"; break; fi
    done
    # one-line format
    if [ -z "$uri" ]; then
        local line
        line="$(cat /etc/apt/sources.list /etc/apt/sources.list.d/*.list 2>/dev/null \
            | grep -E "^[[:space:]]*deb[[:space:]]" | grep -v security \
            | grep -E "[[:space:]]$codename[[:space:]].*main" | head -n1 || true)"
        if [ -n "$line" ]; then
            if [[ "$line" =~ signed-by=([^] ]+) ]]; then key="${BASH_REMATCH[1]}"; fi
            uri="$(echo "$line" | sed -E 's/\[[^]]*\]//' | awk '{print $2}')"
        fi
    fi
    [ -n "$uri" ] || uri="http://deb.debian.org/debian"
    if [ -n "$key" ] && [ -f "$key" ]; then
        echo "deb-src [signed-by=$key] $uri $codename main"
    else
        echo "deb-src $uri $codename main"
    fi
}

if [ ! -f "$FOAM_TREE/META-INFO/api-info" ]; then
    tarball="$(ls "$CACHE"/src/openfoam_*.orig.tar.* 2>/dev/null | head -n1 || true)"
    if [ -z "$tarball" ]; then
        entry="$(debian_src_entry)"
        log "private source list: $entry"
        echo "$entry" > "$CACHE/src/sources.list"
        mkdir -p "$CACHE/src/lists/partial"
        APT_PRIV=(-o "Dir::Etc::SourceList=$CACHE/src/sources.list"
                  -o "Dir::Etc::SourceParts=/dev/null"
                  -o "Dir::State::Lists=$CACHE/src/lists")
        # files in a private folder: download as the calling user, not _apt
        [ "$(id -u)" = 0 ] && APT_PRIV+=(-o "APT::Sandbox::User=root")
        apt-get "${APT_PRIV[@]}" update >&2
        ver="$(dpkg-query -W -f='${source:Version}' openfoam)"
        ( cd "$CACHE/src" && apt-get "${APT_PRIV[@]}" source --download-only "openfoam=$ver" >&2 ) \
            || ( cd "$CACHE/src" && apt-get "${APT_PRIV[@]}" source --download-only openfoam >&2 )
        tarball="$(ls "$CACHE"/src/openfoam_*.orig.tar.* | head -n1)"
    fi
    log "unpacking $(basename "$tarball")"
    rm -rf "$FOAM_TREE.tmp"; mkdir -p "$FOAM_TREE.tmp"
    top="$( (tar -tf "$tarball" || true) | head -n1 | cut -d/ -f1)"
    nice -n 10 tar -xf "$tarball" -C "$FOAM_TREE.tmp" --strip-components=1 \
        "$top/src" "$top/wmake" "$top/bin" "$top/etc" "$top/META-INFO" \
        "$top/applications/solvers/multiphase/interFoam" "$top/applications/solvers/multiphase/VoF"
    rm -rf "$FOAM_TREE"; mv "$FOAM_TREE.tmp" "$FOAM_TREE"
fi

# ------------------------------------------------------- build env ---------
foam_build_env() {
    export USER="${USER:-$(id -un)}"
    set +u
    # Same options Debian built with (debian/rules): Int32, DP, Opt, system OpenMPI.
    # shellcheck disable=SC1091
    . "$FOAM_TREE/etc/bashrc" WM_COMPILER=Gcc WM_LABEL_SIZE=32 WM_PRECISION_OPTION=DP \
        WM_COMPILE_OPTION=Opt WM_MPLIB=SYSTEMOPENMPI >/dev/null 2>&1 || true
    set -u
    export WM_NCOMPPROCS="${WM_NCOMPPROCS:-1}"
    export FOAM_USER_APPBIN="$CACHE/bin"
    export FOAM_USER_LIBBIN="$CACHE/lib"
    [ "${WM_PROJECT_DIR:-}" = "$FOAM_TREE" ] || { echo "ERROR could not set up the OpenFOAM build environment from $FOAM_TREE/etc/bashrc" >&2; exit 1; }
}

if ! ls "$FOAM_TREE"/platforms/tools/*/wmkdep* >/dev/null 2>&1 || [ ! -f "$FOAM_TREE/.lnInclude.done" ]; then
    ( foam_build_env
      log "building wmake tools"
      nice -n 10 "$FOAM_TREE/wmake/src/Allmake" >&2
      log "creating lnInclude folders"
      cd "$FOAM_TREE/src" && nice -n 10 "$FOAM_TREE/wmake/wmakeLnIncludeAll" -j1 . >&2 2>&1 \
          || nice -n 10 "$FOAM_TREE/wmake/wmakeLnIncludeAll" . >&2
    )
    touch "$FOAM_TREE/.lnInclude.done"
fi

# ------------------------------------------------------- solver ------------
want="$(solver_hash)"
if [ -x "$SOLVER_BIN" ] && [ -f "$STAMP" ] && [ "$(cat "$STAMP")" = "$want" ]; then
    log "solver up to date"
else
    ( foam_build_env
      rm -rf "$CACHE/build/bridgeInterFoam"
      cp -r "$SOLVER_SRC" "$CACHE/build/bridgeInterFoam"
      cd "$CACHE/build/bridgeInterFoam"
      log "compiling bridgeInterFoam (nice, WM_NCOMPPROCS=$WM_NCOMPPROCS)"
      rm -f "$SOLVER_BIN"
      nice -n 10 wmake >&2
    )
    [ -x "$SOLVER_BIN" ] || { echo "ERROR solver build failed" >&2; exit 1; }
    echo "$want" > "$STAMP"
fi

# ------------------------------------------------------- runtime env -------
cat > "$CACHE/env.sh" <<EOF
# Run-time environment for OpenFOAM v1912 (Debian) and bridgeInterFoam.
# Generated by setup-openfoam.sh. "export KEY=VALUE" lines: source it or parse it.
# (Do not source /usr/share/openfoam/etc/bashrc: Debian's copy is broken.)
export WM_PROJECT=OpenFOAM
export WM_PROJECT_VERSION=v1912
export WM_PROJECT_DIR=$RUNTIME_PROJECT_DIR
export FOAM_ETC=$RUNTIME_PROJECT_DIR/etc
export BRIDGE_FOAM_SOLVER=$SOLVER_BIN
export BRIDGE_FOAM_HEADERS=$FOAM_TREE
EOF

echo "solver: $SOLVER_BIN"
