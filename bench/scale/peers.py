#!/usr/bin/env python3
"""bench/scale/peers.py: MuJoCo and PyBullet stepping the boxes bench/scale's
morsim rows simulate (issue 13, "in the same run ... reported as ratios").

N boxes the size and mass of morsim's ATRV (1.14 x 0.67 x 0.73 m, 20 kg,
friction 0.5) on a 1.5 m grid on an infinite plane, 60 Hz, one step per
frame, headless, single threaded. Every frame, before the step, each box is
given the commanded velocity morsim's MotionVW holds (v 0.5 m/s along its
heading, w 0.2 rad/s about z; the vertical and tilting components are left
to the solver), so every box drives the same circle, as in morsim.

What each one simulates (printed too):
* MuJoCo: one free joint per box, box-plane and box-box contacts (up to 4
  per box on the plane), the model's defaults otherwise: Newton solver,
  up to 100 iterations (tolerance 1e-8), pyramidal friction cone, Euler
  integrator, timestep 1/60 s, one mj_step per frame; the velocities
  written into qvel with numpy (timed apart, not in the figure).
* PyBullet: DIRECT mode (no GUI, no server thread), one base per box with a
  box collision shape, a GEOM_PLANE ground, timestep 1/60 s, one
  stepSimulation per frame, its defaults otherwise (the parameters are
  printed: numSolverIterations, the split impulse, ERP...); the
  velocities set with resetBaseVelocity per body (timed apart).

Figures: microseconds per body per step of the step call alone, thread CPU
time and wall time, the median of 5 blocks of steps after a warm-up; the
contacts per box per step, averaged over the timed steps (counted outside
the timed call).

Usage: peers.py [--robots 100,1000,10000] [--json FILE]
"""
import argparse
import json
import math
import os
import statistics
import sys
import time

HALF = (0.57, 0.335, 0.365)   # ATRV's box (lib/components/atrv.c), half extents
MASS = 20.0
FRICTION = 0.5
V, W = 0.5, 0.2
DT = 1.0 / 60.0
SPACING = 1.5


def grid(n):
    side = 1
    while side * side < n:
        side += 1
    return [((i % side) * SPACING, (i // side) * SPACING) for i in range(n)]


def steps_for(n):
    """Steps per timed block (5 blocks)."""
    return max(12, min(120, 40000 // n))


def timed(step_fn, drive_fn, n, contacts_fn):
    for _ in range(30):  # warm-up: the boxes settle on the plane and start driving
        drive_fn()
        step_fn()
    per = steps_for(n)
    cpu, wall, drive, contacts = [], [], [], []
    for _ in range(5):
        c = w = d = 0.0
        for _ in range(per):
            d0 = time.thread_time()
            drive_fn()
            c0, w0 = time.thread_time(), time.perf_counter()
            step_fn()
            c += time.thread_time() - c0
            w += time.perf_counter() - w0
            d += c0 - d0
            contacts.append(contacts_fn())
        cpu.append(c / per / n * 1e6)
        wall.append(w / per / n * 1e6)
        drive.append(d / per / n * 1e6)
    return (statistics.median(cpu), statistics.median(wall), statistics.median(drive), per * 5,
            statistics.mean(contacts) / n)


def mujoco_model(n):
    bodies = []
    for i, (x, y) in enumerate(grid(n)):
        bodies.append(
            f'<body name="b{i}" pos="{x} {y} {HALF[2]}"><freejoint/>'
            f'<geom type="box" size="{HALF[0]} {HALF[1]} {HALF[2]}" mass="{MASS}" '
            f'friction="{FRICTION} 0.005 0.0001"/></body>')
    return (f'<mujoco><option timestep="{DT}"/>'
            f'<size memory="{max(64, n // 16)}M"/>'
            '<worldbody><geom name="ground" type="plane" size="0 0 1" '
            f'friction="{FRICTION} 0.005 0.0001"/>' + "".join(bodies) +
            '</worldbody></mujoco>')


def run_mujoco(n):
    import mujoco
    import numpy as np
    m = mujoco.MjModel.from_xml_string(mujoco_model(n))
    d = mujoco.MjData(m)
    qpos = d.qpos.reshape(n, 7)
    qvel = d.qvel.reshape(n, 6)

    def drive():
        qw, qz = qpos[:, 3], qpos[:, 6]  # a level box: yaw from w and z
        yaw = 2.0 * np.arctan2(qz, qw)
        qvel[:, 0] = V * np.cos(yaw)
        qvel[:, 1] = V * np.sin(yaw)
        qvel[:, 5] = W

    def step():
        mujoco.mj_step(m, d)

    cpu, wall, drv, steps, per_box = timed(step, drive, n, lambda: d.ncon)
    o = m.opt
    solver = {0: "PGS", 1: "CG", 2: "Newton"}.get(int(o.solver), str(o.solver))
    cone = {0: "pyramidal", 1: "elliptic"}.get(int(o.cone), str(o.cone))
    integ = {0: "Euler", 1: "RK4", 2: "implicit", 3: "implicitfast"}.get(int(o.integrator), str(o.integrator))
    what = (f"free bodies, box-plane and box-box contacts ({per_box:.2f} per box per step on average: "
            f"the boxes chatter on the plane at this step with the default solref), "
            f"{solver} solver, up to {o.iterations} iterations (tolerance {o.tolerance:g}), "
            f"{cone} cone, {integ} integrator, dt {o.timestep:.5f} s, one mj_step per frame")
    return {"system": "MuJoCo", "version": mujoco.__version__, "n": n, "us_cpu": cpu,
            "us_wall": wall, "us_drive": drv, "steps": steps, "simulates": what}


def run_pybullet(n):
    import pybullet as p
    cid = p.connect(p.DIRECT)
    p.setGravity(0, 0, -9.81, physicsClientId=cid)
    p.setTimeStep(DT, physicsClientId=cid)
    plane = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=cid)
    ground = p.createMultiBody(0, plane, physicsClientId=cid)
    p.changeDynamics(ground, -1, lateralFriction=FRICTION, physicsClientId=cid)
    box = p.createCollisionShape(p.GEOM_BOX, halfExtents=HALF, physicsClientId=cid)
    ids = []
    for x, y in grid(n):
        b = p.createMultiBody(MASS, box, basePosition=(x, y, HALF[2]), physicsClientId=cid)
        p.changeDynamics(b, -1, lateralFriction=FRICTION, physicsClientId=cid)
        ids.append(b)

    def drive():
        for b in ids:
            _, q = p.getBasePositionAndOrientation(b, physicsClientId=cid)
            yaw = math.atan2(2.0 * (q[3] * q[2] + q[0] * q[1]), 1.0 - 2.0 * (q[1] * q[1] + q[2] * q[2]))
            lin, ang = p.getBaseVelocity(b, physicsClientId=cid)
            p.resetBaseVelocity(b, (V * math.cos(yaw), V * math.sin(yaw), lin[2]),
                                (ang[0], ang[1], W), physicsClientId=cid)

    def step():
        p.stepSimulation(physicsClientId=cid)

    cpu, wall, drv, steps, per_box = timed(
        step, drive, n, lambda: len(p.getContactPoints(physicsClientId=cid)))
    par = p.getPhysicsEngineParameters(physicsClientId=cid)
    keys = ["numSolverIterations", "numSubSteps", "useSplitImpulse", "erp", "contactERP",
            "frictionERP", "enableConeFriction", "deterministicOverlappingPairs", "constraintSolverType"]
    shown = ", ".join(f"{k} {par[k]}" for k in keys if k in par)
    what = (f"bases with a box shape on a GEOM_PLANE, contacts box-plane and box-box "
            f"({per_box:.2f} contact points per box per step on average), sequential-impulse solver: {shown}, "
            f"dt {DT:.5f} s, one stepSimulation per frame, DIRECT")
    p.disconnect(physicsClientId=cid)
    try:  # pybullet has no __version__
        from importlib.metadata import version
        ver = version("pybullet")
    except Exception:  # pragma: no cover
        ver = "?"
    return {"system": "PyBullet", "version": ver, "n": n, "us_cpu": cpu, "us_wall": wall,
            "us_drive": drv, "steps": steps, "simulates": what}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--robots", default="100,1000,10000")
    ap.add_argument("--json")
    args = ap.parse_args()
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    out = open(args.json, "w") if args.json else None
    for n in [int(x) for x in args.robots.split(",")]:
        for fn in (run_mujoco, run_pybullet):
            r = fn(n)
            print(f"{r['system']} {r['version']} N={n}: {r['us_cpu']:.2f} us CPU per body per step "
                  f"({r['us_wall']:.2f} wall; setting velocities {r['us_drive']:.2f}, not included), "
                  f"{r['steps']} steps", flush=True)
            print(f"  simulates: {r['simulates']}", flush=True)
            if out:
                out.write(json.dumps(r) + "\n")
                out.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
