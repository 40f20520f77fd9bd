// The report of a plan: text for a person, JSON for a program. Same figures in both.
#include "output.hpp"

#include "corner.hpp"
#include "number_text.hpp" // host/common

#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

namespace rig {

namespace {

// JSON has no NaN or infinity.
std::string num(double v) { return std::isfinite(v) ? round_trip_text(v) : "null"; }

std::string fixed(const char *fmt, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, fmt, v);
    return buf;
}

double deg(double rad) { return rad * 180.0 / M_PI; }

// A JSON string literal.
std::string quote(const std::string &text) {
    std::string out = "\"";
    for (const char ch : text) {
        if (ch == '"' || ch == '\\')
            out += '\\';
        if (static_cast<unsigned char>(ch) < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", ch);
            out += buf;
            continue;
        }
        out += ch;
    }
    return out + "\"";
}

// v_t^max (9) at the task's limits. The time law used limits * limit_factor, and (9) scales
// with the square root of the limits.
double task_v_t_max(const Plan &plan, const CornerSummary &c) {
    return c.arc.v_t_max / std::sqrt(plan.limit_factor);
}

} // namespace

std::string shrunk_corners_line(const Plan &plan, std::size_t at_most) {
    std::vector<std::size_t> shrunk;
    for (std::size_t i = 0; i < plan.path.corners.size(); ++i)
        if (plan.path.corners[i].shrunk)
            shrunk.push_back(i);
    if (shrunk.empty())
        return "";
    std::string out = std::to_string(shrunk.size()) + " of " +
                      std::to_string(plan.path.corners.size()) +
                      " corner(s) shrunk to fit half their segments (corner.fit = \"shrink\"), "
                      "each within a smaller deviation than its rule's: ";
    for (std::size_t n = 0; n < shrunk.size() && n < at_most; ++n) {
        const std::size_t i = shrunk[n];
        const Corner &k = plan.path.corners[i];
        const auto &names = plan.task.waypoint_names;
        out += (n ? ", " : "") +
               (i + 1 < names.size() ? names[i + 1] : "corner " + std::to_string(i)) + " (r " +
               fixed("%.4g", k.rule_radius * 1e3) + " -> " + fixed("%.4g", k.radius * 1e3) + " mm)";
    }
    if (shrunk.size() > at_most)
        out += ", and " + std::to_string(shrunk.size() - at_most) + " more";
    return out;
}

std::string report_text(const Plan &plan) {
    const Task &task = plan.task;
    const Measures &m = plan.measures;
    std::ostringstream out;
    out << "rig-plan report: " << plan.planner << "\n";
    out << "task " << task.file << ", robot " << task.robot_model << "\n";
    out << "allowance rho " << fixed("%.4g", task.allowance * 1e3) << " mm (tracking reserve "
        << fixed("%.4g", task.tracking_reserve * 1e3) << " mm), assigned velocity v_a "
        << fixed("%.4g", task.assigned_velocity) << " m/s, sample period "
        << fixed("%.4g", task.sample_period * 1e3) << " ms\n";
    out << "joint acceleration limits " << fixed("%.4g", task.accel_limit[0]) << ", "
        << fixed("%.4g", task.accel_limit[1]) << ", " << fixed("%.4g", task.accel_limit[2])
        << " rad/s^2; corner rule " << corner_rule_name(task.corner_rule) << "\n";
    out << "joint velocity limits ";
    if (task.velocity_limit.array().isFinite().any())
        out << fixed("%.4g", task.velocity_limit[0]) << ", " << fixed("%.4g", task.velocity_limit[1])
            << ", " << fixed("%.4g", task.velocity_limit[2]) << " rad/s\n";
    else
        out << "none (limits.joint_velocity not given)\n";
    if (has_jerk_limit(task))
        out << "joint jerk limits " << fixed("%.4g", task.jerk_limit[0]) << ", "
            << fixed("%.4g", task.jerk_limit[1]) << ", " << fixed("%.4g", task.jerk_limit[2])
            << " rad/s^3; corner speed " << (task.constant_corner_speed ? "constant" : "variable")
            << "\n";
    out << "\n";
    if (plan.planner != "rig-plan/conventional") {
        out << "corners\n";
        for (std::size_t i = 0; i < plan.path.corners.size(); ++i) {
            const Corner &k = plan.path.corners[i];
            const CornerSummary &c = plan.law.corners[i];
            out << "  " << i << ": beta " << fixed("%.2f", deg(k.beta)) << " deg, "
                << (k.g2 ? "G2 blend, smallest r " : "r ")
                << fixed("%.4g", k.radius * 1e3) << " mm" << (k.shrunk ? " (shrunk to fit)" : "")
                << (k.g2 ? ", length " : ", arc ") << fixed("%.4g", k.arc_length() * 1e3)
                << " mm, deviation "
                << fixed("%.4g", corner_deviation_from_path(k) * 1e3)
                << " mm from the path, " << fixed("%.4g", corner_deviation_from_vertex(k) * 1e3)
                << " mm from the vertex, v_t^max " << fixed("%.4g", task_v_t_max(plan, c))
                << " m/s (joint " << c.arc.binding_joint + 1 << "), planned speed "
                << fixed("%.4g", c.speed) << " m/s";
            if (std::isfinite(c.joint_velocity_cap))
                out << ", joint velocity cap " << fixed("%.4g", c.joint_velocity_cap / plan.velocity_factor)
                    << " m/s (joint " << c.joint_velocity_joint + 1 << ")";
            if (!task.corner_rho.empty())
                out << (k.exact_stop ? "; exact stop (G61)"
                                     : "; rho " + fixed("%.4g", corner_rho(task, i) * 1e3) + " mm");
            out << "\n";
        }
    }
    if (const std::string shrunk = shrunk_corners_line(plan, plan.path.corners.size()); !shrunk.empty())
        out << shrunk << "\n";
    out << "lines (length / duration)\n";
    for (const LineSummary &l : plan.law.lines) {
        out << "  " << l.segment << ": " << fixed("%.4g", l.length * 1e3) << " mm; MJAS "
            << fixed("%.4g", l.mjas_length * 1e3) << " mm / " << fixed("%.4g", l.mjas_time * 1e3)
            << " ms, AVS " << fixed("%.4g", l.avs_length * 1e3) << " mm / "
            << fixed("%.4g", l.avs_time * 1e3) << " ms, MJDS " << fixed("%.4g", l.mjds_length * 1e3)
            << " mm / " << fixed("%.4g", l.mjds_time * 1e3) << " ms";
        if (l.held_length > 0)
            out << ", held below v_a " << fixed("%.4g", l.held_length * 1e3) << " mm / "
                << fixed("%.4g", l.held_time * 1e3) << " ms";
        out << "; peak " << fixed("%.4g", l.peak_speed) << " m/s";
        if (!task.segment_velocity.empty())
            out << " (v_a " << fixed("%.4g", segment_velocity(task, static_cast<std::size_t>(l.segment)))
                << " m/s)";
        out << "\n";
    }
    out << "\ntotal duration " << fixed("%.6g", plan.law.duration) << " s, "
        << plan.sample_count << " samples\n";
    out << "measured on the sampled data:\n";
    for (int j = 0; j < 3; ++j)
        out << "  joint " << j + 1 << " peak |qdd| " << fixed("%.6g", m.peak_accel[j])
            << " rad/s^2, ratio to limit " << fixed("%.6f", m.accel_ratio[j])
            << (m.accel_ratio[j] > 1.0 ? "  VIOLATED" : "") << "\n";
    for (int j = 0; j < 3; ++j)
        if (std::isfinite(task.velocity_limit[j]))
            out << "  joint " << j + 1 << " peak |qd| " << fixed("%.6g", m.peak_velocity[j])
                << " rad/s, ratio to limit " << fixed("%.6f", m.velocity_ratio[j])
                << (m.velocity_ratio[j] > 1.0 ? "  VIOLATED" : "") << "\n";
        else
            out << "  joint " << j + 1 << " peak |qd| " << fixed("%.6g", m.peak_velocity[j])
                << " rad/s (no limit)\n";
    for (int j = 0; j < 3 && has_jerk_limit(task); ++j)
        out << "  joint " << j + 1 << " peak |qddd| " << fixed("%.6g", m.peak_jerk[j])
            << " rad/s^3, ratio to limit " << fixed("%.6f", m.jerk_ratio[j])
            << (m.jerk_ratio[j] > 1.0 ? "  VIOLATED" : "") << "\n";
    if (m.over_limit_samples > 0)
        out << "  " << m.over_limit_samples << " of " << plan.sample_count
            << " samples exceed a joint acceleration limit\n";
    out << "  peak speed " << fixed("%.6g", m.peak_speed) << " m/s, ratio to v_a "
        << fixed("%.9f", m.speed_ratio) << (m.speed_ratio > 1.0 ? "  VIOLATED" : "") << "\n";
    out << "  largest deviation " << fixed("%.6g", m.max_deviation * 1e3)
        << " mm, ratio to rho " << fixed("%.6f", m.deviation_ratio)
        << (m.deviation_ratio > 1.0 ? "  OUTSIDE THE ALLOWANCE" : "") << "\n";
    out << "  between samples (forward kinematics of the joint-space chord): largest deviation "
        << fixed("%.6g", m.max_chord_deviation * 1e3) << " mm, ratio to rho "
        << fixed("%.6f", m.chord_deviation_ratio)
        << (m.chord_deviation_ratio > 1.0 ? "  (outside the allowance between samples)" : "") << "\n";
    out << "  joint position limits " << (m.within_joint_limits ? "met" : "VIOLATED") << "\n";
    if (plan.servo) {
        const ServoPrediction &s = *plan.servo;
        out << "servo model [servo] mu1 " << fixed("%.6g", s.poles.mu1) << ", mu2 "
            << fixed("%.6g", s.poles.mu2) << " 1/s: predicted motion's largest deviation "
            << fixed("%.6g", s.peak_deviation * 1e3) << " mm, ratio to rho "
            << fixed("%.6f", s.peak_deviation / task.allowance) << " (bound "
            << fixed("%.6g", plan.servo_target * 1e3) << " mm), at "
            << fixed("%.4g", s.peak_time)
            << " s; " << plan.servo_rounds << " round(s)\n";
        for (std::size_t i = 0; i < s.corner_peak.size(); ++i)
            out << "  corner " << i << ": rule given " << fixed("%.6g", plan.corner_allowance[i] * 1e3)
                << " mm, predicted motion " << fixed("%.6g", s.corner_peak[i] * 1e3)
                << " mm from the path\n";
    } else if (plan.planner != "rig-plan/conventional") {
        out << "no servo model ([servo]): the plan is within the allowance, the servo's tracking "
               "error comes on top\n";
    }
    out << "controlled stop along the path, worst case (from sample " << plan.stop_from_sample
        << "): " << fixed("%.6g", plan.stop_time * 1e3) << " ms, at most "
        << fixed("%.6g", plan.stop_distance * 1e3) << " mm; at half the limits (after a "
        << "following error) " << fixed("%.6g", plan.gentle_stop_time * 1e3) << " ms, at most "
        << fixed("%.6g", plan.gentle_stop_distance * 1e3) << " mm: the runtime must queue "
        << plan.stop_samples << " samples ahead\n";
    for (const PlannedEvent &e : plan.events)
        out << "event " << e.event.word << " (line " << e.event.line << "): output "
            << e.event.output << (e.event.on ? " on" : " off") << ", value "
            << fixed("%.6g", e.event.value) << ", at sample " << e.sample << " ("
            << fixed("%.6g", e.sample * task.sample_period) << " s)\n";
    out << "taught data claims limits " << fixed("%.6g", plan.claimed_limits[0]) << ", "
        << fixed("%.6g", plan.claimed_limits[1]) << ", " << fixed("%.6g", plan.claimed_limits[2])
        << " rad/s^2";
    if (plan.planner != "rig-plan/conventional")
        out << "; planned with limits x " << fixed("%.6f", plan.limit_factor) << " in "
            << plan.attempts << " attempt(s)";
    out << "\n";
    return out.str();
}

std::string report_json(const Plan &plan) {
    const Task &task = plan.task;
    const Measures &m = plan.measures;
    std::ostringstream o;
    o << "{\n  \"planner\": " << quote(plan.planner) << ",\n  \"task\": {\"file\": " << quote(task.file)
      << ", \"robot_model\": " << quote(task.robot_model) << ", \"allowance\": "
      << num(task.allowance) << ", \"tracking_reserve\": " << num(task.tracking_reserve)
      << ", \"assigned_velocity\": " << num(task.assigned_velocity)
      << ", \"sample_period\": " << num(task.sample_period) << ", \"corner_rule\": \""
      << corner_rule_name(task.corner_rule) << "\", \"joint_acceleration\": ["
      << num(task.accel_limit[0]) << ", " << num(task.accel_limit[1]) << ", "
      << num(task.accel_limit[2]) << "], \"joint_velocity\": [" << num(task.velocity_limit[0])
      << ", " << num(task.velocity_limit[1]) << ", " << num(task.velocity_limit[2])
      << "]},\n  \"corners\": [";
    const bool arcs = plan.planner != "rig-plan/conventional";
    for (std::size_t i = 0; arcs && i < plan.path.corners.size(); ++i) {
        const Corner &k = plan.path.corners[i];
        const CornerSummary &c = plan.law.corners[i];
        o << (i ? ",\n    " : "\n    ") << "{\"beta\": " << num(k.beta)
          << ", \"beta_deg\": " << num(deg(k.beta)) << ", \"radius\": " << num(k.radius)
          << ", \"rule_radius\": " << num(k.rule_radius) << ", \"shrunk\": "
          << (k.shrunk ? "true" : "false") << ", \"tangent_length\": " << num(k.tangent_length)
          << ", \"arc_length\": " << num(k.arc_length()) << ", \"deviation_from_path\": "
          << num(corner_deviation_from_path(k)) << ", \"deviation_from_vertex\": "
          << num(corner_deviation_from_vertex(k)) << ", \"v_t_max\": "
          << num(task_v_t_max(plan, c)) << ", \"v_t_max_planned\": " << num(c.arc.v_t_max)
          << ", \"binding_joint\": " << c.arc.binding_joint + 1
          << ", \"joint_velocity_cap\": " << num(c.joint_velocity_cap / plan.velocity_factor)
          << ", \"speed\": " << num(c.speed) << ", \"duration\": " << num(c.duration) << "}";
    }
    o << "],\n  \"lines\": [";
    for (std::size_t i = 0; i < plan.law.lines.size(); ++i) {
        const LineSummary &l = plan.law.lines[i];
        o << (i ? ",\n    " : "\n    ") << "{\"segment\": " << l.segment
          << ", \"length\": " << num(l.length) << ", \"entry_speed\": " << num(l.entry_speed)
          << ", \"exit_speed\": " << num(l.exit_speed) << ", \"peak_speed\": "
          << num(l.peak_speed) << ", \"mjas\": {\"length\": " << num(l.mjas_length)
          << ", \"duration\": " << num(l.mjas_time) << "}, \"avs\": {\"length\": "
          << num(l.avs_length) << ", \"duration\": " << num(l.avs_time)
          << "}, \"mjds\": {\"length\": " << num(l.mjds_length) << ", \"duration\": "
          << num(l.mjds_time) << "}, \"held\": {\"length\": " << num(l.held_length)
          << ", \"duration\": " << num(l.held_time) << "}}";
    }
    o << "],\n  \"duration\": " << num(plan.law.duration) << ",\n  \"samples\": "
      << plan.sample_count << ",\n  \"measured\": {\"peak_joint_acceleration\": ["
      << num(m.peak_accel[0]) << ", " << num(m.peak_accel[1]) << ", " << num(m.peak_accel[2])
      << "], \"joint_acceleration_ratio\": [" << num(m.accel_ratio[0]) << ", "
      << num(m.accel_ratio[1]) << ", " << num(m.accel_ratio[2]) << "], \"over_limit_samples\": "
      << m.over_limit_samples << ", \"peak_joint_velocity\": [" << num(m.peak_velocity[0]) << ", "
      << num(m.peak_velocity[1]) << ", " << num(m.peak_velocity[2])
      << "], \"joint_velocity_ratio\": [" << num(m.velocity_ratio[0]) << ", "
      << num(m.velocity_ratio[1]) << ", " << num(m.velocity_ratio[2]) << "], \"peak_joint_jerk\": ["
      << num(m.peak_jerk[0]) << ", " << num(m.peak_jerk[1]) << ", " << num(m.peak_jerk[2])
      << "], \"joint_jerk_ratio\": [" << num(m.jerk_ratio[0]) << ", " << num(m.jerk_ratio[1])
      << ", " << num(m.jerk_ratio[2]) << "], \"peak_speed\": "
      << num(m.peak_speed) << ", \"speed_ratio\": " << num(m.speed_ratio)
      << ", \"max_deviation\": " << num(m.max_deviation) << ", \"deviation_ratio\": "
      << num(m.deviation_ratio) << ", \"max_chord_deviation\": " << num(m.max_chord_deviation)
      << ", \"chord_deviation_ratio\": " << num(m.chord_deviation_ratio)
      << ", \"within_joint_limits\": "
      << (m.within_joint_limits ? "true" : "false") << "},\n  \"claimed_limits\": ["
      << num(plan.claimed_limits[0]) << ", " << num(plan.claimed_limits[1]) << ", "
      << num(plan.claimed_limits[2]) << "],\n  \"servo\": ";
    if (plan.servo) {
        const ServoPrediction &s = *plan.servo;
        o << "{\"mu1\": " << num(s.poles.mu1) << ", \"mu2\": " << num(s.poles.mu2)
          << ", \"predicted_max_deviation\": " << num(s.peak_deviation)
          << ", \"predicted_deviation_ratio\": " << num(s.peak_deviation / task.allowance)
          << ", \"bound\": " << num(plan.servo_target) << ", \"peak_time\": "
          << num(s.peak_time)
          << ", \"rounds\": " << plan.servo_rounds << ", \"corner_predicted_deviation\": [";
        for (std::size_t i = 0; i < s.corner_peak.size(); ++i)
            o << (i ? ", " : "") << num(s.corner_peak[i]);
        o << "]}";
    } else {
        o << "null";
    }
    o << ",\n  \"corner_allowance\": [";
    for (std::size_t i = 0; i < plan.corner_allowance.size(); ++i)
        o << (i ? ", " : "") << num(plan.corner_allowance[i]);
    o << "],\n  \"limit_factor\": " << num(plan.limit_factor)
      << ",\n  \"velocity_factor\": " << num(plan.velocity_factor)
      << ",\n  \"attempts\": " << plan.attempts << ",\n  \"stop\": {\"samples_ahead\": "
      << plan.stop_samples << ", \"time\": " << num(plan.stop_time) << ", \"distance\": "
      << num(plan.stop_distance) << ", \"from_sample\": " << plan.stop_from_sample
      << ", \"gentle_time\": " << num(plan.gentle_stop_time) << ", \"gentle_distance\": "
      << num(plan.gentle_stop_distance) << "}";
    // A program's path (docs/gcode.md): its per-segment v_a, per-corner rho and events.
    o << ",\n  \"segment_velocity\": [";
    for (std::size_t i = 0; i < task.segment_velocity.size(); ++i)
        o << (i ? ", " : "") << num(task.segment_velocity[i]);
    o << "],\n  \"corner_rho\": [";
    for (std::size_t i = 0; i < task.corner_rho.size(); ++i)
        o << (i ? ", " : "") << num(task.corner_rho[i]);
    o << "],\n  \"events\": [";
    for (std::size_t i = 0; i < plan.events.size(); ++i) {
        const PlannedEvent &e = plan.events[i];
        o << (i ? ", " : "") << "{\"sample\": " << e.sample << ", \"time\": "
          << num(e.sample * task.sample_period) << ", \"output\": " << e.event.output
          << ", \"on\": " << (e.event.on ? "true" : "false") << ", \"value\": "
          << num(e.event.value) << ", \"word\": " << quote(e.event.word)
          << ", \"line\": " << e.event.line << "}";
    }
    o << "]\n}\n";
    return o.str();
}

} // namespace rig
