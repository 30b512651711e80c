#!/usr/bin/env bash
# OVITO reads both trajectory formats, with every column (bench/ovito-check.py says what is
# compared).
#
#   bench/ovito-check.sh [VENV]        (default /tmp/ovito-venv)
#
# Creates a Python venv with `pip install 'ovito==3.17.*'` if VENV has no OVITO (a 116 MB wheel
# from PyPI, about 600 MB installed, under a minute here), builds the CLI, writes a short
# steel-steel crystal's trajectory in both formats (`--t-end 2e-4 --trajectory-every 100`: 5
# frames of 762 particles) into a temporary folder, and runs the check on both files. Exits
# non-zero on the first mismatch. Not part of CI: it needs PyPI and 600 MB (docs/files.md).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
VENV="${1:-/tmp/ovito-venv}"
if ! "$VENV/bin/python" -c 'import ovito' 2>/dev/null; then
    echo "installing OVITO 3.17 into $VENV (pip)..." >&2
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install --quiet 'ovito==3.17.*'
fi
"$VENV/bin/python" -c 'import ovito; print("OVITO", ovito.version_string)' >&2
cargo build --quiet --release -p granular-crystal --manifest-path "$ROOT/Cargo.toml"
BIN="$ROOT/target/release/granular-crystal"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
for f in extxyz lammps; do
    "$BIN" crystal --system steel-steel --t-end 2e-4 --trajectory "$f" --trajectory-every 100 \
        --out "$TMP/$f" --quiet --no-figures 2>/dev/null
done
"$VENV/bin/python" "$ROOT/bench/ovito-check.py" "$TMP/extxyz/trajectory.xyz" "$TMP/lammps/trajectory.dump"
