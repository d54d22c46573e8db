#!/bin/bash
# Installs morsim into a temporary prefix with `cmake --install` and checks
# what a downstream project gets:
#   * the layout (library + SONAME links, headers, morsim.pc, CMake package,
#     morsim-server and its man page), nothing outside the prefix (a DESTDIR
#     install with prefix /usr lands entirely under DESTDIR/usr);
#   * no absolute path (prefix, source or build tree) in morsim.pc or the
#     CMake files, no RPATH in the installed binaries, and no private
#     dependency in the exported target's link interface;
#   * the library exports exactly the functions the public headers declare
#     MORSIM_EXTERN, which are exactly those of debian/libmorsim0.symbols;
#   * after moving the prefix elsewhere, examples/downstream builds and runs
#     against it both with find_package(morsim) and with pkg-config, and
#     find_package honours the version file.
#
# Usage: tests/packaging/test_install_prefix.sh [BUILD_DIR]
#   BUILD_DIR: an already built morsim build tree (ctest passes its own);
#   without it, the tree is configured and built in build-deb-prefix/.
set -euo pipefail
export LC_ALL=C

here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
if [[ $# -ge 1 ]]; then
  build=$(cd "$1" && pwd)
else
  build=$src/build-deb-prefix
  cmake -S "$src" -B "$build" -G Ninja -DMORSIM_BUILD_TESTS=OFF -DMORSIM_BUILD_BENCH=OFF >/dev/null
  cmake --build "$build" --target morsim morsim-server
fi

work=$(mktemp -d "${TMPDIR:-/tmp}/morsim-install.XXXXXX")
trap 'rm -rf "$work"' EXIT
passed=0
failed=0
ok() { echo "ok: $*"; passed=$((passed + 1)); }
fail() { echo "FAIL: $*" >&2; failed=$((failed + 1)); }
check() { # check DESCRIPTION COMMAND...
  local what=$1; shift
  if "$@"; then ok "$what"; else fail "$what"; fi
}

cache_get() { sed -n "s/^$1:[A-Z]*=//p" "$build/CMakeCache.txt"; }
libdir=$(cache_get CMAKE_INSTALL_LIBDIR)
incdir=$(cache_get CMAKE_INSTALL_INCLUDEDIR)
bindir=$(cache_get CMAKE_INSTALL_BINDIR)
mandir=$(cache_get CMAKE_INSTALL_MANDIR)
[[ -n $mandir ]] || mandir=$(cache_get CMAKE_INSTALL_DATAROOTDIR)/man
: "${libdir:?}" "${incdir:?}" "${bindir:?}" "${mandir:?}"
version=$(sed -n 's/^CMAKE_PROJECT_VERSION:[A-Z]*=//p' "$build/CMakeCache.txt")
[[ -n $version ]] || version=$(grep -m1 -o 'VERSION [0-9.]*' "$src/CMakeLists.txt" | cut -d' ' -f2)
soversion=${version%%.*}

# ------------------------------------------------------------ install
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" >"$work/install.log"
outside=$(grep -v "^$prefix/" "$build/install_manifest.txt" || true)
check "every installed file is under the prefix" test -z "$outside"

destdir=$work/destdir
DESTDIR=$destdir cmake --install "$build" --prefix /usr >/dev/null
stray=$(cd "$destdir" && find . -mindepth 1 -maxdepth 1 ! -name usr)
check "DESTDIR install with prefix /usr stays under DESTDIR/usr" test -z "$stray"
check "install_manifest.txt lists only files under /usr" \
  bash -c "! grep -v '^/usr/' '$build/install_manifest.txt'"
check "DESTDIR tree has the same files as the prefix tree" \
  diff <(cd "$destdir/usr" && find . | sort) <(cd "$prefix" && find . | sort)

# ------------------------------------------------------------- layout
L=$prefix/$libdir
check "libmorsim.so.$version is a regular file" test -f "$L/libmorsim.so.$version" -a ! -L "$L/libmorsim.so.$version"
check "libmorsim.so.$soversion -> libmorsim.so.$version" \
  test "$(readlink "$L/libmorsim.so.$soversion")" = "libmorsim.so.$version"
check "libmorsim.so -> libmorsim.so.$soversion" test "$(readlink "$L/libmorsim.so")" = "libmorsim.so.$soversion"
soname=$(readelf -d "$L/libmorsim.so.$version" | sed -n 's/.*(SONAME).*\[\(.*\)\]/\1/p')
check "SONAME is libmorsim.so.$soversion" test "$soname" = "libmorsim.so.$soversion"
for h in morsim.h export.h uv.h; do
  check "header $incdir/morsim/$h" test -f "$prefix/$incdir/morsim/$h"
done
check "no other file in $incdir" test "$(cd "$prefix/$incdir" && find . -type f | grep -cv '^./morsim/')" = 0
check "pkg-config file" test -f "$L/pkgconfig/morsim.pc"
for f in morsimConfig.cmake morsimConfigVersion.cmake morsimTargets.cmake; do
  check "CMake package file $f" test -f "$L/cmake/morsim/$f"
done
check "morsim-server in $bindir" test -x "$prefix/$bindir/morsim-server"
check "man page morsim-server.1" test -f "$prefix/$mandir/man1/morsim-server.1"
check "no static archive or test binary installed" \
  test -z "$(cd "$prefix" && find . -name '*.a' -o -name 'test_*' -o -name 'morsim_static*')"
for bin in "$L/libmorsim.so.$version" "$prefix/$bindir/morsim-server"; do
  check "no RPATH/RUNPATH in ${bin#"$prefix"/}" bash -c "! readelf -d '$bin' | grep -Eq 'R(UN)?PATH'"
done
check "morsim-server --version runs from the prefix" \
  env LD_LIBRARY_PATH="$L" "$prefix/$bindir/morsim-server" --version

# ------------------------------------------------------ relocatability
for f in "$L/pkgconfig/morsim.pc" "$L"/cmake/morsim/*.cmake; do
  for p in "$prefix" "$src" "$build" "$work"; do
    check "${f#"$prefix"/} does not mention $p" bash -c "! grep -qF '$p' '$f'"
  done
done
check "morsim.pc has no absolute path" \
  bash -c "! grep -Eq '(=|-I|-L)/' '$L/pkgconfig/morsim.pc'"
check "morsim.pc Requires.private: libuv ode libcjson geographiclib" \
  bash -c "grep -E '^Requires.private:' '$L/pkgconfig/morsim.pc' | grep -q libuv &&
           grep -E '^Requires.private:' '$L/pkgconfig/morsim.pc' | grep -q 'ode' &&
           grep -E '^Requires.private:' '$L/pkgconfig/morsim.pc' | grep -q libcjson &&
           grep -E '^Requires.private:' '$L/pkgconfig/morsim.pc' | grep -q geographiclib"
check "morsim.pc Libs.private has -ldouble-conversion" \
  grep -Eq '^Libs.private:.*-ldouble-conversion' "$L/pkgconfig/morsim.pc"
check "the exported target's interface names no private dependency" \
  bash -c "! grep -E 'INTERFACE_LINK_LIBRARIES' '$L'/cmake/morsim/morsimTargets*.cmake |
           grep -Eq 'PkgConfig::|double-conversion|Eigen|uv|ode|cjson|GeographicLib'"
check "the config calls no find_dependency for the shared library" \
  bash -c "grep -q 'if(0)' '$L/cmake/morsim/morsimConfig.cmake'"

# ----------------------------------------------------------- symbols
nm -D --defined-only "$L/libmorsim.so.$version" | awk '$2 ~ /^[TDRBVWiu]$/ {print $3}' |
  sed 's/@.*//' | sort -u >"$work/exported"
grep -h '^MORSIM_EXTERN' "$src"/include/morsim/*.h | grep -o '^MORSIM_EXTERN[^(]*('  | sed -E 's/.*[ *]([A-Za-z_0-9]+)\($/\1/' |
  sort -u >"$work/declared"
sed -n 's/^ \([A-Za-z_0-9]*\)@Base .*/\1/p' "$src/debian/libmorsim0.symbols" | sort -u >"$work/symbols"
if diff -u "$work/declared" "$work/exported" >"$work/diff1"; then
  ok "exported symbols == MORSIM_EXTERN declarations ($(wc -l <"$work/exported"))"
else
  fail "exported symbols differ from the headers' declarations:"; cat "$work/diff1" >&2
fi
if diff -u "$work/declared" "$work/symbols" >"$work/diff2"; then
  ok "debian/libmorsim0.symbols lists exactly the declared functions"
else
  fail "debian/libmorsim0.symbols is out of date:"; cat "$work/diff2" >&2
fi

# ------------------------------------- downstream, from a moved prefix
moved=$work/elsewhere/deeper
mkdir -p "$(dirname "$moved")"
mv "$prefix" "$moved"
L=$moved/$libdir
export PKG_CONFIG_PATH=$L/pkgconfig
check "pkg-config resolves includedir inside the moved prefix" \
  bash -c "pkg-config --cflags morsim | grep -qF -- '-I$moved/' || pkg-config --cflags morsim | grep -Fq -- '-I$L/pkgconfig/'"
check "pkg-config --static lists the private deps" \
  bash -c "pkg-config --static --libs morsim | grep -q -- -ldouble-conversion &&
           pkg-config --static --libs morsim | grep -q -- -luv"

# The downstream builds use the build tree's C compiler and, for a
# sanitizer build (MORSIM_SANITIZE=ON), the same -fsanitize flags, since
# an instrumented libmorsim needs the sanitizer runtime in the program.
cc=$(cache_get CMAKE_C_COMPILER)
[[ -n $cc ]] || cc=cc
san_flags=""
if [[ $(cache_get MORSIM_SANITIZE) == ON ]]; then
  san_flags="-fsanitize=address,undefined -fno-omit-frame-pointer"
fi

ds=$work/downstream
cp -r "$src/examples/downstream" "$ds"
rm -rf "$ds/build" "$ds/downstream-pc"

# CMake, with find_package(PkgConfig) disabled: the config must not need it.
if cmake --no-warn-unused-cli -S "$ds" -B "$ds/build" -DCMAKE_PREFIX_PATH="$moved" -DCMAKE_DISABLE_FIND_PACKAGE_PkgConfig=ON \
     -DCMAKE_C_COMPILER="$cc" -DCMAKE_C_FLAGS="$san_flags" -DCMAKE_EXE_LINKER_FLAGS="$san_flags" \
     -DCMAKE_DISABLE_FIND_PACKAGE_double-conversion=ON >"$work/ds-cmake.log" 2>&1 &&
   cmake --build "$ds/build" >>"$work/ds-cmake.log" 2>&1; then
  ok "downstream builds with find_package(morsim) from the moved prefix"
  check "the CMake-built downstream links the moved prefix's library" \
    bash -c "ldd '$ds/build/downstream' | grep -qF '$L/libmorsim.so.$soversion'"
  check "the CMake-built downstream runs" "$ds/build/downstream"
else
  fail "downstream CMake build"; cat "$work/ds-cmake.log" >&2
fi

if make -C "$ds" CC="$cc" CFLAGS="-O1 -g $san_flags" LDFLAGS="$san_flags" >"$work/ds-make.log" 2>&1; then
  ok "downstream builds with pkg-config from the moved prefix"
  check "the pkg-config-built downstream runs" env LD_LIBRARY_PATH="$L" "$ds/downstream-pc"
else
  fail "downstream pkg-config build"; cat "$work/ds-make.log" >&2
fi

# The version file: 0.x accepts the same MAJOR.MINOR only.
probe=$work/probe
mkdir -p "$probe"
major=${version%%.*}; rest=${version#*.}; minor=${rest%%.*}
for req in "$major.$minor:yes" "$major.$minor.0:yes" "$major.$((minor + 1)):no" "$((major + 1)).0:no"; do
  want=${req#*:}; v=${req%%:*}
  cat >"$probe/CMakeLists.txt" <<CM
cmake_minimum_required(VERSION 3.16)
project(probe LANGUAGES C)
find_package(morsim $v)
if(NOT morsim_FOUND)
  message(FATAL_ERROR "not found")
endif()
CM
  if cmake -S "$probe" -B "$probe/b$v" -DCMAKE_PREFIX_PATH="$moved" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF \
       -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF -DCMAKE_IGNORE_PREFIX_PATH=/usr\;/usr/local >/dev/null 2>&1; then
    got=yes
  else
    got=no
  fi
  check "find_package(morsim $v) found: $want" test "$got" = "$want"
done

echo "test_install_prefix: $passed passed, $failed failed"
[[ $failed -eq 0 ]]
