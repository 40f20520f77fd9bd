#!/usr/bin/env python3
"""Draws the paper's figures (Fig. 6 to 9) and the planned speed profile from the outputs of
rig-plan and rig-simulate. Every figure is a PNG of FIGURE_SIZE pixels; docs/simulation.md
says how to read each.

usage: plot_figures.py --task TASK.toml --proposed-plan DIR --conventional-plan DIR
                       --proposed-sim DIR --conventional-sim DIR --out DIR
"""
import argparse
import csv
import json
import os
import sys
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DPI = 100
FIGURE_SIZE = (1200, 800)  # pixels
JOINTS = 3


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"plot_figures: {path}: no rows")
    columns = {}
    for key in rows[0]:
        values = [row[key] for row in rows]
        try:
            columns[key] = [float(v) for v in values]
        except ValueError:
            columns[key] = values
    return columns


def read_json(path):
    with open(path) as f:
        return json.load(f)


def new_figure(rows, cols, title):
    fig, axes = plt.subplots(rows, cols, figsize=(FIGURE_SIZE[0] / DPI, FIGURE_SIZE[1] / DPI),
                             dpi=DPI, squeeze=False)
    fig.suptitle(title)
    return fig, axes


def save(fig, out, name, rect=(0, 0, 1, 1)):
    """rect: the part of the figure the axes may fill (room left for a figure legend)."""
    path = os.path.join(out, name)
    fig.tight_layout(rect=rect)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    print(f"plot_figures: wrote {path}")


def running(sim):
    """Indices of the ticks from the first RUNNING tick on."""
    states = sim["state"]
    first = next((k for k, s in enumerate(states) if s == "RUNNING"), 0)
    return range(first, len(states)), sim["t"][first]


def second_difference(values, period):
    return [(values[k + 1] - 2 * values[k] + values[k - 1]) / period**2
            for k in range(1, len(values) - 1)]


def fig6_control_input(sim, summary, out):
    fig, axes = new_figure(JOINTS, 1, "Fig. 6: control input w(t) of each joint, proposed "
                           "method (velocity mode, compensator on)")
    ticks, t0 = running(sim)
    t = [sim["t"][k] - t0 for k in ticks]
    for j in range(JOINTS):
        ax = axes[j][0]
        volts = [sim[f"volts{j + 1}"][k] for k in ticks]
        bound = summary["joints"][j]["volts_bound"]
        ax.plot(t, volts, label=f"w{j + 1} (DAC voltage)")
        ax.axhline(bound, color="red", linestyle="--", label=f"±{bound:g} V bound")
        ax.axhline(-bound, color="red", linestyle="--")
        ax.set_ylabel("control input [V]")
        ax.set_title(f"joint {j + 1}: peak |w| {summary['joints'][j]['peak_volts']:.2f} V")
        ax.legend(loc="upper right")
        ax.grid(True)
    axes[-1][0].set_xlabel("time [s]")
    save(fig, out, "fig6_control_input.png")


def corner_frame(a, b, c):
    """An orthonormal basis of the plane of corner abc, origin at the vertex b."""
    def sub(p, q):
        return [p[i] - q[i] for i in range(3)]

    def unit(v):
        n = sum(x * x for x in v) ** 0.5
        return [x / n for x in v]

    def dot(p, q):
        return sum(p[i] * q[i] for i in range(3))

    u = unit(sub(a, b))
    w = sub(c, b)
    v = unit([w[i] - dot(w, u) * u[i] for i in range(3)])
    return lambda p: (1e3 * dot(sub(p, b), u), 1e3 * dot(sub(p, b), v))


def corner_zoom(ax, task, index, curves):
    path = task["waypoints"]
    a, b, c = path[index], path[index + 1], path[index + 2]
    to_plane = corner_frame(a, b, c)
    reach = 25.0  # mm around the vertex
    for label, xs, ys, zs, style in curves:
        points = [to_plane((x, y, z)) for x, y, z in zip(xs, ys, zs)]
        near = [p for p in points if abs(p[0]) < reach and abs(p[1]) < reach]
        ax.plot([p[0] for p in near], [p[1] for p in near], style, label=label)
    for end in (a, c):
        pa, pb = to_plane(end), (0.0, 0.0)
        ax.plot([pa[0], pb[0]], [pa[1], pb[1]], "k-", linewidth=1.0)
    rho = 1e3 * task["allowance"]
    ax.set_xlim(-0.3 * reach, reach)
    ax.set_ylim(-0.3 * reach, reach)
    ax.set_aspect("equal")
    ax.set_title(f"corner {index + 1}, in its plane (allowance {rho:g} mm)")
    ax.set_xlabel("along the incoming line [mm]")
    ax.set_ylabel("[mm]")
    ax.grid(True)


def fig7_locus(task, sims, proposed_plan, out):
    fig = plt.figure(figsize=(FIGURE_SIZE[0] / DPI, FIGURE_SIZE[1] / DPI), dpi=DPI)
    fig.suptitle("Fig. 7: end-effector locus, conventional beside proposed (simulation); "
                 "right: the corners close up")
    path = task["waypoints"]
    for i, (label, sim) in enumerate(sims):
        ax = fig.add_subplot(2, 2, 2 * i + 1, projection="3d")
        ticks, _ = running(sim)
        ax.plot([p[0] for p in path], [p[1] for p in path], [p[2] for p in path], "k--",
                label="objective path o(t)")
        ax.plot([sim["x"][k] for k in ticks], [sim["y"][k] for k in ticks],
                [sim["z"][k] for k in ticks], label="realized y(t)")
        ax.set_title(label)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.legend(loc="upper left", fontsize="small")
    curves = [("proposed, planned r(t)", proposed_plan["x"], proposed_plan["y"], proposed_plan["z"], "g--")]
    for label, sim in sims:
        curves.append((f"{label}, realized y(t)", sim["x"], sim["y"], sim["z"], "-"))
    for index in range(min(2, len(path) - 2)):
        ax = fig.add_subplot(2, 2, 2 * index + 2)
        corner_zoom(ax, task, index, curves)
        if index == 0:
            ax.legend(loc="lower right", fontsize="small")
    save(fig, out, "fig7_locus.png")


def fig8_xyz_error(sim, summary, allowance, out):
    fig, axes = new_figure(4, 1, "Fig. 8: end-effector position and error, proposed method")
    ticks, t0 = running(sim)
    t = [sim["t"][k] - t0 for k in ticks]
    for i, axis in enumerate("xyz"):
        ax = axes[i][0]
        ax.plot(t, [sim[f"{axis}_r"][k] for k in ticks], "--", label=f"planned r(t)")
        ax.plot(t, [sim[axis][k] for k in ticks], label=f"realized y(t)")
        ax.set_ylabel(f"{axis} [m]")
        # Beside the axes, not on them: every panel's legend is outside, so the four stay
        # aligned and no legend covers the data.
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize="small")
        ax.grid(True)
    ax = axes[3][0]
    ax.plot(t, [1e3 * sim["cartesian_error"][k] for k in ticks],
            label=f"|y - r| (RMS {1e3 * summary['cartesian_error_rms_m']:.2f} mm)")
    ax.plot(t, [1e3 * sim["contour_error"][k] for k in ticks],
            label=f"contour error (RMS {1e3 * summary['contour_error_rms_m']:.2f} mm)")
    ax.plot(t, [1e3 * sim["path_deviation"][k] for k in ticks],
            label=f"deviation from o(t) (peak {1e3 * summary['path_deviation_peak_m']:.2f} mm)")
    ax.axhline(1e3 * allowance, color="red", linestyle="--", label="allowance ρ")
    ax.set_ylabel("error [mm]")
    ax.set_xlabel("time [s]")
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize="small")
    ax.grid(True)
    save(fig, out, "fig8_xyz_error.png")


def fig9_accel_speed(task, sims, out):
    fig, axes = new_figure(JOINTS + 1, 2, "Fig. 9: realized joint accelerations and "
                           "end-effector speed, conventional beside proposed (simulation)")
    for col, (label, sim) in enumerate(sims):
        ticks, t0 = running(sim)
        period = sim["t"][1] - sim["t"][0]
        t = [sim["t"][k] - t0 for k in ticks]
        for j in range(JOINTS):
            ax = axes[j][col]
            q = [sim[f"y{j + 1}"][k] for k in ticks]
            ax.plot(t[1:-1], second_difference(q, period), color="tab:blue")
            limit = task["accel_limit"][j]
            ax.axhline(limit, color="red", linestyle="--")
            ax.axhline(-limit, color="red", linestyle="--")
            ax.set_ylabel("θ̈ [rad/s²]")
            ax.set_title(f"{label}: joint {j + 1} (limit ±{limit:g} rad/s²)")
            ax.grid(True)
        ax = axes[JOINTS][col]
        ax.plot(t, [sim["speed"][k] for k in ticks], color="tab:green")
        ax.axhline(task["assigned_velocity"], color="red", linestyle=":")
        ax.set_ylabel("speed [m/s]")
        ax.set_xlabel("time [s]")
        ax.set_title(f"{label}: end-effector speed (v_a {task['assigned_velocity']:g} m/s)")
        ax.grid(True)
    # One legend for all panels, above them: on the panels it would cover the peaks.
    handles = [plt.Line2D([], [], color="tab:blue", label="realized joint acceleration θ̈"),
               plt.Line2D([], [], color="red", linestyle="--", label="joint acceleration limit"),
               plt.Line2D([], [], color="tab:green", label="realized end-effector speed"),
               plt.Line2D([], [], color="red", linestyle=":", label="assigned velocity v_a")]
    fig.legend(handles=handles, loc="upper center", ncol=4, bbox_to_anchor=(0.5, 0.955),
               frameon=False)
    save(fig, out, "fig9_accel_speed.png", rect=(0, 0, 1, 0.93))


def speed_profile(plan, report, task, out):
    fig, axes = new_figure(1, 1, "Planned speed along the path, proposed method "
                           "(MJAS / AVS / MJDS segments and corners marked)")
    ax = axes[0][0]
    s = [1e3 * x for x in plan["s"]]
    ax.plot(s, plan["speed"], color="black", label="planned speed")
    colours = {"mjas": "tab:green", "avs": "tab:blue", "mjds": "tab:orange", "arc": "tab:red"}
    names = {"mjas": "MJAS", "avs": "AVS", "mjds": "MJDS", "arc": "corner arc"}
    shown = set()
    at = 0.0
    for i, line in enumerate(report["lines"]):
        for part in ("mjas", "avs", "held", "mjds"):
            length = 1e3 * line[part]["length"]
            if length > 0 and part in colours:
                ax.axvspan(at, at + length, color=colours[part], alpha=0.15,
                           label=None if part in shown else names[part])
                shown.add(part)
            at += length
        if i < len(report["corners"]):
            corner = report["corners"][i]
            length = 1e3 * corner["arc_length"]
            ax.axvspan(at, at + length, color=colours["arc"], alpha=0.3,
                       label=None if "arc" in shown else names["arc"])
            shown.add("arc")
            ax.annotate(f"corner {i + 1}\nr {1e3 * corner['radius']:.2f} mm\n"
                        f"v_t^max {corner['v_t_max']:.3f} m/s",
                        (at + length / 2, corner["speed"]), textcoords="offset points",
                        xytext=(0, -45), ha="center")
            at += length
    ax.axhline(task["assigned_velocity"], color="red", linestyle="--", label="assigned velocity v_a")
    ax.set_xlabel("arc length along the planned path [mm]")
    ax.set_ylabel("speed [m/s]")
    ax.legend(loc="upper right")
    ax.grid(True)
    save(fig, out, "speed_profile.png")


def read_task(path):
    with open(path, "rb") as f:
        t = tomllib.load(f)
    p = t["path"]
    return {
        "waypoints": [p["start"], *p.get("corners", []), p["end"]],
        "accel_limit": t["limits"]["joint_acceleration"],
        "assigned_velocity": t["motion"]["assigned_velocity"],
        "allowance": t["motion"]["allowance"],
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for name in ("task", "proposed-plan", "conventional-plan", "proposed-sim",
                 "conventional-sim", "out"):
        parser.add_argument(f"--{name}", required=True)
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    task = read_task(args.task)
    proposed_plan = read_csv(os.path.join(args.proposed_plan, "plan.csv"))
    proposed_report = read_json(os.path.join(args.proposed_plan, "report.json"))
    proposed = read_csv(os.path.join(args.proposed_sim, "simulation.csv"))
    proposed_summary = read_json(os.path.join(args.proposed_sim, "simulation.json"))
    conventional = read_csv(os.path.join(args.conventional_sim, "simulation.csv"))
    sims = [("conventional", conventional), ("proposed", proposed)]
    fig6_control_input(proposed, proposed_summary, args.out)
    fig7_locus(task, sims, proposed_plan, args.out)
    fig8_xyz_error(proposed, proposed_summary, task["allowance"], args.out)
    fig9_accel_speed(task, sims, args.out)
    speed_profile(proposed_plan, proposed_report, task, args.out)


if __name__ == "__main__":
    main()
