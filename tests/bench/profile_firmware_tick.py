#!/usr/bin/env python3
"""Where the STM32F405 image's tick spends its instructions: a profile by function, inlined
functions by their own name, from QEMU's execution trace (netduinoplus2, -icount shift=0).
Prints figures; asserts nothing.

A rig-fixture move is flashed with a device derived from examples/paper_device.toml (as
bench_firmware_tick.py does), autostarted and played to DONE while QEMU logs every translated
block (-d in_asm) and every block it executes (-d exec,nochain) into a pipe, so nothing the
size of the trace (about 1 GB) is written. Every instruction executed between the call of
rig_runtime_tick in the tick interrupt and its return is counted, at every tick of the run
(the rest before and after the move included), and attributed to its function through
addr2line: the image must carry debug information (build it with -g, which does not change
its code: see docs/firmware.md). The simulated servo's functions (the physics stand-in, in
double on purpose) and the port's timing wrappers are counted apart.
Usage: profile_firmware_tick.py --build HOST_BUILD --image ELF [--joints N]
                                [--compensator off|pole-zero|preview-inverse] [--top K]
"""
import argparse
import bisect
import collections
import os
import re
import subprocess
import sys
import tempfile
import threading

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "firmware"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import qemu_generator_test as q  # noqa: E402  (the same boot and partition helpers)
import bench_firmware_tick as bench  # noqa: E402  (the same device)

# The simulated servo and what only it calls (its plant in double, libm's rounding), and the
# port's wrappers that time the HAL's calls. Library routines both call (memset) count as the
# runtime's.
SIMULATED_SERVO = re.compile(r"^(timed_|sim_|rig_sim_|rig_plant_|step_nonlinear|velocity_substep|"
                             r"encoder_reading|advance_one_period|__aeabi_[dc]|__.*df[0-9]|"
                             r"round$|ldexp$|scalbn$|finite$)")


def function_table(image):
    """(start, end, name) of every function symbol, sorted by start."""
    out = subprocess.run(["arm-none-eabi-nm", "-S", "-n", image], check=True,
                         capture_output=True, text=True).stdout
    table = []
    for line in out.splitlines():
        fields = line.split()
        if len(fields) == 4 and fields[2] in "tTwW":
            start = int(fields[0], 16)
            table.append((start, start + int(fields[1], 16), fields[3]))
    return sorted(table)


def call_and_return(image):
    """The address of the tick interrupt's call of rig_runtime_tick, and of its return."""
    out = subprocess.run(["arm-none-eabi-objdump", "-d", image,
                          "--disassemble=rig_port_tick_handler"], check=True,
                         capture_output=True, text=True).stdout
    lines = [line for line in out.splitlines() if re.match(r"\s+[0-9a-f]+:", line)]
    for i, line in enumerate(lines):
        if re.search(r"\bbl\s+[0-9a-f]+ <rig_runtime_tick>", line):
            return (int(line.split(":")[0], 16), int(lines[i + 1].split(":")[0], 16))
    sys.exit("profile: rig_port_tick_handler does not call rig_runtime_tick")


def count_tick_instructions(log_path, call, back):
    """Instructions executed per address inside the tick, and the number of ticks."""
    blocks, executed = {}, collections.Counter()
    current, inside, ticks = None, False, 0
    with open(log_path) as log:
        for line in log:
            if line.startswith("IN:"):
                current = None
                continue
            m = re.match(r"0x([0-9a-f]{8}):", line)
            if m:
                pc = int(m.group(1), 16)
                if current is None:
                    current = pc
                    blocks[current] = []
                blocks[current].append(pc)
                continue
            if line.startswith("Trace"):
                current = None
                m = re.search(r"\[[0-9a-f]+/([0-9a-f]+)/", line)
                if not m:
                    continue
                block = int(m.group(1), 16)
                if block == back:
                    inside = False
                    continue
                if inside:
                    executed[block] += 1
                if call in blocks.get(block, ()):
                    inside, ticks = True, ticks + 1
    per_address = collections.Counter()
    for block, times in executed.items():
        for pc in blocks[block]:
            per_address[pc] += times
    return per_address, ticks


def by_function(image, per_address):
    """Counts by the innermost function (inlined ones by their own name) of each address."""
    addresses = sorted(per_address)
    out = subprocess.run(["arm-none-eabi-addr2line", "-f", "-e", image] +
                         [f"{a:x}" for a in addresses], check=True, capture_output=True,
                         text=True).stdout.splitlines()
    table = function_table(image)
    starts = [t[0] for t in table]
    counts, symbol_of = collections.Counter(), {}
    for i, address in enumerate(addresses):
        name = out[2 * i]
        if name == "??":  # no debug information (a library routine): its symbol
            k = bisect.bisect_right(starts, address) - 1
            name = table[k][2] if k >= 0 and address < table[k][1] else f"{address:#x}"
        k = bisect.bisect_right(starts, address) - 1
        symbol_of[name] = table[k][2] if k >= 0 else name
        counts[name] += per_address[address]
    return counts, symbol_of


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--build", required=True)
    parser.add_argument("--image", required=True)
    parser.add_argument("--joints", type=int, default=6)
    parser.add_argument("--compensator", default="pole-zero")
    parser.add_argument("--top", type=int, default=30)
    args = parser.parse_args()
    info = subprocess.run(["arm-none-eabi-readelf", "-S", args.image], check=True,
                          capture_output=True, text=True).stdout
    if ".debug_line" not in info:
        sys.exit(f"profile: {args.image} has no debug information: build it with -g")
    base = os.path.join(q.SOURCE, "examples/paper_device.toml")
    with tempfile.TemporaryDirectory() as work:
        plan = os.path.join(work, "move.rtd")
        q.must([os.path.join(args.build, "host/apps/rig-fixture"), plan, "--duration", "0.5",
                "--rest", "0.05", "--start", *(["0.3"] * args.joints), "--move",
                *[f"{0.25 + 0.02 * j:.2f}" for j in range(args.joints)], "--stop-reserve"],
               "rig-fixture")
        device = os.path.join(work, "device.toml")
        with open(device, "w") as f:
            f.write(bench.device_file(base, args.joints, args.compensator, False))
        device_bin, plan_bin = q.make_partitions(args.build, device, plan,
                                                 os.path.join(work, "img"))
        log = os.path.join(work, "trace")
        os.mkfifo(log)
        call, back = call_and_return(args.image)
        result = {}
        reader = threading.Thread(target=lambda: result.update(
            zip(("counts", "ticks"), count_tick_instructions(log, call, back))))
        reader.start()
        command = ["timeout", "900", "qemu-system-arm", "-M", "netduinoplus2", "-nographic",
                   "-monitor", "none", "-semihosting-config", "enable=on,target=native",
                   "-icount", "shift=0,align=off,sleep=off", "-kernel", args.image,
                   "-serial", "file:/dev/null", "-serial", f"file:{work}/console.txt",
                   "-device", f"loader,file={device_bin},addr={q.DEVICE_RECORD_ADDRESS:#x}",
                   "-device", f"loader,file={plan_bin},addr={q.PLAN_ADDRESS:#x}",
                   "-d", "in_asm,exec,nochain", "-D", log]
        code = subprocess.run(command).returncode
        reader.join()
        if code != 0:
            sys.exit(f"profile: the image exited {code}")
    ticks = result["ticks"]
    counts, symbol_of = by_function(args.image, result["counts"])
    servo = {n: c for n, c in counts.items()
             if SIMULATED_SERVO.match(n) or SIMULATED_SERVO.match(symbol_of[n])}
    runtime = {n: c for n, c in counts.items() if n not in servo}
    print(f"{args.joints} joints, {args.compensator}: {ticks} ticks; instructions per tick "
          f"(mean over every tick of the run): runtime {sum(runtime.values()) / ticks:.0f}, "
          f"simulated servo and timing {sum(servo.values()) / ticks:.0f}")
    print("  per tick  function (runtime; inlined functions by their own name)")
    for name, c in sorted(runtime.items(), key=lambda kv: -kv[1])[:args.top]:
        print(f"  {c / ticks:8.1f}  {name}")


if __name__ == "__main__":
    main()
