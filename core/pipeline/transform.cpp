// SPDX-License-Identifier: BSD-3-Clause
#include "pipeline/transform.h"

#include "data/error.h"
#include "pipeline/worker_pool.h"

#include <glm/mat3x3.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace slabcast {
namespace {

// Chunks of this many points, at least: below it a task costs more than it saves.
constexpr std::size_t kChunkPoints = 1 << 16;

struct TransformContext {
    const Volume& volume;
    const Field& field;
    glm::dmat3 rotation;
    const std::optional<Bounds>& clipBox;

    // 0: kept, 1: non-finite, 2: clipped.
    int classify(std::size_t i) const {
        const glm::vec3& p = volume.positions[i];
        if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))) return 1;
        if (clipBox) {
            const glm::dvec3 a = volume.origin + glm::dvec3(p);
            if (!(a.x >= clipBox->min.x && a.x <= clipBox->max.x && a.y >= clipBox->min.y &&
                  a.y <= clipBox->max.y && a.z >= clipBox->min.z && a.z <= clipBox->max.z))
                return 2;
        }
        return 0;
    }

    // Transforms the kept points of [begin, end) into out from index `at`; returns the next index.
    std::size_t write(std::size_t begin, std::size_t end, ViewPoints& out, std::size_t at) const {
        for (std::size_t i = begin; i < end; ++i) {
            if (classify(i) != 0) continue;
            const glm::dvec3 v = rotation * glm::dvec3(volume.positions[i]);
            out.x[at] = static_cast<float>(v.x);
            out.y[at] = static_cast<float>(v.y);
            out.z[at] = static_cast<float>(v.z);
            out.index[at] = static_cast<std::uint32_t>(i);
            out.value[at] = pipelineValue(field.values[i]);
            ++at;
        }
        return at;
    }
};

} // namespace

void transformToView(const Volume& volume, const Field& field, const Camera& camera, ViewPoints& out,
                     const std::optional<Bounds>& clipBox) {
    transformToView(volume, field, camera, out, clipBox, nullptr);
}

void transformToView(const Volume& volume, const Field& field, const Camera& camera, ViewPoints& out,
                     const std::optional<Bounds>& clipBox, WorkerPool* pool) {
    const glm::dmat4 view = camera.viewMatrix(); // validates the camera
    const std::size_t n = volume.pointCount();
    if (field.values.size() != n)
        throw RangeError("field '" + field.name + "' has " + std::to_string(field.values.size()) +
                         " values for " + std::to_string(n) + " points");
    if (n > std::numeric_limits<std::uint32_t>::max())
        throw RangeError("point count " + std::to_string(n) + " outside [0, 2^32 - 1]");

    // view * (origin + p) = view * origin + R * p for the rigid view matrix: transforming the small float
    // offsets by the rotation alone avoids the cancellation of subtracting two large view positions.
    const TransformContext context{volume, field, glm::dmat3(view), clipBox};
    out.origin = glm::dvec3(view * glm::dvec4(volume.origin, 1.0));
    out.clipped = 0;
    out.nonFinite = 0;

    const std::size_t chunks = pool ? std::clamp<std::size_t>(n / kChunkPoints, 1, 256) : 1;
    if (chunks == 1) {
        out.resize(n); // within capacity from the second frame on
        const std::size_t kept = context.write(0, n, out, 0);
        for (std::size_t i = 0; i < n && kept < n; ++i) {
            const int c = context.classify(i);
            out.nonFinite += c == 1;
            out.clipped += c == 2;
        }
        out.resize(kept);
        return;
    }
    const auto chunkBegin = [&](std::size_t c) { return n * c / chunks; };
    if (!clipBox) {
        // Every position is normally finite (Volume::setPositions refuses others): one pass writing each
        // point at its own index, and the serial loop only if a chunk finds a non-finite one after all.
        out.resize(n);
        std::vector<char> complete(chunks, 0);
        pool->parallelFor(chunks, [&](std::size_t c) {
            const std::size_t begin = chunkBegin(c), end = chunkBegin(c + 1);
            complete[c] = context.write(begin, end, out, begin) == end;
        });
        if (std::all_of(complete.begin(), complete.end(), [](char ok) { return ok != 0; })) return;
        transformToView(volume, field, camera, out, clipBox, nullptr);
        return;
    }
    // Two passes: count the kept points of every chunk, then write each chunk at its prefix offset, so
    // that the kept points stay in source order as in the serial version.
    std::vector<std::size_t> kept(chunks), nonFinite(chunks), clipped(chunks);
    pool->parallelFor(chunks, [&](std::size_t c) {
        // Count in locals: neighbouring chunks' counters share a cache line.
        std::size_t k0 = 0, k1 = 0, k2 = 0;
        for (std::size_t i = chunkBegin(c); i < chunkBegin(c + 1); ++i) {
            const int k = context.classify(i);
            k0 += k == 0;
            k1 += k == 1;
            k2 += k == 2;
        }
        kept[c] = k0;
        nonFinite[c] = k1;
        clipped[c] = k2;
    });
    std::vector<std::size_t> offset(chunks + 1, 0);
    for (std::size_t c = 0; c < chunks; ++c) {
        offset[c + 1] = offset[c] + kept[c];
        out.nonFinite += nonFinite[c];
        out.clipped += clipped[c];
    }
    out.resize(offset[chunks]);
    pool->parallelFor(chunks,
                      [&](std::size_t c) { context.write(chunkBegin(c), chunkBegin(c + 1), out, offset[c]); });
}

void transformToViewInOrder(const Volume& volume, const Field& field, const Camera& camera, ViewPoints& out,
                            WorkerPool* pool) {
    const glm::dmat4 view = camera.viewMatrix(); // validates the camera
    const std::size_t n = volume.pointCount();
    if (field.values.size() != n)
        throw RangeError("field '" + field.name + "' has " + std::to_string(field.values.size()) +
                         " values for " + std::to_string(n) + " points");
    const glm::dmat3 rotation(view);
    out.origin = glm::dvec3(view * glm::dvec4(volume.origin, 1.0));
    const std::size_t m = out.index.size();
    out.x.resize(m);
    out.y.resize(m);
    out.z.resize(m);
    out.value.resize(m);
    // Each chunk writes its own range; a bad index is reported after the chunks are done.
    const auto gather = [&](std::size_t begin, std::size_t end) {
        bool ok = true;
        for (std::size_t i = begin; i < end; ++i) {
            const std::uint32_t k = out.index[i];
            if (k >= n) {
                ok = false;
                continue;
            }
            const glm::dvec3 v = rotation * glm::dvec3(volume.positions[k]);
            out.x[i] = static_cast<float>(v.x);
            out.y[i] = static_cast<float>(v.y);
            out.z[i] = static_cast<float>(v.z);
            out.value[i] = pipelineValue(field.values[k]);
        }
        return ok;
    };
    const std::size_t chunks = pool ? std::clamp<std::size_t>(m / kChunkPoints, 1, 256) : 1;
    bool ok = true;
    if (chunks == 1) {
        ok = gather(0, m);
    } else {
        std::vector<char> good(chunks, 0);
        pool->parallelFor(chunks, [&](std::size_t c) { good[c] = gather(m * c / chunks, m * (c + 1) / chunks); });
        ok = std::all_of(good.begin(), good.end(), [](char g) { return g != 0; });
    }
    if (!ok)
        throw RangeError("transformToViewInOrder: a point index outside [0, " + std::to_string(n) + ")");
}

} // namespace slabcast
