// SPDX-License-Identifier: BSD-3-Clause
// The only translation unit that includes CGAL's 2D triangulation (heavy to compile); everything else sees
// the plain functions of slab_mesher.h.
#include "pipeline/slab_mesher.h"

#include "data/error.h"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Spatial_sort_traits_adapter_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/property_map.h>
#include <CGAL/spatial_sort.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

namespace slabcast {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<std::uint32_t, Kernel>;
using Tds = CGAL::Triangulation_data_structure_2<VertexBase>;
using Triangulation = CGAL::Delaunay_triangulation_2<Kernel, Tds>;
using Point = Kernel::Point_2;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

bool isFinite(const glm::vec2& p) {
    return std::isfinite(p.x) && std::isfinite(p.y);
}

// Per-thread scratch for the points handed to CGAL, so that a meshing worker does not allocate per slab
// once the buffer has grown to its largest slab.
using IndexedPoint = std::pair<Point, std::uint32_t>;

std::vector<IndexedPoint>& scratch() {
    thread_local std::vector<IndexedPoint> points;
    return points;
}

// What CGAL's range insertion of (point, info) pairs does -- spatial (Hilbert) sort, then insertion with
// the previous vertex's face as the hint -- but sorting the pairs themselves (CGAL sorts indices into a
// copy, which costs cache misses) in a reused buffer, and keeping the lowest index of a set of equal
// points as the vertex's info, so the result does not depend on the sort's tie order. Returns the number
// of duplicates.
constexpr std::size_t kStopPollInterval = 4096;

std::size_t insertDataPoints(Triangulation& tr, std::span<const glm::vec2> points, std::size_t& skipped,
                             const std::stop_token& stop, bool& stopped) {
    std::vector<IndexedPoint>& s = scratch();
    s.clear();
    s.reserve(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
        if (!isFinite(points[i])) {
            ++skipped;
            continue;
        }
        s.emplace_back(Point(points[i].x, points[i].y), static_cast<std::uint32_t>(i));
    }
    using SortTraits =
        CGAL::Spatial_sort_traits_adapter_2<Kernel, CGAL::First_of_pair_property_map<IndexedPoint>>;
    CGAL::spatial_sort(s.begin(), s.end(), SortTraits());

    std::size_t duplicates = 0;
    Triangulation::Face_handle hint;
    std::size_t untilPoll = kStopPollInterval;
    for (const IndexedPoint& p : s) {
        if (--untilPoll == 0) {
            untilPoll = kStopPollInterval;
            if (stop.stop_requested()) {
                stopped = true;
                return duplicates;
            }
        }
        const std::size_t before = tr.number_of_vertices();
        const Triangulation::Vertex_handle v = tr.insert(p.first, hint);
        if (tr.number_of_vertices() > before) {
            v->info() = p.second;
        } else {
            ++duplicates;
            v->info() = std::min(v->info(), p.second);
        }
        hint = v->face();
    }
    return duplicates;
}

} // namespace

bool SlabMesh::isValid() const {
    if (positions.size() != values.size() || dataVertexCount > positions.size()) return false;
    if (triangles.size() % 3 != 0) return false;
    return std::all_of(triangles.begin(), triangles.end(),
                       [&](std::uint32_t i) { return i < positions.size(); });
}

namespace {

void clearMesh(SlabMesh& out) {
    out.positions.clear();
    out.values.clear();
    out.triangles.clear();
    out.polygonNearest.clear();
    out.dataVertexCount = 0;
    out.duplicatePoints = 0;
    out.skippedPoints = 0;
}

} // namespace

bool triangulateSlab(std::span<const glm::vec2> points, std::span<const float> values,
                     std::span<const glm::vec2> polygon, BoundaryMode mode, SlabMesh& out,
                     std::stop_token stop) {
    clearMesh(out);
    if (values.size() != points.size())
        throw RangeError("triangulateSlab: " + std::to_string(values.size()) + " values for " +
                         std::to_string(points.size()) + " points; the counts must be equal");
    if (mode == BoundaryMode::Hull) polygon = {};
    const std::size_t total = points.size() + polygon.size();
    if (total > std::numeric_limits<std::uint32_t>::max())
        throw RangeError("triangulateSlab: " + std::to_string(total) + " vertices outside [0, 2^32 - 1]");

    out.dataVertexCount = points.size();
    out.positions.reserve(total); // fresh storage is filled to size (the pipeline hands it to the viewport)
    out.values.reserve(total);
    out.positions.insert(out.positions.end(), points.begin(), points.end());
    out.positions.insert(out.positions.end(), polygon.begin(), polygon.end());
    out.values.insert(out.values.end(), values.begin(), values.end());

    Triangulation tr;
    bool stopped = false;
    out.duplicatePoints = insertDataPoints(tr, points, out.skippedPoints, stop, stopped);
    if (stopped) {
        clearMesh(out);
        return false;
    }

    // Polygon values are decided against the data points only, before the polygon joins the triangulation.
    for (const glm::vec2& p : polygon) {
        std::uint32_t nearest = SlabMesh::kNoPoint;
        if (mode == BoundaryMode::Nearest && isFinite(p) && tr.number_of_vertices() > 0)
            nearest = tr.nearest_vertex(Point(p.x, p.y))->info();
        out.polygonNearest.push_back(nearest);
        out.values.push_back(nearest == SlabMesh::kNoPoint ? kNaN : values[nearest]);
    }
    Triangulation::Face_handle hint;
    for (std::size_t j = 0; j < polygon.size(); ++j) {
        const glm::vec2& p = polygon[j];
        if (!isFinite(p)) {
            ++out.skippedPoints;
            continue;
        }
        const std::size_t before = tr.number_of_vertices();
        const Triangulation::Vertex_handle v = tr.insert(Point(p.x, p.y), hint);
        // A polygon vertex equal to a data point (or to an earlier polygon vertex) keeps the existing one.
        if (tr.number_of_vertices() > before) v->info() = static_cast<std::uint32_t>(points.size() + j);
        hint = v->face();
    }

    if (tr.dimension() < 2) return true; // empty, a point or collinear: no triangles, a valid mesh
    out.triangles.resize(3 * tr.number_of_faces());
    std::uint32_t* t = out.triangles.data();
    for (auto f = tr.finite_faces_begin(); f != tr.finite_faces_end(); ++f, t += 3) {
        t[0] = f->vertex(0)->info(); // CGAL faces are counter-clockwise
        t[1] = f->vertex(1)->info();
        t[2] = f->vertex(2)->info();
    }
    return true;
}

SlabMesh triangulateSlab(std::span<const glm::vec2> points, std::span<const float> values,
                         std::span<const glm::vec2> polygon, BoundaryMode mode) {
    SlabMesh mesh;
    triangulateSlab(points, values, polygon, mode, mesh);
    return mesh;
}

bool isDelaunay(const SlabMesh& mesh) {
    if (!mesh.isValid()) return false;
    const auto point = [&](std::uint32_t i) { return Point(mesh.positions[i].x, mesh.positions[i].y); };
    const std::size_t n = mesh.triangleCount();
    for (std::size_t t = 0; t < n; ++t) {
        const std::uint32_t* v = &mesh.triangles[3 * t];
        for (int k = 0; k < 3; ++k)
            if (!isFinite(mesh.positions[v[k]])) return false;
        if (CGAL::orientation(point(v[0]), point(v[1]), point(v[2])) != CGAL::LEFT_TURN) return false;
    }
    // Directed edges (a -> b) with the triangle's third vertex, sorted by edge for lookup of the reverse.
    struct Edge {
        std::uint64_t key;
        std::uint32_t opposite;
    };
    std::vector<Edge> edges;
    edges.reserve(3 * n);
    const auto key = [](std::uint32_t a, std::uint32_t b) { return (std::uint64_t{a} << 32) | b; };
    for (std::size_t t = 0; t < n; ++t) {
        const std::uint32_t* v = &mesh.triangles[3 * t];
        for (int k = 0; k < 3; ++k)
            edges.push_back({key(v[k], v[(k + 1) % 3]), v[(k + 2) % 3]});
    }
    std::sort(edges.begin(), edges.end(), [](const Edge& a, const Edge& b) { return a.key < b.key; });
    for (std::size_t i = 0; i + 1 < edges.size(); ++i)
        if (edges[i].key == edges[i + 1].key) return false; // an edge used twice in one direction
    for (const Edge& e : edges) {
        const auto a = static_cast<std::uint32_t>(e.key >> 32);
        const auto b = static_cast<std::uint32_t>(e.key & 0xffffffffu);
        if (a > b) continue; // each shared edge once
        const auto it = std::lower_bound(edges.begin(), edges.end(), key(b, a),
                                         [](const Edge& x, std::uint64_t k) { return x.key < k; });
        if (it == edges.end() || it->key != key(b, a)) continue; // a boundary edge
        // Triangle (a, b, c) is CCW; d, across the edge, must not lie strictly inside its circumcircle.
        if (CGAL::side_of_oriented_circle(point(a), point(b), point(e.opposite), point(it->opposite)) ==
            CGAL::ON_POSITIVE_SIDE)
            return false;
    }
    return true;
}

std::size_t rawDelaunayFaceCount(std::span<const glm::vec2> points) {
    std::vector<Point> cgalPoints;
    cgalPoints.reserve(points.size());
    for (const glm::vec2& p : points)
        cgalPoints.emplace_back(p.x, p.y);
    CGAL::Delaunay_triangulation_2<Kernel> tr;
    tr.insert(cgalPoints.begin(), cgalPoints.end());
    return tr.number_of_faces();
}

RawDelaunayParts rawDelaunayParts(std::span<const glm::vec2> points) {
    using Clock = std::chrono::steady_clock;
    std::vector<Point> cgalPoints;
    cgalPoints.reserve(points.size());
    for (const glm::vec2& p : points)
        cgalPoints.emplace_back(p.x, p.y);
    RawDelaunayParts parts;
    const auto t0 = Clock::now();
    CGAL::spatial_sort(cgalPoints.begin(), cgalPoints.end());
    const auto t1 = Clock::now();
    CGAL::Delaunay_triangulation_2<Kernel> tr;
    CGAL::Delaunay_triangulation_2<Kernel>::Face_handle hint;
    for (const Point& p : cgalPoints)
        hint = tr.insert(p, hint)->face();
    const auto t2 = Clock::now();
    parts.sortSeconds = std::chrono::duration<double>(t1 - t0).count();
    parts.insertSeconds = std::chrono::duration<double>(t2 - t1).count();
    parts.faces = tr.number_of_faces();
    return parts;
}

} // namespace slabcast
