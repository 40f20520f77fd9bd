#!/usr/bin/env python3
"""Prints the demo's two tables as Markdown: the proposed method against the conventional one
on the paper's task, and rig's figures beside the ones the paper reports, each difference
explained. Reads the reports that rig-plan and rig-simulate wrote under OUT (tools/demo.sh).

usage: demo_report.py OUT
"""
import json
import os
import sys

# Munasinghe et al. 2003, section 4.
PAPER = {
    "radii_mm": (3.74, 3.69),
    "v_t_max": (0.205, 0.180),
    "error_rms_mm": 1.7,
    "error_peak_mm": 2.9,
}


def load(out, *parts):
    path = os.path.join(out, *parts)
    with open(path) as f:
        return json.load(f)


def ratio_list(values):
    return " / ".join(f"{v:.3f}" for v in values)


def row(cells):
    return "| " + " | ".join(cells) + " |"


def comparison(out):
    plans = {name: load(out, "plan", name, "report.json") for name in ("paper", "conventional", "reference_only")}
    sims = {name: load(out, "sim", name, "simulation.json")
            for name in ("paper", "conventional", "paper_no_compensator", "reference_only", "paper_preview")}
    columns = [("proposed", "paper", "paper"), ("conventional", "conventional", "conventional"),
               ("proposed, no compensator", "paper", "paper_no_compensator"),
               ("proposed without the servo model", "reference_only", "reference_only"),
               ("proposed, preview-inverse compensator", "paper", "paper_preview")]
    lines = ["## Proposed against conventional, paper task (rho 4 mm, v_a 0.4 m/s, 11.8 rad/s^2)", "",
             row(["figure"] + [c[0] for c in columns]), row(["---"] * (len(columns) + 1))]

    def add(label, fn):
        lines.append(row([label] + [fn(plans[p], sims[s]) for _, p, s in columns]))

    limits = plans["paper"]["task"]["joint_acceleration"]
    add("duration [s]", lambda p, s: f"{p['duration']:.3f}")
    add("planned peak \\|qdd_j\\| / limit", lambda p, s: ratio_list(
        a / l for a, l in zip(p["measured"]["peak_joint_acceleration"], limits)))
    add("realized peak \\|qdd_j\\| / limit", lambda p, s: ratio_list(
        j["peak_acceleration_rad_s2"] / j["accel_limit_rad_s2"] for j in s["joints"]))
    add("planned peak speed / v_a", lambda p, s: f"{p['measured']['speed_ratio']:.3f}")
    add("realized peak speed / v_a", lambda p, s: f"{s['peak_speed_m_s'] / s['assigned_velocity_m_s']:.3f}")
    add("planned largest deviation / rho", lambda p, s: f"{p['measured']['deviation_ratio']:.3f}")
    add("predicted largest deviation / rho ([servo])", lambda p, s: (
        f"{p['servo']['predicted_deviation_ratio']:.3f}" if p.get("servo") else "-"))
    add("realized largest deviation / rho", lambda p, s: f"{s['path_deviation_peak_m'] / s['allowance_m']:.3f}")
    add("peak \\|w\\| per joint [V] (bound 5 V)", lambda p, s: " / ".join(
        f"{j['peak_volts']:.2f}" for j in s["joints"]))
    add("time at the 5 V bound [ms]", lambda p, s: f"{1e3 * sum(j['saturated_time_s'] for j in s['joints']):.0f}")
    add("tracking \\|y - r\\| RMS / peak [mm]", lambda p, s: f"{1e3 * s['cartesian_error_rms_m']:.2f} / {1e3 * s['cartesian_error_peak_m']:.2f}")
    add("contour error RMS / peak [mm]", lambda p, s: f"{1e3 * s['contour_error_rms_m']:.2f} / {1e3 * s['contour_error_peak_m']:.2f}")
    add("final state", lambda p, s: s["final_state"])
    return lines


def reproduction(out):
    tube = load(out, "plan", "paper", "report.json")
    reported = load(out, "plan", "reported_radii", "report.json")
    sim = load(out, "sim", "paper", "simulation.json")
    sim_reported = load(out, "sim", "reported_radii", "simulation.json")
    lines = ["", "## Beside the paper's reported figures", "",
             row(["figure", "paper", "rig, paper's radii option", "rig, default (tube) rule", "why they differ"]),
             row(["---"] * 5)]
    radii = lambda r: " / ".join(f"{1e3 * c['radius']:.2f}" for c in r["corners"])
    speeds = lambda r: " / ".join(f"{c['v_t_max']:.3f}" for c in r["corners"])
    lines.append(row(["corner radii [mm]", " / ".join(f"{x:.2f}" for x in PAPER["radii_mm"]),
                      radii(reported), radii(tube),
                      "the paper's radii are the tangent arcs of a 2 mm tube (rho/(2(1-sin(beta/2)))); "
                      "rig's default uses the 4 mm tube (rho/(1-sin(beta/2))) less what the servo's "
                      "contour error needs at each corner ([servo], docs/planner.md)"]))
    lines.append(row(["v_t^max [m/s]", " / ".join(f"{x:.3f}" for x in PAPER["v_t_max"]),
                      speeds(reported), speeds(tube),
                      "(9) depends on the arm's Jacobian; the paper gives no link lengths, rig uses "
                      "its documented default geometry (docs/planner.md)"]))
    j3 = sim["joints"][2]
    highest = max(range(3), key=lambda j: sim["joints"][j]["peak_volts"]) + 1
    scale_5v = 5.0 / j3["peak_velocity_command_rad_s"]
    lines.append(row(["joint 3 reaches +-5 V at 11.8 rad/s^2", "yes (just)",
                      f"peak {sim_reported['joints'][2]['peak_volts']:.2f} V",
                      f"peak {j3['peak_volts']:.2f} V; joint {highest} has the highest |w|",
                      f"the paper gives no volts per rad/s; the device file assumes 2.5; joint 3's peak "
                      f"w is {j3['peak_velocity_command_rad_s']:.3f} rad/s, so it would just reach 5 V "
                      f"at {scale_5v:.2f} V per rad/s"]))
    lines.append(row(["realized error RMS / peak [mm]",
                      f"{PAPER['error_rms_mm']} / {PAPER['error_peak_mm']}",
                      f"{1e3 * sim_reported['contour_error_rms_m']:.2f} / {1e3 * sim_reported['contour_error_peak_m']:.2f} (contour); "
                      f"{1e3 * sim_reported['cartesian_error_rms_m']:.1f} / {1e3 * sim_reported['cartesian_error_peak_m']:.1f} (\\|y - r\\|)",
                      f"{1e3 * sim['contour_error_rms_m']:.2f} / {1e3 * sim['contour_error_peak_m']:.2f} (contour); "
                      f"{1e3 * sim['cartesian_error_rms_m']:.1f} / {1e3 * sim['cartesian_error_peak_m']:.1f} (\\|y - r\\|)",
                      "the paper measured a real arm and does not say how; with mu = -60 the servo lags r by "
                      "2/60 s, i.e. 13 mm at 0.4 m/s, so the paper's figure cannot be \\|y(t) - r(t)\\|; rig "
                      "reports both that and the contour error (distance to the planned path)"]))
    return lines


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    print("\n".join(comparison(sys.argv[1]) + reproduction(sys.argv[1])))


if __name__ == "__main__":
    main()
