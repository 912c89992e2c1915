// SPDX-License-Identifier: BSD-3-Clause
// The convex hull of a point cloud as its boundary surface: CGAL's quickhull (convex_hull_3), exact
// predicates. The only file that includes CGAL's convex hull.
#include "data/boundary_surface.h"

#include "data/volume.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/convex_hull_3.h>

#include <cmath>
#include <map>

namespace slabcast {

namespace {
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
} // namespace

BoundarySurface convexHullOfPoints(const Volume& volume) {
    BoundarySurface out;
    std::vector<Point> points;
    points.reserve(volume.pointCount());
    for (const glm::vec3& p : volume.positions)
        if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) points.emplace_back(p.x, p.y, p.z);
    out.origin = volume.origin;
    out.source = BoundarySurface::Source::NoVolume;
    if (points.size() < 4) return out;
    Mesh hull;
    CGAL::convex_hull_3(points.begin(), points.end(), hull);
    // Coplanar or collinear points have a flat hull (or none): it bounds no volume.
    if (hull.number_of_faces() < 4 || !CGAL::is_closed(hull) || !CGAL::is_triangle_mesh(hull)) return out;
    // The hull's vertices are input points, copied exactly: back to float without loss.
    std::map<Mesh::Vertex_index, std::uint32_t> index;
    for (const Mesh::Vertex_index v : hull.vertices()) {
        const Point& p = hull.point(v);
        index.emplace(v, std::uint32_t(out.positions.size()));
        out.positions.emplace_back(float(p.x()), float(p.y()), float(p.z()));
    }
    out.triangles.reserve(3 * hull.number_of_faces());
    for (const Mesh::Face_index f : hull.faces())
        for (const Mesh::Vertex_index v : CGAL::vertices_around_face(hull.halfedge(f), hull))
            out.triangles.push_back(index.at(v));
    out.origin = volume.origin;
    out.source = BoundarySurface::Source::ConvexHull;
    return out;
}

} // namespace slabcast
