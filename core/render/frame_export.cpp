// SPDX-License-Identifier: BSD-3-Clause
#include "render/frame_export.h"

#include "data/error.h"
#include "data/memory_budget.h"

#include <algorithm>
#include <chrono>
#include <optional>
#include <string>

namespace slabcast {
namespace {

struct Band {
    int row0 = 0, rows = 0;
};

// Bands of whole rows within the memory budget, each no taller than the largest tile side.
std::vector<Band> bands(int width, int height, const FrameTiling& tiling, int maxSide) {
    const std::size_t rowBytes = std::size_t(width) * sizeof(glm::vec4);
    const auto byMemory = int(std::clamp<std::size_t>(tiling.bandBytes / rowBytes, 1, std::size_t(height)));
    const int rows = std::max(1, std::min(byMemory, maxSide));
    std::vector<Band> out;
    for (int r = 0; r < height; r += rows)
        out.push_back({r, std::min(rows, height - r)});
    return out;
}

// Passes a frame's slabs on to `inner` and reports after each how far back to front the frame has come: the
// share of the frame's depth range (FrameInfo::depth) behind the slab's near face.
class TileProgressConsumer final : public SlabConsumer {
  public:
    TileProgressConsumer(SlabConsumer& inner, const TileProgress& report, int done, int total)
        : m_inner(inner), m_report(report), m_done(done), m_total(total) {}
    void beginFrame(const FrameInfo& frame) override {
        m_originZ = frame.origin.z;
        m_near = frame.depth.nearDistance;
        m_far = frame.depth.farDistance;
        m_inner.beginFrame(frame);
        m_report(m_done, m_total, 0.0);
    }
    void consumeSlab(const MeshedSlab& slab) override {
        m_inner.consumeSlab(slab);
        const double distance = -(m_originZ + slab.zNear); // view space looks along -z
        const double span = m_far - m_near;
        m_report(m_done, m_total, span > 0.0 ? std::clamp((m_far - distance) / span, 0.0, 1.0) : 1.0);
    }
    void endFrame(bool complete) override {
        m_inner.endFrame(complete);
        if (complete) m_report(m_done, m_total, 1.0);
    }

  private:
    SlabConsumer& m_inner;
    const TileProgress& m_report;
    int m_done, m_total;
    double m_originZ = 0.0, m_near = 0.0, m_far = 1.0;
};

// Renders the rows of `band` into `image` (width x band.rows), column tile by column tile. Returns false
// when stopped.
bool renderBand(FramePipeline& pipeline, ImageCompositor& compositor, const Camera& camera,
                const CompositorSettings& base, int width, int height, const Band& band, int maxSide,
                ImageRgba& image, ImageRgba& tile, FrameExportResult& result, int total,
                const FrameProgress& progress, const std::stop_token& stop, const TileProgress& withinTile) {
    for (int col = 0; col < width; col += maxSide) {
        if (stop.stop_requested()) return false;
        CompositorSettings s = base;
        s.frameWidth = width;
        s.frameHeight = height;
        s.regionX = col;
        s.regionY = band.row0;
        s.width = std::min(maxSide, width - col);
        s.height = band.rows;
        compositor.setSettings(s);
        TileProgressConsumer reporting(compositor, withinTile, result.tiles, total);
        SlabConsumer& consumer = withinTile ? static_cast<SlabConsumer&>(reporting) : compositor;
        const FrameStats stats = pipeline.render(camera, consumer, stop);
        if (!stats.complete) return false;
        if (result.tiles == 0) result.firstTile = stats;
        compositor.readImage(tile);
        for (int r = 0; r < band.rows; ++r)
            std::copy_n(&tile.at(0, r), s.width, &image.at(col, r));
        ++result.tiles;
        if (progress) progress(result.tiles, total);
    }
    return true;
}

int tileSide(const ImageCompositor& compositor, const FrameTiling& tiling) {
    int side = compositor.maxImageSide();
    if (tiling.maxTileSide > 0) side = std::min(side, tiling.maxTileSide);
    return std::max(1, side);
}

int tileCount(const std::vector<Band>& bs, int width, int maxSide) {
    return int(bs.size()) * ((width + maxSide - 1) / maxSide);
}

// What a tiled frame holds at once: the band and the tile read back (RGBA float), the compositor's own tile
// buffers and the writer's converted band (counted as as much again), and `wholeImage` pixels besides.
void requireFrameMemory(int width, int height, const std::vector<Band>& bs, int maxSide, std::uint64_t wholeImage,
                        const std::string& name) {
    const std::uint64_t rows = bs.empty() ? 0 : std::uint64_t(bs.front().rows);
    const std::uint64_t pixel = sizeof(glm::vec4);
    const std::uint64_t band = std::uint64_t(width) * rows * pixel;
    const std::uint64_t tile = std::uint64_t(std::min(width, maxSide)) * rows * pixel;
    const std::uint64_t needed = 2 * band + 2 * tile + wholeImage * pixel;
    const std::string what = "for a " + std::to_string(width) + " x " + std::to_string(height) + " frame" +
                             (wholeImage ? "" : " in bands of " + std::to_string(rows) + " rows");
    if (auto shortfall = memoryShortfall(needed, what)) throw Error(name.empty() ? *shortfall : name + ": " + *shortfall);
}

} // namespace

FrameExportResult exportFrameExr(FramePipeline& pipeline, ImageCompositor& compositor, const Camera& camera,
                                 int width, int height, const std::filesystem::path& path,
                                 const ExrWriteOptions& exr, const FrameTiling& tiling,
                                 const FrameProgress& progress, std::stop_token stop, const TileProgress& withinTile) {
    const auto t0 = std::chrono::steady_clock::now();
    if (width < 1 || width > ImageRgba::kMaxImageSide || height < 1 || height > ImageRgba::kMaxImageSide)
        throw RangeError("frame size " + std::to_string(width) + "x" + std::to_string(height) +
                         " outside [1, 65536] per side");
    const CompositorSettings base = compositor.settings();
    const int maxSide = tileSide(compositor, tiling);
    const std::vector<Band> bs = bands(width, height, tiling, maxSide);
    const int total = tileCount(bs, width, maxSide);
    requireFrameMemory(width, height, bs, maxSide, 0, path.string());

    FrameExportResult result;
    ExrStreamWriter writer(path, width, height, exr);
    ImageRgba band, tile;
    for (const Band& b : bs) {
        if (band.width() != width || band.height() != b.rows) band = ImageRgba(width, b.rows);
        if (!renderBand(pipeline, compositor, camera, base, width, height, b, maxSide, band, tile, result, total,
                        progress, stop, withinTile)) {
            compositor.setSettings(base);
            return result; // the writer's destructor removes its temporary file
        }
        writer.writeRows(band.pixels());
    }
    writer.commit();
    compositor.setSettings(base);
    result.complete = true;
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
}

ImageRgba renderFrame(FramePipeline& pipeline, ImageCompositor& compositor, const Camera& camera, int width,
                      int height, const FrameTiling& tiling, const FrameProgress& progress,
                      std::stop_token stop, FrameExportResult* resultOut, const TileProgress& withinTile) {
    const auto t0 = std::chrono::steady_clock::now();
    validateImageSize(width, height);
    const CompositorSettings base = compositor.settings();
    const int maxSide = tileSide(compositor, tiling);
    const std::vector<Band> bs = bands(width, height, tiling, maxSide);
    const int total = tileCount(bs, width, maxSide);
    requireFrameMemory(width, height, bs, maxSide, std::uint64_t(width) * std::uint64_t(height), {});
    ImageRgba image(width, height), band, tile;
    FrameExportResult scratch;
    FrameExportResult& result = resultOut ? *resultOut : scratch;
    result = {};
    for (const Band& b : bs) {
        if (band.width() != width || band.height() != b.rows) band = ImageRgba(width, b.rows);
        if (!renderBand(pipeline, compositor, camera, base, width, height, b, maxSide, band, tile, result, total,
                        progress, stop, withinTile)) {
            compositor.setSettings(base);
            return {};
        }
        for (int r = 0; r < b.rows; ++r)
            std::copy_n(&band.at(0, r), width, &image.at(0, b.row0 + r));
    }
    compositor.setSettings(base);
    result.complete = true;
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return image;
}

} // namespace slabcast
