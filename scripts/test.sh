#!/usr/bin/env bash
# Quick start 2: install what is missing, build, and run the test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
make --no-print-directory test
