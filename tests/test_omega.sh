#!/usr/bin/env bash
# test_omega.sh GRANSEG -- modulated rotation speed in physical units:
# amplitude 0 is the plain run byte for byte; a slow sinusoidal modulation
# omega0 (1 + A sin(2 pi t/T)) gives a steady Id between those of the two
# extreme speeds run steadily (with delta0 ~ omega^beta and D ~ shear rate).
bin=$1
. "$(dirname "$0")/lib.sh"
G="--ds 1mm --dl 1.5mm --radius 75mm"
w0=0.5 d0=8.47 D0=5 beta=0.26 A=0.5
"$bin" run $G --omega $w0 --delta0 ${d0}mm --diffusivity ${D0}mm2/s --rotations 2 --quiet --no-figures --out "$tmp/plain"
"$bin" run $G --omega $w0 --delta0 ${d0}mm --diffusivity ${D0}mm2/s --rotations 2 --quiet --no-figures \
  --omega-amplitude 0 --out "$tmp/zero"
cmp -s "$tmp/plain/id.csv" "$tmp/zero/id.csv" && ok "amplitude 0 reproduces the plain run (id.csv identical)" \
  || bad "amplitude 0 differs from the plain run"

# the two extreme speeds, steady: delta0 and D follow omega as in the modulated run
steady_id() { tail -40 "$1/id.csv" | awk -F, '{s += $3; n++} END {printf "%.6f", s / n}'; }
for w in 0.25 0.75; do
  read -r d D <<<"$(awk -v w=$w -v w0=$w0 -v d0=$d0 -v D0=$D0 -v b=$beta -v R=75 'BEGIN {
      d = d0 * (w / w0) ^ b; g0 = w0 * (R * R / (d0 * d0) - 1); g = w * (R * R / (d * d) - 1);
      printf "%.10g %.10g", d, D0 * g / g0 }')"
  "$bin" run $G --omega $w --delta0 ${d}mm --diffusivity ${D}mm2/s --rotations 24 --quiet --no-figures \
    --out "$tmp/w$w" || bad "steady run at omega = $w"
done
lo=$(steady_id "$tmp/w0.25") hi=$(steady_id "$tmp/w0.75")
# slow modulation: period 8 nominal rotations (8 x 2 pi / omega0 s), 24 rotations, Id averaged
# over the last 2 rotations (40 rows at 0.05)
T=$(awk -v w0=$w0 'BEGIN {printf "%.10g", 8 * 2 * 3.14159265358979 / w0}')
if "$bin" run $G --omega $w0 --delta0 ${d0}mm \
    --diffusivity ${D0}mm2/s --omega-amplitude $A --omega-period "$T" --rotations 24 --quiet --no-figures \
    --out "$tmp/mod" 2>"$tmp/time"; then
  mid=$(steady_id "$tmp/mod")
  echo "     Id: omega = 0.25 steady $lo, omega = 0.75 steady $hi, slow modulation $mid"
  awk -v a=$lo -v b=$hi -v m=$mid 'BEGIN {lo = a < b ? a : b; hi = a < b ? b : a; exit !(m > lo && m < hi)}' \
    && ok "slow modulation lies between the extreme speeds ($lo < $mid < $hi)" || bad "modulated Id $mid not in ($lo, $hi)"
  grep -q '"omega_amplitude"' "$tmp/mod/run.json" && ok "run.json records the modulation" || bad "run.json modulation"
  m=$(grep -o '"mass_rel_err":[^,]*' "$tmp/mod/run.json" | head -1 | cut -d: -f2 | tr -d '[:space:]')
  awk -v m="$m" 'BEGIN {exit !(m < 1e-12 && m > -1e-12)}' && ok "mass conserved ($m) through 48 phase switches" \
    || bad "mass error $m"
else bad "modulated run failed: $(cat "$tmp/time")"; fi
"$bin" run --lambda 1 --pe 5 --omega-amplitude 0.3 --omega-period 10 --out "$tmp/x" 2>"$tmp/err"; rc=$?
[ $rc -eq 2 ] && grep -q "need the physical parameters" "$tmp/err" && ok "omega modulation without physical inputs: exit 2" \
  || bad "omega without physical: exit $rc"
"$bin" run $G --omega $w0 --delta0 ${d0}mm --omega-amplitude 1.5 --omega-period 10 --out "$tmp/y" 2>"$tmp/err"; rc=$?
[ $rc -eq 2 ] && grep -q "omega-amplitude = 1.5" "$tmp/err" && ok "amplitude >= 1 refused: exit 2" || bad "amplitude 1.5: exit $rc"
finish
