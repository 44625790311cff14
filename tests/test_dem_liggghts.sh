#!/usr/bin/env bash
# test_dem_liggghts.sh GRANSEG -- smoke test: granseg dem init writes a deck
# for a small drum (R0 = 8 mm, ~500 grains, dt = tc/20 to keep it short),
# LIGGGHTS runs it for 0.4 rotations at 2 rad/s (~33000 steps, about 20 s),
# granseg reads its dump and calibrates it, in the deck's frame and moved into
# another (tests/rotate_dump.py: axis z, gravity -y, ccw, centre elsewhere).
# Exit 77 (skipped) without LIGGGHTS.
bin=$1
lig=$(command -v liggghts || command -v lmp_serial || command -v lmp_auto || true)
if [ -z "$lig" ]; then
  echo "SKIP: LIGGGHTS is not installed (apt-get install liggghts); smoke test not run"
  exit 77
fi
. "$(dirname "$0")/lib.sh"

d=$tmp/drum
"$bin" dem init "$d" --radius 8mm --settle 0.4 --omega 2 --rotations 0.4 --dump-every 0.01 --steps-per-contact 20 >"$tmp/init" &&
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

# calibration of the real dump, and of the same grains in another lab frame
"$bin" dem calibrate "$d" --from 0.2 --to 0.4 --quiet && ok "dem calibrate on the LIGGGHTS dump" || bad "calibrate: exit $?"
python3 - "$d/calibration.json" <<'PY' && ok "alpha, delta0, D, S plausible for an 8 mm drum" || bad "calibration out of range"
import json, sys
j = json.load(open(sys.argv[1]))
print("     alpha %.1f deg, delta0 %.2f mm, D %.2f mm^2/s, S measured %.3g mm" %
      (j["alpha_deg"], j["delta0"] * 1e3, j["D"] * 1e6, (j["S_measured"] or float("nan")) * 1e3))
assert 15 < j["alpha_deg"] < 45 and 0.5e-3 < j["delta0"] < 5e-3 and j["D"] > 0, j
PY
mkdir -p "$tmp/rot" && cp "$d/dem.json" "$tmp/rot/" && python3 "$(dirname "$0")/rotate_dump.py" "$d/dump.drum" "$tmp/rot/dump.drum" 0.1,-0.2,0.05 ||
  bad "rotate_dump.py"
"$bin" dem calibrate "$tmp/rot" --from 0.2 --to 0.4 --axis z --gravity 0,-1,0 --center 0.1,-0.2,0.05 --sense ccw --quiet ||
  bad "calibrate, rotated: exit $?"
python3 - "$tmp/rot/calibration.json" "$d/calibration.json" <<'PY' && ok "the same run in another frame: the same alpha, delta0, D, shear rate, S" || bad "rotated frame differs"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
for k in ("alpha_deg", "delta0", "D", "gamma_dot", "S_measured"):
    assert abs(a[k] / b[k] - 1) < 1e-9, (k, a[k], b[k])
PY
"$bin" dem compare "$d" --from 0.2 --fit-s --no-figures --quiet && python3 - "$d/compare/compare.json" <<'PY' &&
import json, sys
j = json.load(open(sys.argv[1]))
print("     Id DEM %.3f, model %.3f (band %.3f to %.3f); S fitted to the field %.3g mm (RMS %.3f, %.3f at S used)" %
      (j["Id_dem_steady"], j["Id_model_steady_dem_grid"], j["Id_model_band_lo_last"], j["Id_model_band_hi_last"],
       j["S_fit"] * 1e3, j["rms_field_fit"], j["rms_field"]))
assert j["rms_field_fit"] <= j["rms_field"] and j["S_fit"] > 0 and j["band_members"] >= 4
PY
  ok "dem compare --fit-s on the LIGGGHTS dump" || bad "compare --fit-s"
finish
