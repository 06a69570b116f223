#!/usr/bin/env bash
# install.sh -- the installed tree is usable the way the README says: `cmake --install` into a
# temporary prefix, then the README's C example (tests/unit/readme_example_test.c) is built
# against that prefix twice, with `pkg-config --cflags --libs dynsim` and with a small CMake
# project using find_package(dynsim) and dynsim::dynsim, and both binaries run from the repo
# root (the example opens models/ and data/ by relative path). Both must print what the
# build-tree copy of the same example prints (the same library code, so the same text), and the
# installed CLI must run.
# Usage: bash tests/install/install.sh BUILD_DIR (from the repo root, as ctest does).
# Exit 0 pass, 1 fail, 77 skip (cmake, pkg-config or a C compiler missing).
set -u
bdir="$1"
for tool in cmake pkg-config cc; do
  command -v $tool >/dev/null || { echo "skipped: $tool is not installed"; exit 77; }
done
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
prefix="$tmp/prefix"

cmake --install "$bdir" --prefix "$prefix" >"$tmp/install.log" 2>&1 || { cat "$tmp/install.log"; exit 1; }
pc=$(find "$prefix" -name dynsim.pc | head -1)
[ -n "$pc" ] || { echo "FAIL: no dynsim.pc installed"; exit 1; }
libdir=$(dirname "$(dirname "$pc")")
for f in include/dynsim/dynsim.h include/dynsim/dynsim_io.h include/dynsim/dynsim_tools.h bin/dynsim; do
  [ -e "$prefix/$f" ] || fail "not installed: $f"
done
for f in libdynsim.so libdynsim.a libdynsim_cvode.so cmake/dynsim/dynsimConfig.cmake \
         cmake/dynsim/dynsimConfigVersion.cmake; do
  [ -e "$libdir/$f" ] || fail "not installed: $(basename "$libdir")/$f"
done
soname=$(readelf -d "$libdir/libdynsim.so" 2>/dev/null | sed -n 's/.*SONAME.*\[\(.*\)\]/\1/p')
[ "$soname" = "libdynsim.so.0" ] || fail "SONAME '$soname', expected libdynsim.so.0"
# the pagmo module (opened by libdynsim on the first CMA-ES run, src/tools/cmaes_load.c) sits
# next to libdynsim, whose RUNPATH is its own directory, and libdynsim does not link pagmo
[ -e "$libdir/libdynsim_pagmo.so.0" ] || fail "not installed: libdynsim_pagmo.so.0"
runpath=$(readelf -d "$libdir/libdynsim.so" 2>/dev/null | sed -n 's/.*RUNPATH.*\[\(.*\)\]/\1/p')
[ "$runpath" = '$ORIGIN' ] || fail "libdynsim RUNPATH '$runpath', expected \$ORIGIN"
readelf -d "$libdir/libdynsim.so" | grep -q 'NEEDED.*libpagmo' && fail "libdynsim links libpagmo"

# the reference: the example as built in the build tree (tests/CMakeLists.txt)
ref=$("$bdir/tests/unit_readme_example_test" 2>&1) || fail "build-tree example failed: $ref"
case "$ref" in "hip "*" deg, knee "*" deg") ;; *) fail "build-tree example printed '$ref'" ;; esac

# 1. pkg-config (the run-time loader is pointed at the prefix; an installed system library
#    would be found through ldconfig instead)
export PKG_CONFIG_PATH="$libdir/pkgconfig"
flags=$(pkg-config --cflags --libs dynsim) || fail "pkg-config --cflags --libs dynsim"
cc -std=c99 -o "$tmp/ex_pc" tests/unit/readme_example_test.c $flags 2>"$tmp/cc.err" ||
  fail "pkg-config build: $(cat "$tmp/cc.err")"
if [ -x "$tmp/ex_pc" ]; then
  ldd_lib=$(LD_LIBRARY_PATH="$libdir" ldd "$tmp/ex_pc" | awk '/libdynsim.so/{print $3}')
  case "$ldd_lib" in "$libdir"/*) ;; *) fail "pkg-config binary loads libdynsim from '$ldd_lib'" ;; esac
  got=$(LD_LIBRARY_PATH="$libdir" "$tmp/ex_pc" 2>&1) || fail "pkg-config binary: exit $?: $got"
  [ "$got" = "$ref" ] || fail "pkg-config binary printed '$got', expected '$ref'"
fi

# 2. find_package(dynsim) in a CMake project of its own
mkdir -p "$tmp/proj"
cp tests/unit/readme_example_test.c "$tmp/proj/example.c"
cat >"$tmp/proj/CMakeLists.txt" <<'CM'
cmake_minimum_required(VERSION 3.18)
project(dynsim_readme_example C)
find_package(dynsim 0.1 REQUIRED CONFIG)
add_executable(example example.c)
target_link_libraries(example PRIVATE dynsim::dynsim)
CM
if cmake -S "$tmp/proj" -B "$tmp/proj/build" -DCMAKE_PREFIX_PATH="$prefix" >"$tmp/cm.log" 2>&1 &&
   cmake --build "$tmp/proj/build" >>"$tmp/cm.log" 2>&1; then
  got=$("$tmp/proj/build/example" 2>&1) || fail "find_package binary: exit $?: $got"
  [ "$got" = "$ref" ] || fail "find_package binary printed '$got', expected '$ref'"
else
  fail "find_package build: $(tail -20 "$tmp/cm.log")"
fi

# the installed CLI finds its library through its own RPATH
"$prefix/bin/dynsim" --version >"$tmp/ver" 2>&1 || fail "installed CLI: $(cat "$tmp/ver")"

[ $fails = 0 ] && echo "install.sh: all checks passed (example: $ref)"
exit $((fails > 0))
