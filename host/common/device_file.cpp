#include "device_file.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>
#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>

#include "file_checks.hpp"
#include "toml_rules.hpp"

namespace rig {

namespace {

struct FieldError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Reads fields of one table (falling back to a defaults table), and reports every problem as
// "file:line:column: where: field 'name' ...".
class Fields {
public:
    Fields(std::string path, const toml::table &table, std::string where,
           const toml::table *defaults = nullptr)
        : path_(std::move(path)), table_(table), where_(std::move(where)), defaults_(defaults)
    {
    }

    void allow_only(const std::set<std::string> &known) const
    {
        for (const auto &[key, node] : table_) {
            if (known.count(std::string(key.str())) == 0) {
                fail(node, "unknown field '" + std::string(key.str()) + "'");
            }
        }
    }

    double number(const std::string &key) const
    {
        const toml::node &node = require(key);
        std::string problem;
        std::optional<double> value = toml_rules::exact_number(node, problem);
        if (!value && node.is_integer()) fail(node, "field '" + key + "' " + problem);
        if (!value || !std::isfinite(*value)) {
            fail(node, "field '" + key + "' must be a finite number, got " + text(node));
        }
        return *value;
    }

    bool has(const std::string &key) const { return find(key) != nullptr; }

    double number(const std::string &key, double fallback) const
    {
        return find(key) ? number(key) : fallback;
    }

    double positive(const std::string &key) const
    {
        double value = number(key);
        if (!(value > 0.0)) fail(require(key), "field '" + key + "' must be positive, got " + text(require(key)));
        return value;
    }

    double negative(const std::string &key) const
    {
        double value = number(key);
        if (!(value < 0.0)) fail(require(key), "field '" + key + "' must be negative (a stable pole), got " + text(require(key)));
        return value;
    }

    unsigned count(const std::string &key, unsigned fallback, unsigned low, unsigned high) const
    {
        const toml::node *node = find(key);
        if (!node) return fallback;
        std::optional<int64_t> value = node->value_exact<int64_t>();
        if (!value || *value < low || *value > high) {
            fail(*node, "field '" + key + "' must be an integer from " + std::to_string(low) +
                            " to " + std::to_string(high) + ", got " + text(*node));
        }
        return static_cast<unsigned>(*value);
    }

    bool flag(const std::string &key, bool fallback) const
    {
        const toml::node *node = find(key);
        if (!node) return fallback;
        std::optional<bool> value = node->value_exact<bool>();
        if (!value) fail(*node, "field '" + key + "' must be true or false, got " + text(*node));
        return *value;
    }

    std::string word(const std::string &key, const std::set<std::string> &choices,
                     const std::string &fallback) const
    {
        return find(key) ? word(key, choices) : fallback;
    }

    std::string word(const std::string &key, const std::set<std::string> &choices) const
    {
        const toml::node &node = require(key);
        std::optional<std::string> value = node.value_exact<std::string>();
        if (!value || (!choices.empty() && choices.count(*value) == 0)) {
            std::string list;
            for (const auto &c : choices) list += (list.empty() ? "" : ", ") + c;
            fail(node, "field '" + key + "' must be one of " + list + ", got " + text(node));
        }
        return *value;
    }

    std::string name(const std::string &key, std::size_t max_length) const
    {
        const toml::node *node = find(key);
        if (!node) return "";
        std::optional<std::string> value = node->value_exact<std::string>();
        if (!value || value->size() > max_length) {
            fail(*node, "field '" + key + "' must be a string of at most " +
                            std::to_string(max_length) + " characters, got " + text(*node));
        }
        for (char c : *value) {
            if (c < 0x20 || c > 0x7E) fail(*node, "field '" + key + "' must be printable ASCII");
        }
        return *value;
    }

    const toml::node &require(const std::string &key) const
    {
        const toml::node *node = find(key);
        if (!node) {
            std::ostringstream message;
            message << path_ << ":" << table_.source().begin.line << ":"
                    << table_.source().begin.column << ": " << where_ << ": missing field '"
                    << key << "'";
            throw FieldError(message.str());
        }
        return *node;
    }

    [[noreturn]] void fail(const toml::node &node, const std::string &what) const
    {
        std::ostringstream message;
        message << path_ << ":" << node.source().begin.line << ":" << node.source().begin.column
                << ": " << where_ << ": " << what;
        throw FieldError(message.str());
    }

private:
    const toml::node *find(const std::string &key) const
    {
        if (const toml::node *node = table_.get(key)) return node;
        return defaults_ ? defaults_->get(key) : nullptr;
    }

public:
    static std::string text(const toml::node &node) { return toml_rules::shown(node); }

    static std::string text_of(double value)
    {
        std::ostringstream out;
        out << value;
        return out.str();
    }

private:
    std::string path_;
    const toml::table &table_;
    std::string where_;
    const toml::table *defaults_;
};

const std::set<std::string> joint_fields = {
    "kp", "kv", "compensator", "mu1", "mu2", "accel_limit", "position_min", "position_max",
    "following_error_limit", "start_tolerance", "encoder_frozen_motion", "volts_per_rad_s",
    "volts_limit"};

const toml::table &table_at(const std::string &path, const toml::table &root,
                            const std::string &key)
{
    const toml::table *table = root[key].as_table();
    if (!table) {
        throw FieldError(path + ": missing table [" + key + "]");
    }
    return *table;
}

rig_joint_config read_joint(const Fields &f, rig_output_mode mode)
{
    f.allow_only(joint_fields);
    rig_joint_config j{};
    j.kp = f.positive("kp");
    j.kv = f.positive("kv");
    j.compensator = *compensator_mode(f.word("compensator", {"off", "pole-zero", "preview-inverse"}, "pole-zero"));
    // The poles are read whenever given, so that a simulation may switch eq. (15) on.
    if (j.compensator == RIG_COMPENSATOR_POLE_ZERO || f.has("mu1") || f.has("mu2")) {
        j.mu1 = f.negative("mu1");
        j.mu2 = f.negative("mu2");
    }
    j.accel_limit = f.positive("accel_limit");
    j.position_min = f.number("position_min");
    j.position_max = f.number("position_max");
    if (!(j.position_min < j.position_max)) {
        f.fail(f.require("position_max"), "position_max must be above position_min");
    }
    j.following_error_limit = f.positive("following_error_limit");
    j.start_tolerance = f.positive("start_tolerance");
    if (j.start_tolerance > j.following_error_limit) {
        f.fail(f.require("start_tolerance"), "start_tolerance must not exceed "
                                             "following_error_limit (an accepted start would "
                                             "fault at once)");
    }
    j.encoder_frozen_motion = f.has("encoder_frozen_motion") ? f.positive("encoder_frozen_motion")
                                                             : 1e-3;
    if (mode == RIG_OUTPUT_VELOCITY) {
        j.volts_per_rad_s = f.positive("volts_per_rad_s");
        j.volts_limit = f.positive("volts_limit");
    }
    return j;
}

// How long without fresh feedback before the fault, as ticks of period (s): feedback_stale_s
// (seconds), or feedback_stale_ticks as older files give it; either at most 0.1 s
// (RIG_FEEDBACK_STALE_MAX_NS), or one tick. The default is 3 ticks, within that bound.
uint32_t stale_ticks(const Fields &f, double period)
{
    const double max_s = RIG_FEEDBACK_STALE_MAX_NS * 1e-9;
    const uint32_t max_ticks = std::max<uint32_t>(1, static_cast<uint32_t>(
                                                         std::floor(max_s / period + 1e-9)));
    if (f.has("feedback_stale_s")) {
        if (f.has("feedback_stale_ticks")) {
            f.fail(f.require("feedback_stale_ticks"), "give feedback_stale_s or "
                                                      "feedback_stale_ticks, not both");
        }
        const double seconds = f.positive("feedback_stale_s");
        const double ticks = std::round(seconds / period);
        if (ticks < 1 || ticks > max_ticks) {
            f.fail(f.require("feedback_stale_s"),
                   "field 'feedback_stale_s' must be from one period (period_s) to " +
                       Fields::text_of(std::max(max_s, period)) + " s, got " +
                       Fields::text(f.require("feedback_stale_s")));
        }
        return static_cast<uint32_t>(ticks);
    }
    const unsigned ticks = f.count("feedback_stale_ticks", std::min(3u, max_ticks), 1, 0xFFFFFFFFu);
    if (ticks > max_ticks) {
        f.fail(f.require("feedback_stale_ticks"),
               "field 'feedback_stale_ticks' = " + std::to_string(ticks) + " is " +
                   Fields::text_of(ticks * period) + " s without fresh feedback at period_s " +
                   Fields::text_of(period) + "; at most " + Fields::text_of(max_s) +
                   " s is allowed: write feedback_stale_s (seconds), e.g. feedback_stale_s = " +
                   Fields::text_of(std::min(max_s, 3 * period)));
    }
    return ticks;
}

void read_device(const std::string &path, const toml::table &root, DeviceFile &out)
{
    Fields f(path, table_at(path, root, "device"), "[device]");
    f.allow_only({"robot_model", "period_s", "output_mode", "feedback_stale_s",
                  "feedback_stale_ticks", "encoder_frozen_ticks", "saturation_fault_ticks"});
    rig_device_config &d = out.device;
    std::string model = f.name("robot_model", RIG_MODEL_NAME_SIZE);
    std::copy(model.begin(), model.end(), d.robot_model);
    double period = f.positive("period_s");
    double period_ns = std::round(period * 1e9);
    if (period_ns < RIG_TD_MIN_PERIOD_NS || period_ns > RIG_TD_MAX_PERIOD_NS ||
        std::fabs(period * 1e9 - period_ns) > 1e-3) {
        f.fail(f.require("period_s"), "field 'period_s' must be a whole number of nanoseconds "
                                      "from 50e-6 to 1 s");
    }
    d.period_ns = static_cast<uint32_t>(period_ns);
    d.mode = f.word("output_mode", {"position", "velocity"}) == "position"
                 ? RIG_OUTPUT_POSITION
                 : RIG_OUTPUT_VELOCITY;
    d.feedback_stale_ticks = stale_ticks(f, period);
    d.encoder_frozen_ticks = f.count("encoder_frozen_ticks", 20, 1, 100000);
    d.saturation_fault_ticks = f.count("saturation_fault_ticks", 50, 1, 100000000);
}

void read_joints(const std::string &path, const toml::table &root, DeviceFile &out)
{
    const toml::table *defaults = root["joint_defaults"].as_table();
    if (defaults) Fields(path, *defaults, "[joint_defaults]").allow_only(joint_fields);
    const toml::array *joints = root["joint"].as_array();
    if (!joints || joints->empty() || joints->size() > RIG_MAX_JOINTS) {
        throw FieldError(path + ": need 1 to " + std::to_string(RIG_MAX_JOINTS) +
                         " [[joint]] tables");
    }
    out.device.joint_count = static_cast<uint16_t>(joints->size());
    for (std::size_t i = 0; i < joints->size(); i++) {
        const toml::table *table = (*joints)[i].as_table();
        if (!table) throw FieldError(path + ": [[joint]] " + std::to_string(i + 1) + " is not a table");
        Fields f(path, *table, "joint " + std::to_string(i + 1), defaults);
        out.device.joint[i] = read_joint(f, out.device.mode);
    }
}

void read_sim(const std::string &path, const toml::table &root, DeviceFile &out)
{
    const toml::table *table = root["sim"].as_table();
    if (!table) return;
    Fields f(path, *table, "[sim]");
    f.allow_only({"dac_bits", "encoder_counts_per_rev", "drive_velocity_limit",
                  "accel_saturation", "kp_scale", "kv_scale"});
    out.sim.dac_bits = f.count("dac_bits", 16, 0, 24);
    out.sim.encoder_counts_per_rev = f.count("encoder_counts_per_rev", 0, 0, 1u << 30);
    out.sim.drive_velocity_limit = f.number("drive_velocity_limit", 0.0);
    out.sim.accel_saturation = f.number("accel_saturation", 0.0);
    if (out.sim.accel_saturation < 0.0) {
        f.fail(f.require("accel_saturation"), "field 'accel_saturation' must not be negative");
    }
    out.sim.kp_scale = f.number("kp_scale", 1.0);
    out.sim.kv_scale = f.number("kv_scale", 1.0);
    if (!(out.sim.kp_scale > 0.0)) f.fail(f.require("kp_scale"), "field 'kp_scale' must be positive");
    if (!(out.sim.kv_scale > 0.0)) f.fail(f.require("kv_scale"), "field 'kv_scale' must be positive");
    if (out.sim.drive_velocity_limit < 0.0) {
        f.fail(f.require("drive_velocity_limit"), "field 'drive_velocity_limit' must not be negative");
    }
}

// [can]: interface, node ids and scales per joint, timeouts, lockstep, what start-up does with
// the PDO mapping and which identity it checks (docs/can-bus.md).
void read_can(const std::string &path, const toml::table &root, DeviceFile &out)
{
    const toml::table *table = root["can"].as_table();
    if (!table) return;
    Fields f(path, *table, "[can]");
    f.allow_only({"interface", "node_ids", "counts_per_rad", "heartbeat_producer_ms",
                  "heartbeat_timeout_ms", "silent_cycles", "boot_timeout_ms", "sdo_timeout_ms",
                  "enable_timeout_ms", "lockstep", "lockstep_timeout_ms", "pdo_mapping",
                  "device_type", "vendor_id", "product_code", "revision_number",
                  "serial_number", "master_node_id", "master_heartbeat_ms",
                  "drive_consumer_timeout_ms", "sync_counter", "cycle_echo", "late_limit"});
    CanOptions &c = out.can;
    c.present = true;
    unsigned joints = out.device.joint_count;
    if (table->get("interface")) c.interface = f.name("interface", 15);
    if (c.interface.empty()) f.fail(f.require("interface"), "field 'interface' must not be empty");
    auto list = [&](const std::string &key) -> const toml::array & {
        const toml::node &node = f.require(key);
        const toml::array *array = node.as_array();
        if (!array || array->size() != joints) {
            f.fail(node, "field '" + key + "' must be an array of one value per joint (" +
                             std::to_string(joints) + ")");
        }
        return *array;
    };
    if (table->get("node_ids")) {
        std::set<int64_t> seen;
        for (const toml::node &n : list("node_ids")) {
            std::optional<int64_t> id = n.value_exact<int64_t>();
            if (!id || *id < 1 || *id > 127 || !seen.insert(*id).second) {
                f.fail(n, "field 'node_ids' must hold distinct integers from 1 to 127");
            }
            c.node_ids.push_back(static_cast<unsigned>(*id));
        }
    } else {
        for (unsigned j = 0; j < joints; j++) c.node_ids.push_back(j + 1);
    }
    for (const toml::node &n : list("counts_per_rad")) {
        std::optional<double> v = n.value<double>();
        if (!v || !std::isfinite(*v) || *v == 0.0) {
            f.fail(n, "field 'counts_per_rad' must hold finite nonzero numbers");
        }
        c.counts_per_rad.push_back(*v);
    }
    c.heartbeat_producer_ms = f.count("heartbeat_producer_ms", 100, 0, 65535);
    c.heartbeat_timeout_ms = f.count("heartbeat_timeout_ms", 350, 0, 600000);
    c.silent_cycles = f.count("silent_cycles", 10, 1, 100000);
    c.boot_timeout_ms = f.count("boot_timeout_ms", 2000, 1, 600000);
    c.sdo_timeout_ms = f.count("sdo_timeout_ms", 500, 1, 600000);
    c.enable_timeout_ms = f.count("enable_timeout_ms", 2000, 1, 600000);
    c.lockstep = f.flag("lockstep", false);
    c.lockstep_timeout_ms = f.count("lockstep_timeout_ms", 200, 1, 600000);
    c.pdo_mapping = f.word("pdo_mapping", {"configure", "verify"}, "configure");
    c.device_type = f.count("device_type", 0, 1, 0xFFFFFFFFu);
    const char *identity[4] = {"vendor_id", "product_code", "revision_number", "serial_number"};
    for (unsigned k = 0; k < 4; k++) {
        if (!f.has(identity[k])) continue;
        c.identity[k] = f.count(identity[k], 0, 0, 0xFFFFFFFFu);
        c.identity_check |= 1u << k;
    }
    c.master_node_id = f.count("master_node_id", 127, 1, 127);
    for (unsigned id : c.node_ids) {
        if (id == c.master_node_id) {
            f.fail(f.require(table->get("master_node_id") ? "master_node_id" : "node_ids"),
                   "the master's node id " + std::to_string(id) + " is also a drive's "
                   "(field 'master_node_id', default 127)");
        }
    }
    c.master_heartbeat_ms = f.count("master_heartbeat_ms", 100, 0, 65535);
    c.drive_consumer_timeout_ms = f.count("drive_consumer_timeout_ms", 350, 1, 65535);
    if (c.master_heartbeat_ms > 0 && c.drive_consumer_timeout_ms <= c.master_heartbeat_ms) {
        f.fail(f.require("drive_consumer_timeout_ms"),
               "field 'drive_consumer_timeout_ms' must be longer than 'master_heartbeat_ms' (" +
                   std::to_string(c.master_heartbeat_ms) + ")");
    }
    c.sync_counter = f.count("sync_counter", 0, 0, 240);
    if (c.sync_counter == 1) {
        f.fail(f.require("sync_counter"),
               "field 'sync_counter' must be 0 (no counter) or 2..240 (CiA 301, 0x1019)");
    }
    c.cycle_echo = f.count("cycle_echo", 0, 0, 0xFFFFFFFFu);
    if (c.cycle_echo != 0 && ((c.cycle_echo & 0xFFu) != 8u || c.sync_counter == 0)) {
        f.fail(f.require("cycle_echo"),
               "field 'cycle_echo' must be the mapping entry of an 8-bit object (index << 16 | "
               "subindex << 8 | 8, e.g. 0x20010008), with 'sync_counter' set");
    }
    c.late_limit = f.count("late_limit", 3, 1, 1000);
}

// One value per joint from an array field of [comedi]; fallback fills a missing field (an
// empty fallback: the field is required). check returns what is wrong with a value, or "".
template <typename T>
std::vector<T> per_joint(const Fields &f, const toml::table &table, const std::string &key,
                         unsigned joints, const std::vector<T> &fallback,
                         const std::function<std::string(const toml::node &, T &)> &take)
{
    if (!table.get(key) && !fallback.empty()) return fallback;
    const toml::node &node = f.require(key);
    const toml::array *array = node.as_array();
    if (!array || array->size() != joints) {
        f.fail(node, "field '" + key + "' must be an array of one value per joint (" +
                         std::to_string(joints) + ")");
    }
    std::vector<T> out;
    for (const toml::node &n : *array) {
        T value{};
        std::string problem = take(n, value);
        if (!problem.empty()) f.fail(n, "field '" + key + "' " + problem + ", got " + Fields::text(n));
        out.push_back(value);
    }
    return out;
}

std::string take_index(const toml::node &n, unsigned &out, int64_t high)
{
    std::optional<int64_t> v = n.value_exact<int64_t>();
    if (!v || *v < 0 || *v > high) return "must hold integers from 0 to " + std::to_string(high);
    out = static_cast<unsigned>(*v);
    return "";
}

std::string take_finite(const toml::node &n, double &out, bool nonzero)
{
    std::optional<double> v = n.value<double>();
    if (!v || !std::isfinite(*v) || (nonzero && *v == 0.0)) {
        return nonzero ? "must hold finite nonzero numbers" : "must hold finite numbers";
    }
    out = *v;
    return "";
}

// [comedi]: device, subdevices, channels, ranges and scales per joint (docs/dac.md).
void read_comedi(const std::string &path, const toml::table &root, DeviceFile &out)
{
    const toml::table *table = root["comedi"].as_table();
    if (!table) return;
    Fields f(path, *table, "[comedi]");
    f.allow_only({"device", "feedback_device", "ao_subdevice", "ao_range", "ao_channels", "sign",
                  "output_offset_volts", "feedback", "counter_subdevices", "counts_per_rad",
                  "position_at_open", "ai_subdevice", "ai_range", "ai_reference", "ai_channels",
                  "ai_volts_per_rad", "ai_volts_at_zero", "lockstep", "lockstep_name",
                  "lockstep_timeout_ms"});
    ComediOptions &c = out.comedi;
    c.present = true;
    if (out.device.mode != RIG_OUTPUT_VELOCITY) {
        f.fail(*table, "the Comedi back-end sends velocity commands as volts: [device] "
                       "output_mode must be \"velocity\"");
    }
    unsigned joints = out.device.joint_count;
    if (table->get("device")) c.device = f.name("device", 63);
    if (c.device.empty()) f.fail(f.require("device"), "field 'device' must not be empty");
    c.feedback_device = f.name("feedback_device", 63);
    auto subdevice = [&](const std::string &key) {
        return table->get(key) ? static_cast<int>(f.count(key, 0, 0, 255)) : -1;
    };
    c.ao_subdevice = subdevice("ao_subdevice");
    c.ao_range = subdevice("ao_range");
    c.ai_subdevice = subdevice("ai_subdevice");
    c.ai_range = subdevice("ai_range");
    using Take = std::function<std::string(const toml::node &, unsigned &)>;
    using TakeNumber = std::function<std::string(const toml::node &, double &)>;
    Take channel = [](const toml::node &n, unsigned &v) { return take_index(n, v, 65535); };
    TakeNumber nonzero = [](const toml::node &n, double &v) { return take_finite(n, v, true); };
    TakeNumber any = [](const toml::node &n, double &v) { return take_finite(n, v, false); };
    c.ao_channels = per_joint<unsigned>(f, *table, "ao_channels", joints, {}, channel);
    c.sign = per_joint<int>(f, *table, "sign", joints, std::vector<int>(joints, 1),
                            [](const toml::node &n, int &v) -> std::string {
                                std::optional<int64_t> s = n.value_exact<int64_t>();
                                if (!s || (*s != 1 && *s != -1)) return "must hold 1 or -1";
                                v = static_cast<int>(*s);
                                return "";
                            });
    c.output_offset_volts = per_joint<double>(f, *table, "output_offset_volts", joints,
                                              std::vector<double>(joints, 0.0), any);
    c.feedback = f.word("feedback", {"counter", "analog"}, "counter");
    if (c.feedback == "counter") {
        if (table->get("counter_subdevices")) {
            Take index = [](const toml::node &n, unsigned &v) { return take_index(n, v, 31); };
            for (unsigned s : per_joint<unsigned>(f, *table, "counter_subdevices", joints, {}, index)) {
                c.counter_subdevices.push_back(static_cast<int>(s));
            }
        }
        c.counts_per_rad = per_joint<double>(f, *table, "counts_per_rad", joints, {}, nonzero);
        c.position_at_open = per_joint<double>(f, *table, "position_at_open", joints, {}, any);
    } else {
        c.ai_channels = per_joint<unsigned>(f, *table, "ai_channels", joints, {}, channel);
        c.ai_volts_per_rad = per_joint<double>(f, *table, "ai_volts_per_rad", joints, {}, nonzero);
        c.ai_volts_at_zero = per_joint<double>(f, *table, "ai_volts_at_zero", joints,
                                               std::vector<double>(joints, 0.0), any);
        c.ai_reference = f.word("ai_reference", {"ground", "common", "differential"}, "ground");
    }
    c.lockstep = f.flag("lockstep", false);
    if (table->get("lockstep_name")) c.lockstep_name = f.name("lockstep_name", 40);
    if (c.lockstep_name.empty() || c.lockstep_name.find('/') != std::string::npos) {
        f.fail(f.require("lockstep_name"), "field 'lockstep_name' must be a non-empty name "
                                           "without '/'");
    }
    c.lockstep_timeout_ms = f.count("lockstep_timeout_ms", 2000, 1, 600000);
}

// The firmware's verdict on the whole configuration (rig_device_config_explain: what eq. (15)
// can realise at the period, the loop's stability), placed at the field's line with its value.
std::string describe_config_problem(const std::string &path, int joint, const char *field,
                                    const char *allowed)
{
    std::string key(field);
    key = key.substr(0, key.find('/')); // "mu1/mu2": the first of the pair
    std::ostringstream message;
    message << path;
    toml::table root;
    try {
        root = toml::parse_file(path);
    } catch (const toml::parse_error &) {
    }
    const toml::node *node = nullptr;
    if (joint >= 0) {
        const toml::array *joints = root["joint"].as_array();
        const toml::table *table = joints ? (*joints)[joint].as_table() : nullptr;
        node = table ? table->get(key) : nullptr;
        if (!node) node = root["joint_defaults"][key].node();
    } else {
        node = root["device"][key].node();
    }
    if (node) message << ":" << node->source().begin.line << ":" << node->source().begin.column;
    message << ": " << (joint >= 0 ? "joint " + std::to_string(joint + 1) : "[device]")
            << ": field '" << field << "'";
    if (node) message << " = " << Fields::text(*node);
    message << ": must be " << allowed;
    return message.str();
}

} // namespace

std::optional<DeviceFile> load_device_file(const std::string &path, std::string &error)
{
    DeviceFile out;
    out.path = path;
    try {
        if (std::string problem = input_file_problem(path, "device file"); !problem.empty()) {
            throw FieldError(problem);
        }
        toml::table root = toml::parse_file(path);
        for (const auto &[key, node] : root) {
            std::string k(key.str());
            std::string problem;
            if (k == "joint") {
                problem = toml_rules::array_of_tables_problem(node, k);
            } else if (k == "device" || k == "joint_defaults" || k == "sim" || k == "can" ||
                       k == "comedi") {
                problem = toml_rules::table_problem(node, k);
            } else {
                problem = "unknown table '" + k + "'";
            }
            if (!problem.empty()) {
                std::ostringstream message;
                message << path << ":" << node.source().begin.line << ":"
                        << node.source().begin.column << ": " << problem;
                throw FieldError(message.str());
            }
        }
        read_device(path, root, out);
        read_joints(path, root, out);
        read_sim(path, root, out);
        read_can(path, root, out);
        read_comedi(path, root, out);
    } catch (const toml::parse_error &e) {
        std::ostringstream message;
        message << path << ":" << e.source().begin.line << ":" << e.source().begin.column
                << ": " << e.description();
        error = message.str();
        return std::nullopt;
    } catch (const FieldError &e) {
        error = e.what();
        return std::nullopt;
    }
    int joint = -1;
    const char *field = nullptr;
    const char *allowed = nullptr;
    if (rig_device_config_explain(&out.device, &joint, &field, &allowed) != 0) {
        error = describe_config_problem(path, joint, field, allowed);
        return std::nullopt;
    }
    return out;
}

rig_sim_config make_sim_config(const DeviceFile &file, const double *start)
{
    const rig_device_config &d = file.device;
    rig_sim_config sim{};
    sim.joint_count = d.joint_count;
    sim.period_s = d.period_ns * 1e-9;
    sim.mode = d.mode;
    for (int j = 0; j < d.joint_count; j++) {
        const rig_joint_config &c = d.joint[j];
        rig_sim_joint_config &s = sim.joint[j];
        s.kp = c.kp * file.sim.kp_scale;
        s.kv = c.kv * file.sim.kv_scale;
        s.initial_position = start[j];
        s.velocity_per_volt = c.volts_per_rad_s > 0.0 ? 1.0 / c.volts_per_rad_s : 1.0;
        s.dac_range_volts = c.volts_limit > 0.0 ? c.volts_limit : 10.0;
        s.dac_bits = file.sim.dac_bits;
        s.encoder_counts_per_rev = file.sim.encoder_counts_per_rev;
        s.drive_velocity_limit = file.sim.drive_velocity_limit;
        s.accel_saturation = file.sim.accel_saturation;
    }
    return sim;
}

rig_can_master_config make_can_master_config(const DeviceFile &file)
{
    const CanOptions &c = file.can;
    rig_can_master_config m{};
    rig_can_master_config_defaults(&m);
    m.axis_count = file.device.joint_count;
    m.period_us = file.device.period_ns / 1000u;
    m.heartbeat_producer_ms = static_cast<uint16_t>(c.heartbeat_producer_ms);
    m.heartbeat_timeout_ms = c.heartbeat_timeout_ms;
    m.silent_cycles = c.silent_cycles;
    m.boot_timeout_ms = c.boot_timeout_ms;
    m.sdo_timeout_ms = c.sdo_timeout_ms;
    m.enable_timeout_ms = c.enable_timeout_ms;
    m.pdo_setup = c.pdo_mapping == "verify" ? RIG_CAN_PDO_VERIFY : RIG_CAN_PDO_CONFIGURE;
    m.device_type = c.device_type;
    m.identity_check = static_cast<uint8_t>(c.identity_check);
    for (int k = 0; k < 4; k++) m.identity[k] = c.identity[k];
    m.master_node_id = static_cast<uint8_t>(c.master_node_id);
    m.master_heartbeat_ms = static_cast<uint16_t>(c.master_heartbeat_ms);
    m.drive_consumer_timeout_ms = static_cast<uint16_t>(c.drive_consumer_timeout_ms);
    m.sync_counter = static_cast<uint8_t>(c.sync_counter);
    m.cycle_echo = c.cycle_echo;
    m.late_limit = static_cast<uint16_t>(c.late_limit);
    for (int j = 0; j < file.device.joint_count && j < static_cast<int>(c.node_ids.size()) &&
                    j < static_cast<int>(c.counts_per_rad.size());
         j++) {
        m.axis[j].node_id = static_cast<uint8_t>(c.node_ids[j]);
        m.axis[j].counts_per_rad = c.counts_per_rad[j];
        m.axis[j].quick_stop_decel =
            rig_can_quick_stop_decel(file.device.joint[j].accel_limit, c.counts_per_rad[j]);
    }
    return m;
}

std::optional<rig_compensator_mode> compensator_mode(const std::string &name)
{
    if (name == "off") return RIG_COMPENSATOR_OFF;
    if (name == "pole-zero") return RIG_COMPENSATOR_POLE_ZERO;
    if (name == "preview-inverse") return RIG_COMPENSATOR_PREVIEW_INVERSE;
    return std::nullopt;
}

rig_td_device_expectation device_expectation(const rig_device_config &device)
{
    return rig_device_config_expectation(&device);
}

} // namespace rig
