// rig-td: look inside a taught-data file: its header and a summary, a full validation, or
// the samples as CSV (t,q1,...,qN in seconds and radians).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>

#include <CLI/CLI.hpp>

#include "number_text.hpp"
#include "taught_data_file.hpp"

namespace {

// Peak |second difference| / t_s^2 per joint: what the servo sees as acceleration.
std::vector<double> peak_accelerations(const rig::TaughtData &td)
{
    std::vector<double> peak(td.joints(), 0.0);
    double t = td.header.period_ns * 1e-9;
    for (std::size_t k = 1; k + 1 < td.samples(); k++) {
        for (std::size_t j = 0; j < td.joints(); j++) {
            double a = (td.at(k + 1, j) - 2.0 * td.at(k, j) + td.at(k - 1, j)) / (t * t);
            peak[j] = std::max(peak[j], std::fabs(a));
        }
    }
    return peak;
}

void print_info(const std::string &path, const rig::TaughtData &td)
{
    const rig_td_header &h = td.header;
    double t = h.period_ns * 1e-9;
    std::printf("file            %s\n", path.c_str());
    std::printf("format version  %u\n", h.format_version);
    std::printf("robot model     %s\n", h.robot_model);
    std::printf("planner         %s\n", h.planner);
    std::printf("joints          %u\n", h.joint_count);
    std::printf("period          %.6f s (%u ns)\n", t, h.period_ns);
    std::printf("samples         %u (%.3f s)\n", h.sample_count, (h.sample_count - 1) * t);
    std::vector<double> peak = peak_accelerations(td);
    std::printf("joint  first [rad]     last [rad]      min [rad]       max [rad]       "
                "peak |a| [rad/s^2]  limit [rad/s^2]\n");
    for (std::size_t j = 0; j < td.joints(); j++) {
        double lo = td.at(0, j), hi = lo;
        for (std::size_t k = 0; k < td.samples(); k++) {
            lo = std::min(lo, td.at(k, j));
            hi = std::max(hi, td.at(k, j));
        }
        std::printf("q%-5zu %-15.9f %-15.9f %-15.9f %-15.9f %-19.6f %.6f\n", j + 1, td.at(0, j),
                    td.at(td.samples() - 1, j), lo, hi, peak[j], h.accel_limit[j]);
    }
}

bool write_csv(const rig::TaughtData &td, std::ostream &out)
{
    out << "t";
    for (std::size_t j = 0; j < td.joints(); j++) out << ",q" << j + 1;
    out << "\n";
    char number[32];
    for (std::size_t k = 0; k < td.samples(); k++) {
        std::snprintf(number, sizeof number, "%.9f", k * td.header.period_ns * 1e-9);
        out << number;
        for (std::size_t j = 0; j < td.joints(); j++) {
            out << ',' << rig::round_trip_text(td.at(k, j));
        }
        out << "\n";
    }
    return static_cast<bool>(out);
}

} // namespace

int main(int argc, char **argv)
{
    CLI::App app{"Inspect, validate or export a rig taught-data file"};
    app.require_subcommand(1);
    std::string path, output;
    auto *info = app.add_subcommand("info", "print the header and a summary");
    info->add_option("file", path, "taught-data file")->required();
    auto *validate = app.add_subcommand("validate", "check every byte; exit 0 if valid");
    validate->add_option("file", path, "taught-data file")->required();
    auto *csv = app.add_subcommand("csv", "export t,q1..qN (s, rad) as CSV");
    csv->add_option("file", path, "taught-data file")->required();
    csv->add_option("-o,--output", output, "CSV file (default: standard output)");
    CLI11_PARSE(app, argc, argv);

    rig::TaughtData td;
    std::string error;
    if (!rig::read_taught_data(path, td, error)) {
        std::fprintf(stderr, "rig-td: %s\n", error.c_str());
        return 1;
    }
    if (*validate) {
        std::printf("%s: valid: %u samples of %u joints at %u ns, CRC-32 matches\n",
                    path.c_str(), td.header.sample_count, td.header.joint_count,
                    td.header.period_ns);
    } else if (*info) {
        print_info(path, td);
    } else if (output.empty()) {
        return write_csv(td, std::cout) ? 0 : 1;
    } else {
        std::ofstream file(output);
        if (!file || !write_csv(td, file)) {
            std::fprintf(stderr, "rig-td: %s: cannot write\n", output.c_str());
            return 1;
        }
    }
    return 0;
}
