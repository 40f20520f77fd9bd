// rig-drive-sim's command line (CLI11, as every rig tool; docs/can-bus.md): typed options
// with range checks, then the run (rig_drive_sim.c). Exit status 0, 1 the interface cannot be
// opened, 2 bad options or an unusable configuration.
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli_checks.hpp"

extern "C" {
#include "rig_drive_sim.h"
}

int main(int argc, char **argv)
{
    CLI::App app{"rig-drive-sim: N simulated CiA 402 drives on a CAN interface, each around the "
                 "joint plant of hal/sim (docs/can-bus.md). Fault-injection counts are SYNCs "
                 "since the drive's boot-up."};
    rig_drive_sim_options o{};
    std::string ifname = "vcan0", log_path, ready_path;
    std::vector<unsigned> nodes{1, 2, 3};
    std::vector<double> initial;
    std::vector<std::string> mappings;
    o.counts_per_rad = 10000.0;
    o.kp = 23.0;
    o.kv = 150.0;
    rig_can_drive_faults &f = o.faults;

    app.add_option("--interface", ifname, "CAN interface")->capture_default_str();
    app.add_option("--nodes", nodes, "node ids, one drive each (1 to 127)")
        ->delimiter(',')->expected(1, RIG_DRIVE_SIM_MAX_DRIVES)->check(CLI::Range(1, 127))
        ->capture_default_str();
    app.add_option("--initial", initial, "initial joint positions, rad, one per node (default 0)")
        ->delimiter(',')->expected(1, RIG_DRIVE_SIM_MAX_DRIVES)->check(rig::finite_range(-1e3, 1e3));
    app.add_option("--counts-per-rad", o.counts_per_rad, "encoder scale, counts per rad")
        ->check(rig::finite_range(1e-3, 1e12))->capture_default_str();
    app.add_option("--kp", o.kp, "the plant's position gain, 1/s")
        ->check(rig::finite_range(0.1, 1e5))->capture_default_str();
    app.add_option("--kv", o.kv, "the plant's velocity gain, 1/s")
        ->check(rig::finite_range(0.1, 1e5))->capture_default_str();
    app.add_option("--following-window", o.following_error_window,
                   "0x6065: |target - actual| above this, rad, for longer than --following-time "
                   "sets statusword bit 13 and faults with EMCY 0x8611 (0: never)")
        ->check(rig::finite_range(0.0, 100.0));
    app.add_option("--following-time", o.following_error_time,
                   "0x6066: how long the window may be exceeded, s")
        ->check(rig::finite_range(0.0, 60.0))->capture_default_str();
    app.add_option("--quick-stop-decel", o.quick_stop_decel,
                   "0x6085 at power-on: the quick stop ramp, rad/s^2, until the master writes "
                   "its own (0: the drive's default, 20)")
        ->check(rig::finite_range(0.0, 1e5));

    const char *inject = "Fault injection";
    app.add_option("--fault-node", o.fault_node,
                   "apply the injections (and --mapping) to this node only (0: every node)")
        ->check(CLI::Range(0, 127))->group(inject);
    app.add_option("--silent-after", f.silent_after, "send nothing at all from the N-th SYNC on")->group(inject);
    app.add_option("--mute-heartbeat-after", f.mute_heartbeat_after,
                   "stop the heartbeat from the N-th SYNC on")->group(inject);
    app.add_option("--fault-after", f.fault_after, "raise a fault (EMCY) at the N-th SYNC")->group(inject);
    app.add_option("--fault-code", f.fault_code, "its EMCY error code (0: 0x5000)")->group(inject);
    app.add_option("--drop-every", f.drop_every, "drop every N-th TPDO")->group(inject);
    app.add_option("--late-after", f.late_after, "from the N-th SYNC on, answer late ...")->group(inject);
    app.add_option("--late-cycles", f.late_cycles, "... by this many SYNCs")
        ->check(CLI::Range(0u, RIG_CAN_DRIVE_LATE_MAX))->group(inject);
    app.add_option("--garbage-every", f.garbage_every, "send a malformed frame after every N-th SYNC")
        ->group(inject);
    app.add_option("--following-error-after", f.following_error_after,
                   "report a following error from the N-th SYNC on")->group(inject);
    app.add_option("--enable-delay", f.enable_delay,
                   "stay switched on N SYNCs before enabling (a brake)")->group(inject);
    app.add_option("--warning-after", f.warning_after,
                   "one EMCY without the error bit (a warning) at the N-th SYNC")->group(inject);
    app.add_option("--warning-code", f.warning_code, "its EMCY code")->group(inject);
    app.add_option("--error-after", f.error_after,
                   "one EMCY with the error bit at the N-th SYNC, the drive staying enabled")
        ->group(inject);
    app.add_option("--error-code", f.error_code, "its EMCY code")->group(inject);
    app.add_flag("--boot-in-fault", o.boot_in_fault,
                 "power on in FAULT (exercises the master's fault reset)")->group(inject);
    app.add_option("--mapping", mappings,
                   "power-on mapping of rpdo1 or tpdo1, PDO=E,E[@T]: entries like 0x60410010, "
                   "transmission type T (default 1); e.g. the common factory default "
                   "tpdo1=0x60410010@255")->group(inject);

    app.add_option("--log", log_path, "per SYNC and drive: sync node position(rad) statusword");
    app.add_option("--ready-file", ready_path, "created once the socket is open");
    app.add_option("--idle-exit-ms", o.idle_exit_ms, "exit after MS ms without a frame (0: never)");
    if (const std::optional<int> status = rig::parse_command_line(app, argc, argv, 2)) {
        return *status;
    }

    if (!initial.empty() && initial.size() != nodes.size()) {
        std::fprintf(stderr, "rig-drive-sim: --initial: %zu position(s) for %zu node(s)\n",
                     initial.size(), nodes.size());
        return 2;
    }
    o.count = static_cast<int>(nodes.size());
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        o.node[i] = static_cast<uint8_t>(nodes[i]);
        o.initial[i] = initial.empty() ? 0.0 : initial[i];
    }
    for (const std::string &m : mappings) {
        if (rig_drive_sim_parse_mapping(m.c_str(), &o) != 0) {
            std::fprintf(stderr, "rig-drive-sim: --mapping %s: want rpdo1= or tpdo1= and 32-bit entries "
                                 "like 0x60410010,0x60640020, optionally @TYPE (0 to 255)\n", m.c_str());
            return 2;
        }
    }
    o.ifname = ifname.c_str();
    o.log_path = log_path.empty() ? nullptr : log_path.c_str();
    o.ready_path = ready_path.empty() ? nullptr : ready_path.c_str();
    return rig_drive_sim_run(&o);
}
