#!/usr/bin/env bash
# examples/quickstart.ipynb executed headless by jupyter nbconvert (a failing
# cell fails the test):  test_notebook.sh LIBGRANSEG
# Skips (exit 77) without Debian's jupyter-nbconvert and python3-ipykernel
# (scripts/setup.sh installs them).  The notebook imports the package of
# this checkout (../python); GRANSEG_LIB points it at this build's library.
set -u
lib=$1
here=$(cd "$(dirname "$0")" && pwd)
nbc=$(command -v jupyter-nbconvert || true)
if [ -z "$nbc" ] || ! /usr/bin/python3 -c "import ipykernel, numpy, matplotlib" 2>/dev/null; then
  echo "SKIP: jupyter-nbconvert or python3-ipykernel/-numpy/-matplotlib missing (bash scripts/setup.sh)"
  exit 77
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export GRANSEG_LIB=$lib OMP_NUM_THREADS=1 PYDEVD_DISABLE_FILE_VALIDATION=1 JUPYTER_PLATFORM_DIRS=1
export HOME=$work # jupyter's runtime files, not in the user's home
cd "$here/../examples" || exit 1
timeout 500 "$nbc" --to notebook --execute --ExecutePreprocessor.timeout=400 \
  --output-dir "$work" --output executed quickstart.ipynb 2>"$work/err" || {
  echo "FAIL: the notebook did not run:"; tail -30 "$work/err"; exit 1; }
n=$(grep -c '"image/png"' "$work/executed.ipynb")
[ "$n" -ge 2 ] || { echo "FAIL: $n figures in the executed notebook (2 expected)"; exit 1; }
echo "ok  : examples/quickstart.ipynb ran every cell, $n figures"
