#!/usr/bin/env bash
# fields.xmf in ParaView: `granseg run` writes fields.h5 + fields.xmf, and
# pvpython (ParaView's own XDMF reader) opens it: cells, time steps, the
# range of c and the polygons' areas (tests/paraview_check.py).  Skips (exit
# 77) without pvpython: bash scripts/setup.sh --with-paraview installs it.
#   test_paraview.sh GRANSEG_CLI
set -u
cli=$1
here=$(cd "$(dirname "$0")" && pwd)
pv=$(command -v pvpython || true)
if [ -z "$pv" ]; then
  echo "SKIP: pvpython not found (Debian paraview: bash scripts/setup.sh --with-paraview)"
  exit 77
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
OMP_NUM_THREADS=1 "$cli" run --rotations 1 --snapshots 0.25,0.5,1 --no-figures --quiet \
  --no-error-estimate --out "$work/run" || exit 1
[ -s "$work/run/fields.xmf" ] || { echo "FAIL: no fields.xmf"; exit 1; }
echo "ok  : granseg run wrote fields.xmf beside fields.h5"
timeout 300 "$pv" --force-offscreen-rendering "$here/paraview_check.py" "$work/run" 0.25,0.5,1
