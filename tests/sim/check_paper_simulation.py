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


paper, reserve, conventional, uncompensated, reference_only, position = (
    load("sim", n, "simulation.json") for n in ("paper", "reserve", "conventional", "paper_no_compensator",
                                                "reference_only", "paper_position"))
preview = load("sim", "paper_preview", "simulation.json")
paper_plan, reserve_plan = (load("plan", n, "report.json") for n in ("paper", "reserve"))
DEVICE_TORQUE_LIMIT = 23.6  # examples/paper_device.toml, [sim] accel_saturation
RESERVE = 0.001             # test_paper_simulation.sh: tracking_reserve of reserve.toml, m

for name, sim in (("paper", paper), ("reserve", reserve), ("conventional", conventional),
                  ("reference only", reference_only), ("paper, position mode", position)):
    check(f"{name} plays to DONE", sim["final_state"] == "DONE", sim["final_state"])


def deviation(sim):
    return sim["path_deviation_peak_m"] / sim["allowance_m"]


# The allowance is a promise about the tool. The planner narrows the corners until the motion
# its servo model ([servo]: the closed loop mu1 mu2/((s - mu1)(s - mu2)) of eq. 15) predicts,
# between the samples too, is within 0.998 rho. The simulation measures the realized path at
# the ticks only, so it lands a little below the prediction (up to half a period's travel
# across a corner's apex, about 0.017 rho at 0.16 m/s): 0.990 rho, against 0.996 predicted.
predicted = paper_plan["servo"]["predicted_deviation_ratio"]
ratio = deviation(paper)
check("paper: realized deviation within rho, and using it", 0.98 <= ratio <= 1.0,
      f"{ratio:.4f} of rho (predicted {predicted:.4f}, contour error peak "
      f"{1e3 * paper['contour_error_peak_m']:.3f} mm)")
check("paper: the servo model's prediction bounds the realized deviation",
      ratio <= predicted + 5e-4, f"{ratio:.4f} against {predicted:.4f} of rho")
ratio = deviation(position)
check("paper, position mode (CiA 402 drives): realized deviation within rho", 0.98 <= ratio <= 1.0,
      f"{ratio:.4f} of rho")
peak_volts = max(j["peak_volts"] for j in paper["joints"])
check("paper: control input within 5 V", peak_volts < 5.0 and
      all(j["saturated_time_s"] == 0 for j in paper["joints"]), f"peak {peak_volts:.3f} V")

# A tracking reserve is kept beyond what the model predicts: within rho - 1 mm = 0.75 rho.
bound = 1.0 - RESERVE / reserve["allowance_m"]
ratio = deviation(reserve)
check("reserve: realized deviation within rho - reserve", bound - 0.02 <= ratio <= bound,
      f"{ratio:.4f} of rho (bound {bound:.2f}, predicted "
      f"{reserve_plan['servo']['predicted_deviation_ratio']:.4f})")

# Without [servo] only the plan is within rho (0.991); the servo's contour error at the
# corners then takes the tool past it (1.107). This is what the servo model is for.
ratio = deviation(reference_only)
check("reference only (no [servo]): the servo's corner error takes the tool past rho",
      ratio > 1.0, f"{ratio:.4f} of rho")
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

# Beyond the paper: the preview inverse removes the lag (and with it the contour error the
# plan's corners were narrowed for): the realized path stays well within rho.
check("preview inverse: |y - r| far below eq. (15)'s",
      preview["cartesian_error_rms_m"] < 0.05 * paper["cartesian_error_rms_m"],
      f"RMS {1e3 * preview['cartesian_error_rms_m']:.3f} mm, eq. (15) {1e3 * paper['cartesian_error_rms_m']:.2f} mm")
ratio = preview["path_deviation_peak_m"] / preview["allowance_m"]
check("preview inverse: realized deviation within rho", ratio < 1.0, f"{ratio:.3f} of rho")

print(f"{checked - len(failures)} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
