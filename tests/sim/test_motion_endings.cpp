// Every way a motion ends, measured on what the servo does. The paper's plan (and one at
// 1 m/s) plays through the runtime on the simulated servos of examples/paper_device.toml,
// with and without the motors' torque cap; one event is injected per run. Each run measures
//   - the reference's peak joint acceleration (second differences of r) against the limit,
//   - the plant's realized peak joint acceleration (second differences of the simulated
//     joint positions) against the limit, beside the same window of the undisturbed run (the
//     servo's own transient),
//   - how far the reference lies from the polyline through the plan's samples, and how far
//     the tool (forward kinematics of the plant) strays from the planned tool path,
//   - the ticks from the event to the runtime's reaction, and the stop category.
// Category 1 and 2 events must keep the reference within 1.0x the limit and the plant within
// the limit or the undisturbed run's own peak; category 0 events document their peak.
// Lines starting "TABLE|" are collected by tools/runtime_table.py into docs/runtime.md.
//
// Usage: test_motion_endings PAPER_TASK PAPER_PLAN FAST_PLAN DEVICE
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "closed_loop.hpp"
#include "kinematics.hpp"
#include "task_file.hpp"

// cmocka after every C++ header: its macros clash with theirs.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

namespace {

struct Inputs {
    rig::Task task;
    rig::TaughtData paper, fast;
    rig::DeviceFile device;
} in;

// One event: what to do, and when.
struct Event {
    std::string name;
    const rig::TaughtData *plan = nullptr;
    std::size_t at = 0; // tick of the event
    std::function<void(rig_runtime &, rig_sim &, rig::PlanPlayer &, std::size_t)> act;
    std::array<double, RIG_MAX_JOINTS> start_offset{};
    std::function<void(rig::DeviceFile &)> device_change;
    std::function<void(rig::TaughtData &)> plan_change;
    std::uint32_t queue = 0; // the port keeps this many queued (0: fills the FIFO)
};

struct Measured {
    rig_stop_category category = RIG_STOP_CATEGORY_2;
    rig_fault_reason reason = RIG_FAULT_NONE;
    rig_state final_state = RIG_STATE_IDLE;
    rig_fault fault{};
    long react_ticks = -1;
    double ref_peak = 0, plant_peak = 0, nominal_plant_peak = 0; // ratio to the limit
    double off_polyline = 0;  // rad, reference from the plan's joint-space polyline
    double path_distance = 0, nominal_path_distance = 0; // m, tool from the planned tool path
    double max_tau = 0;
    bool within_range = true;
};

const double kT = 0.001;

double limit_of(int j) { return in.device.device.joint[j].accel_limit; }

rig::Vec3 tool(const double *q) { return rig::forward(in.task.arm, rig::Vec3(q[0], q[1], q[2])); }

double segment_distance(const rig::Vec3 &p, const rig::Vec3 &a, const rig::Vec3 &b)
{
    rig::Vec3 d = b - a;
    double length2 = d.squaredNorm();
    double t = length2 > 0 ? std::clamp((p - a).dot(d) / length2, 0.0, 1.0) : 0.0;
    return (p - (a + t * d)).norm();
}

// Distance of the tool at q from the planned tool path near plan position tau.
double path_distance(const rig::TaughtData &plan, const double *q, double tau)
{
    rig::Vec3 p = tool(q);
    long k0 = std::max(0L, static_cast<long>(tau) - 400);
    long k1 = std::min(static_cast<long>(plan.samples()) - 1, static_cast<long>(tau) + 400);
    double best = INFINITY;
    rig::Vec3 a = tool(plan.sample(static_cast<std::size_t>(k0)));
    for (long k = k0; k < k1; k++) {
        rig::Vec3 b = tool(plan.sample(static_cast<std::size_t>(k + 1)));
        best = std::min(best, segment_distance(p, a, b));
        a = b;
    }
    return best;
}

// Peak |second difference| / T^2 / limit over ticks [from, to) of one series.
template <typename Get>
double peak_ratio(const rig::SimulationRun &run, std::size_t from, std::size_t to, Get get)
{
    double worst = 0;
    for (std::size_t k = std::max<std::size_t>(from, 2); k < std::min(to, run.ticks.size()); k++) {
        for (int j = 0; j < run.joints; j++) {
            double a = get(run.ticks[k], j) - 2 * get(run.ticks[k - 1], j) + get(run.ticks[k - 2], j);
            worst = std::max(worst, std::fabs(a) / (kT * kT) / limit_of(j));
        }
    }
    return worst;
}

bool on_plan(rig_state s)
{
    return s == RIG_STATE_RUNNING || s == RIG_STATE_HOLDING || s == RIG_STATE_STOPPING;
}

rig::SimulationRun run_event(const Event &e, bool torque_cap, bool with_event)
{
    rig::DeviceFile device = in.device;
    if (!torque_cap) device.sim.accel_saturation = 0;
    if (e.device_change) e.device_change(device);
    rig::TaughtData plan = *e.plan;
    if (with_event && e.plan_change) e.plan_change(plan);
    rig::SimulationHooks hooks;
    if (with_event) {
        hooks.start_offset = e.start_offset;
    }
    hooks.before_tick = [&](rig_runtime &rt, rig_sim &sim, rig::PlanPlayer &player, std::size_t k) {
        if (k == 0 && e.queue) player.limit_queue(e.queue);
        if (with_event && e.act) e.act(rt, sim, player, k);
    };
    return rig::simulate(plan, device, 0.5, std::nullopt, hooks);
}

Measured measure(const Event &e, bool torque_cap)
{
    rig::SimulationRun run = run_event(e, torque_cap, true);
    rig::SimulationRun nominal = run_event(e, torque_cap, false);
    Measured m;
    m.final_state = run.final_state;
    m.reason = run.fault.reason;
    m.fault = run.fault;
    std::size_t from = e.at > 0 ? e.at - 1 : 0, to = run.ticks.size();
    for (std::size_t k = from; k < run.ticks.size(); k++) {
        const rig::TickRecord &r = run.ticks[k];
        if (m.react_ticks < 0 && (r.state != RIG_STATE_RUNNING || r.fault != RIG_FAULT_NONE ||
                                  r.rate < 0.999)) {
            m.react_ticks = static_cast<long>(k) - static_cast<long>(e.at);
            m.category = r.fault != RIG_FAULT_NONE ? rig_fault_category(r.fault)
                                                   : RIG_STOP_CATEGORY_2;
        }
    }
    m.ref_peak = peak_ratio(run, from, to, [](const rig::TickRecord &t, int j) { return t.reference[j]; });
    m.plant_peak = peak_ratio(run, from, to, [](const rig::TickRecord &t, int j) { return t.position[j]; });
    m.nominal_plant_peak = peak_ratio(nominal, from, to, [](const rig::TickRecord &t, int j) { return t.position[j]; });
    const rig::TaughtData &plan = *e.plan;
    for (std::size_t k = from; k < run.ticks.size(); k++) {
        const rig::TickRecord &t = run.ticks[k];
        for (int j = 0; j < run.joints; j++) {
            const rig_joint_config &c = in.device.device.joint[j];
            if (t.position[j] < c.position_min || t.position[j] > c.position_max) m.within_range = false;
        }
        if (!on_plan(t.state) || t.plan_position == 0.0) continue; // (the start ramp is not)
        assert_true(t.plan_position >= m.max_tau); // never backwards along the plan
        assert_true(t.rate >= 0.0 && t.rate <= 1.0);
        m.max_tau = std::max(m.max_tau, t.plan_position);
        std::size_t i = static_cast<std::size_t>(t.plan_position);
        std::size_t i1 = std::min(i + 1, plan.samples() - 1);
        double phase = t.plan_position - static_cast<double>(i);
        for (int j = 0; j < run.joints; j++) {
            double q0 = plan.sample(i)[j], q1 = plan.sample(i1)[j];
            m.off_polyline = std::max(m.off_polyline, std::fabs(t.reference[j] - (q0 + phase * (q1 - q0))));
        }
        m.path_distance = std::max(m.path_distance, path_distance(plan, t.position.data(), t.plan_position));
    }
    for (std::size_t k = from; k < nominal.ticks.size(); k++) {
        const rig::TickRecord &t = nominal.ticks[k];
        if (on_plan(t.state) || t.state == RIG_STATE_DONE) {
            m.nominal_path_distance = std::max(
                m.nominal_path_distance, path_distance(plan, t.position.data(), t.plan_position));
        }
    }
    return m;
}

void report(const Event &e, bool torque_cap, const Measured &m)
{
    const char *plant = torque_cap ? "torque cap" : "linear";
    std::printf("# %-34s %-10s: category %d, %s, reacts in %ld ticks, reference %.4f x limit, "
                "plant %.4f (undisturbed %.4f), reference %.1e rad off the polyline, tool %.3f mm "
                "from the path (undisturbed %.3f), final %s (joint %d, %.4g against %.4g, tick %u)\n",
                e.name.c_str(), plant, static_cast<int>(m.category), rig_fault_name(m.reason),
                m.react_ticks, m.ref_peak, m.plant_peak, m.nominal_plant_peak, m.off_polyline,
                m.path_distance * 1e3, m.nominal_path_distance * 1e3, rig_state_name(m.final_state),
                m.fault.joint + 1, m.fault.value, m.fault.limit, m.fault.tick);
    std::printf("TABLE|%s|%s|%d|%s|%ld|%.3f|%.3f|%.3f|%.3f|%.3f\n", e.name.c_str(), plant,
                static_cast<int>(m.category), rig_fault_name(m.reason), m.react_ticks, m.ref_peak,
                m.plant_peak, m.nominal_plant_peak, m.path_distance * 1e3,
                m.nominal_path_distance * 1e3);
}

// A reference peak's bound, as a share of the limit: the limit itself, the sample check's
// relative tolerance (1e-9), and two steps of the runtime's fixed point (rig_position.h): each
// sample is rounded to within half a step, so a second difference of samples at the limit may
// be two steps (4.7e-10 rad, 4.7e-4 rad/s^2 at 1 ms) above it.
double reference_peak_bound()
{
    double t = static_cast<double>(in.device.device.period_ns) * 1e-9, smallest = 1e300;
    for (int j = 0; j < in.device.device.joint_count; j++) {
        smallest = std::min(smallest, in.device.device.joint[j].accel_limit);
    }
    return 1.0 + 1e-9 + 2.0 / RIG_POS_ONE_RAD / (smallest * t * t);
}

// The bounds every controlled (category 1 or 2) ending must keep.
void assert_controlled(const Measured &m)
{
    assert_true(m.category != RIG_STOP_CATEGORY_0);
    assert_true(m.ref_peak <= reference_peak_bound());
    // The servo's own transient: what the plant does on the undisturbed plan in the same
    // window, or the limit, whichever is larger, with 3 % for the hold's discretisation.
    assert_true(m.plant_peak <= std::max(1.0, m.nominal_plant_peak) * 1.03);
    assert_true(m.off_polyline < 1e-9); // rad: on the polyline (1e-9 rad x 0.7 m < 1 um)
    assert_true(m.within_range);
    assert_true(m.react_ticks >= 0 && m.react_ticks <= 2);
}

std::size_t arc_middle(const rig::TaughtData &plan)
{
    // The first corner: the slowest stretch of constant tool speed after the first line.
    std::vector<double> speed(plan.samples(), 0.0);
    for (std::size_t k = 1; k < plan.samples(); k++) {
        speed[k] = (tool(plan.sample(k)) - tool(plan.sample(k - 1))).norm() / kT;
    }
    double peak = *std::max_element(speed.begin(), speed.end());
    std::size_t k = 1;
    while (k < plan.samples() && speed[k] < 0.9 * peak) k++; // first line up to speed
    while (k < plan.samples() && speed[k] > 0.5 * peak) k++; // slowing into the corner
    std::size_t first = k;
    while (k < plan.samples() && speed[k] < 0.5 * peak) k++;
    return (first + k) / 2;
}

Event stop_at(const std::string &name, const rig::TaughtData &plan, std::size_t at)
{
    Event e;
    e.name = name;
    e.plan = &plan;
    e.at = at;
    e.act = [at](rig_runtime &rt, rig_sim &, rig::PlanPlayer &, std::size_t k) {
        if (k == at) rig_runtime_request_stop(&rt); // refused unless RUNNING: then no STOPPED
    };
    return e;
}

// Runs the event on the linear servo and on the one with the torque cap, reports each, and
// holds each to check.
void on_both_plants(const Event &e, const std::function<void(const Measured &)> &check)
{
    for (bool cap : {false, true}) {
        Measured m = measure(e, cap);
        report(e, cap, m);
        check(m);
    }
}

void run_both(const Event &e, bool controlled, rig_state expected_end)
{
    on_both_plants(e, [&](const Measured &m) {
        assert_int_equal(m.final_state, expected_end);
        if (controlled) assert_controlled(m);
    });
}

// ---- the events ----

void stop_request_on_a_line(void **)
{
    run_both(stop_at("stop request on a line", in.paper, 800), true, RIG_STATE_STOPPED);
}

void stop_on_an_arc_at_its_speed_limit(void **)
{
    run_both(stop_at("stop on an arc at v_t^max", in.paper, arc_middle(in.paper)), true,
             RIG_STATE_STOPPED);
}

void stop_at_one_metre_per_second(void **)
{
    Event e = stop_at("stop at 1 m/s", in.fast, in.fast.samples() / 2);
    // At 2.5 V per rad/s the paper's amplifier saturates above 2 rad/s; 1 V per rad/s lets
    // the 1 m/s plan through (an assumption of this test, like the paper device's scaling).
    e.device_change = [](rig::DeviceFile &d) {
        for (int j = 0; j < d.device.joint_count; j++) d.device.joint[j].volts_per_rad_s = 1.0;
    };
    run_both(e, true, RIG_STATE_STOPPED);
}

void stop_near_a_joint_limit(void **)
{
    // A joint's range ends just past where the plan turns that joint round (an extreme
    // inside the motion); the stop is asked for while the joint is still heading there.
    const rig::TaughtData &plan = in.paper;
    std::size_t turn = 0;
    int joint = -1;
    for (int j = 0; j < 3 && joint < 0; j++) {
        for (std::size_t k = 200; k + 200 < plan.samples(); k++) {
            double before = plan.sample(k)[j] - plan.sample(k - 1)[j];
            double after = plan.sample(k + 1)[j] - plan.sample(k)[j];
            if (before > 0 && after <= 0) { // a maximum of joint j
                turn = k;
                joint = j;
                break;
            }
        }
    }
    assert_true(joint >= 0);
    double top = plan.sample(turn)[joint];
    Event e = stop_at("stop near a joint limit", plan, turn - 30);
    e.name += " (joint " + std::to_string(joint + 1) + ")";
    e.device_change = [top, joint](rig::DeviceFile &d) {
        // 5 mrad of room: eq. (15)'s command u leads r by up to about r' (1/Kp - 2/|mu|), and a
        // command outside the range is itself an event (a drive would refuse it).
        d.device.joint[joint].position_max = top + 5e-3;
    };
    for (bool cap : {false, true}) {
        rig::DeviceFile saved = in.device;
        e.device_change(in.device); // the range checks below use it
        Measured m = measure(e, cap);
        in.device = saved;
        report(e, cap, m);
        assert_int_equal(m.final_state, RIG_STATE_STOPPED);
        assert_controlled(m);
    }
}

void underrun(void **)
{
    Event e;
    e.name = "underrun (the port stops feeding)";
    e.plan = &in.paper;
    e.at = 600;
    e.queue = 300; // a streaming port, 0.3 s ahead
    e.act = [](rig_runtime &, rig_sim &, rig::PlanPlayer &player, std::size_t k) {
        if (k == 600) player.limit_feed(0); // nothing more after what is queued
    };
    // The reaction comes when the queue falls below the reserve, not at once.
    on_both_plants(e, [&](const Measured &m) {
        assert_int_equal(m.reason, RIG_FAULT_PLAN_UNDERRUN);
        assert_int_equal(m.final_state, RIG_STATE_FAULT);
        assert_true(m.ref_peak <= reference_peak_bound());
        assert_true(m.plant_peak <= std::max(1.0, m.nominal_plant_peak) * 1.03);
        assert_true(m.off_polyline < 1e-9);
    });
}

Event bad_sample_event(const std::string &name, double value_or_nan)
{
    Event e;
    e.name = name;
    e.plan = &in.paper;
    e.queue = 300; // a streaming port, 0.3 s ahead: it pushes sample 1000 at about tick 700
    std::size_t bad = 1000;
    e.at = bad - e.queue;
    e.plan_change = [bad, value_or_nan](rig::TaughtData &p) {
        double *q = &p.positions[bad * p.joints()];
        q[0] = std::isnan(value_or_nan) ? value_or_nan : q[0] + value_or_nan;
    };
    return e;
}

void bad_sample_ahead(void **state, const Event &e, rig_sample_verdict verdict)
{
    (void)state;
    on_both_plants(e, [&](const Measured &m) {
        assert_int_equal(m.reason, RIG_FAULT_BAD_SAMPLE);
        assert_int_equal(m.fault.detail, verdict);
        assert_int_equal(m.final_state, RIG_STATE_FAULT);
        assert_true(m.ref_peak <= reference_peak_bound());
        assert_true(m.plant_peak <= std::max(1.0, m.nominal_plant_peak) * 1.03);
        assert_true(m.off_polyline < 1e-9);
    });
}

void step_ahead(void **state)
{
    bad_sample_ahead(state, bad_sample_event("bad sample ahead (0.05 rad step)", 0.05),
                     RIG_SAMPLE_ACCEL);
}

void nan_ahead(void **state)
{
    bad_sample_ahead(state, bad_sample_event("NaN ahead", NAN), RIG_SAMPLE_NON_FINITE);
}

Event inject(const std::string &name, std::size_t at,
             std::function<void(rig_runtime &, rig_sim &)> what)
{
    Event e;
    e.name = name;
    e.plan = &in.paper;
    e.at = at;
    e.act = [at, what](rig_runtime &rt, rig_sim &sim, rig::PlanPlayer &, std::size_t k) {
        if (k == at) what(rt, sim);
    };
    return e;
}

void stale_joint(void **)
{
    Event e = inject("stale joint (joint 2 silent)", 800, [](rig_runtime &, rig_sim &sim) { sim.silent_mask = 2; });
    on_both_plants(e, [&](const Measured &m) {
        assert_int_equal(m.reason, RIG_FAULT_FEEDBACK_STALE);
        assert_int_equal(m.fault.joint, 1);
        assert_int_equal(m.category, RIG_STOP_CATEGORY_0);
    });
}

void frozen_encoder(void **)
{
    Event e = inject("frozen encoder (joint 3)", 800, [](rig_runtime &, rig_sim &sim) { sim.frozen_mask = 4; });
    on_both_plants(e, [&](const Measured &m) {
        assert_int_equal(m.reason, RIG_FAULT_ENCODER_FROZEN);
        assert_int_equal(m.category, RIG_STOP_CATEGORY_0);
        assert_true(m.react_ticks <= 25); // encoder_frozen_ticks (20) and a few
    });
}

void following_error(void **)
{
    // Joint 3's motor can suddenly give only 3 rad/s^2 (a failing amplifier, a heavy load):
    // it falls behind until the following error passes its limit, and the runtime stops the
    // reference along the path, gently (RIG_PLAYBACK_GENTLE_STOP). The tool is far off the
    // path by then (the joint cannot follow, which no stop undoes); what is asserted is the
    // runtime's part: the reference within the limits and on the path.
    Event e = inject("following error (joint 3 weakens)", 300, [](rig_runtime &, rig_sim &sim) {
        sim.config.joint[2].accel_saturation = 3.0;
    });
    // The paper device allows 0.1 rad, above which this joint never falls; 0.09 is still
    // above the 0.07 rad that eq. (15)'s servo lags on this plan.
    e.device_change = [](rig::DeviceFile &d) { d.device.joint[2].following_error_limit = 0.09; };
    on_both_plants(e, [&](const Measured &m) {
        assert_int_equal(m.reason, RIG_FAULT_FOLLOWING_ERROR);
        assert_int_equal(m.final_state, RIG_STATE_FAULT);
        assert_true(m.ref_peak <= reference_peak_bound());
        assert_true(m.off_polyline < 1e-9);
    });
}

void drive_fault(void **)
{
    Event e = inject("drive fault (joint 1)", 800, [](rig_runtime &, rig_sim &sim) {
        sim.drive_fault_mask = 1;
        sim.drive_fault_code = 0x2310;
    });
    on_both_plants(e, [&](const Measured &m) {
        assert_int_equal(m.reason, RIG_FAULT_DRIVE);
        assert_int_equal(m.fault.detail, 0x2310);
        assert_int_equal(m.react_ticks, 0);
    });
}

void start_offset_at_the_tolerance(void **)
{
    Event e;
    e.name = "start 5 mrad off r[0] (the tolerance)";
    e.plan = &in.paper;
    e.at = 0;
    double tolerance = in.device.device.joint[0].start_tolerance * 0.999;
    e.start_offset = {tolerance, -tolerance, tolerance};
    on_both_plants(e, [&](const Measured &m) {
        assert_int_equal(m.final_state, RIG_STATE_DONE);
        assert_true(m.ref_peak <= reference_peak_bound());
        assert_true(m.plant_peak <= std::max(1.0, m.nominal_plant_peak) * 1.03);
    });
}

void feed_override_steps(void **)
{
    Event e;
    e.name = "feed override 100 -> 30 -> 100 %";
    e.plan = &in.paper;
    e.at = 400;
    e.act = [](rig_runtime &rt, rig_sim &, rig::PlanPlayer &, std::size_t k) {
        if (k == 400) rig_runtime_set_feed_override(&rt, 0.3);
        if (k == 900) rig_runtime_set_feed_override(&rt, 1.0);
    };
    on_both_plants(e, [&](const Measured &m) {
        assert_int_equal(m.final_state, RIG_STATE_DONE);
        assert_controlled(m);
    });
}

void hold_then_resume(void **)
{
    Event e;
    e.name = "feed hold, then resume";
    e.plan = &in.paper;
    e.at = 700;
    e.act = [](rig_runtime &rt, rig_sim &, rig::PlanPlayer &, std::size_t k) {
        if (k == 700) rig_runtime_request_hold(&rt);
        if (k == 1100) rig_runtime_resume(&rt);
    };
    on_both_plants(e, [&](const Measured &m) {
        assert_int_equal(m.final_state, RIG_STATE_DONE);
        assert_controlled(m);
    });
}

bool load(const char *task, const char *paper, const char *fast, const char *device)
{
    auto t = rig::read_task_file(task);
    std::string error;
    auto d = rig::load_device_file(device, error);
    if (!t || !d || !rig::read_taught_data(paper, in.paper, error) ||
        !rig::read_taught_data(fast, in.fast, error)) {
        std::fprintf(stderr, "test_motion_endings: cannot load inputs: %s\n", error.c_str());
        return false;
    }
    in.task = t.value();
    in.device = *d;
    return true;
}

} // namespace

int main(int argc, char **argv)
{
    if (argc != 5 || !load(argv[1], argv[2], argv[3], argv[4])) {
        std::fprintf(stderr, "usage: test_motion_endings PAPER_TASK PAPER_PLAN FAST_PLAN DEVICE\n");
        return 2;
    }
    std::printf("TABLE-HEAD|event|plant|category|reason|ticks to react|reference peak / limit|"
                "plant peak / limit|undisturbed plant peak / limit|tool from path, mm|"
                "undisturbed, mm\n");
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(stop_request_on_a_line),
        cmocka_unit_test(stop_on_an_arc_at_its_speed_limit),
        cmocka_unit_test(stop_at_one_metre_per_second),
        cmocka_unit_test(stop_near_a_joint_limit),
        cmocka_unit_test(underrun),
        cmocka_unit_test(step_ahead),
        cmocka_unit_test(nan_ahead),
        cmocka_unit_test(stale_joint),
        cmocka_unit_test(frozen_encoder),
        cmocka_unit_test(following_error),
        cmocka_unit_test(drive_fault),
        cmocka_unit_test(start_offset_at_the_tolerance),
        cmocka_unit_test(feed_override_steps),
        cmocka_unit_test(hold_then_resume),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
