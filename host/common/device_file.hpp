#pragma once
// Device files (TOML, docs/device-file.md): the servo gains, compensator poles, limits and
// output mode of one reference input generator, and the options of its simulated HAL.

#include <optional>
#include <string>
#include <vector>

extern "C" {
#include "rig_can_master.h"
#include "rig_runtime.h"
#include "rig_sim_hal.h"
}

namespace rig {

struct SimOptions {
    unsigned dac_bits = 16;
    unsigned encoder_counts_per_rev = 0; // 0: ideal
    double drive_velocity_limit = 0.0;   // rad/s, position mode; 0: none
    double accel_saturation = 0.0;       // rad/s^2, the motors' torque limit; 0: none
    double kp_scale = 1.0;               // the simulated servo's gains against the model's
    double kv_scale = 1.0;
};

// [can]: the SocketCAN back-end (docs/can-bus.md). present is false without the section.
struct CanOptions {
    bool present = false;
    std::string interface = "can0";
    std::vector<unsigned> node_ids;     // one per joint (default 1..N)
    std::vector<double> counts_per_rad; // one per joint
    unsigned heartbeat_producer_ms = 100;
    unsigned heartbeat_timeout_ms = 350;
    unsigned silent_cycles = 10;
    unsigned boot_timeout_ms = 2000;
    unsigned sdo_timeout_ms = 500;
    unsigned enable_timeout_ms = 2000;
    bool lockstep = false; // a test mode: every tick waits for every answer
    unsigned lockstep_timeout_ms = 200;
    std::string pdo_mapping = "configure"; // or "verify": read back, refuse a difference
    unsigned device_type = 0;              // 0x1000 must read this (0: not checked)
    unsigned identity[4] = {};             // 0x1018:01..04 vendor, product, revision, serial
    unsigned identity_check = 0;           // bit k: identity[k] was named and is checked
    unsigned master_node_id = 127;         // the master's own heartbeat, 0x700 + this
    unsigned master_heartbeat_ms = 100;    // 0: none, and no 0x1016/0x6007/0x605A writes
    unsigned drive_consumer_timeout_ms = 350; // written to each drive's 0x1016:01
    unsigned sync_counter = 0;  // 0x1019 on each drive, SYNC with a counter (0: none, 2..240)
    unsigned cycle_echo = 0;    // TPDO1's third entry: the drive's echo of that counter
    unsigned late_limit = 3;    // late replies in a row before the axis faults
};

// [comedi]: the Comedi DAQ back-end (docs/dac.md). present is false without the section.
// Per-joint lists hold one value per joint; an empty optional list takes its default.
struct ComediOptions {
    bool present = false;
    std::string device = "/dev/comedi0";
    std::string feedback_device;          // analogue feedback on another card; "" the same
    int ao_subdevice = -1;                // -1: the first analogue output subdevice
    int ao_range = -1;                    // -1: the narrowest range that holds the bound
    std::vector<unsigned> ao_channels;
    std::vector<int> sign;                // +1 or -1 per joint (default +1)
    std::vector<double> output_offset_volts; // V per joint (default 0)
    std::string feedback = "counter";     // "counter" (quadrature encoders) or "analog"
    std::vector<int> counter_subdevices;  // per joint; empty: the counter subdevices in order
    std::vector<double> counts_per_rad;
    std::vector<double> position_at_open; // rad per joint (counter feedback)
    int ai_subdevice = -1;
    int ai_range = -1;
    std::string ai_reference = "ground"; // "ground", "common" or "differential"
    std::vector<unsigned> ai_channels;
    std::vector<double> ai_volts_per_rad;
    std::vector<double> ai_volts_at_zero; // default 0
    bool lockstep = false;                // a test mode: a loopback plant takes turns
    std::string lockstep_name = "rig-comedi";
    unsigned lockstep_timeout_ms = 2000;
};

struct DeviceFile {
    std::string path;
    rig_device_config device{};
    SimOptions sim;
    CanOptions can;
    ComediOptions comedi;
};

// Parses and checks a device file. On failure returns nothing and sets error to
// "file:line:column: what is wrong (value)".
std::optional<DeviceFile> load_device_file(const std::string &path, std::string &error);

// The simulated HAL for a device, its joints starting at start (radians).
rig_sim_config make_sim_config(const DeviceFile &file, const double *start);

// The CANopen master's configuration from the [can] section (rig-play --hal socketcan, and
// rig-image's CAN device record): rig_can_master_config_defaults, then every field the file
// names; the period is the device's (whole microseconds: the caller checks).
rig_can_master_config make_can_master_config(const DeviceFile &file);

// "off", "pole-zero" (eq. 15) or "preview-inverse"; nothing for another word.
std::optional<rig_compensator_mode> compensator_mode(const std::string &name);

// What a device accepts of a plan, for rig_td_check_device.
rig_td_device_expectation device_expectation(const rig_device_config &device);

} // namespace rig
