#!/usr/bin/env bash
# test_hostile.sh GRANSEG H5POKE -- hostile inputs (issue 19, docs/robustness.md):
# missing and damaged files, checkpoints and fields.h5 whose attributes and
# dataset shapes do not fit the run (made with H5POKE, tests/h5poke.c), and
# values at and past the limits.  Each is refused with one clear line and
# exit 2 (never a crash, a hang, or a run reported complete).
bin=$1 poke=$2
. "$(dirname "$0")/lib.sh"

# expect RC PATTERN WHAT -- the last command's exit status ($rc) and message ($tmp/err)
expect() {
  if [ "$rc" -eq "$1" ] && grep -Eq -- "$2" "$tmp/err"; then ok "$3: exit $rc, $(head -1 "$tmp/err")"
  else bad "$3: exit $rc (want $1), stderr: $(head -3 "$tmp/err")"; fi
}

# ---- item 1: plot-sweep on a missing file (was: free(): invalid pointer, exit 134)
"$bin" plot-sweep "$tmp/nonexistent.csv" "$tmp/out.png" 2>"$tmp/err"; rc=$?
expect 2 "cannot read .*nonexistent.csv" "plot-sweep, missing file"
: >"$tmp/empty.csv"
"$bin" plot-sweep "$tmp/empty.csv" "$tmp/out.png" 2>"$tmp/err"; rc=$?
expect 2 "empty" "plot-sweep, empty file"
printf 'a,b\n1,2\n' >"$tmp/cols.csv"
"$bin" plot-sweep "$tmp/cols.csv" "$tmp/out.png" 2>"$tmp/err"; rc=$?
expect 2 "needs columns" "plot-sweep, other columns"

# ---- item 8: an empty schedule field keeps the run's value, the columns do not shift
printf 'rotation,eps,pe,lambda\n0,0.1,,2\n0.5,0.15,7,\n' >"$tmp/sched.csv"
"$bin" run --schedule "$tmp/sched.csv" --pe 4 --lambda 0.5 --rotations 1 --no-figures --quiet \
  --out "$tmp/sched" 2>"$tmp/err"; rc=$?
ph=$(tr -d ' \t\n' <"$tmp/sched/run.json" | grep -o '"phases":\[[^]]*\]')
want='"phases":[{"rotation":0,"eps":0.1,"lambda":2,"pe":4,"rate":1},{"rotation":0.5,"eps":0.15,"lambda":0.5,"pe":7,"rate":1}]'
[ $rc -eq 0 ] && [ "$ph" = "$want" ] && ok "schedule with empty fields: lambda 2 pe 4, then lambda 0.5 pe 7" \
  || bad "schedule with empty fields: exit $rc, $ph"

# ---- item 2: a checkpoint is checked against the run rebuilt from its command
# line before anything is read from it (was: snap_c of another shape read past
# a heap buffer, and the run ended "complete")
GRANSEG_INJECT_FAULT_STEP=500 "$bin" run --rotations 4 --snapshots 1,2,4 --raster 20 --no-figures \
  --quiet --out "$tmp/ck" 2>/dev/null
[ -e "$tmp/ck/checkpoint.h5" ] && ok "a stopped run left its checkpoint" || bad "no checkpoint to damage"
# damaged CHANGE... -- a copy of the stopped run with its checkpoint changed by h5poke
damaged() {
  rm -rf "$tmp/d"; cp -r "$tmp/ck" "$tmp/d"
  "$poke" "$tmp/d/checkpoint.h5" "$@" || bad "h5poke $*"
}
nc=$(h5dump -H -d /c "$tmp/ck/checkpoint.h5" | grep -o '( [0-9]* )' | head -1 | tr -dc 0-9)
for spec in "/snap_c 2 100:snap_c" "/snap_c 3 $nc:snap_c" "/c 10:c" "/rows 50 3:rows" \
            "/snap_raster 2 20 41:snap_raster" "/snap_rotation 9:snap_rotation" \
            "/rows 100000000000 7:rows" "/c 1000000000000:c"; do
  damaged shape ${spec%%:*}
  timeout 60 "$bin" run --resume "$tmp/d" 2>"$tmp/err"; rc=$?
  expect 2 "damaged: dataset '${spec##*:}' .*this run needs" "resume, ${spec%%:*} reshaped"
  grep -qs '"complete":[[:space:]]*true' "$tmp/d/run.json" && bad "... and run.json says complete"
done
damaged attr / mass0 0
"$bin" run --resume "$tmp/d" 2>"$tmp/err"; rc=$?
expect 2 "mass0 = 0 " "resume, mass0 0"
damaged attr / nsteps -4
"$bin" run --resume "$tmp/d" 2>"$tmp/err"; rc=$?
expect 2 "nsteps = -4" "resume, nsteps -4"
rm -rf "$tmp/d"; cp -r "$tmp/ck" "$tmp/d"
"$bin" run --resume "$tmp/d" 2>"$tmp/err"; rc=$?
[ $rc -eq 0 ] && grep -q '"complete":[[:space:]]*true' "$tmp/d/run.json" && ok "the undamaged checkpoint resumes" \
  || bad "undamaged resume: exit $rc $(cat "$tmp/err")"

# the files a run reads by path are read again by --resume: one changed since
# the start, or not found from another directory, is refused (was: the
# resumed run went on with the edited --schedule, Id 0.2870 against 0.2798);
# restored, the run resumes to the uninterrupted one's Id.  The same for the
# drum's --shape file:, stopped by SIGTERM (the N species take no file)
mkdir -p "$tmp/in" && printf 'rotation,eps\n0,0.1\n0.5,0.05\n' >"$tmp/in/s.csv"
printf 'x,z\n1,1\n-1,1\n-1,-1\n1,-1\n' >"$tmp/in/sq.csv"
(cd "$tmp/in" && GRANSEG_INJECT_FAULT_STEP=250 "$bin" run --schedule s.csv --rotations 2 \
   --checkpoint-every 0.25 --no-figures --quiet --out r 2>/dev/null
 "$bin" run --schedule s.csv --rotations 2 --no-figures --quiet --out full)
(cd "$tmp/in" || exit
 "$bin" run --shape file:sq.csv --grid 12 --rotations 400 --checkpoint-every 0.25 \
   --no-figures --quiet --out dr 2>/dev/null & p=$!
 for _ in $(seq 300); do [ -e dr/checkpoint.h5 ] && break; sleep 0.1; done # the first one
 kill -TERM $p; wait $p)
for kind in schedule shape; do
  case $kind in
    schedule) d=r f=s.csv from=0.05 to=0.07 ;;
    shape) d=dr f=sq.csv from=-1,-1 to=-1,-0.9 ;;
  esac
  [ -e "$tmp/in/$d/checkpoint.h5" ] || bad "$kind: no checkpoint"
  sed -i "s/$from/$to/" "$tmp/in/$f"
  (cd "$tmp/in" && "$bin" run --resume $d 2>"$tmp/err"); rc=$?
  expect 2 "--$kind.* $f has changed since the run in $d started" "resume, the $kind file edited"
  sed -i "s/$to/$from/" "$tmp/in/$f"
  (cd "$tmp" && "$bin" run --resume in/$d 2>"$tmp/err"); rc=$?
  expect 2 "read --$kind.*$f, which cannot be read now .*resume from the one the run started in" \
    "resume of a $kind run from another directory"
done
(cd "$tmp/in" && "$bin" run --resume r 2>"$tmp/err"); rc=$?
[ $rc -eq 0 ] && [ "$(tail -1 "$tmp/in/r/id.csv")" = "$(tail -1 "$tmp/in/full/id.csv")" ] &&
  ok "schedule file restored: resumes to the uninterrupted run's last id.csv row" ||
  bad "schedule restored: exit $rc $(head -1 "$tmp/err")"
# a finished run says so (was: "was the run started with --checkpoint-every?")
"$bin" run --resume "$tmp/in/r" 2>"$tmp/err"; rc=$?
expect 2 "the run in .*/in/r is complete \\(run.json\\): nothing to resume" "resume of a finished run"

# ---- item 5: a checkpoint past the end of its run (was: the loop, testing
# n == total, never stopped)
damaged attr / nsteps 100000
timeout 60 "$bin" run --resume "$tmp/d" 2>"$tmp/err"; rc=$?
expect 2 "at step 100000, past the end of its run \\(step 800," "resume, nsteps 100000 of 800"
damaged attr / nsteps 800
timeout 60 "$bin" run --resume "$tmp/d" 2>"$tmp/err"; rc=$?
expect 2 "dataset 'rows' is of shape 50 x 7.*needs \\(80 to 82\\) x 7" "resume, nsteps 800 = the total, rows of step 499"

# ---- item 3: dem calibrate on a dump with a NaN coordinate (was: undefined
# behaviour converting it to a bin, then exit 0 and "D": null)
"$bin" dem init "$tmp/deck" --radius 30mm --ds 1mm --dl 2mm --omega 1 >/dev/null || bad "dem init"
# dump BAD_X BAD_ID -- four frames of 400 grains in the lower half of the drum;
# grain 7 of frame 2 gets x = BAD_X and id = BAD_ID
dump() {
  awk -v bx="$1" -v bid="$2" 'BEGIN { srand(3); for (f = 0; f < 4; f++) {
    print "ITEM: TIMESTEP"; print f * 1000000; print "ITEM: NUMBER OF ATOMS"; print 400
    print "ITEM: BOX BOUNDS ff ff ff"; print "-0.03 0.03"; print "-0.01 0.01"; print "-0.03 0.03"
    print "ITEM: ATOMS id type radius x y z vx vy vz"
    for (i = 1; i <= 400; i++) { t = 1 + i % 2; a = rand() * 3.14159; q = rand() * 0.028
      x = q * cos(a + 3.14159); z = q * sin(a + 3.14159) * 0.99; id = i
      if (f == 2 && i == 7) { x = bx; id = bid }
      print id, t, (t == 1 ? 0.0005 : 0.001), x, 0, z, -z, 0, q } } }' >"$tmp/deck/dump.drum"
}
for bad in "nan 7:column 'x' is nan" "inf 7:column 'x' is inf" "0.001 -5:id -5," "0.001 1e12:id 1000000000000,"; do
  dump ${bad%%:*}
  rm -f "$tmp/deck/calibration.json"
  "$bin" dem calibrate "$tmp/deck" --from 0 --to 100 >/dev/null 2>"$tmp/err"; rc=$?
  [ $rc -ne 0 ] && grep -q "dump.drum:[0-9]*: ${bad##*:}" "$tmp/err" && [ ! -e "$tmp/deck/calibration.json" ] &&
    ok "dem calibrate, grain with x, id = ${bad%%:*}: exit $rc, $(head -1 "$tmp/err")" ||
    bad "dem calibrate, ${bad%%:*}: exit $rc, $(head -2 "$tmp/err")"
done

# ---- item 6: fields.h5 is checked before a grid is built from it (was:
# steps_per_rotation = 1000000 made plot build a huge grid, > 90 s)
for r in 20 0; do
  "$bin" run --rotations 0.5 --snapshots 0.5 --raster $r --no-figures --quiet --out "$tmp/f$r" || bad "run --raster $r"
done
# fdamaged RASTER CHANGE... -- a copy of the run with its fields.h5 changed by h5poke
fdamaged() {
  local r=$1; shift
  rm -rf "$tmp/fd"; cp -r "$tmp/f$r" "$tmp/fd"
  "$poke" "$tmp/fd/fields.h5" "$@" || bad "h5poke $*"
}
fdamaged 20 attr / steps_per_rotation 1000000
timeout 60 "$bin" plot "$tmp/fd" --quiet 2>"$tmp/err"; rc=$?
[ $rc -eq 0 ] && [ -s "$tmp/fd/map-r0.5.png" ] && ok "plot, steps_per_rotation 1e6 on the cells of 200: drawn from the raster at once" \
  || bad "plot, steps_per_rotation 1e6: exit $rc $(head -2 "$tmp/err")"
nc=$(h5dump -H -d /grid/area "$tmp/f20/fields.h5" | grep -o '( [0-9]* )' | head -1 | tr -dc 0-9)
nomatch="cells do not match this granseg and no /raster" damaged="fields.h5: damaged: /snapshots"
for spec in "0|attr / steps_per_rotation 1000000|$nomatch" "0|attr / columns 4000|$nomatch" \
            "20|attr / steps_per_rotation 2000000|steps_per_rotation = 2000000 is out of range" \
            "20|attr / cells 2.5|'cells' = 2.5 is not an integer" \
            "20|attr / format_version 99|format version 99: this granseg reads versions 1 to 2" \
            "20|shape /snapshots/c 1 100|$damaged" "20|shape /snapshots/c 3 $nc|$damaged" \
            "20|shape /snapshots/rotation 5|$damaged" "20|shape /snapshots/rotation 1000000000000|$damaged"; do
  IFS='|' read -r r change pat <<<"$spec"
  fdamaged "$r" $change
  timeout 60 "$bin" plot "$tmp/fd" --quiet 2>"$tmp/err"; rc=$?
  expect 1 "$pat" "plot, $change (raster $r)"
done
# /snapshots/c (and /grid/area, to match) declared 10^10 cells wide, nothing
# of it in the file (found by fuzz_h5: plot allocated and filled what the shape
# declared, 78 GB for a 300 KB file; refused before reading now)
ns=$(h5dump -H -d /snapshots/rotation "$tmp/f20/fields.h5" | grep -o '( [0-9]* )' | head -1 | tr -dc 0-9)
fdamaged 20 shape /grid/area 10000000000
"$poke" "$tmp/fd/fields.h5" shape /snapshots/c "$ns" 10000000000 || bad "h5poke shape /snapshots/c"
timeout 60 "$bin" plot "$tmp/fd" --quiet 2>"$tmp/err"; rc=$?
expect 1 "/snapshots/c is $ns x 10000000000, but the file does not hold that many values" \
  "plot, /snapshots/c $ns x 1e10 declared and not stored (was: allocated, found by fuzz_h5)"
fdamaged 20 shape /raster/c 1 1000000 3
timeout 60 "$bin" plot "$tmp/fd" --quiet 2>"$tmp/err"; rc=$?
[ $rc -eq 0 ] && ok "plot, /raster/c 1 x 1e6 x 3 ignored (the cells are drawn)" || bad "plot, raster reshaped: exit $rc"
# above half full the raster reaches the drum's lowest point, d - 1 (was:
# /raster/z written over [-1, 0] while the pixels spanned [d - 1, 0], and
# plot's raster fallback drew them as [-1, 0], squeezed and cut off; the
# bound 0.01 on the maps' mean RGB difference lies between the 0.0016
# measured with the fix and the 0.077 without it)
"$bin" run --fill 0.7 --rotations 0.5 --snapshots 0.5 --raster 100 --out "$tmp/f7" --quiet ||
  bad "run --fill 0.7 --raster 100"
cp "$tmp/f7/map-r0.5.png" "$tmp/f7-cells.png"
"$poke" "$tmp/f7/fields.h5" attr / steps_per_rotation 1000000 || bad "h5poke fill 0.7"
timeout 60 "$bin" plot "$tmp/f7" --quiet 2>"$tmp/err" || bad "plot from the fill 0.7 raster: $(head -1 "$tmp/err")"
if r=$(/usr/bin/python3 - "$tmp/f7/fields.h5" "$tmp/f7-cells.png" "$tmp/f7/map-r0.5.png" <<'PY'
import sys
import h5py
import numpy as np
from matplotlib.image import imread
z = h5py.File(sys.argv[1], "r")["raster/z"][:]
a, b = imread(sys.argv[2])[..., :3], imread(sys.argv[3])[..., :3]
d = float(np.abs(a - b).mean())
print("%.4f %.4f" % (z[-1], d))
sys.exit(0 if z[-1] < -1.3 and d < 0.01 else 1)
PY
); then ok "fill 0.7: /raster/z down to ${r% *} (d - 1 = -1.3197), the map from the raster as from the cells (mean |RGB difference| ${r#* })"
else bad "fill 0.7 raster: z[-1], |RGB difference| = $r"; fi

# ---- unclear messages (one line, exit 2, the value as given, the range)
"$bin" sweep --cases "$tmp" --out "$tmp/sw" 2>"$tmp/err"; rc=$?
expect 2 "cannot read $tmp: Is a directory" "a directory as --cases"

for a in "eps 0.50000001:eps = 0.50000001 is out of range" "eps 0.5000000000000001:eps = 0.5000000000000001 is out of range" \
         "lambda -1:lambda = -1 is out of range" "pe 1e-15:pe = 1e-15 is out of range: accepted 1e-6 <= pe"; do
  v=${a%%:*}
  "$bin" run --${v% *} ${v#* } --rotations 0.1 --no-figures --quiet --out "$tmp/x" 2>"$tmp/err"; rc=$?
  expect 2 "${a#*:}" "--$v"
done

# ---- found on the way: the error estimate asked at a time between its
# companions' steps twice (a signal at an output step: exit 1, not 3, in
# test_robust under load) or at every step of the run (--output-every one step)
"$bin" run --output-every 0.005 --rotations 0.1 --no-figures --quiet --out "$tmp/oe" 2>"$tmp/err"; rc=$?
[ $rc -eq 0 ] && [ "$(wc -l <"$tmp/oe/id.csv")" -eq 22 ] && ok "--output-every one step with the error estimate: 21 rows" \
  || bad "--output-every one step: exit $rc $(head -1 "$tmp/err")"

# item 9: one run or steady per --out at a time (an flock on the directory,
# held here by flock(1)); picture temporary names carry the PID as well
mkdir -p "$tmp/two"
if command -v flock >/dev/null; then
  flock "$tmp/two" sleep 3 &
  holder=$!
  sleep 0.5
  "$bin" run --rotations 0.25 --cells 10 --columns 16 --steps-per-rotation 50 --quiet --out "$tmp/two" 2>"$tmp/e1"
  r1=$?
  "$bin" steady --cells 10 --columns 16 --steps-per-rotation 50 --quiet --no-figures --out "$tmp/two" 2>"$tmp/e2"
  r2=$?
  wait $holder
  [ $r1 -eq 2 ] && [ $r2 -eq 2 ] && grep -q "another granseg run or steady is writing" "$tmp/e1" &&
    [ ! -e "$tmp/two/run.json" ] && ok "a locked --out: run and steady refused (exit 2): $(cat "$tmp/e1")" ||
    bad "a locked --out: exits $r1 $r2: $(cat "$tmp/e1" "$tmp/e2")"
  "$bin" run --rotations 0.25 --cells 10 --columns 16 --steps-per-rotation 50 --quiet --out "$tmp/two" 2>"$tmp/e1" &&
    [ -s "$tmp/two/maps.pdf" ] && [ "$(ls -a "$tmp/two" | grep -c '\.tmp' || true)" -eq 0 ] &&
    ok "the lock released: the run writes, no temporary files left" || bad "after the lock: $(cat "$tmp/e1")"
else
  bad "flock(1) (util-linux, on every Debian) is missing: the --out lock cannot be tested"
fi

# item 9: a failure while drawing (maps.pdf cannot be replaced: a directory
# of that name) exits 1 and leaves run.json marked incomplete
mkdir -p "$tmp/nodraw/maps.pdf"
"$bin" run --rotations 0.25 --cells 10 --columns 16 --steps-per-rotation 50 --quiet --out "$tmp/nodraw" 2>"$tmp/err"
rc=$?
[ $rc -eq 1 ] && grep -q '"complete":[[:space:]]*false' "$tmp/nodraw/run.json" &&
  grep -q 'cannot draw the figures' "$tmp/nodraw/run.json" &&
  ok "drawing fails: exit 1, run.json complete false ('cannot draw the figures')" ||
  bad "drawing fails: exit $rc, $(grep -o '"complete":[^,]*' "$tmp/nodraw/run.json" 2>/dev/null)"
# the same for N species: cells.csv cannot be written (a directory of that
# name), or a map cannot (was: exit 1 and run.json "complete": true)
for f in cells.csv map-c1.png; do
  rm -rf "$tmp/ms"; mkdir -p "$tmp/ms/$f"
  fig=--no-figures; [ $f = map-c1.png ] && fig=
  # shellcheck disable=SC2086
  "$bin" run --sizes 1,1.5,2 --fractions 0.3,0.3,0.4 --rotations 0.2 --cells 10 --columns 16 \
    --steps-per-rotation 50 $fig --quiet --out "$tmp/ms" 2>"$tmp/err"
  rc=$?
  [ $rc -eq 1 ] && grep -q '"complete":[[:space:]]*false' "$tmp/ms/run.json" &&
    grep -q '"granseg_version"' "$tmp/ms/run.json" &&
    ok "N species, $f unwritable: exit 1, run.json complete false ($(grep -o '"error":[^,}]*' "$tmp/ms/run.json"))" ||
    bad "N species, $f unwritable: exit $rc, $(grep -o '"complete":[^,]*' "$tmp/ms/run.json" 2>/dev/null)"
done

# messages (issue 19): one line each, exit 2, naming the value
hmsg() { # name, expected text, args...
  local name=$1 want=$2; shift 2
  "$bin" "$@" 2>"$tmp/err" >/dev/null; local rc=$?
  if [ $rc -eq 2 ] && [ "$(wc -l <"$tmp/err")" -eq 1 ] && grep -q -- "$want" "$tmp/err"; then
    ok "$name: exit 2, $(cat "$tmp/err")"
  else bad "$name: exit $rc, $(cat "$tmp/err")"; fi
}
hmsg "--diffusivity 0 (was: the closure, silently)" "diffusivity = 0 is out of range" \
  run --ds 1mm --dl 3mm --omega 0.4 --radius 140mm --delta0 21.98mm --diffusivity 0 --out "$tmp/m1"
hmsg "--pe 1e-400 (was: not a finite number)" "underflows" run --pe 1e-400 --out "$tmp/m2"
hmsg "lin:a:b:c (was: two lines)" "is not a range" sweep --lambda lin:a:b:c --pe 5 --out "$tmp/m3"
printf 'LambdaPe,pe\n5,0\n' >"$tmp/lpe0.csv"
hmsg "LambdaPe row with pe 0 (was: lambda = inf)" "pe = 0 is out of range" sweep --cases "$tmp/lpe0.csv" --out "$tmp/m4"

# items 7 and 11: resource limits estimated before anything is built
hmsg "--steps-per-rotation 100000 (was: a 7-minute build, no warning)" "building the grid would take about" \
  run --steps-per-rotation 100000 --out "$tmp/lim1"
hmsg "the same for steady" "--force to run anyway" steady --steps-per-rotation 100000 --out "$tmp/lim2"
hmsg "--raster 4000 with 40 snapshots (was: GiBs of memory, no warning)" "GiB of memory" \
  run --raster 4000 --snapshots "$(seq -s, 0.1 0.1 4.0)" --rotations 4 --out "$tmp/lim3"
[ ! -e "$tmp/lim1/run.json" ] && [ ! -e "$tmp/lim3/id.csv" ] && ok "refused runs wrote nothing" ||
  bad "a refused run wrote output"

hmsg "a 4096^3 sweep product (was: 2.7 GB before failing)" "above the limit of 1000000" \
  sweep --lambda lin:1:2:4096 --pe lin:1:2:4096 --eps lin:0.05:0.1:4096 --out "$tmp/lim4"
hmsg "a sweep case with 100000 steps per rotation" "building its grid would take about" \
  sweep --lambda 1 --pe 5 --steps-per-rotation 100000 --out "$tmp/lim5"

# found by fuzz_h5 (tests/fuzz/fuzz_h5.c): an attribute replaced by an array
# was read into one value (a stack buffer overflow under ASan; in a release
# build whatever the stack held next)
damaged array / nsteps 4 10
"$bin" run --resume "$tmp/d" 2>"$tmp/err"; rc=$?
expect 2 "incomplete or of another version" "resume, nsteps an array of 4 (was: a stack buffer overflow)"
damaged array / argv 3 run
"$bin" run --resume "$tmp/d" 2>"$tmp/err"; rc=$?
expect 2 "incomplete or of another version" "resume, argv an array of 3 strings"
fdamaged 20 array / lambda 5 1
timeout 60 "$bin" plot "$tmp/fd" --quiet 2>"$tmp/err"; rc=$?
[ $rc -eq 1 ] && grep -q "lambda" "$tmp/err" && [ "$(grep -c '' "$tmp/err")" -eq 1 ] &&
  ok "plot, fields.h5 lambda an array of 5: exit 1, $(cat "$tmp/err")" || bad "plot, lambda an array: exit $rc, $(head -3 "$tmp/err")"

# item 10: silent substitutions in the JSON files read (was: a key of another
# type fell back to the default or the closure, text after the document was
# accepted); one reader (tools/granseg/json.c) for dem.json, calibration.json
# and run.json
cp "$tmp/deck/dem.json" "$tmp/dem.json.orig"
demjson() { # SED-EXPRESSION WANT NAME: dem.json edited, then dem calibrate refuses it
  sed -e "$1" "$tmp/dem.json.orig" >"$tmp/deck/dem.json"
  rm -f "$tmp/deck/calibration.json"
  hmsg "$3" "$2" dem calibrate "$tmp/deck" --from 0 --to 100
  [ -e "$tmp/deck/calibration.json" ] && bad "$3: wrote calibration.json"
}
demjson 's/"ds":[^,]*,/"ds": "1mm",/' 'dem.json: "ds" is a string ("1mm"), expected a number' \
  'dem.json "ds": "1mm" (was: the default 1 mm, silently)'
demjson 's/"omega":[^,]*,/"omega": [1],/' '"omega" is an array, expected a number' 'dem.json "omega": [1]'
demjson 's/"dt":[^,]*,/"dt": null,/' '"dt" is null, expected a number' 'dem.json "dt": null (was: ignored)'
demjson 's/"steps_per_contact":[^,]*,/"steps_per_contact": 1e30,/' '"steps_per_contact" = 1e+30 is not an integer' \
  'dem.json "steps_per_contact": 1e30 (was: an int overflow)'
demjson 's/"seed":[^,]*,/"seed": true,/' '"seed" is a boolean, expected a number' 'dem.json "seed": true'
demjson '$s/$/ {"x": 1}/' 'text after the JSON document at line' 'dem.json with a second object after it'
demjson '1s/^/[/; $s/$/]/' 'the document is an array, expected an object' 'dem.json as an array'
cp "$tmp/dem.json.orig" "$tmp/deck/dem.json"

cal='{"ds": 0.001, "dl": 0.003, "radius": 0.075, "omega": 0.75, "mean": 0.5, "delta0": 0.01478, "D": 16.1e-6'
printf '%s, "S": "0.00029"}\n' "$cal" >"$tmp/cal1.json"
hmsg 'calibration "S": "0.00029" (was: the closure, silently)' '"S" is a string ("0.00029"), expected a number' \
  run --calibration "$tmp/cal1.json" --out "$tmp/c1"
printf '%s, "mean": "0.3"}\n' "${cal%, \"mean\": 0.5*}, \"delta0\": 0.01478, \"D\": 16.1e-6" >"$tmp/cal2.json"
hmsg 'calibration "mean": "0.3" (was: ignored)' '"mean" is a string' run --calibration "$tmp/cal2.json" --out "$tmp/c2"
printf '%s, "S": 0}\n' "$cal" >"$tmp/cal3.json"
hmsg 'calibration "S": 0 (was: the closure, silently)' 'S = 0 is out of range' run --calibration "$tmp/cal3.json" --out "$tmp/c3"
printf '%s, "D": "16e-6"}\n' "${cal%, \"D\"*}" >"$tmp/cal4.json"
hmsg 'calibration "D": "16e-6" (was: "needs the numbers", no key named)' '"D" is a string ("16e-6"), expected a number' \
  run --calibration "$tmp/cal4.json" --out "$tmp/c4"
printf '%s}\ntrailing words\n' "$cal" >"$tmp/cal5.json"
hmsg 'calibration.json with text after the object (was: accepted)' "text after the JSON document at line 2 ('trailing words" \
  run --calibration "$tmp/cal5.json" --out "$tmp/c5"
printf '%s}\n%s}\n' "$cal" "$cal" >"$tmp/cal6.json"
hmsg 'two calibration objects in one file (was: the first taken)' "text after the JSON document" \
  run --calibration "$tmp/cal6.json" --out "$tmp/c6"
{ printf '{"pad": "'; head -c 1100000 /dev/zero | tr '\0' a; printf '"}\n'; } >"$tmp/big.json"
hmsg 'a calibration.json over 1 MiB (was: "not valid JSON")' "is over 1 MiB" run --calibration "$tmp/big.json" --out "$tmp/c7"
printf '{"ds": 0.001,\n "dl": 0.003,\n "radius": }\n' >"$tmp/cal8.json"
hmsg 'calibration.json broken at line 3' "is not valid JSON (at line 3)" run --calibration "$tmp/cal8.json" --out "$tmp/c8"
hmsg 'a directory as --calibration' "it is a directory" run --calibration "$tmp" --out "$tmp/c9"
printf 'time_s,omegaXYZ\n0,1\n5,2\n' >"$tmp/otab.csv"
hmsg '--omega-table with the header time_s,omegaXYZ' "no column 'omega'" \
  run --omega-table "$tmp/otab.csv" --ds 1mm --dl 3mm --omega 0.4 --radius 140mm --delta0 21.98mm --out "$tmp/c10"

finish
