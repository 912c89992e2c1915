// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "pipeline/view_points.h"

#include <cstddef>
#include <optional>
#include <span>
#include <utility>
#include <vector>

namespace slabcast {

class TransferTable;

/// One slab of the adaptive slicing: the contiguous subarray [begin, end) of the ViewPoints it was cut
/// from, and the z range of the halving that made it. z is view-space z relative to ViewPoints::origin.z;
/// the view looks along -z, so zFar < zNear. The range is half-open, [zFar, zNear), except for the
/// frontmost slab, which also holds the points at its zNear. The range is the slab's cell of the
/// halving, not its points' extent: a slab may be empty (the other half of a split held every point).
struct Slab {
    std::size_t begin = 0;
    std::size_t end = 0;
    double zFar = 0.0;      ///< back face (most negative z)
    double zNear = 0.0;     ///< front face
    double thickness = 0.0; ///< zNear - zFar, in data units (the view matrix is rigid)
    int depth = 0;          ///< halvings from the first slab

    std::size_t size() const { return end - begin; }
    bool empty() const { return end == begin; }
};

inline constexpr std::size_t kMinPointsPerSlab = 16;
inline constexpr std::size_t kMaxPointsPerSlab = 10'000'000;
inline constexpr int kMaxSlicingDepth = 30;
inline constexpr int kMaxTargetSlabCount = 1'000'000;

/// The paper's stop rule (section 2.2): a slab with more than `maxPointsPerSlab` points and a depth below
/// `maxDepth` is halved. With `targetSlabCount` set, the point limit is derived from the point count
/// instead (see effectiveMaxPointsPerSlab()), so that each level of a hierarchy gets a similar number of
/// slabs.
struct SlicingParameters {
    std::size_t maxPointsPerSlab = 10000; ///< in [16, 10^7]; ignored when targetSlabCount is set
    int maxDepth = 20;                    ///< in [0, 30]; 0 gives one slab
    std::optional<int> targetSlabCount;   ///< in [1, 10^6]

    /// Throws RangeError, naming the range, for a parameter outside it.
    void validate() const;
};

/// The point limit the slicer applies to `pointCount` points: `maxPointsPerSlab`, or with a target slab
/// count ceil(pointCount / targetSlabCount) clamped to [16, 10^7]. The halving then gives between about
/// the target and twice the target slabs for evenly spread points, more for clustered ones.
/// Throws RangeError as SlicingParameters::validate().
std::size_t effectiveMaxPointsPerSlab(const SlicingParameters& parameters, std::size_t pointCount);

/// Slices `points` adaptively (stage 2 of the slab pipeline): the first slab spans the points' z range;
/// every slab that the stop rule lets through is halved in thickness, its subarray partitioned in place
/// on z (all five arrays permuted together, not sorted), and both halves are sliced again. Returns the
/// slabs back to front (most negative z first), which is also their order in the arrays. Empty input
/// gives no slabs; points that all share one z give one slab of thickness 0. Every z must be finite
/// (transformToView() drops non-finite positions); this is asserted in debug builds.
/// Throws RangeError for parameters outside their ranges.
std::vector<Slab> sliceSlabs(ViewPoints& points, const SlicingParameters& parameters);

/// As above, with the first slab spanning [zFar, zNear] (view-space z relative to points.origin.z), e.g.
/// the z range of the data's bounding box. Throws RangeError when zFar > zNear, either is not finite, or
/// a point lies outside the range.
std::vector<Slab> sliceSlabs(ViewPoints& points, const SlicingParameters& parameters, double zFar,
                             double zNear);

// Building blocks, for a pool that hands the two halves of a split to different workers. Splits of
// disjoint slabs touch disjoint subarrays, so any order of them gives the same arrays and slabs as
// sliceSlabs().

/// The first slab: every point, spanning their z range (depth 0). An empty slab for no points.
Slab rootSlab(const ViewPoints& points);

/// Whether the stop rule halves `slab`: more than `maxPointsPerSlab` points, depth below `maxDepth`, and
/// a thickness that can still be halved.
bool needsSplit(const Slab& slab, std::size_t maxPointsPerSlab, int maxDepth);

/// Halves `slab`: partitions its subarray in place so that the points with z below the mid-plane come
/// first, and returns (back half, front half).
std::pair<Slab, Slab> splitSlab(ViewPoints& points, const Slab& slab);

/// Checks the slicing's invariants, for tests: equal array sizes; every point in exactly one slab (the
/// slabs tile [0, size) in order); z ranges disjoint, ordered back to front and covering the first slab's
/// range; each slab the product of exact halvings of the first slab; every point inside its slab's range.
/// Empty points need no slabs.
bool isValid(const ViewPoints& points, std::span<const Slab> slabs);

/// As above, and the stop rule of `parameters` obeyed: every slab that was halved had to be, and no
/// resulting slab should have been.
bool isValid(const ViewPoints& points, std::span<const Slab> slabs, const SlicingParameters& parameters);

// --- Weighted stop rule (opt-in; issue 9: slabs sized by the transfer function) ---------------------------
//
// Every point carries a weight in "points" (1 = an ordinary point), and a slab is halved when the sum of its
// points' weights, not their count, exceeds the limit. With opacityWeights() transparent points weigh about
// nothing (a transparent range ends up in one thick slab, which culling then drops) and the points near
// opaque values weigh more (thin slabs there), at about the same slab count. Weights are indexed by the
// point's source index (ViewPoints::index), so one array per volume, field and opacity serves every view.
// Sums are taken in fixed point (units of 1/1024 point, weights rounded to the nearest unit), so that they
// do not depend on the order the points are in: the partition, a parallel slicer and isValid() agree.
// Weights of 1 everywhere give exactly the slabs of the unweighted functions.

inline constexpr double kMaxPointWeight = 1 << 20; ///< weights in [0, 2^20]

/// The weight limit for points of total weight `totalWeight` (slabWeight() of the first slab):
/// `maxPointsPerSlab`, or with a target slab count ceil(totalWeight / targetSlabCount), clamped to
/// [16, 10^7]: for unit weights the limit of effectiveMaxPointsPerSlab(), so the same halving. Throws RangeError as SlicingParameters::validate().
double effectiveMaxWeightPerSlab(const SlicingParameters& parameters, double totalWeight);

/// Sum of the weights of `slab`'s points, weights[points.index[i]] for i in [begin, end), each rounded to
/// 1/1024 (exact in double, independent of the points' order). The caller guarantees the indices are inside
/// `weights` (sliceSlabs() checks it).
double slabWeight(const ViewPoints& points, const Slab& slab, std::span<const float> weights);

/// The weighted stop rule: halve a slab whose `weight` (slabWeight()) exceeds `maxWeight`, whose depth is
/// below `maxDepth` and whose thickness can still be halved. A slab of weight 0 is never halved.
bool needsSplit(const Slab& slab, double weight, double maxWeight, int maxDepth);

/// sliceSlabs() with the weighted stop rule. Throws RangeError for parameters outside their ranges, for a
/// weights span that has no entry for some point's index, and for a weight that is not in [0, 2^20] (NaN
/// included).
std::vector<Slab> sliceSlabs(ViewPoints& points, const SlicingParameters& parameters,
                             std::span<const float> weights);
std::vector<Slab> sliceSlabs(ViewPoints& points, const SlicingParameters& parameters, double zFar,
                             double zNear, std::span<const float> weights);

/// isValid(points, slabs, parameters) for the weighted stop rule.
bool isValid(const ViewPoints& points, std::span<const Slab> slabs, const SlicingParameters& parameters,
             std::span<const float> weights);

/// How opacityWeights() turns a transfer function's opacity into per-point weights.
struct OpacityWeighting {
    /// Weight of a fully transparent point relative to the most opaque one, in [0, 1]. 0: a transparent
    /// range is never split; 1: every point weighs the same (the unweighted rule).
    double floor = 0.0;
    /// Half-width, as a fraction of the transfer function's range in [0, 0.5], of the window whose maximum
    /// opacity a point takes: the points just outside an opaque band (where the opacity changes fast) weigh
    /// as much as the band, so the slabs are thin on both sides of its boundary surfaces.
    double window = 1.0 / 64.0;

    /// Throws RangeError, naming the member and its range.
    void validate() const;
};

/// Per-point weights for the weighted stop rule from `values` (a field's values, indexed like the volume's
/// points) and `table`'s opacity: floor + (1 - floor) * (maximum sampled opacity within the window around the
/// value's table coordinate) / (the table's maximum opacity), scaled so that their mean is 1 (the target
/// slab count then keeps its meaning), rounded to 1/1024 and clamped to [0, 2^20]. NaN values count as
/// transparent. A fully transparent table, or values that all map to zero opacity, give weights of 1.
/// Throws RangeError as OpacityWeighting::validate().
std::vector<float> opacityWeights(std::span<const float> values, const TransferTable& table,
                                  const OpacityWeighting& weighting = {});

} // namespace slabcast
