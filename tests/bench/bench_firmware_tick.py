#!/usr/bin/env python3
"""Instructions per tick of the STM32F405 image, counted by QEMU (netduinoplus2, -icount
shift=0: TIM2 at prescaler 0 counts instructions exactly). Prints figures; asserts nothing.

For 3 and 6 joints and each compensator, a rig-fixture move (minimum jerk) is flashed with a
device derived from examples/paper_device.toml, autostarted and played to DONE; the image
reports the mean and the largest tick while RUNNING, and the same without the HAL's calls (the
simulated servo), which is the runtime's own cost.
Usage: bench_firmware_tick.py --build HOST_BUILD --image ELF
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "firmware"))
import qemu_generator_test as q  # noqa: E402  (the same boot and partition helpers)


def device_file(base, joints, compensator, saturation):
    with open(base) as f:
        text = f.read()
    text = re.sub(r'compensator = "[a-z-]+"', f'compensator = "{compensator}"', text)
    head, _, _ = text.partition("[[joint]]")
    sim = text[text.index("[sim]"):]
    if not saturation:
        sim = re.sub(r"accel_saturation = .*", "", sim)
    return head + "[[joint]]\n" * joints + "\n" + sim


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--build", required=True)
    parser.add_argument("--image", required=True)
    args = parser.parse_args()
    base = os.path.join(q.SOURCE, "examples/paper_device.toml")
    print("joints  compensator       servo model           runtime mean/max   tick with servo mean/max")
    with tempfile.TemporaryDirectory() as work:
        for joints in (3, 6):
            plan = os.path.join(work, f"move{joints}.rtd")
            start = ["0.3"] * joints
            move = [f"{0.2 + 0.05 * j:.2f}" for j in range(joints)]
            q.must([os.path.join(args.build, "host/apps/rig-fixture"), plan, "--duration", "1.0",
                    "--rest", "0.1", "--start", *start, "--move", *move, "--stop-reserve"],
                   "rig-fixture")
            for compensator in ("off", "pole-zero", "preview-inverse"):
                for saturation in (False, True):
                    device = os.path.join(work, "device.toml")
                    with open(device, "w") as f:
                        f.write(device_file(base, joints, compensator, saturation))
                    device_bin, plan_bin = q.make_partitions(args.build, device, plan,
                                                             os.path.join(work, "img"))
                    code, console, _ = q.boot(args.image, work, device_bin, plan_bin)
                    if code != 0:
                        sys.exit(f"bench: {joints} joints, {compensator}: exit {code}\n{console}")
                    cost = {}
                    for line in console.splitlines():
                        m = re.match(r"(tick cost while running|runtime without the HAL).*"
                                     r"mean (\d+), max (\d+)", line)
                        if m:
                            cost[m.group(1)] = (int(m.group(2)), int(m.group(3)))
                    runtime = cost["runtime without the HAL"]
                    whole = cost["tick cost while running"]
                    model = "eq. (4) + torque limit" if saturation else "eq. (4), linear"
                    print(f"{joints:6d}  {compensator:16s}  {model:22s}  {runtime[0]:7d} / "
                          f"{runtime[1]:<7d}  {whole[0]:9d} / {whole[1]}")


if __name__ == "__main__":
    main()
