// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/boundary_surface.h"
#include "data/volume.h"
#include "model/camera.h"
#include "model/transfer_function.h"
#include "pipeline/frame_pipeline.h"
#include "render/compositor_settings.h"

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace slabcast {

inline constexpr int kSessionFormatVersion = 1;

/// Which hierarchy level a session draws: a fixed one, or Auto (the finest that meets the frame-time budget
/// while navigating, refining up to `cap` when still).
struct LevelChoice {
    bool automatic = true;
    int fixed = 0;         ///< level when not automatic, 0 = finest
    double budgetMs = 33.0; ///< frame-time budget for Auto, (0, 10000]
    int cap = 0;           ///< finest level Auto refines to when still (0 = the finest of all)
};

/// Everything that makes a picture, as a plain value: what a `.slabcast` session file holds.
struct Session {
    std::filesystem::path dataFile; ///< absolute once loaded
    std::string field;              ///< empty: the data's first field
    LevelChoice level;
    Camera camera;
    TransferFunction transferFunction;
    std::optional<Bounds> clipBox;
    SlicingParameters slicing = defaultSlicing();
    /// Nearest: each slab covers the whole box cut, and the occupancy trims it to the data (the most accurate
    /// with the occupancy on every data set measured: core/render/occupancy.md).
    BoundaryMode boundary = BoundaryMode::Nearest;
    Classification classification = Classification::PerFragment;
    /// Each slab counts only its depth inside the data's boundary surface (ImageCompositor::setBoundary); off
    /// is the paper's method. Sessions without the key (written before it existed) get it on.
    bool occupancy = true;
    /// The boundary surface the occupancy uses (render.surface, render.surfaceAlpha); sessions without the
    /// keys get Auto: the cells' boundary, else the points' convex hull (a .slabh: the surface it stores).
    SurfaceChoice surface;
    glm::dvec3 background{0.1, 0.1, 0.1};
    int width = 1024, height = 768; ///< the image size exports default to

    /// Throws RangeError naming the member when any part is outside its range (camera, transfer function,
    /// slicing, level, size, clip box, background, surface).
    void validate() const;
};

/// A session read from a file, with what was ignored in it.
struct LoadedSession {
    Session session;
    std::vector<std::string> warnings; ///< "unknown key 'x' at camera.x, skipping it"
};

/// The session as JSON (format "slabcast-session", version 1). The data file is stored relative to the
/// session file's folder when it lies below it or beside it, absolute otherwise.
std::string sessionJson(const Session& session, const std::filesystem::path& sessionPath);

/// Parses a session into a new object (nothing else is touched): unknown keys give warnings, a newer
/// version is refused, a missing or wrong member is an IoError naming `sessionPath` and the member
/// ("camera.eye: expected 3 numbers"); JSON syntax errors name the byte offset. A relative data path is
/// resolved against the session file's folder. The values are validated (Session::validate).
LoadedSession parseSession(std::string_view json, const std::filesystem::path& sessionPath);

/// Writes atomically (temporary file + rename). Throws IoError naming `path`.
void saveSession(const std::filesystem::path& path, const Session& session);
/// Reads and parses. Throws IoError naming `path`.
LoadedSession loadSession(const std::filesystem::path& path);

/// A session with sensible defaults for `volume`: isometric perspective camera framing it, the default
/// transfer function (defaultTransferFunction: log only for a field with no negative value whose positive
/// values span more than three decades; unit distance a tenth of the bounds' diagonal) of field `field`, or
/// without it of the first field that varies (defaultFieldIndex). Throws RangeError for a field out of range.
Session defaultSession(const Volume& volume, std::size_t field);
Session defaultSession(const Volume& volume);

/// "hull", "nearest", "transparent" / "fragment", "vertex"; the parsers throw RangeError for other names.
std::string boundaryModeName(BoundaryMode mode);
BoundaryMode boundaryModeFromName(const std::string& name);
std::string classificationName(Classification c);
Classification classificationFromName(const std::string& name);

} // namespace slabcast
