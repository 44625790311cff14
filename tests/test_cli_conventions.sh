#!/usr/bin/env bash
# test_cli_conventions.sh GRANSEG -- one command-line convention for every
# command: CMD --help and CMD -h print CMD's own help (a usage line naming
# CMD) on stdout and exit 0; an unknown option exits 2 with one line on
# stderr; --version; and the README's table of exit statuses is the one the
# tool uses (cli.h) and holds: 1 for a runtime failure, 2 for bad usage, 3
# for an interrupted run and an interrupted sweep.  Every command that prints
# a result takes --quiet and --json; the progress line (run, sweep) shows on
# a terminal, never in a pipe unless --progress.
bin=$1
src=$(cd "$(dirname "$0")/.." && pwd)
. "$(dirname "$0")/lib.sh"

# every command of the dispatch table in main.c, and the dem subcommands
cmds=$(grep -o '{"[a-z-]*", cmd_' "$src/tools/granseg/main.c" | cut -d'"' -f2 | tr '\n' ' ')
[ -n "$cmds" ] && ok "commands in main.c: $cmds" || bad "no command table in main.c"

"$bin" --version | grep -Eq '^granseg [0-9]+\.[0-9]+\.[0-9]+$' && ok "--version" || bad "--version"
"$bin" --help >"$tmp/top" 2>&1; rc=$?
[ $rc -eq 0 ] && ok "--help: exit 0" || bad "--help: exit $rc"
for c in $cmds; do
  grep -Eq "^(usage:)? +granseg $c( |$)" "$tmp/top" || bad "granseg --help does not list $c"
done

for c in $cmds "dem init" "dem info" "dem calibrate" "dem compare"; do
  "$bin" $c --help >"$tmp/h1" 2>"$tmp/e1"; r1=$?
  "$bin" $c -h >"$tmp/h2" 2>/dev/null; r2=$?
  first=$(grep -m1 'granseg' "$tmp/h1")
  if [ $r1 -eq 0 ] && [ $r2 -eq 0 ] && [ ! -s "$tmp/e1" ] && cmp -s "$tmp/h1" "$tmp/h2" &&
     grep -Eq "^usage: granseg $c( |$)" "$tmp/h1" && ! cmp -s "$tmp/h1" "$tmp/top"; then
    ok "$c --help / -h: its own help, '$first'"
  else
    bad "$c --help: exit $r1, -h exit $r2, first line '$first'"
  fi
  # an unknown option, first and (for the commands taking a directory) after one
  for args in "--no-such-option" "$tmp/dir --no-such-option"; do
    case "$c $args" in
      "run $tmp"* | "sweep $tmp"* | "params $tmp"* | "movie $tmp"* | "plot-sweep $tmp"* | "dem $tmp"*) continue ;;
    esac
    "$bin" $c $args >"$tmp/o" 2>"$tmp/e"; rc=$?
    if [ $rc -eq 2 ] && [ "$(wc -l <"$tmp/e")" -eq 1 ] && grep -q '^granseg: ' "$tmp/e" && [ ! -s "$tmp/o" ]; then
      ok "$c ${args/$tmp\/dir/DIR}: exit 2, '$(cat "$tmp/e")'"
    else
      bad "$c ${args/$tmp\/dir/DIR}: exit $rc, stderr '$(cat "$tmp/e")'"
    fi
  done
done
[ ! -e "$tmp/dir" ] && ok "a refused command creates nothing" || bad "$tmp/dir was created"

# the README's table: statuses 0 to 3, the values of cli.h
table=$(grep -E '^\| [0-9] \| ' "$src/README.md" | cut -d'|' -f2 | tr -d ' ' | tr '\n' ' ')
[ "$table" = "0 1 2 3 " ] && ok "README exit-status table: $table" || bad "README table: '$table'"
grep -q 'EXIT_RUNTIME = 1, EXIT_USAGE = 2, EXIT_INTERRUPTED = 3' "$src/tools/granseg/cli.h" \
  && ok "cli.h: EXIT_RUNTIME = 1, EXIT_USAGE = 2, EXIT_INTERRUPTED = 3" || bad "cli.h exit codes differ from the README"
grep -q '0 success, 1 runtime failure, 2 bad usage' "$tmp/top" && ok "granseg --help states the same table" \
  || bad "granseg --help: no exit-status table"

# 1: runtime failure (a solver fault, a failed sweep case)
small="--cells 12 --columns 24 --steps-per-rotation 60"
GRANSEG_INJECT_FAULT_STEP=5 "$bin" run $small --rotations 0.5 --no-figures --quiet --out "$tmp/fault" 2>/dev/null; rc=$?
[ $rc -eq 1 ] && ok "run with a solver fault: exit 1" || bad "run with a solver fault: exit $rc"
GRANSEG_SWEEP_FAIL=0 "$bin" sweep --lambda 1 --pe 5 $small --max-rotations 2 --min-rotations 1 \
  --out "$tmp/swfail" >/dev/null 2>&1; rc=$?
[ $rc -eq 1 ] && ok "sweep with a failed case: exit 1" || bad "sweep with a failed case: exit $rc"

# 3: interrupted (SIGTERM once it runs)
interrupted() { # name, marker file, command...
  local name=$1 marker=$2; shift 2
  "$@" >/dev/null 2>"$tmp/$name.err" &
  local pid=$! k=0
  while [ ! -e "$marker" ] && [ $k -lt 500 ] && kill -0 $pid 2>/dev/null; do sleep 0.02; k=$((k + 1)); done
  sleep 0.2
  kill -TERM $pid 2>/dev/null
  wait $pid
  local rc=$?
  [ $rc -eq 3 ] && ok "$name interrupted by SIGTERM: exit 3, '$(tail -1 "$tmp/$name.err")'" \
    || bad "$name interrupted: exit $rc, $(cat "$tmp/$name.err")"
}
interrupted run "$tmp/long/checkpoint.h5" "$bin" run $small --rotations 5000 --checkpoint-every 1 \
  --no-figures --quiet --out "$tmp/long"
interrupted sweep "$tmp/swlong/cases.done" "$bin" sweep --lambda 1,2 --pe 5 $small --threads 1 \
  --min-rotations 5000 --max-rotations 5000 --out "$tmp/swlong"
# --quiet and --json: every command that prints a result accepts --quiet
# (nothing on stdout on success) and --json (stdout is one JSON document)
isjson() { python3 -c "import json,sys; json.load(sys.stdin)" <"$1" 2>/dev/null; }
quiet_json() { # name, then the command; --quiet / --json are appended
  local name=$1; shift
  "$@" --quiet >"$tmp/q.out" 2>"$tmp/q.err"; local rq=$?
  [ $rq -eq 0 ] && [ ! -s "$tmp/q.out" ] && ok "$name --quiet: exit 0, nothing on stdout" \
    || bad "$name --quiet: exit $rq, stdout '$(head -c 200 "$tmp/q.out")' $(head -c 200 "$tmp/q.err")"
  "$@" --json >"$tmp/j.out" 2>"$tmp/j.err"; local rj=$?
  [ $rj -eq 0 ] && isjson "$tmp/j.out" && ok "$name --json: $(tr -d '\n\t' <"$tmp/j.out" | head -c 100)" \
    || bad "$name --json: exit $rj, stdout '$(head -c 200 "$tmp/j.out")' $(head -c 200 "$tmp/j.err")"
}
quick="$small --no-error-estimate --no-figures --rotations 0.5"
quiet_json run "$bin" run $quick --out "$tmp/qj"
python3 -c "import json,sys; j=json.load(sys.stdin); assert {'Id','Id_err','mass_rel_err','c_min','c_max','out'} <= set(j)" \
  <"$tmp/j.out" && ok "run --json: Id, Id_err, mass_rel_err, c_min, c_max, out" || bad "run --json keys: $(cat "$tmp/j.out")"
# the other solvers' run --json has the circle's members (was: the drum
# printed its whole run.json, N species lacked Id_err and mass_rel_err), and
# their result line is on stdout as the circle's (the drum's went to stderr)
keys="{'rotations','Id','Id_err','mass_rel_err','c_min','cells','seconds','out'}"
quiet_json "run --shape" "$bin" run --shape square --grid 12 --no-figures --rotations 0.2 --out "$tmp/qjd"
python3 -c "import json,sys; j=json.load(sys.stdin); assert $keys | {'c_max','shape'} <= set(j), j" \
  <"$tmp/j.out" && ok "run --shape --json: the circle's members and shape" || bad "run --shape --json keys: $(cat "$tmp/j.out")"
quiet_json "run --sizes" "$bin" run --sizes 1,2 --fractions 0.5,0.5 $quick --out "$tmp/qjs"
python3 -c "import json,sys; j=json.load(sys.stdin); assert $keys | {'Id_species'} <= set(j), j" \
  <"$tmp/j.out" && ok "run --sizes --json: the circle's members and Id_species" || bad "run --sizes --json keys: $(cat "$tmp/j.out")"
"$bin" run --shape square --grid 12 --no-figures --rotations 0.2 --out "$tmp/qjd" >"$tmp/d.out" 2>"$tmp/d.err"
grep -q 'Id = ' "$tmp/d.out" && [ ! -s "$tmp/d.err" ] && ok "run --shape: the result line on stdout" ||
  bad "run --shape: stdout '$(head -c 200 "$tmp/d.out")', stderr '$(head -c 200 "$tmp/d.err")'"
quiet_json sweep "$bin" sweep --lambda 1 --pe 5 $small --max-rotations 2 --min-rotations 1 --fresh --out "$tmp/sqj"
quiet_json params "$bin" params --ds 1mm --dl 3mm --omega 0.4 --radius 140mm --delta0 21.98mm
quiet_json "params --fit-delta0" "$bin" params --fit-delta0 0.2:15mm,0.4:18mm
quiet_json analyze "$bin" analyze "$tmp/qj"
printf 'ITEM: TIMESTEP\n1000\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff ff\n-0.06 0.06\n-0.01 0.01\n-0.06 0.06\nITEM: ATOMS id type x y z vx vy vz radius\n1 1 0.01 0 -0.01 0.1 0 0 0.0005\n2 2 -0.01 0 -0.02 0 0 0.1 0.001\n' >"$tmp/tiny.dump"
quiet_json "dem info" "$bin" dem info "$tmp/tiny.dump"
# the commands that only report what they wrote: --quiet
quiet_only() {
  local name=$1; shift
  "$@" --quiet >"$tmp/q.out" 2>"$tmp/q.err"; local rq=$?
  [ $rq -eq 0 ] && [ ! -s "$tmp/q.out" ] && ok "$name --quiet: exit 0, nothing on stdout" \
    || bad "$name --quiet: exit $rq, stdout '$(head -c 200 "$tmp/q.out")' $(head -c 200 "$tmp/q.err")"
}
quiet_only "dem init" "$bin" dem init "$tmp/deck"
quiet_only plot "$bin" plot "$tmp/qj"
quiet_only movie "$bin" movie --rotations 0.1 --frames-per-rotation 10 --out "$tmp/m.gif"
# too long to run here (figures) or needing a DEM run (dem calibrate, dem
# compare): the flags are documented and accepted
for c in figures "dem calibrate" "dem compare"; do
  "$bin" $c --help | grep -q -- --quiet && ok "$c --help documents --quiet" || bad "$c --help: no --quiet"
done
for c in figures "dem calibrate"; do
  "$bin" $c --help | grep -q -- --progress && ok "$c --help documents --progress" || bad "$c --help: no --progress"
done
for c in "dem calibrate" "dem compare"; do
  "$bin" $c --help | grep -q -- --json && ok "$c --help documents --json" || bad "$c --help: no --json"
done
"$bin" dem calibrate "$tmp/deck" --json --quiet --progress >/dev/null 2>"$tmp/e"
grep -q "unknown option" "$tmp/e" && bad "dem calibrate refuses --json/--quiet/--progress: $(cat "$tmp/e")" \
  || ok "dem calibrate accepts --json --quiet --progress ($(head -c 100 "$tmp/e"))"

# the progress line: never in a pipe unless asked (--progress), on a terminal by default
for c in run sweep; do
  if [ $c = run ]; then set -- "$bin" run $quick --quiet --out "$tmp/pg"
  else set -- "$bin" sweep --lambda 1 --pe 5 $small --max-rotations 2 --min-rotations 1 --fresh --quiet --out "$tmp/spg"; fi
  "$@" 2>"$tmp/pe" | cat >/dev/null
  [ ! -s "$tmp/pe" ] && ok "$c in a pipe: no progress line" || bad "$c in a pipe: stderr '$(cat "$tmp/pe")'"
  "$@" --progress 2>"$tmp/pe" | cat >/dev/null
  grep -Eq "^granseg: $c [0-9.]+/[0-9.]+ [a-z]+ done, .* left$" "$tmp/pe" && ok "$c --progress in a pipe: '$(tail -1 "$tmp/pe")'" \
    || bad "$c --progress: stderr '$(cat "$tmp/pe")'"
  "$@" --progress --no-progress 2>"$tmp/pe" | cat >/dev/null
  [ ! -s "$tmp/pe" ] && ok "$c --no-progress: none" || bad "$c --no-progress: '$(cat "$tmp/pe")'"
done
# the same for a non-circular drum (drum_cmd.c)
set -- "$bin" run --shape square --grid 16 --rotations 0.1 --no-figures --quiet --out "$tmp/dpg"
"$@" 2>"$tmp/pe" | cat >/dev/null
[ ! -s "$tmp/pe" ] && ok "run --shape in a pipe: no progress line" || bad "run --shape in a pipe: '$(cat "$tmp/pe")'"
"$@" --progress 2>"$tmp/pe" | cat >/dev/null
grep -Eq "^granseg: run [0-9.]+/[0-9.]+ rotations done, .* left$" "$tmp/pe" &&
  ok "run --shape --progress in a pipe: '$(tail -1 "$tmp/pe")'" || bad "run --shape --progress: '$(cat "$tmp/pe")'"
"$@" --progress --no-progress 2>"$tmp/pe" | cat >/dev/null
[ ! -s "$tmp/pe" ] && ok "run --shape --no-progress: none" || bad "run --shape --no-progress: '$(cat "$tmp/pe")'"
if command -v script >/dev/null; then
  script -qec "$bin run $quick --quiet --out $tmp/pty" /dev/null >"$tmp/pty.out" 2>&1
  grep -q "granseg: run .* rotations done" "$tmp/pty.out" && ok "run on a terminal (script): a progress line" \
    || bad "run on a terminal: no progress line: '$(head -c 300 "$tmp/pty.out")'"
fi

finish
