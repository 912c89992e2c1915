// SPDX-License-Identifier: BSD-3-Clause
// The only translation unit that includes CGAL's 3D triangulation: it is heavy to compile (~15 s, ~1 GB),
// so it sits behind the plain functions of delaunay_3d.h and should change rarely.
#include "hierarchy/delaunay_3d.h"

#include "data/error.h"

#include <CGAL/Delaunay_triangulation_3.h>
#include <tbb/task_arena.h>
#include <CGAL/Delaunay_triangulation_cell_base_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Spatial_sort_traits_adapter_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <CGAL/property_map.h>
#include <CGAL/spatial_sort.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

namespace slabcast {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_3<std::uint32_t, Kernel>;
using CellBase = CGAL::Delaunay_triangulation_cell_base_3<Kernel>;
using Tds = CGAL::Triangulation_data_structure_3<VertexBase, CellBase, CGAL::Sequential_tag>;
using Triangulation = CGAL::Delaunay_triangulation_3<Kernel, Tds>;
using Point = Kernel::Point_3;

void checkInput(std::span<const glm::vec3> points) {
    if (points.size() > std::numeric_limits<std::uint32_t>::max())
        throw RangeError("Delaunay triangulation of " + std::to_string(points.size()) +
                         " points: more than 2^32 - 1 points are not supported");
    for (std::size_t i = 0; i < points.size(); ++i) {
        const glm::vec3& p = points[i];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            throw RangeError("Delaunay triangulation: point " + std::to_string(i) +
                             " has a NaN or infinite coordinate");
    }
}

// Inserts the points in CGAL's spatial (Hilbert) order with the previous vertex as the hint, which is what
// CGAL's range insertion does, but keeps the lowest index of a set of equal points as the vertex's info
// (CGAL's own pair-range insertion keeps whichever comes last in the sorted order).
std::size_t insertPoints(Triangulation& tr, std::span<const glm::vec3> points) {
    std::vector<Point> cgalPoints;
    cgalPoints.reserve(points.size());
    for (const glm::vec3& p : points) cgalPoints.emplace_back(p.x, p.y, p.z);
    // The property map's key type is std::size_t, so the sorted indices are too.
    std::vector<std::size_t> order(points.size());
    std::iota(order.begin(), order.end(), std::size_t{0});

    using PointMap = CGAL::Pointer_property_map<Point>::type;
    using SortTraits = CGAL::Spatial_sort_traits_adapter_3<Kernel, PointMap>;
    CGAL::spatial_sort(order.begin(), order.end(), SortTraits(CGAL::make_property_map(cgalPoints)));

    Triangulation::Vertex_handle hint;
    std::size_t duplicates = 0;
    for (const std::size_t i : order) {
        const auto index = static_cast<std::uint32_t>(i);
        const std::size_t before = tr.number_of_vertices();
        hint = tr.insert(cgalPoints[index], hint);
        if (tr.number_of_vertices() > before) {
            hint->info() = index;
        } else {
            ++duplicates;
            hint->info() = std::min(hint->info(), index);
        }
    }
    return duplicates;
}

// Builds a symmetric CSR adjacency from undirected edges (a, b), a != b, possibly repeated. `forEachEdge`
// is called twice with a callback (once to count, once to fill). Edges are bucketed by their lower
// endpoint and each small bucket is sorted and deduplicated: linear in the edges apart from the tiny
// per-vertex sorts, and much cheaper than sorting all edges globally.
template <class ForEachEdge>
Adjacency buildAdjacency(std::size_t pointCount, ForEachEdge&& forEachEdge) {
    std::vector<std::uint64_t> bucketStart(pointCount + 1, 0);
    forEachEdge([&](std::uint32_t a, std::uint32_t b) { ++bucketStart[std::min(a, b) + 1]; });
    for (std::size_t i = 0; i < pointCount; ++i) bucketStart[i + 1] += bucketStart[i];
    std::vector<std::uint32_t> higher(bucketStart[pointCount]);
    {
        std::vector<std::uint64_t> fill(bucketStart.begin(), bucketStart.end() - 1);
        forEachEdge([&](std::uint32_t a, std::uint32_t b) {
            if (a > b) std::swap(a, b);
            higher[fill[a]++] = b;
        });
    }

    // Deduplicate each bucket; count degrees in both directions.
    std::vector<std::uint32_t> uniqueCount(pointCount, 0);
    std::vector<std::uint64_t> rowEnd(pointCount + 1, 0); // degrees, then running offsets, in 64 bits
    for (std::size_t a = 0; a < pointCount; ++a) {
        auto first = higher.begin() + static_cast<std::ptrdiff_t>(bucketStart[a]);
        auto last = higher.begin() + static_cast<std::ptrdiff_t>(bucketStart[a + 1]);
        std::sort(first, last);
        last = std::unique(first, last);
        uniqueCount[a] = static_cast<std::uint32_t>(last - first);
        rowEnd[a + 1] += uniqueCount[a];
        for (auto it = first; it != last; ++it) ++rowEnd[*it + 1];
    }
    for (std::size_t i = 0; i < pointCount; ++i) rowEnd[i + 1] += rowEnd[i];
    if (rowEnd[pointCount] > std::numeric_limits<std::uint32_t>::max())
        throw RangeError("adjacency with " + std::to_string(rowEnd[pointCount]) +
                         " neighbour entries: more than 2^32 - 1 are not supported");
    Adjacency adj;
    adj.offsets.assign(rowEnd.begin(), rowEnd.end());
    rowEnd = {};

    // Fill in ascending order of the lower endpoint: row i first receives its lower neighbours (ascending,
    // appended while earlier rows are processed), then its higher ones (ascending), so rows come sorted.
    adj.neighbours.resize(adj.offsets[pointCount]);
    std::vector<std::uint32_t> pos(adj.offsets.begin(), adj.offsets.end() - 1);
    for (std::size_t a = 0; a < pointCount; ++a) {
        const std::uint64_t first = bucketStart[a];
        for (std::uint64_t k = first; k < first + uniqueCount[a]; ++k) {
            const std::uint32_t b = higher[k];
            adj.neighbours[pos[a]++] = b;
            adj.neighbours[pos[b]++] = static_cast<std::uint32_t>(a);
        }
    }
    return adj;
}

constexpr int kTetEdges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};

} // namespace

Tetrahedra delaunayTetrahedra(std::span<const glm::vec3> points) {
    checkInput(points);
    Tetrahedra result;
    Triangulation tr;
    result.duplicatePoints = insertPoints(tr, points);
    result.dimension = tr.dimension();
    if (tr.dimension() < 3) return result;
    result.cells.reserve(tr.number_of_finite_cells());
    for (auto c = tr.finite_cells_begin(); c != tr.finite_cells_end(); ++c)
        result.cells.push_back({c->vertex(0)->info(), c->vertex(1)->info(), c->vertex(2)->info(),
                                c->vertex(3)->info()});
    return result;
}

Adjacency delaunayAdjacency(std::span<const glm::vec3> points, int threads) {
    if (threads <= 1 || points.size() < 100000) return delaunayAdjacency(points);
    checkInput(points);
    // CGAL's parallel insertion: a lock grid over the bounding box, insertion in a oneTBB arena of `threads`.
    using ParallelTds = CGAL::Triangulation_data_structure_3<VertexBase, CellBase, CGAL::Parallel_tag>;
    using ParallelTriangulation =
        CGAL::Delaunay_triangulation_3<Kernel, ParallelTds, CGAL::Default,
                                       CGAL::Spatial_lock_grid_3<CGAL::Tag_priority_blocking>>;
    std::vector<std::pair<Point, std::uint32_t>> pairs;
    pairs.reserve(points.size());
    CGAL::Bbox_3 box;
    for (std::size_t i = 0; i < points.size(); ++i) {
        const Point p(points[i].x, points[i].y, points[i].z);
        box += p.bbox();
        pairs.emplace_back(p, std::uint32_t(i));
    }
    ParallelTriangulation::Lock_data_structure locks(box, 50);
    std::vector<std::array<std::uint32_t, 4>> cells;
    int dimension = -1;
    tbb::task_arena arena(threads);
    arena.execute([&] {
        ParallelTriangulation tr(pairs.begin(), pairs.end(), &locks);
        dimension = tr.dimension();
        if (dimension != 3) return;
        cells.reserve(tr.number_of_finite_cells());
        for (auto c = tr.finite_cells_begin(); c != tr.finite_cells_end(); ++c)
            cells.push_back({c->vertex(0)->info(), c->vertex(1)->info(), c->vertex(2)->info(),
                             c->vertex(3)->info()});
    });
    if (dimension != 3) return delaunayAdjacency(points); // degenerate: the sequential path handles it
    pairs = {};
    Adjacency adj = adjacencyFromTetrahedra(cells, points.size());
    adj.dimension = 3;
    return adj;
}

Adjacency delaunayAdjacency(std::span<const glm::vec3> points) {
    checkInput(points);
    Triangulation tr;
    const std::size_t duplicates = insertPoints(tr, points);
    const int dimension = tr.dimension();
    Adjacency adj;
    if (dimension == 3) {
        // Every finite edge of a 3D triangulation lies on a finite cell, so the cells give all edges.
        std::vector<std::array<std::uint32_t, 4>> cells;
        cells.reserve(tr.number_of_finite_cells());
        for (auto c = tr.finite_cells_begin(); c != tr.finite_cells_end(); ++c)
            cells.push_back({c->vertex(0)->info(), c->vertex(1)->info(), c->vertex(2)->info(),
                             c->vertex(3)->info()});
        tr.clear(); // free the triangulation before the edge buckets are allocated
        adj = adjacencyFromTetrahedra(cells, points.size());
    } else {
        adj = buildAdjacency(points.size(), [&](auto&& emit) {
            for (auto e = tr.finite_edges_begin(); e != tr.finite_edges_end(); ++e)
                emit(e->first->vertex(e->second)->info(), e->first->vertex(e->third)->info());
        });
    }
    adj.duplicatePoints = duplicates;
    adj.dimension = dimension;
    return adj;
}

Adjacency adjacencyFromTetrahedra(std::span<const std::array<std::uint32_t, 4>> cells, std::size_t pointCount) {
    if (pointCount > std::numeric_limits<std::uint32_t>::max())
        throw RangeError("adjacency of " + std::to_string(pointCount) +
                         " points: more than 2^32 - 1 points are not supported");
    for (std::size_t c = 0; c < cells.size(); ++c)
        for (std::uint32_t v : cells[c])
            if (v >= pointCount)
                throw RangeError("tetrahedron " + std::to_string(c) + " refers to point " + std::to_string(v) +
                                 ", but there are only " + std::to_string(pointCount) + " points");
    return buildAdjacency(pointCount, [&](auto&& emit) {
        for (const auto& cell : cells)
            for (const auto& e : kTetEdges)
                if (cell[e[0]] != cell[e[1]]) emit(cell[e[0]], cell[e[1]]);
    });
}

} // namespace slabcast
