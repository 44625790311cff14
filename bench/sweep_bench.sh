#!/usr/bin/env bash
# sweep_bench.sh BUILD_DIR -- benchmarks of `granseg sweep` (make sweep-bench):
#   1. cases per second on 1 and 2 cores (and under mpirun when built with MPI)
#      for a 16-case sweep at the default resolution;
#   2. the speed-up from sharing one gs_plan (grid + advection matrix) per eps
#      among cases, for short cases (1 rotation each) and for whole cases;
#   3. figure 11 in full: LambdaPe = 0.1 ... 100 (7 values), six (Lambda, Pe)
#      pairs each (Pe = 1, 2, 5, 10, 20, 50), eps = 0.1, default resolution,
#      its wall time on all cores, and the figure 10 collapse (sweep_check);
#   4. the same grid with --steady (the steady states solved directly), with
#      and without the error bars, process start included.
# Prints markdown; numbers go to docs/sweeps.md.
set -eu
b=${1:-build}
bin=$b/granseg check=$b/tests/sweep_check
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# wall seconds of a command; its CPU seconds (user + sys) go to $tmp/cpu
wall() {
  /usr/bin/time -f "%e %U %S" -o "$tmp/time" "$@" >/dev/null 2>&1 || true
  awk '{printf "%.3f", $2 + $3 > "'"$tmp/cpu"'"; printf "%.3f", $1}' "$tmp/time"
}
cpu() { cat "$tmp/cpu"; }
f3() { printf "%.3f" "$1"; }

echo "## granseg sweep benchmarks ($(nproc) cores, $(uname -m), $(gcc -dumpfullversion 2>/dev/null || echo cc))"
echo
set16=(--lambda-pe 1,5,20,50 --pe 2,5,10,20 --eps 0.1)
echo "### 1. Cases per second: 16 cases (LambdaPe 1, 5, 20, 50 x Pe 2, 5, 10, 20), default resolution"
echo
echo "(the load average before: $(cut -d' ' -f1 /proc/loadavg); CPU s = user + sys of the sweep)"
echo
echo "| run | wall s | CPU s | cases/s |"
echo "|---|---|---|---|"
for t in 1 2; do
  w=$(wall "$bin" sweep "${set16[@]}" --threads $t --out "$tmp/c$t")
  echo "| --threads $t | $(f3 $w) | $(cpu) | $(f3 $(echo "16 / $w" | bc -l)) |"
done
if command -v mpirun >/dev/null && ldd "$bin" | grep -q libmpi; then
  w=$(wall mpirun --allow-run-as-root --oversubscribe -np 3 "$bin" sweep "${set16[@]}" --out "$tmp/m3")
  echo "| mpirun -np 3 (rank 0 hands out, 2 workers) | $(f3 $w) | $(cpu) | $(f3 $(echo "16 / $w" | bc -l)) |"
fi
echo
echo "### 2. Sharing the mapping matrix (one gs_plan per eps), 1 thread"
echo
echo "| sweep | shared plans: wall s (CPU s) | a plan per case: wall s (CPU s) | speed-up (CPU) |"
echo "|---|---|---|---|"
short=(--lambda log:0.1:10:20 --pe 5 --eps 0.1 --min-rotations 1 --max-rotations 1 --threads 1)
for res in ""; do
  a=$(wall "$bin" sweep "${short[@]}" $res --out "$tmp/s1"); ca=$(cpu)
  c=$(wall "$bin" sweep "${short[@]}" $res --no-share-plans --out "$tmp/s2"); cc=$(cpu)
  echo "| 20 cases x 1 rotation, ${res:-default resolution} | $a ($ca) | $c ($cc) | $(f3 $(echo "$cc / $ca" | bc -l)) |"
done
a=$(wall "$bin" sweep "${set16[@]}" --threads 1 --out "$tmp/w1"); ca=$(cpu)
c=$(wall "$bin" sweep "${set16[@]}" --threads 1 --no-share-plans --out "$tmp/w2"); cc=$(cpu)
echo "| the 16 whole cases of table 1 | $a ($ca) | $c ($cc) | $(f3 $(echo "$cc / $ca" | bc -l)) |"
echo
echo "### 3. Figure 11 (and 10): 42 cases, all cores"
echo
w=$(wall "$bin" sweep --lambda-pe 0.1,0.3,1,3,10,30,100 --pe 1,2,5,10,20,50 --eps 0.1 \
      --max-rotations 400 --case-output --out "$tmp/f11")
echo "wall time $(f3 $w) s, CPU $(cpu) s ($(f3 $(echo "42 / $w" | bc -l)) cases/s)"
echo
"$check" "$tmp/f11" --spread 0.10 --slope 2 0.15 --large 0.9 --collapse 0.10 10 || true
echo
echo "slowest cases (wall_s, rotations):"
tail -n +2 "$tmp/f11/summary.csv" | sort -t, -k14 -g -r | head -3 | cut -d, -f2,3,10,14
echo
echo "### 4. Figure 11 with --steady: the 42 steady states solved directly, all cores"
echo
echo "(the load average before: $(cut -d' ' -f1 /proc/loadavg); process start included)"
echo
echo "| run | wall s | CPU s |"
echo "|---|---|---|"
f11=(--lambda-pe 0.1,0.3,1,3,10,30,100 --pe 1,2,5,10,20,50 --eps 0.1 --steady)
w=$(wall "$bin" sweep "${f11[@]}" --out "$tmp/y1")
echo "| --steady (with Id_err) | $(f3 $w) | $(cpu) |"
w=$(wall "$bin" sweep "${f11[@]}" --no-error-estimate --out "$tmp/y2")
echo "| --steady --no-error-estimate | $(f3 $w) | $(cpu) |"
echo
echo "Id_steady of the time stepping (section 3) against the steady states, largest"
echo "differences (LambdaPe, Pe, time-stepped, steady, relative):"
join -t, <(tail -n +2 "$tmp/f11/summary.csv" | cut -d, -f1,6,3,7 | sort -t, -k1,1) \
         <(tail -n +2 "$tmp/y1/summary.csv" | cut -d, -f1,7 | sort -t, -k1,1) |
  awk -F, '{d = ($4 - $5) / $5; if (d < 0) d = -d; printf "%s,%s,%s,%s,%.2e\n", $3, $2, $4, $5, d}' |
  sort -t, -k5 -g -r | head -5
