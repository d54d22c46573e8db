#!/usr/bin/env python3
"""Prints bench/cluster/cluster.py's rows as one table.

Usage: table.py rows.json (one JSON object a line). Per (robots a node, kinematic
or dynamic): the "alone" row (one node's own robots in one process, no
cluster), then for every node count the whole scene in one process and the
cluster (loopback, then with link delay)."""
import json
import sys


def rows(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def f(v, fmt):
    return "n/a" if v is None else format(v, fmt)


def main():
    rs = rows(sys.argv[1])
    alone = {(r["per_node"], r["kinematic"]): r for r in rs if r["role"] == "alone" and r["ok"]}
    rules = sorted({r.get("rule") or "hash" for r in rs if r["role"] == "cluster"})
    print("## Cluster: unthrottled, lockstep, 60 Hz ticks, ATRVs driving circles, ownership rule "
          f"{', '.join(rules) or 'hash'} (real-time factor = the slowest node's sim s per wall s)\n")
    print("| robots a node | mode | nodes | run | robots in all | real-time factor | CPU s per sim s "
          "| mirror latency median / worst (ms) | DDS bytes per robot per tick | a node's ticks per "
          "CPU s (alone) | mirroring share of a node's tick |")
    print("|---:|---|---:|---|---:|---:|---:|---:|---:|---:|---:|")
    ch = sorted({r.get("change_ticks") or 0 for r in rs} - {0})
    if ch:
        print(f"| | every robot's speed changed every {', '.join(map(str, ch))} ticks (--change) | | | | | | | | | |")
    notes = []
    for r in rs:
        mode = "kinematic" if r["kinematic"] else "dynamic"
        if r["role"] == "alone":
            per, run, nodes = r["per_node"], "alone (one process)", 1
        elif r["role"] == "whole":
            per, run, nodes = r["per_node"] // r["of_nodes"], "whole scene, one process", r["of_nodes"]
        else:
            per, nodes = r["per_node"], r["nodes"]
            run = "cluster, loopback" if r["delay_ms"] is None else \
                f"cluster, {r['delay_ms']:g} ms link ({r.get('link', '?')})"
        if not r["ok"]:
            print(f"| {per} | {mode} | {nodes} | {run} | {r['robots']} | failed | | | | | |")
            notes.append(f"* {per} {mode} x {nodes} ({run}) failed: {r.get('why')}")
            continue
        tpc = r["ticks_per_cpu_s"]
        a = alone.get((per, r["kinematic"]))
        share = None
        if r["role"] == "cluster" and a:
            base = a["ticks_per_cpu_s"]["whole"]
            share = max(1 - v / base for v in tpc.values())
        med, worst = r.get("mirror_median_s"), r.get("mirror_worst_s")
        lat = "n/a" if med is None else f"{med * 1e3:.2f} / {worst * 1e3:.0f}"
        tpcs = "/".join(f"{v:.0f}" for v in tpc.values())
        if a and r["role"] == "cluster":
            tpcs += f" ({a['ticks_per_cpu_s']['whole']:.0f})"
        cpu = f"{r['cpu_per_sim_s']:.3f}"
        if "emulator_cpu_per_sim_s" in r:
            cpu += f" (+{r['emulator_cpu_per_sim_s']:.3f} link emulator)"
        print(f"| {per} | {mode} | {nodes} | {run} | {r['robots']} | {r['rtf']:.2f} | {cpu} | {lat} | "
              f"{f(r.get('bytes_per_robot_tick'), '.0f')} | {tpcs} | "
              f"{'n/a' if share is None else f'{100 * share:.0f} %'} |")
    print()
    goal = [r for r in rs if r["role"] == "cluster" and r["nodes"] == 4 and r["per_node"] == 25000
            and r["kinematic"] and r["delay_ms"] is None]
    for r in goal:
        if r["ok"]:
            a = alone.get((25000, True))
            share = max(1 - v / a["ticks_per_cpu_s"]["whole"] for v in r["ticks_per_cpu_s"].values()) \
                if a else None
            print(f"* goal, 4 nodes x 25,000 kinematic robots at real time or better: real-time factor "
                  f"{r['rtf']:.2f} ({'met' if r['rtf'] >= 1 else 'NOT met'}); mirroring under 20 % of a "
                  f"node's tick: {'n/a' if share is None else f'{100 * share:.0f} %'} "
                  f"({'met' if share is not None and share < 0.2 else 'NOT met'})")
        else:
            print(f"* goal, 4 nodes x 25,000 kinematic robots: the row failed ({r.get('why')}): NOT met")
    print("\n".join(notes))
    return 0


if __name__ == "__main__":
    sys.exit(main())
