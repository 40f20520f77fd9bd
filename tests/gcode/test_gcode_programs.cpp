// G-code programs planned end to end and checked on what the device will play: the plan is
// written, read back through the firmware's reader, and measured here from the joint
// positions alone (not with the planner's own measures): every joint within its acceleration
// limit, every step within the F (or rapid speed) of where it is, every corner within its own
// G64 P (an exact stop through its vertex), every event at the sample nearest its point.

#include "task_check.hpp"

#include "gcode_support.hpp" // last: see there

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>

#include <unistd.h>

namespace {

using rig::Vec3;

double segment_distance(const Vec3 &a, const Vec3 &b, const Vec3 &p) {
    const Vec3 ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    return (a + t * ab - p).norm();
}

struct Checked {
    std::vector<double> corner_ratio; // per corner: deviation / its own P
    double worst_accel_ratio = 0, worst_speed_ratio = 0;
};

// Everything is judged from the read-back samples against the program as the test states it
// (points, F per segment, P per corner), not against the planner's record of it.
Checked check_played(const gcode_test::Played &played, const std::vector<Vec3> &points,
                     const std::vector<double> &speed, const std::vector<double> &rho,
                     const Vec3 &limit, const char *label) {
    Checked out;
    const double ts = played.data.header.period_ns * 1e-9;
    const std::vector<Vec3> &q = played.q, &p = played.p;
    for (std::size_t k = 1; k + 1 < q.size(); ++k)
        for (int j = 0; j < 3; ++j)
            out.worst_accel_ratio = std::max(
                out.worst_accel_ratio, std::fabs(q[k + 1][j] - 2 * q[k][j] + q[k - 1][j]) / (ts * ts) / limit[j]);
    // A step is held against the fastest segment it is beside (within the largest P of the
    // program, twice, of either end): the move's own F, or the faster one at a corner.
    const double band = 2.0 * *std::max_element(rho.begin(), rho.end()) + 1e-6;
    for (std::size_t k = 1; k < p.size(); ++k) {
        double allowed = 0;
        for (std::size_t i = 0; i + 1 < points.size(); ++i)
            if (segment_distance(points[i], points[i + 1], p[k]) <= band ||
                segment_distance(points[i], points[i + 1], p[k - 1]) <= band)
                allowed = std::max(allowed, speed[i]);
        out.worst_speed_ratio = std::max(out.worst_speed_ratio, (p[k] - p[k - 1]).norm() / ts / allowed);
    }
    // Each sample's distance to the objective polyline counts for the corner whose vertex is
    // nearest to it.
    std::vector<double> corner_dev(rho.size(), 0.0);
    for (const Vec3 &x : p) {
        double d = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i + 1 < points.size(); ++i)
            d = std::min(d, segment_distance(points[i], points[i + 1], x));
        std::size_t nearest = 0;
        for (std::size_t c = 1; c < rho.size(); ++c)
            if ((x - points[c + 1]).norm() < (x - points[nearest + 1]).norm())
                nearest = c;
        corner_dev[nearest] = std::max(corner_dev[nearest], d);
    }
    std::printf("%s: peak |qdd|/limit %.6f, peak speed / its v_a %.9f\n", label,
                out.worst_accel_ratio, out.worst_speed_ratio);
    for (std::size_t c = 0; c < rho.size(); ++c) {
        if (rho[c] > 0) {
            out.corner_ratio.push_back(corner_dev[c] / rho[c]);
            std::printf("  corner %zu: deviation %.6f mm, P %.4g mm, ratio %.6f\n", c,
                        corner_dev[c] * 1e3, rho[c] * 1e3, corner_dev[c] / rho[c]);
        } else {
            out.corner_ratio.push_back(corner_dev[c]); // an exact stop: metres off the vertex path
            std::printf("  corner %zu: exact stop, deviation %.3g m\n", c, corner_dev[c]);
        }
    }
    assert_true(out.worst_accel_ratio <= 1.0);
    assert_true(out.worst_speed_ratio <= 1.0);
    for (std::size_t c = 0; c < rho.size(); ++c)
        assert_true(rho[c] > 0 ? out.corner_ratio[c] <= 1.0 : out.corner_ratio[c] <= 1e-9);
    return out;
}

// The program's points as the test states them, to rounding.
void expect_points(const rig::Task &task, const std::vector<Vec3> &points) {
    assert_int_equal(task.waypoints.size(), points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
        assert_true((task.waypoints[i] - points[i]).norm() < 1e-15);
}

rig::Plan plan_of(const rig::Task &task) {
    auto plan = rig::plan_paper(task);
    if (!plan) {
        std::fprintf(stderr, "refused: %s\n", plan.error().text().c_str());
        fail();
    }
    return plan.value();
}

std::string out_dir(const char *name) {
    return (std::filesystem::temp_directory_path() / ("rig-gcode-test-" + std::to_string(::getpid())) / name).string();
}

Vec3 mm(double x, double y, double z) { return Vec3(x, y, z) / 1000.0; }

// The paper's task as a program: the same Task, and so the same taught data, as its TOML.
const char *paper_program = "%\n"
                            "(the paper's test path, examples/paper_task.toml)\n"
                            "G21 G90 G94 G64 P4 F24000\n"
                            "G1 X350 Y0 Z100\n"
                            "X410 Y100 Z150\n"
                            "X280 Y-100 Z300\n"
                            "X350 Y0 Z350\n"
                            "M2\n"
                            "%\n";

void paper_program_is_the_paper_task(void **) {
    const rig::Task from_gcode = gcode_test::task(paper_program);
    auto from_toml = rig::parse_task(
        gcode_test::robot_toml("allowance = 0.004\nassigned_velocity = 0.4\n"
                               "[path]\nstart = [0.35, 0.00, 0.10]\n"
                               "corners = [[0.41, 0.10, 0.15], [0.28, -0.10, 0.30]]\n"
                               "end = [0.35, 0.00, 0.35]\n"),
        "task.toml");
    assert_true(from_toml.ok());
    auto checked = rig::check_task(from_toml.value());
    assert_true(checked.ok());
    assert_int_equal(from_gcode.waypoints.size(), 4);
    for (std::size_t i = 0; i < 4; ++i)
        assert_true(from_gcode.waypoints[i] == checked->waypoints[i]);
    assert_true(from_gcode.allowance == 0.004 && from_gcode.assigned_velocity == 0.4);
    const rig::Plan plan_a = plan_of(from_gcode), plan_b = plan_of(checked.value());
    const rig::SampledTrajectory a = rig::samples_of(plan_a).value(),
                                 b = rig::samples_of(plan_b).value();
    assert_int_equal(a.q.size(), b.q.size());
    double worst = 0;
    for (std::size_t k = 0; k < a.q.size(); ++k)
        worst = std::max(worst, (a.q[k] - b.q[k]).cwiseAbs().maxCoeff());
    std::printf("paper program vs paper task: %zu samples each, largest joint difference %.3g rad\n",
                a.q.size(), worst);
    assert_true(worst == 0.0);
}

// [path] gcode = "job.ngc" in a task file: the program read relative to the task file.
void task_file_names_its_program(void **) {
    const std::string dir = out_dir("task-file");
    std::filesystem::create_directories(dir);
    std::ofstream(dir + "/job.ngc") << paper_program;
    std::ofstream(dir + "/task.toml") << gcode_test::robot_toml("[path]\ngcode = \"job.ngc\"\n");
    auto task = rig::load_task(dir + "/task.toml");
    if (!task)
        std::fprintf(stderr, "refused: %s\n", task.error().text().c_str());
    assert_true(task.ok());
    assert_int_equal(task->waypoints.size(), 4);
    assert_true(task->waypoints[2] == mm(280, -100, 300));
    assert_true(task->gcode_program == dir + "/job.ngc");
}

// A dispensing bead around a rectangle, examples/bead.ngc: the first corners at G64 P2, the
// far ones at P0.5, the glue on (M3) for the bead and off (M5) at its end, an exact stop (G61)
// before the nozzle lifts at G0.
void bead_around_a_rectangle(void **) {
    auto text = rig::read_text_file(RIG_EXAMPLES_DIR "/bead.ngc", "example");
    assert_true(text.ok());
    const rig::Task task = gcode_test::task(text.value());
    const std::vector<Vec3> points = {mm(350, -60, 150), mm(350, -60, 100), mm(420, -60, 100),
                                      mm(420, 60, 100),  mm(360, 60, 100),  mm(360, -40, 100),
                                      mm(360, -40, 150)};
    // The corner at each waypoint takes the blending in force when the next move begins.
    const std::vector<double> rho = {0.002, 0.002, 0.0005, 0.0005, 0.0};
    const std::vector<double> speed = {0.05, 0.1, 0.1, 0.1, 0.1, 0.5};
    expect_points(task, points);
    const rig::Plan plan = plan_of(task);
    const auto played = gcode_test::write_and_read_back(plan, out_dir("bead"));
    const Checked c = check_played(played, points, speed, rho, task.accel_limit, "bead");
    // The rounded corners use their own P (the tube rule puts the apex at P), not the largest:
    // a corner at P0.5 would be at a quarter of it if it had been given P2.
    for (std::size_t i : {0, 1, 2, 3})
        assert_true(c.corner_ratio[i] > 0.95);
    // Between samples the chords stay within the allowance of the pieces they join; the lift
    // after the exact stop has none (line_rho) and is not held to the 1 nm of the stop's
    // rounding, which no sample period could meet.
    std::printf("bead: chords %.6g mm off the path, ratio %.6f\n",
                plan.measures.max_chord_deviation * 1e3, plan.measures.chord_deviation_ratio);
    assert_true(plan.measures.chord_deviation_ratio <= 1.0);
}

// The same kind of path in inches: coordinates, F and P scale by 25.4 mm.
void inch_program(void **) {
    const rig::Task task = gcode_test::task("G20 G90\n"
                                            "G1 X14 Y-2 Z4\n"
                                            "G64 P0.08 F240\n" // 2.032 mm, 101.6 mm/s
                                            "G1 X16.5\n"
                                            "G1 Y2\n"
                                            "G1 X14 Z6\n"
                                            "M30\n"
                                            "G1 X100 (not read: after M30)\n");
    const double in = 0.0254;
    const std::vector<Vec3> points = {Vec3(14, -2, 4) * in, Vec3(16.5, -2, 4) * in,
                                      Vec3(16.5, 2, 4) * in, Vec3(14, 2, 6) * in};
    expect_points(task, points);
    assert_true(std::fabs(task.corner_rho[0] - 0.08 * in) < 1e-18);
    assert_true(std::fabs(task.segment_velocity[0] - 240 * in / 60) < 1e-15);
    const rig::Plan plan = plan_of(task);
    const auto played = gcode_test::write_and_read_back(plan, out_dir("inch"));
    const Checked c = check_played(played, points, {240 * in / 60, 240 * in / 60, 240 * in / 60},
                                   {0.08 * in, 0.08 * in}, task.accel_limit, "inch");
    assert_true(c.corner_ratio[0] > 0.95 && c.corner_ratio[1] > 0.95);
}

// G0 and G1 mixed: the rapids run at the robot's rapid speed (planned like any move, so the
// joints stay within their limits), the feeds at their F, and G91 moves are relative.
void g0_g1_mix(void **) {
    const rig::Task task = gcode_test::task("G21 G90 G64 P1\n"
                                            "G0 X300 Y-100 Z200\n"
                                            "G0 X400 Y0 Z120\n"
                                            "G1 Z100 F1200\n"
                                            "G91 G1 Y80 F4800\n"
                                            "G90 G0 X300 Z200\n");
    const std::vector<Vec3> points = {mm(300, -100, 200), mm(400, 0, 120), mm(400, 0, 100),
                                      mm(400, 80, 100), mm(300, 80, 200)};
    const std::vector<double> speed = {0.5, 0.02, 0.08, 0.5};
    expect_points(task, points);
    const rig::Plan plan = plan_of(task);
    const auto played = gcode_test::write_and_read_back(plan, out_dir("mix"));
    check_played(played, points, speed, {0.001, 0.001, 0.001}, task.accel_limit, "G0/G1 mix");
    // The first rapid (145 mm) reaches well above the fastest feed: it ran at rapid speed.
    double rapid_peak = 0;
    const double ts = played.data.header.period_ns * 1e-9;
    for (std::size_t k = 1; k < played.p.size(); ++k)
        if (segment_distance(points[0], points[1], played.p[k]) < 1e-9 &&
            segment_distance(points[0], points[1], played.p[k - 1]) < 1e-9)
            rapid_peak = std::max(rapid_peak, (played.p[k] - played.p[k - 1]).norm() / ts);
    std::printf("first rapid: peak %.4f m/s (rapid speed 0.5, fastest feed 0.08)\n", rapid_peak);
    assert_true(rapid_peak > 0.3 && rapid_peak <= 0.5);
}

// M3/M5 and coolant: each fires at the sample nearest its point (within one period), found
// here from the read-back positions; an exact stop (G61) passes through its vertex at rest.
void events_fire_at_their_points(void **) {
    const rig::Task task = gcode_test::task("G21 G90 F6000\n"
                                            "G1 X350 Y-60 Z100\n"
                                            "M3 S2 (line 3: at the start)\n"
                                            "G64 P1 X420\n"
                                            "M8 (line 5: at the first corner)\n"
                                            "G1 Y60\n"
                                            "G61 M9 X360 (line 7: at the second corner, a stop)\n"
                                            "G1 Y0 Z120\n"
                                            "M5 (line 9: at the end)\n");
    const std::vector<Vec3> points = {mm(350, -60, 100), mm(420, -60, 100), mm(420, 60, 100),
                                      mm(360, 60, 100), mm(360, 0, 120)};
    const rig::Plan plan = plan_of(task);
    const auto played = gcode_test::write_and_read_back(plan, out_dir("events"));
    check_played(played, points, {0.1, 0.1, 0.1, 0.1}, {0.001, 0.0, 0.0}, task.accel_limit,
                 "events");
    struct Expect {
        int line;
        std::size_t waypoint;
        std::uint16_t output;
        bool on;
    };
    const Expect expected[] = {{3, 0, 0, true},  {5, 1, 2, true}, {7, 2, 1, false},
                               {7, 2, 2, false}, {9, 4, 0, false}};
    assert_int_equal(plan.events.size(), 5);
    // Written in version 3, the events read back through the firmware's reader as planned.
    assert_int_equal(played.data.header.format_version, RIG_TD_EVENTS_VERSION);
    assert_int_equal(played.data.events.size(), 5);
    for (std::size_t i = 0; i < 5; ++i) {
        assert_int_equal(played.data.events[i].sample, plan.events[i].sample);
        assert_int_equal(played.data.events[i].output, expected[i].output);
        assert_int_equal(played.data.events[i].on, expected[i].on ? 1 : 0);
    }
    for (std::size_t i = 0; i < 5; ++i) {
        const rig::PlannedEvent &e = plan.events[i];
        assert_int_equal(e.event.line, expected[i].line);
        assert_int_equal(e.event.output, expected[i].output);
        assert_true(e.event.on == expected[i].on);
        const Vec3 point = points[expected[i].waypoint];
        std::size_t nearest = 0;
        for (std::size_t k = 1; k < played.p.size(); ++k)
            if ((played.p[k] - point).norm() < (played.p[nearest] - point).norm())
                nearest = k;
        std::printf("%s (line %d): fires at sample %u, %.4f mm from its point; the nearest "
                    "sample is %zu, %.4f mm\n",
                    e.event.word.c_str(), e.event.line, e.sample,
                    (played.p[e.sample] - point).norm() * 1e3, nearest,
                    (played.p[nearest] - point).norm() * 1e3);
        assert_true(e.sample + 1 >= nearest && e.sample <= nearest + 1);
    }
    assert_true(plan.events[0].event.value == 2.0); // M3 carries the S in force
    // The stop corner: the arm comes to rest at the vertex and leaves it from rest, so the
    // sample nearest the moment of rest is at most half a period from it, and within
    // a (t_s / 2)^2 / 2 of the vertex for the tool's largest acceleration a, at most
    // (L1 + L2 + L3) max_j A_j here (no sample need land on the vertex itself: no
    // repeated samples are written since issue 12).
    const Vec3 stop = points[2];
    double nearest_stop = 1e9;
    for (const Vec3 &x : played.p)
        nearest_stop = std::min(nearest_stop, (x - stop).norm());
    const double ts = task.sample_period;
    const double reach = task.arm.L1 + task.arm.L2 + task.arm.L3;
    const double bound = reach * task.accel_limit.maxCoeff() * (ts / 2) * (ts / 2) / 2;
    std::printf("exact stop: nearest sample %.3g m from the vertex (bound %.3g m)\n",
                nearest_stop, bound);
    assert_true(nearest_stop <= bound);
}

} // namespace

int main() {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(paper_program_is_the_paper_task),
        cmocka_unit_test(task_file_names_its_program),
        cmocka_unit_test(bead_around_a_rectangle),
        cmocka_unit_test(inch_program),
        cmocka_unit_test(g0_g1_mix),
        cmocka_unit_test(events_fire_at_their_points),
    };
    const int failed = cmocka_run_group_tests(tests, nullptr, nullptr);
    std::error_code ec;
    std::filesystem::remove_all(std::filesystem::path(out_dir("x")).parent_path(), ec);
    return failed;
}
