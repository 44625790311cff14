#!/usr/bin/env bash
# Quick start 1: install what is missing, build, and run the default case
# (Lambda = 1, Pe = 5, eps = 0.1, 8 rotations) into results/default.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
make --no-print-directory demo
