#!/usr/bin/env python3
"""Comedi integration tests of the DAQ back-end (ctest label `comedi`, docs/dac.md).

Runs inside tools/vm/run.sh: the VM's kernel (Debian's stock one) has comedi.ko and
comedi_test.ko, loaded by its init with comedi_num_legacy_minors=4 and noauto=1. This script
attaches comedi_test to /dev/comedi0 (the card rig-play drives: AO 0..2 are the amplifiers'
inputs) and to /dev/comedi1 (the position sensors' card), then runs every scenario in this one
VM. comedi_test loops each AO channel back to the AI channel of the same number:

  rig-play --hal comedi --AO0..2--> /dev/comedi0 --AI0..2--> loopback_plant (eq. 4, rig_plant)
  rig-play <--AI0..2-- /dev/comedi1 <--AO0..2-- loopback_plant (theta as 3 V/rad)

The plant and rig-play take turns through POSIX semaphores ([comedi] lockstep): under qemu TCG
time means nothing, so the checks are on values, never on latencies. comedi_test passes raw
values through whatever the range, so both sides use range 0 (+/-10 V).
"""
import argparse
import csv
import os
import re
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "../can"))
from vcan_test import Checks, report_progress  # noqa: E402  (one way of counting checks)

JOINTS = 3
KP, VOLTS_PER_RAD_S = 23.0, 2.5  # examples/paper_device.toml's
AI_VOLTS_PER_RAD = 3.0
LSB = 20.0 / 65535          # +/-10 V over 16 bits (comedi_test's maxdata 0xffff)
PRESET = 1.25               # V put on every AO channel before a refusal: it must stay there
# The plant's amplifiers have input offsets, which the device file's output_offset_volts trims
# away: so a joint at rest still gets a few mV, and 0 V after the end is the HAL's doing.
AMPLIFIER_OFFSET = (0.012, -0.02, 0.008)
PAUSE_AT = 600              # the plant's step at which a signal or a pulled card lands

# The paper's servo, from examples/paper_device.toml up to its [sim] table; then these, with
# ideal converters in [sim] and no torque limit (the loopback plant has none) so that
# rig-simulate is the reference.
DEVICE_TAIL = """
[sim]
dac_bits = 0
encoder_counts_per_rev = 0

[comedi]
device = "{device}"
ao_channels = {ao_channels}
ao_range = 0
sign = [1, 1, 1]
output_offset_volts = [{trim}]
feedback = "{feedback}"
feedback_device = "/dev/comedi1"
ai_channels = [0, 1, 2]
ai_range = 0
ai_volts_per_rad = [{avr}, {avr}, {avr}]
counts_per_rad = [10000.0, 10000.0, 10000.0]
position_at_open = [0.0, 0.6, 1.2]
lockstep = true
lockstep_name = "rig-comedi-test"
lockstep_timeout_ms = 10000
"""


class Bench:
    def __init__(self, args):
        self.args = args
        b = args.build
        self.rig_play = os.path.join(b, "host/apps/rig-play")
        self.rig_plan = os.path.join(b, "host/planner/rig-plan")
        self.rig_simulate = os.path.join(b, "host/simulation/rig-simulate")
        self.rig_fixture = os.path.join(b, "host/apps/rig-fixture")
        self.plant = os.path.join(b, "tests/comedi/loopback_plant")
        self.probe = os.path.join(b, "tests/comedi/comedi_probe")
        self.bench = os.path.join(b, "tests/comedi/bench_comedi_hal")

    def device_file(self, d, name="device.toml", volts_limit=5.0, **over):
        paper = open(self.args.paper_device).read()
        paper = paper[:paper.index("[sim]")]
        paper = re.sub(r"(?m)^volts_limit = .*$", f"volts_limit = {volts_limit}", paper)
        values = dict(avr=AI_VOLTS_PER_RAD, device="/dev/comedi0", ao_channels="[0, 1, 2]",
                      feedback="analog", trim=", ".join(repr(-o) for o in AMPLIFIER_OFFSET))
        values.update(over)
        path = os.path.join(d, name)
        open(path, "w").write(paper + DEVICE_TAIL.format(**values))
        return path

    def read_ai(self, device="/dev/comedi0"):
        out = subprocess.run([self.probe, "read", device], capture_output=True, text=True,
                             check=True).stdout
        return [float(v) for v in re.findall(r"ai\d+=(\S+)", out)]

    def preset(self, volts, device="/dev/comedi0"):
        subprocess.run([self.probe, "write", device, str(volts)], check=True)

    def start_plant(self, d, initial, sign=(1, 1, 1), pause=False):
        ready = os.path.join(d, "plant.ready")
        self.pause_file = os.path.join(d, "plant.paused")
        for f in (ready, self.pause_file):
            if os.path.exists(f):
                os.remove(f)
        log = os.path.join(d, "plant.txt")
        err = open(os.path.join(d, "plant.err"), "w")
        p = subprocess.Popen([self.plant, "--command-device", "/dev/comedi0", "--feedback-device",
                              "/dev/comedi1", "--initial", ",".join(repr(q) for q in initial),
                              "--sign", ",".join(str(s) for s in sign), "--kp", str(KP),
                              "--amplifier-offset", ",".join(repr(o) for o in AMPLIFIER_OFFSET),
                              "--pause-at", str(PAUSE_AT if pause else -1),
                              "--pause-file", self.pause_file,
                              "--volts-per-rad-s", str(VOLTS_PER_RAD_S), "--ai-volts-per-rad",
                              str(AI_VOLTS_PER_RAD), "--lockstep", "rig-comedi-test", "--log",
                              log, "--ready", ready, "--idle-exit-ms", "30000"],
                             stdout=err, stderr=subprocess.STDOUT)
        end = time.monotonic() + 60
        while not os.path.exists(ready) and p.poll() is None and time.monotonic() < end:
            time.sleep(0.05)
        return p, log

    def wait_pause(self, rig_play):
        """Until the plant has paused after PAUSE_AT steps (rig-play waits for it then)."""
        end = time.monotonic() + self.args.timeout
        while not os.path.exists(self.pause_file) and rig_play.poll() is None:
            if time.monotonic() > end:
                return False
            time.sleep(0.05)
        return os.path.exists(self.pause_file)

    def resume(self):
        os.remove(self.pause_file)

    def stop(self, p):
        if p.poll() is None:
            p.send_signal(signal.SIGTERM)
        try:
            p.wait(30)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()

    def play(self, plan, device, d, extra=(), name="play"):
        t0 = time.monotonic()
        r = subprocess.run([self.rig_play, plan, "-d", device, "--hal", "comedi", "--fast",
                            "-t", os.path.join(d, name + ".csv")] + list(extra),
                           capture_output=True, text=True, timeout=self.args.timeout)
        open(os.path.join(d, name + ".txt"), "w").write(r.stdout + r.stderr)
        for line in (r.stdout + r.stderr).splitlines():
            print("   ", line)
        print(f"  rig-play exit {r.returncode} in {time.monotonic() - t0:.1f} s", flush=True)
        return r


def read_plant_log(path):
    """step -> ([theta per joint], [volts read per joint])"""
    rows = {}
    for line in open(path):
        f = line.split()
        if len(f) == 1 + 2 * JOINTS:
            rows[int(f[0])] = ([float(f[1 + 2 * j]) for j in range(JOINTS)],
                               [float(f[2 + 2 * j]) for j in range(JOINTS)])
    return rows


def check_zero(c, bench, when, device="/dev/comedi0"):
    volts = bench.read_ai(device)
    worst = max(abs(v) for v in volts)
    c(f"0 V on every AO channel of {device} after {when} (read back through AI)",
      len(volts) == 8 and worst <= LSB / 2 + 1e-9,
      f"worst |V| {worst * 1e6:.0f} uV over {len(volts)} channels, bound half an LSB "
      f"{LSB / 2 * 1e6:.0f} uV")


def scenario_paper_plan(bench, d, plan, first, device, simulate):
    """The paper's plan closed loop through /dev/comedi0 and /dev/comedi1 to DONE, against
    rig-simulate (started in the background by main, on the same device file); 0 V after."""
    c = Checks("paper_plan")
    bench.preset(PRESET)  # the unused channels too: the HAL must zero them
    plant, log = bench.start_plant(d, first)
    r = bench.play(plan, device, d)
    bench.stop(plant)
    c("rig-play --hal comedi: DONE", r.returncode == 0 and "state DONE" in r.stdout,
      r.stderr[-300:])
    c("no failed instruction list, the plant answered every tick",
      "Comedi: 0 failed instruction lists, 0 lockstep waits ran out" in r.stdout)
    check_zero(c, bench, "DONE")
    _, err = simulate.communicate(timeout=bench.args.timeout)
    if not c("rig-simulate ran", simulate.returncode == 0, err[-300:]):
        return c
    sim = list(csv.DictReader(open(os.path.join(d, "sim", "simulation.csv"))))
    rows = read_plant_log(log)
    common = [k for k in range(len(sim)) if k in rows]
    worst, at, worst_v = 0.0, -1, 0.0
    for k in common:
        for j in range(JOINTS):
            e = abs(rows[k][0][j] - float(sim[k][f"y{j + 1}"]))
            if e > worst:
                worst, at = e, k
            if k + 1 in rows:  # the voltage the plant read for step k+1 is tick k's command,
                # plus the trim of the amplifier's offset
                sent = rows[k + 1][1][j] + AMPLIFIER_OFFSET[j]
                worst_v = max(worst_v, abs(sent - float(sim[k][f"volts{j + 1}"])))
    # The converters' quantization through the loop (docs/dac.md): the DAC's half LSB is a
    # velocity error of LSB/2/volts_per_rad_s, which the position loop turns into at most
    # 1/Kp of it in position (its impulse response is positive, Kv = 150, Kp = 23: poles at
    # -28 and -122 1/s); the sensor's half LSB is LSB/2/ai_volts_per_rad in position, passed
    # through with gain at most 1 (the loop's complementary sensitivity, same argument).
    bound = LSB / 2 / VOLTS_PER_RAD_S / KP + LSB / 2 / AI_VOLTS_PER_RAD
    m = re.search(r"after (\d+) ticks", r.stdout)
    c("as many ticks as rig-simulate, every one compared",
      m and int(m[1]) == len(sim) and len(common) == len(sim),
      f"rig-play {m[1] if m else '?'} ticks, rig-simulate {len(sim)}, compared {len(common)}")
    c("the plant's positions match rig-simulate within the converters' quantization",
      worst <= bound, f"worst {worst:.3e} rad (joint-tick {at}), bound {bound:.3e} rad")
    # The command is Kp (u - theta measured) volts_per_rad_s: it differs by the DAC's half LSB
    # and Kp volts_per_rad_s times the measured positions' difference (the plant's, within
    # bound, plus the sensor's half LSB).
    bound_v = LSB / 2 + KP * VOLTS_PER_RAD_S * (bound + LSB / 2 / AI_VOLTS_PER_RAD)
    c("the voltages through the driver, less the offset trim, match rig-simulate's commands",
      worst_v <= bound_v, f"worst {worst_v * 1e3:.3f} mV, bound {bound_v * 1e3:.3f} mV")
    return c


def play_interrupted(bench, c, d, plan, first, interrupt, env=None):
    """rig-play on the paper plan with the plant paused after PAUSE_AT steps (rig-play is
    then waiting for that step's feedback); interrupt(rig_play) runs there. Returns rig-play's
    exit status and output, and what interrupt returned."""
    device = bench.device_file(d)
    plant, _ = bench.start_plant(d, first, pause=True)
    p = subprocess.Popen([bench.rig_play, plan, "-d", device, "--hal", "comedi", "--fast"],
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    c(f"rig-play waits for the plant's step {PAUSE_AT}", bench.wait_pause(p))
    done = interrupt(p)
    bench.resume()
    out, _ = p.communicate(timeout=bench.args.timeout)
    bench.stop(plant)
    open(os.path.join(d, "play.txt"), "w").write(out)
    for line in out.splitlines():
        print("   ", line)
    return p.returncode, out, done


def scenario_sigint(bench, d, plan, first):
    c = Checks("sigint")
    rc, out, _ = play_interrupted(bench, c, d, plan, first,
                                  lambda p: p.send_signal(signal.SIGINT))
    m = re.search(r"(\d+) of (\d+) samples played", out)
    c("SIGINT mid-plan: a controlled stop, exit 3 (STOPPED)",
      rc == 3 and "state STOPPED" in out and m and int(m[1]) < int(m[2]), f"exit {rc}")
    check_zero(c, bench, "SIGINT")
    return c


def scenario_crash(bench, d, plan, first):
    """rig-play crashes mid-plan (SIGSEGV): its crash handler writes 0 V on every AO channel
    before the process dies by the signal, where the card would hold the last command."""
    c = Checks("crash_segv")
    # Sanitizers off SIGSEGV, so that the action the handler restores is SIG_DFL and the exit
    # is by the signal (as in tests/can/vcan_test.py's rig_play_crash_segv).
    env = dict(os.environ)
    env["ASAN_OPTIONS"] = ":".join(filter(None, [env.get("ASAN_OPTIONS"), "handle_segv=0"]))
    rc, out, _ = play_interrupted(bench, c, d, plan, first,
                                  lambda p: p.send_signal(signal.SIGSEGV), env=env)
    c("SIGSEGV mid-plan: rig-play dies by it", rc == -signal.SIGSEGV, f"exit {rc}")
    c("rig-play says 0 V went out", "crashed: 0 V written on every analogue output" in out,
      out[-300:])
    check_zero(c, bench, "a crash (SIGSEGV)")
    return c


def scenario_fault(bench, d, first):
    """A test move (rig-fixture, docs/dac.md's polarity check) on an axis wired the wrong
    way round: the position loop runs away, the supervisor faults, 0 V."""
    c = Checks("wrong_polarity_fault")
    plan = os.path.join(d, "jog.rtd")
    subprocess.run([bench.rig_fixture, plan, "--start"] + [repr(q) for q in first] +
                   ["--move", "0", "0.05", "0", "--duration", "1.0"], check=True,
                   capture_output=True)
    device = bench.device_file(d)
    plant, _ = bench.start_plant(d, first, sign=(1, -1, 1))
    r = bench.play(plan, device, d)
    bench.stop(plant)
    c("reversed joint 2: FAULT, joint 2 named, exit 1",
      r.returncode == 1 and "FAULT" in r.stdout and "joint 2" in r.stdout, r.stdout[-300:])
    check_zero(c, bench, "a fault")
    return c


def scenario_card_gone(bench, d, plan, first):
    """The feedback card disappears mid-run (comedi_config -r, as a USB card unplugged)."""
    c = Checks("card_gone")
    rc, out, detach = play_interrupted(
        bench, c, d, plan, first,
        lambda p: subprocess.run(["comedi_config", "-r", "/dev/comedi1"], capture_output=True,
                                 text=True))
    c("comedi_config -r /dev/comedi1 while in use", detach.returncode == 0, detach.stderr)
    c("FAULT with the device, subdevice, channel and errno named, exit 1",
      rc == 1 and "FAULT: HAL error" in out and
      "/dev/comedi1 subdevice 0 channel 0: reading feedback: ENODEV" in out, f"exit {rc}")
    check_zero(c, bench, "the feedback card went away")
    reattach = subprocess.run(["comedi_config", "/dev/comedi1", "comedi_test"],
                              capture_output=True, text=True)
    c("/dev/comedi1 attached again", reattach.returncode == 0, reattach.stderr)
    return c


def refusal(bench, d, name, plan, device, expect, c):
    bench.preset(PRESET)
    r = bench.play(plan, device, d, name=name)
    text = r.stdout + r.stderr
    c(f"{name}: refused (exit 2) with '{expect}'", r.returncode == 2 and expect in text,
      text.strip()[-300:])
    volts = bench.read_ai()
    c(f"{name}: nothing written to the card", all(abs(v - PRESET) <= LSB for v in volts),
      " ".join(f"{v:.4f}" for v in volts))


def scenario_refusals(bench, d, plan):
    c = Checks("refusals")
    holder_ready = os.path.join(d, "holder.ready")
    bench.preset(PRESET)
    holder = subprocess.Popen([bench.probe, "hold", "/dev/comedi0", holder_ready])
    end = time.monotonic() + 60
    while not os.path.exists(holder_ready) and holder.poll() is None and time.monotonic() < end:
        time.sleep(0.05)
    r = bench.play(plan, bench.device_file(d), d, name="ebusy")
    bench.stop(holder)
    c("a second opener: EBUSY, named", r.returncode == 2 and
      "/dev/comedi0 subdevice 1 (analog output): comedi_lock: EBUSY (Device or resource busy): "
      "another program holds it" in r.stderr, r.stderr[-300:])
    volts = bench.read_ai()
    c("ebusy: the other program's outputs untouched", all(abs(v - PRESET) <= LSB for v in volts),
      " ".join(f"{v:.4f}" for v in volts))
    # name: what the device file changes, what rig-play must say
    cases = [
        ("missing_device", dict(device="/dev/comedi9"),
         "/dev/comedi9: cannot open the Comedi device: ENOENT"),
        ("unattached_device", dict(device="/dev/comedi3"),
         "/dev/comedi3: cannot open the Comedi device: ENODEV"),
        ("range_too_small", dict(volts_limit=12.0),
         "/dev/comedi0 subdevice 1 channel 0: range 0 (-10 to 10 V) cannot hold joint 1's "
         "command (volts_limit plus offset) of -12.012 to 12.012 V"),
        ("channel_the_board_lacks", dict(ao_channels="[0, 1, 8]"),
         "/dev/comedi0 subdevice 1: joint 3 names channel 8, the subdevice has 8 (0 to 7)"),
        ("no_counter_subdevice", dict(feedback="counter"),
         "/dev/comedi0: no counter subdevice for joint 1's encoder"),
    ]
    for name, change, expect in cases:
        refusal(bench, d, name, plan, bench.device_file(d, name + ".toml", **change), expect, c)
    return c


def scenario_bench(bench, d):
    c = Checks("bench")
    r = subprocess.run([bench.bench, "/dev/comedi2", "2000"], capture_output=True, text=True)
    print("   ", (r.stdout + r.stderr).strip(), "(qemu TCG: not the HAL's cost on hardware)")
    c("bench_comedi_hal ran", r.returncode == 0, r.stderr[-200:])
    return c


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", required=True)
    ap.add_argument("--out", help="results (default BUILD/comedi-results)")
    ap.add_argument("--task", default=os.path.join(here, "../../examples/paper_task.toml"))
    ap.add_argument("--paper-device", default=os.path.join(here, "../../examples/paper_device.toml"))
    ap.add_argument("--timeout", type=float, default=900)
    args = ap.parse_args()
    args.out = args.out or os.path.join(args.build, "comedi-results")
    os.makedirs(args.out, exist_ok=True)
    t_start = time.monotonic()
    for dev in ("/dev/comedi0", "/dev/comedi1", "/dev/comedi2"):
        r = subprocess.run(["comedi_config", dev, "comedi_test"], capture_output=True, text=True)
        if r.returncode:
            print(f"comedi_test: FAILED: comedi_config {dev} comedi_test: {r.stderr.strip()} "
                  "(run me under tools/vm/run.sh)")
            return 1
    bench = Bench(args)
    plan_dir = os.path.join(args.out, "plan")
    os.makedirs(plan_dir, exist_ok=True)
    r = subprocess.run([bench.rig_plan, args.task, "--out-dir", plan_dir], capture_output=True,
                       text=True)
    if r.returncode:
        print(f"comedi_test: FAILED: rig-plan {args.task}: {r.stderr.strip()}")
        return 1
    plan = os.path.join(plan_dir, "plan.rtd")
    with open(os.path.join(plan_dir, "plan.csv")) as f:
        f.readline()
        first = [float(v) for v in f.readline().split(",")[1:1 + JOINTS]]
    # rig-simulate takes a while under TCG: it runs beside the first scenarios.
    paper_dir = os.path.join(args.out, "paper_plan")
    os.makedirs(paper_dir, exist_ok=True)
    device = bench.device_file(paper_dir)
    simulate = subprocess.Popen([bench.rig_simulate, "--task", args.task, "--plan", plan,
                                 "--device", device, "--out-dir", os.path.join(paper_dir, "sim"),
                                 "--settle", "0.2"], stdout=subprocess.DEVNULL,
                                stderr=subprocess.PIPE, text=True)
    results = []
    scenarios = [("paper_plan",
                  lambda d: scenario_paper_plan(bench, d, plan, first, device, simulate)),
                 ("sigint", lambda d: scenario_sigint(bench, d, plan, first)),
                 ("crash_segv", lambda d: scenario_crash(bench, d, plan, first)),
                 ("wrong_polarity_fault", lambda d: scenario_fault(bench, d, first)),
                 ("card_gone", lambda d: scenario_card_gone(bench, d, plan, first)),
                 ("refusals", lambda d: scenario_refusals(bench, d, plan)),
                 ("bench", lambda d: scenario_bench(bench, d))]
    for name, run in scenarios:
        print(f"[{name}]", flush=True)
        d = os.path.join(args.out, name)
        os.makedirs(d, exist_ok=True)
        t0 = time.monotonic()
        c = run(d)
        print(f"  {'PASSED' if not c.failed else 'FAILED'} ({c.passed} checks passed, "
              f"{len(c.failed)} failed, {time.monotonic() - t0:.1f} s)", flush=True)
        results.append(c)
        report_progress(f"comedi_test: [{len(results)}/{len(scenarios)}] {name} "
                        f"{'passed' if not c.failed else 'FAILED'} in {time.monotonic() - t0:.0f} s")
    bad = [c for c in results if c.failed]
    for c in bad:
        print(f"FAILED {c.name}: " + "; ".join(c.failed))
    print(f"{len(results) - len(bad)} passed, {len(bad)} failed, "
          f"{time.monotonic() - t_start:.0f} s in the VM")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
