#!/usr/bin/env python3
"""The Cortex-M build's size, RAM, stack and number-format report, checked against budgets.

Reads the cross build (tools/build-cortex-m.sh): the static libraries and the two images (the
simulated servo's and the CANopen master's, firmware/ports/stm32f4/CMakeLists.txt) through
arm-none-eabi-size and -nm, and the call graph with per-function stack use that GCC writes with
-fcallgraph-info=su (one .ci file per object). Prints, for each image,
  - text/data/bss per library and for the image, and the largest static RAM symbols;
  - the worst-case stack depth from the tick interrupt and from main, with the path, and
    indirect calls (the HAL's function table) resolved to the HAL back-end the image links;
  - the software double-precision routines (__aeabi_d*) reachable from the tick interrupt;
and exits 1 if an image breaks a budget below (docs/firmware.md says which are goals), and
with --no-soft-double if any software double routine is reachable from the tick interrupt:
of the CANopen image, and of the simulated servo's image with the board's DAC/encoder
back-end in the HAL's place (REAL_BACK_END below).
Usage: firmware_budget.py BUILD_DIR [--no-soft-double]
"""
import glob
import os
import re
import subprocess
import sys

IMAGE = "firmware/ports/stm32f4/rig_generator_stm32f405.elf"
CAN_IMAGE = "firmware/ports/stm32f4/rig_generator_stm32f405_can.elf"
TICK_ISR = "rig_port_tick_handler"
# Every call through a function pointer, by the function that makes it, and what it can reach
# in this image: the runtime calls the HAL's table (the port's timing wrappers), the wrappers the
# simulated servo's. A reachable indirect call not listed here fails the report.
INDIRECT = {
    "rig_runtime_tick": ["timed_read_feedback", "timed_write_command"],
    "timed_read_feedback": ["sim_read_feedback"],
    "timed_write_command": ["sim_write_command"],
    # The plan's events switch the HAL's outputs: this image's HAL table has none (NULL).
    "rig_events_advance": [], "rig_events_end": [],
}
# The software double check (--no-soft-double) asks about the tick the image would run on a
# board: the same tick interrupt, runtime and timing wrappers, with the register-level DAC and
# encoder back-end (drivers/stm32f4_servo_hal.c, built for the part) in place of the simulated
# servo. The simulated servo is the physics stand-in of the emulator test, in double on
# purpose (eq. 4's plant, not the generator), so its functions are excluded there, and
# named: SIMULATED_SERVO. Targets written "FILE:NAME" are matched by file.
REAL_BACK_END = dict(INDIRECT, **{
    "timed_read_feedback": ["stm32f4_servo_hal.c:read_feedback"],
    "timed_write_command": ["stm32f4_servo_hal.c:write_command"],
})
SIMULATED_SERVO = ["sim_read_feedback", "sim_write_command"]
# The CANopen image (stm32f4_backend_can.c): the wrappers call the CAN HAL adapter's two
# functions (hal/socketcan/rig_can_hal.c). Its hooks are NULL on the device: rig_can_hal's
# on_send (inlined into write_command) and should_stop (bring-up), the bxCAN driver's on_write
# and on_wait (a register model's).
CAN_INDIRECT = dict(INDIRECT, **{
    "timed_read_feedback": ["rig_can_hal.c:read_feedback"],
    "timed_write_command": ["rig_can_hal.c:write_command"],
    "write_command": [], "rig_can_hal_bring_up": [], "write_reg": [], "wait_msr": [],
    "wait_bits": [],
})
# CAN1's interrupts (the bxCAN driver's service) run at the tick's priority: they never nest
# with it, so the deeper of the two counts.
CAN_ISR = "rig_port_can1_handler"
# By source file, before INDIRECT: every function of the link server (main loop only) may call
# any of the generator's byte and partition callbacks (GCC inlines its helpers into one
# another); the flash driver's only indirect call is its register model's hook, which the image
# leaves NULL.
BY_FILE = {
    "firmware/link/": ["link_read", "link_write", "link_lock", "link_unlock", "store_erase",
                       "store_write", "store_read"],
    "drivers/stm32f4_flash.c": [],
}
# The interrupts that may nest: SysTick (priority 0x40) above the USARTs (0x80), and a fault
# above both. Their stacks add up on the main stack.
USART_ISRS = ["rig_port_usart1_handler", "rig_port_usart2_handler"]
FAULT_PATH = "rig_port_fatal"
# An exception entry with an active FP context stacks 26 words, plus up to one of alignment
# padding (ARM DDI 0403, B1.5.7).
EXCEPTION_FRAME = 108
MAIN_STACK = 8 * 1024  # stm32f405.ld's rig_stack_size

BUDGET_FLASH = 64 * 1024  # the image's text + data
BUDGET_RAM = 64 * 1024    # data + bss, the FIFO (24 KB: 512 samples x 6 joints) included
# Static RAM without the sample FIFO: issue 10's budget, 16 KiB for 6 joints, excluding the
# plan and a 64-sample FIFO (the FIFO's size is the plan's stop reserve, not the runtime's).
BUDGET_RAM_WITHOUT_FIFO = 16 * 1024
# Issue 10's code budget: the CANopen image, master and bxCAN driver included.
BUDGET_FLASH_WITH_CANOPEN = 48 * 1024


def size_rows(paths):
    out = subprocess.run(["arm-none-eabi-size", "-t"] + paths, check=True, capture_output=True,
                         text=True).stdout.splitlines()
    return [line.split() for line in out[1:]]


def read_disassembly(image):
    """Stack and calls of every function from the image's code, for those GCC's graph does not
    describe (newlib and libgcc): the prologue's push/vpush/sub sp, and its bl/b.w targets."""
    text = subprocess.run(["arm-none-eabi-objdump", "-d", image], check=True,
                          capture_output=True, text=True).stdout
    stack, calls, current, prologue = {}, {}, None, 0
    for line in text.splitlines():
        m = re.match(r"^[0-9a-f]+ <([^>]+)>:$", line)
        if m:
            current, prologue = m.group(1), 0
            stack[current], calls[current] = 0, set()
            continue
        if current is None or "\t" not in line:
            continue
        fields = line.split("\t")
        op = fields[2].strip() if len(fields) > 2 else ""
        args = fields[3] if len(fields) > 3 else ""
        prologue += 1
        if prologue <= 8:
            if op.startswith("push") or op.startswith("stmdb"):
                stack[current] += 4 * len(re.findall(r"\b(r\d+|lr|ip|fp)\b", args))
            elif op.startswith("vpush"):
                regs = re.findall(r"\b([ds])(\d+)\b", args)
                if "-" in args and len(regs) == 2:
                    count = int(regs[1][1]) - int(regs[0][1]) + 1
                else:
                    count = len(regs)
                stack[current] += count * (8 if regs and regs[0][0] == "d" else 4)
            elif op.startswith("sub") and args.startswith("sp, #"):
                stack[current] += int(args.split("#")[1].split()[0], 0)
            elif op.startswith("sub") and args.startswith("sp, sp, #"):
                stack[current] += int(args.split("#")[1].split()[0], 0)
        t = re.search(r"<([^>+]+)>", args)
        if t and (op.startswith("bl") or op in ("b.w", "b")) and t.group(1) != current:
            calls[current].add(t.group(1))
    return stack, calls


def read_callgraph(build, skip=()):
    """The graph of every object in the build but those of the targets in skip (the other
    image's own objects: both define the back-end's functions)."""
    stack, calls = {}, {}
    for path in glob.glob(os.path.join(build, "**", "*.ci"), recursive=True):
        if any(f"/CMakeFiles/{target}.dir/" in path for target in skip):
            continue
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


# The 64-bit integer <-> float conversions are library routines too (the FPU's VCVT converts
# 32-bit integers only); rig_position.h says the tick uses none, and this check holds it to it.
SOFT_CONVERSIONS = {"__aeabi_l2f", "__aeabi_ul2f", "__aeabi_f2lz", "__aeabi_f2ulz",
                    "__floatdisf", "__floatundisf", "__fixsfdi", "__fixunssfdi"}


def soft_double(name):
    """libgcc's software double precision: the AEABI names (__aeabi_dadd, __aeabi_i2d,
    __aeabi_l2d, the flag-setting compares __aeabi_cdcmple, __aeabi_cdcmpeq,
    __aeabi_cdrcmple, ...) and the GCC ones they alias (__adddf3, __floatsidf, __fixdfsi,
    __extendsfdf2, ...); and the 64-bit integer to and from float conversions."""
    return bool(re.match(r"__aeabi_(d[a-z0-9]+|cd[a-z0-9]+|[a-z0-9]+2d)$", name) or
                re.match(r"__[a-z0-9]*df[a-z0-9]*$", name) or name in SOFT_CONVERSIONS)


def read_cache(build):
    values = {}
    with open(os.path.join(build, "CMakeCache.txt")) as f:
        for line in f:
            m = re.match(r"(RIG_[A-Z_]+):[A-Z]+=(.*)$", line.strip())
            if m:
                values[m.group(1)] = m.group(2)
    return values


def short(name):
    return name.split(":")[-1]


class Graph:
    """GCC's call graph where it has the function (its stack figure is exact), the disassembly
    where it has not (library routines)."""

    def __init__(self, build, image, indirect=None, skip=()):
        self.indirect = INDIRECT if indirect is None else indirect
        self.stack, self.calls = read_callgraph(build, skip)
        self.asm_stack, self.asm_calls = read_disassembly(image)
        self.by_short = {}
        for title in self.stack:
            self.by_short.setdefault(short(title), []).append(title)

    def nodes(self, name):
        if ".c:" in name and name not in self.stack:  # FILE:NAME, a static function of one file
            found = [t for t in self.stack if t.endswith("/" + name)]
            if not found:
                raise SystemExit(f"firmware budget: no call graph for {name}")
            return found
        return self.by_short.get(name, [name])

    def frame(self, node):
        if node in self.stack and (self.stack[node] or node not in self.asm_stack):
            return self.stack[node]
        return self.asm_stack.get(short(node), 0)

    def callees(self, node):
        out = []
        graph_calls = self.calls.get(node)
        if graph_calls is None:  # a library routine: what its code branches to
            return [n for c in self.asm_calls.get(short(node), ()) for n in self.nodes(c)]
        for callee in graph_calls:
            if callee == "__indirect_call":
                base = short(node).split(".")[0]  # GCC's clones: name.part.0, .constprop.0
                by_file = [t for path, t in BY_FILE.items() if path in node]
                if base.startswith("rig_link_"):  # global functions carry no file
                    by_file = [BY_FILE["firmware/link/"]]
                if by_file:
                    targets = by_file[0]
                elif base in self.indirect:
                    targets = self.indirect[base]
                else:
                    raise SystemExit(f"firmware budget: an indirect call in {short(node)} that "
                                     "tools/firmware_budget.py's INDIRECT does not resolve")
            else:
                targets = [callee]
            for target in targets:
                out.extend(self.nodes(target))
        return out

    def worst(self, root, seen=()):
        if root in seen:
            raise SystemExit("firmware budget: recursion through " +
                             " > ".join(short(n) for n in seen + (root,)))
        best = (0, [])
        for node in self.callees(root):
            depth, path = self.worst(node, seen + (root,))
            if depth > best[0]:
                best = (depth, path)
        return self.frame(root) + best[0], [root] + best[1]

    def reachable(self, root):
        todo, found = [root], set()
        while todo:
            node = todo.pop()
            if node not in found:
                found.add(node)
                todo.extend(self.callees(node))
        return found


def image_size(image, label):
    text, data, bss = [int(v) for v in size_rows([image])[0][:3]]
    print(f"image {os.path.basename(image)} ({label}): text {text}, data {data}, bss {bss}: "
          f"flash {text + data} B (budget {BUDGET_FLASH}), static RAM {data + bss} B "
          f"(budget {BUDGET_RAM})")
    return text + data, data + bss


def largest_ram(image):
    symbols = subprocess.run(["arm-none-eabi-nm", "-S", "--size-sort", "-r", image], check=True,
                             capture_output=True, text=True).stdout.splitlines()
    big = [s.split() for s in symbols if len(s.split()) == 4 and s.split()[2] in "bBdD"][:6]
    print("largest static RAM: " + ", ".join(f"{n} {int(sz, 16)} B" for _, sz, _, n in big))


def stacks(graph):
    """Worst-case depth from main, the tick and a fault, and all contexts nested."""
    path_text = lambda path: " > ".join(short(p) for p in path)
    roots = {"main": "rig_start", "tick": TICK_ISR, "fault": FAULT_PATH}
    depth = {}
    if CAN_ISR in graph.stack:  # an image with the CANopen back-end
        roots["CAN1 interrupt"] = CAN_ISR
    for what, root in roots.items():
        depth[what], path = graph.worst(root)
        print(f"stack, worst case from {root}: {depth[what]} B ({path_text(path)})")
    depth["tick"] = max(depth["tick"], depth.get("CAN1 interrupt", 0))
    usart = max(graph.worst(root)[0] for root in USART_ISRS)
    print(f"stack, worst case of the USART interrupts: {usart} B")
    # main, then a USART interrupt, the tick above it, and a fault above all: each interrupt
    # with its exception frame.
    total = depth["main"] + usart + depth["tick"] + depth["fault"] + 3 * EXCEPTION_FRAME
    print(f"stack, every context nested: {total} B of {MAIN_STACK} B reserved "
          f"({EXCEPTION_FRAME} B per exception frame; library routines from their prologues)")
    failed = []
    if total > MAIN_STACK:
        failed.append(f"stack {total} > {MAIN_STACK}")
    if depth["tick"] == 0 or depth["main"] == 0:
        failed.append("no call graph (was the build made with -fcallgraph-info=su?)")
    return failed


def soft_doubles(graph, image, needed, what):
    """The software double routines reachable from the tick interrupt, counted by entry
    address (libgcc gives one routine two names: __aeabi_dadd is __adddf3). Fails unless the
    graph reaches every function in needed, so that it cannot pass by seeing nothing."""
    reached = graph.reachable(TICK_ISR)
    for name in needed:
        if not any(n == name or short(n) == name or n.endswith("/" + name) for n in reached):
            sys.exit(f"firmware budget: the tick's call graph ({what}) does not reach {name}")
    doubles = sorted(set(short(n) for n in reached if soft_double(short(n))))
    culprits = sorted(set(short(n) for n in reached if not soft_double(short(n)) and
                          any(soft_double(short(c)) for c in graph.callees(n))))
    address = {}
    for line in subprocess.run(["arm-none-eabi-nm", image], check=True, capture_output=True,
                               text=True).stdout.splitlines():
        fields = line.split()
        if len(fields) == 3:
            address[fields[2]] = fields[0]
    routines = len(set(address.get(name, name) for name in doubles))
    print(f"software double routines reachable from the tick interrupt {what}: {routines}"
          + (f" ({', '.join(doubles)}; called by {', '.join(culprits)})" if doubles else ""))
    return reached, doubles


def main():
    build = sys.argv[1]
    no_soft_double = "--no-soft-double" in sys.argv[2:]
    image = os.path.join(build, IMAGE)
    can_image = os.path.join(build, CAN_IMAGE)
    sim_target, can_target = [os.path.basename(i)[:-4] for i in (image, can_image)]
    libraries = sorted(glob.glob(os.path.join(build, "**", "*.a"), recursive=True))
    print("Cortex-M4F libraries, bytes:")
    print(f"  {'text':>7} {'data':>6} {'bss':>7}  library")
    for lib in libraries:
        rows = size_rows([lib])
        text, data, bss = [int(v) for v in [r for r in rows if r[-1] == "(TOTALS)"][0][:3]]
        print(f"  {text:7d} {data:6d} {bss:7d}  {os.path.basename(lib)}")

    cache = read_cache(build)
    joints, fifo = int(cache["RIG_JOINTS"]), int(cache["RIG_SAMPLE_FIFO"])
    fifo_bytes = fifo * joints * 8  # a rig_pos (int64) per joint and sample (rig_runtime.sample_fifo)
    print(f"build: {joints} joints, a {fifo}-sample FIFO ({fifo_bytes} B), "
          f"{cache['RIG_TELEMETRY_RECORDS']} telemetry records")
    failed = []

    # The simulated servo's image (the emulator test's).
    print("--- the simulated servo's image")
    flash, ram = image_size(image, "simulated servo")
    ram_without_fifo = ram - fifo_bytes
    print(f"static RAM without the FIFO: {ram_without_fifo} B (budget {BUDGET_RAM_WITHOUT_FIFO})")
    largest_ram(image)
    graph = Graph(build, image, skip=[can_target])
    failed += stacks(graph)
    in_image = sorted(set(short(n) for n in graph.reachable(TICK_ISR) if soft_double(short(n))))
    print(f"software double routines reachable from the tick interrupt in this image (the "
          f"simulated servo's plant included): {len(in_image)}")
    board = Graph(build, image, REAL_BACK_END, skip=[can_target])
    reached, doubles = soft_doubles(
        board, image, ["rig_runtime_tick", "rig_playback_step", "rig_compensator_step_q",
                       "stm32f4_servo_hal.c:read_feedback", "stm32f4_servo_hal.c:write_command"],
        f"with the DAC/encoder back-end (excluded: {', '.join(SIMULATED_SERVO)})")
    if any(short(n) in SIMULATED_SERVO for n in reached):
        sys.exit("firmware budget: the board's tick still reaches the simulated servo")
    if flash > BUDGET_FLASH:
        failed.append(f"flash {flash} > {BUDGET_FLASH}")
    if ram > BUDGET_RAM:
        failed.append(f"static RAM {ram} > {BUDGET_RAM}")
    if ram_without_fifo > BUDGET_RAM_WITHOUT_FIFO:
        failed.append(f"static RAM without the FIFO {ram_without_fifo} > {BUDGET_RAM_WITHOUT_FIFO}")
    if no_soft_double and doubles:
        failed.append("software double reachable from the tick interrupt: " + ", ".join(doubles))

    # The CANopen master's image: the board's, whole (no stand-in to exclude).
    print("--- the CANopen master's image")
    can_flash, can_ram = image_size(can_image, "CANopen master on bxCAN")
    print(f"flash with the CANopen master: {can_flash} B (budget {BUDGET_FLASH_WITH_CANOPEN}, "
          f"{BUDGET_FLASH_WITH_CANOPEN - can_flash} B left)")
    print(f"static RAM without the FIFO: {can_ram - fifo_bytes} B (budget {BUDGET_RAM_WITHOUT_FIFO})")
    largest_ram(can_image)
    can_graph = Graph(build, can_image, CAN_INDIRECT, skip=[sim_target])
    failed += [f"CANopen image: {f}" for f in stacks(can_graph)]
    _, can_doubles = soft_doubles(
        can_graph, can_image,
        ["rig_runtime_tick", "rig_playback_step", "rig_compensator_step_q",
         "rig_can_hal.c:read_feedback", "rig_can_hal.c:write_command",
         "rig_can_master_feedback", "rig_can_master_end_cycle", "stm32f4_bxcan_send",
         "stm32f4_bxcan_receive"], "of the CANopen image")
    if can_flash > BUDGET_FLASH_WITH_CANOPEN:
        failed.append(f"CANopen image: flash {can_flash} > {BUDGET_FLASH_WITH_CANOPEN}")
    if can_ram > BUDGET_RAM:
        failed.append(f"CANopen image: static RAM {can_ram} > {BUDGET_RAM}")
    if can_ram - fifo_bytes > BUDGET_RAM_WITHOUT_FIFO:
        failed.append(f"CANopen image: static RAM without the FIFO {can_ram - fifo_bytes} > "
                      f"{BUDGET_RAM_WITHOUT_FIFO}")
    if no_soft_double and can_doubles:
        failed.append("software double reachable from the CANopen image's tick interrupt: " +
                      ", ".join(can_doubles))
    if failed:
        sys.exit("firmware budget broken: " + "; ".join(failed))


if __name__ == "__main__":
    main()
