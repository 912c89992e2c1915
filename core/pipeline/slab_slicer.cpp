// SPDX-License-Identifier: BSD-3-Clause
#include "pipeline/slab_slicer.h"

#include "data/error.h"

#include <algorithm>
#include <cassert>
#include <cmath>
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

void sliceRecursive(ViewPoints& points, const Slab& slab, std::size_t maxPoints, int maxDepth,
                    std::vector<Slab>& out) {
    if (!needsSplit(slab, maxPoints, maxDepth)) {
        out.push_back(slab);
        return;
    }
    const auto [back, front] = splitSlab(points, slab);
    sliceRecursive(points, back, maxPoints, maxDepth, out); // back to front
    sliceRecursive(points, front, maxPoints, maxDepth, out);
}

bool sizesAgree(const ViewPoints& p) {
    const std::size_t n = p.z.size();
    return p.x.size() == n && p.y.size() == n && p.index.size() == n && p.value.size() == n;
}

// Walks the halving tree of [lo, hi] against the slab list in order; returns the number of points under
// the node, or nullopt when the slabs are not the leaves of exact halvings (or break the stop rule, when
// `maxPoints` is set).
struct TreeChecker {
    std::span<const Slab> slabs;
    std::optional<std::size_t> maxPoints;
    int maxDepth = 0;
    std::size_t next = 0;

    std::optional<std::size_t> node(double lo, double hi, int depth) {
        if (next >= slabs.size()) return std::nullopt;
        const Slab& s = slabs[next];
        if (s.depth == depth) {
            if (s.zFar != lo || s.zNear != hi || s.thickness != hi - lo) return std::nullopt;
            ++next;
            if (maxPoints && needsSplit(s, *maxPoints, maxDepth)) return std::nullopt;
            return s.size();
        }
        if (s.depth < depth || depth >= kMaxSlicingDepth) return std::nullopt;
        const double mid = midPlane(lo, hi);
        if (!(lo < mid && mid < hi)) return std::nullopt;
        const std::optional<std::size_t> back = node(lo, mid, depth + 1);
        if (!back) return std::nullopt;
        const std::optional<std::size_t> front = node(mid, hi, depth + 1);
        if (!front) return std::nullopt;
        const std::size_t count = *back + *front;
        if (maxPoints && !(count > *maxPoints && depth < maxDepth)) return std::nullopt;
        return count;
    }
};

bool checkSlabs(const ViewPoints& points, std::span<const Slab> slabs, const SlicingParameters* parameters) {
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

    TreeChecker checker{slabs, std::nullopt, 0, 0};
    if (parameters) {
        checker.maxPoints = effectiveMaxPointsPerSlab(*parameters, points.size());
        checker.maxDepth = parameters->maxDepth;
    }
    const std::optional<std::size_t> total = checker.node(slabs.front().zFar, slabs.back().zNear, 0);
    return total && *total == points.size() && checker.next == slabs.size();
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

} // namespace slabcast
