// libFuzzer target: the serial link's decoder and server (firmware/link), the device side,
// with the runtime on the simulated servos behind it and a RAM plan partition, as in
// tests/link/test_link_server.c. The input is a program: raw bytes onto the line (the decoder
// on its own: COBS, CRC, lengths), command frames the fuzzer fills in (type, sequence, payload)
// encoded with a valid CRC and sometimes one byte damaged after it, the upload of a real plan
// (a fuzzer-chosen byte of it changed, the commit CRC matching what was sent, so the reader
// and the plan check decide), and runtime ticks. So every command reaches the server in every
// state of the runtime and of the plan partition.
//
// Besides no crash or sanitizer report: every byte the server sends must decode on the host
// side as a status, a refusal or a telemetry record of the right length, and the runtime is
// never armed, running, holding or stopping without a plan the server has checked whole.

extern "C" {
#include "rig_crc32.h"
#include "rig_link_server.h"
#include "rig_playback.h"
#include "rig_sim_hal.h"
#include "rig_taught_data.h"
}

#include "fuzz_program.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace {

using rig::fuzz::Program;

constexpr int joints = 3;
constexpr std::uint32_t samples = 100;
constexpr double period = 0.001;

void fail(const char *what) {
    std::fprintf(stderr, "fuzz_link: %s\n", what);
    std::abort();
}

// Plain C state only, so that one set up once can be copied over the one in use (the servo
// model's discretisation, a matrix exponential, would otherwise be half of every input's time).
// Its pointers (the runtime's HAL, the server's runtime) point into the one static instance.
struct Device {
    rig_sim sim;
    rig_runtime rt;
    rig_device_config device;
    rig_link_server server;
    std::uint8_t partition[16384];
    rig_link_decoder host; // device -> host
};

Device *the; // the io and store callbacks' context
std::vector<std::uint8_t> line; // host -> device, not yet read
std::size_t line_at = 0;

std::size_t io_read(void *, std::uint8_t *data, std::size_t size) {
    std::size_t n = line.size() - line_at;
    n = n < size ? n : size;
    if (n > 0)
        std::memcpy(data, line.data() + line_at, n);
    line_at += n;
    return n;
}

// The host's side: everything the device sends must decode as one of its replies.
std::size_t io_write(void *, const std::uint8_t *data, std::size_t size) {
    std::size_t taken = size < 40 ? size : 40; // a few bytes at a time, as a USART ring takes
    for (std::size_t at = 0; at < taken;) {
        rig_link_frame frame;
        rig_link_reason reason;
        std::uint32_t detail;
        std::size_t used = 0;
        rig_link_decode_result r =
            rig_link_decoder_feed(&the->host, data + at, taken - at, &used, &frame, &reason, &detail);
        at += used;
        if (r == RIG_LINK_DECODE_REFUSED)
            fail("the device sent a frame the host cannot decode");
        if (r == RIG_LINK_DECODE_FRAME) {
            rig_link_status status;
            rig_link_refusal refusal;
            rig_telemetry_record record;
            std::uint16_t count;
            if (rig_link_get_status(&frame, &status) != 0 && rig_link_get_refusal(&frame, &refusal) != 0 &&
                rig_link_get_telemetry(&frame, &record, &count) != 0)
                fail("the device sent a frame that is no status, refusal or telemetry");
        }
    }
    return taken;
}

int store_erase(void *) {
    std::memset(the->partition, 0xFF, sizeof the->partition);
    return 0;
}

int store_write(void *, std::uint32_t offset, const std::uint8_t *data, std::uint32_t size) {
    std::memcpy(the->partition + offset, data, size);
    return 0;
}

int store_read(void *, std::uint32_t offset, std::uint8_t *data, std::uint32_t size) {
    std::memcpy(data, the->partition + offset, size);
    return 0;
}

double plan_position(std::uint32_t k, int j) {
    // A smooth 0.08 s move of 0.01 rad (9.0 rad/s^2 at most, within 11.8), then rest.
    const double s = std::fmin(1.0, k / 80.0);
    return 0.1 * j + 0.01 * s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
}

// The plan a host would upload: version 2, in blocks of 16, with its stop reserve.
const std::vector<std::uint8_t> &good_plan() {
    static const std::vector<std::uint8_t> bytes = [] {
        std::vector<double> q(samples * joints);
        for (std::uint32_t k = 0; k < samples; k++)
            for (int j = 0; j < joints; j++)
                q[k * joints + j] = plan_position(k, j);
        double limits[joints] = {11.8, 11.8, 11.8};
        rig_td_header h{};
        h.format_version = 2;
        h.joint_count = joints;
        h.period_ns = 1000000u;
        h.sample_count = samples;
        h.block_samples = 16;
        h.stop_samples = rig_playback_stop_need(q.data(), samples, joints, period, limits,
                                                RIG_PLAYBACK_GENTLE_STOP)
                             .samples_ahead;
        for (int j = 0; j < joints; j++)
            h.accel_limit[j] = limits[j];
        std::strcpy(h.robot_model, "test-arm");
        std::strcpy(h.planner, "fuzz");
        std::vector<std::uint8_t> out(RIG_TD_HEADER_SIZE);
        rig_td_writer w;
        if (rig_td_writer_begin(&w, &h, out.data()) != RIG_TD_HEADER)
            fail("the writer refuses the plan's header");
        std::uint8_t piece[RIG_TD_WRITER_SAMPLE_MAX(joints)];
        for (std::uint32_t k = 0; k < samples; k++) {
            std::size_t written = 0;
            rig_td_writer_sample(&w, &q[k * joints], piece, &written);
            out.insert(out.end(), piece, piece + written);
        }
        std::uint8_t trailer[RIG_TD_TRAILER_SIZE];
        rig_td_writer_end(&w, trailer);
        out.insert(out.end(), trailer, trailer + sizeof trailer);
        return out;
    }();
    return bytes;
}

void setup(Device &d) {
    std::memset(&d.sim, 0, sizeof d.sim);
    d.device = rig_device_config{};
    d.device.joint_count = joints;
    d.device.period_ns = 1000000u;
    d.device.mode = RIG_OUTPUT_POSITION;
    std::strcpy(d.device.robot_model, "test-arm");
    d.device.feedback_stale_ticks = 3;
    d.device.encoder_frozen_ticks = 10;
    d.device.saturation_fault_ticks = 5;
    rig_sim_config sim{};
    sim.joint_count = joints;
    sim.period_s = period;
    sim.mode = RIG_OUTPUT_POSITION;
    for (int j = 0; j < joints; j++) {
        rig_joint_config &c = d.device.joint[j];
        c.kp = 23.0, c.kv = 150.0, c.mu1 = -60.0, c.mu2 = -60.0;
        c.compensator = RIG_COMPENSATOR_POLE_ZERO, c.accel_limit = 11.8;
        c.position_min = -3.0, c.position_max = 3.0, c.following_error_limit = 0.05;
        c.start_tolerance = 0.01, c.encoder_frozen_motion = 1e-3;
        c.volts_per_rad_s = 1.0, c.volts_limit = 5.0;
        rig_sim_joint_config &s = sim.joint[j];
        s.kp = 23.0, s.kv = 150.0, s.initial_position = plan_position(0, j);
        s.velocity_per_volt = 1.0, s.dac_range_volts = 10.0;
    }
    if (rig_sim_init(&d.sim, &sim, nullptr) != 0 ||
        rig_runtime_init(&d.rt, &d.device, rig_sim_hal(&d.sim)) != RIG_OK)
        fail("the device cannot be set up");
    const rig_link_io io = {io_read, io_write, nullptr, nullptr, nullptr};
    const rig_link_store store = {sizeof d.partition, store_erase, store_write, store_read, nullptr};
    rig_link_server_init(&d.server, &d.rt, &io, &store);
    rig_link_decoder_init(&d.host);
}

void check(const Device &d) {
    const rig_state state = rig_runtime_state(&d.rt);
    const bool moving = state == RIG_STATE_ARMED || state == RIG_STATE_RUNNING ||
                        state == RIG_STATE_HOLDING || state == RIG_STATE_STOPPING;
    if (moving && d.server.plan.state != RIG_LINK_PLAN_STATE_VALID)
        fail("the runtime is armed or moving without a checked plan");
}

// The server's main loop until it has read everything on the line and sent its answers.
void serve(Device &d) {
    for (int k = 0; k < 200 && !(line_at == line.size() && rig_link_server_idle(&d.server)); k++)
        rig_link_server_poll(&d.server);
    for (int k = 0; k < 8; k++)
        rig_link_server_poll(&d.server); // a commit's check takes several polls
    check(d);
}

void tick(Device &d, int ticks) {
    for (int k = 0; k < ticks; k++) {
        rig_runtime_tick(&d.rt);
        for (int p = 0; p < 4; p++)
            rig_link_server_poll(&d.server);
        check(d);
    }
}

void send(Device &d, const rig_link_frame &frame, int damage_at = -1, std::uint8_t damage = 0) {
    std::uint8_t wire[RIG_LINK_MAX_ENCODED];
    const std::size_t n = rig_link_encode(&frame, wire, sizeof wire);
    if (n == 0)
        fail("a frame the encoder refuses");
    if (damage_at >= 0)
        wire[static_cast<std::size_t>(damage_at) % n] ^= damage;
    if (line_at == line.size())
        line.clear(), line_at = 0;
    line.insert(line.end(), wire, wire + n);
    serve(d);
}

void command(Device &d, std::uint8_t type, const std::uint8_t *payload, std::uint16_t length) {
    rig_link_frame frame{};
    frame.version = RIG_LINK_VERSION;
    frame.type = type;
    frame.sequence = d.server.next_sequence;
    frame.length = length;
    if (length > 0)
        std::memcpy(frame.payload, payload, length);
    send(d, frame);
}

void put_u32(std::uint8_t *p, std::uint32_t v) {
    for (int i = 0; i < 4; i++)
        p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

// The plan uploaded in order, with byte `at` changed by `flip` (0: as written).
void upload(Device &d, std::uint32_t at, std::uint8_t flip) {
    std::vector<std::uint8_t> plan = good_plan();
    plan[at % plan.size()] ^= flip;
    std::uint8_t payload[4 + RIG_LINK_CHUNK_MAX];
    put_u32(payload, static_cast<std::uint32_t>(plan.size()));
    command(d, RIG_LINK_CMD_UPLOAD_BEGIN, payload, 4);
    for (std::uint32_t offset = 0; offset < plan.size(); offset += RIG_LINK_CHUNK_MAX) {
        const std::uint32_t n = std::min<std::uint32_t>(RIG_LINK_CHUNK_MAX, plan.size() - offset);
        put_u32(payload, offset);
        std::memcpy(payload + 4, plan.data() + offset, n);
        command(d, RIG_LINK_CMD_UPLOAD_CHUNK, payload, static_cast<std::uint16_t>(4 + n));
    }
    put_u32(payload, rig_crc32(0, plan.data(), plan.size()));
    command(d, RIG_LINK_CMD_UPLOAD_COMMIT, payload, 4);
    for (int k = 0; k < 64 && d.server.plan.state == RIG_LINK_PLAN_STATE_CHECKING; k++)
        serve(d);
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
    static Device d; // large: off the stack
    static Device fresh;
    static const bool ready = [] {
        the = &d;
        setup(d);
        tick(d, 2); // the runtime has feedback, as a port's first ticks give it
        std::memcpy(&fresh, &d, sizeof d);
        return true;
    }();
    (void)ready;
    std::memcpy(&d, &fresh, sizeof d);
    line.clear();
    line_at = 0;
    Program p{data, size};
    static const std::uint8_t types[] = {
        RIG_LINK_CMD_STATUS,        RIG_LINK_CMD_ARM,          RIG_LINK_CMD_START,
        RIG_LINK_CMD_STOP,          RIG_LINK_CMD_HOLD,         RIG_LINK_CMD_RESUME,
        RIG_LINK_CMD_RESET,         RIG_LINK_CMD_FEED_OVERRIDE, RIG_LINK_CMD_TELEMETRY,
        RIG_LINK_CMD_DISARM,        RIG_LINK_CMD_UPLOAD_BEGIN, RIG_LINK_CMD_UPLOAD_CHUNK,
        RIG_LINK_CMD_UPLOAD_COMMIT};
    while (p.more()) {
        const std::uint8_t op = p.byte();
        switch (op % 8) {
        case 0: { // raw bytes onto the line
            if (line_at == line.size())
                line.clear(), line_at = 0;
            for (int n = p.byte() % 64 + 1; n > 0 && p.more(); n--)
                line.push_back(p.byte());
            serve(d);
            break;
        }
        case 1:
        case 2: { // a command frame: a known type or any, this sequence or any
            rig_link_frame frame{};
            frame.version = op & 0x80 ? p.byte() : RIG_LINK_VERSION;
            const std::uint8_t type = p.byte();
            frame.type = op & 0x40 ? type : types[type % sizeof types];
            frame.sequence = op & 0x20 ? p.u32() : d.server.next_sequence;
            frame.length = static_cast<std::uint16_t>(p.byte() % 32);
            if (frame.type == RIG_LINK_CMD_UPLOAD_CHUNK && (op & 0x10))
                frame.length = static_cast<std::uint16_t>(4 + p.byte() % (RIG_LINK_CHUNK_MAX + 1));
            for (std::uint16_t i = 0; i < frame.length; i++)
                frame.payload[i] = p.byte();
            if (op % 8 == 2)
                send(d, frame, p.byte(), static_cast<std::uint8_t>(p.byte() | 1));
            else
                send(d, frame);
            break;
        }
        case 3: { // the real plan, uploaded and committed; a byte of it changed
            const std::uint32_t at = p.u32();
            upload(d, at, op & 0x80 ? p.byte() : 0);
            break;
        }
        case 4: { // arm and start (what a host does next)
            command(d, RIG_LINK_CMD_ARM, nullptr, 0);
            command(d, RIG_LINK_CMD_START, nullptr, 0);
            break;
        }
        default: tick(d, p.byte() % 64 + 1); break;
        }
    }
    if (std::getenv("RIG_FUZZ_TRACE")) // where a seed leads (docs/fuzzing.md, "Seeds")
        std::fprintf(stderr, "fuzz_link: state %d, plan state %d (problem %u/%u at %u), samples played %u, next sequence %u\n",
                     rig_runtime_state(&d.rt), d.server.plan.state, d.server.plan.problem.kind, d.server.plan.problem.detail, d.server.plan.problem.where, rig_runtime_samples_played(&d.rt),
                     d.server.next_sequence);
    return 0;
}
