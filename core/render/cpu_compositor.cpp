// SPDX-License-Identifier: BSD-3-Clause
#include "render/cpu_compositor.h"

#include "data/boundary_surface.h"
#include "data/error.h"
#include "pipeline/worker_pool.h"
#include "render/boundary_crossings.h"
#include "render/fast_exp.h"

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include <algorithm>
#include <limits>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <exception>
#include <functional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace slabcast {
namespace {

// Vertices are snapped to a 1/256-pixel grid and edge functions evaluated in 64-bit integers: exact, so
// that the fill rule decides every pixel centre on a shared edge or vertex the same way for both sides.
constexpr int kSubpixelBits = 8;
constexpr std::int64_t kSubpixels = std::int64_t{1} << kSubpixelBits;
// The batch (FrameState::passes) is drawn once it holds this many triangles or vertices, and at the frame's end:
// about 17 MB of set-up triangles at most, whatever the frame's size.
constexpr std::size_t kBatchTriangles = std::size_t{1} << 17;
// Triangles reaching further than this beyond the image are clipped to that band first, which keeps the
// snapped coordinates below 2^28 and the edge-function products below 2^58. The clip edges lie far outside
// the image, so they never decide a pixel.
constexpr double kGuardPixels = 524288.0; // 2^19

std::int64_t floorDiv(std::int64_t a, std::int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }
std::int64_t ceilDiv(std::int64_t a, std::int64_t b) { return -floorDiv(-a, b); }

struct ScreenVertex {
    double x = 0.0, y = 0.0;     // pixels, (0, 0) = top-left corner of the image
    std::int64_t qx = 0, qy = 0; // snapped, in 1/256 pixel; valid when inGuard
    bool finite = false;
    bool inGuard = false;
};

// One triangle ready to rasterize. The coverage corners (snapped, counter-clockwise in a y-down frame, i.e.
// positive edge functions inside) may be a clipped piece of the mesh triangle; the barycentric planes
// always belong to the whole mesh triangle with corners v[0], v[1], v[2].
struct RasterTriangle {
    std::array<std::int64_t, 3> x{}, y{};
    std::array<std::uint32_t, 3> v{}; // into the batch's vertex arrays (FrameState::values, colours)
    std::uint32_t pass = 0;           // the batch's slab it belongs to (FrameState::passes)
    int col0 = 0, col1 = -1, row0 = 0, row1 = -1; // inclusive pixel bounds, clamped to the image
    double ox = 0.0, oy = 0.0;                     // plane origin, pixels
    double a1 = 0.0, c1 = 0.0, a2 = 0.0, c2 = 0.0; // b1 = a1 dx + c1 dy, b2 = a2 dx + c2 dy, b0 = 1 - b1 - b2
    bool anyNan = false;
    bool needsClip = false;
    bool valid = false;
};

struct Point {
    double x, y;
};

bool lexLess(const Point& a, const Point& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); }

// Intersection of segment a-b with the line coordinate[axis] == value, computed from the lexicographically
// smaller end, so that two triangles sharing the edge get the same point bit for bit.
Point intersect(Point a, Point b, int axis, double value) {
    if (lexLess(b, a)) std::swap(a, b);
    const double pa = axis == 0 ? a.x : a.y, pb = axis == 0 ? b.x : b.y;
    const double t = (value - pa) / (pb - pa);
    Point p{a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)};
    (axis == 0 ? p.x : p.y) = value;
    return p;
}

// Sutherland-Hodgman against the guard rectangle.
std::vector<Point> clipToRect(std::vector<Point> poly, double x0, double y0, double x1, double y1) {
    const struct {
        int axis;
        double value;
        bool keepAbove;
    } planes[4] = {{0, x0, true}, {0, x1, false}, {1, y0, true}, {1, y1, false}};
    for (const auto& plane : planes) {
        std::vector<Point> out;
        const auto inside = [&](const Point& p) {
            const double c = plane.axis == 0 ? p.x : p.y;
            return plane.keepAbove ? c >= plane.value : c <= plane.value;
        };
        for (std::size_t i = 0; i < poly.size(); ++i) {
            const Point& a = poly[i];
            const Point& b = poly[(i + 1) % poly.size()];
            const bool ina = inside(a), inb = inside(b);
            if (ina) out.push_back(a);
            if (ina != inb) out.push_back(intersect(a, b, plane.axis, plane.value));
        }
        poly = std::move(out);
        if (poly.empty()) break;
    }
    return poly;
}

std::int64_t snap(double pixels) { return std::llround(pixels * double(kSubpixels)); }

// Sets coverage corners, orientation and pixel bounds; false when the piece covers no pixel centre.
bool setCoverage(RasterTriangle& t, std::array<std::int64_t, 3> x, std::array<std::int64_t, 3> y, int width,
                 int height) {
    const std::int64_t area = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
    if (area == 0) return false;
    if (area < 0) {
        std::swap(x[1], x[2]);
        std::swap(y[1], y[2]);
    }
    t.x = x;
    t.y = y;
    const auto [xmin, xmax] = std::minmax({x[0], x[1], x[2]});
    const auto [ymin, ymax] = std::minmax({y[0], y[1], y[2]});
    // Pixel centres are at (col + 1/2) * kSubpixels.
    const std::int64_t half = kSubpixels / 2;
    t.col0 = int(std::max<std::int64_t>(0, ceilDiv(xmin - half, kSubpixels)));
    t.col1 = int(std::min<std::int64_t>(width - 1, floorDiv(xmax - half, kSubpixels)));
    t.row0 = int(std::max<std::int64_t>(0, ceilDiv(ymin - half, kSubpixels)));
    t.row1 = int(std::min<std::int64_t>(height - 1, floorDiv(ymax - half, kSubpixels)));
    return t.col0 <= t.col1 && t.row0 <= t.row1;
}

// Barycentric planes of the triangle p0 p1 p2 (pixels); false when degenerate.
bool setPlanes(RasterTriangle& t, Point p0, Point p1, Point p2) {
    const double ex = p1.x - p0.x, ey = p1.y - p0.y; // p1 - p0
    const double fx = p2.x - p0.x, fy = p2.y - p0.y; // p2 - p0
    const double area = ex * fy - ey * fx;
    if (!(area != 0.0) || !std::isfinite(area)) return false;
    t.ox = p0.x;
    t.oy = p0.y;
    // b1 = cross(d, f) / area, b2 = cross(e, d) / area for d = p - p0.
    t.a1 = fy / area;
    t.c1 = -fx / area;
    t.a2 = -ey / area;
    t.c2 = ex / area;
    return true;
}

} // namespace

namespace {

// What the rasterizer needs of one slab of the batch.
struct SlabPass {
    float depthScale = 0.0f; // thickness / unitDistance
    float planeViewZ = 0.0f; // the slab's plane in view space, for the wireframes' depth
    float zFar = 0.0f, zNear = 0.0f; // the slab's range in view space, for the clamp
    float thickness = 1.0f;
};

// What a frame and its batch of slabs need, shared by the setup and the tile rasterizer.
struct FrameState {
    // Our own work-stealing pool rather than TBB's: the same speed here, and ThreadSanitizer sees all of it
    // (libtbb is not instrumented, so TSan reports its internal hand-offs as races).
    std::unique_ptr<WorkerPool> pool;
    int poolThreads = -1;

    FrameInfo frame;
    bool perspective = false;
    glm::dmat4 projection{1.0};
    int width = 0, height = 0;
    int tilesX = 0, tilesY = 0;
    std::vector<float> tanX2, tanY2; // squared tangents of the pixel rays' angles to the view axis, per column/row

    std::vector<ScreenVertex> vertices; // the slab being set up

    // The batch: slabs set up (projected, clipped, binned) but not yet drawn. Drawing slab by slab streamed the
    // whole image (16 bytes a pixel) and the crossing lists through the cache once per slab; a batch is drawn
    // tile by tile, every slab of it over a tile while that tile is in cache (flushBatch). Back-to-front order
    // holds per pixel: a tile's bin lists the triangles in slab order.
    std::vector<SlabPass> passes;
    std::vector<float> values;          // per vertex of the batch: the slab's value
    std::vector<glm::vec4> colours;     // per vertex of the batch, per-vertex classification: premultiplied
    std::vector<RasterTriangle> triangles;
    // Wireframes: the view-space z of the nearest line at each pixel (-inf where there is none). A slab
    // fragment behind a line is hidden by it, one in front covers it, as the GL compositor's depth test does.
    bool lines = false;
    std::vector<float> lineDepth;
    std::vector<std::vector<std::uint32_t>> bins;
    // Occupancy (setBoundary): per pixel, the view-space depths where its ray crosses the data's boundary
    // surface, nearest first (pixel p's are crossings[crossingStart[p] .. crossingStart[p + 1])). Counted
    // from the far end they pair up as exit, entry; an odd count (the eye inside the data, perspective) leaves
    // the nearest exit without an entry: the ray starts inside.
    bool occupancy = false;
    std::vector<std::uint32_t> crossingStart;
    std::vector<float> crossings;
    // Per row: the first and the last column whose ray crosses the surface (first > last: none does).
    std::vector<int> occupiedFirst, occupiedLast;
    // With a clip box: per pixel, the view-space depths where its ray enters (near) and leaves (far) the box;
    // NaN where it misses the box. The data inside is the inside of the surface and of the box.
    bool clipped = false;
    std::vector<float> clipNear, clipFar;
};

} // namespace

struct CpuCompositor::Impl : FrameState {
    std::shared_ptr<const TransferTable> table; ///< the frame's (setTransferTable takes effect at beginFrame)

    // The occupancy's crossings are rasterized on a thread of their own while the pipeline slices and meshes
    // (beginFrame comes before the first slab, and the crossings are needed only when a batch is drawn): a new
    // view's time no longer includes them, the pipeline leaving part of both cores idle in its serial steps.
    // That thread runs the rasterizer's passes on `pool` beside the slabs' set-up (parallelFor from outside
    // the pool, so neither waits for the other's tasks). Results are read after waitOccupancy() only.
    std::unique_ptr<WorkerPool> occupancyThread;
    bool occupancyPending = false;
    std::exception_ptr occupancyError;
    std::size_t occupancyCrossings = 0;
    double occupancySeconds = 0.0;

    /// Waits for the frame's crossings; rethrows what computing them threw.
    void waitOccupancy() {
        if (!occupancyPending) return;
        occupancyThread->waitIdle();
        occupancyPending = false;
        if (occupancyError) std::rethrow_exception(std::exchange(occupancyError, nullptr));
    }

    void clearBatch() {
        passes.clear();
        values.clear();
        colours.clear();
        triangles.clear();
        for (auto& bin : bins) bin.clear();
    }

    /// body(i) for every i in [0, n), in chunks of `grain` on the pool (inline when there is one chunk).
    template <typename F>
    void parallel(std::size_t n, std::size_t grain, F&& body) {
        const std::size_t chunks = (n + grain - 1) / grain;
        const auto chunk = [&](std::size_t c) {
            const std::size_t end = std::min(n, (c + 1) * grain);
            for (std::size_t i = c * grain; i < end; ++i) body(i);
        };
        if (chunks <= 1 || !pool) {
            for (std::size_t c = 0; c < chunks; ++c) chunk(c);
            return;
        }
        pool->parallelFor(chunks, chunk);
    }
};

namespace {

struct RasterContext {
    const TransferTable& table;
    const FrameState& d;
    const DepthExtent* extent = nullptr; // clamp each pixel's path to the data's depth range (or null)
    bool occupancy = false;              // clamp it to the intervals inside the boundary surface (FrameState)
};

// The fraction of the slab's thickness that lies inside the data along this pixel's ray; 0 when the ray
// misses the data. Only called with an extent or the occupancy.
inline float insideFraction(const RasterContext& ctx, const SlabPass& sp, std::size_t pixel) {
    if (ctx.occupancy) {
        const std::uint32_t begin = ctx.d.crossingStart[pixel], end = ctx.d.crossingStart[pixel + 1];
        const float* z = ctx.d.crossings.data();
        float zFar = sp.zFar, zNear = sp.zNear;
        if (ctx.d.clipped) {
            const float boxNear = ctx.d.clipNear[pixel], boxFar = ctx.d.clipFar[pixel];
            if (!(boxNear >= boxFar)) return 0.0f; // NaN: the ray misses the clip box
            zFar = std::max(zFar, boxFar);
            zNear = std::min(zNear, boxNear);
        }
        float inside = 0.0f;
        // From the far end: exit z[k], entry z[k - 1] (or the eye, when the count is odd).
        for (std::uint32_t k = end; k > begin && zNear > zFar;) {
            const float exit = z[--k];
            if (exit >= zNear) break; // every interval nearer than this one starts in front of the slab
            const float entry = k > begin ? z[--k] : std::numeric_limits<float>::infinity();
            const float lo = std::max(zFar, exit), hi = std::min(zNear, entry);
            if (hi > lo) inside += hi - lo;
        }
        return std::min(1.0f, inside / sp.thickness);
    }
    const float front = ctx.extent->front[pixel], back = ctx.extent->back[pixel];
    if (!(front >= back)) return 0.0f; // NaN: no data on this ray
    const float lo = std::max(sp.zFar, back), hi = std::min(sp.zNear, front);
    return hi > lo ? (hi - lo) / sp.thickness : 0.0f;
}

// The pixel rectangle [col0, col1] x [row0, row1] of a tile (clipped to the image).
struct TilePixels {
    int col0, row0, col1, row1;
};
TilePixels tilePixels(const FrameState& d, std::size_t tile) {
    constexpr int kTile = CpuCompositor::kTileSize;
    const int col0 = int(tile % std::size_t(d.tilesX)) * kTile;
    const int row0 = int(tile / std::size_t(d.tilesX)) * kTile;
    return {col0, row0, std::min(col0 + kTile, d.width) - 1, std::min(row0 + kTile, d.height) - 1};
}

// A triangle's three edge functions on the pixel grid, from the tile-clipped corner pixel (c0, r0). Edge k runs
// from corner k to corner k + 1; E = dx (py - ay) - dy (px - ax) > 0 inside. On an edge (E == 0) the pixel
// belongs to the triangle the centre would enter when nudged by (+eps, +eps^2): the edge owns it when dy < 0,
// or dy == 0 and dx > 0. Non-owning edges get E - 1 (E is an integer).
struct EdgeFunctions {
    std::int64_t ex[3], ey[3], e0[3]; // step per column, step per row, value at (c0, r0)

    EdgeFunctions(const RasterTriangle& rt, int c0, int r0) {
        const std::int64_t px0 = std::int64_t(c0) * kSubpixels + kSubpixels / 2;
        const std::int64_t py0 = std::int64_t(r0) * kSubpixels + kSubpixels / 2;
        for (int k = 0; k < 3; ++k) {
            const int n = (k + 1) % 3;
            const std::int64_t dx = rt.x[n] - rt.x[k], dy = rt.y[n] - rt.y[k];
            const bool owns = dy < 0 || (dy == 0 && dx > 0);
            ex[k] = -dy * kSubpixels;
            ey[k] = dx * kSubpixels;
            e0[k] = dx * (py0 - rt.y[k]) - dy * (px0 - rt.x[k]) - (owns ? 0 : 1);
        }
    }

    /// The columns c0 + [first, last] of row r0 + `rowOffset` inside the triangle (all three E >= 0), from
    /// exact integer divisions: no per-pixel test. `maxOffset` = c1 - c0; empty when first > last.
    std::pair<std::int64_t, std::int64_t> columns(int rowOffset, std::int64_t maxOffset) const {
        std::int64_t first = 0, last = maxOffset;
        for (int k = 0; k < 3; ++k) {
            const std::int64_t e = e0[k] + std::int64_t(rowOffset) * ey[k];
            if (ex[k] > 0)
                first = std::max(first, ceilDiv(-e, ex[k]));
            else if (ex[k] < 0)
                last = std::min(last, floorDiv(e, -ex[k]));
            else if (e < 0)
                last = -1;
        }
        return {first, last};
    }
};

// Per-fragment classification in two passes over a batch of fragments: the rasterizer looks each covered
// pixel up in the table (a gather, scalar), then one loop turns the batch's optical depths into alphas (branch-
// free fastExpm1 and sqrt, which the compiler vectorizes) and blends them in rasterization order, so that
// overlapping triangles of one slab still composite one after the other. libm's expm1f, called per pixel,
// was a fifth of the compositor's time; the lookup was a call too.
struct FragmentBatch {
    static constexpr std::size_t kCapacity = 512;
    std::size_t count = 0;
    std::uint32_t pixel[kCapacity];
    glm::vec4 sample[kCapacity]; // rgb and opacity per unit distance, interpolated from the table
    float depth[kCapacity];      // optical depth: opacity per unit distance x path length / unit distance
    float weight[kCapacity];     // finite vertices' barycentric weight (1 without NaN vertices)
    float alpha[kCapacity];

    void flush(glm::vec4* image) {
        const std::size_t n = count;
        for (std::size_t k = 0; k < n; ++k) alpha[k] = opacityOfDepth(depth[k]) * weight[k]; // vectorized
        for (std::size_t k = 0; k < n; ++k) {
            const float a = alpha[k];
            glm::vec4& dst = image[pixel[k]];
            dst = glm::vec4(glm::vec3(sample[k]) * a, a) + (1.0f - a) * dst;
        }
        count = 0;
    }
};

// The table coordinate c in [0, size - 1] to its interpolated sample, exactly as TransferTable::lookup.
inline glm::vec4 sampleAt(const glm::vec4* samples, std::size_t size, double c) {
    const auto i = static_cast<std::size_t>(c);
    if (i + 1 >= size) return samples[size - 1];
    const auto f = float(c - double(i));
    return samples[i] + (samples[i + 1] - samples[i]) * f;
}

template <bool kPerspective>
void rasterizeTilePerFragment(const RasterContext& ctx, std::size_t tile, ImageRgba& image, FragmentBatch& batch) {
    const FrameState& d = ctx.d;
    const std::vector<std::uint32_t>& bin = d.bins[tile];
    if (bin.empty()) return;
    const auto [tileCol0, tileRow0, tileCol1, tileRow1] = tilePixels(d, tile);
    const TransferTable& table = ctx.table;
    const glm::vec4* samples = table.samples().data();
    const std::size_t tableSize = table.size();
    const double cMax = double(tableSize - 1);
    const bool linearTable = !table.logScale();
    const double tOffset = table.coordinateOffset(), tFactor = table.coordinateFactor();
    glm::vec4* pixels = &image.at(0, 0);
    batch.count = 0;
    for (std::uint32_t index : bin) {
        const RasterTriangle& rt = d.triangles[index];
        const int c0 = std::max(rt.col0, tileCol0), c1 = std::min(rt.col1, tileCol1);
        const int r0 = std::max(rt.row0, tileRow0), r1 = std::min(rt.row1, tileRow1);
        if (c0 > c1 || r0 > r1) continue;
        const EdgeFunctions edges(rt, c0, r0);
        const SlabPass& sp = d.passes[rt.pass];
        const float v0 = d.values[rt.v[0]], v1 = d.values[rt.v[1]], v2 = d.values[rt.v[2]];
        // A linear table maps values affinely to coordinates, so the coordinate itself is interpolated: one
        // multiply-add per pixel instead of three barycentrics and the mapping. It is clamped to the range of
        // the corners' coordinates, as the clamped barycentrics of the general path keep the value in range.
        const bool direct = linearTable && !rt.anyNan;
        double q0 = 0.0, dqdx = 0.0, dqdy = 0.0, qLo = 0.0, qHi = 0.0;
        if (direct) {
            const double k0 = (double(v0) - tOffset) * tFactor, k1 = (double(v1) - tOffset) * tFactor,
                         k2 = (double(v2) - tOffset) * tFactor;
            q0 = k0;
            dqdx = rt.a1 * (k1 - k0) + rt.a2 * (k2 - k0);
            dqdy = rt.c1 * (k1 - k0) + rt.c2 * (k2 - k0);
            qLo = std::clamp(std::min({k0, k1, k2}), 0.0, cMax);
            qHi = std::clamp(std::max({k0, k1, k2}), 0.0, cMax);
        }
        for (int row = r0; row <= r1; ++row) {
            const auto [kMin, kMax] = edges.columns(row - r0, c1 - c0);
            if (kMin > kMax) continue;
            const double fy = row + 0.5 - rt.oy, fx0 = c0 + 0.5 - rt.ox;
            const double qRow = q0 + dqdx * fx0 + dqdy * fy;
            const double b1Row = rt.a1 * fx0 + rt.c1 * fy, b2Row = rt.a2 * fx0 + rt.c2 * fy;
            [[maybe_unused]] const float tanY2 = kPerspective ? d.tanY2[std::size_t(row)] : 0.0f;
            const std::size_t rowStart = std::size_t(row) * std::size_t(d.width);
            // With the occupancy, only the row's columns whose rays cross the data (the others draw nothing).
            const int colFirst = ctx.occupancy ? std::max(c0 + int(kMin), d.occupiedFirst[std::size_t(row)]) : c0 + int(kMin);
            const int colLast = ctx.occupancy ? std::min(c0 + int(kMax), d.occupiedLast[std::size_t(row)]) : c0 + int(kMax);
            for (int col = colFirst; col <= colLast; ++col) {
                const double step = double(col - c0);
                const std::size_t pixel = rowStart + std::size_t(col);
                // The pixel's share of the slab first: it is cheaper than the value, and a zero skips the rest.
                float fraction = 1.0f;
                if (ctx.extent || ctx.occupancy) {
                    fraction = insideFraction(ctx, sp, pixel);
                    if (fraction <= 0.0f) continue;
                }
                if (d.lines && d.lineDepth[pixel] > sp.planeViewZ) continue; // behind an opaque wireframe line
                double c;
                float weight = 1.0f;
                if (direct) {
                    c = std::clamp(qRow + dqdx * step, qLo, qHi);
                } else {
                    const double b1 = std::clamp(b1Row + rt.a1 * step, 0.0, 1.0);
                    const double b2 = std::clamp(b2Row + rt.a2 * step, 0.0, 1.0);
                    const double b0 = std::max(0.0, 1.0 - b1 - b2);
                    double value;
                    if (!rt.anyNan) {
                        value = b0 * v0 + b1 * v1 + b2 * v2;
                    } else {
                        // Zero opacity at NaN vertices: interpolate over the finite ones, fade by their weight.
                        double sum = 0.0, w = 0.0;
                        if (!std::isnan(v0)) sum += b0 * v0, w += b0;
                        if (!std::isnan(v1)) sum += b1 * v1, w += b1;
                        if (!std::isnan(v2)) sum += b2 * v2, w += b2;
                        if (!(w > 0.0)) continue;
                        value = sum / w;
                        weight = float(std::min(w, 1.0));
                    }
                    c = table.coordinate(value);
                }
                const glm::vec4 s = sampleAt(samples, tableSize, c);
                if (!(s.w > 0.0f)) continue;
                const std::size_t k = batch.count++;
                batch.pixel[k] = std::uint32_t(pixel);
                batch.sample[k] = s;
                float length = sp.depthScale * fraction;
                if constexpr (kPerspective) length *= std::sqrt(1.0f + d.tanX2[std::size_t(col)] + tanY2);
                batch.depth[k] = s.w * length;
                batch.weight[k] = weight;
                if (batch.count == FragmentBatch::kCapacity) batch.flush(pixels);
            }
        }
    }
    batch.flush(pixels);
}

// Per-vertex classification: the premultiplied vertex colours interpolated (Gouraud).
void rasterizeTilePerVertex(const RasterContext& ctx, std::size_t tile, ImageRgba& image) {
    const FrameState& d = ctx.d;
    const std::vector<std::uint32_t>& bin = d.bins[tile];
    if (bin.empty()) return;
    const auto [tileCol0, tileRow0, tileCol1, tileRow1] = tilePixels(d, tile);
    for (std::uint32_t index : bin) {
        const RasterTriangle& rt = d.triangles[index];
        const int c0 = std::max(rt.col0, tileCol0), c1 = std::min(rt.col1, tileCol1);
        const int r0 = std::max(rt.row0, tileRow0), r1 = std::min(rt.row1, tileRow1);
        if (c0 > c1 || r0 > r1) continue;
        const EdgeFunctions edges(rt, c0, r0);
        const SlabPass& sp = d.passes[rt.pass];
        const glm::vec4 pv0 = d.colours[rt.v[0]], pv1 = d.colours[rt.v[1]], pv2 = d.colours[rt.v[2]];
        for (int row = r0; row <= r1; ++row) {
            glm::vec4* out = &image.at(0, row);
            const double fy = row + 0.5 - rt.oy, fx0 = c0 + 0.5 - rt.ox;
            const double b1Row = rt.a1 * fx0 + rt.c1 * fy, b2Row = rt.a2 * fx0 + rt.c2 * fy;
            const auto [kMin, kMax] = edges.columns(row - r0, c1 - c0);
            const int colFirst = ctx.occupancy ? std::max(c0 + int(kMin), d.occupiedFirst[std::size_t(row)]) : c0 + int(kMin);
            const int colLast = ctx.occupancy ? std::min(c0 + int(kMax), d.occupiedLast[std::size_t(row)]) : c0 + int(kMax);
            for (int col = colFirst; col <= colLast; ++col) {
                const double step = double(col - c0);
                const double b1 = std::clamp(b1Row + rt.a1 * step, 0.0, 1.0);
                const double b2 = std::clamp(b2Row + rt.a2 * step, 0.0, 1.0);
                const double b0 = std::max(0.0, 1.0 - b1 - b2);
                glm::vec4 src;
                float fraction = 1.0f;
                if (ctx.extent || ctx.occupancy) {
                    fraction = insideFraction(ctx, sp, std::size_t(row) * std::size_t(d.width) + std::size_t(col));
                    if (fraction <= 0.0f) continue;
                }
                src = pv0 * float(b0) + pv1 * float(b1) + pv2 * float(b2);
                if (fraction < 1.0f && src.w > 0.0f) {
                    // The same extinction over the shorter path: alpha' = 1 - (1 - alpha)^fraction.
                    const float a = -std::expm1(fraction * std::log1p(-std::min(src.w, 0.999999f)));
                    src *= a / src.w;
                }
                if (d.lines && d.lineDepth[std::size_t(row) * std::size_t(d.width) + std::size_t(col)] >
                                   sp.planeViewZ)
                    continue; // behind an opaque wireframe line
                glm::vec4& dst = out[col];
                dst = src + (1.0f - src.w) * dst;
            }
        }
    }
}

} // namespace

namespace {

// Draws the segment a-b (view space) one pixel wide, opaque, keeping the nearest depth per pixel: clipped
// to the near side of the eye for a perspective camera, stepped along its major axis (the pixel centres the
// segment passes closest to, as GL's diamond rule does for most pixels).
void drawLine(FrameState& d, ImageRgba& image, glm::dvec3 a, glm::dvec3 b, const glm::vec4& colour) {
    if (d.perspective) {
        const double nearZ = -1e-6 * std::max(1.0, std::max(std::abs(a.z), std::abs(b.z)));
        if (a.z > nearZ && b.z > nearZ) return;
        if (a.z > nearZ) a = b + (a - b) * ((nearZ - b.z) / (a.z - b.z));
        if (b.z > nearZ) b = a + (b - a) * ((nearZ - a.z) / (b.z - a.z));
    }
    const auto screen = [&](const glm::dvec3& v) {
        const glm::dvec4 c = d.projection * glm::dvec4(v, 1.0);
        return glm::dvec3((c.x / c.w + 1.0) * 0.5 * d.width, (1.0 - c.y / c.w) * 0.5 * d.height, 1.0 / c.w);
    };
    const glm::dvec3 sa = screen(a), sb = screen(b);
    const double dx = sb.x - sa.x, dy = sb.y - sa.y;
    const double steps = std::ceil(std::max(std::abs(dx), std::abs(dy)));
    if (!std::isfinite(steps) || steps > 1e6) return;
    const int n = std::max(1, int(steps));
    for (int i = 0; i <= n; ++i) {
        const double t = double(i) / n;
        const int col = int(std::floor(sa.x + t * dx)), row = int(std::floor(sa.y + t * dy));
        if (col < 0 || row < 0 || col >= d.width || row >= d.height) continue;
        // View-space z along the segment: linear in screen space for a parallel view, 1/w is for a pinhole.
        const double z = d.perspective ? -1.0 / (sa.z + t * (sb.z - sa.z)) : a.z + t * (b.z - a.z);
        float& depth = d.lineDepth[std::size_t(row) * std::size_t(d.width) + std::size_t(col)];
        if (float(z) > depth) {
            depth = float(z);
            image.at(col, row) = colour;
        }
    }
}

// One boundary triangle, ready to rasterize: its coverage (possibly a piece clipped to the guard band) and, at
// the corners of its barycentric planes, the depth attribute that is affine in screen space: view-space z for
// a parallel view, 1 / w = -1 / z for a pinhole.
struct DepthTriangle {
    RasterTriangle rt;
    double attribute[3];
};

// Appends the triangle (view-space corners a, b, c, all in front of the eye for a pinhole) to `out`, clipped to
// the guard band like a slab's triangle.
void addDepthTriangle(const FrameState& d, const glm::dvec3 (&corner)[3], std::vector<DepthTriangle>& out) {
    DepthTriangle t;
    Point p[3];
    std::int64_t qx[3], qy[3];
    bool inGuard = true;
    for (int k = 0; k < 3; ++k) {
        const glm::dvec4 c = d.projection * glm::dvec4(corner[k], 1.0);
        p[k] = {(c.x / c.w + 1.0) * 0.5 * d.width, (1.0 - c.y / c.w) * 0.5 * d.height};
        if (!std::isfinite(p[k].x) || !std::isfinite(p[k].y)) return;
        t.attribute[k] = d.perspective ? 1.0 / c.w : corner[k].z;
        inGuard = inGuard && p[k].x >= -kGuardPixels && p[k].x <= d.width + kGuardPixels &&
                  p[k].y >= -kGuardPixels && p[k].y <= d.height + kGuardPixels;
        if (inGuard) {
            qx[k] = snap(p[k].x);
            qy[k] = snap(p[k].y);
        }
    }
    if (inGuard) {
        const double s = 1.0 / double(kSubpixels);
        if (!setPlanes(t.rt, {double(qx[0]) * s, double(qy[0]) * s}, {double(qx[1]) * s, double(qy[1]) * s},
                       {double(qx[2]) * s, double(qy[2]) * s}))
            return;
        if (setCoverage(t.rt, {qx[0], qx[1], qx[2]}, {qy[0], qy[1], qy[2]}, d.width, d.height)) out.push_back(t);
        return;
    }
    if (!setPlanes(t.rt, p[0], p[1], p[2])) return;
    const std::vector<Point> poly =
        clipToRect({p[0], p[1], p[2]}, -kGuardPixels, -kGuardPixels, d.width + kGuardPixels, d.height + kGuardPixels);
    for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
        DepthTriangle piece = t;
        if (setCoverage(piece.rt, {snap(poly[0].x), snap(poly[k].x), snap(poly[k + 1].x)},
                        {snap(poly[0].y), snap(poly[k].y), snap(poly[k + 1].y)}, d.width, d.height))
            out.push_back(piece);
    }
}

// The point where the edge a-b crosses the plane z = zc, computed from the end with the lower vertex index,
// so that both triangles of the edge get the same point bit for bit (their coverage then stays watertight).
glm::dvec3 crossNearPlane(std::uint32_t ia, const glm::dvec3& a, std::uint32_t ib, const glm::dvec3& b, double zc) {
    if (ib < ia) return crossNearPlane(ib, b, ia, a, zc);
    const double t = (zc - a.z) / (b.z - a.z);
    glm::dvec3 p = a + t * (b - a);
    p.z = zc;
    return p;
}

// Fills d.clipNear and d.clipFar: each pixel's ray (through the pixel's centre, for this frame's region)
// against the axis-aligned clip box in data coordinates.
void computeClipRanges(FrameState& d, const Bounds& box) {
    const std::size_t pixels = std::size_t(d.width) * std::size_t(d.height);
    d.clipNear.assign(pixels, std::numeric_limits<float>::quiet_NaN());
    d.clipFar.assign(pixels, std::numeric_limits<float>::quiet_NaN());
    const glm::dmat4 unproject = glm::inverse(d.projection), toData = glm::inverse(d.frame.view);
    const auto rowRanges = [&](std::size_t row) {
        for (int col = 0; col < d.width; ++col) {
            const double nx = 2.0 * (col + 0.5) / d.width - 1.0, ny = 1.0 - 2.0 * (double(row) + 0.5) / d.height;
            glm::dvec4 v0 = unproject * glm::dvec4(nx, ny, -1.0, 1.0), v1 = unproject * glm::dvec4(nx, ny, 1.0, 1.0);
            v0 /= v0.w;
            v1 /= v1.w;
            const glm::dvec3 a(toData * v0), b(toData * v1), dir = b - a;
            double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
            bool miss = false;
            for (int axis = 0; axis < 3 && !miss; ++axis) {
                if (dir[axis] == 0.0) {
                    miss = a[axis] < box.min[axis] || a[axis] > box.max[axis];
                    continue;
                }
                double ta = (box.min[axis] - a[axis]) / dir[axis], tb = (box.max[axis] - a[axis]) / dir[axis];
                if (ta > tb) std::swap(ta, tb);
                t0 = std::max(t0, ta);
                t1 = std::min(t1, tb);
                miss = !(t0 <= t1);
            }
            if (miss) continue;
            const double za = v0.z + t0 * (v1.z - v0.z), zb = v0.z + t1 * (v1.z - v0.z);
            const std::size_t p = row * std::size_t(d.width) + std::size_t(col);
            d.clipNear[p] = float(std::max(za, zb));
            d.clipFar[p] = float(std::min(za, zb));
        }
    };
    if (d.pool) d.pool->parallelFor(std::size_t(d.height), rowRanges);
    else
        for (std::size_t row = 0; row < std::size_t(d.height); ++row) rowRanges(row);
}

// Fills d.crossingStart and d.crossings for this frame from the boundary surface: every surface triangle
// rasterized with the slabs' exact edge functions and fill rule, so that a closed surface gives every pixel an
// even count of crossings (the eye outside the data) and a ray along a shared edge is counted once.
void computeOccupancy(FrameState& d, const BoundarySurface& surface, double nearDistance, WorkerPool* pool,
                      std::uint32_t* maxCount = nullptr) {
    const std::size_t pixels = std::size_t(d.width) * std::size_t(d.height);
    std::vector<glm::dvec3> view(surface.positions.size());
    for (std::size_t i = 0; i < view.size(); ++i)
        view[i] = glm::dvec3(d.frame.view * glm::dvec4(surface.origin + glm::dvec3(surface.positions[i]), 1.0));
    // A pinhole sees what is in front of the plane z = zc only: triangles are clipped to it there, and a ray
    // that starts inside the data has one crossing fewer than its exits (an odd count).
    const double zc = -0.5 * nearDistance;
    std::vector<DepthTriangle> triangles;
    triangles.reserve(surface.triangleCount());
    for (std::size_t t = 0; t < surface.triangles.size(); t += 3) {
        const std::uint32_t idx[3] = {surface.triangles[t], surface.triangles[t + 1], surface.triangles[t + 2]};
        const glm::dvec3 c[3] = {view[idx[0]], view[idx[1]], view[idx[2]]};
        if (!d.perspective || (c[0].z <= zc && c[1].z <= zc && c[2].z <= zc)) {
            addDepthTriangle(d, c, triangles);
            continue;
        }
        // Sutherland-Hodgman against z <= zc: at most four corners, then a fan.
        glm::dvec3 poly[4];
        int n = 0;
        for (int k = 0; k < 3; ++k) {
            const int m = (k + 1) % 3;
            const bool in = c[k].z <= zc, next = c[m].z <= zc;
            if (in) poly[n++] = c[k];
            if (in != next) poly[n++] = crossNearPlane(idx[k], c[k], idx[m], c[m], zc);
        }
        for (int k = 1; k + 1 < n; ++k) addDepthTriangle(d, {poly[0], poly[k], poly[k + 1]}, triangles);
    }
    std::vector<std::vector<std::uint32_t>> bins(d.bins.size());
    for (std::size_t t = 0; t < triangles.size(); ++t) {
        const RasterTriangle& rt = triangles[t].rt;
        for (int ty = rt.row0 / CpuCompositor::kTileSize; ty <= rt.row1 / CpuCompositor::kTileSize; ++ty)
            for (int tx = rt.col0 / CpuCompositor::kTileSize; tx <= rt.col1 / CpuCompositor::kTileSize; ++tx)
                bins[std::size_t(ty) * std::size_t(d.tilesX) + std::size_t(tx)].push_back(std::uint32_t(t));
    }
    // Visits every pixel of the tile that a triangle of its bin covers: visit(pixel, triangle, col, row).
    const auto forEachFragment = [&](std::size_t tile, auto&& visit) {
        const auto [tileCol0, tileRow0, tileCol1, tileRow1] = tilePixels(d, tile);
        for (std::uint32_t index : bins[tile]) {
            const RasterTriangle& rt = triangles[index].rt;
            const int c0 = std::max(rt.col0, tileCol0), c1 = std::min(rt.col1, tileCol1);
            const int r0 = std::max(rt.row0, tileRow0), r1 = std::min(rt.row1, tileRow1);
            if (c0 > c1 || r0 > r1) continue;
            const EdgeFunctions edges(rt, c0, r0);
            for (int row = r0; row <= r1; ++row) {
                const auto [kMin, kMax] = edges.columns(row - r0, c1 - c0);
                for (int col = c0 + int(kMin); col <= c0 + int(kMax); ++col)
                    visit(std::size_t(row) * std::size_t(d.width) + std::size_t(col), triangles[index], col, row);
            }
        }
    };
    // Two passes per tile (each pixel is its tile's alone): count, then place and sort.
    std::vector<std::uint32_t> count(pixels, 0);
    const auto countTile = [&](std::size_t tile) {
        forEachFragment(tile, [&](std::size_t pixel, const DepthTriangle&, int, int) { ++count[pixel]; });
    };
    if (pool) pool->parallelFor(bins.size(), countTile);
    else
        for (std::size_t tile = 0; tile < bins.size(); ++tile) countTile(tile);
    if (maxCount) *maxCount = pixels ? *std::max_element(count.begin(), count.end()) : 0;
    d.crossingStart.resize(pixels + 1);
    std::uint64_t total = 0;
    for (std::size_t p = 0; p < pixels; ++p) {
        d.crossingStart[p] = std::uint32_t(total);
        total += count[p];
    }
    if (total > 0xffffffffu) throw RangeError("occupancy: more than 2^32 boundary crossings in one frame");
    d.crossingStart[pixels] = std::uint32_t(total);
    d.crossings.resize(std::size_t(total));
    d.occupiedFirst.assign(std::size_t(d.height), d.width);
    d.occupiedLast.assign(std::size_t(d.height), -1);
    for (std::size_t row = 0; row < std::size_t(d.height); ++row) {
        const std::uint32_t* c = &count[row * std::size_t(d.width)];
        int first = 0, last = d.width - 1;
        while (first < d.width && c[first] == 0) ++first;
        while (last > first && c[last] == 0) --last;
        if (first < d.width) {
            d.occupiedFirst[row] = first;
            d.occupiedLast[row] = last;
        }
    }
    const auto fillTile = [&](std::size_t tile) {
        forEachFragment(tile, [&](std::size_t pixel, const DepthTriangle& t, int col, int row) {
            const RasterTriangle& rt = t.rt;
            const double fx = col + 0.5 - rt.ox, fy = row + 0.5 - rt.oy;
            const double b1 = rt.a1 * fx + rt.c1 * fy, b2 = rt.a2 * fx + rt.c2 * fy, b0 = 1.0 - b1 - b2;
            const double a = b0 * t.attribute[0] + b1 * t.attribute[1] + b2 * t.attribute[2];
            // Count down from the pixel's end, so that `count` ends at zero and needs no second array.
            d.crossings[d.crossingStart[pixel] + --count[pixel]] = float(d.perspective ? -1.0 / a : a);
        });
        const auto [col0, row0, col1, row1] = tilePixels(d, tile);
        for (int row = row0; row <= row1; ++row)
            for (int col = col0; col <= col1; ++col) {
                const std::size_t p = std::size_t(row) * std::size_t(d.width) + std::size_t(col);
                std::sort(d.crossings.begin() + d.crossingStart[p], d.crossings.begin() + d.crossingStart[p + 1],
                          std::greater<float>()); // nearest (largest z) first
            }
    };
    if (pool) pool->parallelFor(bins.size(), fillTile);
    else
        for (std::size_t tile = 0; tile < bins.size(); ++tile) fillTile(tile);
}

void drawBox(FrameState& d, ImageRgba& image, const Bounds& box, const glm::vec4& colour) {
    if (box.isEmpty()) return;
    glm::dvec3 c[8];
    for (int i = 0; i < 8; ++i)
        c[i] = glm::dvec3(d.frame.view * glm::dvec4((i & 1) ? box.max.x : box.min.x, (i & 2) ? box.max.y : box.min.y,
                                                    (i & 4) ? box.max.z : box.min.z, 1.0));
    for (int i = 0; i < 8; ++i)
        for (int bit = 1; bit < 8; bit <<= 1)
            if (!(i & bit)) drawLine(d, image, c[i], c[i | bit], colour);
}

} // namespace

CpuCompositor::CpuCompositor(const CompositorSettings& settings) : m_impl(std::make_unique<Impl>()) {
    setSettings(settings);
    m_frameSettings = m_settings;
}

CpuCompositor::~CpuCompositor() {
    // A frame left open (its pipeline threw) may still be computing its crossings into the members.
    if (m_impl && m_impl->occupancyPending) m_impl->occupancyThread->waitIdle();
}

void CpuCompositor::setSettings(const CompositorSettings& settings) {
    settings.validate();
    m_settings = settings;
}

void CpuCompositor::setTransferTable(std::shared_ptr<const TransferTable> table) { m_table = std::move(table); }

void CpuCompositor::beginFrame(const FrameInfo& frame) {
    if (!m_table) throw RangeError("CpuCompositor: no transfer table set before beginFrame");
    Impl& d = *m_impl;
    if (d.occupancyPending) { // the last frame was left open (its pipeline threw): its crossings are not needed
        d.occupancyThread->waitIdle();
        d.occupancyPending = false;
        d.occupancyError = nullptr;
    }
    const CompositorSettings& s = m_settings;
    const double aspect = double(s.fullWidth()) / double(s.fullHeight());
    // The x and y rows of both projections do not depend on near and far; a degenerate depth range (nothing
    // to see) must not make the frame fail.
    NearFar depth = frame.depth;
    const bool perspective = frame.camera.projection == Projection::Perspective;
    if (!(depth.nearDistance < depth.farDistance) || !std::isfinite(depth.nearDistance) ||
        !std::isfinite(depth.farDistance) || (perspective && !(depth.nearDistance > 0.0)))
        depth = {1.0, 2.0};
    const glm::dmat4 full = frame.camera.projectionMatrix(aspect, depth.nearDistance, depth.farDistance); // validates
    d.projection = s.regionMatrix() * full;

    m_frameSettings = s;
    m_inFrame = true;
    d.lines = false;
    m_complete = false;
    m_slabCount = 0;
    m_triangleCount = 0;
    d.frame = frame;
    d.perspective = perspective;
    if (d.poolThreads != s.threads) { // one thread: no pool, everything inline
        const int threads = s.threads == 0 ? int(std::thread::hardware_concurrency()) : std::min(s.threads, 256);
        d.pool = threads > 1 ? std::make_unique<WorkerPool>(threads) : nullptr;
        d.poolThreads = s.threads;
    }
    if (m_image.width() != s.width || m_image.height() != s.height)
        m_image = ImageRgba(s.width, s.height);
    else
        m_image.fill(glm::vec4(0.0f));
    d.width = s.width;
    d.height = s.height;
    d.tilesX = (s.width + kTileSize - 1) / kTileSize;
    d.tilesY = (s.height + kTileSize - 1) / kTileSize;
    d.bins.resize(std::size_t(d.tilesX) * std::size_t(d.tilesY));
    d.clearBatch(); // what a cancelled or failed frame left
    d.table = m_table;

    // Pixel ray through NDC (nx, ny): view-space direction (nx / P00, ny / P11, -1) for the symmetric
    // frustum of Camera::projectionMatrix; 1 / cos(angle) = sqrt(1 + tan^2 x + tan^2 y).
    d.tanX2.assign(std::size_t(s.width), 0.0f);
    d.tanY2.assign(std::size_t(s.height), 0.0f);
    if (perspective) {
        for (int col = 0; col < s.width; ++col) {
            const double t = (2.0 * (s.regionX + col + 0.5) / s.fullWidth() - 1.0) / full[0][0];
            d.tanX2[std::size_t(col)] = float(t * t);
        }
        for (int row = 0; row < s.height; ++row) {
            const double t = (1.0 - 2.0 * (s.regionY + row + 0.5) / s.fullHeight()) / full[1][1];
            d.tanY2[std::size_t(row)] = float(t * t);
        }
    }

    d.occupancy = m_boundary && m_boundary->usable();
    m_occupancy = {};
    d.clipped = d.occupancy && frame.clipBox.has_value();
    if (d.occupancy) {
        m_occupancy.on = true;
        auto crossings = [&d, surface = m_boundary, nearDistance = depth.nearDistance] {
            const auto t0 = std::chrono::steady_clock::now();
            try {
                computeOccupancy(d, *surface, nearDistance, d.pool.get());
                if (d.clipped) computeClipRanges(d, *d.frame.clipBox);
            } catch (...) {
                d.occupancyError = std::current_exception();
            }
            d.occupancyCrossings = d.crossings.size();
            d.occupancySeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        };
        if (d.pool) {
            if (!d.occupancyThread) d.occupancyThread = std::make_unique<WorkerPool>(1);
            d.occupancyPending = true;
            d.occupancyThread->submit(std::move(crossings));
        } else {
            crossings(); // one thread: everything inline
            if (d.occupancyError) std::rethrow_exception(std::exchange(d.occupancyError, nullptr));
            m_occupancy.crossings = d.occupancyCrossings;
            m_occupancy.seconds = d.occupancySeconds;
        }
    }

    const bool clipLines = m_showClip && frame.clipBox.has_value();
    d.lines = m_showBounds || clipLines;
    if (d.lines) {
        d.lineDepth.assign(std::size_t(s.width) * std::size_t(s.height), -std::numeric_limits<float>::infinity());
        if (m_showBounds) drawBox(d, m_image, frame.bounds, glm::vec4(0.75f, 0.75f, 0.75f, 1.0f));
        if (clipLines) drawBox(d, m_image, *frame.clipBox, glm::vec4(1.0f, 0.8f, 0.2f, 1.0f));
    }
}

void CpuCompositor::setBoundary(std::shared_ptr<const BoundarySurface> surface) { m_boundary = std::move(surface); }

void CpuCompositor::setDepthExtent(std::shared_ptr<const DepthExtent> extent) {
    m_extent = std::move(extent);
}

void CpuCompositor::setWireframes(bool boundingBox, bool clipBox) {
    m_showBounds = boundingBox;
    m_showClip = clipBox;
}


void CpuCompositor::endFrame(bool complete) {
    if (m_inFrame) flushBatch();
    m_inFrame = false;
    m_complete = complete;
}

void CpuCompositor::consumeSlab(const MeshedSlab& slab) {
    if (!m_inFrame) throw RangeError("CpuCompositor: consumeSlab outside beginFrame/endFrame");
    const std::size_t nv = slab.positions.size();
    if (slab.values.size() != nv)
        throw RangeError("slab values " + std::to_string(slab.values.size()) + " != positions " +
                         std::to_string(nv));
    if (slab.triangles.size() % 3 != 0)
        throw RangeError("slab triangle index count " + std::to_string(slab.triangles.size()) +
                         " is not a multiple of 3");
    for (std::uint32_t index : slab.triangles)
        if (index >= nv)
            throw RangeError("slab triangle index " + std::to_string(index) + " outside [0, " +
                             std::to_string(nv) + ")");
    Impl& d = *m_impl;
    const glm::dvec3 origin = d.frame.origin;
    const double z = origin.z + slab.planeZ; // view-space depth of the plane (negative in front)
    if (!(slab.thickness > 0.0) || !std::isfinite(z) || (d.perspective && !(z < 0.0)) ||
        slab.triangles.empty())
        return;
    ++m_slabCount;

    const TransferTable& table = *d.table;
    const bool perVertex = m_frameSettings.classification == Classification::PerVertex;
    const int width = d.width, height = d.height;
    const glm::dmat4& P = d.projection;
    // Optical depth per unit opacity along the view axis: thickness / unitDistance.
    const double depthScale = slab.thickness / table.unitDistance();

    // 1. Vertices: screen position, snapped position; the values (and per-vertex colours) join the batch.
    const std::size_t vBase = d.values.size();
    d.vertices.resize(nv);
    d.values.insert(d.values.end(), slab.values.begin(), slab.values.end());
    if (perVertex) d.colours.resize(vBase + nv);
    d.parallel(nv, 2048, [&](std::size_t i) {
        ScreenVertex& sv = d.vertices[i];
        const glm::dvec3 p(origin.x + double(slab.positions[i].x), origin.y + double(slab.positions[i].y), z);
        const glm::dvec4 clip = P * glm::dvec4(p, 1.0);
        sv.x = (clip.x / clip.w + 1.0) * 0.5 * width;
        sv.y = (1.0 - clip.y / clip.w) * 0.5 * height;
        sv.finite = std::isfinite(sv.x) && std::isfinite(sv.y);
        sv.inGuard = sv.finite && sv.x >= -kGuardPixels && sv.x <= width + kGuardPixels &&
                     sv.y >= -kGuardPixels && sv.y <= height + kGuardPixels;
        if (sv.inGuard) {
            sv.qx = snap(sv.x);
            sv.qy = snap(sv.y);
        }
        if (perVertex) {
            const float value = slab.values[i];
            glm::vec4 premultiplied(0.0f);
            if (!std::isnan(value)) {
                const glm::vec4 c = table.lookup(value);
                const double length = depthScale * (d.perspective ? glm::length(p) / -z : 1.0);
                const double alpha = slabAlpha(c.w, 1.0, length);
                premultiplied = glm::vec4(glm::vec3(c) * float(alpha), float(alpha));
            }
            d.colours[vBase + i] = premultiplied;
        }
    });

    // 2. Triangle setup, in parallel; the rare triangles reaching beyond the guard band are clipped after.
    const std::uint32_t pass = std::uint32_t(d.passes.size());
    SlabPass& sp = d.passes.emplace_back();
    sp.depthScale = float(depthScale);
    sp.planeViewZ = float(z);
    sp.zFar = float(origin.z + slab.zFar);
    sp.zNear = float(origin.z + slab.zNear);
    sp.thickness = float(slab.thickness);
    const std::size_t nt = slab.triangles.size() / 3;
    const std::size_t tBase = d.triangles.size();
    d.triangles.resize(tBase + nt);
    d.parallel(nt, 1024, [&](std::size_t t) {
        RasterTriangle& rt = d.triangles[tBase + t];
        rt = RasterTriangle{};
        rt.pass = pass;
        const std::uint32_t i0 = slab.triangles[3 * t], i1 = slab.triangles[3 * t + 1], i2 = slab.triangles[3 * t + 2];
        rt.v = {std::uint32_t(vBase + i0), std::uint32_t(vBase + i1), std::uint32_t(vBase + i2)};
        const ScreenVertex& a = d.vertices[i0];
        const ScreenVertex& b = d.vertices[i1];
        const ScreenVertex& c = d.vertices[i2];
        if (!a.finite || !b.finite || !c.finite) return;
        rt.anyNan = std::isnan(slab.values[i0]) || std::isnan(slab.values[i1]) || std::isnan(slab.values[i2]);
        if (!a.inGuard || !b.inGuard || !c.inGuard) {
            rt.needsClip = true;
            return;
        }
        // Planes from the snapped corners: a covered pixel then has barycentrics in [0, 1] (up to rounding).
        const double s = 1.0 / double(kSubpixels);
        if (!setPlanes(rt, {double(a.qx) * s, double(a.qy) * s}, {double(b.qx) * s, double(b.qy) * s},
                       {double(c.qx) * s, double(c.qy) * s}))
            return;
        rt.valid = setCoverage(rt, {a.qx, b.qx, c.qx}, {a.qy, b.qy, c.qy}, width, height);
    });
    const double gx0 = -kGuardPixels, gy0 = -kGuardPixels, gx1 = width + kGuardPixels, gy1 = height + kGuardPixels;
    for (std::size_t t = tBase; t < tBase + nt; ++t) {
        if (!d.triangles[t].needsClip) continue;
        RasterTriangle base = d.triangles[t];
        d.triangles[t].valid = false;
        const ScreenVertex* sv[3] = {&d.vertices[base.v[0] - vBase], &d.vertices[base.v[1] - vBase],
                                     &d.vertices[base.v[2] - vBase]};
        const Point p0{sv[0]->x, sv[0]->y}, p1{sv[1]->x, sv[1]->y}, p2{sv[2]->x, sv[2]->y};
        if (!setPlanes(base, p0, p1, p2)) continue;
        const std::vector<Point> poly = clipToRect({p0, p1, p2}, gx0, gy0, gx1, gy1);
        for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
            RasterTriangle piece = base;
            piece.needsClip = false;
            if (setCoverage(piece, {snap(poly[0].x), snap(poly[k].x), snap(poly[k + 1].x)},
                            {snap(poly[0].y), snap(poly[k].y), snap(poly[k + 1].y)}, width, height)) {
                piece.valid = true;
                d.triangles.push_back(piece);
            }
        }
    }

    // 3. Binning by bounding box, in triangle order (after the batch's earlier slabs).
    for (std::size_t t = tBase; t < d.triangles.size(); ++t) {
        const RasterTriangle& rt = d.triangles[t];
        if (!rt.valid) continue;
        ++m_triangleCount;
        for (int ty = rt.row0 / kTileSize; ty <= rt.row1 / kTileSize; ++ty)
            for (int tx = rt.col0 / kTileSize; tx <= rt.col1 / kTileSize; ++tx)
                d.bins[std::size_t(ty) * std::size_t(d.tilesX) + std::size_t(tx)].push_back(std::uint32_t(t));
    }
    if (d.triangles.size() >= kBatchTriangles || d.values.size() >= kBatchTriangles) flushBatch();
}

void CpuCompositor::flushBatch() {
    Impl& d = *m_impl;
    if (d.occupancyPending) {
        d.waitOccupancy();
        m_occupancy.crossings = d.occupancyCrossings;
        m_occupancy.seconds = d.occupancySeconds;
    }
    if (d.passes.empty()) return;
    // 4. Tiles in parallel, each drawing every slab of the batch: every pixel is written by its tile's task alone.
    RasterContext ctx{*d.table, d};
    if (d.occupancy) ctx.occupancy = true;
    else if (m_extent && m_extent->width == d.width && m_extent->height == d.height &&
             m_frameSettings.fullWidth() == d.width && m_frameSettings.fullHeight() == d.height)
        ctx.extent = m_extent.get();
    const bool perVertex = m_frameSettings.classification == Classification::PerVertex;
    d.parallel(d.bins.size(), 1, [&](std::size_t tile) {
        if (perVertex) {
            rasterizeTilePerVertex(ctx, tile, m_image);
            return;
        }
        thread_local std::unique_ptr<FragmentBatch> batch; // 18 KiB per thread, not on the stack
        if (!batch) batch = std::make_unique<FragmentBatch>();
        if (d.perspective)
            rasterizeTilePerFragment<true>(ctx, tile, m_image, *batch);
        else
            rasterizeTilePerFragment<false>(ctx, tile, m_image, *batch);
    });
    d.clearBatch();
}

void computeBoundaryCrossings(const BoundarySurface& surface, const glm::dmat4& view, const glm::dmat4& projection,
                              bool perspective, double nearDistance, int width, int height, WorkerPool* pool,
                              BoundaryCrossings& out) {
    FrameState d; // what computeOccupancy reads of a frame
    d.frame.view = view;
    d.projection = projection;
    d.perspective = perspective;
    d.width = width;
    d.height = height;
    d.tilesX = (width + CpuCompositor::kTileSize - 1) / CpuCompositor::kTileSize;
    d.tilesY = (height + CpuCompositor::kTileSize - 1) / CpuCompositor::kTileSize;
    d.bins.resize(std::size_t(d.tilesX) * std::size_t(d.tilesY));
    d.crossingStart = std::move(out.start); // re-use the storage
    d.crossings = std::move(out.depths);
    computeOccupancy(d, surface, nearDistance, pool, &out.maxCount);
    out.width = width;
    out.height = height;
    out.start = std::move(d.crossingStart);
    out.depths = std::move(d.crossings);
    out.rowFirst = std::move(d.occupiedFirst);
    out.rowLast = std::move(d.occupiedLast);
}

} // namespace slabcast
