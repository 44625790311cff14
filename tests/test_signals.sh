#!/usr/bin/env bash
# test_signals.sh GRANSEG -- SIGINT and SIGTERM are honoured during every long
# phase (issue 19): a grid build that would take many minutes (allowed with
# --force), the steady solve, and a sweep case's build stop within seconds
# with exit 3 and one line saying what was interrupted, and leave no output
# that looks complete (no run.json, no fields.h5, no summary row).
# Before the library's cancellation callback (gs_set_cancel) the build ran
# to its end (over 7 minutes at 100000 steps per rotation) and steady died
# of the signal with no message.
bin=$1
. "$(dirname "$0")/lib.sh"

# interrupt SIG DELAY CMD... -- run CMD, send SIG after DELAY s; sets $rc, the
# seconds from the signal to the exit in $took, stderr in $tmp/err.  A process
# still alive 60 s after the signal is killed (rc 137).
interrupt() {
  local sig=$1 delay=$2
  shift 2
  "$@" 2>"$tmp/err" &
  local pid=$! t0
  sleep "$delay"
  kill -s "$sig" $pid
  t0=$(date +%s.%N)
  for _ in $(seq 600); do kill -0 $pid 2>/dev/null || break; sleep 0.1; done
  kill -0 $pid 2>/dev/null && kill -9 $pid
  wait $pid
  rc=$?
  took=$(echo "$(date +%s.%N) - $t0" | bc)
}

# check WHAT PATTERN DIR [SECONDS] -- exit 3 within SECONDS [5] of the signal,
# the message, DIR without outputs
check() {
  local what=$1 pat=$2 dir=$3 lim=${4:-5} left
  left=$(ls "$dir" 2>/dev/null | grep -E '^(run.json|fields.h5|fields.xmf|id.csv|checkpoint.h5)$' | tr '\n' ' ')
  if [ "$rc" -eq 3 ] && [ "$(echo "$took < $lim" | bc)" -eq 1 ] && grep -Eq "$pat" "$tmp/err" &&
     [ "$(grep -c '' "$tmp/err")" -eq 1 ] && [ -z "$left" ]; then
    ok "$what: exit 3 ${took%???????} s after the signal, $(cat "$tmp/err")"
  else
    bad "$what: exit $rc (want 3), ${took} s after the signal, left '$left', stderr: $(head -3 "$tmp/err")"
  fi
}

big=(--steps-per-rotation 100000 --force --no-figures --quiet)
interrupt INT 1 "$bin" run "${big[@]}" --out "$tmp/run-int"
check "run, SIGINT during a 100000-step grid build" \
  "interrupted by signal 2 while building the grid .*nothing was written" "$tmp/run-int"
interrupt TERM 1 "$bin" run "${big[@]}" --out "$tmp/run-term"
check "run, SIGTERM during the build" "interrupted by signal 15 while building the grid" "$tmp/run-term"
interrupt INT 1 "$bin" steady "${big[@]}" --out "$tmp/st-build"
check "steady, SIGINT during the build" "interrupted by signal 2 while building the grid" "$tmp/st-build"
# a 29000-cell steady solve (session 9: build 0.04 s, Newton 0.4 s in 2
# factorisations, then 3 s of the relaxation rate; 8 s of Newton once, when
# the signal came at 4 s, which the whole command now beats: at 1 s it
# falls in the relaxation, or in Newton for an ASan build; the signal is
# seen between factorisations, KLU's cannot be interrupted: up to 10 s
# allowed, for ASan builds on a loaded machine)
interrupt INT 1 "$bin" steady --lambda 10 --pe 100 --cells 80 --columns 160 \
  --steps-per-rotation 600 --no-error-estimate --no-figures --quiet --out "$tmp/st-solve"
check "steady, SIGINT during the Newton solve (or the relaxation rate after it)" \
  "interrupted by signal 2 while (solving for the steady state|computing the relaxation rate)" \
  "$tmp/st-solve" 10

# a sweep whose one case builds a 100000-step grid: exit 3, no case row
printf 'lambda,pe\n1,5\n' >"$tmp/c.csv"
interrupt INT 1.5 "$bin" sweep --cases "$tmp/c.csv" --steps-per-rotation 100000 --force --out "$tmp/sw"
rows=$(($(grep -c '' "$tmp/sw/summary.csv" 2>/dev/null || echo 99) - 1))
if [ "$rc" -eq 3 ] && [ "$(echo "$took < 5" | bc)" -eq 1 ] && grep -q "sweep interrupted: 0 of 1" "$tmp/err" &&
   [ "$rows" -eq 0 ] && [ "$(grep -c '' "$tmp/sw/cases.done")" -eq 1 ] &&
   grep -q '"complete": false, "cases": 1, "done": 0' "$tmp/sw/sweep.json"; then
  ok "sweep, SIGINT during a case's build: exit 3 ${took%???????} s after, no row in summary.csv or the journal, sweep.json: $(cat "$tmp/sw/sweep.json")"
else
  bad "sweep, SIGINT during a case's build: exit $rc, $took s, $rows rows, stderr: $(head -3 "$tmp/err")"
fi

# a resumed run interrupted while rebuilding its grid keeps its checkpoint
# (6000 steps per rotation: a 5 s rebuild, interrupted after 1.5 s)
GRANSEG_INJECT_FAULT_STEP=100 "$bin" run --steps-per-rotation 6000 --rotations 1 --no-figures \
  --quiet --out "$tmp/res" 2>/dev/null
if [ -e "$tmp/res/checkpoint.h5" ]; then
  sum=$(md5sum <"$tmp/res/checkpoint.h5")
  interrupt INT 1.5 "$bin" run --resume "$tmp/res"
  if [ "$rc" -eq 3 ] && grep -q "while building the grid .*the checkpoint is unchanged, continue with: granseg run --resume" "$tmp/err" &&
     [ "$(md5sum <"$tmp/res/checkpoint.h5")" = "$sum" ] && [ ! -e "$tmp/res/run.json" ]; then
    ok "run --resume, SIGINT during the rebuild: exit 3, checkpoint unchanged, $(cat "$tmp/err")"
  else
    bad "run --resume, SIGINT during the rebuild: exit $rc, stderr: $(head -3 "$tmp/err")"
  fi
else
  bad "no checkpoint from the injected fault"
fi
# the other solvers of run: a square drum's steps and an N-species run
# (before: the drum ran to its end, the signal ignored in a background job)
# (now as the circle's: the state saved for --resume, nothing else written;
# the resumed outputs are checked in test_solver_outputs.sh)
interrupt INT 2 "$bin" run --shape square --rotations 40 --quiet --out "$tmp/drum"
left=$(ls "$tmp/drum" | grep -E '^(run.json|fields.h5|id.csv)$' | tr '\n' ' ')
if [ "$rc" -eq 3 ] && [ "$(echo "$took < 10" | bc)" -eq 1 ] && [ "$(grep -c '' "$tmp/err")" -eq 1 ] &&
   grep -Eq "interrupted by signal 2 at rotation .*state saved, continue with: granseg run --resume" "$tmp/err" &&
   [ -s "$tmp/drum/checkpoint.h5" ] && [ -z "$left" ]; then
  ok "run --shape square, SIGINT during the steps: exit 3 ${took%???????} s after, checkpoint.h5 only, $(cat "$tmp/err")"
else
  bad "run --shape square, SIGINT: exit $rc, $took s, left '$left', stderr: $(head -3 "$tmp/err")"
fi
interrupt TERM 2 "$bin" run --sizes 1,1.5,2 --fractions 0.3,0.3,0.4 --rotations 400 --quiet \
  --no-figures --out "$tmp/multi"
if [ "$rc" -eq 3 ] && grep -q '"complete":[[:space:]]*false' "$tmp/multi/run.json" &&
   grep -q cancelled "$tmp/multi/run.json"; then
  ok "run --sizes, SIGTERM during the steps: exit 3, run.json complete false ($(cat "$tmp/err"))"
else
  bad "run --sizes, SIGTERM: exit $rc, $(cat "$tmp/err"), run.json: $(head -c 300 "$tmp/multi/run.json" 2>&1)"
fi
finish
