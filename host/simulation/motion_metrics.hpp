#pragma once
// What the realized motion did, measured against the plan r(t) and the objective path:
// the figures of the simulation report (docs/simulation.md says how to read each).

#include <string>
#include <vector>

#include "closed_loop.hpp"
#include "kinematics.hpp"
#include "task.hpp"

namespace rig {

struct JointMotion {
    double peak_velocity_command = 0; // |w|, rad/s
    double peak_volts = 0;            // velocity mode, V
    double volts_bound = 0;           // V (0 in position mode)
    double saturated_time = 0;        // s at the bound
    double peak_acceleration = 0;     // realized |theta''|, rad/s^2
    double accel_limit = 0;
};

struct MotionMetrics {
    std::string final_state;
    std::string fault; // "" if none
    double duration = 0; // s, first to last plan sample
    // |p(theta) - p(r)| at the same instant: lag along the path counts too.
    double cartesian_error_rms = 0, cartesian_error_peak = 0;
    // Distance from p(theta) to the planned path, wherever along it: the shape error.
    double contour_error_rms = 0, contour_error_peak = 0;
    // Distance from p(theta) to the objective polyline, against the allowance.
    double path_deviation_rms = 0, path_deviation_peak = 0, allowance = 0;
    double peak_speed = 0, assigned_velocity = 0; // m/s, from the realized positions
    std::vector<JointMotion> joints;
    // The plan's event outputs as the runtime's telemetry reports them: each tick at which
    // they changed (a program's M3/M5 ..., docs/gcode.md).
    struct OutputChange {
        double t = 0;             // s since the first tick
        double plan_position = 0; // tau, in samples, at that tick
        uint16_t outputs = 0;     // bit o: output o on, after the tick
    };
    std::vector<OutputChange> output_changes;
};

// Per tick of the run (same indices): planned and realized end-effector positions and the
// three error measures, for the CSV and the figures.
struct CartesianTrace {
    std::vector<Vec3> planned, realized;
    std::vector<double> cartesian_error, contour_error, path_deviation, speed;
};

CartesianTrace trace_cartesian(const SimulationRun &run, const Task &task);
MotionMetrics measure_motion(const SimulationRun &run, const CartesianTrace &trace,
                             const Task &task, const DeviceFile &device);

// Distance from p to the polyline through points[first..last].
double distance_to_polyline(const Vec3 &p, const std::vector<Vec3> &points, std::size_t first,
                            std::size_t last);

} // namespace rig
