#include "sample_problem.hpp"

#include <sstream>

namespace rig {

std::string describe_sample_problem(const rig_sample_problem &p, std::uint32_t sample_count)
{
    std::ostringstream out;
    out.precision(9);
    out << "sample " << p.sample << ", joint " << p.joint + 1 << ": "
        << rig_sample_verdict_name(p.verdict);
    switch (p.verdict) {
    case RIG_SAMPLE_ACCEL:
        out << ": " << p.value << " rad/s^2 against the plan's limit " << p.limit << " rad/s^2";
        if (p.sample >= sample_count) out << " (the plan does not end at rest)";
        else if (p.sample < 2) out << " (the plan does not start at rest)";
        break;
    case RIG_SAMPLE_OUT_OF_RANGE:
        out << ": " << p.value << " rad, the device's range ends at " << p.limit << " rad";
        break;
    default:
        break;
    }
    return out.str();
}

} // namespace rig
