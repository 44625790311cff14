#!/usr/bin/env bash
# test_sweep_paper.sh GRANSEG SWEEP_CHECK -- figures 10 and 11 of the paper,
# reduced for ctest: LambdaPe = 0.1, 1, 10, 100 with the pairs Pe = 2, 10, 50
# at eps = 0.1 on a coarse grid (24 cells across the layer, 48 columns, 100
# steps per rotation; a few seconds on 2 cores).  Checks: the steady Id of the
# pairs of one LambdaPe lie within 10% of their mean (the model itself gives
# about 6% at LambdaPe = 10 between Pe = 2 and 50; under 3% elsewhere), the
# small-LambdaPe slope is 2 +- 0.15, Id > 0.9 at LambdaPe = 100, and Id(t)
# against t/Pe collapses for LambdaPe <= 10 (RMS difference <= 10% of the
# steady Id).  The full figure is `make sweep-bench`.
set -u
bin=$1 check=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin" sweep --lambda-pe 0.1,1,10,100 --pe 2,10,50 --eps 0.1 --cells 24 --columns 48 \
  --steps-per-rotation 100 --max-rotations 300 --case-output --out "$tmp/f11" || exit 1
"$check" "$tmp/f11" --spread 0.10 --slope 2 0.15 --large 0.9 --collapse 0.10 10
