#include "servo_model.hpp"

#include <unsupported/Eigen/MatrixFunctions>

#include <algorithm>
#include <cmath>
#include <limits>

namespace rig {

namespace {

// One period of y'' = (mu1 + mu2) y' - mu1 mu2 y + mu1 mu2 u with u linear over the period:
// the augmented state [y, y', u, du/dt] has a constant matrix, so its exponential is the
// exact step  [y, y']+ = Phi [y, y'] + g_u u_k + g_w (u_k+1 - u_k) / t_s.
struct SampledLoop {
    Eigen::Matrix2d phi;
    Eigen::Vector2d g_u, g_w;
};

SampledLoop sampled_loop(const ServoPoles &poles, double period) {
    const double a = poles.mu1 + poles.mu2, b = poles.mu1 * poles.mu2;
    Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
    m(0, 1) = 1.0;
    m(1, 0) = -b;
    m(1, 1) = a;
    m(1, 2) = b;
    m(2, 3) = 1.0;
    const Eigen::Matrix4d e = (m * period).exp();
    SampledLoop loop;
    loop.phi = e.block<2, 2>(0, 0);
    loop.g_u = e.block<2, 1>(0, 2);
    loop.g_w = e.block<2, 1>(0, 3);
    return loop;
}

double segment_distance(const std::vector<Vec3> &w, int segment, const Vec3 &p) {
    const Vec3 &a = w[static_cast<std::size_t>(segment)];
    const Vec3 ab = w[static_cast<std::size_t>(segment) + 1] - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    return (a + t * ab - p).norm();
}

} // namespace

std::size_t servo_settle_samples(const ServoPoles &poles, double period) {
    const double slowest = std::min(std::fabs(poles.mu1), std::fabs(poles.mu2));
    return static_cast<std::size_t>(std::ceil(10.0 / slowest / period));
}

std::vector<Vec3> servo_response(const ServoPoles &poles, const std::vector<Vec3> &q,
                                 double period, std::size_t settle_samples) {
    std::vector<Vec3> y;
    if (q.empty())
        return y;
    const SampledLoop loop = sampled_loop(poles, period);
    const std::size_t n = q.size() + settle_samples;
    y.resize(n);
    const auto reference = [&](std::size_t k) { return q[std::min(k, q.size() - 1)]; };
    for (int j = 0; j < 3; ++j) {
        Eigen::Vector2d x(q.front()[j], 0.0); // at rest on the first sample
        for (std::size_t k = 0; k < n; ++k) {
            y[k][j] = x[0];
            const double u = reference(k)[j], next = reference(k + 1)[j];
            x = loop.phi * x + loop.g_u * u + loop.g_w * ((next - u) / period);
        }
    }
    return y;
}

std::size_t servo_substeps(const Task &task) {
    // Between two samples the tool moves at most v_a t_s; evaluated every 1/1000 of rho of
    // that (at most 64 points a period), the largest deviation is found to within that
    // (it is a kink at a corner's apex, where the nearer objective line changes).
    const double step = task.assigned_velocity * task.sample_period;
    return static_cast<std::size_t>(std::clamp(std::ceil(step / (1e-3 * task.allowance)), 1.0, 64.0));
}

ServoPrediction predict_servo(const Task &task, const PlannedPath &path,
                              const SampledTrajectory &samples, const ServoPoles &poles) {
    ServoPrediction out;
    out.poles = poles;
    const std::vector<Vec3> &w = path.waypoints;
    const int segments = static_cast<int>(w.size()) - 1;
    const int corners = static_cast<int>(path.corners.size());
    out.corner_peak.assign(path.corners.size(), 0.0);
    const std::size_t n = samples.q.size();
    if (n == 0 || segments < 1)
        return out;
    // The reference is linear within each period, so the response at m points a period is
    // that of the same loop at period t_s / m fed the interpolated reference: exact too.
    const std::size_t m = servo_substeps(task);
    const double h = samples.period / static_cast<double>(m);
    std::vector<Vec3> fine;
    fine.reserve((n - 1) * m + 1);
    for (std::size_t k = 0; k + 1 < n; ++k)
        for (std::size_t i = 0; i < m; ++i)
            fine.push_back(samples.q[k] + (samples.q[k + 1] - samples.q[k]) *
                                              (static_cast<double>(i) / static_cast<double>(m)));
    fine.push_back(samples.q.back());
    const std::vector<Vec3> y = servo_response(poles, fine, h, servo_settle_samples(poles, h));
    // The realized point lags its sample by about -1/mu1 - 1/mu2: it is looked for on the
    // objective segments beside the samples of ten times that lag before it (and one more
    // segment each way), an upper bound on its distance to the whole objective path.
    const double lag = 1.0 / std::fabs(poles.mu1) + 1.0 / std::fabs(poles.mu2);
    const std::size_t back = static_cast<std::size_t>(std::ceil(10.0 * lag / samples.period));
    for (std::size_t f = 0; f < y.size(); ++f) {
        const std::size_t now = std::min(f / m, n - 1), then = now > back ? now - back : 0;
        const int lo = std::max(0, samples.near_segments[then][0] - 1);
        const int hi = std::min(segments - 1, std::max(samples.near_segments[now][0],
                                                       samples.near_segments[now][1]) + 1);
        const Vec3 p = forward(task.arm, y[f]);
        double d = std::numeric_limits<double>::infinity();
        for (int s = lo; s <= hi; ++s)
            d = std::min(d, segment_distance(w, s, p));
        if (d > out.peak_deviation) {
            out.peak_deviation = d;
            out.peak_time = static_cast<double>(f) * h;
            out.peak_point = p;
        }
        // Corner c sits at waypoint c + 1, between segments c and c + 1.
        int nearest = -1;
        double nearest_distance = std::numeric_limits<double>::infinity();
        for (int c = std::max(0, lo - 1); c <= std::min(corners - 1, hi); ++c) {
            const double r = (p - w[static_cast<std::size_t>(c) + 1]).norm();
            if (r < nearest_distance) {
                nearest_distance = r;
                nearest = c;
            }
        }
        if (nearest >= 0)
            out.corner_peak[static_cast<std::size_t>(nearest)] =
                std::max(out.corner_peak[static_cast<std::size_t>(nearest)], d);
    }
    return out;
}

} // namespace rig
