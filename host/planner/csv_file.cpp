// The samples as CSV, every number in the shortest text that reads back as the same double.
#include "output.hpp"

#include "number_text.hpp" // host/common

#include <ostream>
#include <sstream>

namespace rig {

bool write_csv(const Plan &plan, std::ostream &out) {
    out << "t,q1,q2,q3,x,y,z,speed,s\n";
    // The samples made again one at a time (checked against those measured), each line into
    // a fixed buffer: neither the samples nor the text of the whole file is ever held.
    PlanSamples samples(plan);
    const double period = plan.task.sample_period;
    char line[9 * (round_trip_max + 1) + 1];
    Vec3 previous{0, 0, 0};
    for (std::size_t k = 0; k < plan.sample_count && out; ++k) {
        const Sample &x = samples.next();
        const double speed = k == 0 ? 0.0 : (x.p - previous).norm() / period;
        previous = x.p;
        const double fields[9] = {static_cast<double>(k) * period,
                                  x.q[0], x.q[1], x.q[2],
                                  x.p[0], x.p[1], x.p[2], speed, x.s};
        char *at = line;
        for (int i = 0; i < 9; ++i) {
            at = round_trip_chars(at, fields[i]);
            *at++ = i < 8 ? ',' : '\n';
        }
        out.write(line, at - line);
    }
    // A stream that failed part-way says so itself; a different sample fails the file.
    return static_cast<bool>(out) && samples.check().ok();
}

std::string csv_text(const Plan &plan) {
    std::ostringstream out;
    write_csv(plan, out);
    return out.str();
}

} // namespace rig
