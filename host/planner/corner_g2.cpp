#include "corner_g2.hpp"

#include "corner.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace rig {

namespace {

constexpr int panels = 256;

// 8-point Gauss-Legendre nodes and weights on [-1, 1].
constexpr std::array<double, 4> gl_node{0.1834346424956498, 0.5255324099163290,
                                        0.7966664774136267, 0.9602898564975363};
constexpr std::array<double, 4> gl_weight{0.3626837833783620, 0.3137066959011645,
                                          0.2223810344533745, 0.1012285362903763};

double unit_angle(double turn, double sigma) {
    return turn * (sigma - std::sin(2.0 * M_PI * sigma) / (2.0 * M_PI));
}

// int_a^b (cos theta, sin theta) dsigma of the unit blend.
std::array<double, 2> integrate(double turn, double a, double b) {
    const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
    double cx = 0, cy = 0;
    for (std::size_t i = 0; i < gl_node.size(); ++i)
        for (const double side : {-1.0, 1.0}) {
            const double th = unit_angle(turn, mid + side * half * gl_node[i]);
            cx += gl_weight[i] * std::cos(th);
            cy += gl_weight[i] * std::sin(th);
        }
    return {half * cx, half * cy};
}

// (X, Y) of the unit blend at sigma, from the nearest tabulated panel start below it.
std::array<double, 2> unit_point(const G2Blend &g, double sigma) {
    const int i = std::clamp(static_cast<int>(sigma * panels), 0, panels - 1);
    const double from = static_cast<double>(i) / panels;
    const auto d = integrate(g.turn, from, sigma);
    return {g.x[static_cast<std::size_t>(i)] + d[0], g.y[static_cast<std::size_t>(i)] + d[1]};
}

// Y(sigma_end) of the unit blend, by the same panels (no table needed).
double unit_y(double turn, double sigma_end) {
    double y = 0;
    const int n = static_cast<int>(std::ceil(sigma_end * panels));
    for (int i = 0; i < n; ++i)
        y += integrate(turn, static_cast<double>(i) / panels,
                       std::min(sigma_end, static_cast<double>(i + 1) / panels))[1];
    return y;
}

const G2Blend &blend(const Corner &k) { return *k.g2; }

} // namespace

double g2_unit_deviation(double turn) { return unit_y(turn, 0.5); }

double g2_unit_tangent_length(double turn) { return unit_y(turn, 1.0) / std::sin(turn); }

Corner make_g2_corner(const Vec3 &a, const Vec3 &b, const Vec3 &c, double length) {
    Corner k = make_corner(a, b, c, 0.0); // directions, angle; no arc
    if (k.collinear || length <= 0.0)
        return k;
    auto g = std::make_shared<G2Blend>();
    g->length = length;
    g->turn = k.turn;
    g->u = k.in_dir;
    g->w = (k.out_dir - k.out_dir.dot(k.in_dir) * k.in_dir).normalized();
    g->x.assign(panels + 1, 0.0);
    g->y.assign(panels + 1, 0.0);
    for (int i = 0; i < panels; ++i) {
        const auto d = integrate(k.turn, static_cast<double>(i) / panels,
                                 static_cast<double>(i + 1) / panels);
        g->x[static_cast<std::size_t>(i) + 1] = g->x[static_cast<std::size_t>(i)] + d[0];
        g->y[static_cast<std::size_t>(i) + 1] = g->y[static_cast<std::size_t>(i)] + d[1];
    }
    k.tangent_length = length * g->y.back() / std::sin(k.turn);
    k.entry = b - k.tangent_length * k.in_dir;
    k.exit = b + k.tangent_length * k.out_dir;
    k.radius = length / (2.0 * k.turn); // the smallest radius of curvature, at the apex
    k.rule_radius = k.radius;
    k.g2 = std::move(g);
    return k;
}

Vec3 g2_point(const Corner &k, double s) {
    const G2Blend &g = blend(k);
    if (s <= 0.0)
        return k.entry;
    if (s >= g.length)
        return k.exit;
    const auto xy = unit_point(g, s / g.length);
    return k.entry + g.length * (xy[0] * g.u + xy[1] * g.w);
}

Vec3 g2_tangent(const Corner &k, double s) {
    const G2Blend &g = blend(k);
    const double th = unit_angle(g.turn, std::clamp(s / g.length, 0.0, 1.0));
    return std::cos(th) * g.u + std::sin(th) * g.w;
}

Vec3 g2_curvature(const Corner &k, double s) {
    const G2Blend &g = blend(k);
    const double sigma = std::clamp(s / g.length, 0.0, 1.0);
    const double th = unit_angle(g.turn, sigma);
    const double kappa = g.turn * 2.0 * std::pow(std::sin(M_PI * sigma), 2) / g.length;
    return kappa * (-std::sin(th) * g.u + std::cos(th) * g.w);
}

double g2_deviation_from_path(const Corner &k) {
    return blend(k).length * g2_unit_deviation(k.turn);
}

double g2_deviation_from_vertex(const Corner &k) {
    // The apex is the blend's nearest point to B (on the bisector, and the blend lies in the
    // triangle entry-B-exit, on the far side of the apex's tangent line from B).
    return (g2_point(k, 0.5 * blend(k).length) - k.vertex).norm();
}

} // namespace rig
