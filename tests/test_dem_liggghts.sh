#!/usr/bin/env bash
# test_dem_liggghts.sh GRANSEG -- smoke test: granseg dem init writes a deck
# for a small drum (R0 = 8 mm, ~500 grains, dt = tc/20 to keep it short),
# LIGGGHTS runs it for ~9000 steps (seconds), and granseg reads its dump.  Exit 77 (skipped) without
# LIGGGHTS.
bin=$1
lig=$(command -v liggghts || command -v lmp_serial || command -v lmp_auto || true)
if [ -z "$lig" ]; then
  echo "SKIP: LIGGGHTS is not installed (apt-get install liggghts); smoke test not run"
  exit 77
fi
. "$(dirname "$0")/lib.sh"

d=$tmp/drum
"$bin" dem init "$d" --radius 8mm --settle 0.4 --rotations 0.01 --dump-every 0.02 --steps-per-contact 20 >"$tmp/init" &&
  ok "dem init: $(head -1 "$tmp/init")" || bad "dem init failed"
for f in in.drum wall.stl ends.stl dem.json; do
  [ -s "$d/$f" ] && ok "$f written" || bad "$f missing"
done
start=$(date +%s.%N)
if "$lig" -in "$d/in.drum" -log "$d/log.liggghts" >"$tmp/lig.out" 2>&1; then
  ok "LIGGGHTS ran the deck in $(echo "$(date +%s.%N) - $start" | bc) s ($lig)"
else
  bad "LIGGGHTS failed: $(grep -m1 ERROR "$tmp/lig.out")"
fi
grep -q "ERROR" "$tmp/lig.out" && bad "LIGGGHTS reported an error" || ok "no LIGGGHTS errors"
info=$("$bin" dem info "$d"); rc=$?
echo "     $info"
[ $rc -eq 0 ] && ok "dem info reads the dump" || bad "dem info: exit $rc"
frames=$(echo "$info" | sed -n 's/^frames \([0-9]*\),.*/\1/p')
grains=$(echo "$info" | sed -n 's/.*grains in the last frame \([0-9]*\),.*/\1/p')
frac=$(echo "$info" | sed -n 's/.*volume fraction \([0-9.]*\),.*/\1/p')
[ "${frames:-0}" -ge 10 ] && ok "$frames frames" || bad "frames: '$frames'"
[ "${grains:-0}" -ge 300 ] && [ "${grains:-0}" -le 800 ] && ok "$grains grains (a few hundred)" ||
  bad "grains: '$grains'"
awk -v f="${frac:-0}" 'BEGIN { exit !(f > 0.4 && f < 0.6) }' &&
  ok "small-grain volume fraction $frac (asked 0.5)" || bad "volume fraction '$frac'"
# every grain stays inside the drum: |z| < R0
zmax=$(echo "$info" | sed -n 's/.*z from \([-0-9.e]*\) to \([-0-9.e]*\) m.*/\2/p')
awk -v z="${zmax:-1}" 'BEGIN { exit !(z < 0.008) }' && ok "grains inside the drum (z max $zmax m)" ||
  bad "grain above the drum: $zmax"
finish
