#include "simulation_report.hpp"

#include "number_text.hpp"

#include <cstdio>

namespace rig {

namespace {

std::string number(double x)
{
    return round_trip_text(x);
}

std::string quoted(const std::string &s)
{
    std::string out = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\') out += '\\';
        out += c;
    }
    return out + "\"";
}

std::string fixed(double x, int decimals)
{
    char text[32];
    std::snprintf(text, sizeof text, "%.*f", decimals, x);
    return text;
}

} // namespace

void write_simulation_csv(std::ostream &out, const SimulationRun &run, const CartesianTrace &trace)
{
    out << "t,state,saturated";
    for (const char *name : {"r", "u", "y", "w", "volts"}) {
        for (int j = 0; j < run.joints; j++) out << "," << name << j + 1;
    }
    out << ",x_r,y_r,z_r,x,y,z,cartesian_error,contour_error,path_deviation,speed\n";
    for (std::size_t k = 0; k < run.ticks.size(); k++) {
        const TickRecord &t = run.ticks[k];
        out << number(t.t) << "," << rig_state_name(t.state) << "," << t.saturated;
        for (const JointValues *column : {&t.reference, &t.compensated, &t.position,
                                          &t.velocity_command, &t.volts}) {
            for (int j = 0; j < run.joints; j++) out << "," << number((*column)[j]);
        }
        for (const Vec3 *p : {&trace.planned[k], &trace.realized[k]}) {
            for (int i = 0; i < 3; i++) out << "," << number((*p)[i]);
        }
        out << "," << number(trace.cartesian_error[k]) << "," << number(trace.contour_error[k])
            << "," << number(trace.path_deviation[k]) << "," << number(trace.speed[k]) << "\n";
    }
}

void write_metrics_text(std::ostream &out, const MotionMetrics &m, const std::string &label)
{
    out << "simulation: " << label << "\n";
    out << "  final state " << m.final_state << (m.fault.empty() ? "" : " (" + m.fault + ")")
        << ", plan duration " << fixed(m.duration, 3) << " s\n";
    out << "  cartesian error |p(y) - p(r)|   RMS " << fixed(m.cartesian_error_rms * 1e3, 3)
        << " mm, peak " << fixed(m.cartesian_error_peak * 1e3, 3) << " mm\n";
    out << "  contour error (to planned path) RMS " << fixed(m.contour_error_rms * 1e3, 3)
        << " mm, peak " << fixed(m.contour_error_peak * 1e3, 3) << " mm\n";
    out << "  deviation from objective path   RMS " << fixed(m.path_deviation_rms * 1e3, 3)
        << " mm, peak " << fixed(m.path_deviation_peak * 1e3, 3) << " mm (allowance "
        << fixed(m.allowance * 1e3, 3) << " mm, ratio " << fixed(m.path_deviation_peak / m.allowance, 3) << ")\n";
    out << "  peak end-effector speed " << fixed(m.peak_speed, 4) << " m/s (assigned "
        << fixed(m.assigned_velocity, 4) << ", ratio " << fixed(m.peak_speed / m.assigned_velocity, 3) << ")\n";
    for (std::size_t j = 0; j < m.joints.size(); j++) {
        const JointMotion &jm = m.joints[j];
        out << "  joint " << j + 1 << ": peak |w| " << fixed(jm.peak_velocity_command, 4) << " rad/s";
        if (jm.volts_bound > 0) {
            out << ", peak |volts| " << fixed(jm.peak_volts, 3) << " V of " << fixed(jm.volts_bound, 1)
                << " V, " << fixed(jm.saturated_time * 1e3, 1) << " ms at the bound";
        }
        out << ", peak |theta''| " << fixed(jm.peak_acceleration, 3) << " rad/s^2 (limit "
            << fixed(jm.accel_limit, 3) << ", ratio " << fixed(jm.peak_acceleration / jm.accel_limit, 3) << ")\n";
    }
    for (const MotionMetrics::OutputChange &c : m.output_changes) {
        out << "  outputs at " << fixed(c.t, 3) << " s (plan position " << fixed(c.plan_position, 2)
            << " samples): on";
        for (unsigned o = 0; o < RIG_TD_MAX_OUTPUTS; o++)
            if (c.outputs & (1u << o)) out << " " << o;
        out << (c.outputs == 0 ? " none\n" : "\n");
    }
}

void write_metrics_json(std::ostream &out, const MotionMetrics &m, const std::string &label)
{
    out << "{\n";
    out << "  \"label\": " << quoted(label) << ",\n";
    out << "  \"final_state\": " << quoted(m.final_state) << ",\n";
    out << "  \"fault\": " << quoted(m.fault) << ",\n";
    out << "  \"duration_s\": " << number(m.duration) << ",\n";
    out << "  \"cartesian_error_rms_m\": " << number(m.cartesian_error_rms) << ",\n";
    out << "  \"cartesian_error_peak_m\": " << number(m.cartesian_error_peak) << ",\n";
    out << "  \"contour_error_rms_m\": " << number(m.contour_error_rms) << ",\n";
    out << "  \"contour_error_peak_m\": " << number(m.contour_error_peak) << ",\n";
    out << "  \"path_deviation_rms_m\": " << number(m.path_deviation_rms) << ",\n";
    out << "  \"path_deviation_peak_m\": " << number(m.path_deviation_peak) << ",\n";
    out << "  \"allowance_m\": " << number(m.allowance) << ",\n";
    out << "  \"peak_speed_m_s\": " << number(m.peak_speed) << ",\n";
    out << "  \"assigned_velocity_m_s\": " << number(m.assigned_velocity) << ",\n";
    out << "  \"joints\": [\n";
    for (std::size_t j = 0; j < m.joints.size(); j++) {
        const JointMotion &jm = m.joints[j];
        out << "    {\"peak_velocity_command_rad_s\": " << number(jm.peak_velocity_command)
            << ", \"peak_volts\": " << number(jm.peak_volts)
            << ", \"volts_bound\": " << number(jm.volts_bound)
            << ", \"saturated_time_s\": " << number(jm.saturated_time)
            << ", \"peak_acceleration_rad_s2\": " << number(jm.peak_acceleration)
            << ", \"accel_limit_rad_s2\": " << number(jm.accel_limit) << "}"
            << (j + 1 < m.joints.size() ? ",\n" : "\n");
    }
    out << "  ],\n  \"output_changes\": [";
    for (std::size_t i = 0; i < m.output_changes.size(); i++) {
        const MotionMetrics::OutputChange &c = m.output_changes[i];
        out << (i ? ", " : "") << "{\"t_s\": " << number(c.t) << ", \"plan_position\": "
            << number(c.plan_position) << ", \"outputs\": " << c.outputs << "}";
    }
    out << "]\n}\n";
}

} // namespace rig
