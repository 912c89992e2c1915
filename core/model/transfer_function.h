// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace slabcast {

struct Bounds;
struct Field;
struct FieldStats;

/// How data values map to the transfer function's normalized coordinate t in [0, 1].
enum class ScalarScale {
    Linear, ///< t = (v - min) / (max - min)
    Log,    ///< t = (log v - log min) / (log max - log min); needs min > 0; values <= 0 map to t = 0
};

/// A colour control point at normalized position t in [0, 1] of the range; rgb in [0, 1], linear.
struct ColorPoint {
    double t = 0.0;
    glm::dvec3 rgb{0.0};
};

/// An opacity control point at normalized position t in [0, 1]. `opacity` in [0, 1] is per unit distance,
/// as ParaView's scalar opacity with ScalarOpacityUnitDistance: the extinction coefficient is
/// sigma = opacity / unitDistance.
struct OpacityPoint {
    double t = 0.0;
    double opacity = 0.0;
};

/// A piecewise-linear transfer function over a data range: colour points and opacity points, each sorted
/// by t (equal t allowed: a step), clamped to the end points outside [0, 1] and outside the range. NaN
/// values are transparent. A plain value; call validate() after editing.
struct TransferFunction {
    std::vector<ColorPoint> colors;
    std::vector<OpacityPoint> opacities;
    double rangeMin = 0.0; ///< data value at t = 0
    double rangeMax = 1.0; ///< data value at t = 1; rangeMin == rangeMax maps every value to t = 0
    ScalarScale scale = ScalarScale::Linear;
    double unitDistance = 1.0; ///< data units; > 0
    std::string name;

    /// Throws RangeError, naming the offending point or member and its range, when: there is no colour or no
    /// opacity point; a point's t is outside [0, 1] or not sorted; a colour component or opacity is outside
    /// [0, 1]; the range is not finite or rangeMin > rangeMax; a Log scale has rangeMin <= 0; unitDistance
    /// is not finite and > 0.
    void validate() const;

    /// Normalized coordinate of a data value, clamped to [0, 1]; NaN for NaN.
    double normalize(double value) const;
    /// Colour at normalized t (clamped), interpolated linearly between colour points.
    glm::dvec3 colorAt(double t) const;
    /// Opacity (per unit distance) at normalized t (clamped), interpolated linearly between opacity points.
    double opacityAt(double t) const;

    /// A grey-to-white colour ramp with a linear opacity ramp from 0 to `maxOpacity` over [min, max].
    static TransferFunction ramp(double min, double max, double maxOpacity = 1.0);
};

/// The scale a field gets by default: Log when no value is negative and the positive values span more than
/// three decades (max > 1000 minPositive), Linear otherwise. Zeros are allowed in a log field (a density with
/// empty cells): they map to the bottom of the range as in the linear scale, where the default opacity is 0.
/// A negative value keeps the scale linear, because a log scale would hide it without a word (issue 20).
ScalarScale defaultScale(const FieldStats& stats);

/// Why `scale` suits (or does not suit) a field, for messages: "log (values 0 .. 2.7e9, positive from
/// 0.0173: 11.2 decades)", "linear (values -3 .. 5, negatives included)", "linear (values 0.35 .. 1.6,
/// 0.7 decades)"; for a log scale chosen against a field with values <= 0, says how many map to its bottom.
std::string describeScale(const FieldStats& stats, ScalarScale scale);

/// The one default transfer function of a field (CLI, sessions, workbench): "Slabcast default", a
/// cool-to-warm colour map, an opacity ramp from 0 to 1 over the field's finite range, the scale `scale` or
/// else defaultScale() (a log scale starts at the smallest positive value), unit distance a tenth of the
/// diagonal of `bounds` (1 when that is 0 or not finite). A field with no finite value gets [0, 1].
/// Throws RangeError when `scale` asks for Log and the field has no positive value.
TransferFunction defaultTransferFunction(const Field& field, const Bounds& bounds,
                                         std::optional<ScalarScale> scale = std::nullopt);

/// Alpha of a slab of extinction sigma = opacity / unitDistance crossed over `length` data units:
/// 1 - exp(-sigma length). The product over slabs of (1 - alpha) depends only on the total length, so an
/// image does not change with the slicing. 0 for a non-positive length or opacity.
double slabAlpha(double opacity, double unitDistance, double length);

/// A transfer function sampled at `size()` evenly spaced t, for compositors (1D texture, CPU lookup) and for
/// transfer-function culling. Sample i is at t = i / (size() - 1); lookup() interpolates linearly between
/// samples, as a linearly filtered 1D texture whose texel centres are the samples does. The table is fine
/// enough that the narrowest feature (the smallest positive gap between control points) spans at least 8
/// samples, between 1,024 and 65,536 samples.
class TransferTable {
  public:
    /// Throws RangeError as TransferFunction::validate().
    explicit TransferTable(const TransferFunction& tf);

    std::size_t size() const { return m_rgba.size(); }
    /// rgb and opacity per unit distance (not premultiplied, not thickness-corrected), per sample.
    const std::vector<glm::vec4>& samples() const { return m_rgba; }
    double unitDistance() const { return m_unitDistance; }

    /// The mapping behind coordinate(), for shaders: coordinate = clamp((m - offset) * factor, 0, size - 1)
    /// with m = log10(value) for a log scale (values <= 0 give 0), m = value otherwise.
    double coordinateOffset() const { return m_offset; }
    double coordinateFactor() const { return m_factor; }
    bool logScale() const { return m_log; }

    /// Continuous table coordinate of a data value in [0, size() - 1]; NaN for NaN.
    double coordinate(double value) const;
    /// Interpolated sample for a data value; (0, 0, 0, 0) for NaN.
    glm::vec4 lookup(double value) const;

    /// True when the opacity of lookup(v) is exactly zero for every v in [lo, hi] (lo <= hi, either order
    /// accepted), so that a triangle whose vertex values span [lo, hi] draws nothing under per-fragment or
    /// per-vertex classification. O(1): a range-maximum (sparse) table over the sampled opacity. The sample
    /// range is widened by one on each side, so that a GPU computing the coordinate with other rounding
    /// draws nothing there either. NaN bounds: the other bound alone decides; both NaN -> true.
    bool invisible(double lo, double hi) const;

    /// The same test split per vertex, for meshes: zeroRun(v) names the maximal run of zero-opacity samples
    /// that holds v's samples (as invisible() widens them), kVisible when there is none, kNoValue for NaN.
    /// A triangle is invisible exactly when invisible(lo, hi) is, i.e. when sameZeroRun() of its vertices'
    /// runs: one coordinate per vertex instead of two per triangle.
    static constexpr std::int32_t kVisible = -1;
    static constexpr std::int32_t kNoValue = -2;
    std::int32_t zeroRun(double value) const;
    static bool sameZeroRun(std::int32_t a, std::int32_t b, std::int32_t c) {
        // NaN vertices do not count; every other must be in one run; three NaNs draw nothing.
        std::int32_t run = kNoValue;
        for (std::int32_t r : {a, b, c}) {
            if (r == kNoValue) continue;
            if (r == kVisible || (run != kNoValue && r != run)) return false;
            run = r;
        }
        return true;
    }

    /// True when every sample's opacity is zero.
    bool fullyTransparent() const { return m_maxOpacity == 0.0f; }

    /// A hash of everything invisible() depends on (range, scale, sampled opacities), so that a consumer
    /// can keep its culling when only the colours changed.
    std::uint64_t opacityKey() const { return m_opacityKey; }

  private:
    std::vector<glm::vec4> m_rgba;
    std::vector<std::vector<float>> m_rangeMax; ///< m_rangeMax[k][i] = max opacity of samples [i, i + 2^k)
    std::vector<std::int32_t> m_run;            ///< per sample: its zero run's id, or kVisible
    double m_unitDistance = 1.0;
    double m_offset = 0.0; ///< coordinate = (mapped value - m_offset) * m_factor, mapped = value or log10
    double m_factor = 0.0;
    bool m_log = false;
    float m_maxOpacity = 0.0f;
    std::uint64_t m_opacityKey = 0;
};

} // namespace slabcast
