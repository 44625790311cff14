#!/usr/bin/env bash
# test_cli.sh GRANSEG -- the command line: bad input is refused with exit 2,
# a one-line message naming the value, and no output that looks complete;
# a good run writes id.csv, fields.h5 and run.json.
bin=$1
. "$(dirname "$0")/lib.sh"

expect_usage() { # name, expected text in message, args...
  local name=$1 want=$2; shift 2
  local out="$tmp/$name"
  "$bin" run "$@" --out "$out" 2>"$tmp/err" >/dev/null
  local rc=$? msg
  msg=$(cat "$tmp/err")
  if [ $rc -eq 2 ] && [ "$(wc -l <"$tmp/err")" -eq 1 ] && [[ "$msg" == granseg:*"$want"* ]] &&
     [ ! -e "$out/run.json" ] && [ ! -e "$out/id.csv" ]; then
    ok "$name: exit 2, '$msg'"
  else
    bad "$name: exit $rc, message '$msg'"
  fi
}

expect_usage unknown_flag "--bogus" --bogus 3
expect_usage not_a_number "'abc'" --pe abc
expect_usage trailing_junk "'5x'" --pe 5x
expect_usage eps_ge_1 "eps = 1" --eps 1
expect_usage pe_zero "pe = 0" --pe 0
expect_usage lambda_negative "lambda = -1" --lambda -1
expect_usage mean_outside "mean = 1.5" --mean 1.5
expect_usage rotations_zero "rotations = 0" --rotations 0
expect_usage cells_small "cells = 2" --cells 2
expect_usage law_too_many "at most 4 values" --law 1,2,3,4,5
expect_usage law_range "law[0] = 10000 is out of range" --law 1e4
expect_usage law_empty "not a finite number" --law abc
PHYS="--ds 2mm --radius 140mm --omega 0.5 --delta0 10mm"
expect_usage law_sd_nocoef "size-density:A,B" --law size-density
expect_usage law_sd_one "two coefficients A,B" --law size-density:1
expect_usage law_sd_range "A + B = 1200" --law size-density:600,600
expect_usage law_density_rho "missing --rho-s" $PHYS --law density
expect_usage law_density_cd "missing --density-constant" $PHYS --law density --rho-s 7800 --rho-l 2500
expect_usage law_density_neg "rho_s = -1 is out of range" $PHYS --law density --rho-s -1 --rho-l 2500 --density-constant 0.1
expect_usage law_density_dl "dl = 0.003 is out of range" $PHYS --dl 3mm --law density --rho-s 7800 --rho-l 2500 --density-constant 0.1
expect_usage law_rho_pair "both --rho-s and --rho-l" $PHYS --dl 4mm --rho-s 2500
expect_usage law_cd_unused "only by --law density" $PHYS --dl 4mm --density-constant 0.1
expect_usage densities_one "give two densities" $PHYS --law density --densities 2500 --density-constant 0.1
expect_usage densities_both "use one" $PHYS --law density --densities 2500,7800 --rho-s 2500 --density-constant 0.1
expect_usage densities_range "rho_l = -7800 is out of range" $PHYS --law density --densities 2500,-7800 --density-constant 0.1
# --densities RS,RL is --rho-s RS --rho-l RL: the same derived groups
a=$("$bin" params $PHYS --law density --densities 2500,7800 --density-constant 0.1 --json 2>&1)
b=$("$bin" params $PHYS --law density --rho-s 2500 --rho-l 7800 --density-constant 0.1 --json 2>&1)
[ -n "$a" ] && [ "$a" = "$b" ] && ok "--densities 2500,7800 = --rho-s 2500 --rho-l 7800 (params --json)" || bad "--densities differs from --rho-s/--rho-l: $a / $b"
expect_usage sizes_one "give 2 to 16 diameters" --sizes 1 --fractions 1
expect_usage sizes_nfrac "2 given for 3 --sizes" --sizes 1,1.5,2 --fractions 0.5,0.5
expect_usage sizes_sum "sum to 1.1" --sizes 1,2 --fractions 0.5,0.6
expect_usage sizes_frac_range "accepted 0 < f < 1" --sizes 1,2 --fractions 0,1
expect_usage sizes_nosizes "--fractions needs --sizes" --fractions 0.5,0.5
expect_usage sizes_law "size law only" --sizes 1,2 --fractions 0.5,0.5 --law 1,-2
expect_usage sizes_mean "give --fractions" --sizes 1,2 --fractions 0.5,0.5 --mean 0.3
expect_usage sizes_ds "not both" $PHYS --dl 3mm --sizes 1mm,2mm --fractions 0.5,0.5
expect_usage sizes_bad "'1xx'" --sizes 1xx,2 --fractions 0.5,0.5
expect_usage snapshot_late "--snapshots" --rotations 1 --snapshots 2
expect_usage missing_value "--pe needs a value" --pe

"$bin" run --rotations 1 2>"$tmp/err"; rc=$?
[ $rc -eq 2 ] && grep -q -- "--out" "$tmp/err" && ok "missing --out: exit 2" || bad "missing --out: exit $rc"
touch "$tmp/afile"
"$bin" run --rotations 0.1 --out "$tmp/afile/sub" 2>"$tmp/err"; rc=$?
[ $rc -eq 2 ] && ok "unwritable output directory: exit 2, $(cat "$tmp/err")" || bad "unwritable dir: exit $rc"
"$bin" frobnicate 2>/dev/null; [ $? -eq 2 ] && ok "unknown command: exit 2" || bad "unknown command"
"$bin" --help | grep -q "usage: granseg run" && ok "--help" || bad "--help"
for c in run plot plot-sweep movie figures analyze params sweep; do
  "$bin" $c --help | grep -q "usage: granseg" && ok "$c --help" || bad "$c --help"
done
"$bin" --version | grep -Eq "^granseg [0-9]+\.[0-9]+\.[0-9]+$" && ok "--version" || bad "--version"

# a good run
out="$tmp/good"
if "$bin" run --lambda 1 --pe 5 --eps 0.1 --rotations 1 --snapshots 0.25,0.5,1 \
     --output-every 0.25 --out "$out" --quiet; then ok "good run exits 0"; else bad "good run"; fi
[ "$(head -1 "$out/id.csv")" = "rotation,t,Id,mass_rel_err,c_min,c_max,Id_err" ] && ok "id.csv header" || bad "id.csv header"
[ "$(wc -l <"$out/id.csv")" -eq 6 ] && ok "id.csv rows at 0, 0.25, 0.5, 0.75, 1" || bad "id.csv rows: $(wc -l <"$out/id.csv")"
[ "$(head -c 4 "$out/fields.h5" | od -An -c | tr -d ' ')" = "211HDF" ] && ok "fields.h5 is HDF5" || bad "fields.h5 signature"
grep -q '"complete":[[:space:]]*true' "$out/run.json" && ok "run.json marks the run complete" || bad "run.json"
ls -a "$out" | grep -q tmp && bad "temporary files left in $out" || ok "no temporary files left"

# physical parameters
P="--ds 1mm --dl 3mm --omega 0.4 --radius 140mm --delta0 21.98mm"
j=$("$bin" params $P --diffusivity 2.56mm2/s --json); rc=$?
if [ $rc -eq 0 ]; then
  missing=""
  for k in S delta0 gamma_dot D eps Lambda Pe LambdaPe Fr; do
    echo "$j" | grep -q "\"$k\":" || missing="$missing $k"
  done
  [ -z "$missing" ] && ok "params --json has every key" || bad "params --json lacks$missing"
  echo "$j" | grep -Eq '"Pe":[[:space:]]*75\.4' && ok "params: Pe = 75.49 for figure 6" || bad "params Pe"
else bad "params --json exit $rc"; fi
"$bin" params $P --diffusivity 0.00000256 --json | grep -Eq '"Pe":[[:space:]]*75\.4' && ok "plain SI diffusivity" || bad "plain SI"
e=$("$bin" params --ds 1mm --dl 3mm --omega 3.8197rpm --radius 14cm --delta0 0.02198 --json |
  grep -Eo '"eps":[[:space:]]*[0-9.e+-]+' | grep -Eo '[0-9.e+-]+$')
awk -v e="$e" 'BEGIN { exit !(e > 0.156999 && e < 0.157001) }' && ok "rpm, cm and plain metres" ||
  bad "units rpm/cm/m: eps = $e"
expect_params() { # name, expected text, args...
  local name=$1 want=$2; shift 2
  "$bin" params "$@" 2>"$tmp/err" >/dev/null; local rc=$?
  if [ $rc -eq 2 ] && grep -q -- "$want" "$tmp/err"; then ok "params $name: exit 2, $(head -1 "$tmp/err")"
  else bad "params $name: exit $rc, $(cat "$tmp/err")"; fi
}
expect_params unknown_unit "unknown unit 'furlong'" $P --ds 1furlong
expect_params missing_delta0 "missing --delta0" --ds 1mm --dl 3mm --omega 0.4 --radius 140mm
expect_params both_D "not both" $P --diffusivity 2.56mm2/s --diffusion-constant 0.04
expect_params negative "radius = -0.14" --ds 1mm --dl 3mm --omega 0.4 --radius -140mm --delta0 21.98mm
expect_params not_number "'abc'" $P --omega abc
"$bin" params $P --omega 0.01 2>"$tmp/err" >/dev/null
grep -q "warning: Froude number below" "$tmp/err" && ok "slow drum warns of slumping" || bad "no Froude warning"
expect_usage mixed_sets "not both" --lambda 1 $P
"$bin" params --fit-delta0 0.25:7.17mm,0.5:8.47mm,0.75:9.54mm --omega 0.5 --json | grep -Eq '"beta":[[:space:]]*0\.25[78]' \
  && ok "params --fit-delta0: beta = 0.258 from figure 2" || bad "fit-delta0"
expect_params fit_bad "not OMEGA:DELTA0" --fit-delta0 0.25
# named laws in params: the density law's Lambda from S_D = C_D d ln(rho_s/rho_l) (checked
# against the formula here), size-density's c* = (A + B)/B
DP="--ds 2mm --radius 140mm --omega 0.5 --delta0 8mm --law density --rho-s 7800 --rho-l 2500"
j=$("$bin" params $DP --density-constant 0.1 --json); rc=$?
want=$(awk 'BEGIN { sd = 0.1 * 2e-3 * log(7800 / 2500); e = 8 / 140;
                    printf "%.5g", sd * (1 - e * e) / (0.14 * e * e * e) }')
got=$(echo "$j" | sed -n 's/.*"Lambda":[[:space:]]*\([-0-9.e+]*\).*/\1/p' | awk '{ printf "%.5g", $1 }')
[ $rc -eq 0 ] && [ "$got" = "$want" ] && ok "params --law density: Lambda $got (S_D formula $want)" \
  || bad "params --law density: exit $rc, Lambda '$got', expected $want"
j=$("$bin" params --ds 1mm --dl 3mm --radius 140mm --omega 0.5 --delta0 8mm \
    --law size-density:0.3,-0.9 --json)
echo "$j" | grep -Eq '"c_star":[[:space:]]*0\.66666666' && ok "params --law size-density: c* = 2/3" \
  || bad "params size-density c*: $j"
"$bin" params --ds 1mm --dl 3mm --radius 140mm --omega 0.5 --delta0 8mm --rho-s 2500 \
  --rho-l 7800 2>"$tmp/err" >/dev/null
grep -q "size law ignores the densities" "$tmp/err" && ok "params: densities under the size law warn" \
  || bad "params: no density warning"
e35=$("$bin" params $P --fill 0.35 --json | grep -o '"eps":[^,]*' | tr -d ' \t' | cut -d: -f2)
awk -v e="$e35" 'BEGIN {exit !(e > 0.1575 && e < 0.17)}' && ok "params --fill 0.35: eps = delta0/L = $e35 > delta0/R0" \
  || bad "params --fill: eps $e35"
# the printed formulas follow the fill (were the half-full ones beside
# values of any fill)
pf=$("$bin" params $P --fill 0.35)
ph=$("$bin" params $P)
echo "$pf" | grep -q 'fill = 0.35' && echo "$pf" | grep -q 'eps .*(delta0 / L)' &&
  echo "$pf" | grep -q 'surface chord' && echo "$pf" | grep -q 'S gamma_dot / (omega delta0)' &&
  echo "$pf" | grep -q 'omega ((L^2 - 2 d delta0)/delta0^2 - 1)' &&
  echo "$ph" | grep -q 'eps .*(delta0 / R0)' && ! echo "$ph" | grep -q 'surface chord' &&
  ok "params --fill 0.35 prints the formulas of that fill, half full the half-full ones" ||
  bad "params --fill: formulas $(echo "$pf" | grep eps)"
out="$tmp/phys"
if "$bin" run $P --diffusivity 2.56mm2/s --rotations 0.5 --out "$out" --quiet; then
  head -1 "$out/id.csv" | grep -q ",time_s,Id_err$" && ok "physical run: id.csv has time_s" || bad "time_s column"
  grep -q '"physical"' "$out/run.json" && grep -Eq '"Lambda":[[:space:]]*0\.51' "$out/run.json" \
    && ok "physical run: run.json records both sets" || bad "run.json physical block"
else bad "physical run failed"; fi

# resolution from the case, explicit flags win, and the error bar
out="$tmp/auto100"
"$bin" run --lambda 10 --pe 10 --rotations 0.5 --no-figures --out "$out" >"$tmp/msg" 2>&1
grep -Eq '"focus_cells":[[:space:]]*[1-9]' "$out/run.json" && grep -q '"automatic":[[:space:]]*true' "$out/run.json" \
  && ok "Lambda Pe = 100: automatic resolution adds focus bands, run.json says why" || bad "auto focus"
grep -q "Id = [0-9.]* ± [0-9.e-]* (discretisation)" "$tmp/msg" && ok "final line: $(grep -o 'Id = [^,]*' "$tmp/msg")" \
  || bad "final line has no error bar: $(cat "$tmp/msg")"
awk -F, 'NR > 2 && !($7 > 0) {bad = 1} END {exit bad}' "$out/id.csv" && grep -q '"Id_err"' "$out/run.json" \
  && ok "every id.csv row after the start has Id_err > 0; run.json has Id_err" || bad "Id_err column"
out="$tmp/given"
"$bin" run --lambda 10 --pe 10 --cells 30 --focus-cells 0 --rotations 0.25 --no-error-estimate \
  --no-figures --quiet --out "$out"
grep -Eq '"cells":[[:space:]]*30,' "$out/run.json" && grep -Eq '"focus_cells":[[:space:]]*0,?$' "$out/run.json" \
  && [ "$(head -1 "$out/id.csv")" = "rotation,t,Id,mass_rel_err,c_min,c_max" ] \
  && ok "--cells 30 --focus-cells 0 win; --no-error-estimate drops Id_err" || bad "explicit resolution flags"
# --refine K: every count the case chooses times K (Lambda = Pe = 10: 40 + 10
# bands, 96 columns, 200 steps, 2 sub-steps), a count given stays
out="$tmp/refine"
"$bin" run --lambda 10 --pe 10 --refine 2 --columns 100 --rotations 0.1 --no-error-estimate \
  --no-figures --quiet --out "$out"
grep -Eq '"cells":[[:space:]]*80,' "$out/run.json" && grep -Eq '"focus_cells":[[:space:]]*20,' "$out/run.json" \
  && grep -Eq '"columns":[[:space:]]*100,' "$out/run.json" \
  && grep -Eq '"steps_per_rotation":[[:space:]]*400,' "$out/run.json" \
  && grep -Eq '"max_substeps":[[:space:]]*4,' "$out/run.json" && grep -Eq '"refine":[[:space:]]*2' "$out/run.json" \
  && grep -q 'every count times 2 (--refine 2)' "$out/run.json" \
  && ok "--refine 2: 80 + 20 bands, 400 steps, 4 sub-steps; --columns 100 wins; run.json says so" \
  || bad "--refine 2: $(grep -E '"(cells|focus_cells|columns|steps_per_rotation|max_substeps|refine)"' "$out/run.json" | tr -d '\n\t')"
expect_usage refine_zero "--refine = 0 is out of range: accepted 1 .. 16" --refine 0
expect_usage refine_big "--refine = 17 is out of range: accepted 1 .. 16" --refine 17
expect_usage refine_word "'two'" --refine two

# N species: a tridisperse run writes id.csv with per-species Id, cells.csv with the mean
# diameter, a complete run.json; N = 2 gives the bidisperse run's Id (same Lambda, kappa = 1)
RES="--cells 20 --columns 32 --steps-per-rotation 100 --quiet"
out="$tmp/tri"
"$bin" run --sizes 1,1.5,2 --fractions 1/3,1/3,1/3 --rotations 0.5 $RES --out "$out"; rc=$?
[ $rc -eq 0 ] && [ "$(head -1 "$out/id.csv")" = "rotation,t,Id,Id_1,Id_2,Id_3,mass_rel_err_max,sum_err,c_min" ] \
  && head -1 "$out/cells.csv" | grep -q ',c_3,dbar$' && grep -Eq '"complete":[[:space:]]*true' "$out/run.json" \
  && [ -s "$out/map-dbar.png" ] && [ -s "$out/map-c3.png" ] \
  && awk -F, 'NR > 1 && ($8 > 1e-13 || $9 < -1e-15 || $7 > 1e-12) {bad = 1} END {exit bad}' "$out/id.csv" \
  && ok "run --sizes 1,1.5,2: id.csv (sum, c_min and mass columns within round-off), cells.csv, run.json" \
  || bad "run --sizes: exit $rc"
"$bin" run --sizes 1,2 --fractions 0.3,0.7 --rotations 0.5 $RES --out "$tmp/n2"
"$bin" run --mean 0.3 --rotations 0.5 $RES --no-error-estimate --no-figures --out "$tmp/b2"
a=$(tail -1 "$tmp/n2/id.csv" | cut -d, -f3); b=$(tail -1 "$tmp/b2/id.csv" | cut -d, -f3)
awk -v a="$a" -v b="$b" 'BEGIN { exit !(b > 0 && (a - b) < 1e-9 && (b - a) < 1e-9) }' \
  && ok "run --sizes 1,2 --fractions 0.3,0.7: Id $a = the bidisperse run's $b" || bad "N = 2 Id $a vs $b"
"$bin" steady --sizes 1,1.5,2 --fractions 1/3,1/3,1/3 --out "$tmp/st" 2>"$tmp/err"; rc=$?
[ $rc -eq 2 ] && grep -q "not solved by the steady solver" "$tmp/err" && ok "steady --sizes refused (exit 2)" \
  || bad "steady --sizes: exit $rc $(cat "$tmp/err")"

finish
