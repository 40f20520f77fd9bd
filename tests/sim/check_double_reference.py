#!/usr/bin/env python3
"""The runtime's numerics against an independent double-precision reference.

The runtime plays a plan with rig-play --fast on the simulated servo of
examples/paper_device.toml (velocity mode, eq. (15) with mu1 = mu2 = -60), made ideal: no DAC or
encoder quantisation and no torque limit, so that what differs is the arithmetic alone, not a
count that rounds the other way. This script computes the same run in Python's IEEE double,
from the plan's samples (rig-td csv) and the device's gains, with its own implementation of
  - the reference: the plan held at q[0] until the first RUNNING tick, then one sample a tick
    (the plan played as planned), held at its last sample after;
  - eq. (15) discretised for the sampled loop of velocity mode (docs/compensator.md: zeros at
    the eigenvalues of A_cl, poles at e^(mu t_s), F(1) = 1), in direct form, fed the reference
    half a period on, (r[k] + r[k+1]) / 2, while the plan plays;
  - the servo of eq. (4) in velocity mode: w = Kp (u - theta) as volts, clamped to the DAC's
    bound, into the velocity loop Kv/(s + Kv) then the integrator, discretised exactly (closed
    form) with w held over the period;
and prints the largest |difference| of r, u and theta from the runtime's telemetry. It fails
if one is above its bound (BOUNDS, each within 10x of what was measured) or a run does not end
DONE. Usage: check_double_reference.py --build HOST_BUILD PLAN.rtd [PLAN.rtd ...]
"""
import argparse
import csv
import math
import os
import re
import subprocess
import sys
import tempfile

SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
# Measured (docs/runtime.md, "The numbers, against a double reference"): r 1.16e-10 rad, half a
# step of the runtime's fixed point (rig_position.h: each sample rounded to 2^-32 rad); u 1.15e-7
# and theta 8.3e-8 rad at most, on either plan, from the float32 filter (its coefficients and
# state) and the float32 volts.
BOUNDS = {"r": 1.2e-10, "u": 5e-7, "theta": 5e-7}


def ideal_device(work):
    """examples/paper_device.toml with an ideal DAC and encoder, no torque limit, and no
    saturation fault."""
    with open(os.path.join(SOURCE, "examples/paper_device.toml")) as f:
        text = f.read()
    text = re.sub(r"(?m)^dac_bits = .*$", "dac_bits = 0", text)
    text = re.sub(r"(?m)^encoder_counts_per_rev = .*$", "encoder_counts_per_rev = 0", text)
    text = re.sub(r"(?m)^accel_saturation = .*$", "", text)
    # At 1 m/s the command sits at the DAC's bound for longer than the fault allows: keep the
    # clamp (the reference has it too), not the fault, so that both plans play to DONE.
    text = re.sub(r"(?m)^saturation_fault_ticks = .*$", "saturation_fault_ticks = 100000", text)
    path = os.path.join(work, "ideal_device.toml")
    with open(path, "w") as f:
        f.write(text)
    return path


def device_values(path):
    """The few fields the reference needs, from the flat TOML this test writes."""
    values = {}
    with open(path) as f:
        for line in f:
            m = re.match(r"\s*([a-z_0-9]+)\s*=\s*([-0-9.e]+)\s*(#.*)?$", line)
            if m and m.group(1) not in values:
                values[m.group(1)] = float(m.group(2))
    return values


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def sampled_loop_design(kp, kv, mu1, mu2, t):
    """F(z) = gain (z^2 + n1 z + n0) / (z^2 + a1 z + a0) of eq. (15) for velocity mode."""
    e = math.exp(-kv * t)
    one_minus_e = -math.expm1(-kv * t)
    phi01 = one_minus_e / kv
    a00, a01 = 1.0 - kp * (t - phi01), phi01
    a10, a11 = -kp * one_minus_e, e
    n1, n0 = -(a00 + a11), a00 * a11 - a01 * a10
    z1, z2 = math.exp(mu1 * t), math.exp(mu2 * t)
    a1, a0 = -(z1 + z2), z1 * z2
    gain = (1.0 + a1 + a0) / (kp * t * one_minus_e)
    return gain, n1, n0, a1, a0


def reference_run(rows, samples, joints, device):
    """The double reference, tick by tick, aligned with the runtime's telemetry by its states."""
    t = device["period_s"]
    kp, kv, mu1, mu2 = device["kp"], device["kv"], device["mu1"], device["mu2"]
    volts_per_rad_s, volts_limit = device["volts_per_rad_s"], device["volts_limit"]
    gain, n1, n0, a1, a0 = sampled_loop_design(kp, kv, mu1, mu2, t)
    e = math.exp(-kv * t)
    one_minus_e = -math.expm1(-kv * t)
    phi01, gamma0, gamma1 = one_minus_e / kv, t - one_minus_e / kv, one_minus_e
    last = len(samples) - 1
    first_running = next(k for k, row in enumerate(rows) if row["state"] == "RUNNING")
    out = {"r": [], "u": [], "theta": []}
    theta = [float(rows[0][f"y{j + 1}"]) for j in range(joints)]
    omega = [0.0] * joints
    x_hist = [None] * joints  # x[k-1], x[k-2]
    u_hist = [None] * joints
    for k, row in enumerate(rows):
        index = min(max(k - first_running + 1, 0), last)
        ahead = min(index + 1, last) if row["state"] == "RUNNING" else index
        r_k, u_k = [], []
        for j in range(joints):
            r = samples[index][j]
            x = 0.5 * (r + samples[ahead][j])
            tracking = row["state"] not in ("IDLE", "FAULT")
            if not tracking:
                u = r
                x_hist[j] = u_hist[j] = None
            else:
                if x_hist[j] is None:
                    # The filter starts at rest at the position held when the plan was armed:
                    # the reference of the tick before (the plan's first sample, here).
                    held = samples[min(max(k - first_running, 0), last)][j]
                    x_hist[j], u_hist[j] = (held, held), (held, held)
                u = gain * (x + n1 * x_hist[j][0] + n0 * x_hist[j][1]) \
                    - a1 * u_hist[j][0] - a0 * u_hist[j][1]
                x_hist[j], u_hist[j] = (x, x_hist[j][0]), (u, u_hist[j][0])
            r_k.append(r)
            u_k.append(u)
        out["r"].append(r_k)
        out["u"].append(u_k)
        out["theta"].append(list(theta))
        # The command of this tick, held until the next: the servo moves under it.
        for j in range(joints):
            volts = 0.0
            if row["state"] != "IDLE":
                volts = kp * (u_k[j] - theta[j]) * volts_per_rad_s
                volts = max(-volts_limit, min(volts_limit, volts))
            w = volts / volts_per_rad_s
            theta[j], omega[j] = (theta[j] + phi01 * omega[j] + gamma0 * w,
                                  e * omega[j] + gamma1 * w)
    return out


def compare(build, plan, work):
    device = ideal_device(work)
    telemetry = os.path.join(work, "telemetry.csv")
    samples_csv = os.path.join(work, "samples.csv")
    for command in ([os.path.join(build, "host/apps/rig-play"), plan, "--device", device,
                     "--fast", "--telemetry", telemetry],
                    [os.path.join(build, "host/apps/rig-td"), "csv", plan, "-o", samples_csv]):
        result = subprocess.run(command, capture_output=True, text=True)
        if result.returncode != 0:
            sys.exit(f"FAIL: {' '.join(command)}: exit {result.returncode}\n"
                     f"{result.stdout}{result.stderr}")
    rows = read_csv(telemetry)
    joints = sum(1 for name in rows[0] if re.match(r"r\d+$", name))
    samples = [[float(s[f"q{j + 1}"]) for j in range(joints)] for s in read_csv(samples_csv)]
    if rows[-1]["state"] != "DONE":
        sys.exit(f"FAIL: {plan}: the run ended {rows[-1]['state']}, not DONE")
    ref = reference_run(rows, samples, joints, device_values(device))
    column = {"r": "r", "u": "u", "theta": "y"}
    worst = {}
    for what, name in column.items():
        worst[what] = max(abs(float(row[f"{name}{j + 1}"]) - ref[what][k][j])
                          for k, row in enumerate(rows) for j in range(joints))
    return len(rows), worst


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--build", required=True)
    parser.add_argument("plans", nargs="+")
    args = parser.parse_args()
    failed = []
    with tempfile.TemporaryDirectory() as work:
        for plan in args.plans:
            ticks, worst = compare(args.build, plan, work)
            print(f"{plan}: {ticks} ticks, max |delta| against double: " +
                  ", ".join(f"{what} {worst[what]:.3g} rad (bound {BOUNDS[what]:g})"
                            for what in BOUNDS))
            failed += [f"{plan}: {what} {worst[what]:.3g} > {BOUNDS[what]:g}"
                       for what in BOUNDS if not worst[what] <= BOUNDS[what]]
    if failed:
        sys.exit("FAIL: " + "; ".join(failed))


if __name__ == "__main__":
    main()
