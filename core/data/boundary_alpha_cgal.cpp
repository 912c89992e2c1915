// SPDX-License-Identifier: BSD-3-Clause
// The concave hull of a point cloud as its boundary surface: CGAL's 3D alpha shape (Alpha_shape_3, regularized)
// over the points' Delaunay triangulation. The only file that includes CGAL's alpha shapes.
#include "data/boundary_surface.h"

#include "data/error.h"
#include "data/memory_budget.h"
#include "data/volume.h"

#include <CGAL/Alpha_shape_3.h>
#include <CGAL/Alpha_shape_cell_base_3.h>
#include <CGAL/Alpha_shape_vertex_base_3.h>
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <sstream>
#include <utility>
#include <vector>

namespace slabcast {

namespace {
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Vb = CGAL::Alpha_shape_vertex_base_3<Kernel, CGAL::Triangulation_vertex_base_with_info_3<std::uint32_t, Kernel>>;
using Cb = CGAL::Alpha_shape_cell_base_3<Kernel>;
using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb>;
using Delaunay = CGAL::Delaunay_triangulation_3<Kernel, Tds, CGAL::Fast_location>;
using AlphaShape = CGAL::Alpha_shape_3<Delaunay>;

// The peak of the triangulation with the alpha shape's cell and facet intervals and its alpha spectrum:
// 1.8 KB a point measured (peak resident memory above the convex hull's, demo:halos with 300,000 points);
// taken a little lower, so that only what cannot fit is refused.
constexpr std::uint64_t kBytesPerPoint = 1536;
constexpr double kMaxSpacings = 1.2; ///< the default alpha radius at least this many largest spacings
} // namespace

double concaveAlphaSpacings(std::size_t points) {
    return 1.4 * std::cbrt(std::log(double(std::max<std::size_t>(points, 2))) / std::log(2.0));
}

double defaultConcaveAlpha(const Volume& volume) {
    // Hierarchy levels are finalized without the spacing statistics: compute them here (0.6 s per 10^6 points).
    const SpacingStats spacing = volume.spacing().sampled > 0 ? volume.spacing() : computeSpacing(volume.positions);
    if (spacing.sampled == 0 || !(spacing.median > 0.0)) return 0.0;
    // At least 1.2 x the largest nearest-neighbour distance too: the tetrahedra around the most isolated point
    // then fit, so no point is left outside. That is what matters where the spacing varies (AMR: the median is
    // the refined clumps', 8 times finer than the coarse cells' on enzo_points.csv); on uniform clouds the
    // median term is the larger.
    const double radius =
        std::max(concaveAlphaSpacings(volume.pointCount()) * spacing.median, kMaxSpacings * spacing.max);
    return radius * radius;
}

BoundarySurface concaveHullOfPoints(const Volume& volume, double alpha) {
    if (!(alpha > 0.0) || !std::isfinite(alpha)) {
        std::ostringstream o;
        o << "concave hull alpha " << alpha << " outside (0, inf): it is a squared radius in data units";
        throw RangeError(o.str());
    }
    BoundarySurface out;
    out.origin = volume.origin;
    out.source = BoundarySurface::Source::NoVolume;
    std::vector<std::pair<Point, std::uint32_t>> points;
    requireMemory(saturatingMultiply(volume.pointCount(), kBytesPerPoint),
                  "for the concave hull of " + formatCount(volume.pointCount()) + " points");
    points.reserve(volume.pointCount());
    for (std::size_t i = 0; i < volume.pointCount(); ++i) {
        const glm::vec3& p = volume.positions[i];
        if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))
            points.emplace_back(Point(p.x, p.y, p.z), std::uint32_t(i));
    }
    if (points.size() < 4) return out;
    Delaunay dt(points.begin(), points.end());
    // Coplanar or collinear points triangulate in fewer than three dimensions: nothing is inside.
    if (dt.dimension() < 3) return out;
    AlphaShape shape(dt, alpha, AlphaShape::REGULARIZED); // takes the triangulation over (swaps it)

    // In the regularized mode the REGULAR facets are exactly those between an interior and an exterior cell
    // (the infinite cells are exterior): the boundary of the union of the interior tetrahedra. Every edge of
    // that boundary lies on an even number of its facets, so a ray's crossings pair up (parity); orientation
    // is left as it comes.
    std::vector<AlphaShape::Facet> facets;
    shape.get_alpha_shape_facets(std::back_inserter(facets), AlphaShape::REGULAR);
    out.source = BoundarySurface::Source::ConcaveHull;
    out.alpha = alpha;
    if (facets.empty()) return out; // alpha below every tetrahedron's: nothing is interior

    std::vector<std::uint32_t> used;
    used.reserve(3 * facets.size());
    std::vector<std::uint32_t> corners;
    corners.reserve(3 * facets.size());
    for (const AlphaShape::Facet& f : facets)
        for (int k = 1; k <= 3; ++k) {
            const std::uint32_t id = f.first->vertex((f.second + k) & 3)->info();
            corners.push_back(id);
            used.push_back(id);
        }
    // The vertices in ascending order of their index in the volume, as the other surfaces keep them; they are
    // the volume's own float positions, unchanged.
    std::sort(used.begin(), used.end());
    used.erase(std::unique(used.begin(), used.end()), used.end());
    out.positions.reserve(used.size());
    for (std::uint32_t id : used) out.positions.push_back(volume.positions[id]);
    out.triangles.reserve(corners.size());
    for (std::uint32_t id : corners)
        out.triangles.push_back(std::uint32_t(std::lower_bound(used.begin(), used.end(), id) - used.begin()));
    return out;
}

} // namespace slabcast
