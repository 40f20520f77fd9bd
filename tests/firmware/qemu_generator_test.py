#!/usr/bin/env python3
"""The STM32F405 image in QEMU's netduinoplus2, against the host.

Each scenario flashes the image and the partitions that rig-image writes (-device loader at the
partition addresses), boots it deterministically (-icount shift=0), and reads what the board
says: the semihosting exit code, the console (USART2) and the link (USART1).

  paper    the paper plan, autostarted: the image plays it through the SysTick interrupt with the
           simulated servo inside and streams every tick's telemetry over the link. Every tick's
           u and theta must match rig-play's run of the same plan and device on the host (the
           same C, compiled for x86-64) within the stated bound, and the run must end DONE.
  gcode    examples/bead.ngc planned by rig-plan (a version 3 plan with events), the same way.
  corrupt  the same plan with one sample byte flipped: the image refuses to arm and names the
           block whose CRC failed.
  limits   a device whose acceleration limit is below the plan's: refused at boot, named.
  link     no autostart: rig-link drives the image over USART1 (a unix socket): arm, start, to
           DONE, the telemetry against the host's; then an upload, refused (QEMU programs no
           flash), and ARM refused after it.
  record   no device record flashed (erased flash): refused, named.
  can      the CANopen image (--can-image): QEMU has no bxCAN, so it must boot, check its
           record and the plan, find the bus absent (CAN1 never acknowledges initialization),
           say so and end without arming (exit 7, no telemetry); a corrupt plan is refused
           before the bus is tried; each image refuses the other's device record.

Usage: qemu_generator_test.py --build HOST_BUILD --image ELF [--can-image ELF] [--only NAME ...]
"""
import argparse
import csv
import math
import os
import re
import struct
import subprocess
import sys
import tempfile
import zlib

SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEVICE_RECORD_ADDRESS = 0x08020000  # firmware/ports/stm32f4/rig_stm32f4_layout.h
PLAN_ADDRESS = 0x08040000
TELEMETRY = 0x83                    # firmware/link/rig_link_messages.h
STATES = ["IDLE", "ARMED", "RUNNING", "STOPPING", "STOPPED", "DONE", "FAULT", "HOLDING"]
PERIOD_NS = 1000000                 # examples/paper_device.toml

# The largest |difference| allowed between the device's and the host's u and theta, rad. Both run
# the same C: the tick in fixed point and IEEE single (the M4F's FPU, x86-64's SSE, both
# rounding to nearest, no fused multiply-add), the simulated servo in IEEE double (the M4F in
# software), and the compensator's coefficients are the host's own design, carried in the
# device record (the image has no libm but round()). So nothing may differ: measured 0 on every
# plan, and 0 is the bound.
BOUND_RAD = 0.0


def run(command, **kwargs):
    return subprocess.run(command, check=False, capture_output=True, text=True, **kwargs)


def must(command, what):
    result = run(command)
    if result.returncode != 0:
        sys.exit(f"FAIL: {what}: exit {result.returncode}\n{result.stdout}{result.stderr}")
    return result


def cobs_decode(data):
    out = bytearray()
    i = 0
    while i < len(data):
        code = data[i]
        if code == 0 or i + code > len(data) + 0:
            raise ValueError("bad COBS")
        out += data[i + 1:i + code]
        i += code
        if code < 0xFF and i < len(data):
            out.append(0)
    return bytes(out)


def link_frames(raw):
    """Every frame on the wire: (type, sequence, payload), each CRC-checked."""
    frames = []
    for chunk in raw.split(b"\x00"):
        if not chunk:
            continue
        frame = cobs_decode(chunk)
        body, crc = frame[:-4], struct.unpack("<I", frame[-4:])[0]
        if zlib.crc32(body) != crc:
            raise ValueError("bad CRC on the link")
        version, kind, sequence, length = struct.unpack("<BBIH", body[:8])
        if version != 1 or length != len(body) - 8:
            raise ValueError("bad frame header on the link")
        frames.append((kind, sequence, body[8:]))
    return frames


def telemetry(raw):
    records = []
    expected = 0
    for kind, sequence, payload in link_frames(raw):
        if kind != TELEMETRY:
            continue
        if sequence != expected:
            raise ValueError(f"telemetry record {expected} missing (got {sequence})")
        expected += 1
        tick, state, fault, saturated, sample, rate, tau, joints = struct.unpack(
            "<IBBHIfdB", payload[:25])
        values = struct.unpack(f"<{4 * joints}d", payload[25:25 + 32 * joints])
        records.append({"tick": tick, "state": STATES[state], "fault": fault, "joints": joints,
                        "r": values[0:joints], "u": values[joints:2 * joints],
                        "theta": values[2 * joints:3 * joints]})
    return records


def host_run(build, plan, device, work):
    out = os.path.join(work, "host.csv")
    must([os.path.join(build, "host/apps/rig-play"), plan, "-d", device, "--fast",
          "-t", out], "rig-play on the host")
    rows = {}
    with open(out) as f:
        reader = csv.reader(f)
        header = next(reader)
        joints = (len(header) - 6) // 4
        for row in reader:
            v = [float(x) for x in row[6:]]
            rows[int(row[0])] = {"state": row[2], "joints": joints, "r": v[0:joints],
                                 "u": v[joints:2 * joints], "theta": v[2 * joints:3 * joints]}
    return rows


def boot(image, work, device_bin, plan_bin):
    link = os.path.join(work, "link.bin")
    console = os.path.join(work, "console.txt")
    for path in (link, console):
        if os.path.exists(path):
            os.remove(path)
    command = ["timeout", "300", "qemu-system-arm", "-M", "netduinoplus2", "-nographic",
               "-monitor", "none", "-semihosting-config", "enable=on,target=native",
               "-icount", "shift=0,align=off,sleep=off", "-kernel", image,
               "-serial", f"file:{link}", "-serial", f"file:{console}"]
    if device_bin:
        command += ["-device", f"loader,file={device_bin},addr={DEVICE_RECORD_ADDRESS:#x}"]
    if plan_bin:
        command += ["-device", f"loader,file={plan_bin},addr={PLAN_ADDRESS:#x}"]
    result = run(command)
    with open(link, "rb") as f:
        raw = f.read()
    with open(console) as f:
        text = f.read()
    return result.returncode, text, raw


def make_partitions(build, device, plan, out, autostart=True, hal="sim"):
    command = [os.path.join(build, "host/apps/rig-image"), "-d", device, "-p", plan, "-o", out,
               "--hal", hal]
    if autostart:
        command.append("--autostart")
    must(command, "rig-image")
    return os.path.join(out, "device.bin"), os.path.join(out, "plan.bin")


def expect(condition, what, detail=""):
    if not condition:
        sys.exit(f"FAIL: {what}\n{detail}")


def scenario_paper(args, work, plan, device, name="paper"):
    device_bin, plan_bin = make_partitions(args.build, device, plan, os.path.join(work, name))
    code, console, raw = boot(args.image, work, device_bin, plan_bin)
    expect(code == 0, f"{name}: the image should end DONE (exit 0), got {code}", console)
    expect("final: DONE" in console, f"{name}: no 'final: DONE' on the console", console)
    expect("telemetry dropped 0" in console, f"{name}: telemetry records were dropped", console)
    # The tick's period as the emulated board ran it (TIM2 counts 1 ns under -icount shift=0).
    m = re.search(r"tick period over the first ticks.*min (\d+), mean \d+, max (\d+)", console)
    expect(m, f"{name}: the image reported no tick period", console)
    lo, hi = int(m.group(1)), int(m.group(2))
    expect(abs(lo - PERIOD_NS) <= PERIOD_NS // 1000 and abs(hi - PERIOD_NS) <= PERIOD_NS // 1000,
           f"{name}: the tick period is {lo}..{hi} ns, not {PERIOD_NS} ns")
    device_ticks = {r["tick"]: r for r in telemetry(raw)}
    host = host_run(args.build, plan, device, work)
    done = [t for t, r in host.items() if r["state"] == "DONE"]
    expect(done, f"{name}: the host run never reached DONE")
    last = min(done)
    # The device streams from the tick it autostarts on (its link server drops records while no
    # one asked for them, as at tick 0); the motion must be all there.
    first = min(device_ticks)
    running = min(t for t, r in host.items() if r["state"] == "RUNNING")
    expect(first <= running, f"{name}: the device's telemetry starts at tick {first}, after "
           f"the motion did (tick {running})")
    worst = {"r": 0.0, "u": 0.0, "theta": 0.0}
    for tick in range(first, last + 1):
        expect(tick in device_ticks, f"{name}: the device sent no telemetry for tick {tick}")
        d, h = device_ticks[tick], host[tick]
        expect(d["joints"] == h["joints"], f"{name}: tick {tick}: joint counts differ")
        expect(d["state"] == h["state"],
               f"{name}: tick {tick}: the device is {d['state']}, the host {h['state']}")
        for key in worst:
            for a, b in zip(d[key], h[key]):
                # NaN never passes: not (nan <= bound).
                expect(math.isfinite(a) and abs(a - b) <= BOUND_RAD,
                       f"{name}: tick {tick}: {key} {a!r} on the device, {b!r} on the host")
                worst[key] = max(worst[key], abs(a - b))
    expect(device_ticks[last]["state"] == "DONE", f"{name}: the device was not DONE with the host")
    print(f"{name}: ticks {first}..{last} compared (state, r, u, theta); max |dr| = {worst['r']:.3g}, "
          f"max |du| = {worst['u']:.3g}, max |dtheta| = {worst['theta']:.3g} rad "
          f"(bound {BOUND_RAD:g}); tick period {lo}..{hi} ns")
    print([line for line in console.splitlines() if line.startswith("final:")][0])


def scenario_gcode(args, work, plan, device):
    """A G-code program (examples/bead.ngc: taught data version 3, with an event track): the
    image takes its events into the runtime with the samples and plays it as the host does."""
    bead = os.path.join(work, "bead")
    must([os.path.join(args.build, "host/planner/rig-plan"), os.path.join(SOURCE, "examples/bead.ngc"),
          "--robot", os.path.join(SOURCE, "examples/dispense_cell.toml"), "--out-dir", bead],
         "rig-plan on examples/bead.ngc")
    scenario_paper(args, work, os.path.join(bead, "plan.rtd"), device, name="gcode")


def scenario_corrupt(args, work, plan, device):
    device_bin, plan_bin = make_partitions(args.build, device, plan, os.path.join(work, "bad"))
    with open(plan_bin, "rb") as f:
        data = bytearray(f.read())
    data[192 + 100] ^= 0x40  # a byte of an early sample, past the 192-byte header
    bad = os.path.join(work, "bad", "corrupt.bin")
    with open(bad, "wb") as f:
        f.write(data)
    code, console, raw = boot(args.image, work, device_bin, bad)
    expect(code == 3, f"corrupt: the image should refuse the plan (exit 3), got {code}", console)
    expect("plan refused: not an intact taught-data file" in console and "CRC" in console,
           "corrupt: the console does not say why", console)
    expect(not telemetry(raw), "corrupt: telemetry was sent: something ran")
    print("corrupt:", [line for line in console.splitlines() if "refused" in line][0])


def scenario_limits(args, work, plan, device):
    """A device record whose joints accept less acceleration than the plan claims: a field
    mistake (the record of another cell) that rig-image refuses, and the image must too."""
    with open(device) as f:
        text = f.read()
    low = os.path.join(work, "low_limit.toml")
    text = re.sub(r"accel_limit\s*=\s*([0-9.eE+-]+)",
                  lambda m: f"accel_limit = {float(m.group(1)) / 2}", text)
    with open(low, "w") as f:
        f.write(text)
    result = run([os.path.join(args.build, "host/apps/rig-image"), "-d", low, "-p", plan,
                  "-o", os.path.join(work, "lim_refused")])
    expect(result.returncode == 2 and "device allows 5.9 rad/s^2" in result.stderr,
           "limits: rig-image should refuse the plan for the low device", result.stderr)
    # The low device's record, made with a plan that fits it, then flashed with the paper plan.
    fits = os.path.join(work, "fits.rtd")
    must([os.path.join(args.build, "host/apps/rig-fixture"), fits, "--period", "0.001",
          "--accel-limit", "5.9", "--robot-model", "rig-default-3r", "--stop-reserve"],
         "rig-fixture")
    low_bin, _ = make_partitions(args.build, low, fits, os.path.join(work, "lim"))
    _, plan_bin = make_partitions(args.build, device, plan, os.path.join(work, "lim_plan"))
    code, console, raw = boot(args.image, work, low_bin, plan_bin)
    expect(code == 3, f"limits: the image should refuse the plan (exit 3), got {code}", console)
    expect("plan refused: does not fit the device" in console and "joint 1" in console,
           "limits: the console does not name the mismatch", console)
    expect(not telemetry(raw), "limits: telemetry was sent: something ran")
    print("limits:", [line for line in console.splitlines() if "refused" in line][0])
    # A period the generator's SysTick cannot make exactly (1.000001 ms: 168 000.168 cycles).
    odd = os.path.join(work, "odd_period.toml")
    with open(odd, "w") as f:
        f.write(re.sub(r"period_s\s*=\s*[0-9.eE+-]+", "period_s = 0.001000001", text.replace(
            "accel_limit = 5.9", "accel_limit = 11.8")))
    result = run([os.path.join(args.build, "host/apps/rig-image"), "-d", odd, "-p", plan,
                  "-o", os.path.join(work, "odd")])
    expect(result.returncode == 2 and "period 1000001 ns: not a whole number" in result.stderr,
           "limits: rig-image should refuse a period SysTick cannot make", result.stderr)
    print("limits: rig-image:", result.stderr.strip())


def scenario_link(args, work, plan, device):
    """No autostart: the image waits for its host, and rig-link drives it over USART1 (a unix
    socket of QEMU's): arm, start, run to DONE, with telemetry; then an upload, which the image
    must refuse because QEMU does not program flash (docs/firmware.md)."""
    import time
    device_bin, plan_bin = make_partitions(args.build, device, plan, os.path.join(work, "lnk"),
                                           autostart=False)
    sock = os.path.join(work, "link.sock")
    console = os.path.join(work, "link_console.txt")
    # QEMU itself, not under timeout(1): the finally below must kill QEMU, not a wrapper.
    qemu = subprocess.Popen(
        ["qemu-system-arm", "-M", "netduinoplus2", "-nographic", "-monitor",
         "none", "-semihosting-config", "enable=on,target=native", "-icount",
         "shift=0,align=off,sleep=off", "-kernel", args.image,
         "-serial", f"unix:{sock},server=on,wait=off", "-serial", f"file:{console}",
         "-device", f"loader,file={device_bin},addr={DEVICE_RECORD_ADDRESS:#x}",
         "-device", f"loader,file={plan_bin},addr={PLAN_ADDRESS:#x}"],
        stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        for _ in range(100):
            if os.path.exists(sock):
                break
            time.sleep(0.1)
        rig_link = os.path.join(args.build, "host/apps/rig-link")
        capture = os.path.join(work, "link_capture.bin")
        csv_out = os.path.join(work, "link_telemetry.csv")
        result = run([rig_link, "-p", sock, "--timeout", "10", "--until-timeout", "120", "run",
                      "status", "arm", "start", "until=DONE", "-t", csv_out, "--capture",
                      capture], timeout=200)
        expect(result.returncode == 0, "link: rig-link could not run the plan to DONE",
               result.stdout + result.stderr)
        with open(capture, "rb") as f:
            records = telemetry(f.read())
        upload = run([rig_link, "-p", sock, "--timeout", "10", "upload", plan], timeout=60)
        expect(upload.returncode != 0 and
               "partition could not be written" in upload.stdout + upload.stderr,
               "link: an upload into QEMU's unprogrammable flash should be refused",
               upload.stdout + upload.stderr)
        arm = run([rig_link, "-p", sock, "--timeout", "10", "arm"], timeout=60)
        expect(arm.returncode != 0, "link: ARM after a failed upload must be refused (no plan)",
               arm.stdout + arm.stderr)
    finally:
        qemu.kill()
        qemu.wait()
    # The motion, against the host's, from the first RUNNING tick of each: the host arms at
    # once, the device when its host says so, so the tick numbers differ by a constant.
    host = host_run(args.build, plan, device, work)
    h0 = min(t for t, r in host.items() if r["state"] == "RUNNING")
    d_running = [r for r in records if r["state"] == "RUNNING"]
    expect(d_running, "link: no RUNNING telemetry came over the link")
    d0 = d_running[0]["tick"]
    by_tick = {r["tick"]: r for r in records}
    done = min(t for t, r in host.items() if r["state"] == "DONE")
    # The device holds r[0] in ARMED for as long as its host takes (the host run arms and
    # starts at once): the servo creeps by a fraction of an encoder count meanwhile, so theta,
    # measured through the 20-bit encoder of examples/paper_device.toml, may read one count
    # apart (seen under load: 5.992e-6 rad). r and u do not depend on theta.
    encoder_count = 2 * math.pi / 1048576
    worst = {"r": 0.0, "u": 0.0, "theta": 0.0}
    for k in range(0, done - h0 + 1):
        expect(d0 + k in by_tick, f"link: no telemetry for tick {d0 + k}")
        d, h = by_tick[d0 + k], host[h0 + k]
        expect(d["state"] == h["state"], f"link: tick {d0 + k}: {d['state']} against {h['state']}")
        for key in worst:
            for a, b in zip(d[key], h[key]):
                bound = 1.5 * encoder_count if key == "theta" else BOUND_RAD
                expect(math.isfinite(a) and abs(a - b) <= bound,
                       f"link: tick {d0 + k}: {key} {a!r} on the device, {b!r} on the host")
                worst[key] = max(worst[key], abs(a - b))
    print(f"link: rig-link ran the plan to DONE over USART1; {done - h0 + 1} RUNNING ticks "
          f"compared from the start: max |dr| = {worst['r']:.3g}, |du| = {worst['u']:.3g}, "
          f"|dtheta| = {worst['theta']:.3g} rad (bound 1.5 encoder counts, "
          f"{1.5 * encoder_count:.3g} rad); upload refused: "
          f"{(upload.stdout + upload.stderr).strip().splitlines()[-1]}")


def scenario_record(args, work, plan, device):
    _, plan_bin = make_partitions(args.build, device, plan, os.path.join(work, "rec"))
    code, console, raw = boot(args.image, work, None, plan_bin)
    expect(code == 4, f"record: the image should refuse to run (exit 4), got {code}", console)
    expect("device record refused: no device record" in console, "record: no reason given",
           console)
    print("record:", [line for line in console.splitlines() if "refused" in line][0])


def scenario_can(args, work, plan, device):
    """The CANopen image. What emulation cannot test (docs/firmware.md): the bus itself, the
    drives' start-up and the CAN tick; tests/stm32 runs the driver on a register model and
    tests/can the master against simulated drives."""
    expect(args.can_image, "can: needs --can-image")
    cia402 = os.path.join(SOURCE, "examples/cia402_device.toml")
    can_bin, plan_bin = make_partitions(args.build, cia402, plan, os.path.join(work, "can"),
                                        hal="can")
    code, console, raw = boot(args.can_image, work, can_bin, plan_bin)
    expect(code == 7, f"can: the image should find no bus and end unarmed (exit 7), got {code}",
           console)
    for line in ["device: 3 joints, CANopen master on bxCAN, model 'rig-default-3r'",
                 "samples of 3 joints, period 1000000 ns", "bytes: valid",
                 "CANopen master on bxCAN not ready: CAN bus absent: CAN1 never acknowledged "
                 "initialization", ": not armed"]:
        expect(line in console, f"can: the console does not say {line!r}", console)
    expect("autostart: running" not in console and not link_frames(raw),
           "can: something ran, or the link sent frames", console)
    print("can:", [line for line in console.splitlines() if "not ready" in line][0])
    # The plan is checked before the bus is tried.
    with open(plan_bin, "rb") as f:
        data = bytearray(f.read())
    data[192 + 100] ^= 0x40
    bad = os.path.join(work, "can", "corrupt.bin")
    with open(bad, "wb") as f:
        f.write(data)
    code, console, raw = boot(args.can_image, work, can_bin, bad)
    expect(code == 3 and "plan refused: not an intact taught-data file" in console,
           f"can: a corrupt plan should be refused first (exit 3), got {code}", console)
    # Each image takes its own back-end's record only.
    sim_bin, _ = make_partitions(args.build, device, plan, os.path.join(work, "can_sim"))
    code, console, _ = boot(args.can_image, work, sim_bin, plan_bin)
    expect(code == 4 and "this image drives the CANopen master on bxCAN only" in console,
           f"can: the CANopen image should refuse a simulated servo's record (exit 4), got {code}",
           console)
    code, console, _ = boot(args.image, work, can_bin, plan_bin)
    expect(code == 4 and "this image drives the simulated servo only" in console,
           f"can: the simulated servo's image should refuse a CAN record (exit 4), got {code}",
           console)
    result = run([os.path.join(args.build, "host/apps/rig-image"), "-d", device, "-p", plan,
                  "-o", os.path.join(work, "can_none"), "--hal", "can"])
    expect(result.returncode == 2 and "--hal can needs a [can] section" in result.stderr,
           "can: rig-image should refuse --hal can without a [can] section", result.stderr)
    with open(cia402) as f:
        text = f.read()
    velocity = os.path.join(work, "cia402_velocity.toml")
    with open(velocity, "w") as f:
        f.write(text.replace('output_mode = "position"', 'output_mode = "velocity"').replace(
            "start_tolerance = 0.005", "start_tolerance = 0.005\nvolts_per_rad_s = 0.5\n"
            "volts_limit = 5.0", 1))
    result = run([os.path.join(args.build, "host/apps/rig-image"), "-d", velocity, "-p", plan,
                  "-o", os.path.join(work, "can_velocity"), "--hal", "can"])
    expect(result.returncode == 2 and "the CANopen master streams positions" in result.stderr,
           "can: rig-image should refuse --hal can for a velocity-mode device", result.stderr)
    print("can: corrupt plan refused before the bus; records of the other back-end refused")


SCENARIOS = {"paper": scenario_paper, "gcode": scenario_gcode, "corrupt": scenario_corrupt,
             "limits": scenario_limits,
             "link": scenario_link, "record": scenario_record}
# With --can-image only (its own ctest, qemu_generator_can).
CAN_SCENARIOS = {"can": scenario_can}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--build", required=True, help="the host build directory")
    parser.add_argument("--image", required=True, help="rig_generator_stm32f405.elf")
    parser.add_argument("--can-image", help="rig_generator_stm32f405_can.elf")
    parser.add_argument("--only", action="append", default=[])
    args = parser.parse_args()
    SCENARIOS.update(CAN_SCENARIOS)
    unknown = [name for name in args.only if name not in SCENARIOS]
    if unknown:
        sys.exit(f"FAIL: unknown scenario {unknown}; known: {sorted(SCENARIOS)}")
    with tempfile.TemporaryDirectory() as work:
        plan_dir = os.path.join(work, "plan")
        must([os.path.join(args.build, "host/planner/rig-plan"),
              os.path.join(SOURCE, "examples/paper_task.toml"), "--out-dir", plan_dir], "rig-plan")
        plan = os.path.join(plan_dir, "plan.rtd")
        device = os.path.join(SOURCE, "examples/paper_device.toml")
        default = [n for n in SCENARIOS if n not in CAN_SCENARIOS or args.can_image]
        for name in args.only or default:
            SCENARIOS[name](args, work, plan, device)
    print("qemu_generator_test: OK")


if __name__ == "__main__":
    main()
