// rig-fixture: writes a smooth joint-space move (minimum jerk, rest to rest) as taught data,
// for exercising the runtime without the planner. --step-at writes a deliberately bad plan
// (a step in joint 1, every CRC correct) for the tests of the checks that must refuse it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli_checks.hpp"
#include "file_checks.hpp"
#include "taught_data_file.hpp"

extern "C" {
#include "rig_playback.h"
}

namespace {

int fixture_main(int argc, char **argv)
{
    CLI::App app{"Write a smooth joint-space move as a taught-data file"};
    std::string path, model = "rig-default-3r";
    double period = 0.001, duration = 1.5, accel_limit = 11.8, rest = 0.2;
    std::vector<double> start = {0.0, 0.6, 1.2}, move = {0.5, -0.3, 0.4};
    app.add_option("output", path, "taught-data file to write")->required();
    app.add_option("--period", period, "sample period, s")->check(rig::finite_range(50e-6, 1.0));
    // A day at most, so that the sample count below is computed from numbers in range; the
    // format's cap on samples is checked on the count itself.
    app.add_option("--duration", duration, "move time, s")->check(rig::finite_above(0.0, 86400.0));
    app.add_option("--rest", rest, "time at rest after the move, s")
        ->check(rig::finite_range(0.0, 86400.0));
    app.add_option("--start", start, "start position per joint, rad")->check(rig::finite_number());
    app.add_option("--move", move, "displacement per joint, rad")->check(rig::finite_number());
    app.add_option("--accel-limit", accel_limit, "limit the plan honours, rad/s^2")
        ->check(rig::finite_above(0.0));
    app.add_option("--robot-model", model, "robot model identifier");
    long step_at = -1;
    double step = 0.05;
    app.add_option("--step-at", step_at, "a bad plan: add --step to joint 1 from this sample on")
        ->check(CLI::Range(0L, static_cast<long>(RIG_TD_MAX_SAMPLES)));
    app.add_option("--step", step, "the step, rad")->check(rig::finite_number());
    bool with_reserve = false;
    app.add_flag("--stop-reserve", with_reserve,
                 "name the stop reserve in the header, as rig-plan does (default: 0, unknown)");
    if (auto status = rig::parse_command_line(app, argc, argv, 2)) return *status;

    if (start.size() != move.size() || start.empty() || start.size() > RIG_MAX_JOINTS) {
        std::fprintf(stderr, "rig-fixture: --start and --move need the same number (1 to %d) "
                             "of joints, got %zu and %zu\n",
                     RIG_MAX_JOINTS, start.size(), move.size());
        return 2;
    }
    // Minimum jerk peaks at 10/sqrt(3) |move| / duration^2.
    for (std::size_t j = 0; j < move.size(); j++) {
        double peak = 10.0 / std::sqrt(3.0) * std::fabs(move[j]) / (duration * duration);
        if (peak > accel_limit) {
            std::fprintf(stderr, "rig-fixture: joint %zu needs %.3f rad/s^2 over %.3f s, above "
                                 "--accel-limit %.3f: lengthen --duration\n",
                         j + 1, peak, duration, accel_limit);
            return 2;
        }
    }
    const double moving_samples = std::ceil(duration / period);
    const double all_samples = moving_samples + 1.0 + std::round(rest / period);
    if (all_samples > RIG_TD_MAX_SAMPLES) {
        std::fprintf(stderr, "rig-fixture: --duration %g and --rest %g at --period %g make %.0f "
                             "samples; the taught-data format holds at most %u\n",
                     duration, rest, period, all_samples, RIG_TD_MAX_SAMPLES);
        return 2;
    }
    rig::TaughtData td;
    td.header.format_version = RIG_TD_FORMAT_VERSION;
    td.header.joint_count = static_cast<uint16_t>(start.size());
    td.header.period_ns = static_cast<uint32_t>(std::lround(period * 1e9));
    const auto moving = static_cast<std::size_t>(moving_samples);
    const auto samples = static_cast<std::size_t>(all_samples);
    td.header.sample_count = static_cast<uint32_t>(samples);
    for (std::size_t j = 0; j < start.size(); j++) td.header.accel_limit[j] = accel_limit;
    std::snprintf(td.header.robot_model, sizeof td.header.robot_model, "%.32s", model.c_str());
    std::snprintf(td.header.planner, sizeof td.header.planner, "rig-fixture minimum-jerk");
    for (std::size_t k = 0; k < samples; k++) {
        double s = std::min(1.0, static_cast<double>(k) / static_cast<double>(moving));
        double shape = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
        for (std::size_t j = 0; j < start.size(); j++) {
            bool stepped = j == 0 && step_at >= 0 && k >= static_cast<std::size_t>(step_at);
            td.positions.push_back(start[j] + move[j] * shape + (stepped ? step : 0.0));
        }
    }
    if (with_reserve) {
        // The gentlest stop's need, as rig-plan computes it (host/planner/stop_reserve.cpp).
        std::vector<double> limits(start.size(), accel_limit);
        rig_stop_need need = rig_playback_stop_need(
            td.positions.data(), td.header.sample_count, td.header.joint_count, period,
            limits.data(), RIG_PLAYBACK_GENTLE_STOP);
        td.header.stop_samples = std::max<uint32_t>(need.samples_ahead, 1u);
    }
    std::string error;
    if (!rig::write_taught_data(path, td, error)) {
        std::fprintf(stderr, "rig-fixture: %s\n", error.c_str());
        return 1;
    }
    std::printf("rig-fixture: wrote %s: %zu samples of %zu joints\n", path.c_str(), samples,
                start.size());
    return 0;
}

} // namespace

int main(int argc, char **argv)
{
    return rig::run_tool("rig-fixture", 2, [&] { return fixture_main(argc, argv); });
}
