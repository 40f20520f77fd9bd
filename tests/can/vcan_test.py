#!/usr/bin/env python3
"""vcan loopback integration tests of the SocketCAN back-end (ctest label `vcan`).

Runs inside tools/vm/run.sh (or directly where the host has vcan0). Each scenario runs, as
separate processes on vcan0: candump -l (recording the bus), a drive side (rig-drive-sim with
a fault injected from its command line, or canopen_drive.py) and a master side (can_play:
the runtime on the SocketCAN HAL in lockstep; or canopen_master.py). Then it checks what the
master side printed (end state, fault reason and joint, ticks to fault, the last command,
the agreement with the in-process simulation) and the candump log (identifiers, lengths, one
SYNC per tick, the start-up sequence of each node, the last command on the wire).

Lockstep is used throughout: under qemu TCG timing means nothing.
"""
import argparse
import glob
import json
import os
import re
import signal
import socket
import struct
import subprocess
import sys
import threading
import time

NODES = [1, 2, 3]
MASTER_NODE = 127  # the master's own heartbeat, 0x77F (rig_can_master_config_defaults)
CPR = 10000.0
A_MAX = 11.8       # rad/s^2: can_play's joints' limit (and the rig-play device file's)
QUICK_STOP_DECEL = int(A_MAX * CPR)  # 0x6085 from it, counts/s^2 rounded down: 118000
STALE = 3          # can_play --stale-ticks (the runtime's feedback_stale_ticks)
INJECT = 600       # drive SYNC count at which faults are injected

# name: drive-side options, can_play options, expectations
# Wall-clock timeouts under TCG: the guest stalls for over a second now and then, so the
# heartbeat consumer gets 5 s, and a lockstep wait 2 s where no answer is meant to be missing
# (each missing answer costs a whole wait, so the fault scenarios use 300 ms).
SLOW = ["--heartbeat-timeout-ms", "5000", "--lockstep-timeout-ms", "2000"]
FAST = ["--heartbeat-timeout-ms", "5000", "--lockstep-timeout-ms", "300"]
# The SYNC counter (0x1019 = 240, SYNC of DLC 1) and rig-drive-sim's echo of it, 0x2001,
# mapped third in TPDO1 (7 bytes): a reply from the wrong cycle is known.
ECHO = 0x20010008
TIMED = ["--sync-counter", "240", "--cycle-echo", hex(ECHO), "--late-limit", str(STALE)]
SCENARIOS = {
    "nominal": dict(drive=[], play=SLOW + ["--compare"], expect=dict(state="DONE", compare=True)),
    "boot_in_fault": dict(drive=["--boot-in-fault"], play=SLOW + ["--compare"],
                          expect=dict(state="DONE", compare=True, fault_reset=True)),
    "emcy": dict(drive=["--fault-node", "2", "--fault-after", str(INJECT), "--fault-code",
                        "0x2310"], play=SLOW,
                 expect=dict(state="FAULT", fault="drive fault", joint=1,
                             detail=0x032310, ticks=(1, 2), master_fault="emergency")),
    "silent": dict(drive=["--fault-node", "3", "--silent-after", str(INJECT)], play=FAST,
                   expect=dict(state="FAULT", fault="feedback missing or stale", joint=2,
                               ticks=(STALE, STALE + 1), silent=(3,), shut_down_timeouts=1)),
    "late": dict(drive=["--fault-node", "1", "--late-after", str(INJECT), "--late-cycles", "20"],
                 play=FAST, expect=dict(state="FAULT", fault="feedback missing or stale",
                                        joint=0, ticks=(STALE, STALE + 1), late=(1,))),
    "following_error": dict(drive=["--fault-node", "1", "--following-error-after", str(INJECT)],
                            play=SLOW, expect=dict(state="FAULT", fault="drive fault", joint=0,
                                                   detail_reason=5, ticks=(1, 2),
                                                 master_fault="following error")),
    "heartbeat": dict(drive=["--fault-node", "2", "--mute-heartbeat-after", str(INJECT)],
                      # 1.5 s of heartbeat timeout, ticks of at least 1 ms: 1500 ticks or more.
                      play=["--heartbeat-timeout-ms", "1500", "--lockstep-timeout-ms", "2000",
                            "--pace-us", "1000", "--samples", "6000"],
                      expect=dict(state="FAULT", fault="drive fault", joint=1,
                                  detail_reason=2, ticks=(1, 1600),
                                           master_fault="heartbeat lost")),
    # The common factory default, TPDO1 = the statusword only, event-driven: the master maps
    # it as it needs (docs/can-bus.md), and the plan plays.
    "mapping_factory_default": dict(drive=["--fault-node", "2", "--mapping",
                                           "tpdo1=0x60410010@255"],
                                    play=SLOW + ["--compare"], expect=dict(state="DONE",
                                                                           compare=True)),
    # Velocity mapped where the position must be, in verify mode: refused before anything
    # moves, naming the node, the object, the expected and the found value.
    "mapping_mismatch_verify": dict(
        drive=["--fault-node", "3", "--mapping", "tpdo1=0x60410010,0x606C0020"],
        play=SLOW + ["--pdo-mapping", "verify"],
        expect=dict(bringup="failed", verify=True,
                    startup_error="node 3 (joint 3): configuration mismatch: 0x1A00:02 expected "
                                  "0x60640020, found 0x606C0020")),
    # An EMCY without the generic-error bit (0x4210, temperature, as a warning) while the
    # drive stays enabled: counted, the plan plays on.
    "emcy_warning": dict(drive=["--fault-node", "2", "--warning-after", str(INJECT),
                                "--warning-code", "0x4210"], play=SLOW + ["--compare"],
                         expect=dict(state="DONE", compare=True, warning=(2, 0x4210))),
    "drop_and_garbage": dict(drive=["--drop-every", "20", "--garbage-every", "5"], play=FAST,
                             expect=dict(state="DONE", garbage=True, drops=True)),
    # An EMCY error (error register bit 0) while the drive stays enabled: a controlled stop
    # along the path (category 1), read from candump: the targets decelerate, then disable.
    "emcy_error": dict(drive=["--fault-node", "2", "--error-after", str(INJECT), "--error-code",
                              "0x2310"], play=SLOW + ["--after-ticks", "400"],
                       expect=dict(state="FAULT", fault="drive error", joint=1,
                                   detail=0x032310, ticks=(1, 2), master_fault="none",
                                   controlled_stop=True)),
    # A second node sending on node 1's TPDO COB-ID (a raw socket answering every SYNC).
    "cob_collision": dict(drive=[], play=SLOW, rogue=dict(cob=0x181, after=800),
                          expect=dict(state="FAULT", fault="drive fault", joint=0,
                                      detail_reason=14, master_fault="COB-ID collision",
                                      said="node 1 (joint 1): COB-ID collision: two TPDOs on "
                                           "0x181 answered one SYNC: another node sends on "
                                           "node 1's COB-ID")),
    # A drive always one cycle late, told by the echoed SYNC counter: it faults with the
    # reason after late_limit (3) replies in a row.
    "late_one_cycle": dict(drive=["--fault-node", "1", "--late-after", str(INJECT),
                                  "--late-cycles", "1"], play=FAST + TIMED,
                           expect=dict(state="FAULT", fault="drive fault", joint=0,
                                       detail_reason=15, ticks=(STALE, STALE + 1),
                                       master_fault="late replies", late=(1,), timed=True,
                                       said="node 1 (joint 1): late replies: 3 in a row "
                                            "answered an earlier SYNC (counter 1..240 echoed "
                                            "by 0x20010008)")),
}


# The rogue's TPDO: operation enabled, following, at -77777 counts (no drive of ours is there).
ROGUE_TPDO = struct.pack("<Hi", 0x1237, -77777)


def rogue_node(ifname, cob, after, stop_event):
    """A second node on the bus: from the after-th SYNC on, it answers every SYNC with a TPDO
    on cob (operation enabled, at ROGUE_TPDO's position), as a misconfigured drive would,
    until the master quick-stops the node whose COB-ID it took."""
    s = socket.socket(socket.PF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
    s.bind((ifname,))
    s.settimeout(0.2)
    syncs = 0
    fmt = "=IB3x8s"
    while not stop_event.is_set():
        try:
            frame = s.recv(16)
        except socket.timeout:
            continue
        fid, dlc, data = struct.unpack(fmt, frame)
        if fid == 0x200 + (cob & 0x7F) and dlc == 6 and data[0:2] == b"\x02\x00":
            break  # the master reacted (quick stop): the rogue falls silent, as told
        if fid == 0x080:
            syncs += 1
            if syncs >= after:
                s.send(struct.pack(fmt, cob, 6, ROGUE_TPDO + bytes(2)))
    s.close()


def report_progress(line):
    """Appends a stage line to $RIG_PROGRESS, if set: ctest shows a test's output only at its
    end, and only on failure, so tools/test.sh shows that file on the terminal as it grows."""
    path = os.environ.get("RIG_PROGRESS")
    if path:
        with open(path, "a") as f:
            f.write(line + "\n")


def parse_kv(text):
    """can_play's key=value lines: a list of dicts, one per line."""
    lines = []
    for line in text.splitlines():
        kv = dict(m.groups() for m in re.finditer(r"(\w+)=(\S+)", line))
        if kv:
            lines.append(kv)
    return lines


def parse_candump(path):
    """candump -l lines '(ts) if ID#DATA' as (ts, id, data bytes, rtr, extended)."""
    frames = []
    for line in open(path):
        m = re.match(r"\((\d+\.\d+)\)\s+\S+\s+([0-9A-Fa-f]+)#(R?)([0-9A-Fa-f]*)", line)
        if not m:
            continue
        ts, ident, rtr, data = m.groups()
        if rtr:
            data = ""  # '#R6': a remote frame of DLC 6 carries no data
        frames.append((float(ts), int(ident, 16), bytes.fromhex(data), rtr == "R",
                       len(ident) > 3))
    return frames


class Checks:
    def __init__(self, name):
        self.name = name
        self.failed = []
        self.passed = 0

    def __call__(self, what, ok, detail=""):
        if ok:
            self.passed += 1
        else:
            self.failed.append(f"{what}: {detail}")
        print(f"  {'ok  ' if ok else 'FAIL'} {what} {detail}", flush=True)
        return ok


def startup_sdo(n, verify=False, consumer_ms=350, master=127, timed=False):
    """The master's SDO requests to node n at start-up, as (command byte, index, subindex,
    data hex): the PDO mapping written the CiA 301 way (or read back, in verify mode), then
    the mode, its read-back, the period, the heartbeat, the supervision of the master:
    abort connection = quick stop, quick stop option 2, the consumer of its heartbeat; and
    the quick stop's ramp 0x6085, the joints' acceleration limit, then read back."""
    def w(index, sub, value, size):
        cmd = {1: 0x2F, 2: 0x2B, 4: 0x23}[size]
        return (cmd, index, sub, (value & ((1 << 8 * size) - 1)).to_bytes(4, "little").hex())

    def r(index, sub):
        return (0x40, index, sub, "00000000")

    reqs = [w(0x1019, 0, 240, 1)] if timed else []
    tpdo = (0x60410010, 0x60640020) + ((ECHO,) if timed else ())
    for comm, mapping, cob, entries in ((0x1400, 0x1600, 0x200 + n, (0x60400010, 0x607A0020)),
                                        (0x1800, 0x1A00, 0x180 + n, tpdo)):
        if verify:
            reqs += [r(comm, 1), r(comm, 2), r(mapping, 0)] + [
                r(mapping, k + 1) for k in range(len(entries))]
        else:
            reqs += [w(comm, 1, 0x80000000 | cob, 4), w(mapping, 0, 0, 1)] + [
                w(mapping, k + 1, e, 4) for k, e in enumerate(entries)] + [
                w(mapping, 0, len(entries), 1), w(comm, 2, 1, 1), w(comm, 1, cob, 4)]
    return reqs + [w(0x6060, 0, 8, 1), r(0x6061, 0), w(0x60C2, 1, 1, 1), w(0x60C2, 2, -3, 1),
                   w(0x1017, 0, 100, 2), w(0x6007, 0, 3, 2), w(0x605A, 0, 2, 2),
                   w(0x1016, 1, master << 16 | consumer_ms, 4), w(0x6085, 0, QUICK_STOP_DECEL, 4),
                   r(0x6085, 0)]


def split_at_sync(frames, syncs):
    """The frames up to and including the syncs-th SYNC, and those after it."""
    seen = 0
    for k, f in enumerate(frames):
        if f[1] == 0x080 and not f[3] and not f[4]:
            seen += 1
            if seen == syncs:
                return frames[:k + 1], frames[k + 1:]
    return frames, []


def check_orderly_end(c, frames, nodes, silent=(), late=(), quick_stop_cut=False):
    """The frames after the play: each node walked down (disable operation 0x0007,
    shutdown 0x0006; a node in quick stop active kept in it, 0x0002, until it leaves it by
    itself, and disable voltage 0x0000 only once it has, unless quick_stop_cut: a ramp
    longer than enable_timeout_ms), reports a disabled state in its own statusword, and is
    then sent NMT pre-operational, after which it gets no RPDO and sends no TPDO (but a node
    injected to answer late still sends its late ones)."""
    for n in nodes:
        cws, last_sw, nmt_at, after, cut = [], None, None, [], 0
        for k, (ts, fid, data, rtr, ext) in enumerate(frames):
            if rtr or ext:
                continue
            if fid == 0x000 and len(data) == 2 and data[0] == 0x80 and data[1] in (0, n):
                nmt_at = k if nmt_at is None else nmt_at
            elif fid in (0x200 + n, 0x180 + n) and nmt_at is not None:
                if not (n in late and fid == 0x180 + n):
                    after.append(f"{fid:03x}")
            elif fid == 0x200 + n and len(data) == 6:
                cws.append(int.from_bytes(data[0:2], "little"))
                if cws[-1] == 0x0000 and last_sw is not None and (last_sw & 0x6F) == 0x07:
                    cut += 1  # disable voltage in quick stop active: the ramp cut (CiA 402 12)
            elif fid == 0x180 + n and len(data) >= 2:
                last_sw = int.from_bytes(data[0:2], "little")
        c(f"node {n}: orderly end: controlwords only 0002, 0007, 0006, 0000",
          set(cws) <= {0x0002, 0x0007, 0x0006, 0x0000}, " ".join(f"{w:04x}" for w in cws))
        if not quick_stop_cut:
            c(f"node {n}: no disable voltage while it reports quick stop active", cut == 0,
              f"{cut} sent")
        disabled = last_sw is not None and ((last_sw & 0x6F) == 0x21 or (last_sw & 0x4F) == 0x40
                                            or (last_sw & 0x4F) == 0x08)
        if n in silent:
            c(f"node {n}: silent, so no statusword at the end", last_sw is None, f"{last_sw}")
        else:
            c(f"node {n}: the drive reports disabled (ready to switch on, switch on disabled or "
              f"fault)", disabled, f"statusword {last_sw:#06x}" if last_sw is not None else
              "no TPDO")
        c(f"node {n}: then NMT pre-operational, and no PDO after it",
          nmt_at is not None and not after, f"{len(after)} PDOs after")


def check_wire(c, frames, nodes, syncs_sent, garbage_allowed, expect_fault_reset, last_safe,
               verify=False, shutdown_syncs=0, silent=(), late=(), consumer_ms=350,
               timed=False):
    """The candump log: identifiers, lengths, one SYNC per tick, the start-up sequence, and
    after the play's syncs_sent SYNCs the orderly end (its shutdown_syncs SYNCs)."""
    def kind(fid):
        if fid == 0x000:
            return "nmt", None
        if fid == 0x080:
            return "sync", None
        if fid == 0x700 + MASTER_NODE:
            return "heartbeat", None
        for base, name in ((0x080, "emcy"), (0x180, "tpdo"), (0x200, "rpdo"), (0x580, "sdo_tx"),
                           (0x600, "sdo_rx"), (0x700, "heartbeat")):
            if fid - base in nodes:
                return name, fid - base
        return None, None

    lengths = {"nmt": 2, "sync": 1 if timed else 0, "emcy": 8, "tpdo": 7 if timed else 6,
               "rpdo": 6, "sdo_tx": 8, "sdo_rx": 8, "heartbeat": 1}
    master_kinds = ("nmt", "sync", "rpdo", "sdo_rx")
    bad_ids, bad_len, master_bad = [], [], []
    for ts, fid, data, rtr, ext in frames:
        k, _ = (None, None) if (rtr or ext) else kind(fid)
        if k is None:
            bad_ids.append(hex(fid))
            continue
        if len(data) != lengths[k]:
            bad_len.append(f"{fid:03x}#{data.hex()}")
            if k in master_kinds:
                master_bad.append(f"{fid:03x}#{data.hex()}")
    if garbage_allowed:
        c("master frames have the right lengths", not master_bad, str(master_bad[:5]))
        c("garbage seen on the wire (injected)", bad_ids or bad_len,
          f"{len(bad_ids)} odd ids, {len(bad_len)} odd lengths")
    else:
        c("identifiers all in the pre-defined set of the nodes", not bad_ids, str(bad_ids[:5]))
        c("lengths as the mapping says", not bad_len, str(bad_len[:5]))

    syncs = [f for f in frames if f[1] == 0x080 and not f[3] and not f[4]]
    c("one SYNC per tick", len(syncs) == syncs_sent + shutdown_syncs,
      f"{len(syncs)} on the wire, {syncs_sent} ticks + {shutdown_syncs} of the orderly end")
    frames, end = split_at_sync(frames, syncs_sent)
    check_orderly_end(c, end, nodes, silent, late)
    # Between two SYNCs the master sends at most one RPDO per node.
    counts, worst = {}, 0
    for ts, fid, data, rtr, ext in frames:
        if fid == 0x080 and not rtr and not ext:
            worst = max([worst] + list(counts.values()))
            counts = {}
        elif 0x200 < fid <= 0x27F and not rtr and not ext:
            counts[fid] = counts.get(fid, 0) + 1
    c("at most one RPDO per node per tick", worst <= 1, f"worst {worst}")

    for n in nodes:
        seq = []
        last_actual = None
        first_rpdo_target_ok = None
        cws = []
        last_rpdo = None
        for ts, fid, data, rtr, ext in frames:
            if rtr or ext:
                continue
            if fid == 0x000 and len(data) == 2 and data[1] in (0, n):
                seq.append(("nmt", data[0]))
            elif fid == 0x700 + n and data == b"\x00":
                seq.append(("boot",))
            elif fid == 0x600 + n and len(data) == 8:
                seq.append(("sdo", data[0], int.from_bytes(data[1:3], "little"), data[3],
                            data[4:8].hex()))
            elif fid == 0x580 + n and len(data) == 8:
                seq.append(("sdo_answer", data[0]))
            elif fid == 0x180 + n and len(data) == (7 if timed else 6):
                last_actual = int.from_bytes(data[2:6], "little", signed=True)
            elif fid == 0x200 + n and len(data) == 6:
                cw = int.from_bytes(data[0:2], "little")
                target = int.from_bytes(data[2:6], "little", signed=True)
                last_rpdo = (cw, target)
                if first_rpdo_target_ok is None:
                    first_rpdo_target_ok = target == last_actual
                if not cws or cws[-1][0] != cw:
                    cws.append((cw, target, last_actual))
        # NMT reset, boot-up, the SDO requests each answered, NMT start.
        i = next((k for k, s in enumerate(seq) if s == ("nmt", 0x82)), None)
        ok = i is not None
        # First the device name 0x1008, "rig-drive-sim": a segmented upload (initiate,
        # answered 0x41 with the size; segments of toggle 0 and 1, the last 6 bytes, 0x13).
        want = [("boot",), ("sdo", 0x40, 0x1008, 0, "00000000"), ("sdo_answer", 0x41),
                ("sdo", 0x60, 0, 0, "00000000"), ("sdo_answer", 0x00),
                ("sdo", 0x70, 0, 0, "00000000"), ("sdo_answer", 0x13)]
        for request in startup_sdo(n, verify, consumer_ms, timed=timed):
            want += [("sdo",) + request, ("sdo_answer", 0x43 if request[0] == 0x40 else 0x60)]
        want.append(("nmt", 0x01))
        # A read is answered with its size: 0x4F (1 byte), 0x4B (2) or 0x43 (4).
        got = seq[i + 1:i + 1 + len(want)] if ok else []
        got_cmp = [("sdo_answer", 0x43) if g[0] == "sdo_answer" and g[1] in (0x43, 0x4B, 0x4F)
                   else g for g in got]
        c(f"node {n}: NMT reset, boot-up, {'PDO mapping read back' if verify else 'PDO mapping'}"
          f" (1400/1600, 1800/1A00), 6060=8, 6061?, 60C2:01/02, 1017, 6007, 605A, 1016:01, "
          f"6085={QUICK_STOP_DECEL}, NMT start",
          got_cmp == want, "" if got_cmp == want else f"got {got[:48]}")
        walk = [cw for cw, _, _ in cws[:5]]
        want_walk = ([0x0080, 0x0006, 0x0007, 0x000F] if expect_fault_reset
                     else [0x0006, 0x0007, 0x000F])
        c(f"node {n}: controlwords {' '.join(f'{w:04x}' for w in want_walk)}",
          walk[:len(want_walk)] == want_walk, f"got {' '.join(f'{w:04x}' for w in walk)}")
        c(f"node {n}: target = actual position before enabling", first_rpdo_target_ok is True)
        if last_safe is not None:
            cw, target = last_safe[n]
            c(f"node {n}: last command on the wire is the safe one",
              last_rpdo is not None and last_rpdo[0] == cw and
              (target is None or last_rpdo[1] == target),
              f"last cw {last_rpdo[0]:04x} target {last_rpdo[1]}, want {cw:04x} {target}")


def fresh_dir(args, name):
    """OUT/name, emptied: the scenario's results."""
    d = os.path.join(args.out, name)
    os.makedirs(d, exist_ok=True)
    for old in glob.glob(os.path.join(d, "*")):
        os.remove(old)
    return d


def start(cmd, log, **kw):
    return subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, **kw)


def stop(p, sig=signal.SIGTERM, timeout=20):
    if p.poll() is None:
        p.send_signal(sig)
    try:
        p.wait(timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        p.wait()


def wait_file(path, timeout=30.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if os.path.exists(path):
            return True
        time.sleep(0.05)
    return False


def candump_start(d, ifname):
    # -r: a receive buffer large enough that candump loses nothing while the guest stalls.
    cd = subprocess.Popen(["candump", "-l", "-r", "16777216", ifname], cwd=d, stdout=subprocess.DEVNULL,
                          stderr=subprocess.DEVNULL)
    time.sleep(1.0)  # candump has no ready signal; it opens the socket at once
    return cd


def candump_stop(cd, d):
    time.sleep(1.0)  # let it read what is still queued
    stop(cd, signal.SIGINT)
    logs = sorted(glob.glob(os.path.join(d, "candump-*.log")))
    return logs[-1] if logs else None


def run_play_scenario(name, spec, args):
    c = Checks(name)
    d = fresh_dir(args, name)
    cd = candump_start(d, args.interface)
    drive_log = open(os.path.join(d, "drive.txt"), "w")
    ready = os.path.join(d, "ready")
    drive = start([args.drive_sim, "--interface", args.interface, "--nodes",
                   ",".join(map(str, NODES)), "--initial", "0,0.1,0.2", "--ready-file", ready,
                   "--log", os.path.join(d, "drive-positions.txt")] + spec["drive"], drive_log)
    if not c("drive simulator started", wait_file(ready)):
        stop(drive)
        candump_stop(cd, d)
        return c
    rogue, rogue_stop = None, threading.Event()
    if "rogue" in spec:
        rogue = threading.Thread(target=rogue_node, args=(args.interface, spec["rogue"]["cob"],
                                                          spec["rogue"]["after"], rogue_stop))
        rogue.start()
    t0 = time.monotonic()
    play = subprocess.run([args.can_play, "--interface", args.interface, "--lockstep",
                           "--stale-ticks", str(STALE), "--nodes", ",".join(map(str, NODES))]
                          + spec["play"], capture_output=True, text=True, timeout=args.timeout)
    elapsed = time.monotonic() - t0
    if rogue:
        rogue_stop.set()
        rogue.join()
    stop(drive)
    drive_log.close()
    log = candump_stop(cd, d)
    open(os.path.join(d, "play.txt"), "w").write(play.stdout + play.stderr)
    print(f"  can_play exit {play.returncode} in {elapsed:.1f} s", flush=True)
    if not c("can_play ran", play.returncode == 0, play.stderr[-500:]):
        return c
    kv = parse_kv(play.stdout)
    head = next(x for x in kv if "bringup" in x)
    res = next(x for x in kv if "state" in x)
    mst = next(x for x in kv if "master_fault_axis" in x)
    cnt = next(x for x in kv if "syncs_sent" in x)
    axes = [x for x in kv if "axis" in x and "node" in x]
    e = spec["expect"]
    c("bring-up", head["bringup"] == e.get("bringup", "ok"), f"{head['bringup']} after "
      f"{head['bringup_ticks']} ticks")
    if e.get("bringup") == "failed":
        return check_refused_start_up(c, e, play.stdout, log)
    c("each drive's name 0x1008, read by segmented upload", all(a["name"] == "rig-drive-sim"
                                                              for a in axes),
      str([a["name"] for a in axes]))
    c("end state", res["state"] == e["state"], f"{res['state']} ({res['fault']})")
    if "fault" in e:
        c("fault reason", res["fault"] == e["fault"].replace(" ", "_"), res["fault"])
        c("fault joint", int(res["joint"]) == e["joint"], res["joint"])
        if "detail" in e:
            c("fault detail", int(res["detail"], 16) == e["detail"], res["detail"])
        if "detail_reason" in e:
            c("fault detail reason", int(res["detail"], 16) >> 16 == e["detail_reason"],
              res["detail"])
        if "master_fault" in e:
            c("master fault", mst["master_fault"] == e["master_fault"].replace(" ", "_"),
              mst["master_fault"])
        if "said" in e:
            said = next((line for line in play.stdout.splitlines()
                         if line.startswith("can_play: CAN:")), "")
            c("the master's fault named with node, COB-ID or count", e["said"] in said, said)
    if "fault" in e and "ticks" in e:
        # The drive counts SYNCs from its NMT start; the runtime's tick 0 is the tick after
        # bring-up.
        ax = axes[e["joint"]]
        # Drive SYNC k goes out with master cycle start_cycle + k - 1; the runtime's tick t
        # sends master cycle bringup_ticks + 1 + t: the injected SYNC is tick
        # start_cycle + INJECT - bringup_ticks - 2, and its answer is read one tick later.
        injected_tick = int(ax["start_cycle"]) + INJECT - int(head["bringup_ticks"]) - 2
        # A category 1 stop begins in the tick that reads the event and ends in FAULT at rest.
        at = res["stopping_tick"] if e.get("controlled_stop") else res["fault_tick"]
        dt = int(at) - injected_tick
        lo, hi = e["ticks"]
        c("ticks from injection to the stop" if e.get("controlled_stop") else
          "ticks from injection to FAULT", lo <= dt <= hi, f"{dt} (allowed {lo}..{hi})")
        if e.get("controlled_stop"):
            c("the stop along the path, then FAULT", int(res["fault_tick"]) - int(at) > 20,
              f"{int(res['fault_tick']) - int(at)} ticks in STOPPING")
    if e.get("compare"):
        cmp_ = next(x for x in kv if "worst_rad" in x)
        c("positions agree with the in-process simulation",
          float(cmp_["worst_rad"]) <= float(cmp_["bound_rad"]),
          f"worst {cmp_['worst_rad']} rad at tick {cmp_['worst_tick']}, bound "
          f"{cmp_['bound_rad']} rad over {cmp_['common_ticks']} ticks")
    if e.get("garbage"):
        c("garbage counted, not acted on", int(cnt["malformed"]) + int(cnt["unexpected"]) > 0,
          f"malformed {cnt['malformed']} unexpected {cnt['unexpected']}")
    if e.get("warning"):
        n, code = e["warning"]
        ax = axes[NODES.index(n)]
        c(f"node {n}: the EMCY warning counted, not a fault",
          ax["warnings"] == "1" and int(ax["last_warning"], 16) == code,
          f"{ax['warnings']} warning(s), last {ax['last_warning']}")
    if e.get("drops"):
        c("dropped answers counted", all(int(a["missed"]) > 0 for a in axes),
          str([a["missed"] for a in axes]))
    rtts = [[int(x) for x in a["rtt_us"].split("/")[0:1] + a["rtt_us"].split("/")[2:3]] +
            [float(a["rtt_us"].split("/")[1])] for a in axes]
    c("round trip per drive timed (min <= mean <= max, from the transport's receive time)",
      all(int(a["rtt_count"]) > 0 and r[0] <= r[2] <= r[1] for a, r in zip(axes, rtts)),
      " ".join(f"node {a['node']}: {a['rtt_us']} us over {a['rtt_count']}" for a in axes))
    # The last command: after a category 0 fault (the master's or the runtime's) the drive's
    # own quick stop with the target where it was (checked on the wire: no step); after the
    # category 1 stop the runtime's hold at rest, enabled.
    last_safe = None
    if e["state"] == "FAULT":
        last_safe = {}
        for a in axes:
            n = int(a["node"])
            if e.get("controlled_stop"):
                last_safe[n] = (0x000F, int(a["hold"]))
            else:
                last_safe[n] = (0x0002, None)
            c(f"node {n}: last command sent is safe",
              int(a["last_cw"], 16) == last_safe[n][0] and
              (last_safe[n][1] is None or int(a["last_target"]) == last_safe[n][1]),
              f"cw {a['last_cw']} target {a['last_target']} actual {a['actual']} "
              f"hold {a['hold']}")
    if not c("candump log written", log is not None):
        return c
    frames = parse_candump(log)
    print(f"  candump: {len(frames)} frames", flush=True)
    if "rogue" in spec:
        # The rogue's first TPDO (ROGUE_TPDO) comes after its K-th SYNC on the wire, master
        # cycle K - 1 (it answers as fast as a python thread in the guest can); the
        # runtime's tick t sends master cycle bringup_ticks + 1 + t and reads its answers
        # in the next.
        first = next((k for k, f in enumerate(frames) if f[1] == spec["rogue"]["cob"] and
                      f[2] == ROGUE_TPDO), None)
        syncs = sum(1 for f in frames[:first or 0] if f[1] == 0x080)
        dt = int(res["fault_tick"]) - (syncs - int(head["bringup_ticks"]) - 2)
        c("ticks from the rogue's first TPDO to FAULT", first is not None and 0 <= dt <= 3,
          f"{dt} (allowed 0..3; its first TPDO after SYNC {syncs})")
    end = next(x for x in kv if "shutdown" in x)
    c("orderly end", end["shutdown"] == "ok" and end["shut_down_timeouts"] ==
      str(e.get("shut_down_timeouts", 0)) and end["quick_stop_timeouts"] == "0", str(end))
    check_wire(c, frames, NODES, int(cnt["syncs_sent"]), e.get("garbage", False),
               e.get("fault_reset", False), last_safe,
               shutdown_syncs=int(end["shutdown_syncs"]), silent=e.get("silent", ()),
               late=e.get("late", ()), consumer_ms=int(head["drive_consumer_timeout_ms"]),
               timed=e.get("timed", False))
    if e["state"] == "FAULT" and not e.get("controlled_stop"):
        check_no_step(c, frames, NODES)
    if e.get("controlled_stop"):
        check_controlled_stop(c, frames, NODES, e["joint"] + 1, e["detail"] & 0xFFFF)
    return c


def rpdos_of(frames, n):
    """Node n's RPDOs in order, as (controlword, target)."""
    return [(int.from_bytes(f[2][0:2], "little"), int.from_bytes(f[2][2:6], "little", signed=True))
            for f in frames if f[1] == 0x200 + n and len(f[2]) == 6 and not f[3] and not f[4]]


def check_no_step(c, frames, nodes):
    """After a category 0 fault each node's first quick stop (0x0002) keeps the target it was
    sent the cycle before: the commanded target does not step (it used to jump to the actual
    position, the following error, in one cycle), well within the largest step the plan took."""
    for n in nodes:
        rp = rpdos_of(frames, n)
        i = next((k for k, (cw, _) in enumerate(rp) if cw == 0x0002), None)
        if not c(f"node {n}: quick stop on the wire after the fault", i is not None and i > 0):
            continue
        step = rp[i][1] - rp[i - 1][1]
        plan_step = max((abs(b[1] - a[1]) for a, b in zip(rp[:i], rp[1:i])
                         if a[0] == b[0] == 0x000F), default=0)
        c(f"node {n}: the target does not step at the fault", step == 0,
          f"step {step} counts at the quick stop, the plan's largest step {plan_step} counts")


def check_controlled_stop(c, frames, nodes, node, code):
    """From node's EMCY error on: every node stays enabled (0x000F) along the stop, then is
    disabled (0x0007, 0x0006). Its target u never steps further in a cycle than the plan's
    own step plus what eq. (15) adds where the stop changes r's acceleration (2 a_max /
    (Kp Kv), the old quick stop jumped by the following error); and the joint (its TPDO
    positions, over 10-cycle windows) comes to rest decelerating within 1.5 a_max, no
    faster than the limit allows."""
    a_max, kp, kv, period = A_MAX, 23.0, 150.0, 1e-3
    lead = 2 * a_max / (kp * kv) * CPR
    at = next((k for k, f in enumerate(frames) if f[1] == 0x080 + node and len(f[2]) == 8 and
               int.from_bytes(f[2][0:2], "little") == code and f[2][2] & 1), None)
    if not c(f"EMCY 0x{code:04X} with the error bit from node {node} on the wire", at is not None):
        return
    for n in nodes:
        before = rpdos_of(frames[:at], n)
        plan_step = max((abs(b[1] - a[1]) for a, b in zip(before, before[1:])
                         if a[0] == b[0] == 0x000F), default=0)
        rp = rpdos_of(frames[at:], n)
        end = next((k for k, (cw, _) in enumerate(rp) if cw != 0x000F), len(rp))
        t = [x[1] for x in rp[:end]]
        steps = [abs(b - a) for a, b in zip(t, t[1:])]
        c(f"node {n}: enabled along the stop, then disabled (0007, 0006)",
          end < len(rp) and [cw for cw, _ in rp[end:end + 2]] == [0x0007, 0x0006],
          f"{end} RPDOs at 000f, then {[hex(cw) for cw, _ in rp[end:end + 2]]}")
        c(f"node {n}: the target steps no further than the plan and eq. (15)'s lead",
          steps and max(steps) <= plan_step + lead + 1,
          f"largest step {max(steps, default='-')} counts, the plan's {plan_step} + "
          f"{lead:.0f}")
        x = [int.from_bytes(f[2][2:6], "little", signed=True) for f in frames[at:]
             if f[1] == 0x180 + n and len(f[2]) == 6]
        w = 10
        v = [(x[k + w] - x[k]) / (w * period * CPR) for k in range(0, len(x) - w, w)]
        acc = [abs(b - a) / (w * period) for a, b in zip(v, v[1:])]
        # At rest: under 0.03 rad/s (3 counts in a window) from then on; the runtime holds
        # r at rest only 5 ticks before the orderly end disables the drive.
        rest = next((k for k in range(len(v)) if all(abs(u) < 0.03 for u in v[k:])), None)
        c(f"node {n}: the joint decelerates to rest within 1.5 a_max",
          v and abs(v[0]) > 0.05 and rest is not None and max(acc) <= 1.5 * a_max and
          rest * w * period >= abs(v[0]) / (1.5 * a_max),
          f"{abs(v[0]) if v else 0:.3f} rad/s at the EMCY, at rest after "
          f"{(rest or 0) * w} cycles, peak deceleration {max(acc, default=0):.1f} rad/s^2")


def check_refused_start_up(c, e, output, log):
    """A start-up the master refused: the message names node, object, expected and found;
    on the wire nothing that moves a drive (no NMT start, no RPDO) and, when verifying,
    no SDO write."""
    said = next((line for line in output.splitlines() if "start-up failed" in line), "")
    c("the refusal names node, object, expected and found", e["startup_error"] in said, said)
    if not c("candump log written", log is not None):
        return c
    frames = parse_candump(log)
    starts = [f for f in frames if f[1] == 0x000 and f[2][:1] == b"\x01"]
    rpdos = [f for f in frames if 0x200 < f[1] <= 0x27F]
    # Reads: upload requests (0x40) and the segments of the name's upload (0x60, 0x70).
    writes = [f for f in frames if 0x600 < f[1] <= 0x67F and f[2][:1] not in (b"\x40", b"\x60",
                                                                              b"\x70")]
    c("no NMT start and no RPDO on the wire", not starts and not rpdos,
      f"{len(starts)} NMT start, {len(rpdos)} RPDOs")
    if e.get("verify"):
        c("verify mode writes nothing", not writes, str([f[2].hex() for f in writes[:4]]))
    return c


def run_master_killed(args):
    """The master (can_play) killed with SIGKILL in the middle of the plan: no orderly end,
    no more heartbeat from 0x77F. Each drive's 0x1016 consumer must see it within its time:
    EMCY 0x8130 on the wire and, by 0x6007 = quick stop with 0x605A = 2, switch on disabled
    (the simulator prints each state change)."""
    name = "master_killed"
    consumer_ms = 2000
    c = Checks(name)
    d = fresh_dir(args, name)
    cd = candump_start(d, args.interface)
    drive, drive_log = start_drive_sim(c, args, d, ["0", "0.1", "0.2"], [])
    p = subprocess.Popen([args.can_play, "--interface", args.interface, "--lockstep",
                          "--lockstep-timeout-ms", "2000", "--heartbeat-timeout-ms",
                          str(consumer_ms), "--pace-us", "1000", "--samples", "8000",
                          "--nodes", ",".join(map(str, NODES))],
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    head = p.stdout.readline()
    c("can_play brought the drives up", "bringup=ok" in head, head.strip())
    time.sleep(1.0)  # playing
    p.kill()
    p.wait()
    time.sleep(consumer_ms / 1000.0 + 2.0)
    stop(drive)
    drive_log.close()
    log = candump_stop(cd, d)
    said = open(os.path.join(d, "drive.txt")).read()
    if not c("candump log written", log is not None):
        return c
    frames = parse_candump(log)
    beats = [f[0] for f in frames if f[1] == 0x700 + MASTER_NODE]
    c("the master produced its heartbeat (0x77F)", len(beats) > 5, f"{len(beats)} frames")
    if not beats:
        return c
    last = beats[-1]
    for n in NODES:
        emcy = [f[0] for f in frames if f[1] == 0x080 + n and f[2][:2] == b"\x30\x81"]
        delay = (emcy[0] - last) * 1000 if emcy else None
        c(f"node {n}: EMCY 0x8130 after the master's last heartbeat, within its 0x1016 time",
          delay is not None and consumer_ms - 20 <= delay <= consumer_ms + 500,
          f"{delay:.0f} ms (0x1016 time {consumer_ms} ms, allowed {consumer_ms - 20}.."
          f"{consumer_ms + 500})" if delay is not None else "no EMCY 0x8130")
        c(f"node {n}: quick stop, then switch on disabled (0x6007 = 3, 0x605A = 2)",
          f"node {n}: switch on disabled" in said.split("operation enabled")[-1], said[-300:])
    return c


def run_bus_off(args):
    """Bus-off as the controller reports it: an error frame (CAN_ERR_FLAG | CAN_ERR_BUSOFF,
    written from user space with cansend) in the middle of the plan. The master must take it
    as bus-off, the runtime stop with category 0 (HAL error), and the orderly end must not
    pretend: nothing can be sent on a bus-off controller (shutdown=failed)."""
    name = "bus_off"
    c = Checks(name)
    d = fresh_dir(args, name)
    cd = candump_start(d, args.interface)
    drive, drive_log = start_drive_sim(c, args, d, ["0", "0.1", "0.2"], [])
    p = subprocess.Popen([args.can_play, "--interface", args.interface, "--lockstep",
                          "--lockstep-timeout-ms", "2000", "--heartbeat-timeout-ms", "5000",
                          "--pace-us", "1000", "--samples", "8000",
                          "--nodes", ",".join(map(str, NODES))],
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    head = p.stdout.readline()
    c("can_play brought the drives up", "bringup=ok" in head, head.strip())
    time.sleep(0.5)  # playing
    sent = subprocess.run(["cansend", args.interface, "20000040#0000000000000000"],
                          capture_output=True, text=True)
    c("error frame written (cansend 20000040#...)", sent.returncode == 0, sent.stderr)
    out, _ = p.communicate(timeout=args.timeout)
    stop(drive)
    drive_log.close()
    candump_stop(cd, d)
    open(os.path.join(d, "play.txt"), "w").write(head + out)
    kv = parse_kv(out)
    res = next((x for x in kv if "state" in x), {})
    mst = next((x for x in kv if "master_fault_axis" in x), {})
    end = next((x for x in kv if "shutdown" in x), {})
    c("the master saw bus-off", mst.get("master_fault") == "bus_off", str(mst))
    c("the runtime stopped with category 0: HAL error", res.get("state") == "FAULT" and
      res.get("fault") == "HAL_error", str(res))
    c("the orderly end says it could not be done", end.get("shutdown") == "failed", str(end))
    # Master cycle k is the runtime's tick k - bringup_ticks - 1 (as in run_play_scenario).
    boot = int(dict(m.groups() for m in re.finditer(r"(\w+)=(\S+)", head))["bringup_ticks"])
    lag = int(res.get("fault_tick", -99)) - (int(mst.get("master_fault_cycle", 0)) - boot - 1)
    c("category 0 in the tick that read the error frame", lag == 0,
      f"{lag} ticks after (master cycle {mst.get('master_fault_cycle')}, runtime tick "
      f"{res.get('fault_tick')})")
    return c


def run_canopen_master(args):
    """canopen (PyPI) as master against rig-drive-sim."""
    c = Checks("canopen_master")
    d = fresh_dir(args, "canopen_master")
    cd = candump_start(d, args.interface)
    ready = os.path.join(d, "ready")
    drive_log = open(os.path.join(d, "drive.txt"), "w")
    drive = start([args.drive_sim, "--interface", args.interface, "--nodes", "4",
                   "--fault-after", "1000", "--fault-code", "0x3210", "--ready-file", ready],
                  drive_log)
    c("drive simulator started", wait_file(ready))
    here = os.path.dirname(os.path.abspath(__file__))
    m = subprocess.run([sys.executable, os.path.join(here, "canopen_master.py"), "--interface",
                        args.interface, "--node", "4", "--eds", args.eds, "--fault-after", "1000",
                        "--fault-code", "0x3210"], capture_output=True, text=True,
                       timeout=args.timeout)
    stop(drive)
    drive_log.close()
    log = candump_stop(cd, d)
    open(os.path.join(d, "master.txt"), "w").write(m.stdout + m.stderr)
    for line in m.stdout.splitlines():
        print("   ", line)
    c("canopen master: all its checks passed", m.returncode == 0, m.stderr[-800:])
    if c("candump log written", log is not None):
        frames = parse_candump(log)
        ids = {f[1] for f in frames}
        c("wire: only node 4's identifiers, SYNC and NMT",
          ids <= {0x000, 0x080, 0x084, 0x184, 0x204, 0x584, 0x604, 0x704},
          str(sorted(hex(i) for i in ids)))
        c("wire: TPDOs 6 bytes", all(len(f[2]) == 6 for f in frames if f[1] == 0x184))
        c("wire: EMCY 8 bytes: the injected 0x3210, the following error's 0x8611, each "
          "followed by its reset 0x0000",
          [f[2][:2] for f in frames if f[1] == 0x084] == [b"\x10\x32", b"\x00\x00",
                                                          b"\x11\x86", b"\x00\x00"],
          str([f[2].hex() for f in frames if f[1] == 0x084]))
        # The quick stop on the wire: from the first RPDO with 0x0002 on, the drive's TPDO
        # positions never go back, rest 2500 counts (v^2 / 2a along 0x6085) beyond the last
        # target it was sent, and its statusword then says switch on disabled.
        k = next((i for i, f in enumerate(frames) if f[1] == 0x204 and f[2][:2] == b"\x02\x00"),
                 None)
        if c("wire: the quick stop (0x0002) sent", k is not None and k > 0):
            last = next(int.from_bytes(f[2][2:6], "little", signed=True)
                        for f in reversed(frames[:k]) if f[1] == 0x204 and f[2][:2] == b"\x0f\x00")
            tp = [(int.from_bytes(f[2][0:2], "little"), int.from_bytes(f[2][2:6], "little",
                                                                          signed=True))
                  for f in frames[k:] if f[1] == 0x184 and len(f[2]) == 6]
            end = next((i for i, (sw, _) in enumerate(tp) if (sw & 0x4F) == 0x40), len(tp))
            xs = [x for _, x in tp[:end + 1]]
            c("wire: quick stop ramp, monotonic to v^2/2a beyond the last target, then "
              "switch on disabled", end < len(tp) and all(b >= a for a, b in zip(xs, xs[1:]))
              and abs(xs[-1] - (last + 2500)) <= 10,
              f"{end} TPDOs to switch on disabled, at {xs[-1] if xs else '-'}, want {last + 2500}")
    return c


def run_canopen_drive(args):
    """canopen (PyPI) as the drives of the runtime's master."""
    c = Checks("canopen_drive")
    d = fresh_dir(args, "canopen_drive")
    cd = candump_start(d, args.interface)
    ready = os.path.join(d, "ready")
    report = os.path.join(d, "report.json")
    here = os.path.dirname(os.path.abspath(__file__))
    drive_log = open(os.path.join(d, "drive.txt"), "w")
    drive = start([sys.executable, os.path.join(here, "canopen_drive.py"), "--interface",
                   args.interface, "--nodes", ",".join(map(str, NODES)), "--eds", args.eds,
                   "--report", report, "--ready-file", ready, "--idle-exit", "10"], drive_log)
    c("canopen drives started", wait_file(ready, 60))
    play = subprocess.run([args.can_play, "--interface", args.interface, "--lockstep",
                           "--lockstep-timeout-ms", "2000", "--no-plant", "--samples", "600",
                           "--startup-timeout-ms", "20000",
                           "--heartbeat-timeout-ms", "2000", "--nodes",
                           ",".join(map(str, NODES))],
                          capture_output=True, text=True, timeout=args.timeout)
    try:
        drive.wait(30)
    except subprocess.TimeoutExpired:
        stop(drive)
    drive_log.close()
    log = candump_stop(cd, d)
    open(os.path.join(d, "play.txt"), "w").write(play.stdout + play.stderr)
    kv = parse_kv(play.stdout)
    res = next((x for x in kv if "state" in x), {})
    c("runtime played the plan on canopen drives", res.get("state") == "DONE",
      f"{res} {play.stderr[-300:]}")
    if not c("report written", os.path.exists(report)):
        return c
    rep = json.load(open(report))
    for n in NODES:
        ev = rep.get(str(n), [])
        writes = [tuple(e[1:]) for e in ev if e[0] == "sdo_write"]
        mapping = []
        for comm, mp, cob, entries in ((0x1400, 0x1600, 0x200 + n, (0x60400010, 0x607A0020)),
                                       (0x1800, 0x1A00, 0x180 + n, (0x60410010, 0x60640020))):
            mapping += [(comm, 1, 0x80000000 | cob), (mp, 0, 0)] + [
                (mp, k + 1, v) for k, v in enumerate(entries)] + [(mp, 0, 2), (comm, 2, 1),
                                                                  (comm, 1, cob)]
        want = mapping + [(0x6060, 0, 8), (0x60C2, 1, 1), (0x60C2, 2, -3), (0x1017, 0, 100),
                          (0x6007, 0, 3), (0x605A, 0, 2), (0x1016, 1, MASTER_NODE << 16 | 2000),
                          (0x6085, 0, QUICK_STOP_DECEL)]
        c(f"node {n}: SDO writes: the PDO mapping (CiA 301 order), 6060=8, 60C2:01=1, "
          f"60C2:02=-3, 1017=100, 6007=3, 605A=2, 1016:01=0x007F07D0, 6085={QUICK_STOP_DECEL}",
          writes == want, str(writes))
        lost = [e for e in ev if e[0] == "heartbeat_lost"]
        c(f"node {n}: its 0x1016 consumer saw the master go (after the orderly end: EMCY only)",
          len(lost) == 1 and 2000 <= lost[0][1] <= 2300 and lost[0][3] == "ready",
          f"{lost} (0x1016 time 2000 ms)")
        c(f"node {n}: 6061 read back", any(e[0] == "sdo_read" and e[1] == 0x6061 for e in ev))
        ax = next((a for a in kv if a.get("node") == str(n) and "name" in a), {})
        c(f"node {n}: its device name 0x1008 read by segmented upload (canopen's server)",
          any(e[0] == "sdo_read" and e[1] == 0x1008 for e in ev) and
          ax.get("name") == f"canopen_LocalNode_{n}", f"name {ax.get('name')}")
        nmt = [e[1] for e in ev if e[0] == "nmt"]
        c(f"node {n}: NMT reset communication, start, and pre-operational at the end",
          nmt == [0x82, 0x01, 0x80], str(nmt))
        cws = [e for e in ev if e[0] == "cw"]
        c(f"node {n}: controlwords 0006 0007 000f", [e[1] for e in cws[:3]] == [6, 7, 15],
          str([e[1] for e in cws[:4]]))
        c(f"node {n}: target = actual when enabling", cws and all(e[2] == e[3] for e in cws[:3]),
          str([(e[2], e[3]) for e in cws[:3]]))
        fin = rep.get("final", {}).get(str(n), {})
        # can_play's plan for 600 samples: a minimum-jerk move over 500, amplitude x
        # (500/1200)^2, then rest; its last sample is the end of the move.
        scale = (500 / 1200.0) ** 2
        want = round((0.1 * (n - 1) + scale * [0.6, -0.4, 0.8][n - 1]) * CPR)
        c(f"node {n}: ends at the plan's last sample", abs(fin.get("position", 1e9) - want) <= 1,
          f"{fin.get('position')} vs {want} counts, {fin.get('state')}")
        c(f"node {n}: left disabled (ready to switch on) by the orderly end",
          fin.get("state") == "ready" and [e[1] for e in cws[-2:]] == [0x0007, 0x0006],
          f"{fin.get('state')}, last controlwords {[hex(e[1]) for e in cws[-2:]]}")
    if c("candump log written", log is not None):
        frames = parse_candump(log)
        syncs = sum(1 for f in frames if f[1] == 0x080)
        cnt = next((x for x in kv if "syncs_sent" in x), {"syncs_sent": "-1"})
        end = next((x for x in kv if "shutdown" in x), {"shutdown_syncs": "-1"})
        c("one SYNC per tick (the play's and the orderly end's)",
          syncs == int(cnt["syncs_sent"]) + int(end["shutdown_syncs"]),
          f"{syncs} vs {cnt['syncs_sent']} + {end['shutdown_syncs']}")
        c("TPDOs from canopen are 6 bytes", all(len(f[2]) == 6 for f in frames
                                               if 0x180 < f[1] <= 0x1FF))
    return c


RIG_PLAY_DEVICE = """# Written by tests/can/vcan_test.py: the paper's servo in position mode, on CAN.
[device]
robot_model = "rig-default-3r"
period_s = 0.001
output_mode = "position"
feedback_stale_ticks = 3
saturation_fault_ticks = 50

[joint_defaults]
kp = 23.0
kv = 150.0
compensator = "pole-zero"
mu1 = -60.0
mu2 = -60.0
accel_limit = {a_max}
position_min = -2.8
position_max = 2.8
following_error_limit = 0.1
start_tolerance = 0.005
volts_per_rad_s = 2.5
volts_limit = 5.0

[[joint]]
[[joint]]
[[joint]]

[sim]
encoder_counts_per_rev = 0

[can]
interface = "{ifname}"
node_ids = [1, 2, 3]
counts_per_rad = [10000.0, 10000.0, 10000.0]
heartbeat_timeout_ms = 5000
drive_consumer_timeout_ms = 5000
lockstep = true
lockstep_timeout_ms = 2000
"""


def read_csv_y(path):
    import csv
    rows = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            rows[int(row["tick"])] = (row["state"], [float(row[f"y{j}"]) for j in (1, 2, 3)])
    return rows


def run_rig_play(args, name, paper_task):
    """host/apps/rig-play --hal socketcan against rig-drive-sim, and --hal sim to compare.
    The plan: the paper task's (host/planner rig-plan on examples/paper_task.toml), or a
    rig-fixture move."""
    c = Checks(name)
    d = fresh_dir(args, name)
    rig_play = os.path.join(args.build, "host/apps/rig-play")
    fixture = os.path.join(args.build, "host/apps/rig-fixture")
    if not c("rig-play and rig-fixture built", os.path.exists(rig_play) and os.path.exists(fixture)):
        return c
    device = os.path.join(d, "device.toml")
    open(device, "w").write(RIG_PLAY_DEVICE.format(ifname=args.interface, a_max=A_MAX))
    if paper_task:
        planner = os.path.join(args.build, "host/planner/rig-plan")
        task = os.path.join(os.path.dirname(os.path.abspath(__file__)),
                            "../../examples/paper_task.toml")
        r = subprocess.run([planner, task, "--out-dir", d], capture_output=True, text=True)
        if not c("rig-plan wrote the paper task's plan", r.returncode == 0, r.stderr[-300:]):
            return c
        plan = os.path.join(d, "plan.rtd")
        with open(os.path.join(d, "plan.csv")) as f:
            f.readline()
            first = f.readline().split(",")
        start_q = [first[1], first[2], first[3]]  # full precision: within start_tolerance
    else:
        plan = os.path.join(d, "plan.td")
        start_q = ["0", "0.6", "1.2"]
        subprocess.run([fixture, plan, "--start"] + start_q, check=True, capture_output=True)
    cd = candump_start(d, args.interface)
    drive, drive_log = start_drive_sim(c, args, d, start_q, [])
    can_csv, sim_csv = os.path.join(d, "can.csv"), os.path.join(d, "sim.csv")
    p = subprocess.run([rig_play, plan, "-d", device, "--hal", "socketcan", "--fast", "-t",
                        can_csv], capture_output=True, text=True, timeout=args.timeout)
    stop(drive)
    drive_log.close()
    log = candump_stop(cd, d)
    q = subprocess.run([rig_play, plan, "-d", device, "--hal", "sim", "--fast", "-t", sim_csv],
                       capture_output=True, text=True, timeout=args.timeout)
    open(os.path.join(d, "play.txt"), "w").write(p.stdout + p.stderr + q.stdout + q.stderr)
    for line in p.stdout.splitlines():
        print("   ", line)
    c("rig-play --hal socketcan: DONE", p.returncode == 0, p.stderr[-400:])
    c("rig-play --hal sim: DONE", q.returncode == 0, q.stderr[-400:])
    if p.returncode or q.returncode:
        return c
    a, b = read_csv_y(can_csv), read_csv_y(sim_csv)
    common = sorted(set(a) & set(b))
    worst, at = 0.0, -1
    for t in common:
        for j in range(3):
            dv = abs(a[t][1][j] - b[t][1][j])
            if dv > worst:
                worst, at = dv, t
    c("rig-play: same ticks on CAN and in process", len(a) == len(b), f"{len(a)} vs {len(b)}")
    c("rig-play: positions agree with --hal sim", worst <= 1.5 / CPR,
      f"worst {worst:.3e} rad at tick {at} over {len(common)} ticks, bound {1.5 / CPR:.1e}")
    if c("candump log written", log is not None):
        frames = parse_candump(log)
        syncs = sum(1 for f in frames if f[1] == 0x080)
        c("a SYNC for every runtime tick, plus the bring-up", syncs >= len(a),
          f"{syncs} SYNCs, {len(a)} runtime ticks")
        # The device file's accel_limit (A_MAX) as each drive's quick stop ramp, through
        # rig-play's own configuration of the master (host/common/device_file.cpp).
        for n in NODES:
            ramp = [int.from_bytes(f[2][4:8], "little") for f in frames
                    if f[1] == 0x600 + n and f[2][:4] == b"\x23\x85\x60\x00"]
            c(f"rig-play: node {n}: 0x6085 = accel_limit x counts_per_rad, rounded down",
              ramp == [QUICK_STOP_DECEL], f"{ramp}, want [{QUICK_STOP_DECEL}]")
        check_orderly_end(c, frames[last_rpdo_with(frames, 0x000F) + 1:], NODES)
    c("rig-play: says the drives are disabled and pre-operational",
      "drives disabled, NMT pre-operational" in p.stderr, p.stderr[-200:])
    return c


def last_rpdo_with(frames, cw):
    """The index of the last RPDO carrying controlword cw (-1: none)."""
    return max((k for k, f in enumerate(frames) if 0x200 < f[1] <= 0x27F and len(f[2]) == 6
                and int.from_bytes(f[2][0:2], "little") == cw), default=-1)


def rig_play_inputs(args, d, more_can):
    """The device file (RIG_PLAY_DEVICE with more [can] lines) and a rig-fixture plan:
    their paths and the plan's start, as strings."""
    device = os.path.join(d, "device.toml")
    open(device, "w").write(RIG_PLAY_DEVICE.format(ifname=args.interface, a_max=A_MAX) +
                            more_can)
    plan = os.path.join(d, "plan.td")
    start_q = ["0", "0.6", "1.2"]
    subprocess.run([os.path.join(args.build, "host/apps/rig-fixture"), plan, "--start"] +
                   start_q, check=True, capture_output=True)
    return device, plan, start_q


def start_drive_sim(c, args, d, start_q, more):
    """rig-drive-sim for nodes 1..3 at start_q with more options; its output in drive.txt."""
    ready = os.path.join(d, "ready")
    log = open(os.path.join(d, "drive.txt"), "w")
    drive = start([args.drive_sim, "--interface", args.interface, "--nodes", "1,2,3",
                   "--initial", ",".join(start_q), "--ready-file", ready] + more, log)
    c("drive simulator started", wait_file(ready))
    return drive, log


def play_against_drive_sim(args, c, d, more_can, drive_args):
    """rig-play --hal socketcan on a fixture plan against rig-drive-sim (drive_args), with
    candump running: the finished process and the candump log (None if none was written)."""
    device, plan, start_q = rig_play_inputs(args, d, more_can)
    cd = candump_start(d, args.interface)
    drive, drive_log = start_drive_sim(c, args, d, start_q, drive_args)
    p = subprocess.run([os.path.join(args.build, "host/apps/rig-play"), plan, "-d", device,
                        "--hal", "socketcan", "--fast"], capture_output=True, text=True,
                       timeout=args.timeout)
    stop(drive)
    drive_log.close()
    log = candump_stop(cd, d)
    open(os.path.join(d, "play.txt"), "w").write(p.stdout + p.stderr)
    return p, log


def run_rig_play_refused(args):
    """rig-play with pdo_mapping = "verify" against a drive whose TPDO1 maps the velocity:
    exit 4 (start-up failed on the bus) with node, object, expected and found value, nothing
    moved, every drive sent NMT pre-operational."""
    name = "rig_play_mapping_refused"
    c = Checks(name)
    d = fresh_dir(args, name)
    p, log = play_against_drive_sim(args, c, d, 'pdo_mapping = "verify"\n',
                                    ["--fault-node", "2", "--mapping",
                                     "tpdo1=0x60410010,0x606C0020"])
    c("rig-play exits 4 (start-up failed on the bus)", p.returncode == 4, f"exit {p.returncode}")
    c("the message names node, object, expected and found",
      "node 2 (joint 2): configuration mismatch: 0x1A00:02 expected 0x60640020, found "
      "0x606C0020" in p.stderr, p.stderr[-300:])
    if c("candump log written", log is not None):
        frames = parse_candump(log)
        nmt = [f[2] for f in frames if f[1] == 0x000]
        c("nothing moved: no NMT start, no RPDO",
          not any(x[:1] == b"\x01" for x in nmt) and
          not any(0x200 < f[1] <= 0x27F for f in frames), str([x.hex() for x in nmt]))
        c("every node sent NMT pre-operational", all(bytes([0x80, n]) in nmt for n in NODES),
          str([x.hex() for x in nmt]))
    return c


def run_rig_play_drive_fault(args):
    """rig-play with a drive that faults in the middle of the plan (EMCY 0x2310): exit 1,
    the fault named with its node, and the orderly end on the wire: the other drives quick-
    stopped then disabled, the faulted one left in FAULT, every one NMT pre-operational."""
    name = "rig_play_drive_fault"
    c = Checks(name)
    d = fresh_dir(args, name)
    p, log = play_against_drive_sim(args, c, d, "", ["--fault-node", "2", "--fault-after", "500",
                                                     "--fault-code", "0x2310"])
    c("rig-play exits 1 (fault during motion)", p.returncode == 1, f"exit {p.returncode}")
    c("the CAN fault named with its node and EMCY code",
      "rig-play: CAN: node 2 (joint 2): emergency, detail 0x2310" in p.stdout, p.stdout[-300:])
    c("rig-play says the drives are disabled and pre-operational",
      "drives disabled, NMT pre-operational" in p.stderr, p.stderr[-200:])
    if c("candump log written", log is not None):
        frames = parse_candump(log)
        # From the fault on: the quick stops (0x0002) go on into the orderly end until each
        # drive is switch on disabled, and the faulted one's NMT comes first.
        check_orderly_end(c, frames[last_rpdo_with(frames, 0x000F) + 1:], NODES)
    return c


def run_rig_play_sigint(args):
    """Ctrl-C during the enable walk: node 3 holds in switched on (--enable-delay, a brake
    not yet released) while nodes 1 and 2 are enabled; SIGINT then. rig-play must stop the
    start-up (exit 3), never stream a target, and leave every drive disabled (its own
    statusword on the wire) and NMT pre-operational."""
    name = "rig_play_sigint_enable_walk"
    c = Checks(name)
    d = fresh_dir(args, name)
    device, plan, start_q = rig_play_inputs(args, d, "enable_timeout_ms = 120000\n")
    cd = candump_start(d, args.interface)
    drive, drive_log = start_drive_sim(c, args, d, start_q, ["--fault-node", "3",
                                                           "--enable-delay", "100000000"])
    drive_path = os.path.join(d, "drive.txt")
    p = subprocess.Popen([os.path.join(args.build, "host/apps/rig-play"), plan, "-d", device, "--hal", "socketcan", "--fast"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    end = time.monotonic() + 120
    walking = False
    while time.monotonic() < end and p.poll() is None and not walking:
        walking = "node 3: switched on" in open(drive_path).read()
        time.sleep(0.05)
    c("node 3 reached switched on in the walk", walking)
    p.send_signal(signal.SIGINT)
    try:
        out, err = p.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        p.kill()
        out, err = p.communicate()
    stop(drive)
    drive_log.close()
    log = candump_stop(cd, d)
    open(os.path.join(d, "play.txt"), "w").write(out + err)
    c("rig-play exits 3 (stopped)", p.returncode == 3, f"exit {p.returncode}: {err[-300:]}")
    c("rig-play says the start-up was stopped and the drives disabled",
      "stopped by a signal" in err and "drives disabled, NMT pre-operational" in err, err[-300:])
    if not c("candump log written", log is not None):
        return c
    frames = parse_candump(log)
    initial = {n: round(float(start_q[n - 1]) * CPR) for n in NODES}
    targets = {n: {int.from_bytes(f[2][2:6], "little", signed=True) for f in frames
                   if f[1] == 0x200 + n and len(f[2]) == 6} for n in NODES}
    c("nothing moved: every target sent is the drive's own position",
      all(targets[n] <= {initial[n], initial[n] - 1, initial[n] + 1} for n in NODES),
      str({n: sorted(t)[:3] for n, t in targets.items()}))
    check_orderly_end(c, frames[last_rpdo_with(frames, 0x000F) + 1:], NODES)
    return c


def run_rig_play_crash(args, sig):
    """rig-play streaming a plan in real time, killed mid-motion by a crash signal (sig:
    SIGSEGV or SIGABRT, sent with kill). Its crash handler (docs/can-bus.md, "The fatal path")
    must send each node an RPDO with quick stop (0x0002) and the target it was sent last (or,
    had the signal cut a cycle between its encoding and its sending, the next one: no more than
    a cycle's motion), then a SYNC, and nothing after; the process must still die by the
    signal; each drive must answer that SYNC in quick stop active and stay there (the
    consumer of the master's heartbeat, 5 s here, would have taken it to switch on disabled
    without passing quick stop active: 0x6007 = 3 with 0x605A = 2)."""
    name = f"rig_play_crash_{signal.Signals(sig).name[3:].lower()}"
    c = Checks(name)
    d = fresh_dir(args, name)
    device = os.path.join(d, "device.toml")
    open(device, "w").write(RIG_PLAY_DEVICE.format(ifname=args.interface, a_max=A_MAX))
    plan = os.path.join(d, "plan.td")
    start_q = ["0", "0.6", "1.2"]
    # 4 s of minimum-jerk motion, 1 rad for joint 1.
    subprocess.run([os.path.join(args.build, "host/apps/rig-fixture"), plan, "--start"] +
                   start_q + ["--move", "1.0", "-0.6", "0.8", "--duration", "4"], check=True,
                   capture_output=True)
    cd = candump_start(d, args.interface)
    drive, drive_log = start_drive_sim(c, args, d, start_q, [])
    # Sanitizers off the crash signals, so that the previous action the handler restores is
    # SIG_DFL and the exit is by the signal (under ASan's own SIGSEGV handler it would be an
    # ASan report and exit 1; SIGABRT is not ASan's by default).
    env = dict(os.environ)
    env["ASAN_OPTIONS"] = ":".join(filter(None, [env.get("ASAN_OPTIONS"), "handle_segv=0",
                                                  "handle_abort=0", "handle_sigbus=0"]))
    # Real time (not --fast): the plan plays at its own pace, so the signal falls mid-motion.
    p = subprocess.Popen([os.path.join(args.build, "host/apps/rig-play"), plan, "-d", device,
                          "--hal", "socketcan"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, env=env)
    said_up = []  # "rig-play: CAN: node N (joint N): name" per node, once all are enabled
    for line in p.stderr:
        said_up += [line] if "(joint" in line else []
        if len(said_up) == len(NODES):
            break
    c("rig-play brought the drives up", len(said_up) == len(NODES), "".join(said_up)[-300:])
    # The signal once node 1's target is a fifth of the way (2000 of 10000 counts), where it
    # moves fastest but one: the candump log as it grows (a guest's ticks can run well behind
    # the wall clock, so no fixed delay is mid-motion on every machine).
    start1, moved, seen = round(float(start_q[0]) * CPR), 0, 0
    end = time.monotonic() + 120
    while p.poll() is None and moved < 2000 and time.monotonic() < end:
        time.sleep(0.02)
        logs = glob.glob(os.path.join(d, "candump-*.log"))
        with open(logs[0]) as f:
            f.seek(seen)
            text = f.read()
        cut = text.rfind("\n") + 1  # whole lines only
        seen += len(text[:cut].encode())
        for m in re.finditer(r"201#0F00([0-9A-F]{8})", text[:cut]):
            moved = max(moved, abs(int.from_bytes(bytes.fromhex(m.group(1)), "little",
                                                  signed=True) - start1))
    c("rig-play still playing at the signal, mid-motion", p.poll() is None and moved >= 2000,
      f"exit {p.returncode}, node 1 {moved} counts along")
    t_signal = time.time()
    p.send_signal(sig)
    try:
        out, err = p.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        p.kill()
        out, err = p.communicate()
    time.sleep(1.0)  # the drives in quick stop active, well before their 5 s consumer
    stop(drive)
    drive_log.close()
    log = candump_stop(cd, d)
    open(os.path.join(d, "play.txt"), "w").write(out + err)
    c(f"rig-play dies by {signal.Signals(sig).name}", p.returncode == -sig,
      f"exit {p.returncode}: {err[-300:]}")
    c("rig-play says the quick stop went out", "quick stop and SYNC sent" in err, err[-300:])
    if not c("candump log written", log is not None):
        return c
    frames = parse_candump(log)
    qs = [k for k, f in enumerate(frames) if 0x200 < f[1] <= 0x27F and len(f[2]) == 6 and
          int.from_bytes(f[2][0:2], "little") == 0x0002]
    if not c("a quick stop RPDO to each node, one each",
             sorted(frames[k][1] - 0x200 for k in qs) == NODES,
             str([hex(frames[k][1]) for k in qs])):
        return c
    c("the quick stops come after the signal", frames[qs[0]][0] >= t_signal,
      f"{(frames[qs[0]][0] - t_signal) * 1000:.1f} ms after it")
    for k in qs:
        n = frames[k][1] - 0x200
        before = rpdos_of(frames[:k], n)
        stop_target = int.from_bytes(frames[k][2][2:6], "little", signed=True)
        moving = [t for cw, t in before[-11:] if cw == 0x000F]
        last_step = abs(moving[-1] - moving[-2]) if len(moving) >= 2 else 0
        c(f"node {n}: the motion was under way", len(moving) == 11 and
          abs(moving[-1] - moving[0]) >= 10, f"{moving[-1] - moving[0]} counts in the last 10 "
          f"cycles" if moving else "no RPDO")
        step = stop_target - before[-1][1] if before else None
        c(f"node {n}: the quick stop keeps the target last sent",
          step is not None and abs(step) <= last_step + 1,
          f"step {step} counts (a cycle's motion: {last_step})")
    after = frames[qs[-1] + 1:]
    syncs = [k for k, f in enumerate(after) if f[1] == 0x080]
    c("then a SYNC, and no RPDO after it", len(syncs) == 1 and
      not any(0x200 < f[1] <= 0x27F for f in after), f"{len(syncs)} SYNCs after the quick stops")
    delay = (after[syncs[0]][0] - t_signal) * 1000 if syncs else None
    # Measured 2 to 9 ms under TCG; a drive's consumer of the heartbeat (350 ms by default,
    # 5 s here) must never be what acts.
    c("the SYNC within 100 ms of the signal", delay is not None and delay < 100,
      f"{delay:.1f} ms" if delay is not None else "none")
    if syncs:
        for n in NODES:
            # The first TPDO after it may answer the cut cycle's SYNC (still operation
            # enabled); the last answers this one.
            sw = [int.from_bytes(f[2][0:2], "little") for f in after[syncs[0]:]
                  if f[1] == 0x180 + n and len(f[2]) >= 2]
            c(f"node {n}: answers that SYNC in quick stop active",
              1 <= len(sw) <= 2 and sw[-1] & 0x6F == 0x07,
              " ".join(f"0x{w:04x}" for w in sw) if sw else "no TPDO")
    said = open(os.path.join(d, "drive.txt")).read()
    for n in NODES:
        # Its states as the simulator printed them: operation enabled, then quick stop active.
        states = re.findall(rf"^node {n}: ([a-z ]+),", said, re.M)
        c(f"node {n}: the simulator has it in quick stop active after operation enabled",
          states[-2:] == ["operation enabled", "quick stop active"], str(states[-3:]))
    return c


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", required=True, help="the build directory")
    ap.add_argument("--out", help="results (default BUILD/vcan-results)")
    ap.add_argument("--interface", default="vcan0")
    ap.add_argument("--only", action="append", help="run only these scenarios")
    ap.add_argument("--timeout", type=float, default=300)
    args = ap.parse_args()
    args.out = args.out or os.path.join(args.build, "vcan-results")
    args.drive_sim = os.path.join(args.build, "hal/socketcan/rig-drive-sim")
    args.can_play = os.path.join(args.build, "tests/can/can_play")
    args.eds = os.path.join(here, "../../docs/rig-drive-sim.eds")
    os.makedirs(args.out, exist_ok=True)
    # Everything printed also goes to OUT/summary.txt: ctest shows output only on failure.
    summary = open(os.path.join(args.out, "summary.txt"), "w")

    class Tee:
        def write(self, text):
            sys.__stdout__.write(text)
            summary.write(text)

        def flush(self):
            sys.__stdout__.flush()
            summary.flush()

    sys.stdout = Tee()
    if subprocess.run(["ip", "link", "show", args.interface], capture_output=True).returncode:
        print(f"vcan_test: FAILED: no interface {args.interface}: run me under tools/vm/run.sh")
        return 1
    names = list(SCENARIOS) + ["canopen_master", "canopen_drive", "rig_play_fixture",
                               "rig_play_paper_task", "rig_play_sigint_enable_walk",
                               "rig_play_mapping_refused", "rig_play_drive_fault",
                               "master_killed", "bus_off", "rig_play_crash_segv",
                               "rig_play_crash_abrt"]
    if args.only:
        unknown = sorted(set(args.only) - set(names))
        if unknown:
            print(f"vcan_test: FAILED: no scenario {', '.join(unknown)} (there are: "
                  f"{', '.join(names)})")
            return 1
        names = [n for n in names if n in args.only]
    results = []
    for n in names:
        print(f"[{n}]", flush=True)
        t0 = time.monotonic()
        if n == "canopen_master":
            c = run_canopen_master(args)
        elif n == "canopen_drive":
            c = run_canopen_drive(args)
        elif n == "rig_play_sigint_enable_walk":
            c = run_rig_play_sigint(args)
        elif n == "rig_play_mapping_refused":
            c = run_rig_play_refused(args)
        elif n == "rig_play_drive_fault":
            c = run_rig_play_drive_fault(args)
        elif n == "master_killed":
            c = run_master_killed(args)
        elif n == "bus_off":
            c = run_bus_off(args)
        elif n == "rig_play_crash_segv":
            c = run_rig_play_crash(args, signal.SIGSEGV)
        elif n == "rig_play_crash_abrt":
            c = run_rig_play_crash(args, signal.SIGABRT)
        elif n.startswith("rig_play"):
            c = run_rig_play(args, n, n == "rig_play_paper_task")
        else:
            c = run_play_scenario(n, SCENARIOS[n], args)
        print(f"  {'PASSED' if not c.failed else 'FAILED'} ({c.passed} checks passed, "
              f"{len(c.failed)} failed, {time.monotonic() - t0:.1f} s)", flush=True)
        results.append(c)
        report_progress(f"vcan_test: [{len(results)}/{len(names)}] {n} "
                        f"{'passed' if not c.failed else 'FAILED'} in {time.monotonic() - t0:.0f} s")
    bad = [c for c in results if c.failed]
    for c in bad:
        print(f"FAILED {c.name}: " + "; ".join(c.failed))
    print(f"{len(results) - len(bad)} passed, {len(bad)} failed")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
