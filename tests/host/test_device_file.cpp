// Device files: the paper's example loads, and every kind of bad field is refused with the
// file, line, field and value in the message.
#include <cstdio>
#include <fstream>
#include <string>

#include "device_file.hpp"

// After the C++ headers: CMocka's fail() macro would clash with std::ios::fail().
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

namespace {

const char *good = R"([device]
robot_model = "paper-3r"
period_s = 0.001
output_mode = "velocity"

[joint_defaults]
kp = 23.0
kv = 150.0
mu1 = -60.0
mu2 = -60.0
accel_limit = 11.8
position_min = -3.0
position_max = 3.0
following_error_limit = 0.1
start_tolerance = 0.005
volts_per_rad_s = 2.5
volts_limit = 5.0

[[joint]]
[[joint]]
kv = 140.0
[[joint]]
)";

std::string write_temp(const std::string &text)
{
    static int counter = 0;
    std::string path = "device_test_" + std::to_string(counter++) + ".toml";
    std::ofstream(path) << text;
    return path;
}

std::string replace(std::string text, const std::string &from, const std::string &to)
{
    std::size_t at = text.find(from);
    assert_true(at != std::string::npos);
    return text.replace(at, from.size(), to);
}

// Loads text that must be refused; returns the message.
std::string refusal(const std::string &text)
{
    std::string path = write_temp(text), error;
    assert_false(rig::load_device_file(path, error).has_value());
    std::remove(path.c_str());
    std::printf("# %s\n", error.c_str());
    assert_true(error.find(path) == 0);
    return error;
}

void contains(const std::string &haystack, const std::string &needle)
{
    if (haystack.find(needle) == std::string::npos) {
        fail_msg("'%s' not in '%s'", needle.c_str(), haystack.c_str());
    }
}

void loads_defaults_and_overrides(void **)
{
    std::string path = write_temp(good), error;
    auto file = rig::load_device_file(path, error);
    std::remove(path.c_str());
    assert_true(file.has_value());
    assert_int_equal(file->device.joint_count, 3);
    assert_int_equal(file->device.period_ns, 1000000);
    assert_int_equal(file->device.mode, RIG_OUTPUT_VELOCITY);
    assert_true(file->device.joint[0].kv == 150.0);
    assert_true(file->device.joint[1].kv == 140.0);
    assert_int_equal(file->device.joint[2].compensator, RIG_COMPENSATOR_POLE_ZERO);
    assert_string_equal(file->device.robot_model, "paper-3r");
}

void loads_the_paper_example(void **)
{
    std::string error;
    auto file = rig::load_device_file(RIG_EXAMPLES "/paper_device.toml", error);
    if (!file) fail_msg("%s", error.c_str());
    assert_true(file->device.joint[2].mu1 == -60.0);
    assert_true(file->device.joint[0].kp == 23.0);
}

void loads_the_can_example(void **)
{
    std::string error;
    auto file = rig::load_device_file(RIG_EXAMPLES "/cia402_device.toml", error);
    if (!file) fail_msg("%s", error.c_str());
    assert_int_equal(file->device.mode, RIG_OUTPUT_POSITION);
    assert_true(file->can.present);
    assert_string_equal(file->can.interface.c_str(), "can0");
    assert_int_equal(file->can.node_ids.size(), 3);
    assert_true(file->device.joint[2].position_min == 0.2);
}

void reads_what_can_start_up_checks(void **)
{
    const std::string can = "\n[can]\ncounts_per_rad = [1.0, 1.0, 1.0]\n";
    std::string path = write_temp(good + can + "pdo_mapping = \"verify\"\n"
                                              "device_type = 0x00020192\nvendor_id = 0x12\n"),
                error;
    auto file = rig::load_device_file(path, error);
    std::remove(path.c_str());
    if (!file) fail_msg("%s", error.c_str());
    assert_string_equal(file->can.pdo_mapping.c_str(), "verify");
    assert_int_equal(file->can.device_type, 0x00020192u);
    assert_int_equal(file->can.identity[0], 0x12u);
    assert_int_equal(file->can.identity_check, 0x1u); /* only what the file names */
    path = write_temp(good + can);
    file = rig::load_device_file(path, error);
    std::remove(path.c_str());
    assert_string_equal(file->can.pdo_mapping.c_str(), "configure");
    assert_int_equal(file->can.device_type, 0u);
    assert_int_equal(file->can.identity_check, 0u);
    contains(refusal(good + can + "pdo_mapping = \"remap\"\n"),
             "'pdo_mapping' must be one of configure, verify");
    contains(refusal(good + can + "serial_number = -1\n"), "'serial_number'");
    assert_int_equal(file->can.master_node_id, 127u);
    contains(refusal(good + can + "master_node_id = 2\n"), "also a drive's");
    contains(refusal(good + can + "drive_consumer_timeout_ms = 100\n"),
             "must be longer than 'master_heartbeat_ms'");
    /* Timing: the SYNC counter, its echo, the late limit, each refusal naming its field. */
    assert_int_equal(file->can.sync_counter, 0u);
    assert_int_equal(file->can.cycle_echo, 0u);
    assert_int_equal(file->can.late_limit, 3u);
    path = write_temp(good + can + "sync_counter = 240\ncycle_echo = 0x20010008\nlate_limit = 5\n");
    file = rig::load_device_file(path, error);
    std::remove(path.c_str());
    if (!file) fail_msg("%s", error.c_str());
    assert_int_equal(file->can.sync_counter, 240u);
    assert_int_equal(file->can.cycle_echo, 0x20010008u);
    assert_int_equal(file->can.late_limit, 5u);
    contains(refusal(good + can + "sync_counter = 1\n"), "'sync_counter' must be 0 (no counter) or 2..240");
    contains(refusal(good + can + "sync_counter = 241\n"), "'sync_counter'");
    contains(refusal(good + can + "cycle_echo = 0x20010008\n"), "with 'sync_counter' set");
    contains(refusal(good + can + "sync_counter = 240\ncycle_echo = 0x20010010\n"),
             "'cycle_echo' must be the mapping entry of an 8-bit object");
    contains(refusal(good + can + "late_limit = 0\n"), "'late_limit'");
}

void refuses_non_positive_gain(void **)
{
    std::string e = refusal(replace(good, "kv = 140.0", "kv = -140.0"));
    contains(e, ":21:");
    contains(e, "joint 2");
    contains(e, "'kv'");
    contains(e, "-140");
}

void refuses_unstable_pole(void **)
{
    contains(refusal(replace(good, "mu2 = -60.0", "mu2 = 60.0")), "'mu2' must be negative");
}

void refuses_missing_field(void **)
{
    std::string e = refusal(replace(good, "accel_limit = 11.8\n", ""));
    contains(e, "missing field 'accel_limit'");
}

void refuses_unknown_field(void **)
{
    contains(refusal(replace(good, "kp = 23.0", "kpp = 23.0")), "unknown field 'kpp'");
}

void refuses_unknown_table(void **)
{
    contains(refusal(std::string(good) + "[servo]\nx = 1\n"), "unknown table 'servo'");
}

void refuses_wrong_type(void **)
{
    contains(refusal(replace(good, "kp = 23.0", "kp = \"fast\"")), "'kp' must be a finite number");
}

void refuses_non_finite_number(void **)
{
    contains(refusal(replace(good, "kp = 23.0", "kp = nan")), "'kp' must be a finite number");
    contains(refusal(replace(good, "kp = 23.0", "kp = inf")), "'kp' must be a finite number");
}

void refuses_bad_mode(void **)
{
    contains(refusal(replace(good, "\"velocity\"", "\"torque\"")), "must be one of position, velocity");
}

void refuses_bad_period(void **)
{
    contains(refusal(replace(good, "period_s = 0.001", "period_s = 0.0")), "'period_s' must be positive");
    contains(refusal(replace(good, "period_s = 0.001", "period_s = 0.00000000015")), "whole number of nanoseconds");
}

void refuses_inverted_range(void **)
{
    contains(refusal(replace(good, "position_max = 3.0", "position_max = -4.0")), "position_max must be above");
}

void refuses_start_tolerance_above_following_limit(void **)
{
    contains(refusal(replace(good, "start_tolerance = 0.005", "start_tolerance = 0.2")),
             "start_tolerance must not exceed following_error_limit");
}

void refuses_bad_frozen_encoder_fields(void **)
{
    std::string e = refusal(replace(good, "kp = 23.0", "kp = 23.0\nencoder_frozen_motion = -0.001"));
    contains(e, "'encoder_frozen_motion'");
    contains(e, "-0.001");
    contains(refusal(replace(good, "kp = 23.0", "kp = 23.0\nencoder_frozen_motion = nan")),
             "'encoder_frozen_motion' must be a finite number");
    contains(refusal(replace(good, "period_s = 0.001", "period_s = 0.001\nencoder_frozen_ticks = 0")),
             "'encoder_frozen_ticks'");
}

void loads_frozen_encoder_defaults(void **)
{
    std::string path = write_temp(good), error;
    auto file = rig::load_device_file(path, error);
    std::remove(path.c_str());
    assert_true(file.has_value());
    assert_int_equal(file->device.encoder_frozen_ticks, 20);
    assert_true(file->device.joint[1].encoder_frozen_motion == 1e-3);
}

void refuses_too_many_joints(void **)
{
    std::string text = good;
    for (int i = 0; i < 6; i++) text += "[[joint]]\n";
    contains(refusal(text), "need 1 to 8 [[joint]] tables");
}

void refuses_syntax_error(void **)
{
    std::string e = refusal(replace(good, "kp = 23.0", "kp = = 23.0"));
    contains(e, ":7:");
}

void refuses_missing_file(void **)
{
    std::string error;
    assert_false(rig::load_device_file("no/such/file.toml", error).has_value());
    contains(error, "no/such/file.toml");
}

} // namespace

int main()
{
    const CMUnitTest tests[] = {
        cmocka_unit_test(loads_defaults_and_overrides),
        cmocka_unit_test(loads_the_paper_example),
        cmocka_unit_test(loads_the_can_example),
        cmocka_unit_test(reads_what_can_start_up_checks),
        cmocka_unit_test(refuses_non_positive_gain),
        cmocka_unit_test(refuses_unstable_pole),
        cmocka_unit_test(refuses_missing_field),
        cmocka_unit_test(refuses_unknown_field),
        cmocka_unit_test(refuses_unknown_table),
        cmocka_unit_test(refuses_wrong_type),
        cmocka_unit_test(refuses_non_finite_number),
        cmocka_unit_test(refuses_bad_mode),
        cmocka_unit_test(refuses_bad_period),
        cmocka_unit_test(refuses_inverted_range),
        cmocka_unit_test(refuses_start_tolerance_above_following_limit),
        cmocka_unit_test(refuses_bad_frozen_encoder_fields),
        cmocka_unit_test(loads_frozen_encoder_defaults),
        cmocka_unit_test(refuses_too_many_joints),
        cmocka_unit_test(refuses_syntax_error),
        cmocka_unit_test(refuses_missing_file),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
