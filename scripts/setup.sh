#!/usr/bin/env bash
# Install what granseg needs to build on Debian 12 (as root, or with sudo),
# skipping the apt step when everything is already there.
set -euo pipefail
# libopenmpi-dev/openmpi-bin: granseg sweep under mpirun; bc: sweep-bench;
# clang/libclang-rt: make fuzz; valgrind: make valgrind; hdf5-tools: tests;
# cairo, giflib, fonts: pictures; poppler-utils, libxml2-utils: the figure
# files' check (pdfinfo, pdffonts, pdftotext, xmllint); libgsl-dev: granseg dem fits; zlib1g-dev: gzip
# dumps; libsuitesparse-dev: the steady solver (KLU, UMFPACK); libarpack2-dev:
# its slowest modes; libopenblas0-serial: an optimised BLAS for ARPACK (Debian
# makes it libblas.so.3; the serial build, so it starts no threads of its
# own beside OpenMP's), which took granseg steady from 0.5 to 0.35 s; liggghts: DEM runs (make validate, the smoke test);
# python3-numpy/-pytest/-matplotlib/
# -setuptools/-h5py: the Python package (python/) and its tests, for Debian's
# /usr/bin/python3; jupyter-nbconvert, python3-ipykernel: the notebook check.
# --with-paraview also installs paraview (pvpython: the fields.xmf test).
pkgs=(gcc make cmake pkg-config libhdf5-dev hdf5-tools libcjson-dev libopenmpi-dev openmpi-bin bc
      clang libclang-rt-14-dev valgrind libcairo2-dev libgif-dev fonts-dejavu-core poppler-utils libxml2-utils
      libgsl-dev zlib1g-dev libsuitesparse-dev libarpack2-dev libopenblas0-serial liggghts python3-numpy python3-pytest python3-matplotlib python3-setuptools
      python3-h5py jupyter-nbconvert python3-ipykernel)
for a in "$@"; do
  case $a in
    --with-paraview) pkgs+=(paraview) ;;
    *) echo "setup.sh: unknown option '$a' (accepted: --with-paraview)" >&2; exit 2 ;;
  esac
done
missing=()
for p in "${pkgs[@]}"; do
  dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  echo "setup: installing ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >/dev/null
fi
