// SPDX-License-Identifier: BSD-3-Clause
#include "reference/reference_renderer.h"

#include "data/error.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace slabcast {
namespace {

__extension__ typedef __int128 Int128;

constexpr int kSubpixelBits = 16;
constexpr std::int64_t kSubpixels = std::int64_t{1} << kSubpixelBits;
constexpr double kMaxScreen = 1073741824.0; // 2^30 pixels
constexpr double kTauStep = 0.5;            // optical depth per quadrature sub-piece
constexpr double kTauStop = 60.0;           // exp(-60) ~ 1e-26: nothing behind counts
constexpr double kLogRatio = 2.0;           // largest value ratio per quadrature sub-piece, log scales

// 8-point Gauss-Legendre on [-1, 1].
constexpr double kNodes[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290, -0.1834346424956498,
                              0.1834346424956498,  0.5255324099163290,  0.7966664774136267,  0.9602898564975363};
constexpr double kWeights[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873, 0.3626837833783620,
                                0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};

std::int64_t floorDiv(std::int64_t a, std::int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }
std::int64_t ceilDiv(std::int64_t a, std::int64_t b) { return -floorDiv(-a, b); }

struct Accumulator {
    glm::dvec3 rgb{0.0};
    double tau = 0.0;
    bool done = false;
};

// The transfer function as pieces that are linear in the value (linear scale) or in log(value).
class Classifier {
  public:
    explicit Classifier(const TransferFunction& tf) : m_tf(tf) {
        tf.validate();
        m_log = tf.scale == ScalarScale::Log;
        m_constant = !(tf.rangeMax > tf.rangeMin);
        if (m_constant) return;
        std::vector<double> ts{0.0, 1.0};
        for (const auto& c : tf.colors) ts.push_back(c.t);
        for (const auto& o : tf.opacities) ts.push_back(o.t);
        std::sort(ts.begin(), ts.end());
        ts.erase(std::unique(ts.begin(), ts.end()), ts.end());
        for (double t : ts) {
            if (t <= 0.0) m_breaks.push_back(tf.rangeMin);
            else if (t >= 1.0) m_breaks.push_back(tf.rangeMax);
            else if (m_log) m_breaks.push_back(tf.rangeMin * std::pow(tf.rangeMax / tf.rangeMin, t));
            else m_breaks.push_back(tf.rangeMin + t * (tf.rangeMax - tf.rangeMin));
        }
    }

    // Front to back: integrates values v0 -> v1 (linear) over `length` into acc.
    void integrate(double v0, double v1, double length, Accumulator& acc) const {
        if (!(length > 0.0) || acc.done) return;
        std::array<double, 64> xsSmall{};
        std::vector<double> xsLarge;
        double* xs = xsSmall.data();
        std::size_t n = 0;
        if (m_breaks.size() + 2 > xsSmall.size()) {
            xsLarge.resize(m_breaks.size() + 2);
            xs = xsLarge.data();
        }
        xs[n++] = 0.0;
        if (v1 != v0 && !m_constant)
            for (double b : m_breaks) {
                const double x = (b - v0) / (v1 - v0) * length;
                if (x > 0.0 && x < length) xs[n++] = x;
            }
        std::sort(xs + 1, xs + n);
        xs[n++] = length;
        for (std::size_t i = 0; i + 1 < n && !acc.done; ++i) {
            const double xa = xs[i], xb = xs[i + 1];
            if (!(xb > xa)) continue;
            const double va = i == 0 ? v0 : v0 + (v1 - v0) * (xa / length);
            const double vb = i + 2 == n ? v1 : v0 + (v1 - v0) * (xb / length);
            if (m_log)
                logPiece(va, vb, xb - xa, acc);
            else
                linearPiece(m_tf.normalize(va), m_tf.normalize(vb), xb - xa, acc);
        }
    }

  private:
    // A piece between two breaks of a log scale: the value v is linear in distance, t = log(v / min) / log(max
    // / min), and c and sigma are linear in t, so with lambda(x) = log(v(x) / v(0)) both are linear in lambda.
    // sigma = s0 + beta lambda integrates in closed form (tau(x) = s0 x + beta x M(u), u = v(x) / v(0) - 1,
    // M(u) = (1 + u) log(1 + u) / u - 1), and the colour integral uses 8-point Gauss-Legendre on sub-pieces
    // over which v changes by a factor of at most kLogRatio (the integrand's nearest singularity, v = 0, is
    // then 3 half-widths away: relative error ~ 5.8^-16, below 1e-12) and tau grows by at most kTauStep.
    // Earlier versions halved the piece until t was linear in distance to 1e-7: hundreds of pieces per
    // interval, and an error of up to 6e-8 (see README.md).
    void logPiece(double va, double vb, double h, Accumulator& acc) const {
        const double ta = m_tf.normalize(va), tb = m_tf.normalize(vb);
        const double span = std::log(vb / va); // both ends inside the range, so positive values
        if (ta == tb || !(std::abs(span) > 0.0) || !std::isfinite(span)) {
            linearPiece(ta, tb, h, acc); // clamped (constant) or a single value
            return;
        }
        glm::dvec3 ca, cb;
        double sa, sb;
        classify(ta, tb, ca, cb, sa, sb);
        if (!(sa > 0.0) && !(sb > 0.0)) return;
        const double beta = (sb - sa) / span;
        const glm::dvec3 gamma = (cb - ca) / span;
        const double dv = (vb - va) / h; // value per unit distance
        // Sub-pieces: geometric in v (kLogRatio), then uniform in distance for the optical depth.
        const std::int64_t geometric =
            std::max<std::int64_t>(1, std::int64_t(std::ceil(std::abs(span) / std::log(kLogRatio))));
        double x0 = 0.0, v0 = va;
        for (std::int64_t g = 1; g <= geometric && !acc.done; ++g) {
            const double v1 = g == geometric ? vb : va * std::exp(span * double(g) / double(geometric));
            const double x1 = g == geometric ? h : (v1 - va) / dv;
            const double l0 = std::log(v0 / va), l1 = std::log(v1 / va);
            const double sigmaMax = std::max(sa + beta * l0, sa + beta * l1);
            const double steps = std::ceil(sigmaMax * (x1 - x0) / kTauStep);
            const std::int64_t m = std::max<std::int64_t>(1, std::int64_t(std::min(steps, 1e15)));
            for (std::int64_t j = 0; j < m && !acc.done; ++j) {
                const double xs = x0 + (x1 - x0) * (double(j) / double(m));
                const double xe = j + 1 == m ? x1 : x0 + (x1 - x0) * (double(j + 1) / double(m));
                const double vs = j == 0 ? v0 : va + dv * xs;
                logSubPiece(vs, dv, xe - xs, sa + beta * std::log(vs / va), beta,
                            ca + gamma * std::log(vs / va), gamma, acc);
            }
            x0 = x1;
            v0 = v1;
        }
    }

    // M(u) = (1 + u) log(1 + u) / u - 1, the mean of log(1 + u') over u' in [0, u] (series near 0).
    static double meanLog1p(double u) {
        if (std::abs(u) < 1e-3) return u * (0.5 + u * (-1.0 / 6.0 + u * (1.0 / 12.0 - u / 20.0)));
        return ((1.0 + u) * std::log1p(u) - u) / u;
    }

    // Over [0, w]: v = vs + dv x, sigma = s0 + beta log(v / vs), c = c0 + gamma log(v / vs).
    void logSubPiece(double vs, double dv, double w, double s0, double beta, const glm::dvec3& c0,
                     const glm::dvec3& gamma, Accumulator& acc) const {
        if (!(w > 0.0)) return;
        const double q = dv / vs; // v / vs = 1 + q x
        glm::dvec3 sum(0.0);
        for (int k = 0; k < 8; ++k) {
            const double x = w * 0.5 * (1.0 + kNodes[k]);
            const double lambda = std::log1p(q * x);
            const double sigma = std::max(0.0, s0 + beta * lambda);
            const double tau = s0 * x + beta * x * meanLog1p(q * x);
            sum += kWeights[k] * sigma * std::exp(-tau) * (c0 + gamma * lambda);
        }
        acc.rgb += std::exp(-acc.tau) * 0.5 * w * sum;
        acc.tau += s0 * w + beta * w * meanLog1p(q * w);
        if (acc.tau > kTauStop) acc.done = true;
    }

    // Linear interpolation on the control-point segment that holds tMid, evaluated at t.
    template <typename Points, typename Get>
    static auto segment(const Points& points, double tMid, double t, Get get) {
        const auto it = std::upper_bound(points.begin(), points.end(), tMid,
                                         [](double v, const auto& p) { return v < p.t; });
        if (it == points.begin()) return get(points.front());
        if (it == points.end()) return get(points.back());
        const auto& p0 = *(it - 1);
        const auto& p1 = *it;
        const double f = std::clamp((t - p0.t) / (p1.t - p0.t), 0.0, 1.0);
        return get(p0) + (get(p1) - get(p0)) * f;
    }

    void classify(double ta, double tb, glm::dvec3& ca, glm::dvec3& cb, double& sa, double& sb) const {
        const double inv = 1.0 / m_tf.unitDistance;
        if (ta == tb) {
            ca = cb = m_tf.colorAt(ta);
            sa = sb = m_tf.opacityAt(ta) * inv;
            return;
        }
        const double tm = 0.5 * (ta + tb);
        const auto rgb = [](const ColorPoint& p) { return p.rgb; };
        const auto op = [](const OpacityPoint& p) { return p.opacity; };
        ca = segment(m_tf.colors, tm, ta, rgb);
        cb = segment(m_tf.colors, tm, tb, rgb);
        sa = segment(m_tf.opacities, tm, ta, op) * inv;
        sb = segment(m_tf.opacities, tm, tb, op) * inv;
    }

    // c and sigma linear over a piece of length h.
    void linearPiece(double ta, double tb, double h, Accumulator& acc) const {
        glm::dvec3 ca, cb;
        double sa, sb;
        classify(ta, tb, ca, cb, sa, sb);
        if (!(sa > 0.0) && !(sb > 0.0)) return;
        const double steps = std::ceil(std::max(sa, sb) * h / kTauStep);
        const std::int64_t m = std::max<std::int64_t>(1, std::int64_t(std::min(steps, 1e15)));
        for (std::int64_t j = 0; j < m; ++j) {
            const double u0 = double(j) / double(m), u1 = double(j + 1) / double(m);
            const double w = h * (u1 - u0);
            const double s0 = sa + (sb - sa) * u0, s1 = sa + (sb - sa) * u1;
            const glm::dvec3 c0 = ca + (cb - ca) * u0, c1 = ca + (cb - ca) * u1;
            const double k = (s1 - s0) / (2.0 * w); // tau(x) = s0 x + k x^2 on [0, w]
            glm::dvec3 sum(0.0);
            for (int q = 0; q < 8; ++q) {
                const double f = 0.5 * (1.0 + kNodes[q]);
                const double x = w * f;
                const double sigma = s0 + (s1 - s0) * f;
                sum += kWeights[q] * sigma * std::exp(-(s0 * x + k * x * x)) * (c0 + (c1 - c0) * f);
            }
            acc.rgb += std::exp(-acc.tau) * 0.5 * w * sum;
            acc.tau += 0.5 * w * (s0 + s1);
            if (acc.tau > kTauStop) {
                acc.done = true;
                return;
            }
        }
    }

    const TransferFunction& m_tf;
    std::vector<double> m_breaks; // data values, ascending
    bool m_log = false;
    bool m_constant = false;
};

struct ScreenVertex {
    glm::dvec3 view{0.0};
    std::int64_t qx = 0, qy = 0;
    bool valid = false;
};

struct Interval {
    std::uint32_t pixel;
    std::uint32_t tet;
    double s0, s1, v0, v1;
};

struct Face {
    std::array<std::uint32_t, 3> v; // ascending vertex indices
    std::array<std::int64_t, 3> x, y; // snapped, counter-clockwise (positive area)
    std::array<bool, 3> owns;
    bool valid;
};

Face makeFace(std::uint32_t a, std::uint32_t b, std::uint32_t c, const std::vector<ScreenVertex>& sv) {
    Face f{};
    std::array<std::uint32_t, 3> v{a, b, c};
    std::sort(v.begin(), v.end());
    f.v = v;
    std::array<std::int64_t, 3> x{sv[v[0]].qx, sv[v[1]].qx, sv[v[2]].qx};
    std::array<std::int64_t, 3> y{sv[v[0]].qy, sv[v[1]].qy, sv[v[2]].qy};
    const Int128 area = Int128(x[1] - x[0]) * (y[2] - y[0]) - Int128(y[1] - y[0]) * (x[2] - x[0]);
    f.valid = area != 0;
    if (area < 0) {
        std::swap(x[1], x[2]);
        std::swap(y[1], y[2]);
    }
    f.x = x;
    f.y = y;
    for (int k = 0; k < 3; ++k) {
        const int n = (k + 1) % 3;
        const std::int64_t dx = x[std::size_t(n)] - x[std::size_t(k)], dy = y[std::size_t(n)] - y[std::size_t(k)];
        f.owns[std::size_t(k)] = dy < 0 || (dy == 0 && dx > 0);
    }
    return f;
}

// Exact top-left rule, as CpuCompositor's rasterizer: a centre on an edge belongs to the triangle it would
// enter when nudged by (+eps, +eps^2).
bool covers(const Face& f, std::int64_t px, std::int64_t py) {
    if (!f.valid) return false;
    for (int k = 0; k < 3; ++k) {
        const int n = (k + 1) % 3;
        const std::int64_t dx = f.x[std::size_t(n)] - f.x[std::size_t(k)], dy = f.y[std::size_t(n)] - f.y[std::size_t(k)];
        const Int128 e = Int128(dx) * (py - f.y[std::size_t(k)]) - Int128(dy) * (px - f.x[std::size_t(k)]);
        if (f.owns[std::size_t(k)] ? e < 0 : e <= 0) return false;
    }
    return true;
}

// Where the ray o + s d (d unit) meets the face's plane, as distance s and interpolated value; computed from
// the face alone (ascending vertices), so both tets sharing it get the same bits.
void hitFace(const Face& f, const std::vector<ScreenVertex>& sv, const std::vector<double>& values, const glm::dvec3& o,
             const glm::dvec3& d, double& s, double& value) {
    const glm::dvec3& a = sv[f.v[0]].view;
    const glm::dvec3 e1 = sv[f.v[1]].view - a, e2 = sv[f.v[2]].view - a;
    const glm::dvec3 p = glm::cross(d, e2);
    const double det = glm::dot(e1, p);
    double u = 1.0 / 3.0, v = 1.0 / 3.0;
    if (det != 0.0 && std::isfinite(det)) {
        const glm::dvec3 tv = o - a;
        u = glm::dot(tv, p) / det;
        v = glm::dot(d, glm::cross(tv, e1)) / det;
        u = std::max(u, 0.0);
        v = std::max(v, 0.0);
        if (u + v > 1.0) {
            const double sum = u + v;
            u /= sum;
            v /= sum;
        }
    }
    const glm::dvec3 point = a + u * e1 + v * e2;
    s = glm::dot(point - o, d);
    const double va = values[f.v[0]];
    value = va + u * (values[f.v[1]] - va) + v * (values[f.v[2]] - va);
}

} // namespace

glm::dvec4 ReferenceRenderer::integrateSegment(const TransferFunction& tf, double v0, double v1, double length) {
    const Classifier classifier(tf);
    Accumulator acc;
    classifier.integrate(v0, v1, length, acc);
    return glm::dvec4(acc.rgb, -std::expm1(-acc.tau));
}

ImageRgba ReferenceRenderer::render(const TetMesh& mesh, const Camera& camera, const TransferFunction& tf,
                                    const CompositorSettings& settings, ReferenceStats* stats, DepthExtent* extent,
                                    const Bounds* clipBox) {
    const auto start = std::chrono::steady_clock::now();
    settings.validate();
    camera.validate();
    const Classifier classifier(tf);
    const int width = settings.width, height = settings.height;
    ImageRgba image(width, height);
    if (extent) {
        extent->width = width;
        extent->height = height;
        extent->front.assign(std::size_t(width) * std::size_t(height), std::numeric_limits<float>::quiet_NaN());
        extent->back = extent->front;
    }
    ReferenceStats st;
    st.tets = mesh.tets.size();

    const bool perspective = camera.projection == Projection::Perspective;
    NearFar depth = camera.nearFar(mesh.bounds());
    if (!(depth.nearDistance < depth.farDistance) || !std::isfinite(depth.nearDistance) ||
        !std::isfinite(depth.farDistance) || (perspective && !(depth.nearDistance > 0.0)))
        depth = {1.0, 2.0};
    const double aspect = double(settings.fullWidth()) / double(settings.fullHeight());
    const glm::dmat4 projection =
        settings.regionMatrix() * camera.projectionMatrix(aspect, depth.nearDistance, depth.farDistance);
    const glm::dmat4 inverse = glm::inverse(projection);
    const glm::dmat4 view = camera.viewMatrix();
    const glm::dvec3 viewOrigin = glm::dvec3(view * glm::dvec4(mesh.origin, 1.0));
    const glm::dmat3 rotation(view);

    tbb::task_arena arena(settings.threads == 0 ? int(tbb::task_arena::automatic) : settings.threads);
    const auto parallel = [&](std::size_t n, std::size_t grain, auto&& body) {
        arena.execute([&] {
            tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain), [&](const tbb::blocked_range<std::size_t>& r) {
                for (std::size_t i = r.begin(); i != r.end(); ++i) body(i);
            });
        });
    };

    // Vertices: view space (double) and snapped screen position.
    std::vector<ScreenVertex> sv(mesh.positions.size());
    parallel(sv.size(), 4096, [&](std::size_t i) {
        ScreenVertex& v = sv[i];
        v.view = viewOrigin + rotation * mesh.positions[i];
        const glm::dvec4 clip = projection * glm::dvec4(v.view, 1.0);
        if (perspective && !(-v.view.z > 1e-12 * std::max(1.0, glm::length(v.view)))) return;
        const double sx = (clip.x / clip.w + 1.0) * 0.5 * width, sy = (1.0 - clip.y / clip.w) * 0.5 * height;
        if (!(std::abs(sx) < kMaxScreen) || !(std::abs(sy) < kMaxScreen)) return;
        v.qx = std::llround(sx * double(kSubpixels));
        v.qy = std::llround(sy * double(kSubpixels));
        v.valid = true;
    });

    // Bin tets to tiles by their pixel-centre bounds (serially: bins in tet order).
    const int tilesX = (width + kTileSize - 1) / kTileSize, tilesY = (height + kTileSize - 1) / kTileSize;
    std::vector<std::vector<std::uint32_t>> bins(std::size_t(tilesX) * std::size_t(tilesY));
    std::vector<std::array<int, 4>> boxes(mesh.tets.size()); // col0, col1, row0, row1
    const std::int64_t half = kSubpixels / 2;
    for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
        const auto& tet = mesh.tets[t];
        bool valid = true;
        std::int64_t xmin = std::numeric_limits<std::int64_t>::max(), xmax = std::numeric_limits<std::int64_t>::min();
        std::int64_t ymin = xmin, ymax = xmax;
        for (std::uint32_t v : tet) {
            valid = valid && sv[v].valid;
            xmin = std::min(xmin, sv[v].qx), xmax = std::max(xmax, sv[v].qx);
            ymin = std::min(ymin, sv[v].qy), ymax = std::max(ymax, sv[v].qy);
        }
        if (!valid) {
            ++st.skippedTets;
            continue;
        }
        const int c0 = int(std::max<std::int64_t>(0, ceilDiv(xmin - half, kSubpixels)));
        const int c1 = int(std::min<std::int64_t>(width - 1, floorDiv(xmax - half, kSubpixels)));
        const int r0 = int(std::max<std::int64_t>(0, ceilDiv(ymin - half, kSubpixels)));
        const int r1 = int(std::min<std::int64_t>(height - 1, floorDiv(ymax - half, kSubpixels)));
        if (c0 > c1 || r0 > r1) continue;
        boxes[t] = {c0, c1, r0, r1};
        ++st.projectedTets;
        for (int ty = r0 / kTileSize; ty <= r1 / kTileSize; ++ty)
            for (int tx = c0 / kTileSize; tx <= c1 / kTileSize; ++tx)
                bins[std::size_t(ty) * std::size_t(tilesX) + std::size_t(tx)].push_back(std::uint32_t(t));
    }

    std::atomic<std::size_t> intervalCount{0};
    parallel(bins.size(), 1, [&](std::size_t tile) {
        const std::vector<std::uint32_t>& bin = bins[tile];
        if (bin.empty()) return;
        const int tc0 = int(tile % std::size_t(tilesX)) * kTileSize, tr0 = int(tile / std::size_t(tilesX)) * kTileSize;
        const int tc1 = std::min(tc0 + kTileSize, width) - 1, tr1 = std::min(tr0 + kTileSize, height) - 1;
        const int tw = tc1 - tc0 + 1;
        // Rays of the tile's pixels, view space: origin and unit direction.
        std::vector<glm::dvec3> origins(std::size_t(tw) * std::size_t(tr1 - tr0 + 1)), dirs(origins.size());
        for (int row = tr0; row <= tr1; ++row)
            for (int col = tc0; col <= tc1; ++col) {
                const double nx = 2.0 * (col + 0.5) / width - 1.0, ny = 1.0 - 2.0 * (row + 0.5) / height;
                const glm::dvec4 n4 = inverse * glm::dvec4(nx, ny, -1.0, 1.0);
                const glm::dvec3 nearPoint = glm::dvec3(n4) / n4.w;
                const std::size_t i = std::size_t(row - tr0) * std::size_t(tw) + std::size_t(col - tc0);
                if (perspective) {
                    origins[i] = glm::dvec3(0.0);
                    dirs[i] = glm::normalize(nearPoint);
                } else {
                    origins[i] = nearPoint;
                    dirs[i] = glm::dvec3(0.0, 0.0, -1.0);
                }
            }
        // The clip box along each ray: [s0, s1] of distance, from a slab test in data coordinates (the view
        // is rigid, so distance is the same there); empty when the ray misses it.
        std::vector<std::array<double, 2>> clipRange;
        if (clipBox) {
            clipRange.resize(origins.size());
            const glm::dmat3 back = glm::transpose(rotation); // view space -> data space, less the translation
            const glm::dvec3 translation(view[3]);
            for (std::size_t i = 0; i < origins.size(); ++i) {
                const glm::dvec3 o = back * (origins[i] - translation), d = back * dirs[i];
                double lo = -std::numeric_limits<double>::infinity(), hi = -lo;
                for (int a = 0; a < 3; ++a) {
                    if (d[a] == 0.0) {
                        if (o[a] < clipBox->min[a] || o[a] > clipBox->max[a]) lo = hi + 1.0; // parallel, outside
                        continue;
                    }
                    double t0 = (clipBox->min[a] - o[a]) / d[a], t1 = (clipBox->max[a] - o[a]) / d[a];
                    if (t0 > t1) std::swap(t0, t1);
                    lo = std::max(lo, t0);
                    hi = std::min(hi, t1);
                }
                clipRange[i] = {lo, hi};
            }
        }
        std::vector<Interval> intervals;
        for (std::uint32_t t : bin) {
            const auto& tet = mesh.tets[t];
            const auto& box = boxes[t];
            const int c0 = std::max(box[0], tc0), c1 = std::min(box[1], tc1);
            const int r0 = std::max(box[2], tr0), r1 = std::min(box[3], tr1);
            if (c0 > c1 || r0 > r1) continue;
            const std::array<Face, 4> faces{makeFace(tet[1], tet[2], tet[3], sv), makeFace(tet[0], tet[2], tet[3], sv),
                                            makeFace(tet[0], tet[1], tet[3], sv), makeFace(tet[0], tet[1], tet[2], sv)};
            for (int row = r0; row <= r1; ++row) {
                const std::int64_t py = std::int64_t(row) * kSubpixels + half;
                for (int col = c0; col <= c1; ++col) {
                    const std::int64_t px = std::int64_t(col) * kSubpixels + half;
                    const std::size_t local = std::size_t(row - tr0) * std::size_t(tw) + std::size_t(col - tc0);
                    double sMin = std::numeric_limits<double>::infinity(), sMax = -sMin, vMin = 0.0, vMax = 0.0;
                    int hits = 0;
                    for (const Face& f : faces) {
                        if (!covers(f, px, py)) continue;
                        double s, value;
                        hitFace(f, sv, mesh.values, origins[local], dirs[local], s, value);
                        ++hits;
                        if (s < sMin) sMin = s, vMin = value;
                        if (s > sMax) sMax = s, vMax = value;
                    }
                    if (hits < 2 || !(sMax > sMin)) continue;
                    if (clipBox) { // the part inside the box; the scalar is linear along the interval
                        const double lo = std::max(sMin, clipRange[local][0]), hi = std::min(sMax, clipRange[local][1]);
                        if (!(hi > lo)) continue;
                        const double slope = (vMax - vMin) / (sMax - sMin);
                        vMin += slope * (lo - sMin);
                        vMax -= slope * (sMax - hi);
                        sMin = lo;
                        sMax = hi;
                    }
                    intervals.push_back({std::uint32_t(local), t, sMin, sMax, vMin, vMax});
                }
            }
        }
        std::sort(intervals.begin(), intervals.end(), [](const Interval& a, const Interval& b) {
            if (a.pixel != b.pixel) return a.pixel < b.pixel;
            if (a.s0 != b.s0) return a.s0 < b.s0;
            if (a.s1 != b.s1) return a.s1 < b.s1;
            return a.tet < b.tet;
        });
        intervalCount += intervals.size();
        for (std::size_t i = 0; i < intervals.size();) {
            const std::uint32_t pixel = intervals[i].pixel;
            Accumulator acc;
            const double first = intervals[i].s0;
            double last = intervals[i].s1;
            for (; i < intervals.size() && intervals[i].pixel == pixel; ++i) {
                const Interval& iv = intervals[i];
                classifier.integrate(iv.v0, iv.v1, iv.s1 - iv.s0, acc);
                last = std::max(last, iv.s1);
            }
            const int col = tc0 + int(pixel % std::uint32_t(tw)), row = tr0 + int(pixel / std::uint32_t(tw));
            image.at(col, row) = glm::vec4(glm::vec3(acc.rgb), float(-std::expm1(-acc.tau)));
            if (extent) {
                const std::size_t at = std::size_t(row) * std::size_t(width) + std::size_t(col);
                extent->front[at] = float(origins[pixel].z + first * dirs[pixel].z);
                extent->back[at] = float(origins[pixel].z + last * dirs[pixel].z);
            }
        }
    });
    st.intervals = intervalCount.load();
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (stats) *stats = st;
    return image;
}

} // namespace slabcast
