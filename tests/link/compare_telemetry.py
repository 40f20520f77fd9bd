#!/usr/bin/env python3
"""Compares the telemetry rig-link recorded with rig-simulate's run of the same plan on the
same device, tick by tick from the first RUNNING tick of each, over the ticks both have before
either leaves RUNNING (or until --through, a state both must reach).

    compare_telemetry.py SIMULATION_CSV TELEMETRY_CSV --joints N [--command-bound B]
                         [--until STATE]

Prints the ticks compared and, for r, u and the command sent (volts), the largest |difference|
and where. Exits 1 unless r and u are bit-identical and the command within --command-bound,
over runs of the same length (to DONE; to another state, the link's run is a prefix of the
simulation's); or if there is nothing to compare."""
import argparse
import csv
import sys


def rows_from_running(path, stop_states):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    first = next((i for i, r in enumerate(rows) if r["state"] == "RUNNING"), None)
    if first is None:
        sys.exit(f"{path}: no RUNNING row")
    out = []
    for r in rows[first:]:
        if r["state"] in stop_states:
            break
        out.append(r)
    return out


def main():
    p = argparse.ArgumentParser()
    p.add_argument("simulation")
    p.add_argument("telemetry")
    p.add_argument("--joints", type=int, required=True)
    p.add_argument("--command-bound", type=float, default=0.0)
    p.add_argument("--until", default="DONE",
                   help="compare up to the first row in this state (or any other than RUNNING with 'RUNNING')")
    a = p.parse_args()
    stops = {"DONE", "STOPPED", "FAULT", "STOPPING", "HOLDING"} if a.until == "RUNNING" else {a.until}
    sim = rows_from_running(a.simulation, stops)
    tel = rows_from_running(a.telemetry, stops)
    n = min(len(sim), len(tel))
    if n == 0:
        sys.exit("nothing to compare")
    failed = False
    for sim_name, tel_name, bound in (("r", "r", 0.0), ("u", "u", 0.0),
                                      ("volts", "cmd", a.command_bound)):
        worst, where = 0.0, None
        for k in range(n):
            for j in range(1, a.joints + 1):
                d = abs(float(sim[k][f"{sim_name}{j}"]) - float(tel[k][f"{tel_name}{j}"]))
                if d > worst:
                    worst, where = d, (k, j)
        failed |= worst > bound
        at = f" at tick {where[0]} after the start, joint {where[1]}" if where else ""
        print(f"{sim_name}: max |difference| {worst:.6g}{at} (bound {bound:.6g})")
    print(f"compared {n} ticks from the first RUNNING one to {a.until} "
          f"(simulation {len(sim)}, link {len(tel)})")
    # To DONE both runs must be the same length; to another state (one only the link's run
    # went through, a hold) the link's run up to it is a prefix of the simulation's.
    if len(tel) > len(sim) or (a.until == "DONE" and len(sim) != len(tel)):
        print("the two runs differ in length")
        return 1
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
