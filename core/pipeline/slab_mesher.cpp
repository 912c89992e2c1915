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

// The sorted-input path (issue 9): the points in a given order (an earlier frame's spatial order), each
// from the previous point's face, no sort and no copy; points the order leaves out follow in index order.
// `seen` marks the indices of `order` (validated by the caller).
std::size_t insertDataPointsInOrder(Triangulation& tr, std::span<const glm::vec2> points,
                                    std::span<const std::uint32_t> order, const std::vector<std::uint8_t>& seen,
                                    std::size_t& skipped, const std::stop_token& stop, bool& stopped) {
    std::size_t duplicates = 0;
    Triangulation::Face_handle hint;
    std::size_t untilPoll = kStopPollInterval;
    const auto insertOne = [&](std::uint32_t i) {
        if (--untilPoll == 0) {
            untilPoll = kStopPollInterval;
            if (stop.stop_requested()) {
                stopped = true;
                return false;
            }
        }
        const glm::vec2& q = points[i];
        if (!isFinite(q)) {
            ++skipped;
            return true;
        }
        const std::size_t before = tr.number_of_vertices();
        const Triangulation::Vertex_handle v = tr.insert(Point(q.x, q.y), hint);
        if (tr.number_of_vertices() > before) {
            v->info() = i;
        } else {
            ++duplicates;
            v->info() = std::min(v->info(), i);
        }
        hint = v->face();
        return true;
    };
    for (const std::uint32_t i : order)
        if (!insertOne(i)) return duplicates;
    if (order.size() < points.size())
        for (std::size_t i = 0; i < points.size(); ++i)
            if (!seen[i] && !insertOne(static_cast<std::uint32_t>(i))) return duplicates;
    return duplicates;
}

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

namespace {

// triangulateSlab and triangulateSlabInOrder: `order` null sorts spatially, otherwise inserts in that order
// (already validated, `seen` marking its indices).
bool triangulate(std::span<const glm::vec2> points, std::span<const float> values,
                 std::span<const glm::vec2> polygon, BoundaryMode mode, SlabMesh& out, const std::stop_token& stop,
                 const std::span<const std::uint32_t>* order, const std::vector<std::uint8_t>* seen) {
    if (mode == BoundaryMode::Hull) polygon = {};
    const std::size_t total = points.size() + polygon.size(); // checked by checkCounts

    out.dataVertexCount = points.size();
    out.positions.reserve(total); // fresh storage is filled to size (the pipeline hands it to the viewport)
    out.values.reserve(total);
    out.positions.insert(out.positions.end(), points.begin(), points.end());
    out.positions.insert(out.positions.end(), polygon.begin(), polygon.end());
    out.values.insert(out.values.end(), values.begin(), values.end());

    Triangulation tr;
    bool stopped = false;
    out.duplicatePoints = order ? insertDataPointsInOrder(tr, points, *order, *seen, out.skippedPoints, stop, stopped)
                                : insertDataPoints(tr, points, out.skippedPoints, stop, stopped);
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

void checkCounts(std::span<const glm::vec2> points, std::span<const float> values, std::span<const glm::vec2> polygon,
                 BoundaryMode mode, const char* function) {
    if (values.size() != points.size())
        throw RangeError(std::string(function) + ": " + std::to_string(values.size()) + " values for " +
                         std::to_string(points.size()) + " points; the counts must be equal");
    const std::size_t total = points.size() + (mode == BoundaryMode::Hull ? 0 : polygon.size());
    if (total > std::numeric_limits<std::uint32_t>::max())
        throw RangeError(std::string(function) + ": " + std::to_string(total) + " vertices outside [0, 2^32 - 1]");
}

} // namespace

bool triangulateSlab(std::span<const glm::vec2> points, std::span<const float> values,
                     std::span<const glm::vec2> polygon, BoundaryMode mode, SlabMesh& out,
                     std::stop_token stop) {
    clearMesh(out);
    checkCounts(points, values, polygon, mode, "triangulateSlab");
    return triangulate(points, values, polygon, mode, out, stop, nullptr, nullptr);
}

bool triangulateSlabInOrder(std::span<const glm::vec2> points, std::span<const float> values,
                            std::span<const glm::vec2> polygon, BoundaryMode mode,
                            std::span<const std::uint32_t> order, SlabMesh& out, std::stop_token stop) {
    clearMesh(out);
    checkCounts(points, values, polygon, mode, "triangulateSlabInOrder");
    thread_local std::vector<std::uint8_t> seen;
    seen.assign(points.size(), 0);
    for (const std::uint32_t i : order) {
        if (i >= points.size() || seen[i])
            throw RangeError("triangulateSlabInOrder: index " + std::to_string(i) +
                             (i >= points.size() ? " outside [0, " + std::to_string(points.size()) + ")"
                                                 : std::string(" repeated in the order")));
        seen[i] = 1;
    }
    return triangulate(points, values, polygon, mode, out, stop, &order, &seen);
}

std::vector<std::uint32_t> spatialOrder(std::span<const glm::vec2> points) {
    std::vector<IndexedPoint>& s = scratch();
    s.clear();
    s.reserve(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
        if (isFinite(points[i])) s.emplace_back(Point(points[i].x, points[i].y), static_cast<std::uint32_t>(i));
    using SortTraits =
        CGAL::Spatial_sort_traits_adapter_2<Kernel, CGAL::First_of_pair_property_map<IndexedPoint>>;
    CGAL::spatial_sort(s.begin(), s.end(), SortTraits());
    std::vector<std::uint32_t> order(s.size());
    for (std::size_t i = 0; i < s.size(); ++i)
        order[i] = s[i].second;
    return order;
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


namespace {

// Temporal coherence: the repair of a moved slab's previous triangulation. Triangles are kept as the mesh's
// index triples; half-edge h = 3 t + k runs from corner k of triangle t to corner k + 1, and twin[h] is the
// half-edge of the neighbouring triangle across it (kNone on the boundary).
constexpr std::uint32_t kNone = 0xffffffffu;

struct RepairScratch {
    std::vector<std::uint32_t> twin;        // per half-edge
    std::vector<std::uint32_t> start;       // per vertex + 1: half-edges by start vertex (CSR offsets)
    std::vector<std::uint32_t> byStart;     // per half-edge, grouped by start vertex
    std::vector<std::uint32_t> boundaryOut; // per vertex: the boundary half-edge leaving it, or kNone
    std::vector<std::uint32_t> pending;     // half-edges to test
    std::vector<std::pair<std::uint32_t, std::uint32_t>> hull; // (vertex, boundary half-edge into it)
    std::vector<glm::vec2> old;             // the previous positions, per vertex
    std::vector<std::uint32_t> vertexEdge;  // per vertex: a half-edge leaving it, or kNone
    std::vector<std::uint32_t> inverted;    // triangles to get rid of
    std::vector<std::uint32_t> freeSlots;   // triangles removed
    std::vector<std::uint32_t> removed;     // vertices taken out, to insert again
    std::vector<std::uint32_t> hint;        // per vertex: a neighbour it had when it was taken out
    std::vector<std::uint32_t> link, linkTwin; // the star being retriangulated
};

RepairScratch& repairScratch() {
    thread_local RepairScratch s;
    return s;
}

inline std::uint32_t nextHalfEdge(std::uint32_t h) {
    return h % 3 == 2 ? h - 2 : h + 1;
}

SlabRepair repairInPlace(SlabMesh& mesh, SlabRepairStats& st, const std::stop_token& stop) {
    RepairScratch& s = repairScratch();
    const std::vector<glm::vec2>& old = s.old;
    std::vector<std::uint32_t>& tri = mesh.triangles;
    const std::vector<glm::vec2>& pos = mesh.positions;
    const auto n = static_cast<std::uint32_t>(pos.size());
    const auto point = [&](std::uint32_t i) { return Point(pos[i].x, pos[i].y); };
    const std::size_t halfEdges = tri.size();
    if (halfEdges + 3 * std::size_t{n} >= kNone) return SlabRepair::FallbackUnsupported;

    // 0. Points that were exact duplicates of another (not referenced by any triangle) must still coincide
    //    with a referenced point of lower index (the one triangulateSlab would reference); coincident points
    //    of the data, which every view projects to one place, are the common case.
    if (mesh.duplicatePoints > 0) {
        std::vector<std::uint8_t> referenced(n, 0);
        for (std::size_t h = 0; h < halfEdges; ++h) {
            if (tri[h] >= n) return SlabRepair::FallbackUnsupported;
            referenced[tri[h]] = 1;
        }
        struct Unreferenced {
            glm::vec2 p;
            std::uint32_t index;
            bool matched;
        };
        std::vector<Unreferenced> loose;
        for (std::uint32_t i = 0; i < n; ++i)
            if (!referenced[i]) loose.push_back({pos[i], i, false});
        if (loose.size() != mesh.duplicatePoints) return SlabRepair::FallbackUnsupported;
        const auto less = [](const glm::vec2& a, const glm::vec2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); };
        std::sort(loose.begin(), loose.end(),
                  [&](const Unreferenced& a, const Unreferenced& b) { return less(a.p, b.p); });
        for (std::uint32_t i = 0; i < n; ++i) {
            if (!referenced[i]) continue;
            auto it = std::lower_bound(loose.begin(), loose.end(), pos[i],
                                       [&](const Unreferenced& a, const glm::vec2& b) { return less(a.p, b); });
            for (; it != loose.end() && it->p == pos[i]; ++it) {
                if (it->index < i) return SlabRepair::FallbackUnsupported; // the equal set changed its lowest
                it->matched = true;
            }
        }
        for (const Unreferenced& u : loose)
            if (!u.matched) return SlabRepair::FallbackUnsupported;
    }

    // 1. Every kept triangle must still be counter-clockwise with positive area (exact, filtered). All are
    //    tested, so that the statistics tell how many inverted.
    s.inverted.clear();
    for (std::size_t h = 0; h < halfEdges; h += 3) {
        if (tri[h] >= n || tri[h + 1] >= n || tri[h + 2] >= n) return SlabRepair::FallbackUnsupported;
        if (CGAL::orientation(point(tri[h]), point(tri[h + 1]), point(tri[h + 2])) != CGAL::LEFT_TURN)
            s.inverted.push_back(static_cast<std::uint32_t>(h / 3));
    }
    st.invertedTriangles = s.inverted.size();
    // A large motion: more inverted triangles than vertices the local repair may take out. Falling back
    // here costs only the orientation pass (measured: 5 degrees per frame inverts ~15% of a slab's triangles).
    if (s.inverted.size() > std::max<std::size_t>(32, n / 16)) return SlabRepair::FallbackInverted;

    // 2. Adjacency: half-edges grouped by start vertex (counting sort), then each twin found among the
    //    half-edges leaving the end vertex (about six).
    s.start.assign(std::size_t{n} + 1, 0);
    for (std::size_t h = 0; h < halfEdges; ++h)
        ++s.start[tri[h] + 1];
    for (std::uint32_t v = 0; v < n; ++v)
        s.start[v + 1] += s.start[v];
    s.byStart.resize(halfEdges);
    for (std::size_t h = 0; h < halfEdges; ++h)
        s.byStart[s.start[tri[h]]++] = static_cast<std::uint32_t>(h);
    // s.start[v] is now the end of v's group, which is the beginning of v + 1's.
    const auto groupBegin = [&](std::uint32_t v) { return v == 0 ? 0u : s.start[v - 1]; };
    s.twin.assign(halfEdges, kNone);
    for (std::size_t h = 0; h < halfEdges; ++h) {
        if (s.twin[h] != kNone) continue;
        const std::uint32_t a = tri[h], b = tri[nextHalfEdge(static_cast<std::uint32_t>(h))];
        for (std::uint32_t i = groupBegin(b); i < s.start[b]; ++i) {
            const std::uint32_t g = s.byStart[i];
            if (tri[nextHalfEdge(g)] != a) continue;
            if (s.twin[g] != kNone) return SlabRepair::FallbackUnsupported; // not a manifold mesh
            s.twin[h] = g;
            s.twin[g] = static_cast<std::uint32_t>(h);
            break;
        }
    }

    s.vertexEdge.resize(n);
    for (std::uint32_t v = 0; v < n; ++v)
        s.vertexEdge[v] = groupBegin(v) < s.start[v] ? s.byStart[groupBegin(v)] : kNone;

    const auto isDead = [&](std::uint32_t t) { return tri[3 * t] == kNone; };
    const auto link = [&](std::uint32_t x, std::uint32_t y) {
        s.twin[x] = y;
        if (y != kNone) s.twin[y] = x;
    };
    const auto newTriangle = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
        std::uint32_t t;
        if (!s.freeSlots.empty()) {
            t = s.freeSlots.back();
            s.freeSlots.pop_back();
        } else {
            t = static_cast<std::uint32_t>(tri.size() / 3);
            tri.resize(tri.size() + 3);
            s.twin.resize(s.twin.size() + 3, kNone);
        }
        tri[3 * t] = a, tri[3 * t + 1] = b, tri[3 * t + 2] = c;
        s.vertexEdge[a] = 3 * t, s.vertexEdge[b] = 3 * t + 1, s.vertexEdge[c] = 3 * t + 2;
        return t;
    };

    // 2b. Inverted triangles: take a vertex of each out (retriangulating its star at the previous
    //     positions, where it was valid) until every triangle left is counter-clockwise at the new positions;
    //     the vertices taken out go back in by ordinary Delaunay insertion after the flips (step 6). Vertices
    //     on the boundary are not taken out; too many taken out (a large motion) falls back.
    s.freeSlots.clear();
    s.removed.clear();
    if (!s.inverted.empty()) {
        s.hint.resize(n);
        const std::size_t limit = std::max<std::size_t>(32, n / 16);
        const auto oldPoint = [&](std::uint32_t i) { return Point(old[i].x, old[i].y); };
        // Takes v out: Taken, OnBoundary (nothing changed) or Broken (the star could not be ear-clipped).
        enum class Out { Taken, OnBoundary, Broken };
        const auto takeOut = [&](std::uint32_t v) {
            const std::uint32_t h0 = s.vertexEdge[v];
            if (h0 == kNone) return Out::OnBoundary;
            s.link.clear();
            s.linkTwin.clear();
            std::uint32_t h = h0;
            do { // h leaves v; triangle (v, link[i], link[i + 1]) counter-clockwise
                const std::uint32_t hn = nextHalfEdge(h);
                s.link.push_back(tri[hn]);
                s.linkTwin.push_back(s.twin[hn]);
                h = s.twin[nextHalfEdge(hn)];
                if (h == kNone || s.link.size() > 1000) return Out::OnBoundary;
            } while (h != h0);
            const std::size_t k = s.link.size();
            if (k < 3) return Out::OnBoundary;
            // Free the star's triangles.
            h = h0;
            for (std::size_t i = 0; i < k; ++i) {
                const std::uint32_t next = s.twin[nextHalfEdge(nextHalfEdge(h))];
                const std::uint32_t t = h / 3;
                for (int j = 0; j < 3; ++j) {
                    if (s.twin[3 * t + j] != kNone && s.twin[s.twin[3 * t + j]] == 3 * t + j)
                        s.twin[s.twin[3 * t + j]] = kNone;
                    s.twin[3 * t + j] = kNone;
                }
                tri[3 * t] = kNone;
                s.freeSlots.push_back(t);
                h = next;
            }
            // Ear-clip the link polygon at the previous positions; linkTwin[i] is the half-edge outside
            // across link[i] -> link[i + 1].
            while (s.link.size() > 3) {
                const std::size_t m = s.link.size();
                std::size_t ear = m;
                for (std::size_t i = 0; i < m && ear == m; ++i) {
                    const std::uint32_t a = s.link[(i + m - 1) % m], b = s.link[i], c = s.link[(i + 1) % m];
                    if (CGAL::orientation(oldPoint(a), oldPoint(b), oldPoint(c)) != CGAL::LEFT_TURN) continue;
                    bool empty = true;
                    for (std::size_t j = 0; j < m && empty; ++j) {
                        const std::uint32_t q = s.link[j];
                        if (q == a || q == b || q == c) continue;
                        empty = CGAL::orientation(oldPoint(a), oldPoint(b), oldPoint(q)) == CGAL::RIGHT_TURN ||
                                CGAL::orientation(oldPoint(b), oldPoint(c), oldPoint(q)) == CGAL::RIGHT_TURN ||
                                CGAL::orientation(oldPoint(c), oldPoint(a), oldPoint(q)) == CGAL::RIGHT_TURN;
                    }
                    if (empty) ear = i;
                }
                if (ear == m) return Out::Broken; // cannot happen for a valid star; the caller falls back
                const std::size_t ip = (ear + m - 1) % m;
                const std::uint32_t t = newTriangle(s.link[ip], s.link[ear], s.link[(ear + 1) % m]);
                link(3 * t, s.linkTwin[ip]);
                link(3 * t + 1, s.linkTwin[ear]);
                s.twin[3 * t + 2] = kNone;
                s.linkTwin[ip] = 3 * t + 2;
                s.link.erase(s.link.begin() + std::ptrdiff_t(ear));
                s.linkTwin.erase(s.linkTwin.begin() + std::ptrdiff_t(ear));
                s.inverted.push_back(t); // checked at the new positions by the caller
            }
            const std::uint32_t t = newTriangle(s.link[0], s.link[1], s.link[2]);
            link(3 * t, s.linkTwin[0]);
            link(3 * t + 1, s.linkTwin[1]);
            link(3 * t + 2, s.linkTwin[2]);
            s.inverted.push_back(t);
            s.hint[v] = s.link[0];
            s.vertexEdge[v] = kNone;
            s.removed.push_back(v);
            return Out::Taken;
        };
        while (!s.inverted.empty()) {
            const std::uint32_t t = s.inverted.back();
            s.inverted.pop_back();
            if (isDead(t)) continue;
            if (CGAL::orientation(point(tri[3 * t]), point(tri[3 * t + 1]), point(tri[3 * t + 2])) == CGAL::LEFT_TURN)
                continue;
            if (s.removed.size() >= limit) return SlabRepair::FallbackInverted;
            const std::uint32_t corners[3] = {tri[3 * t], tri[3 * t + 1], tri[3 * t + 2]};
            Out out = Out::OnBoundary;
            for (std::size_t j = 0; j < 3 && out == Out::OnBoundary; ++j)
                out = takeOut(corners[j]);
            if (out != Out::Taken) return SlabRepair::FallbackInverted;
        }
        st.reinserted = s.removed.size();
    }

    // 3. The boundary: one cycle, counter-clockwise, each vertex on it at most once.
    s.boundaryOut.assign(n, kNone);
    std::size_t boundaryCount = 0;
    std::uint32_t first = kNone; // the boundary vertex lowest in y, then x: extreme, so it stays on the hull
    for (std::size_t h = 0; h < tri.size(); ++h) {
        if (s.twin[h] != kNone || tri[h - h % 3] == kNone) continue;
        const std::uint32_t a = tri[h];
        if (s.boundaryOut[a] != kNone) return SlabRepair::FallbackHull;
        s.boundaryOut[a] = static_cast<std::uint32_t>(h);
        ++boundaryCount;
        if (first == kNone || pos[a].y < pos[first].y || (pos[a].y == pos[first].y && pos[a].x < pos[first].x))
            first = a;
    }
    if (first == kNone) return SlabRepair::FallbackUnsupported;

    // 4. Boundary vertices that became reflex get a triangle glued onto their two boundary edges, as a
    //    Graham scan along the boundary cycle from `first`. A boundary vertex that became collinear with its
    //    neighbours stays on the boundary (as CGAL keeps collinear hull points); one that folds back along the
    //    line cannot be covered by a triangle of positive area: fall back.
    s.hull.clear();
    s.hull.emplace_back(first, kNone);
    std::uint32_t h = s.boundaryOut[first];
    bool closed = false;
    for (std::size_t step = 0; step < boundaryCount; ++step) {
        const std::uint32_t w = tri[nextHalfEdge(h)];
        std::uint32_t into = h; // the boundary half-edge into w
        while (s.hull.size() >= 2) {
            const auto [p, pIn] = s.hull[s.hull.size() - 2];
            const auto [q, qIn] = s.hull.back();
            const CGAL::Orientation o = CGAL::orientation(point(p), point(q), point(w));
            if (o == CGAL::LEFT_TURN) break;
            if (o == CGAL::COLLINEAR) {
                const glm::dvec2 pq = glm::dvec2(pos[q]) - glm::dvec2(pos[p]);
                const glm::dvec2 qw = glm::dvec2(pos[w]) - glm::dvec2(pos[q]);
                if (pq.x * qw.x + pq.y * qw.y > 0.0) break;
                return SlabRepair::FallbackHull;
            }
            // Triangle (p, w, q): counter-clockwise since (p, q, w) turns right. Its edge w -> q is the twin
            // of the boundary edge q -> w, q -> p the twin of p -> q; p -> w is the new boundary edge.
            const std::uint32_t t = 3 * newTriangle(p, w, q);
            s.twin[t] = kNone;
            link(t + 1, into);
            link(t + 2, qIn);
            into = t;
            s.hull.pop_back();
            ++st.hullTriangles;
        }
        if (w == first) {
            if (step + 1 != boundaryCount) return SlabRepair::FallbackHull; // more than one boundary cycle
            s.hull[0].second = into;
            closed = true;
            break;
        }
        s.hull.emplace_back(w, into);
        if (s.boundaryOut[w] == kNone) return SlabRepair::FallbackHull;
        h = s.boundaryOut[w];
    }
    if (!closed) return SlabRepair::FallbackHull;
    // The scan leaves every turn but the one at `first` convex; `first` is extreme but check it anyway,
    // and that the convex boundary winds once: then, all triangles having positive area, every point of
    // the hull is covered exactly once (the degree of the map is the boundary's winding number).
    {
        const std::size_t m = s.hull.size();
        if (m < 3) return SlabRepair::FallbackHull;
        double turning = 0.0;
        for (std::size_t i = 0; i < m; ++i) {
            const std::uint32_t a = s.hull[(i + m - 1) % m].first, b = s.hull[i].first, c = s.hull[(i + 1) % m].first;
            const CGAL::Orientation o = CGAL::orientation(point(a), point(b), point(c));
            const glm::dvec2 ab = glm::dvec2(pos[b]) - glm::dvec2(pos[a]);
            const glm::dvec2 bc = glm::dvec2(pos[c]) - glm::dvec2(pos[b]);
            const double dot = ab.x * bc.x + ab.y * bc.y;
            if (o == CGAL::RIGHT_TURN || (o == CGAL::COLLINEAR && dot <= 0.0)) return SlabRepair::FallbackHull;
            turning += std::atan2(ab.x * bc.y - ab.y * bc.x, dot);
        }
        if (turning > 3.0 * 3.14159265358979323846) return SlabRepair::FallbackHull;
    }

    // 5. Lawson flips until every interior edge is locally Delaunay (exact in-circle test).
    std::size_t untilPoll = kStopPollInterval;
    const auto flipPending = [&]() {
        while (!s.pending.empty()) {
            if (--untilPoll == 0) {
                untilPoll = kStopPollInterval;
                if (stop.stop_requested()) return false;
            }
            const std::uint32_t e = s.pending.back();
            s.pending.pop_back();
            const std::uint32_t g = s.twin[e];
            if (g == kNone) continue;
            const std::uint32_t t = e - e % 3, u = g - g % 3;
            const std::uint32_t eb = nextHalfEdge(e), ec = nextHalfEdge(eb); // t = (a, b, c), e = a -> b
            const std::uint32_t gd = nextHalfEdge(g), gb = nextHalfEdge(gd); // u = (b, a, d), g = b -> a
            const std::uint32_t a = tri[e], b = tri[eb], c = tri[ec], d = tri[gb];
            ++st.inCircleTests;
            if (CGAL::side_of_oriented_circle(point(a), point(b), point(c), point(d)) != CGAL::ON_POSITIVE_SIDE)
                continue;
            // d strictly inside the circle of (a, b, c): the quadrilateral a, d, b, c is strictly convex;
            // replace a -> b by c -> d: t = (c, a, d), u = (d, b, c).
            const std::uint32_t nbc = s.twin[eb], nca = s.twin[ec], nad = s.twin[gd], ndb = s.twin[gb];
            tri[t] = c, tri[t + 1] = a, tri[t + 2] = d;
            tri[u] = d, tri[u + 1] = b, tri[u + 2] = c;
            s.vertexEdge[c] = t, s.vertexEdge[a] = t + 1, s.vertexEdge[d] = t + 2, s.vertexEdge[b] = u + 1;
            link(t, nca);
            link(t + 1, nad);
            link(t + 2, u + 2);
            link(u, ndb);
            link(u + 1, nbc);
            ++st.flips;
            for (const std::uint32_t x : {t, t + 1, u, u + 1})
                if (s.twin[x] != kNone) s.pending.push_back(x);
        }
        return true;
    };
    s.pending.clear();
    for (std::size_t e = 0; e < tri.size(); ++e)
        if (s.twin[e] != kNone && e < s.twin[e]) s.pending.push_back(static_cast<std::uint32_t>(e));
    if (!flipPending()) return SlabRepair::Stopped;

    // 6. The vertices taken out go back in: located by a visibility walk (which ends in a Delaunay
    //    triangulation), the triangle split in three, then flips. A point outside the hull, on an edge or on
    //    a vertex falls back (rare).
    for (const std::uint32_t v : s.removed) {
        const Point p = point(v);
        std::uint32_t h = kNone;
        for (std::uint32_t w = s.hint[v], tries = 0; tries < 64 && h == kNone; ++tries) {
            h = s.vertexEdge[w];
            if (h == kNone) w = s.hint[w];
        }
        if (h == kNone) return SlabRepair::FallbackInverted;
        std::uint32_t t = h / 3;
        std::size_t steps = 0;
        for (bool moved = true; moved;) {
            moved = false;
            if (++steps > 4 * tri.size() + 16) return SlabRepair::FallbackInverted;
            for (std::uint32_t j = 0; j < 3 && !moved; ++j) {
                const std::uint32_t e = 3 * t + j;
                if (CGAL::orientation(point(tri[e]), point(tri[nextHalfEdge(e)]), p) == CGAL::RIGHT_TURN) {
                    if (s.twin[e] == kNone) return SlabRepair::FallbackInverted; // outside the hull
                    t = s.twin[e] / 3;
                    moved = true;
                }
            }
        }
        const std::uint32_t a = tri[3 * t], b = tri[3 * t + 1], c = tri[3 * t + 2];
        if (CGAL::orientation(point(a), point(b), p) != CGAL::LEFT_TURN ||
            CGAL::orientation(point(b), point(c), p) != CGAL::LEFT_TURN ||
            CGAL::orientation(point(c), point(a), p) != CGAL::LEFT_TURN)
            return SlabRepair::FallbackInverted; // on an edge or a vertex
        const std::uint32_t nab = s.twin[3 * t], nbc = s.twin[3 * t + 1], nca = s.twin[3 * t + 2];
        tri[3 * t] = a, tri[3 * t + 1] = b, tri[3 * t + 2] = v;
        s.vertexEdge[a] = 3 * t, s.vertexEdge[v] = 3 * t + 2;
        const std::uint32_t t1 = newTriangle(b, c, v), t2 = newTriangle(c, a, v);
        link(3 * t, nab);
        link(3 * t + 1, 3 * t1 + 2);
        link(3 * t + 2, 3 * t2 + 1);
        link(3 * t1, nbc);
        link(3 * t1 + 1, 3 * t2 + 2);
        link(3 * t2, nca);
        for (const std::uint32_t x : {3 * t, 3 * t1, 3 * t2})
            if (s.twin[x] != kNone) s.pending.push_back(x);
        if (!flipPending()) return SlabRepair::Stopped;
    }

    // 7. Drop the slots of triangles taken out and not reused.
    if (!s.freeSlots.empty()) {
        std::size_t w = 0;
        for (std::size_t r = 0; r < tri.size(); r += 3) {
            if (tri[r] == kNone) continue;
            tri[w] = tri[r], tri[w + 1] = tri[r + 1], tri[w + 2] = tri[r + 2];
            w += 3;
        }
        tri.resize(w);
    }
    return SlabRepair::Flipped;
}

} // namespace

bool repairSlabMesh(std::span<const glm::vec2> points, std::span<const float> values,
                    std::span<const glm::vec2> polygon, BoundaryMode mode, SlabMesh& mesh, SlabRepairStats* stats,
                    std::stop_token stop, const std::span<const std::uint32_t>* fallbackOrder) {
    SlabRepairStats local;
    SlabRepairStats& st = stats ? *stats : local;
    st = {};
    const bool repairable = mode == BoundaryMode::Hull && values.size() == points.size() &&
                            mesh.polygonNearest.empty() && mesh.dataVertexCount == points.size() &&
                            mesh.positions.size() == points.size() && mesh.values.size() == points.size() &&
                            mesh.skippedPoints == 0 && !mesh.triangles.empty() &&
                            std::all_of(points.begin(), points.end(), isFinite);
    st.outcome = SlabRepair::FallbackUnsupported;
    if (repairable) {
        repairScratch().old.assign(mesh.positions.begin(), mesh.positions.end());
        std::copy(points.begin(), points.end(), mesh.positions.begin());
        std::copy(values.begin(), values.end(), mesh.values.begin());
        st.outcome = repairInPlace(mesh, st, stop);
        if (st.outcome == SlabRepair::Flipped) return true;
        if (st.outcome == SlabRepair::Stopped) {
            clearMesh(mesh);
            return false;
        }
    }
    st.flips = st.inCircleTests = st.hullTriangles = st.reinserted = 0; // of the repair; invertedTriangles kept
    const bool done = fallbackOrder ? triangulateSlabInOrder(points, values, polygon, mode, *fallbackOrder, mesh, stop)
                                    : triangulateSlab(points, values, polygon, mode, mesh, stop);
    if (!done) {
        st.outcome = SlabRepair::Stopped;
        return false;
    }
    return true;
}

} // namespace slabcast
