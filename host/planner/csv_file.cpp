// The samples as CSV, every number with 17 significant digits (round-trips a double).
#include "output.hpp"

#include "number_text.hpp" // host/common

#include <sstream>

namespace rig {

namespace {

std::string num(double v) { return round_trip_text(v); }

} // namespace

std::string csv_text(const Plan &plan) {
    std::ostringstream out;
    out << "t,q1,q2,q3,x,y,z,speed,s\n";
    const SampledTrajectory &x = plan.samples;
    for (std::size_t k = 0; k < x.q.size(); ++k) {
        const double speed = k == 0 ? 0.0 : (x.p[k] - x.p[k - 1]).norm() / x.period;
        out << num(static_cast<double>(k) * x.period);
        for (int j = 0; j < 3; ++j)
            out << ',' << num(x.q[k][j]);
        for (int j = 0; j < 3; ++j)
            out << ',' << num(x.p[k][j]);
        out << ',' << num(speed) << ',' << num(x.s[k]) << '\n';
    }
    return out.str();
}

} // namespace rig
