#!/usr/bin/env bash
# test_cli.sh GRANSEG -- the command line: bad input is refused with exit 2,
# a one-line message naming the value, and no output that looks complete;
# a good run writes id.csv, fields.h5 and run.json.
set -u
bin=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
ok() { echo "ok  : $*"; pass=$((pass + 1)); }
bad() { echo "FAIL: $*"; fail=$((fail + 1)); }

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
expect_usage snapshot_late "--snapshots" --rotations 1 --snapshots 2
expect_usage missing_value "--pe needs a value" --pe

"$bin" run --rotations 1 2>"$tmp/err"; rc=$?
[ $rc -eq 2 ] && grep -q -- "--out" "$tmp/err" && ok "missing --out: exit 2" || bad "missing --out: exit $rc"
touch "$tmp/afile"
"$bin" run --rotations 0.1 --out "$tmp/afile/sub" 2>"$tmp/err"; rc=$?
[ $rc -eq 2 ] && ok "unwritable output directory: exit 2, $(cat "$tmp/err")" || bad "unwritable dir: exit $rc"
"$bin" frobnicate 2>/dev/null; [ $? -eq 2 ] && ok "unknown command: exit 2" || bad "unknown command"
"$bin" --help | grep -q "usage: granseg run" && ok "--help" || bad "--help"
"$bin" --version | grep -Eq "^granseg [0-9]+\.[0-9]+\.[0-9]+$" && ok "--version" || bad "--version"

# a good run
out="$tmp/good"
if "$bin" run --lambda 1 --pe 5 --eps 0.1 --rotations 1 --snapshots 0.25,0.5,1 \
     --output-every 0.25 --out "$out" --quiet; then ok "good run exits 0"; else bad "good run"; fi
[ "$(head -1 "$out/id.csv")" = "rotation,t,Id,mass_rel_err,c_min,c_max" ] && ok "id.csv header" || bad "id.csv header"
[ "$(wc -l <"$out/id.csv")" -eq 6 ] && ok "id.csv rows at 0, 0.25, 0.5, 0.75, 1" || bad "id.csv rows: $(wc -l <"$out/id.csv")"
[ "$(head -c 4 "$out/fields.h5" | od -An -c | tr -d ' ')" = "211HDF" ] && ok "fields.h5 is HDF5" || bad "fields.h5 signature"
grep -q '"complete":[[:space:]]*true' "$out/run.json" && ok "run.json marks the run complete" || bad "run.json"
ls -a "$out" | grep -q tmp && bad "temporary files left in $out" || ok "no temporary files left"

echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
