#!/bin/bash
# Rewrites debian/libmorsim0.symbols from the public headers: every function
# declared MORSIM_EXTERN in include/morsim/*.h, with the version it first
# appeared in. Symbols already listed keep their version; new ones get the
# version of debian/changelog (the release that adds them). Removing a
# symbol is an ABI break (bump MORSIM_SOVERSION and rename the package).
# test_install_prefix.sh and `dh_makeshlibs -- -c4` check the result.
set -euo pipefail
export LC_ALL=C
src=$(cd "$(dirname "$0")/../.." && pwd)
file=$src/debian/libmorsim0.symbols
version=$(cd "$src" && dpkg-parsechangelog -SVersion)
version=${version%%-*}

declare -A known=()
if [[ -f $file ]]; then
  while read -r sym ver; do known[${sym%@Base}]=$ver; done < <(sed -n 's/^ \([^ ]*@Base\) \(.*\)$/\1 \2/p' "$file")
fi
mapfile -t declared < <(grep -h '^MORSIM_EXTERN' "$src"/include/morsim/*.h | grep -o '^MORSIM_EXTERN[^(]*(' |
  sed -E 's/.*[ *]([A-Za-z_0-9]+)\($/\1/' | sort -u)

# A set, not `printf | grep -q`: under pipefail, grep -q quitting early made
# printf die of SIGPIPE now and then, and a declared symbol looked removed.
declare -A is_declared=()
for s in "${declared[@]}"; do is_declared[$s]=1; done
removed=()
for s in "${!known[@]}"; do
  [[ -n ${is_declared[$s]:-} ]] || removed+=("$s")
done
if [[ ${#removed[@]} -gt 0 ]]; then
  echo "update_symbols: symbols removed from the headers (an ABI break): ${removed[*]}" >&2
  exit 1
fi

{
  echo "libmorsim.so.0 libmorsim0 #MINVER#"
  echo "* Build-Depends-Package: libmorsim-dev"
  for s in "${declared[@]}"; do
    echo " $s@Base ${known[$s]:-$version}"
  done
} >"$file.new"
mv "$file.new" "$file"
echo "update_symbols: ${#declared[@]} symbols in ${file#"$src"/}"
