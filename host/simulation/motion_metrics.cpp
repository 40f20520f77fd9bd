#include "motion_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace rig {

namespace {

double distance_to_segment(const Vec3 &p, const Vec3 &a, const Vec3 &b)
{
    Vec3 ab = b - a;
    double length2 = ab.squaredNorm();
    double s = length2 > 0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
    return (a + s * ab - p).norm();
}

Vec3 cartesian(const Task &task, const JointValues &q)
{
    return forward(task.arm, Vec3(q[0], q[1], q[2]));
}

// The realized point lags the plan by the servo's delay (tens of ms): search the planned
// path that far back and a little ahead, not the whole of it.
constexpr std::size_t contour_back = 400, contour_ahead = 50;

struct RunningFigure {
    double squares = 0, peak = 0;
    std::size_t count = 0;
    void add(double x)
    {
        squares += x * x;
        peak = std::max(peak, x);
        count++;
    }
    double rms() const { return count ? std::sqrt(squares / count) : 0.0; }
};

std::string describe(const rig_fault &f)
{
    if (f.reason == RIG_FAULT_NONE) return "";
    std::ostringstream out;
    out << rig_fault_name(f.reason);
    if (f.joint >= 0) out << ", joint " << f.joint + 1;
    out << ", value " << f.value << " against " << f.limit << ", tick " << f.tick;
    return out.str();
}

} // namespace

double distance_to_polyline(const Vec3 &p, const std::vector<Vec3> &points, std::size_t first,
                            std::size_t last)
{
    if (first >= last) return (p - points[first]).norm();
    double best = INFINITY;
    for (std::size_t i = first; i < last; i++) {
        best = std::min(best, distance_to_segment(p, points[i], points[i + 1]));
    }
    return best;
}

CartesianTrace trace_cartesian(const SimulationRun &run, const Task &task)
{
    CartesianTrace trace;
    std::size_t n = run.ticks.size();
    for (const TickRecord &tick : run.ticks) {
        trace.planned.push_back(cartesian(task, tick.reference));
        trace.realized.push_back(cartesian(task, tick.position));
    }
    for (std::size_t k = 0; k < n; k++) {
        const Vec3 &y = trace.realized[k];
        trace.cartesian_error.push_back((y - trace.planned[k]).norm());
        std::size_t first = k > contour_back ? k - contour_back : 0;
        std::size_t last = std::min(n - 1, k + contour_ahead);
        trace.contour_error.push_back(distance_to_polyline(y, trace.planned, first, last));
        trace.path_deviation.push_back(
            distance_to_polyline(y, task.waypoints, 0, task.waypoints.size() - 1));
        double speed = k > 0 ? (y - trace.realized[k - 1]).norm() / run.period : 0.0;
        trace.speed.push_back(speed);
    }
    return trace;
}

MotionMetrics measure_motion(const SimulationRun &run, const CartesianTrace &trace,
                             const Task &task, const DeviceFile &device)
{
    MotionMetrics m;
    m.final_state = rig_state_name(run.final_state);
    m.fault = describe(run.fault);
    m.allowance = task.allowance;
    m.assigned_velocity = task.assigned_velocity;
    std::size_t first = run.first_running_tick, n = run.ticks.size();
    // The plan's own window, first to last sample: the settle time after it would dilute the
    // RMS figures, and differently for plans of different lengths. Peaks cover the settling.
    std::size_t last = run.last_sample_tick >= first ? run.last_sample_tick : n - 1;
    m.duration = (last - first) * run.period;
    uint16_t outputs = 0;
    for (const TickRecord &tick : run.ticks) {
        if (tick.outputs != outputs)
            m.output_changes.push_back({tick.t, tick.plan_position, tick.outputs});
        outputs = tick.outputs;
    }
    RunningFigure cartesian_error, contour, deviation;
    for (std::size_t k = first; k <= last && k < n; k++) {
        cartesian_error.add(trace.cartesian_error[k]);
        contour.add(trace.contour_error[k]);
        deviation.add(trace.path_deviation[k]);
        if (k > first) m.peak_speed = std::max(m.peak_speed, trace.speed[k]);
    }
    for (std::size_t k = last + 1; k < n; k++) {
        cartesian_error.peak = std::max(cartesian_error.peak, trace.cartesian_error[k]);
        contour.peak = std::max(contour.peak, trace.contour_error[k]);
        deviation.peak = std::max(deviation.peak, trace.path_deviation[k]);
    }
    m.cartesian_error_rms = cartesian_error.rms();
    m.cartesian_error_peak = cartesian_error.peak;
    m.contour_error_rms = contour.rms();
    m.contour_error_peak = contour.peak;
    m.path_deviation_rms = deviation.rms();
    m.path_deviation_peak = deviation.peak;
    double t2 = run.period * run.period;
    for (int j = 0; j < run.joints; j++) {
        JointMotion jm;
        const rig_joint_config &c = device.device.joint[j];
        jm.accel_limit = task.accel_limit[j]; // the task's, also for a plan that ignored it
        jm.volts_bound = run.mode == RIG_OUTPUT_VELOCITY ? c.volts_limit : 0.0;
        for (std::size_t k = first; k < n; k++) {
            const TickRecord &tick = run.ticks[k];
            jm.peak_velocity_command = std::max(jm.peak_velocity_command, std::fabs(tick.velocity_command[j]));
            jm.peak_volts = std::max(jm.peak_volts, std::fabs(tick.volts[j]));
            if (tick.saturated & (1u << j)) jm.saturated_time += run.period;
            if (k > first && k + 1 < n) {
                double a = (run.ticks[k + 1].position[j] - 2 * tick.position[j] +
                            run.ticks[k - 1].position[j]) / t2;
                jm.peak_acceleration = std::max(jm.peak_acceleration, std::fabs(a));
            }
        }
        m.joints.push_back(jm);
    }
    return m;
}

} // namespace rig
