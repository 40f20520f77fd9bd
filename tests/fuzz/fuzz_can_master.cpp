// libFuzzer target: the CAN master's frame input (hal/socketcan/rig_can_master.h). The seam is
// rig_can_master_receive, where rig_can_hal hands it every frame the socket delivers. The
// input is a program run on an in-memory bus of the master and two simulated CiA 402 drives
// (rig_can_drive, as in tests/can): bus cycles (the drives answer as they would, so the
// master really comes up, streams, faults, resets and shuts down), frames of any identifier,
// flags, length and content injected between them, drives cut off or powered on again, time
// jumps, commands (NaN and huge ones among them), shut-down and reset, in any order. So any
// frame sequence reaches the master in any of its states.
//
// Besides no crash or sanitizer report, the master must keep what rig_can_master.h promises:
// the outbox never overflows; while it holds a fault every RPDO is a quick stop with the
// target where it was sent last (it never steps); a shut-down never moves the target, nor
// sends disable voltage to an axis in quick stop active before enable_timeout_ms; before OPERATIONAL an axis' target is its actual
// position; an axis ended by the shut-down is sent nothing more; feedback positions are finite.

extern "C" {
#include "rig_can_drive.h"
#include "rig_can_master.h"
#include "rig_canopen.h"
#include "rig_cia402.h"
}

#include "fuzz_program.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

namespace {

using rig::fuzz::Program;

constexpr int axes = 2;
constexpr std::uint32_t period_us = 1000;
constexpr double counts_per_rad = 10000.0;

struct Bus {
    rig_can_master master;
    rig_can_drive drive[axes];
    bool cut[axes] = {};
    std::uint64_t now_us = 0;
};

void fail(const char *what, int axis) {
    std::fprintf(stderr, "fuzz_can_master: axis %d: %s\n", axis, what);
    std::abort();
}

void to_master(Bus &bus, int a, const rig_can_outbox &out) {
    for (std::uint32_t i = 0; i < out.count; i++)
        if (!bus.cut[a])
            rig_can_master_receive(&bus.master, &out.frame[i], bus.now_us);
}

void setup(Bus &bus) {
    rig_can_master_config mc;
    std::memset(&mc, 0, sizeof mc);
    rig_can_master_config_defaults(&mc);
    mc.axis_count = axes;
    mc.period_us = period_us;
    for (int a = 0; a < axes; a++) {
        mc.axis[a].node_id = static_cast<std::uint8_t>(a + 1);
        mc.axis[a].counts_per_rad = counts_per_rad;
        mc.axis[a].quick_stop_decel = rig_can_quick_stop_decel(11.8, counts_per_rad);
        rig_can_drive_config dc{};
        dc.node_id = static_cast<std::uint8_t>(a + 1);
        dc.counts_per_rad = counts_per_rad;
        dc.kp = 23.0;
        dc.kv = 150.0;
        dc.initial_position = 0.1 * a;
        if (rig_can_drive_init(&bus.drive[a], &dc, nullptr) != 0)
            fail("the drive simulator refuses its configuration", a);
    }
    if (rig_can_master_init(&bus.master, &mc) != 0)
        fail("the master refuses its configuration", -1);
    for (int a = 0; a < axes; a++) {
        rig_can_outbox out{};
        rig_can_drive_power_on(&bus.drive[a], bus.now_us, &out);
        to_master(bus, a, out);
    }
}

// What end_cycle sent, held against the master's promises. before: the axes as they were
// when it built the frames.
void check_sent(const Bus &bus, const rig_can_outbox &out, const rig_can_axis (&before)[axes],
                bool faulted) {
    if (out.overflow != 0)
        fail("the outbox overflowed", -1);
    for (std::uint32_t i = 0; i < out.count; i++) {
        std::uint8_t node;
        std::uint16_t cw;
        std::int32_t target;
        if (rig_co_decode_rpdo(&out.frame[i], &node, &cw, &target) != RIG_CO_OK)
            continue;
        const int a = node - 1;
        if (a < 0 || a >= axes)
            fail("an RPDO to a node that is no axis", a);
        const rig_can_axis &was = before[a];
        if (was.ended)
            fail("an RPDO after the axis was ended", a);
        if (faulted && !bus.master.shutting_down &&
            (cw != RIG_CIA402_CW_QUICK_STOP || target != was.target))
            fail("a fault without a quick stop at the target sent last", a);
        if (bus.master.shutting_down && target != was.target)
            fail("a shut-down that moves the target", a);
        if (bus.master.shutting_down && cw == RIG_CIA402_CW_DISABLE_VOLTAGE &&
            rig_cia402_decode(was.statusword) == RIG_CIA402_QUICK_STOP_ACTIVE &&
            !bus.master.axis[a].quick_stop_cut)
            fail("a shut-down that cuts a quick stop before enable_timeout_ms", a);
        // A fault raised within this end_cycle (an earlier axis' enable timeout, say) sends
        // the axes after it their quick stop at the target sent last, as any fault does.
        const bool stopped_by_this_cycle = !faulted && bus.master.fault != RIG_CAN_FAULT_NONE &&
                                           cw == RIG_CIA402_CW_QUICK_STOP && target == was.target;
        if (!faulted && !bus.master.shutting_down && !bus.master.halted &&
            was.phase != RIG_CAN_AXIS_OPERATIONAL &&
            target != was.actual && !stopped_by_this_cycle)
            fail("a target other than the actual position before OPERATIONAL", a);
    }
}

void cycle(Bus &bus) {
    bus.now_us += period_us;
    rig_can_master_begin_cycle(&bus.master, bus.now_us);
    rig_hal_feedback feedback;
    std::memset(&feedback, 0, sizeof feedback);
    (void)rig_can_master_feedback(&bus.master, &feedback);
    for (int a = 0; a < axes; a++)
        if (feedback.position[a] <= RIG_POS_MIN || feedback.position[a] >= RIG_POS_MAX)
            fail("a feedback position that is not finite (saturated fixed point)", a);
    rig_can_axis before[axes];
    std::memcpy(before, bus.master.axis, sizeof before);
    const bool faulted = bus.master.fault != RIG_CAN_FAULT_NONE;
    rig_can_outbox sent{};
    rig_can_master_end_cycle(&bus.master, &sent);
    check_sent(bus, sent, before, faulted);
    // A bus is a broadcast medium: every drive sees every frame, and answers right after it.
    for (std::uint32_t i = 0; i < sent.count; i++) {
        for (int a = 0; a < axes; a++) {
            if (bus.cut[a])
                continue;
            rig_can_outbox out{};
            rig_can_drive_receive(&bus.drive[a], &sent.frame[i], bus.now_us, &out);
            to_master(bus, a, out);
        }
    }
    for (int a = 0; a < axes; a++) {
        rig_can_outbox out{};
        rig_can_drive_poll(&bus.drive[a], bus.now_us, &out);
        to_master(bus, a, out);
    }
}

// A frame the fuzzer chose, aimed at the master's COB-IDs half the time.
rig_can_frame frame_from(Program &p) {
    static const std::uint32_t functions[] = {RIG_CO_COB_NMT,   RIG_CO_COB_SYNC,   RIG_CO_COB_TPDO1,
                                              RIG_CO_COB_RPDO1, RIG_CO_COB_SDO_TX, RIG_CO_COB_SDO_RX,
                                              RIG_CO_COB_HEARTBEAT};
    rig_can_frame f{};
    const std::uint8_t how = p.byte();
    if (how & 0x80) {
        f.id = functions[(how & 0x7F) % 7] + p.byte() % 4; // nodes 0 to 3: the axes and others
    } else {
        f.id = p.u16();
        f.id |= how & 0x40 ? static_cast<std::uint32_t>(p.u16()) << 16 : 0;
    }
    f.flags = p.byte() & 0x07;
    f.len = p.byte() % (RIG_CAN_MAX_DLEN + 1);
    for (std::uint8_t i = 0; i < f.len; i++)
        f.data[i] = p.byte();
    return f;
}

// The master takes fixed-point positions (rig_position.h): the int64 extremes, which
// rig_can_pos_to_counts must saturate, far ones, and ordinary ones.
rig_pos position_from(Program &p) {
    const std::uint8_t kind = p.byte();
    switch (kind % 8) {
    case 0: return INT64_MIN;
    case 1: return INT64_MAX;
    case 2: return rig_pos_from_rad((kind & 8 ? -1 : 1) * 1e12);
    default: return rig_pos_from_rad(static_cast<std::int16_t>(p.u16()) * 1e-4);
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
    static Bus bus; // large: off the stack
    static Bus fresh; // set up once: the drives' plant discretisation is a matrix exponential
    static const bool ready = [] {
        setup(fresh);
        return true;
    }();
    (void)ready;
    bus = fresh;
    Program p{data, size};
    rig_pos command[RIG_MAX_JOINTS] = {};
    while (p.more()) {
        const std::uint8_t op = p.byte();
        switch (op % 16) {
        case 8: {
            const rig_can_frame f = frame_from(p);
            rig_can_master_receive(&bus.master, &f, bus.now_us);
            break;
        }
        case 9: bus.now_us += std::uint64_t{p.u16()} * 100u; break; // a stall, up to 6.5 s
        case 10: bus.cut[(op >> 4) % axes] = !bus.cut[(op >> 4) % axes]; break;
        case 11: rig_can_master_shut_down(&bus.master); break;
        case 12: (void)rig_can_master_reset(&bus.master); break;
        case 13:
            for (int a = 0; a < axes; a++)
                command[a] = position_from(p);
            rig_can_master_set_command(&bus.master, command);
            break;
        case 14: rig_can_master_set_command(&bus.master, nullptr); break;
        case 15: {
            rig_can_outbox out{};
            rig_can_drive_power_on(&bus.drive[(op >> 4) % axes], bus.now_us, &out);
            to_master(bus, (op >> 4) % axes, out);
            break;
        }
        case 7: // eight bus cycles (a seed's bring-up is 6 of these)
            for (int k = 0; k < 8; k++)
                cycle(bus);
            break;
        default: cycle(bus); break; // 0 to 6: one bus cycle
        }
    }
    if (std::getenv("RIG_FUZZ_TRACE")) // where a seed leads (docs/fuzzing.md, "Seeds")
        std::fprintf(stderr, "fuzz_can_master: cycle %u, ready %d, shut down %d, fault %s, axes %s %s\n",
                     bus.master.cycle, rig_can_master_ready(&bus.master),
                     rig_can_master_shut_down_done(&bus.master),
                     rig_can_fault_name(bus.master.fault),
                     rig_can_axis_phase_name(bus.master.axis[0].phase),
                     rig_can_axis_phase_name(bus.master.axis[1].phase));
    return 0;
}
