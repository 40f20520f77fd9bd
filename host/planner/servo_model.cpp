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

ServoLoop::ServoLoop(const ServoPoles &poles, double period) : period_(period) {
    const SampledLoop loop = sampled_loop(poles, period);
    phi_ = loop.phi;
    g_u_ = loop.g_u;
    g_w_ = loop.g_w;
}

bool ServoLoop::feed(const Vec3 &r, Vec3 &y) {
    if (!started_) {
        for (int j = 0; j < 3; ++j)
            x_[static_cast<std::size_t>(j)] = Eigen::Vector2d(r[j], 0.0); // at rest on the first
        started_ = true;
        previous_ = r;
        return false;
    }
    for (int j = 0; j < 3; ++j) {
        Eigen::Vector2d &x = x_[static_cast<std::size_t>(j)];
        y[j] = x[0];
        const double u = previous_[j], next = r[j];
        x = phi_ * x + g_u_ * u + g_w_ * ((next - u) / period_);
    }
    previous_ = r;
    return true;
}

std::vector<Vec3> servo_response(const ServoPoles &poles, const std::vector<Vec3> &q,
                                 double period, std::size_t settle_samples) {
    std::vector<Vec3> y;
    if (q.empty())
        return y;
    ServoLoop loop(poles, period);
    const std::size_t n = q.size() + settle_samples;
    y.reserve(n);
    Vec3 out;
    // The reference is q, then held at q.back() (n + 1 points: the last step ends there too).
    for (std::size_t k = 0; k <= n; ++k)
        if (loop.feed(q[std::min(k, q.size() - 1)], out))
            y.push_back(out);
    return y;
}

std::size_t servo_substeps(const Task &task) {
    // Between two samples the tool moves at most v_a t_s; evaluated every 1/1000 of rho of
    // that (at most 64 points a period), the largest deviation is found to within that
    // (it is a kink at a corner's apex, where the nearer objective line changes).
    const double step = task.assigned_velocity * task.sample_period;
    return static_cast<std::size_t>(std::clamp(std::ceil(step / (1e-3 * task.allowance)), 1.0, 64.0));
}

ServoPredictor::ServoPredictor(const Task &task, const PlannedPath &path,
                               const ServoPoles &poles, double period)
    : task_(task), path_(path), m_(servo_substeps(task)),
      h_(period / static_cast<double>(m_)),
      // The realized point lags its sample by about -1/mu1 - 1/mu2: it is looked for on the
      // objective segments beside the samples of ten times that lag before it (and one more
      // segment each way), an upper bound on its distance to the whole objective path.
      back_(static_cast<std::size_t>(
          std::ceil(10.0 * (1.0 / std::fabs(poles.mu1) + 1.0 / std::fabs(poles.mu2)) / period))),
      loop_(poles, h_) {
    out_.poles = poles;
    out_.corner_peak.assign(path.corners.size(), 0.0);
}

void ServoPredictor::feed(const Vec3 &r) {
    Vec3 y;
    if (loop_.feed(r, y))
        evaluate(y);
}

void ServoPredictor::interpolate(const Vec3 &from, const Vec3 &to) {
    // The reference is linear within each period, so the response at m points a period is
    // that of the same loop at period t_s / m fed the interpolated reference: exact too.
    for (std::size_t i = 0; i < m_; ++i)
        feed(from + (to - from) * (static_cast<double>(i) / static_cast<double>(m_)));
}

void ServoPredictor::add(const Sample &sample) {
    if (n_ > 0)
        interpolate(last_q_, sample.q);
    near_.push_back(sample.near_segments);
    last_q_ = sample.q;
    ++n_;
}

void ServoPredictor::evaluate(const Vec3 &y) {
    const std::vector<Vec3> &w = path_.waypoints;
    const int segments = static_cast<int>(w.size()) - 1;
    const int corners = static_cast<int>(path_.corners.size());
    const std::size_t last = static_cast<std::size_t>(n_) - 1;
    const std::size_t now = std::min(f_ / m_, last), then = now > back_ ? now - back_ : 0;
    // Segments of samples before `then` are never looked at again.
    while (first_ < then) {
        near_.pop_front();
        ++first_;
    }
    const std::array<int, 2> &near_then = near_[then - first_], &near_now = near_[now - first_];
    const int lo = std::max(0, near_then[0] - 1);
    const int hi = std::min(segments - 1, std::max(near_now[0], near_now[1]) + 1);
    const Vec3 p = forward(task_.arm, y);
    double d = std::numeric_limits<double>::infinity();
    for (int s = lo; s <= hi; ++s)
        d = std::min(d, segment_distance(w, s, p));
    if (d > out_.peak_deviation) {
        out_.peak_deviation = d;
        out_.peak_time = static_cast<double>(f_) * h_;
        out_.peak_point = p;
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
        out_.corner_peak[static_cast<std::size_t>(nearest)] =
            std::max(out_.corner_peak[static_cast<std::size_t>(nearest)], d);
    ++f_;
}

ServoPrediction ServoPredictor::finish() {
    if (n_ == 0 || path_.waypoints.size() < 2)
        return out_;
    // Through the last sample, and on at it until the loop has settled (the last step ends
    // at it too).
    const std::size_t settle = servo_settle_samples(out_.poles, h_);
    for (std::size_t i = 0; i <= settle + 1; ++i)
        feed(last_q_);
    return out_;
}

ServoPrediction predict_servo(const Task &task, const PlannedPath &path,
                              const SampledTrajectory &samples, const ServoPoles &poles) {
    ServoPredictor predictor(task, path, poles, samples.period);
    for (std::size_t k = 0; k < samples.q.size(); ++k)
        predictor.add(Sample{samples.q[k], samples.p[k], samples.s[k], samples.near_segments[k]});
    return predictor.finish();
}

} // namespace rig
