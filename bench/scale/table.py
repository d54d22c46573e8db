#!/usr/bin/env python3
"""Joins bench/scale's rows and peers.py's into one table with ratios.

Usage: table.py morsim.json peers.json (one JSON object per line each)."""
import json
import sys


def rows(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def main():
    ours, peers = rows(sys.argv[1]), rows(sys.argv[2])
    startups = [r for r in ours if "startup_s" in r]
    ours = [r for r in ours if "n" in r]
    dyn = {r["n"]: r for r in ours if r.get("ok") and not r.get("kinematic") and not r.get("streams")}
    kin = {r["n"]: r for r in ours if r.get("ok") and r.get("kinematic") and not r.get("streams")}
    by = {}
    for p in peers:
        by.setdefault(p["n"], {})[p["system"]] = p
    names = sorted({p["system"] + " " + p["version"] for p in peers})
    print("## Per body per 60 Hz step, the same boxes, one step per frame, one thread "
          "(us of CPU; ratio = morsim / peer, below 1 is morsim cheaper)\n")
    print("| N | morsim physics (dynamic) | morsim whole tick (dynamic) | morsim whole tick "
          "(kinematic) | " + " | ".join(names) + " | physics / " + " | physics / ".join(
              n.split()[0] for n in names) + " | kinematic / " + " | kinematic / ".join(
              n.split()[0] for n in names) + " |")
    print("|---:|---:|---:|---:|" + "---:|" * (3 * len(names)))
    for n in sorted(by):
        d, k = dyn.get(n), kin.get(n)
        ps = [by[n].get(name.split()[0]) for name in names]
        cells = [str(n), f"{d['us_physics']:.2f}" if d else "n/a", f"{d['us_total']:.2f}" if d else "n/a",
                 f"{k['us_total']:.2f}" if k else "n/a"]
        cells += [f"{p['us_cpu']:.2f}" if p else "n/a" for p in ps]
        cells += [f"{d['us_physics'] / p['us_cpu']:.2f}x" if d and p else "n/a" for p in ps]
        cells += [f"{k['us_total'] / p['us_cpu']:.2f}x" if k and p else "n/a" for p in ps]
        print("| " + " | ".join(cells) + " |")
    print()
    for p in peers:
        if p["n"] == max(by):
            print(f"* {p['system']} {p['version']} simulates: {p['simulates']}")
    for r in startups:
        if True:
            print(f"* start-up, {r['startup_robots']} {'kinematic' if r.get('kinematic') else 'dynamic'} "
                  f"robots to the first list_robots answer: "
                  f"{r['startup_s']:.3f} s (goal under 1 s: {'met' if 0 <= r['startup_s'] < 1 else 'NOT met'})")
    # Per robot as built (and after the run), and the marginal figure between
    # two sizes (what one more robot costs, the fixed costs of a world out).
    for kinematic in (0, 1):
        rs = sorted((r for r in ours if r.get("ok") and not r.get("streams") and
                     bool(r.get("kinematic")) == bool(kinematic)), key=lambda r: r["n"])
        for a, b in zip(rs, rs[1:]):
            goal = 1024 if kinematic else 8192
            for key, what in (("rss_per_robot", "built"), ("rss_run_per_robot", "after the run")):
                if key not in a or key not in b:
                    continue
                m = (b[key] * b["n"] - a[key] * a["n"]) / (b["n"] - a["n"])
                print(f"* memory, one more {'kinematic' if kinematic else 'dynamic'} robot from "
                      f"{a['n']} to {b['n']} ({what}): {m:.0f} B (goal under {goal}: "
                      f"{'met' if m < goal else 'NOT met'})")
    for r in ours:
        if r.get("ok") and r.get("streams") == 2:  # scale.c's STREAMS_FLEET
            hz = r.get("pose_hz") or 60
            kept = r["lines_per_sim_s"] >= 0.95 * hz
            met = r["sim_per_cpu"] >= 1 and kept
            print(f"* {r['n']} kinematic robots driven and observed through one fleet, Poses at "
                  f"{hz:g} Hz: {r['sim_per_wall']:.2f} sim s per wall s, {r['sim_per_cpu']:.2f} per "
                  f"CPU s, {r['lines_per_sim_s']:.1f} of {hz:g} lines of "
                  f"{r['bytes_per_line'] / 1e6:.1f} MB per sim s read (goal real time or better on "
                  f"one core, every line read: {'met' if met else 'NOT met'})")
    for r in ours:
        if r.get("ok") and not r.get("streams"):
            goal = 1024 if r.get("kinematic") else 8192
            worst = max(r["rss_per_robot"], r.get("rss_run_per_robot", 0))
            print(f"* memory, {r['n']} {'kinematic' if r.get('kinematic') else 'dynamic'} robots: "
                  f"{r['rss_per_robot']:.0f} B per robot built, {r.get('rss_run_per_robot', float('nan')):.0f} "
                  f"after the run (goal under {goal}: {'met' if worst < goal else 'NOT met'})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
