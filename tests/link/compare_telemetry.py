#!/usr/bin/env python3
"""Compares the telemetry rig-link recorded with rig-simulate's run of the same plan on the
same device, tick by tick from the first RUNNING tick of each, over the ticks both have before
either leaves RUNNING (or until --through, a state both must reach).

    compare_telemetry.py SIMULATION_CSV TELEMETRY_CSV --joints N [--command-bound B]
                         [--until STATE]

The link's records are placed by their tick numbers: a record the device's ring dropped (a
host too busy to read the line in time; rig-link counts them as ticks missing) is a tick not
compared, not a shift of every later one. At least --min-share of the link run's ticks must
be compared, and the record before the first RUNNING one and the one before the first in the
final state must be there (else where RUNNING began or ended is not known).

Prints the ticks compared and, for r, u and the command sent (volts), the largest |difference|
and where. Exits 1 unless r and u are bit-identical and the command within --command-bound,
over runs of the same length (to DONE; to another state, the link's run is a prefix of the
simulation's); or if there is nothing to compare."""
import argparse
import csv
import sys


def rows_from_running(path, stop_states):
    """The rows from the first RUNNING one to the first in stop_states, and that one's
    index from the first RUNNING (None if the file has none)."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    first = next((i for i, r in enumerate(rows) if r["state"] == "RUNNING"), None)
    if first is None:
        sys.exit(f"{path}: no RUNNING row")
    out = []
    for r in rows[first:]:
        if r["state"] in stop_states:
            return out, rows, first
        out.append(r)
    return out, rows, first


def link_rows_by_tick(path, stop_states):
    """The link's rows from the first RUNNING one, keyed by ticks since it, and the tick of
    the first row in stop_states (None if there is none)."""
    out, rows, first = rows_from_running(path, stop_states)
    start = int(rows[first]["tick"])
    if first > 0 and int(rows[first - 1]["tick"]) != start - 1:
        sys.exit(f"{path}: records missing just before the first RUNNING one (tick {start}): "
                 "where RUNNING began is not known")
    by_tick = {int(r["tick"]) - start: r for r in out}
    end = len(out)
    if first + end < len(rows):
        end_tick = int(rows[first + end]["tick"]) - start
        last = int(out[-1]["tick"]) - start if out else -1
        if last != end_tick - 1:
            sys.exit(f"{path}: records missing just before the first {rows[first + end]['state']} "
                     f"one (tick {end_tick + start}): where RUNNING ended is not known")
        return by_tick, end_tick
    return by_tick, None


def main():
    p = argparse.ArgumentParser()
    p.add_argument("simulation")
    p.add_argument("telemetry")
    p.add_argument("--joints", type=int, required=True)
    p.add_argument("--command-bound", type=float, default=0.0)
    p.add_argument("--min-share", type=float, default=0.5,
                   help="the share of the link run's ticks that must be compared")
    p.add_argument("--until", default="DONE",
                   help="compare up to the first row in this state (or any other than RUNNING with 'RUNNING')")
    a = p.parse_args()
    stops = {"DONE", "STOPPED", "FAULT", "STOPPING", "HOLDING"} if a.until == "RUNNING" else {a.until}
    sim = rows_from_running(a.simulation, stops)[0]
    tel, tel_end = link_rows_by_tick(a.telemetry, stops)
    ticks = sorted(k for k in tel if k < len(sim))
    n = len(ticks)
    if n == 0:
        sys.exit("nothing to compare")
    failed = False
    for sim_name, tel_name, bound in (("r", "r", 0.0), ("u", "u", 0.0),
                                      ("volts", "cmd", a.command_bound)):
        worst, where = 0.0, None
        for k in ticks:
            for j in range(1, a.joints + 1):
                d = abs(float(sim[k][f"{sim_name}{j}"]) - float(tel[k][f"{tel_name}{j}"]))
                if d > worst:
                    worst, where = d, (k, j)
        failed |= worst > bound
        at = f" at tick {where[0]} after the start, joint {where[1]}" if where else ""
        print(f"{sim_name}: max |difference| {worst:.6g}{at} (bound {bound:.6g})")
    link_length = tel_end if tel_end is not None else max(tel) + 1
    print(f"compared {n} ticks from the first RUNNING one to {a.until} "
          f"(simulation {len(sim)}, link {link_length}, {link_length - len(tel)} of its "
          "records missing)")
    # To DONE both runs must be the same length; to another state (one only the link's run
    # went through, a hold) the link's run up to it is a prefix of the simulation's.
    if link_length > len(sim) or (a.until == "DONE" and len(sim) != link_length):
        print("the two runs differ in length")
        return 1
    if n < a.min_share * link_length:
        print(f"too few ticks to compare: {n} of {link_length} (--min-share {a.min_share})")
        return 1
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
