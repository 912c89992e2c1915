// SPDX-License-Identifier: BSD-3-Clause
#include "hierarchy/hierarchy.h"

#include "data/error.h"
#include "data/memory_budget.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <deque>
#include <numeric>
#include <string>
#include <thread>

namespace slabcast {
namespace {

enum class Colour : std::uint8_t { Black, White, Grey };

// Indices of the input points with the duplicates of an earlier point removed (exact equality of the
// stored coordinates), ascending.
std::vector<std::uint32_t> distinctPoints(const Volume& volume, std::size_t& duplicates) {
    const std::size_t n = volume.pointCount();
    std::vector<std::uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);
    const auto key = [&](std::uint32_t i) {
        const glm::vec3& p = volume.positions[i];
        return std::make_tuple(p.x, p.y, p.z);
    };
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return key(a) < key(b); });
    std::vector<char> keep(n, 1);
    duplicates = 0;
    for (std::size_t k = 1; k < n; ++k)
        if (key(order[k]) == key(order[k - 1])) {
            keep[order[k]] = 0; // stable: the earlier index of equal points comes first and stays
            ++duplicates;
        }
    std::vector<std::uint32_t> out;
    out.reserve(n - duplicates);
    for (std::uint32_t i = 0; i < n; ++i)
        if (keep[i]) out.push_back(i);
    return out;
}

} // namespace

std::vector<std::uint32_t> maximalIndependentSet(const Adjacency& graph) {
    const std::size_t n = graph.pointCount();
    std::vector<Colour> colour(n, Colour::Black);
    std::vector<char> queued(n, 0);
    std::vector<std::uint32_t> queue; // FIFO as a vector with a read position: every point enters once
    queue.reserve(n);
    std::vector<std::uint32_t> selected;
    std::size_t head = 0;
    std::uint32_t nextStart = 0;
    while (true) {
        if (head == queue.size()) {
            while (nextStart < n && colour[nextStart] == Colour::Grey)
                ++nextStart;
            if (nextStart == n) break;
            // A point not yet grey is not yet queued either (queued points turn grey before the queue empties).
            queue.push_back(nextStart);
            queued[nextStart] = 1;
        }
        const std::uint32_t p = queue[head++];
        if (colour[p] == Colour::Black) {
            selected.push_back(p);
            for (std::uint32_t q : graph.neighboursOf(p))
                if (colour[q] == Colour::Black) colour[q] = Colour::White;
        }
        if (colour[p] != Colour::Grey) {
            for (std::uint32_t q : graph.neighboursOf(p))
                if (!queued[q]) {
                    queued[q] = 1;
                    queue.push_back(q);
                }
        }
        colour[p] = Colour::Grey;
    }
    std::sort(selected.begin(), selected.end());
    return selected;
}

bool isIndependent(const Adjacency& graph, std::span<const std::uint32_t> selected) {
    std::vector<char> in(graph.pointCount(), 0);
    for (std::uint32_t s : selected) {
        if (s >= graph.pointCount()) return false;
        in[s] = 1;
    }
    for (std::uint32_t s : selected)
        for (std::uint32_t q : graph.neighboursOf(s))
            if (in[q]) return false;
    return true;
}

bool isMaximal(const Adjacency& graph, std::span<const std::uint32_t> selected) {
    std::vector<char> in(graph.pointCount(), 0);
    for (std::uint32_t s : selected) {
        if (s >= graph.pointCount()) return false;
        in[s] = 1;
    }
    for (std::size_t p = 0; p < graph.pointCount(); ++p) {
        if (in[p]) continue;
        const auto nb = graph.neighboursOf(p);
        if (std::none_of(nb.begin(), nb.end(), [&](std::uint32_t q) { return in[q] != 0; })) return false;
    }
    return true;
}

void HierarchyOptions::validate() const {
    if (minPoints < 4 || minPoints > 1'000'000'000)
        throw RangeError("hierarchy min points " + std::to_string(minPoints) + " outside [4, 10^9]");
    if (!(maxKeptFraction > 0.0 && maxKeptFraction < 1.0))
        throw RangeError("hierarchy max kept fraction " + std::to_string(maxKeptFraction) + " outside (0, 1)");
    if (maxLevels < 1 || maxLevels > 64)
        throw RangeError("hierarchy max levels " + std::to_string(maxLevels) + " outside [1, 64]");
    if (threads < 0 || threads > 256)
        throw RangeError("hierarchy threads " + std::to_string(threads) + " outside [0, 256]");
}

bool Hierarchy::isValid() const {
    if (levels.empty() || levels.size() != levelCounts.size()) return false;
    for (std::size_t k = 0; k < levels.size(); ++k) {
        if (!levels[k] || levels[k]->pointCount() != levelCounts[k]) return false;
        if (k > 0 && !(levelCounts[k] < levelCounts[k - 1])) return false;
        const Volume& fine = *levels[0];
        const Volume& v = *levels[k];
        if (v.fields.size() != fine.fields.size()) return false;
        if (std::memcmp(v.positions.data(), fine.positions.data(), v.positions.size() * sizeof(glm::vec3)) != 0)
            return false;
        for (std::size_t f = 0; f < v.fields.size(); ++f)
            if (std::memcmp(v.fields[f].values.data(), fine.fields[f].values.data(),
                            v.fields[f].values.size() * sizeof(float)) != 0)
                return false;
    }
    return true;
}

Hierarchy buildHierarchy(const Volume& volume, const HierarchyOptions& options) {
    options.validate();
    {
        // The measured peak above the input is 650-700 bytes a point from 100K points up (README, Hierarchy),
        // most of it CGAL's 3D triangulation of level 0. Take a little less plus the levels' own copies
        // (the finest and about a sixth more), so that only a build that cannot fit is refused.
        constexpr std::uint64_t kBuildBytesPerPoint = 512;
        const std::uint64_t n = volume.pointCount();
        const std::uint64_t levelBytes = n * (12 + 4 * std::uint64_t(volume.fields.size())) * 7 / 6;
        const std::string what = "to build the hierarchy of " + formatCount(n) + " points";
        if (auto shortfall = memoryShortfall(n * kBuildBytesPerPoint + levelBytes, what))
            throw Error(volume.sourcePath.empty() ? *shortfall : volume.sourcePath + ": " + *shortfall);
    }
    using Clock = std::chrono::steady_clock;
    Hierarchy h;
    h.sourcePath = volume.sourcePath;
    const auto t0 = Clock::now();
    // members[k]: the points of level k as indices into the input, ascending.
    std::vector<std::vector<std::uint32_t>> members;
    members.push_back(distinctPoints(volume, h.duplicatesMerged));
    h.reports.push_back({members[0].size(), 0.0, std::chrono::duration<double>(Clock::now() - t0).count(), 0});
    if (options.progress) options.progress(0, h.reports.back());

    while (members.back().size() > options.minPoints && int(members.size()) < options.maxLevels) {
        if (options.stop.stop_requested()) throw Error("hierarchy build cancelled");
        const auto tl = Clock::now();
        const std::vector<std::uint32_t>& level = members.back();
        std::vector<glm::vec3> points(level.size());
        for (std::size_t i = 0; i < level.size(); ++i)
            points[i] = volume.positions[level[i]];
        const int threads = options.threads > 0 ? options.threads : int(std::max(1u, std::thread::hardware_concurrency()));
        const Adjacency graph = delaunayAdjacency(points, threads);
        points = {};
        if (graph.edgeCount() == 0) break; // a single point or all equal: nothing to decimate
        const std::vector<std::uint32_t> selected = maximalIndependentSet(graph);
        if (double(selected.size()) > options.maxKeptFraction * double(level.size())) break;
        std::vector<std::uint32_t> next(selected.size());
        for (std::size_t i = 0; i < selected.size(); ++i)
            next[i] = level[selected[i]];
        LevelReport report;
        report.points = next.size();
        report.ratio = double(level.size()) / double(next.size());
        report.seconds = std::chrono::duration<double>(Clock::now() - tl).count();
        report.adjacencyBytes = (graph.offsets.size() + graph.neighbours.size()) * sizeof(std::uint32_t);
        members.push_back(std::move(next));
        h.reports.push_back(report);
        if (options.progress) options.progress(members.size() - 1, report);
    }

    // The file order: coarsest level first, then each finer level's new points, ascending within a block.
    const std::size_t levelCount = members.size();
    std::vector<std::uint8_t> finestLevelOf(volume.pointCount(), 0); // the coarsest level holding the point
    for (std::size_t k = 1; k < levelCount; ++k)
        for (std::uint32_t i : members[k])
            finestLevelOf[i] = std::uint8_t(k);
    std::vector<std::uint32_t> order;
    order.reserve(members[0].size());
    for (std::size_t k = levelCount; k-- > 0;)
        for (std::uint32_t i : members[0])
            if (finestLevelOf[i] == k) order.push_back(i);
    Volume finest = volume.gather(order);
    finest.finalize(false);
    auto shared = std::make_shared<const Volume>(std::move(finest));
    h.inputIndex = std::move(order);
    for (std::size_t k = 0; k < levelCount; ++k) {
        h.levelCounts.push_back(members[k].size());
        if (k == 0) {
            h.levels.push_back(shared);
            continue;
        }
        std::vector<std::uint32_t> prefix(members[k].size());
        std::iota(prefix.begin(), prefix.end(), 0u);
        Volume level = shared->gather(prefix);
        level.finalize(false);
        h.levels.push_back(std::make_shared<const Volume>(std::move(level)));
    }
    if (options.stop.stop_requested()) throw Error("hierarchy build cancelled");
    h.boundary = options.boundary ? options.boundary : std::make_shared<const BoundarySurface>(boundaryOf(volume));
    return h;
}

Hierarchy hierarchyFromLevels(std::vector<std::shared_ptr<const Volume>> levels) {
    Hierarchy h;
    h.levels = std::move(levels);
    for (const auto& v : h.levels)
        h.levelCounts.push_back(v ? v->pointCount() : 0);
    if (!h.isValid()) throw Error("hierarchy levels do not form a chain of prefixes");
    if (!h.levels.empty()) h.sourcePath = h.levels[0]->sourcePath;
    return h;
}

} // namespace slabcast
