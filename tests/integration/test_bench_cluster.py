"""bench/cluster's driver runs its --quick table on 1 and 2 nodes x 100
kinematic robots (a smoke test of the benchmark, not a timing: no figure is
checked beyond being there and positive). Loopback only: no namespaces."""

import json
import os
import subprocess
import sys

import pytest

from conftest import slow

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BENCH = os.path.join(ROOT, "bench", "cluster")


def test_quick_table(server_binary, tmp_path):
    r = subprocess.run([server_binary, "--help"], capture_output=True, text=True, timeout=10)
    if "--cluster-domain" not in r.stdout + r.stderr:
        pytest.skip(f"{server_binary} has no cluster options")
    rows = tmp_path / "rows.json"
    r = subprocess.run([sys.executable, os.path.join(BENCH, "cluster.py"), "--server", server_binary,
                        "--quick", "--robots", "100", "--seconds", "1", "--warmup", "5",
                        "--start-timeout", str(slow(15)), "--json", str(rows)],
                       capture_output=True, text=True, timeout=slow(60))
    assert r.returncode == 0, r.stdout + r.stderr
    got = [json.loads(line) for line in rows.read_text().splitlines() if line.strip()]
    assert [(g["role"], g["nodes"], g["robots"]) for g in got] == \
        [("alone", 0, 100), ("whole", 0, 200), ("cluster", 2, 200)], got
    for g in got:
        assert g["ok"], (g.get("why"), g)
        assert g["rtf"] > 0 and g["cpu_per_sim_s"] > 0, g
    cl = got[2]
    assert sorted(cl["rtf_nodes"]) == ["a", "b"]
    assert sum(cl["robots_owned"].values()) == 200, cl
    assert cl["bytes_per_robot_tick"] > 0 and cl["mirror_worst_s"] >= cl["mirror_median_s"] > 0, cl
    t = subprocess.run([sys.executable, os.path.join(BENCH, "table.py"), str(rows)],
                       capture_output=True, text=True, timeout=30)
    assert t.returncode == 0, t.stderr
    assert "| 100 | kinematic | 2 | cluster, loopback | 200 |" in t.stdout, t.stdout
