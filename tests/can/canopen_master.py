#!/usr/bin/env python3
"""The `canopen` package (PyPI) as the CANopen master of rig-drive-sim.

An independent master: it resets and configures each drive by SDO through the object
dictionary of docs/rig-drive-sim.eds, reads the PDO mapping back from the drive over SDO,
starts it, walks the CiA 402 state machine with canopen's PDO encoding, streams a ramp in
lockstep (RPDO, SYNC, wait for the TPDO), checks the simulated plant follows it, then checks
an SDO abort, and EMCY plus fault reset when the drive is started with --fault-after.
Then the simulator as a reference drive: its device name 0x1008 (a segmented upload, by
canopen's client); quick stop decelerating along the ramp 0x6085 from speed, then switch on
disabled (0x605A = 2); a following error over the window 0x6065 for longer than 0x6066
faulting it (EMCY 0x8611); NMT reset communication keeping the CiA 402 state and mode.
Prints one line per check and a closing 'N passed, M failed'.
"""
import argparse
import sys
import threading
import time

import canopen
from canopen.sdo.exceptions import SdoAbortedError

results = []


def check(name, ok, detail=""):
    results.append(ok)
    print(f"{'PASS' if ok else 'FAIL'} {name} {detail}", flush=True)
    return ok


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--interface", default="vcan0")
    ap.add_argument("--node", type=int, default=1)
    ap.add_argument("--eds", required=True)
    ap.add_argument("--ramp", type=int, default=300, help="cycles of the ramp")
    ap.add_argument("--fault-after", type=int, default=0,
                    help="the drive simulator's --fault-after (0: not injected)")
    ap.add_argument("--fault-code", type=lambda s: int(s, 0), default=0x5000)
    args = ap.parse_args()

    net = canopen.Network()
    net.connect(interface="socketcan", channel=args.interface)
    node = canopen.RemoteNode(args.node, args.eds)
    net.add_node(node)
    booted = threading.Event()
    states = []

    def on_heartbeat(can_id, data, ts):
        if len(data) == 1:
            states.append(data[0])
            if data[0] == 0:
                booted.set()

    net.subscribe(0x700 + args.node, on_heartbeat)
    try:
        node.nmt.send_command(0x82)  # reset communication
        check("boot-up after NMT reset communication", booted.wait(5.0))
        check("device type CiA 402 servo", node.sdo[0x1000].raw == 0x00020192,
              hex(node.sdo[0x1000].raw))
        name = node.sdo[0x1008].raw  # 13 bytes: canopen's client uploads it in segments
        check("device name 0x1008 by segmented upload", name == "rig-drive-sim", repr(name))
        check("supports CSP (0x6502 bit 7)", bool(node.sdo[0x6502].raw & 0x80))
        node.sdo["Modes of operation"].raw = 8
        check("modes of operation display = 8", node.sdo["Modes of operation display"].raw == 8)
        node.sdo["Interpolation time period"]["Interpolation time period value"].raw = 1
        node.sdo["Interpolation time period"]["Interpolation time index"].raw = -3
        node.sdo["Producer heartbeat time"].raw = 50
        try:
            node.sdo["Modes of operation"].raw = 1
            check("abort on an unsupported mode", False)
        except SdoAbortedError as e:
            check("abort on an unsupported mode", e.code == 0x06090030, hex(e.code))
        try:
            node.sdo.download(0x6041, 0, b"\x00\x00")
            check("abort on a read-only object", False)
        except SdoAbortedError as e:
            check("abort on a read-only object", e.code == 0x06010002, hex(e.code))
        try:
            node.sdo.upload(0x2000, 0)
            check("abort on a missing object", False)
        except SdoAbortedError as e:
            check("abort on a missing object", e.code == 0x06020000, hex(e.code))

        node.tpdo.read()  # the mapping as the drive reports it over SDO
        node.rpdo.read()
        t, r = node.tpdo[1], node.rpdo[1]
        check("TPDO1 mapping from the drive", t.cob_id == 0x180 + args.node and
              [v.name for v in t.map] == ["Statusword", "Position actual value"],
              f"{t.cob_id:#x} {[v.name for v in t.map]}")
        check("RPDO1 mapping from the drive", r.cob_id == 0x200 + args.node and
              [v.name for v in r.map] == ["Controlword", "Target position"],
              f"{r.cob_id:#x} {[v.name for v in r.map]}")

        # canopen writes the same mapping its own way (PdoMap.save: COB-ID bit 31, type,
        # count 0, entries, count, COB-ID valid); the drive keeps CiA 301's rules.
        t.clear()
        t.add_variable("Statusword")
        t.add_variable("Position actual value")
        t.trans_type = 1
        t.enabled = True
        t.save()
        check("TPDO1 re-mapped through canopen's PdoMap.save",
              [node.sdo.upload(0x1A00, k) for k in (0, 1, 2)] ==
              [b"\x02", (0x60410010).to_bytes(4, "little"), (0x60640020).to_bytes(4, "little")]
              and node.sdo.upload(0x1800, 1) == (0x180 + args.node).to_bytes(4, "little"))
        try:
            node.sdo.download(0x1A00, 1, (0x606C0020).to_bytes(4, "little"))
            check("abort on a mapping change while the PDO is valid", False)
        except SdoAbortedError as e:
            check("abort on a mapping change while the PDO is valid", e.code == 0x06010000,
                  hex(e.code))

        node.nmt.send_command(0x01)
        time.sleep(0.3)
        check("heartbeat reports operational", states and states[-1] == 0x05,
              f"states seen {sorted(set(states))}")

        # Our own count of TPDOs (subscribed after canopen's map, so the map is decoded by
        # the time we are called): PdoMap.wait_for_reception would miss an answer that
        # comes before it starts waiting.
        answers = threading.Condition()
        count = [0]

        def on_tpdo(can_id, data, ts):
            with answers:
                count[0] += 1
                answers.notify_all()

        net.subscribe(t.cob_id, on_tpdo)

        def cycle(cw, target):
            with answers:
                before = count[0]
            r["Controlword"].raw = cw
            r["Target position"].raw = target
            r.transmit()
            net.sync.transmit()
            with answers:
                if not answers.wait_for(lambda: count[0] > before, 5.0):
                    raise TimeoutError("no TPDO after SYNC")
            return t["Statusword"].raw, t["Position actual value"].raw

        sw, pos = cycle(0x0000, 0)
        start = pos
        walk = []
        for cw in (0x0006, 0x0007, 0x000F):
            sw, pos = cycle(cw, start)
            walk.append(sw & 0x6F)
        check("CiA 402 walk: ready, switched on, operation enabled",
              walk == [0x21, 0x23, 0x27], str([hex(w) for w in walk]))
        sw, pos = cycle(0x000F, start)
        check("target followed (bit 12) in CSP", bool(sw & 0x1000), hex(sw))

        step = 10  # counts per cycle: 1 rad/s at 10000 counts/rad and 1 ms
        for k in range(args.ramp):
            sw, pos = cycle(0x000F, start + step * k)
        lag = start + step * (args.ramp - 1) - pos
        # A type-1 loop lags a ramp by v/Kp: 10 counts/ms = 10000 counts/s over 23/s = 435.
        check("plant lags the ramp by v/Kp", abs(lag - 10000 / 23) < 30, f"lag {lag} counts")
        end = start + step * (args.ramp - 1)
        for _ in range(600):
            sw, pos = cycle(0x000F, end)
        check("plant settles on the target", abs(pos - end) <= 1, f"{pos} vs {end}")

        if args.fault_after:
            emcy = None
            for _ in range(args.fault_after + 50):
                sw, pos = cycle(0x000F, end)
                if sw & 0x08:
                    break
            try:
                emcy = node.emcy.wait(timeout=1.0) or (node.emcy.log[-1] if node.emcy.log else None)
            except Exception:
                emcy = node.emcy.log[-1] if node.emcy.log else None
            check("statusword fault bit after the injected fault", bool(sw & 0x08), hex(sw))
            check("EMCY with the injected code", emcy is not None and emcy.code == args.fault_code,
                  f"{emcy}")
            sw, pos = cycle(0x0000, pos)
            sw, pos = cycle(0x0080, pos)  # the rising edge
            check("fault reset edge: switch on disabled", (sw & 0x4F) == 0x40, hex(sw))
            check("EMCY error reset (code 0)", any(e.code == 0 for e in node.emcy.log),
                  str([hex(e.code) for e in node.emcy.log]))

        def enable(at):
            for cw in (0x0006, 0x0007, 0x000F, 0x000F):
                sw, p = cycle(cw, at)
            return sw, p

        # Quick stop from 1 rad/s along a ramp of 2 rad/s^2 (0x6085 = 20000 counts/s^2):
        # the setpoint stops v^2 / (2 a) = 2500 counts on, in v / a = 500 cycles; the plant,
        # lagging v/Kp behind, catches up without passing it; at a standstill 0x605A = 2
        # disables. (A step to where the joint was, the old quick stop, stops 435 counts
        # short, v/Kp, and overshoots.)
        sw, pos = enable(pos)
        check("enabled again for the reference-drive checks", (sw & 0x6F) == 0x27, hex(sw))
        node.sdo[0x6085].raw = 20000
        base = pos
        for k in range(300):
            sw, pos = cycle(0x000F, base + step * k)
        last_target = base + step * 299
        states, track = [], []
        for k in range(900):
            sw, pos = cycle(0x0002, last_target)
            states.append(sw & 0x6F)
            track.append(pos)
        ramp = sum(1 for s in states if s == 0x07)  # quick stop active
        final, peak = track[-1], max(track)
        want = last_target + 2500
        check("quick stop: in quick stop active for the ramp (v/a = 500 cycles) and the "
              "joint's settling", 500 <= ramp < 900, f"{ramp} cycles in quick stop active")
        check("quick stop: stops v^2/(2a) beyond the last target (the ramp's 2 rad/s^2), "
              "without overshoot", abs(final - want) <= 10 and peak <= final + 2,
              f"rest at {final}, want {want}; peak {peak}")
        check("quick stop option 2: then switch on disabled", (sw & 0x4F) == 0x40, hex(sw))

        # Following error: window 200 counts for 10 ms; a step of 5000 counts leaves the
        # plant far behind at once: bit 13 and FAULT after 10 ms, EMCY 0x8611.
        sw, pos = enable(pos)
        node.sdo[0x6065].raw = 200
        node.sdo[0x6066].raw = 10
        emcys = len(node.emcy.log)
        faulted = None
        for k in range(40):
            sw, p = cycle(0x000F, pos + 5000)
            if sw & 0x08:
                faulted = k + 1
                break
        time.sleep(0.1)
        codes = [e.code for e in node.emcy.log[emcys:]]
        check("following error over 0x6065 for longer than 0x6066: FAULT after 10 cycles",
              faulted is not None and 10 <= faulted <= 12, f"after {faulted} cycles")
        check("following error: EMCY 0x8611", 0x8611 in codes, str([hex(c) for c in codes]))
        node.sdo[0x6065].raw = 0xFFFFFFFF
        sw, pos = cycle(0x0000, p)
        sw, pos = cycle(0x0080, pos)

        # NMT reset communication resets the communication objects, not the application:
        # the drive stays in operation enabled, in CSP.
        sw, pos = enable(pos)
        booted.clear()
        node.nmt.send_command(0x82)
        check("NMT reset communication: boot-up", booted.wait(5.0))
        sw = node.sdo[0x6041].raw
        check("NMT reset communication keeps the CiA 402 state (operation enabled)",
              (sw & 0x6F) == 0x27, hex(sw))
        check("NMT reset communication keeps the mode (CSP)", node.sdo[0x6061].raw == 8)
        check("NMT reset communication resets 0x1017", node.sdo[0x1017].raw == 0)
    except Exception as e:  # noqa: BLE001 - a failed check, not a crash of the harness
        check("no exception", False, repr(e))
    finally:
        net.disconnect()
    passed = sum(results)
    print(f"{passed} passed, {len(results) - passed} failed")
    return 0 if passed == len(results) and results else 1


if __name__ == "__main__":
    sys.exit(main())
