// rig-td: look inside a taught-data file: its header and a summary, a full validation, or
// the samples as CSV (t,q1,...,qN in seconds and radians). Every command streams the file
// through the firmware's reader in fixed-size chunks, so memory does not grow with the plan.
// info and validate also put every sample through the runtime's own plan check against the
// limits the header claims (rest at both ends; no position range: rig-td knows no device).
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <iostream>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli_checks.hpp"
#include "file_checks.hpp"
#include "number_text.hpp"
#include "sample_problem.hpp"
#include "taught_data_file.hpp"

extern "C" {
#include "rig_sample_check.h"
}

namespace {

// What info prints, gathered sample by sample: per joint first/last/min/max position and the
// peak |second difference| / t_s^2, what the servo sees as acceleration.
struct Summary {
    rig_td_header header{};
    std::vector<double> first, last, lo, hi, peak;
    std::vector<double> previous, before_previous; // q[k-1], q[k-2]
    std::uint32_t seen = 0;

    void start(const rig_td_header &h)
    {
        header = h;
        std::size_t n = h.joint_count;
        first.assign(n, 0.0);
        last = lo = hi = peak = previous = before_previous = first;
    }

    void add(const double *q)
    {
        double t = header.period_ns * 1e-9;
        for (std::size_t j = 0; j < first.size(); j++) {
            if (seen == 0) first[j] = lo[j] = hi[j] = q[j];
            lo[j] = std::min(lo[j], q[j]);
            hi[j] = std::max(hi[j], q[j]);
            last[j] = q[j];
            if (seen >= 2) {
                double a = (q[j] - 2.0 * previous[j] + before_previous[j]) / (t * t);
                peak[j] = std::max(peak[j], std::fabs(a));
            }
            before_previous[j] = previous[j];
            previous[j] = q[j];
        }
        seen++;
    }
};

// The runtime's check of every sample (rig_sample_check.h), streamed: the second difference
// against the header's accel_limit, the plan held at rest before its first sample and after
// its last, no position range. Constant memory; keeps the first problem and checks no further.
struct PlanCheck {
    rig_sample_check check{};
    rig_sample_problem problem{};
    rig_sample_verdict verdict = RIG_SAMPLE_OK;
    std::uint32_t sample_count = 0;

    void start(const rig_td_header &h)
    {
        rig_sample_check_init(&check, h.joint_count, h.period_ns * 1e-9, h.accel_limit, nullptr,
                              nullptr);
        sample_count = h.sample_count;
    }

    void add(const double *q)
    {
        if (verdict == RIG_SAMPLE_OK) verdict = rig_sample_check_push(&check, q, &problem);
    }

    // After the last sample: "" if every sample passed, else the sentence rig-play gives.
    std::string finish()
    {
        if (verdict == RIG_SAMPLE_OK) verdict = rig_sample_check_finish(&check, &problem);
        return verdict == RIG_SAMPLE_OK ? "" : rig::describe_sample_problem(problem, sample_count);
    }
};

void print_info(const std::string &path, const Summary &s, const std::string &problem)
{
    const rig_td_header &h = s.header;
    double t = h.period_ns * 1e-9;
    std::printf("file            %s\n", path.c_str());
    std::printf("format version  %u\n", h.format_version);
    std::printf("robot model     %s\n", h.robot_model);
    std::printf("planner         %s\n", h.planner);
    std::printf("joints          %u\n", h.joint_count);
    std::printf("period          %.6f s (%u ns)\n", t, h.period_ns);
    std::printf("samples         %u (%.3f s)\n", h.sample_count, (h.sample_count - 1) * t);
    if (h.stop_samples == 0) {
        std::printf("stop samples    0 (unknown)\n");
    } else {
        std::printf("stop samples    %u (%.3f s)\n", h.stop_samples, h.stop_samples * t);
    }
    if (h.format_version >= 2) {
        std::printf("block samples   %u (%u blocks, each with its CRC-32)\n", h.block_samples,
                    rig_td_block_count(&h));
    } else {
        std::printf("block samples   0 (version 1: one CRC-32 over the file)\n");
    }
    std::printf("joint  first [rad]     last [rad]      min [rad]       max [rad]       "
                "peak |a| [rad/s^2]  limit [rad/s^2]\n");
    for (std::size_t j = 0; j < h.joint_count; j++) {
        std::printf("q%-5zu %-15.9f %-15.9f %-15.9f %-15.9f %-19.6f %.6f\n", j + 1, s.first[j],
                    s.last[j], s.lo[j], s.hi[j], s.peak[j], h.accel_limit[j]);
    }
    if (problem.empty()) {
        std::printf("plan check      ok: every second difference within the plan's limits, "
                    "at rest at both ends\n");
    } else {
        std::printf("plan check      %s\n", problem.c_str());
    }
}

// Streams the CSV of path into out; false (with error) if the file is not valid.
bool write_csv(const std::string &path, std::ostream &out, std::string &error)
{
    std::uint16_t joints = 0;
    std::uint32_t period_ns = 0;
    char number[32];
    bool ok = rig::scan_taught_data(
        path,
        [&](const rig_td_header &h) {
            joints = h.joint_count;
            period_ns = h.period_ns;
            out << "t";
            for (std::size_t j = 0; j < joints; j++) out << ",q" << j + 1;
            out << "\n";
        },
        [&](std::uint32_t k, const double *q) {
            std::snprintf(number, sizeof number, "%.9f", k * period_ns * 1e-9);
            out << number;
            for (std::size_t j = 0; j < joints; j++) out << ',' << rig::round_trip_text(q[j]);
            out << "\n";
        },
        error);
    if (ok && !out.flush()) {
        error = "cannot write the CSV: " + std::string(errno ? std::strerror(errno) : "write error");
        return false;
    }
    return ok;
}

} // namespace

static int td_main(int argc, char **argv)
{
    CLI::App app{"Inspect, validate or export a rig taught-data file"};
    app.require_subcommand(1);
    std::string path, output;
    auto *info = app.add_subcommand("info", "print the header and a summary");
    info->add_option("file", path, "taught-data file")->required();
    auto *validate = app.add_subcommand(
        "validate", "check every byte and every sample against the plan's limits; exit 0 if "
                    "valid");
    validate->add_option("file", path, "taught-data file")->required();
    auto *csv = app.add_subcommand("csv", "export t,q1..qN (s, rad) as CSV");
    csv->add_option("file", path, "taught-data file")->required();
    csv->add_option("-o,--output", output,
                    "CSV file, written whole or not at all (default: standard output)");
    if (auto status = rig::parse_command_line(app, argc, argv, 1)) return *status;

    std::string error;
    if (*validate || *info) {
        Summary summary;
        PlanCheck plan_check;
        bool ok = rig::scan_taught_data(
            path,
            [&](const rig_td_header &h) {
                summary.start(h);
                plan_check.start(h);
            },
            [&](std::uint32_t, const double *q) {
                if (*info) summary.add(q);
                plan_check.add(q);
            },
            error);
        // A damaged file is reported as such, whatever its samples did before the damage.
        if (!ok) {
            std::fprintf(stderr, "rig-td: %s\n", error.c_str());
            return 1;
        }
        std::string problem = plan_check.finish();
        const rig_td_header &h = summary.header;
        if (*info) {
            // info shows the plan whatever the check says; validate is the one that refuses.
            print_info(path, summary, problem);
            return 0;
        }
        if (!problem.empty()) {
            std::fprintf(stderr, "rig-td: %s: %s\n", path.c_str(), problem.c_str());
            return 1;
        }
        if (h.format_version >= 2) {
            std::printf("%s: valid: %u samples of %u joints at %u ns, CRC-32 matches "
                        "(%u block CRCs and the file's); every second difference within the "
                        "plan's limits, at rest at both ends\n",
                        path.c_str(), h.sample_count, h.joint_count, h.period_ns,
                        rig_td_block_count(&h));
        } else {
            std::printf("%s: valid: %u samples of %u joints at %u ns, CRC-32 matches; every "
                        "second difference within the plan's limits, at rest at both ends\n",
                        path.c_str(), h.sample_count, h.joint_count, h.period_ns);
        }
        return 0;
    }
    if (output.empty()) {
        // Nothing goes out until the whole file has been checked once; the second pass checks
        // it again as it writes (a file changed in between fails there, with exit status 1).
        if (!rig::scan_taught_data(path, nullptr, nullptr, error) ||
            !write_csv(path, std::cout, error)) {
            std::fflush(stdout);
            std::fprintf(stderr, "rig-td: %s\n", error.c_str());
            return 1;
        }
        return 0;
    }
    // The output is written beside its target and renamed into place: never onto the input.
    if (rig::same_file(output, path)) {
        std::fprintf(stderr, "rig-td: refusing to write %s: it is the input file %s\n",
                     output.c_str(), path.c_str());
        return 1;
    }
    if (rig::same_file(output + ".partial", path)) {
        std::fprintf(stderr, "rig-td: refusing to write %s: its temporary %s.partial is the "
                             "input file %s\n",
                     output.c_str(), output.c_str(), path.c_str());
        return 1;
    }
    if (!rig::write_file_atomically(
            output, [&](std::ostream &out) { return write_csv(path, out, error); }, error)) {
        std::fprintf(stderr, "rig-td: %s\n", error.c_str());
        return 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    return rig::run_tool("rig-td", 1, [&] { return td_main(argc, argv); });
}
