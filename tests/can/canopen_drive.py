#!/usr/bin/env python3
"""CiA 402 drives played by the `canopen` package (PyPI), for the runtime's master to drive.

Each node is a canopen.LocalNode built from docs/rig-drive-sim.eds: its SDO server, PDO
encoding and decoding are canopen's, not rig's. The CiA 402 state machine here is a small
independent one (written from the standard's table, not from rig_cia402.c), and the drive is
ideal: in operation enabled the position follows the target at the next SYNC.

It records what the master did (NMT commands, SDO writes and reads, controlwords) and, on
exit (no frame for --idle-exit seconds), writes it as JSON to --report. It consumes the
master's heartbeat as CiA 301 says, once 0x1016:01 names it: when it stops for the time
written there, EMCY 0x8130 and, in operation enabled, the reaction 0x6007 asks for (3: quick
stop, then per 0x605A switch on disabled), recorded as ["heartbeat_lost", ms, before, after].
"""
import argparse
import functools
import json
import logging
import sys
import threading
import time
import traceback

import can
import canopen
from canopen.sdo.exceptions import SdoAbortedError

# Statusword bits 0..6 of each state (CiA 402 table 30, the bits that matter).
SW = {"switch_on_disabled": 0x0040, "ready": 0x0021, "switched_on": 0x0023,
      "enabled": 0x0027, "quick_stop": 0x0007, "fault": 0x0008}


def loud(fn):
    """A callback that prints its exception: python-can's notifier would stop on it silently."""
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except SdoAbortedError:
            raise
        except Exception:
            traceback.print_exc()
            sys.stderr.flush()
            raise
    return wrapper


def transition(state, cw, last_cw):
    """The drive's next state for a controlword (CiA 402 table 28, device control)."""
    cmd = cw & 0x8F
    if state == "fault":
        return "switch_on_disabled" if (cw & 0x80) and not (last_cw & 0x80) else "fault"
    if (cw & 0x02) == 0:
        return "switch_on_disabled"              # disable voltage: 7, 9, 10, 12
    if (cw & 0x06) == 0x02:
        return "quick_stop" if state == "enabled" else "switch_on_disabled"  # 11 / 7, 10
    low = cmd & 0x0F
    if low in (0x06, 0x0E):                      # shutdown: 2, 6, 8
        return "ready" if state in ("switch_on_disabled", "switched_on", "enabled", "ready") else state
    if low == 0x07:                              # switch on: 3; disable operation: 5
        return "switched_on" if state in ("ready", "enabled", "switched_on") else state
    if low == 0x0F:                              # enable operation: 4, 16
        return "enabled" if state in ("switched_on", "quick_stop", "enabled") else state
    return state


class Drive:
    def __init__(self, network, node_id, eds, initial_counts, report):
        self.id = node_id
        self.node = canopen.LocalNode(node_id, eds)
        # The heartbeat producer is ours (a thread), not python-can's kernel BCM task.
        self.node.nmt.start_heartbeat = self.start_heartbeat
        self.node.nmt.stop_heartbeat = lambda: self.start_heartbeat(0)
        network.add_node(self.node)
        self.network = network
        self.state = "switch_on_disabled"
        self.mode = 0
        self.cw = 0
        self.rx_cw = None
        self.rx_target = None
        self.target = initial_counts
        self.position = initial_counts
        self.heartbeat_ms = 0
        self.heartbeat_next = 0.0
        self.nmt = 0x7F
        self.consumer_ms = 0
        self.master_seen = None   # time of the master's last heartbeat (None: not armed)
        self.abort_connection = 0
        self.quick_stop_option = 0
        self.quick_stop_decel = None  # 0x6085 as written (the EDS default until then)
        self.report = report
        self.node.add_write_callback(self.on_write)
        self.node.add_read_callback(self.on_read)
        self.node.tpdo.read(from_od=True)
        self.node.rpdo.read(from_od=True)
        self.node.rpdo[1].add_callback(self.on_rpdo)
        network.subscribe(0x000, self.on_nmt)

    def name(self):
        return f"canopen LocalNode {self.id}"

    def log(self, what):
        self.report.setdefault(str(self.id), []).append(what)

    def start_heartbeat(self, ms):
        self.heartbeat_ms = ms
        self.heartbeat_next = time.monotonic()

    @loud
    def on_nmt(self, can_id, data, timestamp):
        cmd, node = data[0], data[1]
        if node not in (0, self.id):
            return
        self.log(["nmt", cmd])
        if cmd in (0x81, 0x82):
            self.heartbeat_ms = 0 if cmd == 0x82 else self.heartbeat_ms
            self.nmt = 0x7F
            self.network.send_message(0x700 + self.id, [0x00])  # boot-up
        elif cmd == 0x01:
            self.nmt = 0x05
        elif cmd == 0x80:
            self.nmt = 0x7F
        elif cmd == 0x02:
            self.nmt = 0x04

    @loud
    def on_write(self, index, subindex, od, data):
        value = od.decode_raw(data)
        self.log(["sdo_write", index, subindex, value])
        if index == 0x6060:
            if value not in (0, 8):
                raise SdoAbortedError(0x06090030)
            self.mode = value
        elif index == 0x1017:
            self.start_heartbeat(value)
        elif index == 0x1016 and subindex == 1:
            self.consumer_ms = value & 0xFFFF
            self.master_seen = None
            self.network.subscribe(0x700 + ((value >> 16) & 0x7F), self.on_master_heartbeat)
        elif index == 0x6007:
            self.abort_connection = value
        elif index == 0x605A:
            self.quick_stop_option = value
        elif index == 0x6085:  # the quick stop's ramp, counts/s^2 (this ideal drive stops at once)
            if value == 0:
                raise SdoAbortedError(0x06090030)  # value range: no ramp would never stop
            self.quick_stop_decel = value

    @loud
    def on_read(self, index, subindex, od):
        if index == 0x1008:  # longer than 4 bytes: canopen serves it as a segmented upload
            self.log(["sdo_read", index, subindex, self.name()])
            return self.name()
        if index == 0x6061:
            self.log(["sdo_read", index, subindex, self.mode])
            return self.mode
        if index == 0x6041:
            return self.statusword()
        if index == 0x6064:
            return self.position
        return None

    @loud
    def on_rpdo(self, pdo_map):
        self.rx_cw = pdo_map["Controlword"].raw
        self.rx_target = pdo_map["Target position"].raw

    @loud
    def on_master_heartbeat(self, can_id, data, timestamp):
        self.master_seen = time.monotonic()

    def statusword(self):
        sw = SW[self.state] | 0x0200  # remote
        if self.state == "enabled" and self.mode == 8:
            sw |= 0x1000              # CSP: drive follows the command value
        return sw

    @loud
    def on_sync(self):
        if self.nmt != 0x05:
            return
        if self.rx_cw is not None:
            before = self.state
            self.state = transition(self.state, self.rx_cw, self.cw)
            if self.rx_cw != self.cw or before != self.state:
                self.log(["cw", self.rx_cw, self.rx_target, self.position, before, self.state])
            self.cw = self.rx_cw
            if self.state == "enabled" and self.mode == 8:
                self.target = self.rx_target
                self.position = self.target  # an ideal drive
            self.rx_cw = None
        tpdo = self.node.tpdo[1]
        tpdo["Statusword"].raw = self.statusword()
        tpdo["Position actual value"].raw = self.position
        tpdo.transmit()

    def poll(self, now):
        if (self.consumer_ms and self.master_seen is not None and
                now - self.master_seen > self.consumer_ms / 1000.0):
            before = self.state
            if self.state == "enabled" and self.abort_connection == 3:
                self.state = ("quick_stop" if self.quick_stop_option >= 5
                              else "switch_on_disabled")
            self.log(["heartbeat_lost", round((now - self.master_seen) * 1000), before,
                      self.state])
            self.network.send_message(0x80 + self.id, [0x30, 0x81, 0x11, 0, 0, 0, 0, 0])
            self.master_seen = None  # one event per loss
        if self.heartbeat_ms and now >= self.heartbeat_next:
            self.network.send_message(0x700 + self.id, [self.nmt])
            self.heartbeat_next = now + self.heartbeat_ms / 1000.0


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--interface", default="vcan0")
    ap.add_argument("--nodes", default="1,2,3")
    ap.add_argument("--eds", required=True)
    ap.add_argument("--counts-per-rad", type=float, default=10000.0)
    ap.add_argument("--report", required=True)
    ap.add_argument("--ready-file")
    ap.add_argument("--idle-exit", type=float, default=3.0)
    args = ap.parse_args()

    logging.basicConfig(level=logging.WARNING, stream=sys.stderr)
    network = canopen.Network()
    network.connect(interface="socketcan", channel=args.interface)
    report = {"syncs": 0}
    lock = threading.Lock()
    last_rx = [time.monotonic()]
    drives = []
    for j, n in enumerate(int(x) for x in args.nodes.split(",")):
        drives.append(Drive(network, n, args.eds, round(0.1 * j * args.counts_per_rad), report))

    @loud
    def on_sync(can_id, data, timestamp):
        with lock:
            report["syncs"] += 1
            for d in drives:
                d.on_sync()

    network.subscribe(0x080, on_sync)
    # Anything heard counts as activity (a listener on every frame the network sees).
    network.notifier.add_listener(type("Any", (can.Listener,), {
        "on_message_received": lambda self, msg: last_rx.__setitem__(0, time.monotonic())})())
    for d in drives:  # power on
        network.send_message(0x700 + d.id, [0x00])
    if args.ready_file:
        open(args.ready_file, "w").close()
    try:
        while time.monotonic() - last_rx[0] < args.idle_exit:
            now = time.monotonic()
            with lock:
                for d in drives:
                    d.poll(now)
            time.sleep(0.01)
    finally:
        for d in drives:
            report.setdefault("final", {})[str(d.id)] = {"state": d.state, "position": d.position,
                                                         "mode": d.mode,
                                                         "quick_stop_decel": d.quick_stop_decel}
        with open(args.report, "w") as f:
            json.dump(report, f, indent=1)
        network.disconnect()
    return 0


if __name__ == "__main__":
    sys.exit(main())
