#pragma once
// Numbers as text, for the files that programs read back (CSV, JSON).

#include <cstdio>
#include <string>

namespace rig {

// 17 significant digits round-trip a double exactly, so second differences taken from a CSV
// see what was computed (6 digits would add about 2 rad/s^2 of noise at 1 ms).
inline std::string round_trip_text(double value)
{
    char text[32];
    std::snprintf(text, sizeof text, "%.17g", value);
    return text;
}

} // namespace rig
