// SPDX-License-Identifier: BSD-3-Clause
#include "model/transfer_function.h"

#include "data/error.h"
#include "data/volume.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

namespace slabcast {
namespace {

std::string str(double v) {
    std::ostringstream s;
    s.precision(9);
    s << v;
    return s.str();
}

void requireUnit(double v, const std::string& what) {
    if (!(v >= 0.0 && v <= 1.0)) throw RangeError(what + " " + str(v) + " outside [0, 1]");
}

// Linear interpolation over points sorted by t, clamped at the ends. At a step (equal t) the later point
// wins for t at or beyond it.
template <typename Point, typename Value, typename Get>
Value interpolate(const std::vector<Point>& points, double t, Get get) {
    if (points.empty()) return Value{};
    if (!(t > points.front().t)) return get(points.front());
    if (!(t < points.back().t)) return get(points.back());
    const auto upper = std::upper_bound(points.begin(), points.end(), t,
                                        [](double x, const Point& p) { return x < p.t; });
    const Point& b = *upper;
    const Point& a = *(upper - 1);
    const double span = b.t - a.t;
    if (!(span > 0.0)) return get(b);
    const double f = (t - a.t) / span;
    return get(a) + (get(b) - get(a)) * f;
}

// FNV-1a over raw bytes.
void hashBytes(std::uint64_t& h, const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
        h ^= p[i];
        h *= 1099511628211ull;
    }
}

constexpr std::size_t kMinTableSize = 1024;
constexpr std::size_t kMaxTableSize = 65536;
constexpr double kSamplesPerFeature = 8.0;

} // namespace

void TransferFunction::validate() const {
    if (colors.empty()) throw RangeError("transfer function '" + name + "' has no colour point");
    if (opacities.empty()) throw RangeError("transfer function '" + name + "' has no opacity point");
    for (std::size_t i = 0; i < colors.size(); ++i) {
        const std::string what = "colour point " + std::to_string(i);
        requireUnit(colors[i].t, what + " position");
        for (int c = 0; c < 3; ++c)
            requireUnit(colors[i].rgb[c], what + " component " + std::to_string(c));
        if (i > 0 && colors[i].t < colors[i - 1].t)
            throw RangeError(what + " at " + str(colors[i].t) + " before the previous point at " +
                             str(colors[i - 1].t) + "; points must be sorted");
    }
    for (std::size_t i = 0; i < opacities.size(); ++i) {
        const std::string what = "opacity point " + std::to_string(i);
        requireUnit(opacities[i].t, what + " position");
        requireUnit(opacities[i].opacity, what + " opacity");
        if (i > 0 && opacities[i].t < opacities[i - 1].t)
            throw RangeError(what + " at " + str(opacities[i].t) + " before the previous point at " +
                             str(opacities[i - 1].t) + "; points must be sorted");
    }
    if (!(std::isfinite(rangeMin) && std::isfinite(rangeMax) && rangeMin <= rangeMax))
        throw RangeError("transfer function range [" + str(rangeMin) + ", " + str(rangeMax) +
                         "] is not a finite interval");
    if (scale == ScalarScale::Log && !(rangeMin > 0.0))
        throw RangeError("log-scale transfer function range minimum " + str(rangeMin) + " outside (0, inf)");
    if (!(std::isfinite(unitDistance) && unitDistance > 0.0))
        throw RangeError("opacity unit distance " + str(unitDistance) + " outside (0, inf)");
}

double TransferFunction::normalize(double value) const {
    if (std::isnan(value)) return value;
    double t = 0.0;
    if (scale == ScalarScale::Log) {
        if (!(value > 0.0) || !(rangeMax > rangeMin)) return 0.0;
        t = (std::log(value) - std::log(rangeMin)) / (std::log(rangeMax) - std::log(rangeMin));
    } else {
        if (!(rangeMax > rangeMin)) return 0.0;
        t = (value - rangeMin) / (rangeMax - rangeMin);
    }
    return std::clamp(t, 0.0, 1.0);
}

glm::dvec3 TransferFunction::colorAt(double t) const {
    return interpolate<ColorPoint, glm::dvec3>(colors, t, [](const ColorPoint& p) { return p.rgb; });
}

double TransferFunction::opacityAt(double t) const {
    return interpolate<OpacityPoint, double>(opacities, t, [](const OpacityPoint& p) { return p.opacity; });
}

ScalarScale defaultScale(const FieldStats& st) {
    const bool nonNegative = st.min >= 0.0; // false for NaN: a field with no finite value
    return nonNegative && st.minPositive > 0.0 && st.max > 1000.0 * st.minPositive ? ScalarScale::Log
                                                                                   : ScalarScale::Linear;
}

std::string describeScale(const FieldStats& st, ScalarScale scale) {
    auto g = [](double v) {
        std::ostringstream s;
        s.precision(3);
        s << v;
        return s.str();
    };
    const std::string name = scale == ScalarScale::Log ? "log" : "linear";
    if (!std::isfinite(st.min)) return name + " (no finite value)";
    std::string why = name + " (values " + g(st.min) + " .. " + g(st.max);
    if (st.min < 0.0) {
        why += ", negatives included";
    } else if (st.minPositive > 0.0) {
        if (st.min == 0.0) why += ", positive from " + g(st.minPositive);
        why += ", " + g(std::log10(st.max / st.minPositive)) + " decades";
    }
    why += ")";
    if (scale == ScalarScale::Log && st.nonPositiveCount > 0)
        why += "; " + std::to_string(st.nonPositiveCount) + " values <= 0 map to the bottom of the range";
    return why;
}

TransferFunction defaultTransferFunction(const Field& field, const Bounds& bounds, std::optional<ScalarScale> scale) {
    TransferFunction tf;
    tf.name = "Slabcast default";
    tf.colors = {{0.0, {0.230, 0.299, 0.754}}, {0.5, {0.865, 0.865, 0.865}}, {1.0, {0.706, 0.016, 0.150}}};
    tf.opacities = {{0.0, 0.0}, {1.0, 1.0}};
    const FieldStats& st = field.stats;
    if (std::isfinite(st.min) && std::isfinite(st.max)) {
        tf.rangeMin = st.min;
        tf.rangeMax = st.max;
    }
    tf.scale = scale.value_or(defaultScale(st));
    if (tf.scale == ScalarScale::Log) {
        if (!(st.minPositive > 0.0))
            throw RangeError("field '" + field.name + "' has no positive value for a log scale");
        tf.rangeMin = st.minPositive;
    }
    const double diagonal = bounds.diagonal();
    tf.unitDistance = diagonal > 0.0 && std::isfinite(diagonal) ? diagonal / 10.0 : 1.0;
    return tf;
}

TransferFunction TransferFunction::ramp(double min, double max, double maxOpacity) {
    TransferFunction tf;
    tf.name = "Grey ramp";
    tf.colors = {{0.0, {0.2, 0.2, 0.2}}, {1.0, {1.0, 1.0, 1.0}}};
    tf.opacities = {{0.0, 0.0}, {1.0, maxOpacity}};
    tf.rangeMin = min;
    tf.rangeMax = max;
    tf.validate();
    return tf;
}

double slabAlpha(double opacity, double unitDistance, double length) {
    if (!(opacity > 0.0) || !(length > 0.0)) return 0.0;
    return -std::expm1(-opacity / unitDistance * length);
}

TransferTable::TransferTable(const TransferFunction& tf) : m_unitDistance(tf.unitDistance) {
    tf.validate();
    // The narrowest feature: the smallest positive gap between consecutive control points of either kind.
    double minGap = 1.0;
    const auto gaps = [&](const auto& points) {
        for (std::size_t i = 1; i < points.size(); ++i) {
            const double gap = points[i].t - points[i - 1].t;
            if (gap > 0.0) minGap = std::min(minGap, gap);
        }
    };
    gaps(tf.colors);
    gaps(tf.opacities);
    const double wanted = std::ceil(kSamplesPerFeature / minGap) + 1.0;
    const auto n = static_cast<std::size_t>(
        std::clamp(wanted, double(kMinTableSize), double(kMaxTableSize)));

    m_rgba.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const double t = double(i) / double(n - 1);
        const glm::dvec3 c = tf.colorAt(t);
        m_rgba[i] = glm::vec4(glm::vec3(c), float(tf.opacityAt(t)));
        m_maxOpacity = std::max(m_maxOpacity, m_rgba[i].w);
    }

    // coordinate = (mapped(value) - offset) * factor, clamped to [0, n - 1].
    m_log = tf.scale == ScalarScale::Log;
    const double lo = m_log ? std::log10(tf.rangeMin) : tf.rangeMin;
    const double hi = m_log ? std::log10(tf.rangeMax) : tf.rangeMax;
    m_offset = lo;
    m_factor = hi > lo ? double(n - 1) / (hi - lo) : 0.0;

    // Sparse table for range maxima of the opacity.
    std::vector<float> level0(n);
    for (std::size_t i = 0; i < n; ++i)
        level0[i] = m_rgba[i].w;
    m_rangeMax.push_back(std::move(level0));
    for (std::size_t width = 2; width <= n; width *= 2) {
        const std::vector<float>& prev = m_rangeMax.back();
        std::vector<float> next(n - width + 1);
        for (std::size_t i = 0; i < next.size(); ++i)
            next[i] = std::max(prev[i], prev[i + width / 2]);
        m_rangeMax.push_back(std::move(next));
    }

    m_run.resize(n);
    std::int32_t runs = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (m_rgba[i].w != 0.0f) {
            m_run[i] = kVisible;
        } else {
            if (i > 0 && m_run[i - 1] != kVisible) {
                m_run[i] = m_run[i - 1];
            } else {
                m_run[i] = runs++;
            }
        }
    }

    std::uint64_t h = 14695981039346656037ull;
    hashBytes(h, &m_offset, sizeof m_offset);
    hashBytes(h, &m_factor, sizeof m_factor);
    hashBytes(h, &m_log, sizeof m_log);
    hashBytes(h, &n, sizeof n);
    for (const glm::vec4& s : m_rgba)
        hashBytes(h, &s.w, sizeof s.w);
    m_opacityKey = h;
}

double TransferTable::coordinate(double value) const {
    if (std::isnan(value)) return value;
    double mapped = value;
    if (m_log) mapped = value > 0.0 ? std::log10(value) : -std::numeric_limits<double>::infinity();
    const double c = (mapped - m_offset) * m_factor;
    if (!(c > 0.0)) return 0.0; // also -inf, and every value when the range is a single point
    return std::min(c, double(m_rgba.size() - 1));
}

glm::vec4 TransferTable::lookup(double value) const {
    const double c = coordinate(value);
    if (std::isnan(c)) return glm::vec4(0.0f);
    const auto i = static_cast<std::size_t>(c);
    if (i + 1 >= m_rgba.size()) return m_rgba.back();
    const auto f = float(c - double(i));
    return m_rgba[i] + (m_rgba[i + 1] - m_rgba[i]) * f;
}

std::int32_t TransferTable::zeroRun(double value) const {
    const double c = coordinate(value);
    if (std::isnan(c)) return kNoValue;
    const std::size_t n = m_rgba.size();
    // The samples invisible() looks at for this value alone, widened by one on each side.
    const auto first = static_cast<std::size_t>(std::max(0.0, std::floor(c) - 1.0));
    const auto last = std::min(n - 1, static_cast<std::size_t>(std::ceil(c)) + 1);
    const std::int32_t run = m_run[first];
    return run != kVisible && m_run[last] == run ? run : kVisible;
}

bool TransferTable::invisible(double lo, double hi) const {
    if (std::isnan(lo)) lo = hi;
    if (std::isnan(hi)) hi = lo;
    if (std::isnan(lo)) return true;
    if (m_maxOpacity == 0.0f) return true;
    double a = coordinate(lo), b = coordinate(hi);
    if (a > b) std::swap(a, b);
    const std::size_t n = m_rgba.size();
    // Samples that interpolation over [a, b] touches, widened by one on each side against rounding.
    const auto first = static_cast<std::size_t>(std::max(0.0, std::floor(a) - 1.0));
    const auto last = std::min(n - 1, static_cast<std::size_t>(std::ceil(b)) + 1);
    const std::size_t count = last - first + 1;
    const int k = std::bit_width(count) - 1; // largest power of two <= count
    const std::vector<float>& level = m_rangeMax[std::size_t(k)];
    const float m = std::max(level[first], level[last + 1 - (std::size_t{1} << k)]);
    return m == 0.0f;
}

} // namespace slabcast
