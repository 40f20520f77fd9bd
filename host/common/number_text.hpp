#pragma once
// Numbers as text, for the files that programs read back (CSV, JSON).

#include <charconv>
#include <string>
#include <system_error>

namespace rig {

// The shortest text that reads back as exactly this double (std::to_chars), so second
// differences taken from a CSV see what was computed (6 digits would add about 2 rad/s^2 of
// noise at 1 ms). Several times cheaper than printf("%.17g"), which was most of rig-plan's
// time on long paths. Writes at most round_trip_max chars at `out`, returns the end.
constexpr int round_trip_max = 32;
inline char *round_trip_chars(char *out, double value)
{
    const std::to_chars_result r = std::to_chars(out, out + round_trip_max, value);
    return r.ec == std::errc() ? r.ptr : out; // 32 chars always suffice for a double
}

inline std::string round_trip_text(double value)
{
    char text[round_trip_max];
    return std::string(text, round_trip_chars(text, value));
}

} // namespace rig
