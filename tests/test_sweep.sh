#!/usr/bin/env bash
# test_sweep.sh GRANSEG -- granseg sweep: bad input is refused with exit 2 and
# a one-line message naming the value (and the CSV line); a CSV with extra
# columns in any order, physical SI rows and LambdaPe pair sets give the
# documented summary.csv; a failing case is recorded and does not stop the
# others; a journal of another case list is refused; a torn journal line is
# ignored; nothing is printed on stderr when it is not a terminal.
bin=$1
. "$(dirname "$0")/lib.sh"
R="--cells 12 --columns 24 --steps-per-rotation 60 --max-rotations 30"

expect_usage() { # name, expected text in message, args...
  local name=$1 want=$2; shift 2
  "$bin" sweep "$@" --out "$tmp/out_$name" 2>"$tmp/err" >/dev/null
  local rc=$? msg
  msg=$(cat "$tmp/err")
  if [ $rc -eq 2 ] && [ "$(wc -l <"$tmp/err")" -eq 1 ] && [[ "$msg" == granseg:*"$want"* ]] &&
     [ ! -e "$tmp/out_$name/summary.csv" ]; then
    ok "$name: exit 2, '$msg'"
  else
    bad "$name: exit $rc, message '$msg'"
  fi
}
csv() { printf "$2" >"$tmp/$1.csv"; echo "$tmp/$1.csv"; }

expect_usage unknown_flag "--bogus" --lambda 1 --pe 5 --bogus
expect_usage no_cases "needs --cases" --pe 5
expect_usage bad_header "no column 'pe'" --cases "$(csv h1 'lambda,eps\n1,0.1\n')"
expect_usage both_headers "not both" --cases "$(csv h2 'lambda,pe,ds\n1,5,1\n')"
expect_usage dup_header "appears twice" --cases "$(csv h3 'lambda,pe,pe\n1,5,5\n')"
expect_usage non_numeric ":3: column 'pe': 'abc'" --cases "$(csv n1 'lambda,pe,eps\n1,5,0.1\n1,abc,0.1\n')"
expect_usage empty_cell ":2: column 'lambda' is empty" --cases "$(csv n2 'lambda,pe\n,5\n')"
expect_usage field_count ":2: 2 fields" --cases "$(csv n3 'lambda,pe,eps\n1,5\n')"
expect_usage out_of_range ":2: eps = 0.7" --cases "$(csv n4 'lambda,pe,eps\n1,5,0.7\n')"
expect_usage negative_lambda "lambda = -1" --lambda -1 --pe 5
expect_usage bad_range "'log:0:1:3'" --lambda log:0:1:3 --pe 5
expect_usage phys_range ":2: radius = -0.1" --cases "$(csv p1 'ds,dl,radius,omega,delta0\n0.001,0.003,-0.1,0.4,0.02\n')"
expect_usage no_file "cannot read" --cases "$tmp/nope.csv"
expect_usage tol_range "--tol = 0" --lambda 1 --pe 5 --tol 0
expect_usage min_gt_max "--min-rotations = 9" --lambda 1 --pe 5 --min-rotations 9 --max-rotations 8
expect_usage refine_range "--refine = 0 is out of range: accepted 1 .. 16" --lambda 1 --pe 5 --refine 0

# a CSV with other columns in any order, comments and CRLF
f=$(csv good '# a comment\r\nname,eps,pe,lambda\r\na,0.1,5,1\r\nb,0.2,10,0.5\r\n')
"$bin" sweep --cases "$f" --out "$tmp/good" $R >/dev/null 2>"$tmp/err"; rc=$?
[ $rc -eq 0 ] && [ ! -s "$tmp/err" ] && ok "CSV sweep exits 0, stderr empty" || bad "CSV sweep: exit $rc, $(cat "$tmp/err")"
head -1 "$tmp/good/summary.csv" | grep -q '^index,lambda,pe,eps,mean,LambdaPe,Id_steady,t_steady,rot_steady,rotations,mass_rel_err,c_min,c_max,wall_s,status,reason' \
  && ok "summary.csv header" || bad "summary.csv header: $(head -1 "$tmp/good/summary.csv")"
[ "$(wc -l <"$tmp/good/summary.csv")" -eq 3 ] && ok "one row per case" || bad "rows: $(wc -l <"$tmp/good/summary.csv")"
grep -q '^{"complete": true, "cases": 2, "done": 2, "failed": 0, "summary": "summary.csv"}$' "$tmp/good/sweep.json" &&
  ok "sweep.json: complete, 2 of 2 cases" || bad "sweep.json: $(cat "$tmp/good/sweep.json" 2>&1)"
awk -F, 'NR>1 && ($15 != "ok" || $7 < 0.2 || $7 > 0.4 || $11 > 1e-12 || $11 < -1e-12) {b=1} END {exit b}' "$tmp/good/summary.csv" \
  && ok "both cases steady, Id in [0.2, 0.4], mass error < 1e-12" || bad "values: $(cat "$tmp/good/summary.csv")"
awk -F, 'NR==3 && $2 == 0.5 && $3 == 10 && $4 == 0.2 {f=1} END {exit !f}' "$tmp/good/summary.csv" \
  && ok "columns read by name, not position" || bad "column order"
head -1 "$tmp/good/summary.csv" | grep -q ',t_steady_s,Id_err$' \
  && awk -F, 'NR>1 && !($24 > 0 && $24 < 0.05) {b=1} END {exit b}' "$tmp/good/summary.csv" \
  && ok "Id_err column, 0 < Id_err < 0.05 for both cases" || bad "Id_err: $(cut -d, -f7,24 "$tmp/good/summary.csv")"
ls -a "$tmp/good" | grep -q tmp && bad "temporary files left" || ok "no temporary files left"

# --refine K: each case's chosen counts times K; a journal of another K is not reused
"$bin" sweep --lambda 1 --pe 5 --steady --out "$tmp/rf" --quiet
a=$(cut -d, -f7 "$tmp/rf/summary.csv" | tail -1)
"$bin" sweep --lambda 1 --pe 5 --steady --refine 2 --out "$tmp/rf" --quiet 2>"$tmp/err"; rc=$?
"$bin" sweep --lambda 1 --pe 5 --steady --refine 2 --out "$tmp/rf2" --quiet
b=$(cut -d, -f7 "$tmp/rf2/summary.csv" | tail -1)
[ $rc -eq 2 ] && grep -q "belongs to another case list or other settings" "$tmp/err" \
  && awk -v a="$a" -v b="$b" 'BEGIN { exit !(a > 0.29 && b > 0.29 && a != b) }' \
  && ok "--refine 2: Id_steady $b against $a; the journal of --refine 1 refused (exit 2)" \
  || bad "--refine in a sweep: exit $rc, Id $a, $b, $(cat "$tmp/err")"

# LambdaPe pairs and ranges
"$bin" sweep --lambda-pe log:1:100:3 --pe 2,5 --out "$tmp/lpe" $R --max-rotations 4 --min-rotations 1 >/dev/null 2>&1
awk -F, 'NR>1 {n++; if (($6 != 1 && $6 != 10 && $6 != 100) || ($2 * $3 - $6) > 1e-9 || ($6 - $2 * $3) > 1e-9) b=1} END {exit b || n != 6}' "$tmp/lpe/summary.csv" \
  && ok "--lambda-pe log:1:100:3 --pe 2,5: 6 cases, Lambda Pe = 1, 10, 100" || bad "lambda-pe sets: $(cut -d, -f2,3,6 "$tmp/lpe/summary.csv" | tr '\n' ' ')"

# physical SI rows (figure 6 of the paper)
f=$(csv phys 'ds,dl,radius,omega,delta0,diffusivity\n0.001,0.003,0.14,0.4,0.02198,2.56e-6\n')
"$bin" sweep --cases "$f" --out "$tmp/phys" $R --max-rotations 2 --min-rotations 1 >/dev/null 2>&1
awk -F, 'NR==2 && $3 > 75 && $3 < 76 && $17 == 0.001 && $23 > 0 {f=1} END {exit !f}' "$tmp/phys/summary.csv" \
  && ok "physical row: Pe = 75.5, ds and t_steady_s recorded" || bad "physical: $(cat "$tmp/phys/summary.csv")"

# a failing case is recorded with its reason; the others finish; exit 1
GRANSEG_SWEEP_FAIL=1 "$bin" sweep --lambda 1,2,3 --pe 5 --out "$tmp/fail" $R >/dev/null 2>"$tmp/err"; rc=$?
st=$(cut -d, -f15,16 "$tmp/fail/summary.csv" | tail -n +2 | tr '\n' ' ')
[ $rc -eq 1 ] && [[ "$st" == "ok, failed,injected failure (GRANSEG_SWEEP_FAIL) ok, " ]] && grep -q "1 of 3 cases failed" "$tmp/err" \
  && ok "failed case recorded, others done, exit 1" || bad "failure: exit $rc, statuses '$st', $(cat "$tmp/err")"
"$bin" sweep --lambda 1,2,3 --pe 5 --out "$tmp/fail" $R --retry-failed >/dev/null 2>&1; rc=$?
[ $rc -eq 0 ] && [ "$(cut -d, -f15 "$tmp/fail/summary.csv" | grep -c '^ok$')" -eq 3 ] && ok "--retry-failed reruns it" || bad "retry: exit $rc"

# the journal belongs to its case list
"$bin" sweep --lambda 1,2 --pe 5 --out "$tmp/fail" $R 2>"$tmp/err" >/dev/null; rc=$?
[ $rc -eq 2 ] && grep -q "belongs to another case list" "$tmp/err" && [ "$(wc -l <"$tmp/err")" -eq 1 ] \
  && ok "other case list refused: $(cat "$tmp/err")" || bad "hash check: exit $rc"
"$bin" sweep --lambda 1,2 --pe 5 --out "$tmp/fail" $R --fresh >/dev/null 2>&1 && [ "$(wc -l <"$tmp/fail/summary.csv")" -eq 3 ] \
  && ok "--fresh starts over" || bad "--fresh"

# a torn last line and a missing row: the resume ignores the one, reruns the other
d="$tmp/good"; cp "$d/summary.csv" "$tmp/ref.csv"
head -2 "$d/cases.done" >"$tmp/j" && printf '1,0.2,10,0.2,0.5,2,0.55' >>"$tmp/j" && mv "$tmp/j" "$d/cases.done"
"$bin" sweep --cases "$tmp/good.csv" --out "$d" $R >"$tmp/outp" 2>"$tmp/err"; rc=$?
cmpcols() { cut -d, -f1-13,15- "$1"; }
[ $rc -eq 0 ] && grep -q "torn last line" "$tmp/err" && grep -q "(1 now, 1 from the journal)" "$tmp/outp" &&
  diff <(cmpcols "$tmp/ref.csv") <(cmpcols "$d/summary.csv") >/dev/null \
  && ok "torn journal line ignored, missing case rerun, summary unchanged" || bad "torn line: exit $rc, $(cat "$tmp/err" "$tmp/outp")"
[ "$(grep -c '' "$d/cases.done")" -eq 3 ] && ok "journal repaired: header + 2 rows" || bad "journal: $(cat "$d/cases.done")"

# one sweep per directory at a time
"$bin" sweep --lambda 1,2 --pe 5 --out "$tmp/lock" $R --min-rotations 30 >/dev/null 2>&1 &
lpid=$!
k=0; while [ ! -s "$tmp/lock/cases.done" ] && [ $k -lt 500 ]; do sleep 0.01; k=$((k + 1)); done
"$bin" sweep --lambda 1,2 --pe 5 --out "$tmp/lock" $R --min-rotations 30 >/dev/null 2>"$tmp/err"; rc=$?
kill -0 $lpid 2>/dev/null && still=1 || still=0
wait $lpid
if [ $still -eq 0 ]; then echo "     (the first sweep ended too soon to test the lock)"
elif [ $rc -eq 2 ] && grep -q "another granseg sweep is running" "$tmp/err"; then ok "second sweep in the same DIR refused: $(cat "$tmp/err")"
else bad "lock: exit $rc, $(cat "$tmp/err")"; fi

# per-case output and --progress
"$bin" sweep --lambda 1 --pe 5 --out "$tmp/co" $R --case-output --progress >/dev/null 2>"$tmp/err"
[ "$(head -1 "$tmp/co/cases/000000/id.csv")" = "rotation,t,Id,mass_rel_err,c_min,c_max" ] && ok "--case-output writes cases/000000/id.csv" || bad "case output"
grep -q "1/1 cases done" "$tmp/err" && ok "--progress: $(tail -1 "$tmp/err")" || bad "progress: $(cat "$tmp/err")"

# --law applies to every case: g = 1 - 2c at mean 1/2 (its no-segregation composition) stays
# mixed, the size law does not; a law is part of the journal's hash; density laws refuse
# physical case files (their Lambda needs their own inputs)
"$bin" sweep --lambda 1 --pe 5 --mean 0.5 --law 1,-2 $R --no-error-estimate --quiet --out "$tmp/law" 2>/dev/null
id=$(awk -F, 'NR == 2 { print $7 }' "$tmp/law/summary.csv")
awk -v v="$id" 'BEGIN { exit !(v < 1e-20) }' && ok "sweep --law 1,-2 at mean 1/2: Id_steady $id (mixed)" \
  || bad "sweep --law 1,-2: Id_steady '$id'"
"$bin" sweep --lambda 1 --pe 5 --mean 0.5 $R --no-error-estimate --quiet --out "$tmp/law" 2>"$tmp/err"; rc=$?
[ $rc -eq 2 ] && grep -q "another case list" "$tmp/err" && ok "the size law's sweep refuses the law's journal" \
  || bad "journal of another law accepted: exit $rc"
expect_usage law_physical "need Lambda from their own inputs" --law size-density:0.3,-0.9 \
  --cases "$(csv lawp 'ds,dl,radius,omega,delta0\n0.001,0.003,0.14,0.4,0.02198\n')"

# drums in a sweep (--shape, or a case-file column shape): the drum solver
# for those cases, a last column shape in summary.csv (a sweep of circles
# keeps its columns), each drum case's Id_steady that of `granseg run
# --shape` over the same rotations, the journal resumed, bad shapes refused
expect_usage shape_col ":3: shape 'hexagon' is not known: accepted circle, square" \
  --cases "$(csv s1 'lambda,pe,shape\n1,5,square\n1,5,hexagon\n')"
expect_usage shape_flag "--shape polygon:2: polygon:N takes a side count N, an integer 3 to 4096" --lambda 1 --pe 5 --shape polygon:2
expect_usage shape_steady "drum cases take the size law and time stepping only" --lambda 1 --pe 5 --shape square --steady
expect_usage shape_grid "--grid = 4 is out of range: accepted 8 to 1000" --lambda 1 --pe 5 --shape square --grid 4
D="--grid 16 --min-rotations 2 --max-rotations 3 --no-error-estimate"
"$bin" sweep --cases "$(csv s2 'lambda,pe,shape\n1,5,square\n1,5,circle\n2,5,ellipse:1.5\n1,5,\n')" $D \
  --out "$tmp/shp" >/dev/null 2>"$tmp/err"
rc=$?
nrot=$(awk -F, 'NR == 2 {print $10}' "$tmp/shp/summary.csv")
"$bin" run --shape square --lambda 1 --pe 5 --grid 16 --rotations "$nrot" --no-figures --quiet --out "$tmp/shp-run"
want=$(tail -1 "$tmp/shp-run/id.csv" | cut -d, -f3)
got=$(awk -F, 'NR == 2 {print $7}' "$tmp/shp/summary.csv")
shapes=$(awk -F, 'NR > 1 {printf "%s ", $25}' "$tmp/shp/summary.csv")
if [ $rc -eq 0 ] && head -1 "$tmp/shp/summary.csv" | grep -q ',Id_err,shape$' &&
   [ "$shapes" = "square circle ellipse:1.5 circle " ] && [ "$got" = "$want" ] &&
   awk -F, 'NR > 1 && $14 != "" {n++} END {exit n != 4}' "$tmp/shp/summary.csv"; then
  ok "sweep with --shape column: shapes '$shapes', square Id_steady $got = run --shape square's over $nrot rotations"
else bad "sweep with shapes: exit $rc ($(head -2 "$tmp/err")), shapes '$shapes', Id $got vs $want"; fi
"$bin" sweep --cases "$tmp/s2.csv" $D --out "$tmp/shp" 2>/dev/null | grep -q "0 now, 4 from the journal" &&
  ok "sweep with shapes: the journal resumed (4 from the journal)" || bad "sweep with shapes: not resumed"
# drum cases sample Id every --output-every for t_steady: a journal of
# another interval is another case list (was: reused)
"$bin" sweep --cases "$tmp/s2.csv" $D --output-every 0.1 --out "$tmp/shp" >/dev/null 2>"$tmp/err"
[ $? -eq 2 ] && grep -q "another case list" "$tmp/err" &&
  ok "sweep with shapes: --output-every 0.1 refuses the journal of 0.05" || bad "sweep with shapes, --output-every: $(head -1 "$tmp/err")"
"$bin" sweep --lambda 1 --pe 5,10 --shape square $D --out "$tmp/shp2" >/dev/null 2>&1 &&
  [ "$(awk -F, 'NR > 1 {printf "%s ", $25}' "$tmp/shp2/summary.csv")" = "square square " ] &&
  ok "sweep --shape square: every case a square" || bad "sweep --shape square"
# a file drum's path of any length (was: 27 characters or more refused as
# "not known"), kept in summary.csv's shape column
lp="$tmp/a/path/longer/than/thirty/two/characters"
mkdir -p "$lp" && printf 'x,z\n1,1\n-1,1\n-1,-1\n1,-1\n' >"$lp/sq.csv"
"$bin" sweep --lambda 1 --pe 5 --shape "file:$lp/sq.csv" $D --out "$tmp/shp3" >/dev/null 2>"$tmp/err" &&
  [ "$(awk -F, 'NR == 2 {print $25}' "$tmp/shp3/summary.csv")" = "file:$lp/sq.csv" ] &&
  ok "sweep --shape file: with a path of ${#lp} characters" || bad "sweep --shape file:LONG: $(head -2 "$tmp/err")"
# N species in a sweep (--sizes, --fractions for every case): the case's
# Id_steady, mass drift and c_min those of `granseg run --sizes` over the same
# rotations, sizes and fractions in sweep.json, the journal resumed; refusals
S3="--sizes 1,1.5,2 --fractions 0.3,0.3,0.4"
expect_usage sp_nofrac "--fractions needs --sizes" --lambda 1 --pe 5 --fractions 0.5,0.5
expect_usage sp_count "--fractions: 2 given for 3 --sizes" --lambda 1 --pe 5 --sizes 1,1.5,2 --fractions 0.5,0.5
expect_usage sp_sum "--fractions sum to 1.1" --lambda 1 --pe 5 --sizes 1,2 --fractions 0.5,0.6
expect_usage sp_steady "no --steady, --law, --mean" --lambda 1 --pe 5 $S3 --steady
expect_usage sp_mean "no --steady, --law, --mean" --lambda 1 --pe 5 $S3 --mean 0.3
expect_usage sp_shape "--sizes runs circular drums only" --lambda 1 --pe 5 $S3 --shape square
expect_usage sp_phys "--sizes needs the cases as lambda,pe,eps" $S3 \
  --cases "$(csv sp1 'ds,dl,radius,omega,delta0\n0.001,0.003,0.1,0.4,0.02\n')"
SP="--min-rotations 2 --max-rotations 3 --no-error-estimate --cells 12 --columns 24 --steps-per-rotation 60"
"$bin" sweep --lambda 1,2 --pe 5 $S3 $SP --out "$tmp/sp" >/dev/null 2>"$tmp/err"
rc=$?
nrot=$(awk -F, 'NR == 3 {print $10}' "$tmp/sp/summary.csv")
"$bin" run $S3 --lambda 2 --pe 5 --cells 12 --columns 24 --steps-per-rotation 60 --rotations "$nrot" \
  --no-figures --quiet --out "$tmp/sp-run"
want=$(tail -1 "$tmp/sp-run/id.csv" | cut -d, -f3)
got=$(awk -F, 'NR == 3 {print $7}' "$tmp/sp/summary.csv")
# c_min: over every step in the sweep, at least as low as any row of id.csv
cmin=$(awk -F, 'NR == 3 {print $12}' "$tmp/sp/summary.csv")
low=$(awk -F, -v c="$cmin" 'NR > 1 && $9 < c {n++} END {print n + 0}' "$tmp/sp-run/id.csv")
if [ $rc -eq 0 ] && [ "$got" = "$want" ] && [ "$low" -eq 0 ] && [ "$(head -1 "$tmp/sp/summary.csv" | tr -cd , | wc -c)" -eq 23 ] &&
   grep -q '"sizes": \[1, 1.5, 2\], "fractions": \[0.3, 0.3, 0.4\]' "$tmp/sp/sweep.json"; then
  ok "sweep --sizes: case 1's Id_steady $got = run --sizes's over $nrot rotations, c_min $cmin below every id.csv row's; sizes and fractions in sweep.json"
else bad "sweep --sizes: exit $rc ($(head -2 "$tmp/err")), got '$got', want '$want', $(cat "$tmp/sp/sweep.json")"; fi
"$bin" sweep --lambda 1,2 --pe 5 $S3 $SP --out "$tmp/sp" 2>/dev/null | grep -q "0 now, 2 from the journal" &&
  ok "sweep --sizes: the journal resumed" || bad "sweep --sizes: not resumed"
"$bin" sweep --lambda 1,2 --pe 5 $SP --out "$tmp/sp" >/dev/null 2>"$tmp/err"
[ $? -eq 2 ] && grep -q "another case list" "$tmp/err" &&
  ok "the bidisperse sweep refuses the N-species journal" || bad "bidisperse over N-species journal: $(cat "$tmp/err")"
finish
