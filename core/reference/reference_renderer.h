// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "model/camera.h"
#include "model/transfer_function.h"
#include "reference/tet_mesh.h"
#include "render/compositor_settings.h"
#include "render/depth_extent.h"
#include "render/image.h"

#include <cstddef>
#include <vector>

namespace slabcast {

/// Counts of one ReferenceRenderer::render() call.
struct ReferenceStats {
    std::size_t tets = 0;          ///< tets of the mesh
    std::size_t projectedTets = 0; ///< tets whose screen box touched the image
    std::size_t skippedTets = 0;   ///< dropped: a vertex not in front of the eye, or projected beyond 2^30 pixels
    std::size_t intervals = 0;     ///< ray-tet intervals integrated
    double seconds = 0.0;          ///< wall-clock time
};

/// The exact reference: a CPU ray caster over a tetrahedral mesh with the emission-absorption model,
/// for measuring the previewer's error.
///
/// Pixels and camera follow CpuCompositor: projection regionMatrix() * camera.projectionMatrix(fullWidth /
/// fullHeight, near, far), pixel (col, row) of the region sampled at its centre, row 0 at the top, one ray
/// per pixel from the eye (perspective) or parallel to the view axis (orthographic).
///
/// Geometry: the tets' vertices are projected and snapped to a 1/65536-pixel grid; a ray crosses a tet
/// exactly when its pixel centre lies inside the projections of two of the tet's faces under an exact
/// (128-bit integer) top-left fill rule, the same decision for both tets sharing a face. So the intervals of
/// a conforming mesh tile the ray inside it: rays through edges and vertices are neither doubled nor missed,
/// and the entry and exit depths and values of a shared face are computed from the face alone (bit for bit
/// the same for both tets). Flat tets and either orientation are harmless. Tets with a vertex behind (or
/// on) the eye plane are skipped and counted.
///
/// Integration, front to back along each pixel's sorted intervals: the scalar is linear along an interval;
/// each interval is split at the values of every colour and opacity control point (and of the range ends), so
/// that the colour c and the extinction sigma = opacity / unitDistance are linear in distance inside each
/// piece. Optical depth is exact (tau of a linear sigma is quadratic: h (sigma0 + sigma1) / 2 per piece) and
/// alpha = 1 - exp(-total tau); the colour integral of c sigma exp(-tau) uses 8-point Gauss-Legendre on
/// sub-pieces over which tau grows by at most 0.5 (integrand: quadratic times exp of a quadratic of range
/// <= 0.5, relative error below 1e-13). A log-scale transfer function is piecewise linear in log(value), not
/// in value: inside a piece c and sigma are linear in log(v(x)), tau has a closed form (an x log x term) and
/// the colour integral uses the same quadrature on sub-pieces over which the value changes by at most a factor
/// of 2 (relative error below 1e-12). Overlapping intervals (a mesh with overlapping cells) are integrated one
/// after the other in the order of their entry depth.
///
/// Parallel over 32 x 32 tiles (oneTBB), each pixel written by one task from intervals sorted by a total
/// order: bitwise identical images for any thread count. Per-pixel interval lists exist for one tile per
/// worker at a time.
class ReferenceRenderer {
  public:
    static constexpr int kTileSize = 32;

    /// Renders `mesh` into a settings.width x settings.height image of premultiplied linear RGBA over
    /// transparent black (the region of the frame that the settings name). Uses settings' size, region and
    /// threads; classification and background are ignored. Throws RangeError for invalid settings, camera or
    /// transfer function (as their validate()).
    /// With `extent`, also records where each pixel's ray enters and leaves the data (for clamping the
    /// previewer's slabs to the data, and for measuring what that buys).
    /// With `clipBox` (absolute data coordinates), only the part of each ray inside the box counts, its
    /// values interpolated where the ray crosses the box: the data clipped to the box, as the previewer
    /// draws a session's clip box.
    static ImageRgba render(const TetMesh& mesh, const Camera& camera, const TransferFunction& tf,
                            const CompositorSettings& settings, ReferenceStats* stats = nullptr,
                            DepthExtent* extent = nullptr, const Bounds* clipBox = nullptr);

    /// Integrates one interval with values v0 at its entry and v1 at its exit over `length` data units,
    /// returning (premultiplied rgb, alpha) of the interval alone. For tests. Throws RangeError as
    /// TransferFunction::validate().
    static glm::dvec4 integrateSegment(const TransferFunction& tf, double v0, double v1, double length);
};

} // namespace slabcast
