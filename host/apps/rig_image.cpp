// rig-image: the flash partitions of an STM32F4 reference input generator
// (firmware/ports/stm32f4/rig_stm32f4_layout.h, docs/firmware.md) from a device file and a
// plan. It writes, into --out-dir:
//   device.bin     the device record (firmware/device_record), for RIG_DEVICE_RECORD_ADDRESS
//   plan.bin       the taught-data file byte for byte, for RIG_PLAN_ADDRESS
//   partitions.hex both, as Intel HEX with their addresses (for a programmer or OpenOCD)
// The firmware image itself (rig_generator_stm32f405.{elf,bin,hex}) is flashed apart, so a
// new plan never rewrites the firmware. Each file is written atomically (.partial, then a
// rename), partitions.hex last; the three are not one transaction: after a failed run, flash
// partitions.hex only if rig-image said it wrote it. Before writing anything the plan goes through the very
// check the generator runs at boot (rig_plan_check), so a plan the generator would refuse is
// refused here, with the same reason.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli_checks.hpp"
#include "device_file.hpp"
#include "file_checks.hpp"
#include "sample_problem.hpp"
#include "taught_data_file.hpp"

extern "C" {
#include "rig_device_record.h"
#include "rig_plan_check.h"
#include "rig_stm32f4_layout.h"
}

namespace {

// Intel HEX (type 04 extended linear address, type 00 data in 16-byte lines, type 01 end).
void put_hex_record(std::ostream &out, std::uint8_t type, std::uint16_t address,
                    const std::uint8_t *data, std::size_t count)
{
    unsigned sum = static_cast<unsigned>(count) + (address >> 8) + (address & 0xFFu) + type;
    char text[16];
    std::snprintf(text, sizeof text, ":%02X%04X%02X", static_cast<unsigned>(count) & 0xFFu,
                  static_cast<unsigned>(address), static_cast<unsigned>(type));
    out << text;
    for (std::size_t i = 0; i < count; i++) {
        std::snprintf(text, sizeof text, "%02X", data[i]);
        out << text;
        sum += data[i];
    }
    std::snprintf(text, sizeof text, "%02X\n", (0x100u - (sum & 0xFFu)) & 0xFFu);
    out << text;
}

void put_hex_block(std::ostream &out, std::uint32_t base, const std::vector<std::uint8_t> &bytes)
{
    std::uint32_t upper = 0xFFFFFFFFu;
    for (std::size_t at = 0; at < bytes.size(); at += 16) {
        std::uint32_t address = base + static_cast<std::uint32_t>(at);
        if ((address >> 16) != upper) {
            upper = address >> 16;
            const std::uint8_t segment[2] = {static_cast<std::uint8_t>(upper >> 8),
                                             static_cast<std::uint8_t>(upper)};
            put_hex_record(out, 4, 0, segment, 2);
        }
        std::size_t count = std::min<std::size_t>(16, bytes.size() - at);
        put_hex_record(out, 0, static_cast<std::uint16_t>(address & 0xFFFFu), &bytes[at], count);
    }
}

bool read_bytes(const std::string &path, std::vector<std::uint8_t> &bytes, std::string &error)
{
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) {
        error = path + ": is a directory, not a plan";
        return false;
    }
    std::ifstream file(path, std::ios::binary);
    if (!file) {
        error = path + ": cannot open";
        return false;
    }
    bytes.assign(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
    if (file.bad()) {
        error = path + ": read failed";
        return false;
    }
    return true;
}

// The generator's boot check, said as the host tools say it.
std::string describe_plan_report(const rig_plan_report &r, const std::string &plan_path,
                                 const rig_device_config &device)
{
    switch (r.verdict) {
    case RIG_PLAN_OK: return "";
    case RIG_PLAN_FORMAT:
        return plan_path + ": byte " + std::to_string(r.error_offset) + " (" +
               (r.error_field ? r.error_field : "?") + "): " + rig_td_result_text(r.format_error);
    case RIG_PLAN_DEVICE:
        return plan_path + ": " +
               rig::describe_device_mismatch(r.header, rig::device_expectation(device));
    case RIG_PLAN_SAMPLE:
        return plan_path + ": " + rig::describe_sample_problem(r.sample, r.header.sample_count);
    case RIG_PLAN_EVENTS:
        return plan_path + ": " + std::to_string(r.header.event_count) +
               " events; the generator holds " + std::to_string(RIG_EVENT_CAPACITY);
    case RIG_PLAN_RESERVE:
        return plan_path + ": stop reserve of " + std::to_string(r.header.stop_samples) +
               " samples; the generator's sample FIFO holds " +
               std::to_string(r.fifo_capacity - 1u) + " (0 means the plan names none)";
    }
    return plan_path + ": refused";
}

int image_main(int argc, char **argv)
{
    CLI::App app{"rig-image: the device-record and plan partitions of an STM32F4 generator"};
    std::string device_path, plan_path, out_dir;
    bool autostart = false;
    std::string hal = "sim";
    app.add_option("-d,--device", device_path, "device file (TOML, docs/device-file.md)")
        ->required();
    app.add_option("-p,--plan", plan_path, "taught-data file (.rtd)")->required();
    app.add_option("-o,--out-dir", out_dir, "where device.bin, plan.bin and partitions.hex go")
        ->required();
    app.add_flag("--autostart", autostart,
                 "arm and start the plan at boot, with no host (emulator tests and bench demos)");
    app.add_option("--hal", hal,
                   "the image's back-end: sim (rig_generator_stm32f405, the simulated servo) or "
                   "can (rig_generator_stm32f405_can, CiA 402 drives from the [can] section)")
        ->check(CLI::IsMember({"sim", "can"}));
    if (auto status = rig::parse_command_line(app, argc, argv, 2)) return *status;

    std::string error;
    std::string unusable = rig::output_dir_problem(out_dir, "--out-dir");
    if (unusable.empty()) {
        std::vector<std::string> outputs;
        for (const char *name : {"device.bin", "plan.bin", "partitions.hex"}) {
            outputs.push_back(out_dir + "/" + name);
            outputs.push_back(out_dir + "/" + name + ".partial");
        }
        unusable = rig::overwrite_problem(outputs, {device_path, plan_path});
    }
    if (!unusable.empty()) {
        std::fprintf(stderr, "rig-image: %s\n", unusable.c_str());
        return 2;
    }
    auto device = rig::load_device_file(device_path, error);
    if (!device) {
        std::fprintf(stderr, "rig-image: %s\n", error.c_str());
        return 2;
    }
    std::uint32_t reload;
    int core_clock;
    if (rig_stm32f4_systick_reload(RIG_STM32F4_CORE_HZ, device->device.period_ns, &reload,
                                   &core_clock) != 0) {
        std::fprintf(stderr, "rig-image: %s: period %u ns: not a whole number of the "
                             "generator's %u Hz (or %u Hz) clock cycles, or over %u ms\n",
                     device_path.c_str(), device->device.period_ns, RIG_STM32F4_CORE_HZ,
                     RIG_STM32F4_CORE_HZ / 8u,
                     static_cast<unsigned>(0x1000000ull * 8u * 1000u / RIG_STM32F4_CORE_HZ));
        return 2;
    }
    std::vector<std::uint8_t> plan;
    if (!read_bytes(plan_path, plan, error)) {
        std::fprintf(stderr, "rig-image: %s\n", error.c_str());
        return 2;
    }
    if (plan.size() > RIG_PLAN_SIZE) {
        std::fprintf(stderr, "rig-image: %s: %zu bytes; the plan partition holds %u\n",
                     plan_path.c_str(), plan.size(), RIG_PLAN_SIZE);
        return 2;
    }
    rig_td_reader reader;
    rig_plan_report report;
    if (rig_plan_check(&reader, plan.data(), plan.size(), &device->device,
                       RIG_STM32F4_SAMPLE_FIFO_CAPACITY, &report) != RIG_PLAN_OK) {
        std::fprintf(stderr, "rig-image: %s\n",
                     describe_plan_report(report, plan_path, device->device).c_str());
        return 2;
    }
    if (report.length != plan.size()) {
        std::fprintf(stderr, "rig-image: %s: %zu bytes after the end of the plan\n",
                     plan_path.c_str(), plan.size() - report.length);
        return 2;
    }

    if (hal == "can" && !device->can.present) {
        std::fprintf(stderr, "rig-image: %s: --hal can needs a [can] section (docs/can-bus.md)\n",
                     device_path.c_str());
        return 2;
    }
    if (hal == "can" && device->device.mode != RIG_OUTPUT_POSITION) {
        std::fprintf(stderr, "rig-image: %s: output_mode velocity: the CANopen master streams "
                             "positions (CiA 402 cyclic synchronous position)\n",
                     device_path.c_str());
        return 2;
    }
    if (hal == "can" && device->device.period_ns % 1000u != 0) {
        std::fprintf(stderr, "rig-image: %s: period %u ns: the CANopen master needs whole "
                             "microseconds (0x60C2)\n",
                     device_path.c_str(), device->device.period_ns);
        return 2;
    }
    // The simulated servo starts where the plan does.
    rig_device_record record{};
    record.hal = hal == "can" ? RIG_RECORD_HAL_CAN : RIG_RECORD_HAL_SIM;
    record.flags = autostart ? RIG_RECORD_FLAG_AUTOSTART : 0u;
    record.device = device->device;
    double start[RIG_MAX_JOINTS] = {};
    {
        rig_td_reader r;
        rig_td_reader_init(&r);
        std::size_t at = 0, consumed = 0;
        // The plan checked whole above, so its first sample comes (after the header and,
        // in version 3, the events) before its end.
        rig_td_result got;
        while ((got = rig_td_reader_feed(&r, plan.data() + at, plan.size() - at,
                                         &consumed)) == RIG_TD_HEADER ||
               got == RIG_TD_EVENT) {
            at += consumed;
        }
        for (int j = 0; j < r.header.joint_count; j++) start[j] = r.sample[j];
    }
    if (record.hal == RIG_RECORD_HAL_CAN) {
        record.can = rig::make_can_master_config(*device);
    } else {
        record.sim = rig::make_sim_config(*device, start);
    }
    std::vector<std::uint8_t> record_bytes(RIG_DEVICE_RECORD_MAX_SIZE);
    std::int32_t length = rig_device_record_write(&record, record_bytes.data(),
                                                  record_bytes.size());
    if (length < 0) {
        std::fprintf(stderr, "rig-image: %s: cannot be written as a device record (%s)\n",
                     device_path.c_str(),
                     rig_record_result_name(static_cast<rig_record_result>(length)));
        return 2;
    }
    record_bytes.resize(static_cast<std::size_t>(length));
    // Read back as the generator will, so its checks (rig_sim_init's among them) run here.
    rig_device_record again;
    rig_record_error record_error;
    rig_record_result back = rig_device_record_read(record_bytes.data(), record_bytes.size(),
                                                    &again, &record_error);
    if (back != RIG_RECORD_OK) {
        std::string where;
        if (back == RIG_RECORD_ERR_FIELD) {
            where = std::string(", field ") + record_error.field;
            if (record_error.joint >= 0)
                where += ", joint " + std::to_string(record_error.joint + 1);
        }
        std::fprintf(stderr, "rig-image: %s: the generator would refuse its record: %s%s\n",
                     device_path.c_str(), rig_record_result_name(back), where.c_str());
        return 2;
    }

    std::filesystem::create_directories(out_dir);
    auto bytes_writer = [](const std::vector<std::uint8_t> &b) {
        return [&b](std::ostream &out) {
            out.write(reinterpret_cast<const char *>(b.data()),
                      static_cast<std::streamsize>(b.size()));
            return static_cast<bool>(out);
        };
    };
    const std::string dir = out_dir + "/";
    if (!rig::write_file_atomically(dir + "device.bin", bytes_writer(record_bytes), error) ||
        !rig::write_file_atomically(dir + "plan.bin", bytes_writer(plan), error) ||
        !rig::write_file_atomically(
            dir + "partitions.hex",
            [&](std::ostream &out) {
                put_hex_block(out, RIG_DEVICE_RECORD_ADDRESS, record_bytes);
                put_hex_block(out, RIG_PLAN_ADDRESS, plan);
                put_hex_record(out, 1, 0, nullptr, 0);
                return static_cast<bool>(out);
            },
            error)) {
        std::fprintf(stderr, "rig-image: %s\n", error.c_str());
        return 1;
    }
    std::printf("rig-image: device record %d bytes at 0x%08X, plan %zu bytes (%u samples) at "
                "0x%08X%s\n",
                length, RIG_DEVICE_RECORD_ADDRESS, plan.size(), report.header.sample_count,
                RIG_PLAN_ADDRESS, autostart ? ", autostart" : "");
    return 0;
}

} // namespace

int main(int argc, char **argv)
{
    // An exception (a file system error, say) ends the tool as a failed write does.
    return rig::run_tool("rig-image", 1, [&] { return image_main(argc, argv); });
}
