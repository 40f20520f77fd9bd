// rig-play: the Linux port of the reference input generator. Plays a taught-data file
// through the runtime on a HAL chosen on the command line, configured by a device file,
// writes the telemetry as CSV, and tells how it ended in its exit status:
//   0 DONE; 1 FAULT during motion (reason printed); 2 refused before anything was sent (the
//   device file, the plan, their match, the CAN interface); 3 stopped (a signal: SIGINT,
//   SIGTERM, SIGHUP or SIGQUIT, taken from the start: a controlled stop in motion, the drives
//   left disabled during CAN start-up); 4 start-up failed on the bus (a drive that answered
//   wrongly, slowly or not at all: node, object, expected and found value printed).
// On CAN every way out ends with the drives disabled and NMT pre-operational; a crash
// (SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT) sends them quick stop first and dies by its
// signal; SIGKILL leaves them to their consumer of the master's heartbeat.
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstring>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <vector>

#include <CLI/CLI.hpp>
#include <unistd.h>

#if defined(__SANITIZE_ADDRESS__)
#define RIG_PLAY_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define RIG_PLAY_SANITIZED 1
#endif
#endif
#ifndef RIG_PLAY_SANITIZED
#define RIG_PLAY_SANITIZED 0
#endif
#if RIG_PLAY_SANITIZED
#include <sanitizer/common_interface_defs.h>
#endif

#include "cli_checks.hpp"
#include "device_file.hpp"
#include "file_checks.hpp"
#include "number_text.hpp"
#include "plan_player.hpp"
#include "taught_data_file.hpp"

extern "C" {
#include "rig_can_describe.h"
#include "rig_can_hal.h"
#include "rig_comedi_hal.h"
#include "rig_comedi_lockstep.h"
#include "rig_linux_loop.h"
#include "rig_sim_hal.h"
}

namespace {

enum ExitStatus {
    EXIT_DONE = 0,
    EXIT_FAULT = 1,
    EXIT_REFUSED = 2,
    EXIT_STOPPED = 3,
    EXIT_START_UP_FAILED = 4
};

volatile std::sig_atomic_t interrupted = 0;

void on_signal(int) { interrupted = 1; }

// From the very start, before any HAL exists: a signal never kills or suspends the process
// mid-motion. The ones that end a program ask for a controlled stop along the path, and the
// process exits once at rest; so does Ctrl-Z (SIGTSTP): a suspended process would leave the
// drives holding their last command, and on SIGCONT play on from where it was with the arm
// elsewhere. The ones a failed write raises (SIGPIPE: telemetry into a pipe whose reader left;
// SIGXFSZ: past the file size limit) and a background process's terminal I/O (SIGTTOU,
// SIGTTIN) are ignored: the call then fails with its error, which the writer reports as for
// any other, and the motion goes on. SIGKILL and SIGSTOP cannot be caught.
void take_signals()
{
    struct sigaction action {};
    action.sa_handler = on_signal;
    sigemptyset(&action.sa_mask);
    for (int signal : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGTSTP}) sigaction(signal, &action, nullptr);
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;
    sigemptyset(&ignore.sa_mask);
    for (int signal : {SIGPIPE, SIGXFSZ, SIGTTOU, SIGTTIN}) sigaction(signal, &ignore, nullptr);
}

// The crash path (docs/can-bus.md, "The fatal path"): a crash (SIGSEGV, SIGBUS, SIGFPE,
// SIGILL, SIGABRT from an assertion or std::terminate) must not leave the drives in CSP holding
// their last target, a velocity step, until their consumer of the master's heartbeat runs out.
// Once the CAN interface is open, the handler sends every started drive quick stop with the
// target it was sent last, then the SYNC (rig_can_hal_stop_now, async-signal-safe), puts the
// signal's previous action back (SIG_DFL, or a sanitizer's report) and raises it again, so the
// process still dies by the signal, with its core dump as configured. Reading the master from
// the handler is safe: the process is single-threaded, so the handler runs between two of the
// cut cycle's instructions, and each field it reads is one aligned store of at most 32 bits
// (the target: the one last encoded, at most one period's motion beyond the latched one).
// SIGKILL cannot be caught: there the heartbeat consumer remains the only stop.
// With the Comedi back-end (docs/dac.md) the handler writes 0 V on every analogue output
// (rig_comedi_hal_zero_now: one ioctl on the open descriptor): the card would hold the last
// command, an open-loop speed, with no heartbeat on the other side to end it.
constexpr int crash_signals[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT};
constexpr int crash_signal_count = sizeof crash_signals / sizeof crash_signals[0];
struct sigaction crash_previous[crash_signal_count];
std::atomic<const rig_can_hal *> crash_can{nullptr};
std::atomic<rig_comedi_hal *> crash_comedi{nullptr};
static_assert(std::atomic<const rig_can_hal *>::is_always_lock_free &&
                  std::atomic<rig_comedi_hal *>::is_always_lock_free,
              "read from a signal handler");
// Its own stack, so that a stack overflow's SIGSEGV still gets to the handler.
alignas(16) unsigned char crash_stack[64 * 1024];

void write_text(const char *text) { (void)!write(STDERR_FILENO, text, std::strlen(text)); }

// Once: a second crash (another signal after this one, a sanitizer's report after its
// SIGSEGV) finds nullptr and goes on to die.
void stop_drives_now()
{
    if (const rig_can_hal *can = crash_can.exchange(nullptr)) {
        write_text(rig_can_hal_stop_now(can) == 0
                       ? "rig-play: crashed: quick stop and SYNC sent to the drives\n"
                       : "rig-play: crashed: the quick stop could not be sent; the drives' "
                         "heartbeat consumer will stop them\n");
    }
    if (rig_comedi_hal *comedi = crash_comedi.exchange(nullptr)) {
        write_text(rig_comedi_hal_zero_now(comedi) == 0
                       ? "rig-play: crashed: 0 V written on every analogue output\n"
                       : "rig-play: crashed: 0 V could not be written: the amplifiers hold "
                         "the last command\n");
    }
}

void on_crash(int signal, siginfo_t *info, void *)
{
    int k = 0;
    while (k < crash_signal_count - 1 && crash_signals[k] != signal) k++;
    // The previous action back (a fault in here goes there too); but an inherited SIG_IGN
    // would let a sent crash signal pass and the process go on: a crash ends it.
    struct sigaction previous = crash_previous[k];
    if (!(previous.sa_flags & SA_SIGINFO) && previous.sa_handler == SIG_IGN)
        previous.sa_handler = SIG_DFL;
    sigaction(signal, &previous, nullptr);
    stop_drives_now();
    // A fault the kernel raised (si_code > 0) comes back when its instruction runs again on
    // return, with its own siginfo for the previous handler; a sent one (kill, abort's raise)
    // is raised again: blocked in here, it is taken on return.
    if (info == nullptr || info->si_code <= 0) raise(signal);
}

// Once the CAN interface or the Comedi card is open, until it closes (CanHalCloser,
// ComediHalCloser: crash_stop_off).
void install_crash_stop()
{
    static bool installed = false;
    if (installed) return;
    installed = true;
#if RIG_PLAY_SANITIZED
    // A sanitizer's report ends the process with _exit, not a signal (abort_on_error=0, the
    // default): its death callback sends the same quick stop.
    __sanitizer_set_death_callback(stop_drives_now);
#endif
    stack_t stack{};
    stack.ss_sp = crash_stack;
    stack.ss_size = sizeof crash_stack;
    if (sigaltstack(&stack, nullptr) != 0) {
        std::fprintf(stderr, "rig-play: warning: no alternate signal stack (%s): a stack "
                             "overflow would not send the drives quick stop\n",
                     std::strerror(errno));
    }
    struct sigaction action {};
    action.sa_sigaction = on_crash;
    action.sa_flags = SA_SIGINFO | SA_ONSTACK;
    sigfillset(&action.sa_mask); // nothing else runs on top of it
    for (int k = 0; k < crash_signal_count; k++) {
        sigaction(crash_signals[k], &action, &crash_previous[k]);
    }
}

void crash_stop_on(const rig_can_hal *can)
{
    crash_can.store(can);
    install_crash_stop();
}

void crash_stop_on(rig_comedi_hal *comedi)
{
    crash_comedi.store(comedi);
    install_crash_stop();
}

void crash_stop_off()
{
    crash_can.store(nullptr);
    crash_comedi.store(nullptr);
}

struct Options {
    std::string plan_path, device_path, hal = "sim", telemetry_path;
    bool fast = false;
    bool print_position = false;
    int priority = 80;
    double settle_s = 0.2;
    double sim_start_offset = 0.0;
    double feed_override = 1.0;
};

// A HAL back-end and whatever it owns.
// Every way out of rig-play, once the interface is open, ends the CANopen way: the drives
// walked down to disabled, then NMT pre-operational (docs/can-bus.md, "The orderly end").
struct CanHalCloser {
    bool opened = false;
    void operator()(rig_can_hal *can) const
    {
        if (opened) {
            const rig_can_hal_config &c = can->config;
            for (int a = 0; a < c.master.axis_count; a++) {
                const rig_can_axis &ax = can->master.axis[a];
                unsigned node = c.master.axis[a].node_id;
                if (ax.rtt_count > 0) {
                    // From the SYNC's send to its TPDO's receive, by the transport's clock.
                    std::fprintf(stderr, "rig-play: CAN: node %u: round trip min/mean/max "
                                         "%u/%.0f/%u us over %u replies, %u late\n",
                                 node, ax.rtt_min_us,
                                 static_cast<double>(ax.rtt_sum_us) / ax.rtt_count,
                                 ax.rtt_max_us, ax.rtt_count, ax.late_replies);
                }
                if (ax.emcy_warnings == 0) continue;
                std::fprintf(stderr, "rig-play: CAN: node %u: %u EMCY warning(s), the last "
                                     "0x%04X\n", node, ax.emcy_warnings, ax.last_warning);
            }
            int rc = rig_can_hal_shut_down(can, c.lockstep ? 0u : c.master.period_us);
            if (can->master.stats.quick_stop_timeouts > 0) {
                std::fprintf(stderr, "rig-play: CAN: %u drive(s) still in quick stop active "
                                     "after enable_timeout_ms of the orderly end: sent disable "
                                     "voltage (a ramp longer than it is cut short)\n",
                             can->master.stats.quick_stop_timeouts);
            }
            if (rc == RIG_HAL_OK && can->master.stats.shut_down_timeouts == 0) {
                std::fprintf(stderr, "rig-play: CAN: drives disabled, NMT pre-operational\n");
            } else {
                std::fprintf(stderr, "rig-play: CAN: orderly end incomplete: %s\n",
                             rc == RIG_HAL_ERR_IO
                                 ? "the bus cannot be reached (bus-off or the socket)"
                                 : "a drive was sent NMT pre-operational without reporting "
                                   "disabled in enable_timeout_ms");
            }
        }
        crash_stop_off(); // before its socket closes
        rig_can_hal_close(can);
        delete can;
    }
};

bool stop_requested(void *) { return interrupted != 0; }

struct ComediHalCloser {
    void operator()(rig_comedi_hal *comedi) const
    {
        crash_stop_off(); // before its descriptor closes
        rig_comedi_hal_close(comedi);
        delete comedi;
    }
};
struct LockstepCloser {
    void operator()(rig_comedi_lockstep *lockstep) const
    {
        rig_comedi_lockstep_close(lockstep);
        delete lockstep;
    }
};

struct HalInstance {
    rig_hal hal{};
    std::unique_ptr<rig_sim> sim;
    std::unique_ptr<rig_can_hal, CanHalCloser> can;
    // Declared after the lockstep so that it is closed first (0 V on every channel).
    std::unique_ptr<rig_comedi_lockstep, LockstepCloser> lockstep;
    std::unique_ptr<rig_comedi_hal, ComediHalCloser> comedi;
    bool start_up_failed = false; // frames went out, and a drive's answer failed start-up
    bool stopped = false;         // a signal during start-up
};

// The Comedi DAQ back-end (docs/dac.md): every check against the card happens in
// rig_comedi_hal_open, before anything is written to it.
bool make_comedi_hal(const rig::DeviceFile &device, HalInstance &out, std::string &error)
{
    const rig::ComediOptions &c = device.comedi;
    if (!c.present) {
        error = device.path + ": --hal comedi needs a [comedi] section (docs/dac.md)";
        return false;
    }
    rig_comedi_config config{};
    std::snprintf(config.device, sizeof config.device, "%s", c.device.c_str());
    std::snprintf(config.feedback_device, sizeof config.feedback_device, "%s",
                  c.feedback_device.c_str());
    config.ao_subdevice = c.ao_subdevice;
    config.ao_range = c.ao_range;
    config.feedback = c.feedback == "analog" ? RIG_COMEDI_FEEDBACK_ANALOG
                                             : RIG_COMEDI_FEEDBACK_COUNTER;
    config.ai_subdevice = c.ai_subdevice;
    config.ai_range = c.ai_range;
    config.ai_reference = c.ai_reference == "common"         ? AREF_COMMON
                          : c.ai_reference == "differential" ? AREF_DIFF
                                                             : AREF_GROUND;
    config.joint_count = device.device.joint_count;
    for (int j = 0; j < device.device.joint_count; j++) {
        rig_comedi_joint_config &jc = config.joint[j];
        const rig_joint_config &limits = device.device.joint[j];
        jc.ao_channel = c.ao_channels[j];
        jc.sign = c.sign[j];
        jc.offset_volts = c.output_offset_volts[j];
        jc.volts_limit = limits.volts_limit;
        jc.position_min = limits.position_min;
        jc.position_max = limits.position_max;
        if (config.feedback == RIG_COMEDI_FEEDBACK_COUNTER) {
            jc.counter_subdevice = c.counter_subdevices.empty() ? RIG_COMEDI_FIND
                                                                : c.counter_subdevices[j];
            jc.counts_per_rad = c.counts_per_rad[j];
            jc.position_at_open = c.position_at_open[j];
        } else {
            jc.ai_channel = c.ai_channels[j];
            jc.ai_volts_per_rad = c.ai_volts_per_rad[j];
            jc.ai_volts_at_zero = c.ai_volts_at_zero[j];
        }
    }
    out.comedi.reset(new rig_comedi_hal);
    if (rig_comedi_hal_open(out.comedi.get(), &config, &rig_comedilib) != RIG_HAL_OK) {
        error = "refused before motion: " + std::string(out.comedi->error);
        out.comedi.reset();
        return false;
    }
    crash_stop_on(out.comedi.get());
    if (c.lockstep) {
        auto lockstep = std::make_unique<rig_comedi_lockstep>();
        if (rig_comedi_lockstep_open(lockstep.get(), c.lockstep_name.c_str(),
                                     c.lockstep_timeout_ms) != 0) {
            error = device.path + ": [comedi] lockstep '" + c.lockstep_name +
                    "': " + std::strerror(errno);
            return false;
        }
        out.lockstep.reset(lockstep.release());
        out.comedi->hooks = {rig_comedi_lockstep_command_written,
                             rig_comedi_lockstep_await_feedback, out.lockstep.get()};
    }
    out.hal = rig_comedi_hal_as_hal(out.comedi.get());
    return true;
}

bool make_hal(const Options &options, const rig::DeviceFile &device, const rig::TaughtData &plan,
              HalInstance &out, std::string &error)
{
    if (options.hal == "sim") {
        std::vector<double> start(plan.sample(0), plan.sample(0) + plan.joints());
        for (double &q : start) q += options.sim_start_offset;
        rig_sim_config config = rig::make_sim_config(device, start.data());
        out.sim = std::make_unique<rig_sim>();
        int joint = -1;
        if (rig_sim_init(out.sim.get(), &config, &joint) != 0) {
            error = device.path + ": joint " + std::to_string(joint + 1) +
                    ": the simulated servo cannot be set up from these values";
            return false;
        }
        out.hal = rig_sim_hal(out.sim.get());
        return true;
    }
    if (options.hal == "socketcan") {
        // The CANopen master (docs/can-bus.md): open the interface, bring every drive to
        // operation enabled, and only then hand the HAL to the runtime.
        const rig::CanOptions &c = device.can;
        if (!c.present) {
            error = device.path + ": --hal socketcan needs a [can] section (docs/can-bus.md)";
            return false;
        }
        if (device.device.period_ns % 1000u != 0) {
            error = device.path + ": [can]: period_s must be a whole number of microseconds "
                                  "(0x60C2 takes 1..255 us or 1..255 ms)";
            return false;
        }
        rig_can_hal_config config{};
        config.master = rig::make_can_master_config(device);
        std::snprintf(config.ifname, sizeof config.ifname, "%s", c.interface.c_str());
        config.lockstep = c.lockstep;
        config.lockstep_timeout_ms = c.lockstep_timeout_ms;
        out.can.reset(new rig_can_hal);
        int rc = rig_can_hal_open(out.can.get(), &config);
        if (rc != RIG_HAL_OK) {
            error = rc == RIG_HAL_ERR_IO
                        ? "CAN interface " + c.interface + ": " +
                              std::strerror(-out.can->last_io_error)
                        : device.path + ": [can]: the CAN master refuses this configuration "
                                        "(node ids, scales, period_s)";
            return false;
        }
        out.can.get_deleter().opened = true;
        crash_stop_on(out.can.get());
        out.can->should_stop = stop_requested;
        uint32_t max_ticks = (c.boot_timeout_ms + RIG_CAN_SDO_STEPS_MAX * c.sdo_timeout_ms +
                              c.enable_timeout_ms) *
                                 1000u / config.master.period_us +
                             100u;
        rc = rig_can_hal_bring_up(out.can.get(), max_ticks,
                                  c.lockstep ? 0u : config.master.period_us);
        if (rc == RIG_CAN_HAL_STOPPED) {
            error = "CAN start-up stopped by a signal: nothing moved";
            out.stopped = true;
            return false;
        }
        if (rc != RIG_HAL_OK) {
            char why[200];
            rig_can_describe_fault(&out.can->master, why, sizeof why);
            error = rc == RIG_HAL_ERR_IO && out.can->last_io_error != 0
                        ? "CAN start-up failed: " + c.interface + ": " +
                              std::strerror(-out.can->last_io_error)
                        : "CAN start-up failed: " + std::string(why);
            out.start_up_failed = true;
            return false;
        }
        for (int a = 0; a < device.device.joint_count; a++) {
            const rig_can_axis &ax = out.can->master.axis[a];
            std::fprintf(stderr, "rig-play: CAN: node %u (joint %d): %s\n", c.node_ids[a], a + 1,
                         ax.name[0] ? ax.name : "(no device name, 0x1008)");
        }
        out.hal = rig_can_hal_as_hal(out.can.get());
        return true;
    }
    if (options.hal == "comedi") return make_comedi_hal(device, out, error);
    error = "unknown HAL '" + options.hal + "' (available: sim, socketcan, comedi)";
    return false;
}

// Everything the loop's hooks need: the plan to feed, the CSV to write, the figures to sum.
struct Session {
    Session(const rig::TaughtData &p, const rig_td_header &header) : plan(&p), player(p, header) {}
    const rig::TaughtData *plan;
    rig::PlanPlayer player;
    uint32_t settle_ticks = 0;
    uint32_t ticks_since_end = 0;
    std::ofstream csv;
    std::vector<double> worst_following, worst_command;
    uint64_t saturated_ticks = 0;
    uint16_t outputs = 0; // the plan's event outputs as last told (docs/gcode.md)
};

bool before_tick(rig_runtime *rt, void *context)
{
    Session &s = *static_cast<Session *>(context);
    if (!interrupted) {
        s.player.before_tick(*rt); // feeds, and arms and starts once feedback is complete
        return true;
    }
    switch (rig_runtime_state(rt)) {
    case RIG_STATE_RUNNING:
    case RIG_STATE_HOLDING:
        rig_runtime_request_stop(rt); // taken by the next tick; repeats are harmless
        return true;
    case RIG_STATE_ARMED:
        rig_runtime_disarm(rt);
        return false;
    case RIG_STATE_IDLE:
        return false;
    default:
        return true; // STOPPING, or ended: the settle time runs out in after_tick
    }
}

void write_csv_header(Session &s, int joints)
{
    s.csv << "tick,t,state,fault,sample,saturated";
    for (const char *name : {"r", "u", "y", "cmd"}) {
        for (int j = 0; j < joints; j++) s.csv << "," << name << j + 1;
    }
    s.csv << "\n";
}

// The shortest decimal that reads back as the same fixed-point position (rig_position.h):
// what the HAL measured, to its resolution, not the binary fraction's every digit.
std::string fixed_point_text(rig_pos q)
{
    char text[40];
    for (int digits = 1; digits <= 17; digits++) {
        std::snprintf(text, sizeof text, "%.*g", digits, rig_pos_to_rad(q));
        if (rig_pos_from_rad(std::strtod(text, nullptr)) == q) break;
    }
    return text;
}

void write_csv_record(Session &s, const rig_telemetry_record &rec, int joints, double period)
{
    char number[96];
    std::snprintf(number, sizeof number, "%u,%.6f,%s,%u,%u,%u", rec.tick, rec.tick * period,
                  rig_state_name(static_cast<rig_state>(rec.state)), rec.fault,
                  rec.sample_index, rec.saturated_mask);
    s.csv << number;
    for (const rig_pos *column : {rec.reference, rec.compensated, rec.feedback}) {
        for (int j = 0; j < joints; j++) {
            s.csv << ',' << rig::round_trip_text(rig_pos_to_rad(column[j]));
        }
    }
    for (int j = 0; j < joints; j++) {
        s.csv << ',' << rig::round_trip_text(rig_telemetry_command(&rec, j));
    }
    s.csv << "\n";
}

void summarise(Session &s, const rig_telemetry_record &rec, int joints)
{
    bool tracking = rec.state == RIG_STATE_RUNNING || rec.state == RIG_STATE_DONE ||
                    rec.state == RIG_STATE_STOPPING;
    for (int j = 0; j < joints; j++) {
        if (tracking) {
            s.worst_following[j] =
                std::max(s.worst_following[j],
                         std::fabs(rig_pos_to_rad(rec.reference[j] - rec.feedback[j])));
        }
        s.worst_command[j] = std::max(s.worst_command[j], std::fabs(rig_telemetry_command(&rec, j)));
    }
    if (rec.saturated_mask) s.saturated_ticks++;
    // The plan's events switch outputs (a program's M3/M5 ...): told as they change.
    if (rec.outputs != s.outputs) {
        std::printf("  tick %u (plan sample %u): outputs on 0x%04x\n", rec.tick,
                    rec.sample_index, rec.outputs);
        s.outputs = rec.outputs;
    }
}

bool after_tick(rig_runtime *rt, void *context)
{
    Session &s = *static_cast<Session *>(context);
    rig_telemetry_record rec;
    const rig_device_config &config = *rig_runtime_config(rt);
    int joints = config.joint_count;
    while (rig_runtime_pop_telemetry(rt, &rec)) {
        if (s.csv.is_open()) write_csv_record(s, rec, joints, config.period_ns * 1e-9);
        summarise(s, rec, joints);
    }
    if (rig::PlanPlayer::ended(*rt) && ++s.ticks_since_end > s.settle_ticks) return false;
    return true;
}

// hal names the back-end, which decides what a drive fault's code means.
std::string describe_fault(const rig_runtime &rt, const std::string &hal)
{
    const rig_fault &f = *rig_runtime_fault(&rt);
    std::ostringstream out;
    out << "FAULT: " << rig_fault_name(f.reason);
    if (f.reason == RIG_FAULT_PLAN_MISMATCH) {
        out << " (" << rig_mismatch_name(static_cast<rig_mismatch>(f.detail)) << ")";
    }
    if (f.joint >= 0) out << ", joint " << f.joint + 1;
    switch (f.reason) {
    case RIG_FAULT_FOLLOWING_ERROR:
    case RIG_FAULT_POSITION_LIMIT:
        out << ": " << f.value << " rad against " << f.limit << " rad";
        break;
    case RIG_FAULT_SATURATION:
        out << ": " << f.value << " V held at the " << f.limit << " V bound";
        break;
    case RIG_FAULT_FEEDBACK_STALE:
        out << ": " << f.value << " ticks without fresh feedback";
        break;
    case RIG_FAULT_PLAN_MISMATCH:
        if (f.detail == RIG_MISMATCH_START_POSITION) {
            out << ": " << f.value << " rad from the plan's first sample, tolerance " << f.limit;
        }
        break;
    case RIG_FAULT_DRIVE:
    case RIG_FAULT_DRIVE_ERROR: // category 1: it stopped along the path first
        if (hal == "socketcan") {
            // rig_can_hal: (rig_can_fault_reason << 16) | CiA 402 or EMCY detail.
            char detail[16];
            std::snprintf(detail, sizeof detail, "0x%04x", f.detail & 0xFFFFu);
            out << ": " << rig_can_fault_name(static_cast<rig_can_fault_reason>(f.detail >> 16))
                << ", detail " << detail;
            break;
        }
        out << ": code " << f.detail;
        break;
    case RIG_FAULT_HAL:
        out << ": code " << f.detail;
        break;
    default:
        break;
    }
    out << " (tick " << f.tick << ")";
    return out.str();
}

void print_summary(const rig_runtime &rt, const Session &s, const rig_linux_loop_stats &stats,
                   const Options &options)
{
    const rig_device_config &config = *rig_runtime_config(&rt);
    double period = config.period_ns * 1e-9;
    std::printf("rig-play: %s on HAL '%s', %s mode\n", options.plan_path.c_str(),
                options.hal.c_str(), config.mode == RIG_OUTPUT_POSITION ? "position" : "velocity");
    std::printf("  state %s after %llu ticks (%.3f s); %u of %u samples played\n",
                rig_state_name(rig_runtime_state(&rt)), static_cast<unsigned long long>(stats.ticks),
                stats.ticks * period, rig_runtime_samples_played(&rt), s.plan->header.sample_count);
    for (int j = 0; j < config.joint_count; j++) {
        std::printf("  joint %d: peak |r - y| %.6f rad (limit %.6f), peak |command| %.6f %s\n",
                    j + 1, s.worst_following[j], config.joint[j].following_error_limit,
                    s.worst_command[j], config.mode == RIG_OUTPUT_POSITION ? "rad" : "V");
    }
    if (config.mode == RIG_OUTPUT_VELOCITY) {
        std::printf("  ticks with a command at its bound: %llu\n",
                    static_cast<unsigned long long>(s.saturated_ticks));
    }
    if (!options.fast) {
        std::printf("  overruns %llu, worst wake-up lateness %.1f us\n",
                    static_cast<unsigned long long>(stats.overruns), stats.worst_lateness_ns / 1e3);
    }
    std::printf("  telemetry records dropped: %u; HAL calls answered busy: %u reads, %u writes\n",
                rt.telemetry.dropped, rt.supervisor.busy_reads, rt.supervisor.busy_writes);
}

} // namespace

static int play_main(int argc, char **argv)
{
    Options options;
    CLI::App app{"Play a taught-data file through the rig runtime"};
    app.add_option("plan", options.plan_path, "taught-data file")->required();
    app.add_option("-d,--device", options.device_path, "device file (TOML)")->required();
    app.add_option("--hal", options.hal, "HAL back-end: sim, socketcan or comedi");
    app.add_flag("--print-position", options.print_position,
                 "read the joints' positions once through the HAL, print them and exit "
                 "(nothing moves; docs/dac.md, checking the polarity)");
    app.add_option("-t,--telemetry", options.telemetry_path, "write per-tick telemetry CSV");
    app.add_flag("--fast", options.fast, "no real-time pacing: tick back to back (simulation)");
    app.add_option("--priority", options.priority, "SCHED_FIFO priority")->check(CLI::Range(1, 99));
    app.add_option("--settle", options.settle_s, "seconds to keep ticking after the end, s")
        ->check(rig::finite_range(0.0, 60.0));
    app.add_option("--sim-start-offset", options.sim_start_offset,
                   "sim only: start every joint this far from the plan's first sample, rad")
        ->check(rig::finite_range(-1.0, 1.0));
    app.add_option("--feed-override", options.feed_override,
                   "play at this fraction of the planned speed (0..1): a time scale along "
                   "the path, within the limits")
        ->check(rig::finite_range(0.0, 1.0));
    take_signals();
    if (auto status = rig::parse_command_line(app, argc, argv, EXIT_REFUSED)) return *status;

    std::string error;
    std::optional<rig::DeviceFile> device = rig::load_device_file(options.device_path, error);
    if (!device) {
        std::fprintf(stderr, "rig-play: %s\n", error.c_str());
        return EXIT_REFUSED;
    }
    rig::TaughtData plan;
    if (!rig::read_taught_data(options.plan_path, plan, error)) {
        std::fprintf(stderr, "rig-play: refused before motion: %s\n", error.c_str());
        return EXIT_REFUSED;
    }
    std::string mismatch =
        rig::describe_device_mismatch(plan.header, rig::device_expectation(device->device));
    if (!mismatch.empty()) {
        std::fprintf(stderr, "rig-play: refused before motion: %s does not fit %s: %s\n",
                     options.plan_path.c_str(), options.device_path.c_str(), mismatch.c_str());
        return EXIT_REFUSED;
    }
    std::string bad = rig::check_plan_samples(plan, &device->device);
    if (!bad.empty()) {
        std::fprintf(stderr, "rig-play: refused before motion: %s: %s\n",
                     options.plan_path.c_str(), bad.c_str());
        return EXIT_REFUSED;
    }
    rig_td_header header = plan.header;
    header.stop_samples = rig::plan_stop_reserve(plan, device->device);
    if (header.stop_samples >= RIG_SAMPLE_FIFO_CAPACITY) {
        std::fprintf(stderr, "rig-play: refused before motion: %s: a controlled stop needs %u "
                             "samples ahead, the runtime queues at most %u\n",
                     options.plan_path.c_str(), header.stop_samples,
                     RIG_SAMPLE_FIFO_CAPACITY - 1u);
        return EXIT_REFUSED;
    }
    // By file identity, so a hard link or another spelling of the plan is caught too.
    std::string overwrite = rig::overwrite_problem({options.telemetry_path},
                                                   {options.plan_path, options.device_path});
    if (!overwrite.empty()) {
        std::fprintf(stderr, "rig-play: refused: --telemetry: %s\n", overwrite.c_str());
        return EXIT_REFUSED;
    }
    HalInstance hal;
    if (!make_hal(options, *device, plan, hal, error)) {
        std::fprintf(stderr, "rig-play: %s\n", error.c_str());
        return hal.stopped ? EXIT_STOPPED : hal.start_up_failed ? EXIT_START_UP_FAILED
                                                                : EXIT_REFUSED;
    }
    if (options.print_position) {
        rig_hal_feedback feedback{};
        int rc = hal.hal.ops->read_feedback(hal.hal.context, &feedback);
        for (int j = 0; j < device->device.joint_count; j++) {
            bool fresh = feedback.fresh_mask & (1u << j);
            std::printf("joint %d: %s\n", j + 1,
                        fresh ? fixed_point_text(feedback.position[j]).c_str() : "no reading");
        }
        if (hal.comedi && hal.comedi->error[0]) std::printf("rig-play: %s\n", hal.comedi->error);
        return rc == RIG_HAL_OK ? EXIT_DONE : EXIT_FAULT;
    }
    auto rt = std::make_unique<rig_runtime>();
    if (rig_runtime_init(rt.get(), &device->device, hal.hal) != RIG_OK) {
        std::fprintf(stderr, "rig-play: %s: runtime refused the configuration\n",
                     options.device_path.c_str());
        return EXIT_REFUSED;
    }

    rig_runtime_set_feed_override(rt.get(), options.feed_override);
    Session session(plan, header);
    session.settle_ticks = static_cast<uint32_t>(std::lround(options.settle_s / (rig_runtime_config(rt.get())->period_ns * 1e-9)));
    session.worst_following.assign(rig_runtime_config(rt.get())->joint_count, 0.0);
    session.worst_command.assign(rig_runtime_config(rt.get())->joint_count, 0.0);
    if (!options.telemetry_path.empty()) {
        session.csv.open(options.telemetry_path);
        if (session.csv) {
            write_csv_header(session, rig_runtime_config(rt.get())->joint_count);
            session.csv.flush(); // a full disk or /dev/full shows here, before motion
        }
        if (!session.csv) {
            std::fprintf(stderr, "rig-play: refused before motion: --telemetry %s: cannot "
                                 "write: %s\n",
                         options.telemetry_path.c_str(), std::strerror(errno));
            return EXIT_REFUSED;
        }
    }
    if (!options.fast) {
        char warning[256];
        if (rig_linux_make_realtime(options.priority, warning, sizeof warning) != 0) {
            std::fprintf(stderr, "rig-play: warning: running without real-time guarantees: %s\n",
                         warning);
        }
    }
    rig_linux_loop loop{rt.get(), options.fast, before_tick, after_tick, &session};
    rig_linux_loop_stats stats{};
    if (rig_linux_run(&loop, &stats) != 0) {
        std::fprintf(stderr, "rig-play: the monotonic clock failed\n");
        return EXIT_FAULT;
    }
    print_summary(*rt, session, stats, options);
    if (session.csv.is_open()) {
        session.csv.close();
        if (session.csv.fail()) {
            std::fprintf(stderr, "rig-play: warning: --telemetry %s: writing failed during the "
                                 "motion; the telemetry is incomplete\n",
                         options.telemetry_path.c_str());
        }
    }
    if (hal.comedi) {
        std::printf("  Comedi: %u failed instruction lists, %u lockstep waits ran out\n",
                    hal.comedi->io_errors, hal.comedi->lockstep_timeouts);
    }
    switch (rig_runtime_state(rt.get())) {
    case RIG_STATE_DONE:
        return EXIT_DONE;
    case RIG_STATE_FAULT:
        std::printf("rig-play: %s\n", describe_fault(*rt, options.hal).c_str());
        if (hal.comedi && hal.comedi->error[0]) {
            std::printf("rig-play: Comedi: %s\n", hal.comedi->error);
        }
        if (hal.can && hal.can->master.fault != RIG_CAN_FAULT_NONE) {
            char why[200];
            rig_can_describe_fault(&hal.can->master, why, sizeof why);
            std::printf("rig-play: CAN: %s\n", why); // e.g. "the bus: bus off"
        }
        return EXIT_FAULT;
    default:
        return EXIT_STOPPED;
    }
}

int main(int argc, char **argv)
{
    return rig::run_tool("rig-play", EXIT_REFUSED, [&] { return play_main(argc, argv); });
}
