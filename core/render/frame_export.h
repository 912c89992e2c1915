// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "io/exr_writer.h"
#include "model/camera.h"
#include "pipeline/frame_pipeline.h"
#include "render/image_compositor.h"

#include <cstddef>
#include <filesystem>
#include <functional>
#include <stop_token>

namespace slabcast {

/// How a frame is cut into regions for compositors and memory: horizontal bands of whole rows, each at most
/// `bandBytes` of RGBA floats, and within a band columns no wider than the compositor's maxImageSide() (or
/// `maxTileSide` when set, for tests).
struct FrameTiling {
    std::size_t bandBytes = std::size_t{256} << 20;
    int maxTileSide = 0;
};

/// Progress of a tiled frame: called after each tile with (tiles done, tiles in all).
using FrameProgress = std::function<void(int done, int total)>;
/// Progress within the tile being drawn, so that a frame of one large tile does not sit at 0% until it is done:
/// (tiles done before this one, tiles in all, the share in [0, 1] of the view's depth range composited so far
/// in this one: the slabs arrive back to front), after each slab, on the thread that renders.
using TileProgress = std::function<void(int done, int total, double fraction)>;

struct FrameExportResult {
    bool complete = false; ///< false when stopped: then no file was written (or a previous one kept)
    int tiles = 0;
    double seconds = 0.0;
    FrameStats firstTile; ///< the pipeline's frame for the first tile (meshing); later tiles re-use it
};

/// Renders `camera`'s view of the pipeline's volume as a width x height frame, region by region with
/// `compositor` (its classification, background and threads are kept; size and region are set per tile), and
/// streams it band by band to the EXR file `path`, so that a 32768 x 32768 frame needs one band of memory, not
/// 16 GiB. The pipeline meshes once; every further tile re-uses the meshes. Atomic: the file appears only when
/// complete. A stop request ends the export between tiles (or inside the pipeline) and writes nothing.
/// Throws RangeError for a size outside [1, 65536] per side, Error naming `path` and the bytes needed and
/// available when the band, tile and writer buffers do not fit in availableMemory() (checked before anything
/// is rendered), IoError naming `path` when writing fails, and whatever the pipeline or compositor throw.
FrameExportResult exportFrameExr(FramePipeline& pipeline, ImageCompositor& compositor, const Camera& camera,
                                 int width, int height, const std::filesystem::path& path,
                                 const ExrWriteOptions& exr = {}, const FrameTiling& tiling = {},
                                 const FrameProgress& progress = {}, std::stop_token stop = {},
                                 const TileProgress& withinTile = {});

/// The same tiling into one image in memory (PNG, tests). Returns an empty image when stopped; `result`, when
/// given, receives the tiles, time and first tile's stats. Throws RangeError when width x height is not a
/// valid ImageRgba size, Error when the image and its bands do not fit in availableMemory().
ImageRgba renderFrame(FramePipeline& pipeline, ImageCompositor& compositor, const Camera& camera, int width,
                      int height, const FrameTiling& tiling = {}, const FrameProgress& progress = {},
                      std::stop_token stop = {}, FrameExportResult* result = nullptr,
                      const TileProgress& withinTile = {});

} // namespace slabcast
