#!/usr/bin/env bash
# test_sweep_mpi.sh GRANSEG MPIEXEC -- granseg sweep under
# `mpirun --allow-run-as-root --oversubscribe -np 2` gives the same summary
# as the local sweep (every column but wall_s), and resumes a journal left by
# a local run.  Exit 77 (ctest SKIP) when granseg was built without MPI.
bin=$1 mpiexec=${2:-}
if [ -z "$mpiexec" ]; then echo "skip: granseg was built without MPI"; exit 77; fi
. "$(dirname "$0")/lib.sh"
# Open MPI itself leaks at MPI_Finalize: no leak checks in a sanitizer build
# (the sweep's own memory is leak-checked by the other sweep tests)
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
mpi=("$mpiexec" --allow-run-as-root --oversubscribe -np 2)
args=(sweep --lambda-pe 0.5,5,50 --pe 2,10 --eps 0.1,0.2 --cells 12 --columns 24
      --steps-per-rotation 60 --max-rotations 40)
cmpcols() { cut -d, -f1-13,15- "$1"; }

"$bin" "${args[@]}" --out "$tmp/local" >/dev/null 2>&1 || bad "local sweep failed"
"${mpi[@]}" "$bin" "${args[@]}" --out "$tmp/mpi" >"$tmp/log" 2>&1; rc=$?
[ $rc -eq 0 ] && grep -q "on 2 ranks" "$tmp/log" && ok "mpirun -np 2: $(grep granseg: "$tmp/log")" || bad "mpirun: exit $rc: $(cat "$tmp/log")"
diff <(cmpcols "$tmp/local/summary.csv") <(cmpcols "$tmp/mpi/summary.csv") >"$tmp/diff" \
  && ok "MPI summary equals the local one (12 cases)" || bad "summaries differ: $(cat "$tmp/diff")"

# resume under MPI from a journal a local run left: header + 5 rows
mkdir -p "$tmp/half" && head -6 "$tmp/local/cases.done" >"$tmp/half/cases.done"
"${mpi[@]}" "$bin" "${args[@]}" --out "$tmp/half" >"$tmp/log" 2>&1; rc=$?
[ $rc -eq 0 ] && grep -q "(7 now, 5 from the journal)" "$tmp/log" &&
  diff <(cmpcols "$tmp/local/summary.csv") <(cmpcols "$tmp/half/summary.csv") >/dev/null \
  && ok "MPI resume of a local journal: 7 run, same summary" || bad "MPI resume: exit $rc: $(cat "$tmp/log")"

# bad input under MPI: exit 2 and the message once
"${mpi[@]}" "$bin" sweep --lambda 1 --pe abc --out "$tmp/bad" >/dev/null 2>"$tmp/err"; rc=$?
[ $rc -eq 2 ] && [ "$(grep -c "granseg: --pe: 'abc'" "$tmp/err")" -eq 1 ] && ok "bad input under MPI: exit 2, one message" \
  || bad "bad input under MPI: exit $rc, $(cat "$tmp/err")"

finish
