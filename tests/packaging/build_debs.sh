#!/bin/bash
# Builds the Debian packages from a clean copy of the source tree, checks
# them with lintian, installs them, runs the autopkgtests of
# debian/tests/control against the installed system, and removes the
# packages again. A CI step (root needed for apt-get), separate from ctest.
#
# Usage: tests/packaging/build_debs.sh [OUTDIR]
#   OUTDIR (default build-deb-out/) receives the .deb, .changes, .buildinfo
#   and the logs (dpkg-buildpackage.log, lintian.log, autopkgtest-*.log).
# Environment:
#   MORSIM_DEB_NO_BUILD_DEP=1  do not install the Build-Depends with apt-get
#   MORSIM_DEB_KEEP=1          leave the packages installed at the end
#   MORSIM_DEB_AUTOPKGTEST=1   also run `autopkgtest -B <tree> -- null`
#   DEB_BUILD_OPTIONS          passed through (e.g. nocheck, parallel=N)
set -euo pipefail

# The system toolchain and Python only: the packages are built and tested
# against /usr/bin/python3, not whatever python3 comes first in PATH.
export PATH=/usr/sbin:/usr/bin:/sbin:/bin
export LC_ALL=C.UTF-8
unset PYTHONPATH PYTHONHOME VIRTUAL_ENV MORSIM_LIBRARY MORSIM_SERVER

here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
out=${1:-$src/build-deb-out}
mkdir -p "$out"
out=$(cd "$out" && pwd)
packages=(libmorsim0 libmorsim-dev python3-morsim morsim)

if [[ $(id -u) -ne 0 ]]; then
  echo "build_debs.sh: needs root (apt-get install/remove)" >&2
  exit 2
fi
step() { printf '\n==== %s\n' "$*"; }

# The packaging tools themselves (scripts/install-deps.sh installs them too).
need=()
for t in dpkg-dev debhelper lintian fakeroot; do
  dpkg-query -W -f='${Status}' "$t" 2>/dev/null | grep -q 'ok installed' || need+=("$t")
done
if [[ ${#need[@]} -gt 0 ]]; then
  step "installing ${need[*]}"
  apt-get update -qq && apt-get install -y -qq --no-install-recommends "${need[@]}"
fi

# ------------------------------------------------------- a clean copy
version=$(cd "$src" && dpkg-parsechangelog -SVersion)
work=$(mktemp -d "${TMPDIR:-/tmp}/morsim-deb.XXXXXX")
tree=$work/morsim-$version
mkdir -p "$tree"
step "copying the source tree into $tree"
if git -C "$src" rev-parse --git-dir >/dev/null 2>&1; then
  # Tracked files plus untracked ones that .gitignore does not exclude.
  (cd "$src" && git ls-files -z -c -o --exclude-standard |
    while IFS= read -r -d '' f; do [[ -e $f || -L $f ]] && printf '%s\0' "$f"; done |
    tar --null -T - -cf -) | tar -xf - -C "$tree"
else
  (cd "$src" && tar --exclude='./build*' --exclude='./.git' --exclude='./obj-*' -cf - .) | tar -xf - -C "$tree"
fi

installed_by_us=0
cleanup() {
  local rc=$?
  if [[ $installed_by_us -eq 1 && -z ${MORSIM_DEB_KEEP:-} ]]; then
    step "removing the packages"
    apt-get purge -y "${packages[@]}" >"$out/apt-purge.log" 2>&1 || rc=1
    for p in "${packages[@]}"; do
      if dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'ok installed'; then
        echo "build_debs.sh: $p is still installed" >&2; rc=1
      fi
    done
  fi
  rm -rf "$work"
  exit $rc
}
trap cleanup EXIT

# ------------------------------------------------------------- build
if [[ -z ${MORSIM_DEB_NO_BUILD_DEP:-} ]]; then
  step "installing the Build-Depends"
  # On a fresh machine the package lists may be missing or stale: update
  # them once and retry.
  if ! apt-get build-dep -y "$tree" >"$out/build-dep.log" 2>&1; then
    apt-get update -qq >>"$out/build-dep.log" 2>&1
    apt-get build-dep -y "$tree" >>"$out/build-dep.log" 2>&1 || {
      cat "$out/build-dep.log" >&2; exit 1; }
  fi
fi
step "dpkg-buildpackage -us -uc -b"
# -Jauto: parallel=<cores> unless DEB_BUILD_OPTIONS already says otherwise.
if ! (cd "$tree" && dpkg-buildpackage -us -uc -b -Jauto) >"$out/dpkg-buildpackage.log" 2>&1; then
  tail -n 80 "$out/dpkg-buildpackage.log" >&2
  echo "build_debs.sh: dpkg-buildpackage failed (log: $out/dpkg-buildpackage.log)" >&2
  exit 1
fi
arch=$(dpkg --print-architecture)
changes=$work/morsim_${version}_${arch}.changes
rm -f "$out"/*.deb "$out"/*.changes "$out"/*.buildinfo
cp "$work"/*.deb "$work"/*.changes "$work"/*.buildinfo "$out"/
ls -l "$out"/*.deb

# ------------------------------------------------------------ lintian
step "lintian (fails on any error or warning)"
set +e
lintian --fail-on error,warning --display-info --info "$changes" >"$out/lintian.log" 2>&1
lintian_rc=$?
set -e
cat "$out/lintian.log"
if [[ $lintian_rc -ne 0 ]]; then
  echo "build_debs.sh: lintian reported errors or warnings" >&2
  exit 1
fi
echo "lintian: no errors, no warnings"

# ----------------------------------------------------------- install
step "apt-get install ./*.deb"
debs=()
for p in "${packages[@]}"; do debs+=("$out/${p}_${version}_"*.deb); done
apt-get install -y "${debs[@]}" >"$out/apt-install.log" 2>&1 || {
  cat "$out/apt-install.log" >&2; exit 1; }
installed_by_us=1
dpkg-query -W "${packages[@]}"

# ------------------------------------------------------- autopkgtests
# The same contract as autopkgtest: each test of debian/tests/control runs
# from the source tree's root with AUTOPKGTEST_TMP set; its Depends are
# installed first; without allow-stderr, output on stderr is a failure.
tests_control=$tree/debian/tests/control
mapfile -t stanzas < <(awk 'BEGIN{RS=""; ORS="\0"} {gsub(/\n[ \t]+/, " "); print}' "$tests_control" | tr '\0\n' '\n\t')
passed=0
failed=0
for stanza in "${stanzas[@]}"; do
  names=$(printf '%s' "$stanza" | tr '\t' '\n' | sed -n 's/^Tests:[ ]*//p' | tr ',' ' ')
  [[ -n $names ]] || continue
  deps=$(printf '%s' "$stanza" | tr '\t' '\n' | sed -n 's/^Depends:[ ]*//p' | tr ',' '\n' |
         sed 's/^[ ]*//;s/[ ]*$//;s/ *(.*)//' | grep -v '^@' | grep -v '^$' || true)
  restrictions=$(printf '%s' "$stanza" | tr '\t' '\n' | sed -n 's/^Restrictions:[ ]*//p')
  if [[ -n $deps ]]; then
    # shellcheck disable=SC2086
    apt-get install -y $deps >>"$out/apt-install.log" 2>&1
  fi
  for t in $names; do
    step "autopkgtest $t"
    tmp=$(mktemp -d "$work/autopkgtest-$t.XXXXXX")
    set +e
    (cd "$tree" && AUTOPKGTEST_TMP=$tmp AUTOPKGTEST_ARTIFACTS=$tmp "debian/tests/$t") \
      >"$out/autopkgtest-$t.log" 2>"$out/autopkgtest-$t.stderr"
    rc=$?
    set -e
    cat "$out/autopkgtest-$t.log"
    if [[ -s "$out/autopkgtest-$t.stderr" ]]; then
      sed 's/^/stderr: /' "$out/autopkgtest-$t.stderr"
      if [[ $restrictions != *allow-stderr* && $rc -eq 0 ]]; then rc=97; fi
    fi
    if [[ $rc -eq 0 ]]; then
      echo "autopkgtest $t: PASS"; passed=$((passed + 1))
    else
      echo "autopkgtest $t: FAIL (exit $rc)"; failed=$((failed + 1))
    fi
  done
done
echo
echo "autopkgtests: $passed passed, $failed failed"

# Optionally the same tests through autopkgtest itself (null runner: this
# machine, the installed packages, the tests' Depends installed by apt).
if [[ -n ${MORSIM_DEB_AUTOPKGTEST:-} ]]; then
  step "autopkgtest -B $tree -- null"
  command -v autopkgtest >/dev/null || apt-get install -y -qq --no-install-recommends autopkgtest
  if ! autopkgtest -B "$tree" -- null 2>&1 | tee "$out/autopkgtest.log" | tail -n 20; then
    echo "autopkgtest: FAIL (log: $out/autopkgtest.log)"; failed=$((failed + 1))
  fi
fi
[[ $failed -eq 0 && $passed -gt 0 ]]
