// SPDX-License-Identifier: BSD-3-Clause
#include "pipeline/slab_slicer.h"

#include "data/error.h"
#include "model/transfer_function.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <string>

namespace slabcast {
namespace {

// The one mid-plane formula, shared by the slicer and isValid(). With float z bounds and at most 30
// halvings every mid-plane is exact in double (24 + 30 bits < 53), so the halves meet exactly.
double midPlane(double lo, double hi) {
    return 0.5 * (lo + hi);
}

// Hoare-style partition of [begin, end) on z < mid over all five arrays: the first index of the front
// half. Linear, one swap per misplaced pair, no ordering inside either half.
std::size_t partitionByZ(ViewPoints& p, std::size_t begin, std::size_t end, double mid) {
    const float* z = p.z.data();
    std::size_t i = begin, j = end;
    // Invariant: [begin, i) is below mid, [j, end) is not.
    while (true) {
        while (i < j && double(z[i]) < mid)
            ++i;
        while (i < j && !(double(z[j - 1]) < mid))
            --j;
        if (i >= j) return i;
        p.swapPoints(i, j - 1); // z[i] >= mid > z[j - 1], so i < j - 1
        ++i;
        --j;
    }
}

// `split(slab)` is the stop rule: the point count, or the weight sum, against the limit.
template <typename SplitRule>
void sliceRecursive(ViewPoints& points, const Slab& slab, const SplitRule& split, std::vector<Slab>& out) {
    if (!split(slab)) {
        out.push_back(slab);
        return;
    }
    const auto [back, front] = splitSlab(points, slab);
    sliceRecursive(points, back, split, out); // back to front
    sliceRecursive(points, front, split, out);
}

void sliceRecursive(ViewPoints& points, const Slab& slab, std::size_t maxPoints, int maxDepth,
                    std::vector<Slab>& out) {
    sliceRecursive(points, slab, [&](const Slab& s) { return needsSplit(s, maxPoints, maxDepth); }, out);
}

// Depth below the limit and a thickness that can still be halved: the stop rule without its count.
bool canHalve(const Slab& slab, int maxDepth) {
    if (slab.depth >= maxDepth) return false;
    const double mid = midPlane(slab.zFar, slab.zNear);
    return slab.zFar < mid && mid < slab.zNear;
}

// Fixed-point weights: units of 1/1024 point, so that sums are exact and independent of the order.
constexpr double kWeightUnit = 1024.0;

std::uint64_t weightUnits(float w) {
    return static_cast<std::uint64_t>(std::llround(double(w) * kWeightUnit));
}

std::uint64_t slabWeightUnits(const ViewPoints& p, std::size_t begin, std::size_t end,
                              std::span<const float> weights) {
    std::uint64_t sum = 0;
    const std::uint32_t* index = p.index.data();
    for (std::size_t i = begin; i < end; ++i) {
        assert(index[i] < weights.size());
        sum += weightUnits(weights[index[i]]);
    }
    return sum;
}

// Checks the weights the points use, and returns their total weight (in points).
double checkedTotalWeight(const ViewPoints& p, std::span<const float> weights) {
    std::uint64_t sum = 0;
    for (std::uint32_t k : p.index) {
        if (k >= weights.size())
            throw RangeError("slab weights: point index " + std::to_string(k) + " outside the " +
                             std::to_string(weights.size()) + " weights");
        const float w = weights[k];
        if (!(w >= 0.0f && double(w) <= kMaxPointWeight))
            throw RangeError("slab weight " + std::to_string(w) + " of point " + std::to_string(k) +
                             " outside [0, 2^20]");
        sum += weightUnits(w);
    }
    return double(sum) / kWeightUnit;
}

std::vector<Slab> sliceWeighted(ViewPoints& points, const SlicingParameters& parameters, const Slab& root,
                                std::span<const float> weights, double total) {
    const double maxWeight = effectiveMaxWeightPerSlab(parameters, total);
    const int maxDepth = parameters.maxDepth;
    std::vector<Slab> slabs;
    const auto split = [&](const Slab& s) {
        // The cheap tests first: the weight sum is a pass over the slab's points.
        if (!canHalve(s, maxDepth)) return false;
        return needsSplit(s, slabWeight(points, s, weights), maxWeight, maxDepth);
    };
    sliceRecursive(points, root, split, slabs);
    return slabs;
}

bool sizesAgree(const ViewPoints& p) {
    const std::size_t n = p.z.size();
    return p.x.size() == n && p.y.size() == n && p.index.size() == n && p.value.size() == n;
}

// Walks the halving tree of [lo, hi] against the slab list in order; returns the number of points under
// the node, or nullopt when the slabs are not the leaves of exact halvings (or break the stop rule, when
// `maxPoints` is set).
// With `weights`, the stop rule is the weighted one (limit `maxWeightUnits`): a node's weight is the sum
// of its leaves', exact in fixed point.
struct TreeChecker {
    struct Count {
        std::size_t points = 0;
        std::uint64_t weight = 0; ///< fixed-point units; with weights only
    };
    const ViewPoints& points;
    std::span<const Slab> slabs;
    std::optional<std::size_t> maxPoints;
    int maxDepth = 0;
    std::size_t next = 0;
    std::optional<std::span<const float>> weights;
    std::uint64_t maxWeightUnits = 0;

    bool mustSplit(const Count& c, int depth) const {
        if (depth >= maxDepth) return false;
        return weights ? c.weight > maxWeightUnits : c.points > *maxPoints;
    }

    std::optional<Count> node(double lo, double hi, int depth) {
        if (next >= slabs.size()) return std::nullopt;
        const Slab& s = slabs[next];
        if (s.depth == depth) {
            if (s.zFar != lo || s.zNear != hi || s.thickness != hi - lo) return std::nullopt;
            ++next;
            Count c{s.size(), weights ? slabWeightUnits(points, s.begin, s.end, *weights) : 0};
            // A leaf that the rule would halve, had its thickness allowed it.
            if (maxPoints && mustSplit(c, depth) && canHalve(s, maxDepth)) return std::nullopt;
            return c;
        }
        if (s.depth < depth || depth >= kMaxSlicingDepth) return std::nullopt;
        const double mid = midPlane(lo, hi);
        if (!(lo < mid && mid < hi)) return std::nullopt;
        const std::optional<Count> back = node(lo, mid, depth + 1);
        if (!back) return std::nullopt;
        const std::optional<Count> front = node(mid, hi, depth + 1);
        if (!front) return std::nullopt;
        const Count c{back->points + front->points, back->weight + front->weight};
        if (maxPoints && !mustSplit(c, depth)) return std::nullopt;
        return c;
    }
};

bool checkSlabs(const ViewPoints& points, std::span<const Slab> slabs, const SlicingParameters* parameters,
                std::optional<std::span<const float>> weights = std::nullopt) {
    if (!sizesAgree(points)) return false;
    if (slabs.empty()) return points.empty();
    // Tiling of the arrays, and every point inside its slab's range.
    std::size_t expectedBegin = 0;
    for (std::size_t k = 0; k < slabs.size(); ++k) {
        const Slab& s = slabs[k];
        if (s.begin != expectedBegin || s.end < s.begin || s.end > points.size()) return false;
        if (!(s.zFar <= s.zNear)) return false;
        if (k > 0 && s.zFar != slabs[k - 1].zNear) return false;
        const bool frontmost = k + 1 == slabs.size();
        for (std::size_t i = s.begin; i < s.end; ++i) {
            const double z = points.z[i];
            if (!(z >= s.zFar && (z < s.zNear || (frontmost && z == s.zNear)))) return false;
        }
        expectedBegin = s.end;
    }
    if (expectedBegin != points.size()) return false;

    TreeChecker checker{points, slabs, std::nullopt, 0, 0, std::nullopt, 0};
    if (parameters) {
        checker.maxPoints = effectiveMaxPointsPerSlab(*parameters, points.size());
        checker.maxDepth = parameters->maxDepth;
        if (weights) {
            for (std::uint32_t k : points.index)
                if (k >= weights->size()) return false;
            checker.weights = weights;
            const double total = double(slabWeightUnits(points, 0, points.size(), *weights)) / kWeightUnit;
            checker.maxWeightUnits =
                std::uint64_t(effectiveMaxWeightPerSlab(*parameters, total) * kWeightUnit);
        }
    }
    const std::optional<TreeChecker::Count> total = checker.node(slabs.front().zFar, slabs.back().zNear, 0);
    return total && total->points == points.size() && checker.next == slabs.size();
}

} // namespace

void SlicingParameters::validate() const {
    if (maxPointsPerSlab < kMinPointsPerSlab || maxPointsPerSlab > kMaxPointsPerSlab)
        throw RangeError("max points per slab " + std::to_string(maxPointsPerSlab) + " outside [16, 10^7]");
    if (maxDepth < 0 || maxDepth > kMaxSlicingDepth)
        throw RangeError("max slicing depth " + std::to_string(maxDepth) + " outside [0, 30]");
    if (targetSlabCount && (*targetSlabCount < 1 || *targetSlabCount > kMaxTargetSlabCount))
        throw RangeError("target slab count " + std::to_string(*targetSlabCount) + " outside [1, 10^6]");
}

std::size_t effectiveMaxPointsPerSlab(const SlicingParameters& parameters, std::size_t pointCount) {
    parameters.validate();
    if (!parameters.targetSlabCount) return parameters.maxPointsPerSlab;
    const auto target = static_cast<std::size_t>(*parameters.targetSlabCount);
    const std::size_t perSlab = (pointCount + target - 1) / target;
    return std::clamp(perSlab, kMinPointsPerSlab, kMaxPointsPerSlab);
}

Slab rootSlab(const ViewPoints& points) {
    Slab slab;
    slab.end = points.size();
    if (points.empty()) return slab;
    const auto [lo, hi] = std::minmax_element(points.z.begin(), points.z.end());
    assert(std::all_of(points.z.begin(), points.z.end(), [](float z) { return std::isfinite(z); }));
    slab.zFar = *lo;
    slab.zNear = *hi;
    slab.thickness = slab.zNear - slab.zFar;
    return slab;
}

bool needsSplit(const Slab& slab, std::size_t maxPointsPerSlab, int maxDepth) {
    if (slab.size() <= maxPointsPerSlab || slab.depth >= maxDepth) return false;
    const double mid = midPlane(slab.zFar, slab.zNear);
    return slab.zFar < mid && mid < slab.zNear; // a zero (or unhalvable) thickness cannot be split
}

std::pair<Slab, Slab> splitSlab(ViewPoints& points, const Slab& slab) {
    const double mid = midPlane(slab.zFar, slab.zNear);
    const std::size_t split = partitionByZ(points, slab.begin, slab.end, mid);
    Slab back{slab.begin, split, slab.zFar, mid, mid - slab.zFar, slab.depth + 1};
    Slab front{split, slab.end, mid, slab.zNear, slab.zNear - mid, slab.depth + 1};
    return {back, front};
}

std::vector<Slab> sliceSlabs(ViewPoints& points, const SlicingParameters& parameters) {
    const std::size_t maxPoints = effectiveMaxPointsPerSlab(parameters, points.size()); // validates
    std::vector<Slab> slabs;
    if (points.empty()) return slabs;
    sliceRecursive(points, rootSlab(points), maxPoints, parameters.maxDepth, slabs);
    return slabs;
}

std::vector<Slab> sliceSlabs(ViewPoints& points, const SlicingParameters& parameters, double zFar,
                             double zNear) {
    const std::size_t maxPoints = effectiveMaxPointsPerSlab(parameters, points.size());
    if (!(std::isfinite(zFar) && std::isfinite(zNear) && zFar <= zNear))
        throw RangeError("slicing z range [" + std::to_string(zFar) + ", " + std::to_string(zNear) +
                         "] is not a finite interval");
    std::vector<Slab> slabs;
    if (points.empty()) return slabs;
    const Slab extent = rootSlab(points);
    if (extent.zFar < zFar || extent.zNear > zNear)
        throw RangeError("points' z range [" + std::to_string(extent.zFar) + ", " +
                         std::to_string(extent.zNear) + "] outside the slicing range [" +
                         std::to_string(zFar) + ", " + std::to_string(zNear) + "]");
    const Slab root{0, points.size(), zFar, zNear, zNear - zFar, 0};
    sliceRecursive(points, root, maxPoints, parameters.maxDepth, slabs);
    return slabs;
}

bool isValid(const ViewPoints& points, std::span<const Slab> slabs) {
    return checkSlabs(points, slabs, nullptr);
}

bool isValid(const ViewPoints& points, std::span<const Slab> slabs, const SlicingParameters& parameters) {
    return checkSlabs(points, slabs, &parameters);
}

double effectiveMaxWeightPerSlab(const SlicingParameters& parameters, double totalWeight) {
    parameters.validate();
    if (!parameters.targetSlabCount) return double(parameters.maxPointsPerSlab);
    // Rounded up to whole points, as effectiveMaxPointsPerSlab(): the same limit for unit weights.
    const double perSlab = std::ceil(totalWeight / *parameters.targetSlabCount);
    return std::clamp(perSlab, double(kMinPointsPerSlab), double(kMaxPointsPerSlab));
}

double slabWeight(const ViewPoints& points, const Slab& slab, std::span<const float> weights) {
    return double(slabWeightUnits(points, slab.begin, slab.end, weights)) / kWeightUnit;
}

bool needsSplit(const Slab& slab, double weight, double maxWeight, int maxDepth) {
    return weight > maxWeight && canHalve(slab, maxDepth);
}

std::vector<Slab> sliceSlabs(ViewPoints& points, const SlicingParameters& parameters,
                             std::span<const float> weights) {
    parameters.validate();
    const double total = checkedTotalWeight(points, weights);
    if (points.empty()) return {};
    return sliceWeighted(points, parameters, rootSlab(points), weights, total);
}

std::vector<Slab> sliceSlabs(ViewPoints& points, const SlicingParameters& parameters, double zFar,
                             double zNear, std::span<const float> weights) {
    parameters.validate();
    if (!(std::isfinite(zFar) && std::isfinite(zNear) && zFar <= zNear))
        throw RangeError("slicing z range [" + std::to_string(zFar) + ", " + std::to_string(zNear) +
                         "] is not a finite interval");
    const double total = checkedTotalWeight(points, weights);
    if (points.empty()) return {};
    const Slab extent = rootSlab(points);
    if (extent.zFar < zFar || extent.zNear > zNear)
        throw RangeError("points' z range [" + std::to_string(extent.zFar) + ", " +
                         std::to_string(extent.zNear) + "] outside the slicing range [" +
                         std::to_string(zFar) + ", " + std::to_string(zNear) + "]");
    return sliceWeighted(points, parameters, Slab{0, points.size(), zFar, zNear, zNear - zFar, 0}, weights, total);
}

bool isValid(const ViewPoints& points, std::span<const Slab> slabs, const SlicingParameters& parameters,
             std::span<const float> weights) {
    return checkSlabs(points, slabs, &parameters, weights);
}

void OpacityWeighting::validate() const {
    if (!(floor >= 0.0 && floor <= 1.0))
        throw RangeError("opacity weighting floor " + std::to_string(floor) + " outside [0, 1]");
    if (!(window >= 0.0 && window <= 0.5))
        throw RangeError("opacity weighting window " + std::to_string(window) + " outside [0, 0.5]");
}

std::vector<float> opacityWeights(std::span<const float> values, const TransferTable& table,
                                  const OpacityWeighting& weighting) {
    weighting.validate();
    std::vector<float> weights(values.size(), 1.0f);
    if (table.fullyTransparent() || values.empty()) return weights;
    // The maximum opacity over +-k samples of each sample: a sliding-window maximum (monotone deque).
    const std::vector<glm::vec4>& samples = table.samples();
    const std::size_t n = samples.size();
    const auto k = static_cast<std::size_t>(std::llround(weighting.window * double(n - 1)));
    std::vector<float> windowMax(n);
    std::deque<std::size_t> q; // sample indices, opacities decreasing
    std::size_t pushed = 0;
    float maxOpacity = 0.0f;
    for (std::size_t i = 0; i < n; ++i) {
        for (; pushed < n && pushed <= i + k; ++pushed) {
            while (!q.empty() && samples[q.back()].w <= samples[pushed].w)
                q.pop_back();
            q.push_back(pushed);
        }
        while (q.front() + k < i)
            q.pop_front();
        windowMax[i] = samples[q.front()].w;
        maxOpacity = std::max(maxOpacity, samples[i].w);
    }
    // Raw weights, then scaled to mean 1. A value between two samples takes the larger of their windows.
    std::vector<double> raw(values.size());
    double sum = 0.0;
    for (std::size_t i = 0; i < values.size(); ++i) {
        double a = 0.0;
        const double c = table.coordinate(values[i]);
        if (!std::isnan(c)) {
            const auto lo = static_cast<std::size_t>(std::floor(c));
            const std::size_t hi = std::min(n - 1, lo + 1);
            a = std::max(windowMax[lo], windowMax[hi]) / maxOpacity;
        }
        raw[i] = weighting.floor + (1.0 - weighting.floor) * a;
        sum += raw[i];
    }
    if (!(sum > 0.0)) return weights;
    const double scale = double(values.size()) / sum;
    for (std::size_t i = 0; i < values.size(); ++i) {
        const double w = std::round(raw[i] * scale * kWeightUnit) / kWeightUnit;
        weights[i] = float(std::min(w, kMaxPointWeight));
    }
    return weights;
}

} // namespace slabcast
