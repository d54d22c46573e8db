#!/bin/sh
# bench/cluster/run.sh: issue 15's cluster benchmark in one run (doc/cluster.md).
#   1. bench/cluster/cluster.py: for nodes 1 (the whole scene in one process, no
#      --node), 2, 4 x robots per node (kinematic; dynamic up to DYNAMIC_MAX), one
#      morsim-server per node, unthrottled, lockstep, a WINDOW-second wall window
#      a row; every cluster row also in network namespaces with DELAY ms one-way
#      link delay (tests/integration/cluster_net.py; root only) up to DELAY_MAX
#      robots a node;
#   2. one table (bench/cluster/table.py).
# Usage: bench/cluster/run.sh [BUILD_DIR] [--quick] [-- extra arguments for cluster.py]
# Environment: NODES (default 1,2,4), ROBOTS (per node, default 1000,5000,25000),
# WINDOW (default 6), DYNAMIC_MAX (default 5000), DELAY (ms, default 5; empty: none),
# DELAY_MAX (default 5000), RULE (the cluster rows' ownership rule: hash, the
# default, or grid: stripes, one contiguous block of the scene a node).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../../build}
[ $# -gt 0 ] && shift
quick=
if [ "${1:-}" = "--quick" ]; then quick=--quick; shift; fi
[ "${1:-}" = "--" ] && shift
out=$(mktemp -d "${TMPDIR:-/tmp}/morsim-clbench.XXXXXX")
delay=${DELAY-5}
set --  "$@"
if [ -n "${RULE:-}" ]; then set -- --rule "$RULE" "$@"; fi
if [ -n "$delay" ] && [ -z "$quick" ] && [ "$(id -u)" = 0 ]; then set -- --delay "$delay" "$@"; fi
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
if [ -n "$quick" ]; then
  python3 "$here/cluster.py" --server "$build/tools/morsim-server" --quick --json "$out/rows.json" "$@"
else
  python3 "$here/cluster.py" --server "$build/tools/morsim-server" --nodes "${NODES:-1,2,4}" \
    --robots "${ROBOTS:-1000,5000,25000}" --seconds "${WINDOW:-6}" \
    --dynamic-max "${DYNAMIC_MAX:-5000}" --delay-max "${DELAY_MAX:-5000}" --json "$out/rows.json" "$@"
fi
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
echo
python3 "$here/table.py" "$out/rows.json"
rm -rf "$out"
