#include "task_file.hpp"

#include "file_checks.hpp" // host/common
#include "toml_rules.hpp"

#include <toml++/toml.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>

namespace rig {

namespace {

constexpr double kMaxLinkLength = 100.0; // m
constexpr double kMaxToolSpeed = 100.0;  // m/s

// Reads fields of a parsed table, recording the first error with its line.
class FieldReader {
public:
    FieldReader(const toml::table &root, Task &task) : root_(root), task_(task) {}

    bool failed() const { return !error_.message.empty(); }
    const Error &error() const { return error_; }

    const toml::node *find(const std::string &dotted) const {
        return root_.at_path(dotted).node();
    }

    void fail(const std::string &field, const std::string &message) {
        if (failed())
            return;
        error_ = {where(task_, field), message};
    }

    void note_line(const std::string &field, const toml::node *node) {
        if (node)
            task_.lines[field] = static_cast<int>(node->source().begin.line);
    }

    // A required (or defaulted) finite number.
    double number(const std::string &field, bool required, double fallback) {
        const toml::node *node = find(field);
        note_line(field, node);
        if (!node) {
            if (required)
                fail(field, "missing (a number is required)");
            return fallback;
        }
        return number_of(field, node);
    }

    double number_of(const std::string &field, const toml::node *node) {
        note_line(field, node);
        std::string problem;
        const std::optional<double> exact = toml_rules::exact_number(*node, problem);
        if (!exact) {
            fail(field, problem);
            return 0;
        }
        const double v = *exact;
        if (!std::isfinite(v))
            fail(field, "must be finite, found " + show(v));
        return v;
    }

    double positive(const std::string &field, bool required, double fallback) {
        const double v = number(field, required, fallback);
        if (!failed() && !(v > 0))
            fail(field, "must be positive, found " + show(v));
        return v;
    }

    // A required array of three finite numbers.
    Vec3 vec3(const std::string &field) {
        const toml::node *node = find(field);
        note_line(field, node);
        if (!node) {
            fail(field, "missing (an array of 3 numbers is required)");
            return Vec3::Zero();
        }
        return vec3_of(field, node);
    }

    Vec3 vec3_of(const std::string &field, const toml::node *node) {
        note_line(field, node);
        const toml::array *arr = node->as_array();
        if (!arr || arr->size() != 3) {
            fail(field, "must be an array of 3 numbers, found " +
                            (arr ? "an array of " + std::to_string(arr->size())
                                 : std::string(type_name(node))));
            return Vec3::Zero();
        }
        Vec3 v;
        for (std::size_t i = 0; i < 3; ++i)
            v[static_cast<int>(i)] = number_of(field + "[" + std::to_string(i) + "]", arr->get(i));
        // Element lines are recorded under their own names; keep the array's line too.
        note_line(field, node);
        return v;
    }

    std::string text(const std::string &field, bool required, const std::string &fallback) {
        const toml::node *node = find(field);
        note_line(field, node);
        if (!node) {
            if (required)
                fail(field, "missing (a string is required)");
            return fallback;
        }
        if (!node->is_string()) {
            fail(field, std::string("must be a string, found ") + type_name(node));
            return fallback;
        }
        return *node->value<std::string>();
    }

    // Refuses a section that is not one table: [[name]] or name = value would otherwise be
    // passed over, and the task planned with the section's defaults.
    void tables_only(const std::set<std::string> &sections) {
        for (const std::string &name : sections) {
            const toml::node *node = find(name);
            if (!node)
                continue;
            note_line(name, node);
            if (const std::string problem = toml_rules::table_problem(*node, name); !problem.empty())
                fail(name, problem);
        }
    }

    // Refuses keys the format does not define, so a misspelt optional field is not silently
    // replaced by its default.
    void only_keys(const std::string &table, const std::set<std::string> &allowed) {
        const toml::table *t = table.empty() ? &root_ : root_.at_path(table).as_table();
        if (!t)
            return;
        for (const auto &[key, node] : *t) {
            const std::string name = table.empty() ? std::string(key.str())
                                                   : table + "." + std::string(key.str());
            if (!allowed.count(std::string(key.str()))) {
                task_.lines[name] = static_cast<int>(node.source().begin.line);
                fail(name, "unknown field");
            }
        }
    }

    // Text a message repeats, in quotes and cut short (toml_rules::shortened).
    static std::string quoted(const std::string &text) {
        return "\"" + toml_rules::shortened(text) + "\"";
    }

    // The shortest text that reads back as v (1e+300, not 1.0000000000000001e+300).
    static std::string show(double v) {
        char text[32];
        const auto end = std::to_chars(text, text + sizeof text, v).ptr;
        return std::string(text, end);
    }

private:
    static const char *type_name(const toml::node *node) { return toml_rules::kind(*node); }

    const toml::table &root_;
    Task &task_;
    Error error_;
};

void read_robot(FieldReader &in, Task &task) {
    in.only_keys("robot", {"model", "L1", "L2", "L3", "elbow", "joint_min", "joint_max",
                           "min_elbow_sine", "min_wrist_radius"});
    task.robot_model = in.text("robot.model", true, "");
    bool printable = !task.robot_model.empty() && task.robot_model.size() <= 32;
    for (const char ch : task.robot_model)
        printable = printable && ch >= 0x20 && ch < 0x7f;
    if (!in.failed() && !printable)
        in.fail("robot.model", "must be 1 to 32 printable ASCII characters (the taught data's "
                               "identifier), found " + FieldReader::quoted(task.robot_model));
    ArmGeometry &arm = task.arm;
    arm.L1 = in.number("robot.L1", true, 0.0);
    if (!in.failed() && arm.L1 < 0)
        in.fail("robot.L1", "must not be negative, found " + FieldReader::show(arm.L1));
    arm.L2 = in.positive("robot.L2", true, 0.0);
    arm.L3 = in.positive("robot.L3", true, 0.0);
    // No arm's link is longer; far longer ones (1e200 m) overflow the reach arithmetic.
    for (const auto &[field, length] : {std::pair{"robot.L1", arm.L1}, std::pair{"robot.L2", arm.L2},
                                        std::pair{"robot.L3", arm.L3}})
        if (!in.failed() && length > kMaxLinkLength)
            in.fail(field, "must be at most " + FieldReader::show(kMaxLinkLength) +
                               " m (a link of an arm), found " + FieldReader::show(length) + " m");
    const std::string elbow = in.text("robot.elbow", true, "up");
    if (!in.failed() && elbow != "up" && elbow != "down")
        in.fail("robot.elbow", "must be \"up\" or \"down\", found " + FieldReader::quoted(elbow));
    arm.elbow = elbow == "down" ? Elbow::down : Elbow::up;
    arm.joint_min = in.vec3("robot.joint_min");
    arm.joint_max = in.vec3("robot.joint_max");
    for (int j = 0; j < 3 && !in.failed(); ++j)
        if (!(arm.joint_min[j] < arm.joint_max[j]))
            in.fail("robot.joint_max", "joint " + std::to_string(j + 1) +
                                           ": the maximum must exceed the minimum, found [" +
                                           FieldReader::show(arm.joint_min[j]) + ", " +
                                           FieldReader::show(arm.joint_max[j]) + "]");
    arm.min_elbow_sine = in.positive("robot.min_elbow_sine", false, arm.min_elbow_sine);
    if (!in.failed() && arm.min_elbow_sine >= 1)
        in.fail("robot.min_elbow_sine",
                "must be below 1, found " + FieldReader::show(arm.min_elbow_sine));
    arm.min_wrist_radius = in.positive("robot.min_wrist_radius", false, arm.min_wrist_radius);
}

void read_limits(FieldReader &in, Task &task) {
    in.only_keys("limits", {"joint_acceleration", "joint_velocity", "joint_jerk"});
    const auto each_positive = [&](const std::string &field, const Vec3 &v) {
        for (int j = 0; j < 3 && !in.failed(); ++j)
            if (!(v[j] > 0))
                in.fail(field + "[" + std::to_string(j) + "]",
                        "must be positive, found " + FieldReader::show(v[j]));
    };
    task.accel_limit = in.vec3("limits.joint_acceleration");
    each_positive("limits.joint_acceleration", task.accel_limit);
    // Optional: the paper's method has acceleration limits only; without it the joints' speed
    // is bounded only by v_a through the arm's geometry.
    if (in.find("limits.joint_velocity")) {
        task.velocity_limit = in.vec3("limits.joint_velocity");
        each_positive("limits.joint_velocity", task.velocity_limit);
    }
    // Only with the jerk-limited time law (check_time_law).
    if (in.find("limits.joint_jerk")) {
        task.jerk_limit = in.vec3("limits.joint_jerk");
        each_positive("limits.joint_jerk", task.jerk_limit);
    }
}

// Where the task's path comes from.
enum class PathSource {
    task_or_program, // [path] start/corners/end, or [path] gcode = "program.ngc"
    program,         // a robot file: the program is given beside it, [path] must be absent
};

void read_path(FieldReader &in, Task &task, PathSource source) {
    const toml::node *table = in.find("path");
    in.note_line("path", table);
    if (source == PathSource::program) {
        if (table)
            in.fail("path", "must be left out of a robot file: the path comes from the G-code "
                            "program");
        return;
    }
    if (in.find("path.gcode")) {
        in.only_keys("path", {"gcode"});
        const std::string program = in.text("path.gcode", true, "");
        if (!in.failed() && program.empty())
            in.fail("path.gcode", "must name a G-code program, found \"\"");
        // Relative to the task file, so a task and its program can move together.
        const std::filesystem::path dir = std::filesystem::path(task.file).parent_path();
        task.gcode_program = (std::filesystem::path(program).is_absolute() || dir.empty())
                                 ? program
                                 : (dir / program).string();
        return;
    }
    in.only_keys("path", {"start", "corners", "end"});
    task.waypoints.push_back(in.vec3("path.start"));
    task.waypoint_names.push_back("path.start");
    const toml::node *corners = in.find("path.corners");
    in.note_line("path.corners", corners);
    if (corners) {
        const toml::array *arr = corners->as_array();
        if (!arr) {
            in.fail("path.corners", "must be an array of points [[x, y, z], ...]");
        } else {
            for (std::size_t i = 0; i < arr->size(); ++i) {
                const std::string name = "path.corners[" + std::to_string(i) + "]";
                task.waypoints.push_back(in.vec3_of(name, arr->get(i)));
                task.waypoint_names.push_back(name);
            }
        }
    }
    task.waypoints.push_back(in.vec3("path.end"));
    task.waypoint_names.push_back("path.end");
}

void read_motion(FieldReader &in, Task &task, bool from_program) {
    in.only_keys("motion", {"allowance", "assigned_velocity", "sample_period", "rapid_velocity",
                            "time_law", "corner_speed"});
    const std::string law = in.text("motion.time_law", false, "paper");
    if (law == "time-optimal")
        task.time_law = TimeLawKind::time_optimal;
    else if (law == "jerk-limited")
        task.time_law = TimeLawKind::jerk_limited;
    else if (law != "paper")
        in.fail("motion.time_law", "must be \"paper\", \"time-optimal\" or \"jerk-limited\", "
                                   "found \"" + law + "\"");
    const std::string corner_speed = in.text("motion.corner_speed", false, "constant");
    if (corner_speed != "constant" && corner_speed != "variable")
        in.fail("motion.corner_speed",
                "must be \"constant\" or \"variable\", found \"" + corner_speed + "\"");
    task.constant_corner_speed = corner_speed == "constant";
    // With a program these are optional: its G64 P and F set them (docs/gcode.md); given, they
    // are what is in force before its first G64 P or F.
    const auto optional_positive = [&](const std::string &field, bool required) {
        return required || in.find(field) ? in.positive(field, required, 0.0) : 0.0;
    };
    task.allowance = optional_positive("motion.allowance", !from_program);
    task.assigned_velocity = optional_positive("motion.assigned_velocity", !from_program);
    task.rapid_velocity = optional_positive("motion.rapid_velocity", false);
    task.sample_period = in.positive("motion.sample_period", true, 0.0);
    for (const auto &[field, v] : {std::pair{"motion.assigned_velocity", task.assigned_velocity},
                                   std::pair{"motion.rapid_velocity", task.rapid_velocity}})
        if (!in.failed() && v > kMaxToolSpeed)
            in.fail(field, "must be at most " + FieldReader::show(kMaxToolSpeed) +
                               " m/s (faster than any arm's tool), found " +
                               FieldReader::show(v) + " m/s");
    // kMinAllowance (task.hpp): what the planner's arithmetic can honour.
    if (!in.failed() && task.allowance > 0 && task.allowance < kMinAllowance)
        in.fail("motion.allowance", "must be at least " + FieldReader::show(kMinAllowance) +
                                        " m (1 nm, what the planner's arithmetic can honour), "
                                        "found " + FieldReader::show(task.allowance) + " m");
    if (in.failed())
        return;
    // The taught data stores the period in whole nanoseconds within the format's bounds.
    const double ns = task.sample_period * 1e9;
    if (std::fabs(ns - std::round(ns)) > 1e-3 || ns < 50e3 || ns > 1e9)
        in.fail("motion.sample_period", "must be a whole number of nanoseconds between 50 us "
                                        "and 1 s, found " +
                                            FieldReader::show(task.sample_period) + " s");
}

void read_corner(FieldReader &in, Task &task, bool from_program) {
    in.only_keys("corner", {"rule", "fit", "tracking_reserve"});
    // The jerk-limited law needs curvature-continuous corners: g2 is its default.
    const bool jerk_law = task.time_law == TimeLawKind::jerk_limited;
    const std::string rule = in.text("corner.rule", false, jerk_law ? "g2" : "tube");
    if (rule == "tube")
        task.corner_rule = CornerRule::tube;
    else if (rule == "vertex")
        task.corner_rule = CornerRule::vertex;
    else if (rule == "paper-printed")
        task.corner_rule = CornerRule::paper_printed;
    else if (rule == "paper-reported")
        task.corner_rule = CornerRule::paper_reported;
    else if (rule == "g2")
        task.corner_rule = CornerRule::g2;
    else
        in.fail("corner.rule", "must be \"tube\", \"vertex\", \"paper-printed\", "
                               "\"paper-reported\" or \"g2\", found " + FieldReader::quoted(rule));
    const std::string fit = in.text("corner.fit", false, "shrink");
    if (fit != "refuse" && fit != "shrink")
        in.fail("corner.fit", "must be \"refuse\" or \"shrink\", found " + FieldReader::quoted(fit));
    task.corner_fit = fit == "shrink" ? CornerFit::shrink : CornerFit::refuse;
    if (!in.failed() && jerk_law && task.corner_rule != CornerRule::g2)
        in.fail("corner.rule", "must be \"g2\" with motion.time_law = \"jerk-limited\", found \"" +
                                   rule + "\": at a circular arc's ends the curvature jumps, and "
                                   "no finite jerk can follow it");
    task.tracking_reserve = in.number("corner.tracking_reserve", false, 0.0);
    // With a program, the reserve is checked against each G64 P by the program's reader.
    if (!in.failed() && from_program && !(task.tracking_reserve >= 0))
        in.fail("corner.tracking_reserve",
                "must not be negative, found " + FieldReader::show(task.tracking_reserve));
    if (!in.failed() && !from_program &&
        !(task.tracking_reserve >= 0 && task.tracking_reserve < task.allowance))
        in.fail("corner.tracking_reserve",
                "must be at least 0 and less than motion.allowance (" +
                    FieldReader::show(task.allowance) + " m), found " +
                    FieldReader::show(task.tracking_reserve));
}

// The fields that only the jerk-limited law uses, against the law chosen.
void check_time_law(FieldReader &in, const Task &task) {
    if (in.failed())
        return;
    const bool jerk_law = task.time_law == TimeLawKind::jerk_limited;
    if (jerk_law && !has_jerk_limit(task))
        in.fail("motion.time_law", "\"jerk-limited\" needs limits.joint_jerk = [j1, j2, j3] "
                                   "(rad/s^3), which is missing");
    else if (!jerk_law && has_jerk_limit(task))
        in.fail("limits.joint_jerk", "is honoured only by motion.time_law = \"jerk-limited\" "
                                     "(the paper's time law does not limit jerk)");
    else if (!jerk_law && !task.constant_corner_speed)
        in.fail("motion.corner_speed", "\"variable\" needs motion.time_law = \"jerk-limited\" "
                                       "(the paper's time law crosses every corner at one speed)");
}

// [servo]: the closed loop's two poles. A pole slower than -0.1 1/s (a time constant over
// 10 s) is no servo, and the prediction would have to follow it for hours of settling.
void read_servo(FieldReader &in, Task &task) {
    const toml::node *table = in.find("servo");
    in.note_line("servo", table);
    if (!table)
        return;
    if (!table->is_table())
        return; // refused by tables_only
    in.only_keys("servo", {"mu1", "mu2"});
    // A missing pole is reported at the table's line (a present one at its own).
    in.note_line("servo.mu1", table);
    in.note_line("servo.mu2", table);
    ServoPoles poles;
    poles.mu1 = in.number("servo.mu1", true, 0.0);
    poles.mu2 = in.number("servo.mu2", true, 0.0);
    for (const auto &[field, mu] : {std::pair{"servo.mu1", poles.mu1}, std::pair{"servo.mu2", poles.mu2}})
        if (!in.failed() && !(mu <= -0.1))
            in.fail(field, std::string("must be a stable pole of -0.1 1/s or faster (negative, a "
                                       "time constant of at most 10 s), found ") +
                               FieldReader::show(mu));
    task.servo = poles;
}

Expected<Task> parse(const std::string &text, const std::string &name, PathSource source) {
    Task task;
    task.file = name;
    toml::table root;
    try {
        root = toml::parse(text, name);
    } catch (const toml::parse_error &e) {
        return Error{name + ":" + std::to_string(e.source().begin.line),
                     "not valid TOML: " + std::string(e.description())};
    }
    FieldReader in(root, task);
    in.only_keys("", {"robot", "limits", "path", "motion", "corner", "servo"});
    in.tables_only({"robot", "limits", "path", "motion", "corner", "servo"});
    read_robot(in, task);
    read_limits(in, task);
    const bool from_program = source == PathSource::program || in.find("path.gcode");
    read_motion(in, task, from_program);
    read_path(in, task, source);
    read_corner(in, task, from_program);
    check_time_law(in, task);
    read_servo(in, task);
    if (in.failed())
        return in.error();
    return task;
}

} // namespace

Expected<std::string> read_text_file(const std::string &path, const char *what) {
    if (const std::string problem = input_file_problem(path, what); !problem.empty())
        return Error{"", problem}; // the problem names the file
    std::ifstream file(path, std::ios::binary);
    if (!file)
        return Error{path, std::string("cannot open the ") + what};
    std::ostringstream text;
    text << file.rdbuf();
    return text.str();
}

Expected<Task> parse_task(const std::string &text, const std::string &name) {
    return parse(text, name, PathSource::task_or_program);
}

Expected<Task> parse_robot(const std::string &text, const std::string &name) {
    return parse(text, name, PathSource::program);
}

Expected<Task> read_task_file(const std::string &path) {
    auto text = read_text_file(path, "task file");
    if (!text)
        return text.error();
    return parse_task(text.value(), path);
}

Expected<Task> read_robot_file(const std::string &path) {
    auto text = read_text_file(path, "robot file");
    if (!text)
        return text.error();
    return parse_robot(text.value(), path);
}

} // namespace rig
