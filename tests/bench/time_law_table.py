#!/usr/bin/env python3
"""The time-law comparison table of docs/planner.md, in one run.

    python3 tests/bench/time_law_table.py BUILD/tests/planner/bench/bench_time_laws [--tasks 100]

Runs bench_time_laws (rig's laws on the paper task and random tasks, each against the optimum
on the same rounded path; the jerk-limited law on its own G2-cornered path, with jerk limits
drawn per task), then stock python toppra (pip install toppra) on the very same
paths: a cubic spline through the joint positions every 0.1 mm of the rounded path, the
Cartesian speed bound v_a as a fifth coordinate s with velocity limit v_a, TOPP-RA's
interpolation scheme on a grid every 0.1 mm, sampled at t_s and measured like rig's samples
(second differences against the limits, chord speed against v_a, distance to the objective
polyline against rho). Prints the markdown table. Figures, not a test.
"""
import argparse
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np


def run_bench(exe, tasks, export):
    out = subprocess.run([exe, "--tasks", str(tasks), "--export", export], check=True,
                         capture_output=True, text=True).stdout
    rows = []
    for line in out.splitlines():
        row = dict(kv.split("=", 1) for kv in line.split(","))
        rows.append({k: (v if k == "task" else float(v)) for k, v in row.items()})
    return rows


def read_export(path):
    spec = {"waypoint": [], "q": []}
    with open(path) as f:
        for line in f:
            key, *values = line.split()
            values = [float(v) for v in values]
            if key in ("waypoint", "q"):
                spec[key].append(values)
            else:
                spec[key] = values if len(values) > 1 else values[0]
    spec["waypoint"] = np.array(spec["waypoint"])
    spec["q"] = np.array(spec["q"])
    return spec


def forward(arm, q):
    L1, L2, L3 = arm
    reach = L1 + L2 * np.sin(q[:, 1]) + L3 * np.sin(q[:, 1] + q[:, 2])
    return np.stack([reach * np.cos(q[:, 0]), reach * np.sin(q[:, 0]),
                     L2 * np.cos(q[:, 1]) + L3 * np.cos(q[:, 1] + q[:, 2])], axis=1)


def distance_to_polyline(w, p):
    best = np.full(len(p), np.inf)
    for a, b in zip(w[:-1], w[1:]):
        ab = b - a
        t = np.clip((p - a) @ ab / (ab @ ab), 0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(a + t[:, None] * ab - p, axis=1))
    return best


def run_toppra(spec):
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    ta.setup_logging("WARNING")
    table = spec["q"]
    s, q = table[:, 0], table[:, 1:4]
    length = s[-1]
    accel = np.array(spec["accel"])
    start = time.perf_counter()
    path = ta.SplineInterpolator(s, np.column_stack([q, s]))
    # Joints have no velocity limit here (a large one); the fourth coordinate is s itself,
    # whose velocity limit is v_a and whose acceleration is left free.
    vlim = np.array([[-1e3, 1e3]] * 3 + [[-spec["speed"], spec["speed"]]])
    alim = np.array([[-a, a] for a in accel] + [[-1e6, 1e6]])
    pc_vel = constraint.JointVelocityConstraint(vlim)
    pc_acc = constraint.JointAccelerationConstraint(
        alim, discretization_scheme=constraint.DiscretizationType.Interpolation)
    grid = np.linspace(0.0, length, int(math.ceil(length / 1e-4)) + 1)
    instance = algo.TOPPRA([pc_vel, pc_acc], path, gridpoints=grid,
                           parametrizer="ParametrizeConstAccel")
    traj = instance.compute_trajectory(0, 0)
    seconds = time.perf_counter() - start
    if traj is None:
        return None
    ts = spec["period"]
    duration = traj.duration
    t = np.minimum(np.arange(0, int(math.ceil(duration / ts)) + 1) * ts, duration)
    qs = traj(t)[:, :3]
    qs = np.vstack([qs[:1], qs, qs[-1:]])  # at rest before and after, as rig's samples
    dd = np.abs(qs[2:] - 2 * qs[1:-1] + qs[:-2]) / ts**2 / accel
    p = forward(spec["arm"], qs)
    speed = np.linalg.norm(np.diff(p, axis=0), axis=1) / ts / spec["speed"]
    deviation = distance_to_polyline(spec["waypoint"], p) / spec["allowance"]
    jerk = np.abs(qs[3:] - 3 * qs[2:-1] + 3 * qs[1:-2] - qs[:-3]) / ts**3
    return {"duration": duration, "seconds": seconds, "accel": dd.max(),
            "accel_over": int((dd > 1).any(axis=1).sum()), "speed": speed.max(),
            "speed_over": int((speed > 1).sum()), "deviation": deviation.max(),
            "jerk": jerk.max(), "samples": len(qs)}


def quantiles(values):
    v = np.sort(np.array(values))
    return v[len(v) // 2], v[int(math.ceil(0.9 * len(v))) - 1], v[-1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("bench")
    ap.add_argument("--tasks", type=int, default=100)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as export:
        rows = run_bench(args.bench, args.tasks, export)
        for r in rows:
            r["toppra"] = run_toppra(read_export(os.path.join(export, r["task"] + ".txt")))
    paper = rows[0]
    rand = rows[1:]
    laws = [("paper", "paper law"), ("optimal", "time-optimal"), ("jerk", "jerk-limited")]
    # A task the jerk-limited law refused has no jerk_* figures: the random rows for that law
    # are over the tasks it planned (their number is printed below the table).
    jerk_refused = [r["task"] for r in rows if "jerk_duration" not in r]

    def planned(k, rs):
        return [r for r in rs if k + "_duration" in r]
    print(f"| {len(rand)} random tasks + the paper task | " +
          " | ".join(name for _, name in laws) + " | stock toppra |")
    print("|---|" + "---|" * (len(laws) + 1))

    def tp(r, key):
        return r["toppra"][key] if r["toppra"] else float("nan")

    def line(label, per_law, toppra):
        def cell(k):
            try:
                return per_law(k)
            except (KeyError, ValueError, IndexError):
                return "refused" if k == "jerk" else "n/a"
        print(f"| {label} | " + " | ".join(cell(k) for k, _ in laws) + f" | {toppra} |")

    line("paper task: duration, s", lambda k: f"{paper[k + '_duration']:.4f}",
         f"{tp(paper, 'duration'):.4f}")
    line("paper task: / time-optimal law",
         lambda k: f"{paper[k + '_duration'] / paper['optimal_duration']:.4f}",
         f"{tp(paper, 'duration') / paper['optimal_duration']:.4f}")
    line("paper task: / optimum on the same path", lambda k: f"{paper[k + '_ratio_to_optimum']:.5f}",
         f"{tp(paper, 'duration') / paper['optimum']:.5f}")
    line("paper task: peak \\|qdd\\| / limit, sampled", lambda k: f"{paper[k + '_accel']:.5f}",
         f"{tp(paper, 'accel'):.5f}")
    line("paper task: peak \\|jerk\\|, sampled, rad/s^3", lambda k: f"{paper[k + '_jerk']:.0f}",
         f"{tp(paper, 'jerk'):.0f}")
    line("paper task: peak speed / v_a, sampled", lambda k: f"{paper[k + '_speed']:.9f}",
         f"{tp(paper, 'speed'):.6f}")
    line("paper task: plan time, s", lambda k: f"{paper[k + '_seconds']:.3f}",
         f"{tp(paper, 'seconds'):.3f}")
    for what, key, fmt in (("/ time-optimal law", None, "{:.4f}"),
                           ("/ optimum on the same path", "_ratio_to_optimum", "{:.5f}")):
        def ratio(r, k):
            if key:
                return r[k + key]
            return r[k + "_duration"] / r["optimal_duration"]

        def ratio_toppra(r):
            return tp(r, "duration") / (r["optimum"] if key else r["optimal_duration"])

        line(f"random: {what}, median / 90 % / worst",
             lambda k: " / ".join(fmt.format(v) for v in quantiles([ratio(r, k) for r in planned(k, rand)])),
             " / ".join(fmt.format(v) for v in quantiles([ratio_toppra(r) for r in rand])))
    line("random: worst peak \\|qdd\\| / limit, sampled (tasks over 1)",
         lambda k: f"{max(r[k + '_accel'] for r in planned(k, rand)):.5f} "
                   f"({sum(r[k + '_accel'] > 1 for r in planned(k, rand))})",
         f"{max(tp(r, 'accel') for r in rand):.4f} ({sum(tp(r, 'accel') > 1 for r in rand)})")
    line("random: worst peak speed / v_a, sampled (tasks over 1)",
         lambda k: f"{max(r[k + '_speed'] for r in planned(k, rand)):.9f} "
                   f"({sum(r[k + '_speed'] > 1 for r in planned(k, rand))})",
         f"{max(tp(r, 'speed') for r in rand):.6f} ({sum(tp(r, 'speed') > 1 for r in rand)})")
    line("random: worst deviation / rho, sampled",
         lambda k: f"{max(r[k + '_deviation'] for r in planned(k, rand)):.5f}",
         f"{max(tp(r, 'deviation') for r in rand):.5f}")
    line("random: median peak \\|jerk\\|, rad/s^3",
         lambda k: f"{quantiles([r[k + '_jerk'] for r in planned(k, rand)])[0]:.0f}",
         f"{quantiles([tp(r, 'jerk') for r in rand])[0]:.0f}")
    line("random: plan time, median / worst, s",
         lambda k: " / ".join(f"{v:.3f}" for v in quantiles([r[k + '_seconds'] for r in planned(k, rand)])[::2]),
         " / ".join(f"{v:.3f}" for v in quantiles([tp(r, 'seconds') for r in rand])[::2]))
    line("random: worst peak \\|jerk\\| / jerk limit, sampled (tasks over 1)",
         lambda k: f"{max(r['jerk_jerk_ratio'] for r in planned(k, rand)):.5f} "
                   f"({sum(r['jerk_jerk_ratio'] > 1 for r in planned(k, rand))})"
         if k == "jerk" else "no limit", "no limit")
    conv = max(r["optimum_coarse"] / r["optimum"] - 1 for r in rows)
    print(f"\nOptimum: rig's time-optimal law at the full limits on a grid of 0.02 mm "
          f"(arcs 0.002 mm); the same at 0.05 mm is at most {conv:.2e} longer. "
          f"{sum(r['toppra'] is None for r in rows)} toppra failures. The jerk-limited law "
          f"planned {len(rows) - len(jerk_refused)} of {len(rows)} tasks"
          + (f" (refused: {', '.join(jerk_refused)})" if jerk_refused else "") + ".")


if __name__ == "__main__":
    sys.exit(main())
