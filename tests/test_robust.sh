#!/usr/bin/env bash
# test_robust.sh GRANSEG -- long runs survive interruption: SIGKILL midway
# then --resume gives the same id.csv and fields as an uninterrupted run;
# SIGTERM stops cleanly (exit 3, outputs valid, run marked incomplete);
# an injected NaN stops the run with the last valid state saved; a full disk
# is an error, never a silently truncated file.
bin=$1
. "$(dirname "$0")/lib.sh"
cleanup() { umount "$tmp/small" 2>/dev/null; rm -rf "$tmp"; }

args=(--lambda 2 --pe 10 --rotations 16 --checkpoint-every 1 --snapshots 1,4,8,16 --raster 50 --quiet)
"$bin" run "${args[@]}" --out "$tmp/ref" || bad "reference run"

same_outputs() { # dirA dirB -> 0 when id.csv and the field datasets are identical
  cmp -s "$1/id.csv" "$2/id.csv" || return 1
  for d in /snapshots/c /snapshots/rotation /raster/c /grid/area; do
    a=$(h5dump -d "$d" "$1/fields.h5" | tail -n +3 | md5sum)
    b=$(h5dump -d "$d" "$2/fields.h5" | tail -n +3 | md5sum)
    [ "$a" = "$b" ] || return 1
  done
}

for sig in KILL TERM; do
  out="$tmp/$sig"
  "$bin" run "${args[@]}" --out "$out" &
  pid=$!
  # wait until a checkpoint exists, then a little more (a rotation or two:
  # 16 rotations take 1.3 s here, and 0.3 s once left the run a few
  # rotations from its end on a fast minute), then signal
  for _ in $(seq 100); do [ -e "$out/checkpoint.h5" ] && break; sleep 0.05; done
  sleep 0.05
  kill -s $sig $pid
  wait $pid
  rc=$?
  if [ -e "$out/run.json" ] && grep -q '"complete":[[:space:]]*true' "$out/run.json"; then
    bad "SIG$sig: the run finished before the signal (machine too fast for this test?)"
    continue
  fi
  if [ $sig = TERM ]; then
    [ $rc -eq 3 ] && ok "SIGTERM: exit 3" || bad "SIGTERM: exit $rc"
    grep -q '"complete":[[:space:]]*false' "$out/run.json" && ok "SIGTERM: run.json marks the run incomplete" \
      || bad "SIGTERM: run.json"
    [ "$(head -1 "$out/id.csv")" = "rotation,t,Id,mass_rel_err,c_min,c_max,Id_err" ] && h5dump -H "$out/fields.h5" >/dev/null \
      && ok "SIGTERM: id.csv and fields.h5 written and valid" || bad "SIGTERM: outputs"
  else
    [ ! -e "$out/run.json" ] && ok "SIGKILL: no run.json, the directory does not look complete" \
      || bad "SIGKILL: run.json present"
  fi
  "$bin" run --resume "$out"; rc=$?
  [ $rc -eq 0 ] && ok "SIG$sig: resume exits 0" || bad "SIG$sig: resume exit $rc"
  same_outputs "$tmp/ref" "$out" && ok "SIG$sig: resumed run equals the uninterrupted one (id.csv bytes, field datasets)" \
    || bad "SIG$sig: resumed run differs"
  [ ! -e "$out/checkpoint.h5" ] && ok "SIG$sig: checkpoint removed once finished" || bad "SIG$sig: checkpoint left"
done

"$bin" run --resume "$tmp/nothing" 2>"$tmp/err"; rc=$?
[ $rc -eq 2 ] && grep -q "no checkpoint" "$tmp/err" && ok "resume without checkpoint: exit 2" || bad "resume nothing: $rc"
"$bin" run --resume "$tmp/ref" --pe 3 2>"$tmp/err"; rc=$?
[ $rc -eq 2 ] && ok "resume with other options: exit 2, $(cat "$tmp/err")" || bad "resume + options: $rc"

# numerical guard
GRANSEG_INJECT_FAULT_STEP=150 "$bin" run --rotations 2 --out "$tmp/nan" --quiet 2>"$tmp/err"; rc=$?
[ $rc -eq 1 ] && grep -q "NaN" "$tmp/err" && grep -q '"complete":[[:space:]]*false' "$tmp/nan/run.json" \
  && ok "injected NaN: exit 1, clear message, run marked incomplete" || bad "NaN guard: exit $rc"
last=$(tail -1 "$tmp/nan/id.csv" | cut -d, -f3)
[ -e "$tmp/nan/checkpoint.h5" ] && [[ "$last" != *nan* ]] && ok "injected NaN: last valid state saved, no NaN written" \
  || bad "NaN guard: state"

# full disk (needs mount rights; skipped otherwise)
mkdir -p "$tmp/small"
if mount -t tmpfs -o size=64k tmpfs "$tmp/small" 2>/dev/null; then
  "$bin" run --rotations 0.2 --out "$tmp/small/run" 2>"$tmp/err"; rc=$?
  [ $rc -eq 1 ] && grep -q "No space left" "$tmp/err" && ok "full disk: exit 1, '$(head -1 "$tmp/err")'" \
    || bad "full disk: exit $rc, $(cat "$tmp/err")"
  [ ! -e "$tmp/small/run/fields.h5" ] && ! grep -q '"complete":[[:space:]]*true' "$tmp/small/run/run.json" 2>/dev/null \
    && ok "full disk: no truncated fields.h5, run not marked complete" || bad "full disk: partial output"
  ls -a "$tmp/small/run" | grep -q tmp && bad "full disk: temporary file left" || ok "full disk: no temporary file left"
  umount "$tmp/small"
else
  echo "skip: full-disk test needs mount (not root?)"
fi
finish
