// A program's events in the closed loop: examples/bead.ngc planned, written, read back and
// played by the firmware's runtime on the simulated servos (rig_simulation), its outputs read
// from the runtime's telemetry. Each event fires at the tick where the playback position
// passes its sample (within one period of it), also when feed override slows the playback;
// a controlled stop before the M5 drops it and switches the output off when the arm is at rest.

#include "closed_loop.hpp"

#include "gcode_support.hpp" // last: see there

#include <cmath>

namespace {

struct Fixture {
    rig::Plan plan;
    gcode_test::Played played;
    rig::DeviceFile device;
};

Fixture &fixture() {
    static Fixture f = [] {
        Fixture out;
        auto text = rig::read_text_file(RIG_EXAMPLES_DIR "/bead.ngc", "example");
        assert_true(text.ok());
        auto plan = rig::plan_paper(gcode_test::task(text.value()));
        assert_true(plan.ok());
        out.plan = plan.value();
        out.played = gcode_test::write_and_read_back(
            out.plan, (std::filesystem::temp_directory_path() / "rig-gcode-events-sim").string());
        std::string error;
        auto device = rig::load_device_file(RIG_EXAMPLES_DIR "/paper_device.toml", error);
        if (!device) std::fprintf(stderr, "%s\n", error.c_str());
        assert_true(device.has_value());
        out.device = *device;
        return out;
    }();
    return f;
}

// The ticks at which the outputs changed, from the telemetry of the run.
std::vector<std::size_t> changes(const rig::SimulationRun &run) {
    std::vector<std::size_t> out;
    for (std::size_t k = 1; k < run.ticks.size(); ++k)
        if (run.ticks[k].outputs != run.ticks[k - 1].outputs) out.push_back(k);
    return out;
}

// Output 0 goes on and off at the ticks where the playback position first reaches the M3's
// and the M5's samples: the tick before is short of the sample, the tick itself within one
// period (a sample at this rate) past it.
void expect_fired_at_their_samples(const rig::SimulationRun &run, const char *label) {
    const auto &events = fixture().played.data.events;
    assert_int_equal(events.size(), 2);
    const std::vector<std::size_t> at = changes(run);
    assert_int_equal(at.size(), 2);
    for (std::size_t i = 0; i < 2; ++i) {
        const rig::TickRecord &tick = run.ticks[at[i]], &before = run.ticks[at[i] - 1];
        const double sample = events[i].sample;
        std::printf("%s: output 0 %s at %.3f s, playback position %.3f (the event's sample %u, "
                    "the tick before %.3f), rate %.3f\n",
                    label, tick.outputs & 1u ? "on" : "off", tick.t, tick.plan_position,
                    events[i].sample, before.plan_position, tick.rate);
        assert_true((tick.outputs & 1u) == (events[i].on ? 1u : 0u));
        assert_true(before.plan_position < sample);
        assert_true(tick.plan_position >= sample && tick.plan_position < sample + 1.0);
        assert_int_equal(tick.events_fired, 1);
    }
}

void events_fire_where_playback_passes_them(void **) {
    const rig::SimulationRun run = rig::simulate(fixture().played.data, fixture().device, 0.1, {});
    assert_int_equal(run.final_state, RIG_STATE_DONE);
    expect_fired_at_their_samples(run, "full speed");
}

void events_keep_to_the_path_under_feed_override(void **) {
    rig::SimulationHooks hooks;
    hooks.before_tick = [](rig_runtime &rt, rig_sim &, rig::PlanPlayer &, std::size_t tick) {
        if (tick == 0) rig_runtime_set_feed_override(&rt, 0.75);
    };
    const rig::SimulationRun run =
        rig::simulate(fixture().played.data, fixture().device, 0.1, {}, hooks);
    assert_int_equal(run.final_state, RIG_STATE_DONE);
    expect_fired_at_their_samples(run, "feed override 0.75");
    // At three quarters of the speed (rig::simulate's bound on ticks leaves room for that) the
    // M3 comes at about 4/3 of its planned time, at the same place.
    const double planned = fixture().played.data.events[0].sample * 1e-3;
    const double fired = run.ticks[changes(run)[0]].t;
    std::printf("M3 planned at %.3f s, fired at %.3f s at 0.75 of the speed\n", planned, fired);
    assert_true(fired > 1.3 * planned && fired < 1.4 * planned);
}

void a_stop_drops_the_events_left_and_switches_the_outputs_off(void **) {
    const std::uint32_t m5 = fixture().played.data.events[1].sample;
    rig::SimulationHooks hooks;
    hooks.before_tick = [m5](rig_runtime &rt, rig_sim &, rig::PlanPlayer &, std::size_t) {
        if (rig_runtime_state(&rt) == RIG_STATE_RUNNING &&
            rig_runtime_plan_position(&rt) >= 0.5 * m5)
            rig_runtime_request_stop(&rt);
    };
    const rig::SimulationRun run =
        rig::simulate(fixture().played.data, fixture().device, 0.1, {}, hooks);
    assert_int_equal(run.final_state, RIG_STATE_STOPPED);
    const std::vector<std::size_t> at = changes(run);
    assert_int_equal(at.size(), 2);
    const rig::TickRecord &off = run.ticks[at[1]];
    std::printf("stopped: output 0 off at %.3f s in %s, playback position %.1f, the M5 was at "
                "sample %u\n", off.t, rig_state_name(off.state), off.plan_position, m5);
    assert_int_equal(off.outputs, 0);
    assert_int_equal(off.state, RIG_STATE_STOPPED);
    assert_true(off.plan_position < m5); // switched off by the stop, not by the M5
    assert_int_equal(off.events_fired, 0);
}

} // namespace

int main() {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(events_fire_where_playback_passes_them),
        cmocka_unit_test(events_keep_to_the_path_under_feed_override),
        cmocka_unit_test(a_stop_drops_the_events_left_and_switches_the_outputs_off),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
