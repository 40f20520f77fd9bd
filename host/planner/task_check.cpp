#include "task_check.hpp"

#include "corner.hpp"
#include "gcode_task.hpp"
#include "task_file.hpp"
#include "workspace_check.hpp"

#include <cmath>
#include <cstdio>

namespace rig {

namespace {

std::string show_point(const Vec3 &p) {
    char buf[120];
    std::snprintf(buf, sizeof buf, "(%.10g, %.10g, %.10g)", p[0], p[1], p[2]);
    return buf;
}

} // namespace

Expected<Task> check_task(Task task) {
    const std::vector<Vec3> &w = task.waypoints;
    const auto &names = task.waypoint_names;
    for (std::size_t i = 0; i < w.size(); ++i)
        if (auto bad = check_workspace_point(task.arm, w[i]))
            return Error{where(task, names[i]), *bad};
    for (std::size_t i = 0; i + 1 < w.size(); ++i)
        if ((w[i + 1] - w[i]).norm() < duplicate_distance)
            return Error{where(task, names[i + 1]),
                         "duplicate consecutive waypoint: " + show_point(w[i + 1]) +
                             " is within 1 um of " + names[i]};
    for (std::size_t i = 1; i + 1 < w.size(); ++i) {
        const double beta = interior_angle(w[i - 1], w[i], w[i + 1]);
        // At an exact stop (G61) the arm is at rest and may go back the way it came.
        if (beta < reversal_angle && corner_rho(task, i - 1) > 0) {
            char buf[160];
            std::snprintf(buf, sizeof buf,
                          "reversal corner: interior angle %.6g deg at %s (below %.3g deg), the "
                          "path folds back on itself",
                          beta * 180.0 / M_PI, show_point(w[i]).c_str(),
                          reversal_angle * 180.0 / M_PI);
            return Error{where(task, names[i]), buf};
        }
    }
    // Between samples the reference may leave the path by chord_deviation_bound: a period so
    // coarse that this reaches the allowance (less the tracking reserve) leaves no room for
    // any corner. Exact stops (rho 0) hold their samples to the path, not their chords, and so
    // does a line with no allowance (line_rho).
    const double chord = chord_deviation_bound(task);
    const std::size_t corners = w.size() >= 2 ? w.size() - 2 : 0;
    double tightest = corners == 0 && w.size() == 2 ? line_rho(task, 0) : 0.0;
    for (std::size_t c = 0; c < corners; ++c) {
        const double rho = corner_rho(task, c);
        if (rho > 0 && (tightest == 0 || rho < tightest))
            tightest = rho;
    }
    if (tightest > 0 && !(chord < tightest - task.tracking_reserve)) {
        const double room = tightest - task.tracking_reserve;
        char buf[400];
        std::snprintf(buf, sizeof buf,
                      "%.6g s is too coarse for an allowance of %.6g mm: between samples the "
                      "joint-space chord may leave the path by up to %.6g mm (A_j t_s^2 / 8 "
                      "through the arm), which must stay below rho%s = %.6g mm; use a "
                      "sample_period below %.3g s, lower limits.joint_acceleration, or raise "
                      "the allowance",
                      task.sample_period, tightest * 1e3, chord * 1e3,
                      task.tracking_reserve > 0 ? " - tracking_reserve" : "", room * 1e3,
                      task.sample_period * std::sqrt(std::max(room, 0.0) / chord));
        return Error{where(task, "motion.sample_period"), buf};
    }
    for (std::size_t i = 0; i + 1 < w.size(); ++i) {
        const Vec3 a = w[i], b = w[i + 1];
        const double length = (b - a).norm();
        const auto at = [&](double s) { return a + (b - a) * (s / length); };
        if (auto bad = check_workspace_along(task.arm, at, length))
            return Error{where(task, names[i]), "segment to " + names[i + 1] + ": " + *bad};
    }
    return task;
}

Expected<Task> load_task(const std::string &path) {
    auto task = read_task_file(path);
    if (!task)
        return task.error();
    if (!task->gcode_program.empty()) { // [path] gcode: the path is the program's
        const std::string program = task->gcode_program;
        auto text = read_text_file(program, "G-code program");
        if (!text)
            return text.error();
        return task_from_gcode(text.value(), program, std::move(task.value()));
    }
    return check_task(std::move(task.value()));
}

} // namespace rig
