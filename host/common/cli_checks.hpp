#pragma once
// Command-line checks shared by the host tools (CLI11).

#include <cmath>
#include <cstdlib>
#include <optional>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>

namespace rig {

// A finite number from low to high. CLI::Range lets NaN through (every comparison with NaN
// is false), so a "--settle nan" would reach the tool.
inline CLI::Validator finite_range(double low, double high)
{
    std::ostringstream range;
    range << low << " to " << high;
    const std::string allowed = range.str();
    return CLI::Validator(
        [low, high, allowed](std::string &text) -> std::string {
            char *end = nullptr;
            const double value = std::strtod(text.c_str(), &end);
            if (text.empty() || *end != '\0' || !std::isfinite(value) || value < low ||
                value > high) {
                return "must be a finite number from " + allowed + ", found " + text;
            }
            return "";
        },
        "FLOAT in " + allowed);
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
