#pragma once
// Command-line checks shared by the host tools (CLI11).

#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>

namespace rig {

// The check behind finite_range and finite_above. An infinite bound is no bound.
inline CLI::Validator finite_number_check(double low, bool low_allowed, double high)
{
    std::ostringstream range;
    if (std::isfinite(low)) range << (low_allowed ? " from " : " above ") << low;
    if (std::isfinite(high)) range << (std::isfinite(low) ? (low_allowed ? " to " : " and at most ")
                                                          : " of at most ")
                                   << high;
    const std::string allowed = range.str();
    return CLI::Validator(
        [low, low_allowed, high, allowed](std::string &text) -> std::string {
            char *end = nullptr;
            const double value = std::strtod(text.c_str(), &end);
            if (text.empty() || *end != '\0' || !std::isfinite(value) || value < low ||
                (!low_allowed && value == low) || value > high) {
                return "must be a finite number" + allowed + ", found " + text;
            }
            return "";
        },
        "FLOAT" + allowed);
}

// A finite number from low to high. CLI::Range lets NaN through (every comparison with NaN
// is false), so a "--settle nan" would reach the tool; CLI::PositiveNumber lets NaN and
// infinity through.
inline CLI::Validator finite_range(double low, double high)
{
    return finite_number_check(low, true, high);
}

// A finite number above low (low itself refused), at most high if high is finite: a
// duration or a limit that must be positive.
inline CLI::Validator finite_above(double low,
                                   double high = std::numeric_limits<double>::infinity())
{
    return finite_number_check(low, false, high);
}

// Any finite number: a position or a displacement.
inline CLI::Validator finite_number()
{
    const double any = std::numeric_limits<double>::infinity();
    return finite_number_check(-any, true, any);
}

// Parses the command line. Nothing if the tool should go on; else the status to exit with:
// 0 after --help, refused_status for a bad command line (CLI11's own codes, 105 and so on,
// would say nothing a caller of the tool can look up), its message printed as CLI11 does.
inline std::optional<int> parse_command_line(CLI::App &app, int argc, char **argv,
                                             int refused_status)
{
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError &e) {
        const int status = app.exit(e);
        return status == 0 ? 0 : refused_status;
    }
    return std::nullopt;
}

} // namespace rig
