#include "sampling.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

extern "C" {
#include "rig_taught_data.h" // RIG_TD_MAX_SAMPLES
}

namespace rig {

namespace {

struct Sampler {
    const ArmGeometry &arm;
    const PlannedPath &path;
    SampledTrajectory &out;
    std::vector<double> offset; // path parameter at each piece's start

    Expected<bool> add(int piece_index, double s_local) {
        const Piece &piece = path.pieces[static_cast<std::size_t>(piece_index)];
        const Vec3 p = piece_point(path, piece, s_local);
        const IkResult ik = inverse(arm, p);
        if (ik.status != IkStatus::ok)
            return Error{"sampling", "a sample left the workspace: " + ik.why};
        const Vec3 q = out.q.empty() ? ik.q : unwrap_near(ik.q, out.q.back());
        out.q.push_back(q);
        out.p.push_back(forward(arm, q));
        out.s.push_back(offset[static_cast<std::size_t>(piece_index)] +
                        std::clamp(s_local, 0.0, piece.length));
        // Line i lies on segment i; the arc of corner i lies between segments i and i + 1.
        out.near_segments.push_back({piece.index, piece.is_arc ? piece.index + 1 : -1});
        return true;
    }
};

} // namespace

double sample_count(double duration, double period) {
    // k = 0 .. ceil(duration / t_s).
    return std::ceil(duration / period) + 1.0;
}

Expected<bool> check_sample_count(double duration, double period, std::uint64_t max_samples) {
    const double n = sample_count(duration, period);
    const bool over_format = !(n <= static_cast<double>(RIG_TD_MAX_SAMPLES));
    const bool over_option = max_samples > 0 && !(n <= static_cast<double>(max_samples));
    if (!over_format && !over_option)
        return true;
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "the plan would need %.6g samples (duration %.6g s at t_s = %.6g s), more than "
                  "%s %llu: nothing was sampled or written; raise motion.assigned_velocity or "
                  "motion.sample_period%s",
                  n, duration, period,
                  over_option ? "--max-samples" : "the taught-data format's cap of",
                  static_cast<unsigned long long>(over_option ? max_samples : RIG_TD_MAX_SAMPLES),
                  over_option ? ", or --max-samples" : "");
    return Error{"sampling", buf};
}

Expected<SampledTrajectory> sample_time_law(const ArmGeometry &arm, const PlannedPath &path,
                                            const TimeLaw &law, double period,
                                            std::uint64_t max_samples) {
    if (auto fits = check_sample_count(law.duration, period, max_samples); !fits)
        return fits.error();
    SampledTrajectory out;
    out.period = period;
    Sampler sampler{arm, path, out, {}};
    double total = 0;
    for (const Piece &piece : path.pieces) {
        sampler.offset.push_back(total);
        total += piece.length;
    }
    const int last_piece = static_cast<int>(path.pieces.size()) - 1;
    const double end_s = path.pieces.back().length;
    const auto steps = static_cast<long>(std::ceil(law.duration / period));

    // No sample is repeated at either end: the runtime holds the plan at its first sample
    // before it and at its last after it (rig_sample_check.h), and measure() checks the
    // differences across both holds, so k = 0 is the start at rest and the first k t_s >= T
    // the end at rest.
    std::size_t span = 0;
    for (long k = 0; k <= steps; ++k) {
        const double t = static_cast<double>(k) * period;
        if (t >= law.duration || law.spans.empty()) {
            if (auto r = sampler.add(last_piece, end_s); !r) // exactly the end point
                return r.error();
            continue;
        }
        while (span + 1 < law.spans.size() &&
               t >= law.spans[span].t0 + law.spans[span].duration)
            ++span;
        const Span &sp = law.spans[span];
        const double tau = std::clamp(t - sp.t0, 0.0, sp.duration);
        const double s = sp.s0 + sp.v0 * tau + 0.5 * sp.a * tau * tau + sp.j * tau * tau * tau / 6.0;
        if (auto r = sampler.add(sp.piece, s); !r)
            return r.error();
    }
    return out;
}

} // namespace rig
