#!/usr/bin/env bash
# test_solver_outputs.sh GRANSEG H5POKE -- fields.h5, checkpoints and
# --resume of the non-circular drum (--shape) and the N-species (--sizes)
# runs, through the one writer of each file (output.c, checkpoint.c):
#  - a circular run's fields.h5 keeps its layout (names, types, shapes,
#    attributes) as tests/data/fields_circle_layout.txt, recorded before the
#    other solvers' writers were added beside it;
#  - the drum's and the N-species fields.h5 hold what docs/formats.md says,
#    and their numbers agree with run.json (mass, Id, sum of the species);
#  - a run stopped by SIGINT/SIGTERM and resumed writes the same id.csv,
#    byte for byte, and the same snapshots as an uninterrupted one, and so
#    does one with --checkpoint-every;
#  - a checkpoint whose datasets do not fit its run is refused (exit 2, one
#    line naming the dataset) before anything is read from it.
# Needs python3 with h5py and numpy (exit 77: skipped).
G=${1:?usage: test_solver_outputs.sh granseg h5poke}
POKE=${2:?usage: test_solver_outputs.sh granseg h5poke}
here=$(cd "$(dirname "$0")" && pwd)
. "$here/lib.sh"
PY=/usr/bin/python3
$PY -c "import h5py, numpy" 2>/dev/null || { echo "SKIP: no h5py"; exit 77; }

# --- the circle's fields.h5 layout ------------------------------------------
"$G" run --rotations 0.5 --snapshots 0.25 --raster 8 --no-figures --quiet --out "$tmp/circ"
if $PY "$here/h5_layout.py" "$tmp/circ/fields.h5" | diff - "$here/data/fields_circle_layout.txt" >"$tmp/diff"; then
  ok "circle: fields.h5 layout and attributes as recorded ($(wc -l <"$here/data/fields_circle_layout.txt") lines)"
else bad "circle: fields.h5 layout changed: $(head -5 "$tmp/diff")"; fi

# interrupt SIG DELAY CMD... -- run CMD, send SIG after DELAY s; $rc, stderr in $tmp/err
interrupt() {
  local sig=$1 delay=$2
  shift 2
  "$@" 2>"$tmp/err" &
  local pid=$!
  sleep "$delay"
  kill -s "$sig" $pid 2>/dev/null
  wait $pid
  rc=$?
}

# same_snapshots A B DSET... -- the datasets equal exactly in A/fields.h5 and B/fields.h5
same_snapshots() {
  local a=$1 b=$2
  shift 2
  $PY - "$a/fields.h5" "$b/fields.h5" "$@" <<'PYEOF'
import sys, h5py, numpy as np
a, b = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
for d in sys.argv[3:]:
    # NaN (a drum's cells above an off-axis chord hold no material) equal NaN
    assert a[d].shape == b[d].shape and np.array_equal(a[d][:], b[d][:], equal_nan=True), d
PYEOF
}

# resume_case NAME SIG DELAY ARGS... -- uninterrupted, stopped+resumed, with
# --checkpoint-every: the same id.csv and snapshots; damaged checkpoints refused
resume_case() {
  local name=$1 sig=$2 delay=$3
  shift 3
  local dsets=/snapshots/rotation
  case "$name" in drum*) dsets="$dsets /snapshots/c" ;; *) dsets="$dsets /snapshots/c_1 /snapshots/c_3 /snapshots/dbar" ;; esac
  "$G" run "$@" --out "$tmp/$name-full" 2>/dev/null
  interrupt "$sig" "$delay" "$G" run "$@" --out "$tmp/$name-part"
  if [ "$rc" -eq 3 ] && [ -s "$tmp/$name-part/checkpoint.h5" ] && grep -q "state saved, continue with: granseg run --resume" "$tmp/err" &&
     [ "$(grep -c '' "$tmp/err")" -eq 1 ]; then
    ok "$name: stopped by SIG$sig: exit 3, checkpoint.h5, $(cat "$tmp/err")"
  else bad "$name: stopped by SIG$sig: exit $rc, stderr $(head -3 "$tmp/err")"; fi
  cp -r "$tmp/$name-part" "$tmp/$name-keep"
  for dam in "shape c 10" "shape rows 1 2" "shape snap_c 1 10"; do
    rm -rf "$tmp/$name-dam" && cp -r "$tmp/$name-keep" "$tmp/$name-dam"
    "$POKE" "$tmp/$name-dam/checkpoint.h5" $dam || bad "h5poke $dam"
    local ds=${dam#shape }
    ds=${ds%% *}
    "$G" run --resume "$tmp/$name-dam" >/dev/null 2>"$tmp/err"
    local r=$?
    if [ $r -eq 2 ] && [ "$(grep -c '' "$tmp/err")" -eq 1 ] && grep -q "dataset '$ds' is of shape .*this run needs" "$tmp/err"; then
      ok "$name: checkpoint with $dam refused: $(cat "$tmp/err")"
    else bad "$name: checkpoint with $dam: exit $r, $(head -3 "$tmp/err")"; fi
  done
  "$G" run --resume "$tmp/$name-part" >/dev/null 2>"$tmp/err"
  rc=$?
  if [ $rc -eq 0 ] && cmp -s "$tmp/$name-full/id.csv" "$tmp/$name-part/id.csv" &&
     same_snapshots "$tmp/$name-full" "$tmp/$name-part" $dsets && [ ! -e "$tmp/$name-part/checkpoint.h5" ]; then
    ok "$name: resumed: id.csv byte-identical ($(($(grep -c '' "$tmp/$name-full/id.csv") - 1)) rows), snapshots identical, checkpoint removed"
  else bad "$name: resumed: exit $rc, $(head -3 "$tmp/err"); id.csv $(cmp "$tmp/$name-full/id.csv" "$tmp/$name-part/id.csv" 2>&1)"; fi
  if "$G" run "$@" --checkpoint-every 0.7 --out "$tmp/$name-ck" 2>/dev/null &&
     cmp -s "$tmp/$name-full/id.csv" "$tmp/$name-ck/id.csv" && same_snapshots "$tmp/$name-full" "$tmp/$name-ck" $dsets &&
     [ ! -e "$tmp/$name-ck/checkpoint.h5" ]; then
    ok "$name: --checkpoint-every 0.7: the same id.csv and snapshots"
  else bad "$name: --checkpoint-every changed the outputs"; fi
}

# --- the drum ------------------------------------------------------------------
"$G" run --shape square --rotations 1 --grid 20 --snapshots 0,0.5 --no-figures --quiet --out "$tmp/sq"
if $PY - "$tmp/sq" <<'PYEOF'
import json, math, sys, h5py, numpy as np
d = sys.argv[1]
j = json.load(open(d + "/run.json"))
f = h5py.File(d + "/fields.h5", "r")
assert f.attrs["solver"] == b"drum" or f.attrs["solver"] == "drum", f.attrs["solver"]
a, c = f["grid/area"][:], f["snapshots/c"][:]
assert a.shape == (j["resolution"]["cells"],) and c.shape == (3, a.size), (a.shape, c.shape)
assert abs(a.sum() - 2) < 1e-12 and abs(f["grid"].attrs["drum_area"] - 2) < 1e-12, a.sum()
assert np.allclose(f["snapshots/rotation"][:], [0, 0.5, 1], atol=1e-9)
assert abs(f["snapshots/angle"][1] - math.pi) < 1e-3
assert np.all(c[0] == 0.5)
m = (a * c).sum(axis=1)
assert np.all(np.abs(m / m[0] - 1) < 1e-12), m
mean = j["mean"]
Id = (a * (c[-1] - mean) ** 2).sum() / (a.sum() * mean * (1 - mean))
# the cells' field is the area-weighted mean of the layer-fitted method's
# finer pieces (docs/formats.md): its Id is at most the run's
assert 0 < Id <= j["result"]["Id"] * (1 + 1e-9), (Id, j["result"]["Id"])
assert f["grid/wall_x"].shape == (4,) and abs(max(f["grid/wall_x"][:]) - math.sqrt(0.5)) < 1e-12
PYEOF
then ok "drum: fields.h5 holds 3 snapshots on the run's cells (area sum 2), mass to 1e-12, Id at most the run's"
else bad "drum: fields.h5 content"; fi
"$G" plot "$tmp/sq" >/dev/null 2>"$tmp/err"
r=$?
if [ $r -ne 0 ] && [ "$(grep -c '' "$tmp/err")" -eq 1 ] && grep -q "solver = drum" "$tmp/err"; then
  ok "granseg plot refuses a drum's fields.h5 in one line (exit $r): $(cat "$tmp/err")"
else bad "granseg plot on a drum's fields.h5: exit $r, $(head -3 "$tmp/err")"; fi
# (the signal at 0.5 s of a run of about 2 s on this machine, 1 s once for
# 30 rotations, which a fast minute finished before a signal at 1 s)
resume_case drum INT 0.5 --shape square --rotations 60 --grid 20 --snapshots 0.5,3.3 --no-figures --quiet
# the chord off the axis (the triangle at fill 0.4: NaN cells in the snapshots)
resume_case drumfill INT 0.5 --shape polygon:3 --fill 0.4 --rotations 12 --grid 20 --snapshots 0.5,3.3 \
  --no-figures --quiet

# the frame's centre off half full: centre_z and surface_half_length as the
# cells' own geometry (every centroid inside the circle about (0, centre_z),
# the layer's within the chord)
"$G" run --fill 0.7 --rotations 0.1 --no-figures --quiet --out "$tmp/f7"
if $PY - "$tmp/f7" <<'PYEOF'
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1] + "/fields.h5", "r")
d, L = f.attrs["centre_z"], f.attrs["surface_half_length"]
x, z, a = f["grid/x"][:], f["grid/z"][:], f["grid/area"][:]
lay = f["grid/layer"][:] == 1
assert -0.33 < d < -0.31 and abs(L * L + d * d - 1) < 1e-12, (d, L)
assert z.min() > d - 1 and np.hypot(x, z - d).max() < 1 and abs(x[lay]).max() < L
assert abs(a.sum() / np.pi - 0.7) < 1e-9
PYEOF
then ok "fill 0.7: fields.h5 centre_z, surface_half_length hold the cells (L^2 + d^2 = 1)"
else bad "fill 0.7: centre_z, surface_half_length"; fi

# --- N species -------------------------------------------------------------------
"$G" run --sizes 1,1.5,2 --fractions 0.3,0.3,0.4 --rotations 1 --snapshots 0.5 --no-figures --quiet --out "$tmp/ms"
if $PY - "$tmp/ms" <<'PYEOF'
import json, sys, h5py, numpy as np
d = sys.argv[1]
j = json.load(open(d + "/run.json"))
f = h5py.File(d + "/fields.h5", "r")
assert f.attrs["solver"] in (b"species", "species") and f.attrs["nspecies"] == 3
a = f["grid/area"][:]
cs = [f["snapshots/c_%d" % i][:] for i in (1, 2, 3)]
db = f["snapshots/dbar"][:]
assert all(c.shape == (2, a.size) for c in cs) and db.shape == (2, a.size)
assert a.size == j["final"]["cells"] and "polygon" in f["grid"] and "layer" in f["grid"]
assert np.abs(sum(cs) - 1).max() < 1e-12
sz = f["species/sizes"][:]
assert np.allclose(db, sum(s * c for s, c in zip(sz, cs)), rtol=0, atol=1e-12)
fr = f["species/fractions"][:]
num = den = 0
for c, cb in zip(cs, fr):
    m = (a * c[-1]).sum() / a.sum()
    assert abs(m / cb - 1) < 1e-12, (m, cb)
    num += (a * (c[-1] - cb) ** 2).sum() / a.sum()
    den += cb * (1 - cb)
assert abs(num / den - j["final"]["Id"]) < 1e-10, (num / den, j["final"]["Id"])
assert f["snapshots/c_1"].attrs["units"] in (b"1", "1")
PYEOF
then ok "species: fields.h5 c_1..c_3 sum to 1 (1e-12), dbar = sum d_i c_i, masses and Id as run.json"
else bad "species: fields.h5 content"; fi
# the sizes' unit: ratios "1", lengths with the physical inputs "m" (was
# "as --sizes" for both, the lengths stored in m)
"$G" run --sizes 1mm,1.5mm,2mm --fractions 0.3,0.3,0.4 --radius 140mm --omega 0.5 --delta0 10mm \
  --rotations 0.1 --no-figures --quiet --out "$tmp/msp"
if $PY - "$tmp/ms" "$tmp/msp" <<'PYEOF'
import json, sys, h5py, numpy as np
for d, unit, sizes in ((sys.argv[1], "1", [1, 1.5, 2]), (sys.argv[2], "m", [1e-3, 1.5e-3, 2e-3])):
    f = h5py.File(d + "/fields.h5", "r")
    j = json.load(open(d + "/run.json"))
    u = [f[k].attrs["units"] for k in ("species/sizes", "snapshots/dbar")]
    assert [x.decode() if isinstance(x, bytes) else x for x in u] == [unit, unit], (d, u)
    assert j["species"]["sizes_unit"] == unit, j["species"]
    assert np.allclose(f["species/sizes"][:], sizes, rtol=1e-12), f["species/sizes"][:]
PYEOF
then ok "species: /species/sizes and /snapshots/dbar in '1' (ratios) or 'm' (lengths), as run.json's sizes_unit"
else bad "species: the sizes' unit"; fi
# (0.5 s of about 3 s; 12 rotations took 1.5 s, as long as the old delay)
resume_case species TERM 0.5 --sizes 1,1.5,2 --fractions 0.3,0.3,0.4 --rotations 24 --snapshots 0.5,3.3 --no-figures --quiet
finish
