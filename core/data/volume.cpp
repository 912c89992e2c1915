// SPDX-License-Identifier: BSD-3-Clause
#include "data/volume.h"

#include "data/error.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

namespace slabcast {

void Bounds::extend(const glm::dvec3& p) {
    min = glm::min(min, p);
    max = glm::max(max, p);
}

double Bounds::diagonal() const { return isEmpty() ? 0.0 : glm::length(max - min); }

int cornerCount(CellType type) {
    switch (type) {
    case CellType::Tetra: return 4;
    case CellType::Hexahedron: return 8;
    case CellType::Wedge: return 6;
    case CellType::Pyramid: return 5;
    case CellType::Voxel: return 8;
    }
    return 0;
}

std::string_view cellTypeName(CellType type) {
    switch (type) {
    case CellType::Tetra: return "tetra";
    case CellType::Hexahedron: return "hexahedron";
    case CellType::Wedge: return "wedge";
    case CellType::Pyramid: return "pyramid";
    case CellType::Voxel: return "voxel";
    }
    return "unknown";
}

void Cells::add(CellType type, std::span<const std::uint32_t> corners) {
    types.push_back(type);
    connectivity.insert(connectivity.end(), corners.begin(), corners.end());
    offsets.push_back(connectivity.size());
}

void Cells::clear() {
    types.clear();
    offsets.assign(1, 0);
    connectivity.clear();
}

std::size_t Cells::memoryBytes() const {
    return types.capacity() * sizeof(CellType) + offsets.capacity() * sizeof(std::uint64_t) +
           connectivity.capacity() * sizeof(std::uint32_t);
}

void Volume::setPositions(std::size_t count, const std::function<glm::dvec3(std::size_t)>& get) {
    Bounds b;
    for (std::size_t i = 0; i < count; ++i) {
        const glm::dvec3 p = get(i);
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            throw Error("point " + std::to_string(i) + " has a non-finite coordinate (" + std::to_string(p.x) +
                        ", " + std::to_string(p.y) + ", " + std::to_string(p.z) + ")");
        b.extend(p);
    }
    m_bounds = b;
    origin = b.isEmpty() ? glm::dvec3(0.0) : b.centre();
    positions.resize(count);
    for (std::size_t i = 0; i < count; ++i) positions[i] = glm::vec3(get(i) - origin);
}

void Volume::setPositions(std::span<const glm::dvec3> points) {
    setPositions(points.size(), [&](std::size_t i) { return points[i]; });
}

Field& Volume::addField(std::string name, std::vector<float> values, std::string array, int component) {
    if (values.size() != positions.size())
        throw Error("field '" + name + "' has " + std::to_string(values.size()) + " values for " +
                    std::to_string(positions.size()) + " points");
    Field f;
    f.array = array.empty() ? name : std::move(array);
    f.name = std::move(name);
    f.component = component;
    f.values = std::move(values);
    fields.push_back(std::move(f));
    return fields.back();
}

void Volume::addArray(const std::string& name, int components, std::span<const double> interleaved) {
    if (components < 1) throw Error("array '" + name + "' has " + std::to_string(components) + " components");
    const std::size_t n = positions.size();
    if (interleaved.size() != n * static_cast<std::size_t>(components))
        throw Error("array '" + name + "' has " + std::to_string(interleaved.size()) + " values, expected " +
                    std::to_string(n) + " points x " + std::to_string(components) + " components");
    if (components == 1) {
        addField(name, std::vector<float>(interleaved.begin(), interleaved.end()), name, -1);
        return;
    }
    std::vector<float> magnitude(n);
    for (std::size_t i = 0; i < n; ++i) {
        double sum = 0.0;
        for (int c = 0; c < components; ++c) {
            const double v = interleaved[i * components + c];
            sum += v * v;
        }
        magnitude[i] = static_cast<float>(std::sqrt(sum));
    }
    addField(name + "_Magnitude", std::move(magnitude), name, -1);
    static constexpr const char* kXyz[] = {"_X", "_Y", "_Z"};
    for (int c = 0; c < components; ++c) {
        std::vector<float> values(n);
        for (std::size_t i = 0; i < n; ++i) values[i] = static_cast<float>(interleaved[i * components + c]);
        const std::string suffix = components == 3 ? kXyz[c] : "_" + std::to_string(c);
        addField(name + suffix, std::move(values), name, c);
    }
}

const Field* Volume::findField(std::string_view name) const {
    for (const Field& f : fields)
        if (f.name == name) return &f;
    return nullptr;
}

void Volume::setRelativePositions(const glm::dvec3& newOrigin, std::vector<glm::vec3> relative,
                                  const Bounds& bounds) {
    for (std::size_t i = 0; i < relative.size(); ++i) {
        const glm::vec3& p = relative[i];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            throw Error("point " + std::to_string(i) + " has a non-finite coordinate");
    }
    origin = newOrigin;
    positions = std::move(relative);
    m_bounds = bounds;
}

Volume Volume::gather(std::span<const std::uint32_t> indices) const {
    Volume out;
    out.sourcePath = sourcePath;
    out.format = format;
    out.origin = origin;
    out.m_bounds = m_bounds;
    out.positions.resize(indices.size());
    for (std::size_t i = 0; i < indices.size(); ++i) {
        if (indices[i] >= positions.size())
            throw Error("gather: point " + std::to_string(indices[i]) + " outside the " +
                        std::to_string(positions.size()) + " points");
        out.positions[i] = positions[indices[i]];
    }
    for (const Field& f : fields) {
        std::vector<float> values(indices.size());
        for (std::size_t i = 0; i < indices.size(); ++i)
            values[i] = f.values[indices[i]];
        out.addField(f.name, std::move(values), f.array, f.component);
    }
    return out;
}

void Volume::finalize() {
    finalize(true);
}

void Volume::finalize(bool computeSpacingStatistics) {
    const std::size_t n = positions.size();
    for (std::size_t c = 0; c < cells.size(); ++c)
        for (std::uint32_t v : cells.corners(c))
            if (v >= n)
                throw Error("cell " + std::to_string(c) + " refers to point " + std::to_string(v) +
                            ", but there are only " + std::to_string(n) + " points");
    for (Field& f : fields) {
        f.stats = computeFieldStats(f.values);
        if (f.stats.nanCount + f.stats.infCount > 0)
            warnings.push_back("field '" + f.name + "': " + std::to_string(f.stats.nanCount) + " NaN and " +
                               std::to_string(f.stats.infCount) + " Inf values (ignored in ranges)");
    }
    m_spacing = computeSpacingStatistics ? computeSpacing(positions) : SpacingStats{};
    if (m_spacing.duplicates > 0)
        warnings.push_back(std::to_string(m_spacing.duplicates) + " points duplicate an earlier point exactly");
    if (skippedCells > 0)
        warnings.push_back(std::to_string(skippedCells) + " cells that are not volume cells were skipped");
}

std::size_t Volume::memoryBytes() const {
    std::size_t bytes = positions.capacity() * sizeof(glm::vec3) + cells.memoryBytes();
    for (const Field& f : fields)
        bytes += f.values.capacity() * sizeof(float) +
                 (f.stats.linearHistogram.capacity() + f.stats.logHistogram.capacity()) * sizeof(std::uint64_t);
    return bytes;
}

void convertCellDataToPoints(Volume& volume, std::span<const glm::dvec3> points, const Cells& cells,
                             std::span<const CellArray> cellFields) {
    const std::size_t n = cells.size();
    for (const CellArray& a : cellFields)
        if (a.values.size() != n * static_cast<std::size_t>(a.components))
            throw Error("cell array '" + a.name + "' has " + std::to_string(a.values.size()) +
                        " values, expected " + std::to_string(n) + " cells x " + std::to_string(a.components));
    volume.setPositions(n, [&](std::size_t c) {
        glm::dvec3 sum(0.0);
        auto corners = cells.corners(c);
        for (std::uint32_t v : corners) {
            if (v >= points.size())
                throw Error("cell " + std::to_string(c) + " refers to point " + std::to_string(v) +
                            ", but there are only " + std::to_string(points.size()) + " points");
            sum += points[v];
        }
        return corners.empty() ? sum : sum / static_cast<double>(corners.size());
    });
    volume.fields.clear();
    volume.cells.clear();
    for (const CellArray& a : cellFields) volume.addArray(a.name, a.components, a.values);
}

// ---- Nearest-neighbour spacing -----------------------------------------------------------------------
// A kd-tree over point indices, built with nth_element; each query descends to the nearest leaf and then
// backtracks. Exact, O(n log n) expected, no CGAL (it is only statistics).

namespace {

struct KdTree {
    std::span<const glm::vec3> pts;
    std::vector<std::uint32_t> index;
    static constexpr std::size_t kLeaf = 8;

    explicit KdTree(std::span<const glm::vec3> p) : pts(p), index(p.size()) {
        std::iota(index.begin(), index.end(), 0u);
        build(0, index.size(), 0);
    }

    void build(std::size_t lo, std::size_t hi, int depth) {
        if (hi - lo <= kLeaf) return;
        const int axis = depth % 3;
        const std::size_t mid = (lo + hi) / 2;
        std::nth_element(index.begin() + lo, index.begin() + mid, index.begin() + hi,
                         [&](std::uint32_t a, std::uint32_t b) { return pts[a][axis] < pts[b][axis]; });
        build(lo, mid, depth + 1);
        build(mid + 1, hi, depth + 1);
    }

    // Nearest point with distance > 0 to q (duplicates of q are skipped and counted by the caller).
    void nearest(const glm::vec3& q, std::size_t lo, std::size_t hi, int depth, float& best2) const {
        if (hi - lo <= kLeaf) {
            for (std::size_t i = lo; i < hi; ++i) {
                const glm::vec3 d = pts[index[i]] - q;
                const float d2 = glm::dot(d, d);
                if (d2 > 0.0f && d2 < best2) best2 = d2;
            }
            return;
        }
        const int axis = depth % 3;
        const std::size_t mid = (lo + hi) / 2;
        const glm::vec3& m = pts[index[mid]];
        const glm::vec3 d = m - q;
        const float d2 = glm::dot(d, d);
        if (d2 > 0.0f && d2 < best2) best2 = d2;
        const float delta = q[axis] - m[axis];
        const bool leftFirst = delta < 0.0f;
        if (leftFirst) nearest(q, lo, mid, depth + 1, best2);
        else nearest(q, mid + 1, hi, depth + 1, best2);
        if (delta * delta < best2) {
            if (leftFirst) nearest(q, mid + 1, hi, depth + 1, best2);
            else nearest(q, lo, mid, depth + 1, best2);
        }
    }
};

std::size_t countDuplicates(std::span<const glm::vec3> positions) {
    std::vector<glm::vec3> sorted(positions.begin(), positions.end());
    auto less = [](const glm::vec3& a, const glm::vec3& b) {
        if (a.x != b.x) return a.x < b.x;
        if (a.y != b.y) return a.y < b.y;
        return a.z < b.z;
    };
    std::sort(sorted.begin(), sorted.end(), less);
    std::size_t dup = 0;
    for (std::size_t i = 1; i < sorted.size(); ++i)
        if (sorted[i] == sorted[i - 1]) ++dup;
    return dup;
}

} // namespace

SpacingStats computeSpacing(std::span<const glm::vec3> positions, std::size_t maxSamples) {
    SpacingStats s;
    if (positions.size() < 2) return s;
    s.duplicates = countDuplicates(positions);
    KdTree tree(positions);

    std::vector<std::uint32_t> samples;
    if (positions.size() <= maxSamples) {
        samples.resize(positions.size());
        std::iota(samples.begin(), samples.end(), 0u);
    } else {
        std::mt19937 rng(12345);
        samples.resize(maxSamples);
        for (auto& i : samples) i = static_cast<std::uint32_t>(rng() % positions.size());
    }
    std::vector<float> dist;
    dist.reserve(samples.size());
    for (std::uint32_t i : samples) {
        float best2 = std::numeric_limits<float>::infinity();
        tree.nearest(positions[i], 0, tree.index.size(), 0, best2);
        if (std::isfinite(best2)) dist.push_back(std::sqrt(best2));
    }
    if (dist.empty()) return s;
    s.sampled = dist.size();
    auto mid = dist.begin() + dist.size() / 2;
    std::nth_element(dist.begin(), mid, dist.end());
    s.median = *mid;
    auto [mn, mx] = std::minmax_element(dist.begin(), dist.end());
    s.min = *mn;
    s.max = *mx;
    return s;
}

} // namespace slabcast
