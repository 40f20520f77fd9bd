// The samples as CSV, every number in the shortest text that reads back as the same double.
#include "output.hpp"

#include "number_text.hpp" // host/common

#include <ostream>
#include <sstream>

namespace rig {

bool write_csv(const Plan &plan, std::ostream &out) {
    out << "t,q1,q2,q3,x,y,z,speed,s\n";
    const SampledTrajectory &x = plan.samples;
    // One line at a time into a fixed buffer: no text of the whole file is ever held.
    char line[9 * (round_trip_max + 1) + 1];
    for (std::size_t k = 0; k < x.q.size() && out; ++k) {
        const double speed = k == 0 ? 0.0 : (x.p[k] - x.p[k - 1]).norm() / x.period;
        const double fields[9] = {static_cast<double>(k) * x.period,
                                  x.q[k][0], x.q[k][1], x.q[k][2],
                                  x.p[k][0], x.p[k][1], x.p[k][2], speed, x.s[k]};
        char *at = line;
        for (int i = 0; i < 9; ++i) {
            at = round_trip_chars(at, fields[i]);
            *at++ = i < 8 ? ',' : '\n';
        }
        out.write(line, at - line);
    }
    return static_cast<bool>(out);
}

std::string csv_text(const Plan &plan) {
    std::ostringstream out;
    write_csv(plan, out);
    return out.str();
}

} // namespace rig
