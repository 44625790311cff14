#!/usr/bin/env bash
# The Python package's pytest suite (python/tests) against this build:
#   test_python.sh PYTHON LIBGRANSEG GRANSEG_CLI
# Skips (exit 77) when PYTHON lacks numpy or pytest (Debian: python3-numpy,
# python3-pytest; scripts/setup.sh installs them).  Debian's interpreter, not
# a pyenv one on PATH: CMake prefers /usr/bin/python3.
set -u
py=$1 lib=$2 cli=$3
here=$(cd "$(dirname "$0")" && pwd)
if ! "$py" -c "import numpy, pytest, matplotlib" 2>/dev/null; then
  echo "SKIP: $py has no numpy, pytest or matplotlib (apt-get install python3-numpy python3-pytest python3-matplotlib)"
  exit 77
fi
export GRANSEG_LIB=$lib GRANSEG_CLI=$cli MPLBACKEND=Agg OMP_NUM_THREADS=1
cd "$here/../python" || exit 1
exec "$py" -m pytest -q -p no:cacheprovider tests
