#!/usr/bin/env python3
"""Writes a task file for timing rig-plan on long paths (issue 12), on stdout.

    long_task.py CORNERS [--velocity V] [--period T] > task.toml

A helix of CORNERS corners: a polygon of 20 sides a turn, radius 50 mm, about the vertical
line through (0.35, 0) m, rising from z = 0.05 to 0.30 m, at the paper's limits, rho 4 mm.
Timed with e.g.
    /usr/bin/time -v rig-plan task.toml --out-dir out
"""
import argparse
import math

parser = argparse.ArgumentParser()
parser.add_argument("corners", type=int)
parser.add_argument("--velocity", type=float, default=0.4, help="v_a, m/s")
parser.add_argument("--period", type=float, default=0.001, help="t_s, s")
args = parser.parse_args()

points = []
n = args.corners + 2
for i in range(n):
    a = 2 * math.pi * i / 20
    points.append((0.35 + 0.05 * math.cos(a), 0.05 * math.sin(a), 0.05 + 0.25 * i / (n - 1)))


def point(p):
    return "[%r, %r, %r]" % p


print('''[robot]
model = "rig-default-3r"
L1 = 0.10
L2 = 0.30
L3 = 0.30
elbow = "up"
joint_min = [-2.8, -0.5, 0.2]
joint_max = [2.8, 1.5, 2.8]

[limits]
joint_acceleration = [11.8, 11.8, 11.8]

[path]''')
print("start = " + point(points[0]))
print("corners = [" + ", ".join(point(p) for p in points[1:-1]) + "]")
print("end = " + point(points[-1]))
print('''
[motion]
allowance = 0.004
assigned_velocity = %r
sample_period = %r

[corner]
fit = "shrink"''' % (args.velocity, args.period))
