#include "sampling.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

extern "C" {
#include "rig_taught_data.h" // RIG_TD_MAX_SAMPLES
}

namespace rig {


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

SampleGenerator::SampleGenerator(const ArmGeometry &arm, const PlannedPath &path,
                                 const TimeLaw &law, double period)
    : arm_(arm), path_(path), law_(law), period_(period) {
    double total = 0;
    for (const Piece &piece : path.pieces) {
        offset_.push_back(total);
        total += piece.length;
    }
    steps_ = static_cast<long>(std::ceil(law.duration / period));
}

Expected<bool> SampleGenerator::next(Sample &out) {
    // No sample is repeated at either end: the runtime holds the plan at its first sample
    // before it and at its last after it (rig_sample_check.h), and measure() checks the
    // differences across both holds, so k = 0 is the start at rest and the first k t_s >= T
    // the end at rest.
    const double t = static_cast<double>(k_) * period_;
    int piece_index = static_cast<int>(path_.pieces.size()) - 1;
    double s_local = path_.pieces.back().length; // exactly the end point
    if (!(t >= law_.duration || law_.spans.empty())) {
        while (span_ + 1 < law_.spans.size() &&
               t >= law_.spans[span_].t0 + law_.spans[span_].duration)
            ++span_;
        const Span &sp = law_.spans[span_];
        const double tau = std::clamp(t - sp.t0, 0.0, sp.duration);
        piece_index = sp.piece;
        s_local = sp.s0 + sp.v0 * tau + 0.5 * sp.a * tau * tau + sp.j * tau * tau * tau / 6.0;
    }
    const Piece &piece = path_.pieces[static_cast<std::size_t>(piece_index)];
    const IkResult ik = inverse(arm_, piece_point(path_, piece, s_local));
    if (ik.status != IkStatus::ok)
        return Error{"sampling", "a sample left the workspace: " + ik.why};
    out.q = k_ == 0 ? ik.q : unwrap_near(ik.q, previous_q_);
    out.p = forward(arm_, out.q);
    out.s = offset_[static_cast<std::size_t>(piece_index)] + std::clamp(s_local, 0.0, piece.length);
    // Line i lies on segment i; the arc of corner i lies between segments i and i + 1.
    out.near_segments = {piece.index, piece.is_arc ? piece.index + 1 : -1};
    previous_q_ = out.q;
    ++k_;
    return true;
}

void SampleDigest::add(const Sample &sample) {
    const double fields[7] = {sample.q[0], sample.q[1], sample.q[2], sample.p[0],
                              sample.p[1], sample.p[2], sample.s};
    unsigned char bytes[sizeof fields];
    std::memcpy(bytes, fields, sizeof fields);
    for (const unsigned char b : bytes)
        value = (value ^ b) * 1099511628211ull;
}

Expected<SampledTrajectory> sample_time_law(const ArmGeometry &arm, const PlannedPath &path,
                                            const TimeLaw &law, double period,
                                            std::uint64_t max_samples) {
    if (auto fits = check_sample_count(law.duration, period, max_samples); !fits)
        return fits.error();
    SampledTrajectory out;
    out.period = period;
    SampleGenerator samples(arm, path, law, period);
    Sample x;
    for (std::size_t k = 0; k < samples.count(); ++k) {
        if (auto r = samples.next(x); !r)
            return r.error();
        out.q.push_back(x.q);
        out.p.push_back(x.p);
        out.s.push_back(x.s);
        out.near_segments.push_back(x.near_segments);
    }
    return out;
}

} // namespace rig
