#!/bin/bash
# test_drum_cli.sh -- `granseg run --shape` (tools/granseg/drum_cmd.c):
# --shape circle is today's solver byte for byte, a square writes id.csv,
# run.json (recording the shape) and its map, bad shapes and options are
# refused in one line with exit 2 and nothing written.
G=${1:?usage: test_drum_cli.sh path/to/granseg}
here=$(cd "$(dirname "$0")" && pwd)
. "$here/lib.sh"

"$G" run --rotations 0.5 --no-figures --quiet --out "$tmp/a" &&
  "$G" run --shape circle --rotations 0.5 --no-figures --quiet --out "$tmp/b" &&
  "$G" run --shape=circle --rotations 0.5 --no-figures --quiet --out "$tmp/c"
if cmp -s "$tmp/a/id.csv" "$tmp/b/id.csv" && cmp -s "$tmp/a/id.csv" "$tmp/c/id.csv"; then
  ok "--shape circle and --shape=circle: id.csv byte-identical to no --shape"
else bad "--shape circle changed id.csv"; fi

if "$G" run --shape square --rotations 0.2 --grid 20 --quiet --out "$tmp/sq" &&
  [ -s "$tmp/sq/id.csv" ] && [ -s "$tmp/sq/run.json" ] && [ -s "$tmp/sq/map-r0.2.png" ]; then
  ok "square: id.csv, run.json, map-r0.2.png"
else bad "square run did not write its files"; fi
rows=$(($(wc -l <"$tmp/sq/id.csv") - 1))
[ "$rows" -eq 5 ] && ok "square: 5 id.csv rows after the header (0 .. 0.2 by 0.05)" ||
  bad "square: $rows id.csv rows"
if python3 -c "import json,sys; j=json.load(open(sys.argv[1])); s=j['shape']; \
assert s['kind']=='polygon' and s['sides']==4 and s['text']=='square' and j['complete']; \
assert abs(j['result']['mass_rel_err'])<1e-12" "$tmp/sq/run.json"; then
  ok "run.json records the shape (polygon, 4 sides) and a mass error below 1e-12"
else bad "run.json lacks the shape or the mass is off"; fi
head -1 "$tmp/sq/id.csv" | grep -q '^rotation,t,Id,mass_rel_err,c_min,c_max$' &&
  ok "id.csv header as the circle's" || bad "id.csv header: $(head -1 "$tmp/sq/id.csv")"

# the accuracy printed: the layer-fitted method's measured error at its
# default resolution, and no claim for a coarser one
out=$("$G" run --shape square --rotations 0.05 --no-figures --out "$tmp/acc0" 2>&1)
if echo "$out" | grep -q "the default resolution: 2% low after half a rotation" &&
  python3 -c "import json,sys; r=json.load(open(sys.argv[1]))['resolution']; \
assert r['drum_method']=='layer' and r['columns']==32 and r['levels']==16 and 'layer_cells' not in r, r" \
  "$tmp/acc0/run.json"; then
  ok "default resolution: its measured error reported (stderr and run.json: layer grid 32 x 16)"
else bad "default: accuracy not reported: $out"; fi
out=$("$G" run --shape square --rotations 0.05 --grid 20 --no-figures --out "$tmp/acc1" 2>&1)
echo "$out" | grep -q "coarser than the default resolution.*not measured" &&
  ok "grid 20: coarser than the default, its error said to be unmeasured" ||
  bad "grid 20: accuracy not reported: $out"
# the drum-frame method's: it follows the layer's depth in cells (eps * grid):
# grid 20 at eps = 0.1 is 2 cells, not resolved; grid 60 at eps = 0.2 is 12 cells
out=$("$G" run --shape square --drum-method cartesian --rotations 0.05 --grid 20 --no-figures \
  --out "$tmp/acc1" 2>&1)
if echo "$out" | grep -q "the layer is 2 cells deep, under 5: not resolved.*--grid 100 makes it 10" &&
  python3 -c "import json,sys; r=json.load(open(sys.argv[1]))['resolution']; \
assert abs(r['layer_cells']-2)<1e-12 and 'not resolved' in r['accuracy'] and r['columns']==64, r" "$tmp/acc1/run.json"; then
  ok "cartesian, grid 20, eps 0.1: the 2-cell layer is reported unresolved (stderr and run.json)"
else bad "cartesian, grid 20: accuracy not reported: $out"; fi
out=$("$G" run --shape square --drum-method cartesian --eps 0.2 --rotations 0.05 --grid 60 \
  --no-figures --out "$tmp/acc2" 2>&1)
echo "$out" | grep -q "good to about 10%" && ok "cartesian, grid 60, eps 0.2 (12 cells): good to about 10%" ||
  bad "cartesian, grid 60, eps 0.2: $out"
"$G" run --shape square --drum-method bogus --out "$tmp/acc3" 2>"$tmp/err"; rc=$?
[ $rc -eq 2 ] && grep -q "drum-method = bogus.*accepted layer" "$tmp/err" && [ ! -e "$tmp/acc3/run.json" ] &&
  ok "--drum-method bogus: exit 2 naming the accepted values" || bad "--drum-method bogus: rc $rc $(cat "$tmp/err")"

# analyze on a drum run: the square's pattern has 4 lobes (eps = 0.2 so that
# grid 30 resolves the layer; 4 rotations, about 1 s)
if "$G" run --shape square --eps 0.2 --rotations 4 --grid 30 --no-figures --quiet --out "$tmp/lob" &&
  out=$("$G" analyze "$tmp/lob" --json) &&
  python3 -c "import json,sys; a=json.loads(sys.argv[1]); l=json.load(open(sys.argv[2]))['lobes']
assert a['dominant_mode']==4, a
assert all(a[k]==l[k] for k in ('dominant_mode','mode_strength','peak_mode','rms')), (a, l)" \
    "$out" "$tmp/lob/run.json"; then
  ok "analyze: the square's pattern has 4 lobes, --json with run.json's digits ($out)"
else bad "analyze on a square run: ${out:-failed}"; fi

for s in "rectangle:1.5" "ellipse:2" "polygon:6"; do
  if "$G" run --shape "$s" --rotations 0.05 --grid 12 --no-figures --quiet --out "$tmp/s" &&
    [ -s "$tmp/s/run.json" ]; then ok "--shape $s runs"; else bad "--shape $s failed"; fi
done

# the most sides accepted (a 4096-gon overflowed the 1024-vertex polygon
# arrays and aborted in malloc before session 6): it runs, and fields.h5
# holds its whole wall
rm -rf "$tmp/s"
if "$G" run --shape polygon:4096 --rotations 0.1 --output-every 0.1 --grid 16 --no-figures \
    --quiet --out "$tmp/s" && [ -s "$tmp/s/run.json" ] &&
    h5ls "$tmp/s/fields.h5/grid/wall_x" | grep -q "{4096}"; then
  ok "--shape polygon:4096 runs, its 4096-vertex wall in fields.h5"
else bad "--shape polygon:4096"; fi

# refusals: exit 2, one line naming the value and the range, no directory
check_refused() {
  local want=$1
  shift
  rm -rf "$tmp/bad"
  "$G" run "$@" --out "$tmp/bad" 2>"$tmp/err" >/dev/null
  local rc=$? n
  n=$(wc -l <"$tmp/err")
  if [ $rc -eq 2 ] && [ "$n" -eq 1 ] && grep -q -- "$want" "$tmp/err" && [ ! -e "$tmp/bad" ]; then
    ok "$* refused: $(cat "$tmp/err")"
  else bad "$* : rc $rc, $n lines: $(cat "$tmp/err")"; fi
}
# a drum from a file of vertices: the square, scaled, shifted and
# clockwise, runs as --shape square (Id to the digits id.csv holds)
printf '# a square, circumradius 2.5, centre (0.3, -0.2), clockwise\nx,z\n' >"$tmp/sq.csv"
awk 'BEGIN { for (k = 0; k < 4; k++) { t = atan2(1, 1) * (1 - 2 * k);
  printf "%.17g,%.17g\n", 0.3 + 2.5 * cos(t), -0.2 + 2.5 * sin(t) } }' >>"$tmp/sq.csv"
rm -rf "$tmp/f1" "$tmp/f2"
"$G" run --shape "file:$tmp/sq.csv" --grid 16 --rotations 0.25 --output-every 0.25 --no-figures \
  --quiet --out "$tmp/f1" && "$G" run --shape square --grid 16 --rotations 0.25 \
  --output-every 0.25 --no-figures --quiet --out "$tmp/f2"
if [ "$(cut -d, -f3 "$tmp/f1/id.csv")" = "$(cut -d, -f3 "$tmp/f2/id.csv")" ] &&
    grep -q '"kind":[[:space:]]*"vertices"' "$tmp/f1/run.json"; then
  ok "--shape file:SQUARE.csv runs as --shape square"
else bad "--shape file: square differs from --shape square"; fi
printf 'x,z\n1,0\n0,2\n-1,0\n0,-1\n' >"$tmp/kite.csv"
rm -rf "$tmp/kite"
if "$G" run --shape "file:$tmp/kite.csv" --fill 0.4 --grid 16 --rotations 0.5 --no-figures --quiet \
    --out "$tmp/kite" && grep -q '"fill":[[:space:]]*0.4' "$tmp/kite/run.json"; then
  ok "--shape file:KITE.csv --fill 0.4 runs (no central symmetry, the chord off the axis)"
else bad "--shape file:KITE.csv --fill 0.4 did not run"; fi
check_refused "drum method (this drum and fill; 0 is the drum-frame grid, --drum-method cartesian) = 0 is out of range: accepted 1" \
  --shape polygon:3 --drum-method cartesian
# an eps whose time step would need more than 1e9 steps per rotation (the
# count overflowed at 1e-300 and the run went on with a negative one)
check_refused "eps (non-circular drum) = 1e-300 is out of range: accepted eps >= .* at most 1e9" \
  --shape square --grid 20 --eps 1e-300 --rotations 0.05
check_refused "cannot read $tmp/none.csv" --shape "file:$tmp/none.csv"
printf 'x,y\n1,0\n' >"$tmp/xy.csv"
check_refused "no column 'z'" --shape "file:$tmp/xy.csv"
check_refused "not a regular file" --shape "file:/dev/zero"
if "$G" run --shape square --help >"$tmp/help" 2>&1 && grep -q -- "--apothem" "$tmp/help"; then
  ok "run --shape square --help prints the run's help (exit 0)"
else bad "run --shape square --help: $(head -c 200 "$tmp/help")"; fi
check_refused "polygon:N takes a side count N, an integer 3 to 4096" --shape polygon:2
check_refused "accepted 1 to 10" --shape ellipse:0.5
check_refused "rectangle:A takes a number" --shape rectangle:wide
check_refused "accepted circle, square" --shape hexagon
check_refused "^granseg: --fill = 0.99 is out of range" --shape square --fill 0.99
check_refused "^granseg: --lambda = -1 is out of range" --shape square --lambda -1
check_refused "^granseg: --columns = 0 is out of range: accepted 4 to 10000" --shape square --columns 0
check_refused "^granseg: --levels = 1 is out of range" --shape square --levels 1
check_refused "--checkpoint-every = 2 is out of range: accepted 0 .none. to rotations .1." \
  --shape square --rotations 1 --checkpoint-every 2
check_refused "--cells is not available with --shape square" --shape square --cells 40
check_refused "grid = 2 is out of range: accepted 8 to 1000" --shape square --grid 2
check_refused "lambda = -1 is out of range" --shape square --lambda -1
check_refused "rotations = 0 is out of range" --shape square --rotations 0

# the physical parameters, as for the circle with the drum's length unit
# R0: --radius R0 itself, or a regular polygon's --apothem A (R0 =
# A / cos(pi/N)); the same Lambda, Pe, eps as `granseg params`, the same run
# as those given directly
phys="--ds 1mm --dl 3mm --omega 2rpm --delta0 10mm"
# shellcheck disable=SC2086
if "$G" run --shape square --grid 16 --rotations 0.1 --no-figures --quiet $phys --radius 100mm \
    --out "$tmp/ph1" &&
  "$G" run --shape square --grid 16 --rotations 0.1 --no-figures --quiet $phys \
    --apothem 70.71067811865475mm --out "$tmp/ph2" &&
  pj=$("$G" params $phys --radius 100mm --json) &&
  python3 - "$tmp/ph1/run.json" "$tmp/ph2/run.json" "$pj" <<'EOF'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
p = json.loads(sys.argv[3])
for k, q in (("lambda", "Lambda"), ("pe", "Pe"), ("eps", "eps")):
    assert abs(a[k] - p[q]) <= 1e-12 * abs(p[q]), (k, a[k], p[q])
    assert abs(b[k] - a[k]) <= 1e-12 * abs(a[k]), (k, b[k], a[k])
assert a["physical"]["inputs_SI"]["radius"] == 0.1 and "apothem" not in a["physical"]
assert abs(b["physical"]["apothem"] - 0.0707106781186547) < 1e-12
assert abs(b["result"]["Id"] - a["result"]["Id"]) <= 1e-9 * a["result"]["Id"]
EOF
then ok "square with physical parameters: Lambda, Pe, eps as granseg params; --apothem gives R0 = A/cos(pi/4)"
else bad "square with physical parameters"; fi
# the physical run's Lambda, Pe, eps as flags (repr: every digit)
read -r -a lpe < <(python3 -c "import json,sys; j=json.load(open(sys.argv[1])); \
print(*('--%s %r' % (k, j[k]) for k in ('lambda', 'pe', 'eps')))" "$tmp/ph1/run.json")
if "$G" run --shape square --grid 16 --rotations 0.1 --no-figures --quiet "${lpe[@]}" \
    --out "$tmp/ph3" && cmp -s "$tmp/ph1/id.csv" "$tmp/ph3/id.csv"; then
  ok "the physical run's id.csv is the one of its Lambda, Pe, eps given directly"
else bad "physical and dimensionless runs differ"; fi
if "$G" run --shape square --grid 16 --rotations 0.05 --mean 1/3 --no-figures --quiet \
    --out "$tmp/m3" && python3 -c "import json,sys; \
assert abs(json.load(open(sys.argv[1]))['mean'] - 1/3) < 1e-15" "$tmp/m3/run.json"; then
  ok "--mean 1/3 with --shape, as for the circle"
else bad "--mean 1/3 with --shape"; fi
# shellcheck disable=SC2086
check_refused "not both" --shape square $phys --radius 100mm --lambda 2
# shellcheck disable=SC2086
check_refused "give --radius (the circumradius R0) or --apothem, not both" --shape square $phys \
  --radius 100mm --apothem 70mm
# shellcheck disable=SC2086
check_refused "apothem = 0 is out of range: accepted > 0" --shape square $phys --apothem 0mm
# shellcheck disable=SC2086
check_refused "apothem is for a regular polygon" --shape ellipse:2 $phys --apothem 70mm
check_refused "missing --delta0" --shape square --ds 1mm --dl 3mm --omega 2rpm --radius 100mm
# shellcheck disable=SC2086
check_refused "--law is not available with --shape square" --shape square $phys --radius 100mm \
  --law size-density:1,0.5
finish
