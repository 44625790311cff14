#!/usr/bin/env bash
# test_install.sh BUILD SRC CC SANITIZE -- the installed library as a caller
# sees it: `cmake --install BUILD` into a scratch prefix, then
# examples/api_example.c built three ways and run once each:
#   1. pkg-config --cflags --libs granseg (shared; run with LD_LIBRARY_PATH),
#   2. pkg-config --static against libgranseg.a (no libgranseg.so needed),
#   3. the standalone CMake project examples/ with -DCMAKE_PREFIX_PATH
#      (granseg::granseg and granseg::granseg_static; rpath, no LD_LIBRARY_PATH).
# Each must exit 0 with 0 < Id < 1 and a tiny mass error, all four the same Id;
# the shared library's SONAME is libgranseg.so.0, it exports exactly the
# functions granseg.h declares, and its callers are not made to link GSL or
# OpenMP; the Python package installed beside it imports and runs with
# /usr/bin/python3 (when it has numpy).  Skipped (77) in sanitizer
# builds: their library needs the sanitizer runtime in every caller.
here=$(cd "$(dirname "$0")" && pwd)
. "$here/lib.sh"
build=$1 src=$2 cc=$3 sanitize=${4:-0}
cmake=${CMAKE:-cmake} # ctest passes the cmake that configured BUILD
if [ "$sanitize" = 1 ]; then echo "skip: sanitizer build"; exit 77; fi
unset LD_LIBRARY_PATH
cflags="-std=c11 -Wall -Wextra -Werror -pedantic"
prefix=$tmp/prefix

# --- install --------------------------------------------------------------
if "$cmake" --install "$build" --prefix "$prefix" > "$tmp/install.log" 2>&1; then
  ok "cmake --install $build --prefix <tmp>"
else
  bad "cmake --install failed:"; cat "$tmp/install.log"; finish; exit
fi
pc=$(find "$prefix" -name granseg.pc | head -1)
libdir=$(dirname "$(dirname "$pc")")
for f in "$prefix/include/granseg.h" "$prefix/bin/granseg" "$libdir/libgranseg.a" \
         "$libdir/libgranseg.so.0.1.0" "$libdir/libgranseg.so.0" "$libdir/libgranseg.so" \
         "$libdir/cmake/granseg/granseg-config.cmake" \
         "$libdir/cmake/granseg/granseg-config-version.cmake"; do
  [ -e "$f" ] || bad "not installed: ${f#$prefix/}"
done
[ -n "$pc" ] && ok "installed: header, libgranseg.{so.0.1.0,so.0,so,a}, bin/granseg, granseg.pc, CMake package" ||
  bad "granseg.pc not installed"
hdrs=$(cd "$prefix/include" && find . -type f | sort | tr '\n' ' ')
[ "$hdrs" = "./granseg.h " ] && ok "include/ holds granseg.h only" || bad "include/ holds: $hdrs"
soname=$(readelf -d "$libdir/libgranseg.so.0.1.0" | sed -n 's/.*Library soname: \[\(.*\)\]/\1/p')
[ "$soname" = libgranseg.so.0 ] && ok "SONAME $soname" || bad "SONAME '$soname', want libgranseg.so.0"
[ "$(readlink "$libdir/libgranseg.so")" = libgranseg.so.0 ] &&
  [ "$(readlink "$libdir/libgranseg.so.0")" = libgranseg.so.0.1.0 ] &&
  ok "symlinks libgranseg.so -> .so.0 -> .so.0.1.0" || bad "library symlinks"
# ABI: the shared library exports the functions granseg.h declares and
# nothing else; every other global of the archive (the internal gs_
# functions) is local and not named in the public header
exported=$(nm -D --defined-only "$libdir/libgranseg.so.0.1.0" | awk '{ print $3 }' | sort)
declared=$(grep -oE '\bgs_[a-z0-9_]+ *\(' "$prefix/include/granseg.h" | tr -d ' (' | sort -u)
if [ "$exported" = "$declared" ]; then
  ok "exported symbols = the $(echo "$declared" | wc -l) functions declared in granseg.h"
else
  bad "exported symbols differ from granseg.h's functions:"
  diff <(echo "$declared") <(echo "$exported") | sed -n '1,20p'
fi
hidden=$(nm -g --defined-only "$libdir/libgranseg.a" 2>/dev/null | awk 'NF == 3 { print $3 }' | sort -u |
         comm -23 - <(echo "$exported"))
leak=$(for f in $hidden; do grep -qw "$f" "$prefix/include/granseg.h" && echo "$f"; done)
[ -z "$leak" ] && ok "$(echo "$hidden" | wc -w) internal globals of libgranseg.a are local in the .so" ||
  bad "named in granseg.h but not exported: $leak"
"$prefix/bin/granseg" --version > "$tmp/v.txt" 2>&1 && ok "installed granseg --version: $(head -1 "$tmp/v.txt")" ||
  bad "installed granseg --version failed"

# the Python package beside the library, finding it without GRANSEG_LIB
pydir=$(dirname "$(find "$prefix" -path '*/dist-packages/granseg/__init__.py' | head -1)")
pydir=$(dirname "$pydir")
if [ ! -f "$pydir/granseg/__init__.py" ]; then
  bad "not installed: LIBDIR/python3.X/dist-packages/granseg"
elif /usr/bin/python3 -c "import numpy" 2>/dev/null; then
  out=$(cd "$tmp" && env -u GRANSEG_LIB PYTHONPATH="$pydir" /usr/bin/python3 -c "
import granseg
s = granseg.run(rotations=1, cells=10, columns=16, steps_per_rotation=40)
print(granseg.library_path, s.id)" 2>&1)
  case "$out" in
    "$pydir/granseg/../../../libgranseg.so.0 0."*) ok "installed Python package: imports, finds its library, runs (Id ${out##* })" ;;
    *) bad "installed Python package: $out" ;;
  esac
else
  ok "installed Python package (not run: /usr/bin/python3 has no numpy)"
fi

# --- checks on one run of the example ---------------------------------------
ids=""
check_run() { # name exe [env...]
  local name=$1 exe=$2; shift 2
  local out rc
  out=$(env "$@" "$exe" 2>&1); rc=$?
  local id err rot
  id=$(printf '%s\n' "$out" | awk '$1 == "Id" { print $2 }')
  err=$(printf '%s\n' "$out" | awk '$1 == "mass_rel_err" { print $2 }')
  rot=$(printf '%s\n' "$out" | awk '$1 == "rotations" { print $2 }')
  if [ $rc -eq 0 ] && [ -n "$id" ] && [ "$rot" = 1.000 ] &&
     awk -v x="$id" -v e="$err" 'BEGIN { e = e < 0 ? -e : e; exit !(x > 0 && x < 1 && e < 1e-10) }'; then
    ok "$name: exit 0, 1 rotation, Id $id, mass error $err"
    ids="$ids $id"
  else
    bad "$name: exit $rc, output: $out"
  fi
}
needed() { readelf -d "$1" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p' | tr '\n' ' '; }

# --- 1. pkg-config, shared ------------------------------------------------
export PKG_CONFIG_PATH=$libdir/pkgconfig
[ "$(pkg-config --modversion granseg)" = 0.1.0 ] && ok "pkg-config --modversion granseg: 0.1.0" ||
  bad "pkg-config --modversion granseg: $(pkg-config --modversion granseg 2>&1)"
libs=$(pkg-config --libs granseg)
case "$libs" in
  *gsl* | *openmp* | *gomp*) bad "pkg-config --libs granseg forces dependencies: $libs" ;;
  *) ok "pkg-config --libs granseg: $libs" ;;
esac
if "$cc" $cflags "$src/examples/api_example.c" $(pkg-config --cflags --libs granseg) \
     -o "$tmp/ex_pc" 2> "$tmp/cc.err"; then
  n=$(needed "$tmp/ex_pc")
  case " $n" in
    *" libgranseg.so.0 "*) case "$n" in *gsl* | *gomp*) bad "ex_pc needs $n" ;;
                                         *) ok "pkg-config build needs: $n" ;; esac ;;
    *) bad "ex_pc does not need libgranseg.so.0: $n" ;;
  esac
  check_run "pkg-config, shared" "$tmp/ex_pc" LD_LIBRARY_PATH="$libdir"
else
  bad "pkg-config shared build failed:"; cat "$tmp/cc.err"
fi

# --- 2. pkg-config --static, libgranseg.a ----------------------------------
static_libs=$(pkg-config --static --libs granseg | sed 's/-lgranseg\b/-l:libgranseg.a/')
if "$cc" $cflags "$src/examples/api_example.c" $(pkg-config --cflags granseg) $static_libs \
     -o "$tmp/ex_static" 2> "$tmp/cc.err"; then
  n=$(needed "$tmp/ex_static")
  case "$n" in *granseg*) bad "static build still needs $n" ;;
               *) ok "pkg-config --static build ($static_libs) needs: $n" ;; esac
  check_run "pkg-config, static" "$tmp/ex_static"
else
  bad "pkg-config --static build failed:"; cat "$tmp/cc.err"
fi

# --- 3. the standalone CMake project ----------------------------------------
ex=$tmp/example-build
if "$cmake" -S "$src/examples" -B "$ex" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" \
     -DGRANSEG_EXAMPLE_STATIC=ON > "$tmp/ex-cfg.log" 2>&1 &&
   "$cmake" --build "$ex" > "$tmp/ex-build.log" 2>&1; then
  dir=$(sed -n 's/^granseg_DIR:PATH=//p' "$ex/CMakeCache.txt")
  [ "$dir" = "$libdir/cmake/granseg" ] && ok "find_package(granseg) found the scratch prefix" ||
    bad "find_package(granseg) found '$dir'"
  n=$(needed "$ex/api_example")
  case " $n" in
    *" libgranseg.so.0 "*) case "$n" in *gsl* | *gomp*) bad "api_example needs $n" ;;
                                         *) ok "granseg::granseg build needs: $n" ;; esac ;;
    *) bad "api_example does not need libgranseg.so.0: $n" ;;
  esac
  check_run "CMake, granseg::granseg" "$ex/api_example"
  case "$(needed "$ex/api_example_static")" in
    *granseg*) bad "api_example_static needs libgranseg.so" ;;
  esac
  check_run "CMake, granseg::granseg_static" "$ex/api_example_static"
else
  bad "examples/ CMake project failed:"; cat "$tmp/ex-cfg.log" "$tmp/ex-build.log"
fi

set -- $ids
if [ $# -eq 4 ] && [ "$1" = "$2" ] && [ "$1" = "$3" ] && [ "$1" = "$4" ]; then
  ok "all four builds give Id $1"
else
  bad "Id differs between builds or a build failed:$ids"
fi
finish
