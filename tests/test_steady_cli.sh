#!/usr/bin/env bash
# test_steady_cli.sh GRANSEG -- `granseg steady`: the steady state with its
# error bar, a run's outputs with one snapshot at rotation -1, figures that
# `granseg plot` redraws; options of time and modulation refused with exit 2
# and no output; the same Id as the library's time stepping converges to
# (tests/test_steady.c checks the field).
bin=$1
. "$(dirname "$0")/lib.sh"

out="$tmp/s"
if "$bin" steady --lambda 1 --pe 5 --cells 20 --columns 32 --steps-per-rotation 100 \
     --out "$out" >"$tmp/log" 2>&1; then
  ok "steady: exit 0: $(head -1 "$tmp/log")"
else
  bad "steady: exit $?: $(cat "$tmp/log")"
fi
for f in fields.h5 fields.xmf id.csv run.json map-steady.png maps.pdf profile.png; do
  [ -s "$out/$f" ] && ok "steady wrote $f" || bad "steady did not write $f"
done
[ ! -e "$out/id.png" ] && ok "no id.png (no history)" || bad "id.png drawn for a steady state"
rows=$(tail -n +2 "$out/id.csv" | wc -l)
row=$(tail -1 "$out/id.csv")
[ "$rows" -eq 1 ] && [[ "$row" == -1,-1,* ]] && ok "id.csv: one row at rotation -1: $row" ||
  bad "id.csv: $rows rows, last '$row'"
if grep -q '"command":[[:space:]]*"steady"' "$out/run.json" &&
   grep -q '"complete":[[:space:]]*true' "$out/run.json" &&
   grep -q '"method":[[:space:]]*"Newton"' "$out/run.json" &&
   grep -q '"Id_err"' "$out/run.json"; then
  ok "run.json: command steady, complete, Newton, Id_err"
else
  bad "run.json: $(head -c 400 "$out/run.json")"
fi
# the printed Id is the one in id.csv, to its printed digits
printed=$(sed -n 's/.*Id = \([0-9.]*\) ± .*/\1/p' "$tmp/log")
stored=$(echo "$row" | cut -d, -f3)
dec=${printed#*.}
want=$(printf "%.${#dec}f" "$stored")
[ -n "$printed" ] && [ "$printed" = "$want" ] && ok "printed Id $printed = id.csv's $stored" ||
  bad "printed Id '$printed', id.csv $stored"
# time stepping of the same case for long enough agrees (Lambda Pe = 5 at this
# resolution: 60 rotations leave 1.5e-7 of Id, measured)
"$bin" run --lambda 1 --pe 5 --cells 20 --columns 32 --steps-per-rotation 100 --rotations 60 \
  --no-figures --no-error-estimate --quiet --out "$tmp/r" 2>"$tmp/err"
idr=$(tail -1 "$tmp/r/id.csv" | cut -d, -f3)
if awk -v a="$stored" -v b="$idr" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= 1e-4 * a) }'; then
  ok "run of 60 rotations: Id $idr, steady $stored (within 1e-4 relative)"
else
  bad "run of 60 rotations: Id $idr, steady $stored"
fi
# granseg plot redraws a steady directory
rm -f "$out/map-steady.png"
"$bin" plot "$out" --quiet 2>"$tmp/err" && [ -s "$out/map-steady.png" ] &&
  ok "granseg plot redraws map-steady.png" || bad "granseg plot: $(cat "$tmp/err")"
# --json
js=$("$bin" steady --cells 20 --columns 32 --steps-per-rotation 100 --no-figures --json \
       --out "$tmp/j" 2>/dev/null)
[[ "$js" == "{"*'"Id":'*'"Id_err":'*'"factorisations":'*"}" ]] && ok "--json: $js" ||
  bad "--json: '$js'"

# sweep --steady: the same Id_steady as granseg steady, t_steady empty, its
# journal apart from the time-stepped sweep's
res=(--cells 20 --columns 32 --steps-per-rotation 100)
if "$bin" sweep --lambda 1,2 --pe 5 --steady --case-output "${res[@]}" --no-progress --quiet \
     --out "$tmp/sw" 2>"$tmp/err"; then
  r0=$(awk -F, '$1 == 0' "$tmp/sw/summary.csv")
  idsw=$(echo "$r0" | cut -d, -f7) tst=$(echo "$r0" | cut -d, -f8) status=$(echo "$r0" | cut -d, -f15)
  [ "$status" = ok ] && [ -z "$tst" ] && [ "$idsw" = "$stored" ] &&
    ok "sweep --steady: case 0 ok, Id_steady $idsw = granseg steady's, t_steady empty" ||
    bad "sweep --steady: '$r0' (steady: $stored)"
  [[ "$(tail -1 "$tmp/sw/cases/000000/id.csv")" == -1,-1,* ]] &&
    ok "sweep --steady --case-output: one row at rotation -1" || bad "case output: $(cat "$tmp/sw/cases/000000/id.csv")"
  "$bin" sweep --lambda 1,2 --pe 5 "${res[@]}" --max-rotations 4 --no-progress --quiet \
    --out "$tmp/sw" 2>"$tmp/err"
  rc=$?
  [ $rc -eq 2 ] && ok "the time-stepped sweep refuses the steady sweep's journal: $(head -1 "$tmp/err")" ||
    bad "same --out without --steady: exit $rc"
else
  bad "sweep --steady: $(cat "$tmp/err")"
fi

expect_usage() { # name, expected text in message, args...
  local name=$1 want=$2; shift 2
  local o="$tmp/$name"
  "$bin" steady "$@" --out "$o" 2>"$tmp/err" >/dev/null
  local rc=$? msg
  msg=$(cat "$tmp/err")
  if [ $rc -eq 2 ] && [ "$(wc -l <"$tmp/err")" -eq 1 ] && [[ "$msg" == granseg:*"$want"* ]] &&
     [ ! -e "$o/run.json" ] && [ ! -e "$o/id.csv" ]; then
    ok "$name: exit 2, '$msg'"
  else
    bad "$name: exit $rc, message '$msg'"
  fi
}
expect_usage rotations "--rotations is an option of run" --rotations 4
expect_usage snapshots "--snapshots is an option of run" --snapshots 1,2
expect_usage resume "--resume is an option of run" --resume "$tmp/x"
expect_usage modulated "constant rotation" --eps-low 0.05 --forcing-frequency 2
expect_usage unknown "unknown option '--bogus' for steady" --bogus 1
expect_usage maxrot "max-rotations = -1" --max-rotations -1
expect_usage pe "pe = 0" --pe 0
expect_usage advection "--advection = 2 is not solved directly" --advection 2
"$bin" steady --help | grep -q "usage: granseg steady" && ok "steady --help" || bad "steady --help"

# --no-relaxation: the same steady state and bar, no slowest_mode
if "$bin" steady --lambda 1 --pe 5 --cells 20 --columns 32 --steps-per-rotation 100 \
     --no-relaxation --no-figures --quiet --out "$tmp/nr" &&
   python3 - "$out/run.json" "$tmp/nr/run.json" <<'EOF2'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:])
assert "slowest_mode" in a["steady"] and "slowest_mode" not in b["steady"]
assert a["final"]["Id"] == b["final"]["Id"] and a["final"]["Id_err"] == b["final"]["Id_err"]
assert b["complete"]
EOF2
then ok "--no-relaxation: the same Id and Id_err, no slowest_mode"
else bad "--no-relaxation"; fi
finish
