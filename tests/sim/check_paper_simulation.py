#!/usr/bin/env python3
"""Checks the figures the paper-task simulations reach (see test_paper_simulation.sh) and
prints each next to its bound. Usage: check_paper_simulation.py WORK_DIR"""
import json
import os
import sys

work = sys.argv[1]
failures = []
checked = 0


def load(*parts):
    with open(os.path.join(work, *parts)) as f:
        return json.load(f)


def check(name, ok, figure):
    global checked
    checked += 1
    print(f"{'ok  ' if ok else 'FAIL'} {name}: {figure}")
    if not ok:
        failures.append(name)


paper, reserve, conventional, uncompensated = (
    load("sim", n, "simulation.json") for n in ("paper", "reserve", "conventional", "paper_no_compensator"))
preview = load("sim", "paper_preview", "simulation.json")
DEVICE_TORQUE_LIMIT = 23.6  # examples/paper_device.toml, [sim] accel_saturation

for name, sim in (("paper", paper), ("reserve", reserve), ("conventional", conventional)):
    check(f"{name} plays to DONE", sim["final_state"] == "DONE", sim["final_state"])

# With a 1 mm tracking reserve the realized path stays within the allowance, the control
# input within its bound.
ratio = reserve["path_deviation_peak_m"] / reserve["allowance_m"]
check("reserve: realized deviation within rho", ratio < 1.0, f"{ratio:.3f} of rho")
peak_volts = max(j["peak_volts"] for j in reserve["joints"])
check("reserve: control input within 5 V", peak_volts < 5.0 and
      all(j["saturated_time_s"] == 0 for j in reserve["joints"]), f"peak {peak_volts:.3f} V")

# Without the reserve the plan uses all of rho, and the servo's contour error at the corners
# takes the realized path past it: by the figure the simulation reaches, 1.10 rho.
ratio = paper["path_deviation_peak_m"] / paper["allowance_m"]
check("paper: realized deviation is the planned rho plus the servo's corner error",
      1.0 < ratio < 1.2, f"{ratio:.3f} of rho (contour error peak {1e3 * paper['contour_error_peak_m']:.3f} mm)")
check("paper: realized joint accelerations within the limits",
      all(j["peak_acceleration_rad_s2"] <= j["accel_limit_rad_s2"] for j in paper["joints"]),
      " / ".join(f"{j['peak_acceleration_rad_s2']:.2f}" for j in paper["joints"]) + " rad/s^2")

# The conventional plan drives every joint into the torque limit at the corners and
# overshoots the assigned velocity.
peaks = [j["peak_acceleration_rad_s2"] for j in conventional["joints"]]
check("conventional: every joint saturates its acceleration",
      all(p > 0.99 * DEVICE_TORQUE_LIMIT for p in peaks),
      " / ".join(f"{p:.2f}" for p in peaks) + f" rad/s^2 against a torque limit of {DEVICE_TORQUE_LIMIT}")
speed = conventional["peak_speed_m_s"] / conventional["assigned_velocity_m_s"]
check("conventional: speed overshoots v_a", speed > 1.2, f"{speed:.3f} v_a")
ratio = conventional["path_deviation_peak_m"] / conventional["allowance_m"]
check("conventional: realized path leaves the allowance", ratio > 1.0, f"{ratio:.3f} of rho")

# The compensator reduces the tracking error.
with_c, without_c = paper["cartesian_error_rms_m"], uncompensated["cartesian_error_rms_m"]
check("compensator reduces |y - r|", with_c < 0.85 * without_c,
      f"RMS {1e3 * with_c:.2f} mm with, {1e3 * without_c:.2f} mm without")
with_c, without_c = paper["contour_error_rms_m"], uncompensated["contour_error_rms_m"]
check("compensator reduces the contour error", with_c < 0.6 * without_c,
      f"RMS {1e3 * with_c:.3f} mm with, {1e3 * without_c:.3f} mm without")

# Beyond the paper: the preview inverse removes the lag, and the realized path stays within
# rho without a reserve.
check("preview inverse: |y - r| far below eq. (15)'s",
      preview["cartesian_error_rms_m"] < 0.05 * paper["cartesian_error_rms_m"],
      f"RMS {1e3 * preview['cartesian_error_rms_m']:.3f} mm, eq. (15) {1e3 * paper['cartesian_error_rms_m']:.2f} mm")
ratio = preview["path_deviation_peak_m"] / preview["allowance_m"]
check("preview inverse: realized deviation within rho", ratio < 1.0, f"{ratio:.3f} of rho")

print(f"{checked - len(failures)} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
