# lib.sh -- shared by the shell tests: a scratch directory removed on exit,
# ok/bad counters, and the closing line ctest and CI read.
#   . lib.sh; ...; finish
set -u
tmp=$(mktemp -d)
cleanup() { rm -rf "$tmp"; }
trap cleanup EXIT
pass=0 fail=0
ok() { echo "ok  : $*"; pass=$((pass + 1)); }
bad() { echo "FAIL: $*"; fail=$((fail + 1)); }
finish() {
  echo "$pass passed, $fail failed"
  [ $fail -eq 0 ]
}
