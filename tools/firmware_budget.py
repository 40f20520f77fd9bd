#!/usr/bin/env python3
"""The Cortex-M build's size, RAM, stack and number-format report, checked against budgets.

Reads the cross build (tools/build-cortex-m.sh): the static libraries and the image through
arm-none-eabi-size and -nm, and the call graph with per-function stack use that GCC writes with
-fcallgraph-info=su (one .ci file per object). Prints
  - text/data/bss per library and for the image, and the largest static RAM symbols;
  - the worst-case stack depth from the tick interrupt and from main, with the path, and
    indirect calls (the HAL's function table) resolved to the HAL back-ends the image links;
  - the software double-precision routines (__aeabi_d*) reachable from the tick interrupt;
and exits 1 if the image breaks a budget below (docs/firmware.md says which are goals).
Usage: firmware_budget.py BUILD_DIR
"""
import glob
import os
import re
import subprocess
import sys

IMAGE = "firmware/ports/stm32f4/rig_generator_stm32f405.elf"
TICK_ISR = "rig_port_tick_handler"
# What the runtime calls through rig_hal_ops in this image: the simulated servo behind the
# port's timing wrappers (which call it through its table in turn).
HAL_OPS = ["timed_read_feedback", "timed_write_command", "sim_read_feedback", "sim_write_command"]
# An exception entry with an active FP context stacks 26 words (ARM DDI 0403, B1.5.7).
EXCEPTION_FRAME = 104
MAIN_STACK = 8 * 1024  # stm32f405.ld's rig_stack_size

BUDGET_FLASH = 64 * 1024  # the image's text + data
BUDGET_RAM = 64 * 1024    # data + bss, the FIFO (32 KB: 512 samples x 8 joints) included


def size_rows(paths):
    out = subprocess.run(["arm-none-eabi-size", "-t"] + paths, check=True, capture_output=True,
                         text=True).stdout.splitlines()
    return [line.split() for line in out[1:]]


def read_callgraph(build):
    stack, calls = {}, {}
    for path in glob.glob(os.path.join(build, "**", "*.ci"), recursive=True):
        with open(path) as f:
            for line in f:
                m = re.match(r'node: \{ title: "([^"]+)" label: "[^\\]*\\n[^\\]*\\n(\d+) bytes', line)
                if m:
                    stack[m.group(1)] = max(stack.get(m.group(1), 0), int(m.group(2)))
                    continue
                m = re.match(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"', line)
                if m:
                    calls.setdefault(m.group(1), set()).add(m.group(2))
    return stack, calls


def resolve(name, stack):
    """A callee as the graph names it: static functions carry their file ("path:name")."""
    if name in stack:
        return [name]
    return [title for title in stack if title.endswith(":" + name)] or [name]


def worst_path(root, stack, calls, indirect, seen=()):
    best = (0, [])
    for callee in calls.get(root, ()):
        targets = indirect if callee == "__indirect_call" else [callee]
        for target in targets:
            for node in resolve(target, stack):
                if node in seen:
                    continue  # no recursion in the firmware; a cycle would be a bug
                depth, path = worst_path(node, stack, calls, indirect, seen + (node,))
                if depth > best[0]:
                    best = (depth, path)
    return stack.get(root, 0) + best[0], [root] + best[1]


def reachable(root, calls, indirect, stack):
    todo, found = [root], set()
    while todo:
        node = todo.pop()
        if node in found:
            continue
        found.add(node)
        for callee in calls.get(node, ()):
            for target in (indirect if callee == "__indirect_call" else [callee]):
                todo.extend(resolve(target, stack))
    return found


def main():
    build = sys.argv[1]
    image = os.path.join(build, IMAGE)
    libraries = sorted(glob.glob(os.path.join(build, "**", "*.a"), recursive=True))
    print("Cortex-M4F libraries, bytes:")
    print(f"  {'text':>7} {'data':>6} {'bss':>7}  library")
    per_library = {}
    for lib in libraries:
        rows = size_rows([lib])
        total = [r for r in rows if r[-1] == "(TOTALS)"][0]
        per_library[os.path.basename(lib)] = [int(v) for v in total[:3]]
    for name, (text, data, bss) in per_library.items():
        print(f"  {text:7d} {data:6d} {bss:7d}  {name}")
    text, data, bss = [int(v) for v in size_rows([image])[0][:3]]
    flash, ram = text + data, data + bss
    print(f"image {os.path.basename(image)}: text {text}, data {data}, bss {bss}: "
          f"flash {flash} B (budget {BUDGET_FLASH}), static RAM {ram} B (budget {BUDGET_RAM})")

    symbols = subprocess.run(["arm-none-eabi-nm", "-S", "--size-sort", "-r", image], check=True,
                             capture_output=True, text=True).stdout.splitlines()
    big = [s.split() for s in symbols if len(s.split()) == 4 and s.split()[2] in "bBdD"][:6]
    print("largest static RAM: " + ", ".join(f"{n} {int(sz, 16)} B" for _, sz, _, n in big))

    stack, calls = read_callgraph(build)
    tick_depth, tick_path = worst_path(TICK_ISR, stack, calls, HAL_OPS)
    main_depth, main_path = worst_path("main", stack, calls, HAL_OPS)
    short = lambda path: " > ".join(p.split(":")[-1] for p in path)
    print(f"stack, worst case: tick interrupt {tick_depth} B + {EXCEPTION_FRAME} B exception "
          f"frame ({short(tick_path)})")
    print(f"stack, worst case: main {main_depth} B ({short(main_path)})")
    total_stack = main_depth + tick_depth + 2 * EXCEPTION_FRAME  # the USART interrupt is small
    print(f"stack, main plus a tick on top of it: {total_stack} B of {MAIN_STACK} B reserved "
          "(library leaf routines such as __aeabi_* and memcpy are not in the graph)")

    doubles = sorted(n for n in reachable(TICK_ISR, calls, HAL_OPS, stack)
                     if n.startswith("__aeabi_d") or n in ("__aeabi_i2d", "__aeabi_ui2d",
                                                           "__aeabi_f2d", "__aeabi_l2d"))
    print(f"software double routines reachable from the tick interrupt: {len(doubles)}"
          + (f" ({', '.join(doubles)})" if doubles else ""))

    failed = []
    if flash > BUDGET_FLASH:
        failed.append(f"flash {flash} > {BUDGET_FLASH}")
    if ram > BUDGET_RAM:
        failed.append(f"static RAM {ram} > {BUDGET_RAM}")
    if total_stack > MAIN_STACK:
        failed.append(f"stack {total_stack} > {MAIN_STACK}")
    if tick_depth == 0 or main_depth == 0:
        failed.append("no call graph (was the build made with -fcallgraph-info=su?)")
    if failed:
        sys.exit("firmware budget broken: " + "; ".join(failed))


if __name__ == "__main__":
    main()
