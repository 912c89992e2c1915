// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "io/volume_reader.h"
#include "model/camera.h"
#include "model/session.h"

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace slabcast {

/// The renderers Slabcast hands a view to.
enum class PresetTarget { ParaView, VisIt, OSPRay };

/// ParaView camera configuration (.pvcc XML, ../shared/FORMATS.md section 2): position, focal point, view up,
/// centre of rotation, view angle, parallel scale and projection.
std::string paraViewCameraXml(const Camera& camera);
/// Reads a .pvcc back. Throws IoError naming `source` when the XML is malformed or a property is missing.
Camera parseParaViewCamera(std::string_view xml, const std::string& source);

/// What the exported ParaView script needs to choose ParaView 5.11's most faithful picture of a session's view
/// (measured against Slabcast's exact reference, tests/bench/README.md); the script completes the choice once
/// it has the mesh: Bunyk ray cast where it is exact for the transfer function and Projected tetra's thickness
/// table is coarse for the mesh (or the cells are not all tetrahedra), otherwise Projected tetra, in
/// perspective without a Delaunay mesh's hull slivers.
struct ParaViewMapperChoice {
    /// Linear scale, every opacity point after the first at a range end or a colour point: ParaView 5.11's
    /// Bunyk ray cast ignores a log scale and behaves as if the other opacity points were dropped.
    bool bunykExact = false;
    bool perspective = true;
    std::string reason; ///< Python comment lines ("# ..."), for the script
};
/// Throws RangeError for an invalid session.
ParaViewMapperChoice paraViewMapperChoice(const Session& session);

/// How the exported ParaView script opens a session's data file: as Slabcast reads it.
struct ParaViewSource {
    /// The format Slabcast finds in the file's content (by its name when the file is not there at export
    /// time); nullopt when ParaView cannot open the data, and `problem` says why (a demo scene, a .slabh
    /// hierarchy, an unrecognised file).
    std::optional<FileFormat> format;
    /// PLOT3D: the solution (q) file Slabcast reads with the grid (the grid's name with "q" for "xyz", or
    /// .q for .x/.g/.grd/.xyz); empty when there is none.
    std::filesystem::path solution;
    std::string problem;
};
/// Reads at most the file's content to sniff it; never throws.
ParaViewSource paraViewSource(const std::filesystem::path& dataFile);

/// A pvpython script (FORMATS.md section 3, every step in order) that opens `session`'s data, applies the
/// preset `presetFile` named `presetName` to colour and opacity separately (and the log-scale flag, which
/// ApplyPreset drops in 5.11), sets the unit distance, the background, the camera from `cameraFile`, renders
/// with the mapper of paraViewMapperChoice (the script says what it chose and why, in its comments and its
/// output) and saves `pngFile` at the session's size. The data opens as paraViewSource() says: PLOT3D with
/// its solution file and Slabcast's derived arrays, a point list through CSV Reader and Table To Points;
/// point clouds then get ParaView's Delaunay 3D, as Slabcast's reference does. A field Slabcast split off a
/// vector array (NAME_X, NAME_Magnitude) is coloured by that array's component; a clip box becomes ParaView's
/// exact Clip by a box, which cuts the cells at its faces as Slabcast's picture does.
std::string paraViewScript(const Session& session, const std::string& presetName,
                           const std::filesystem::path& presetFile, const std::filesystem::path& cameraFile,
                           const std::filesystem::path& pngFile);

/// A VisIt colour table (.ct XML, FORMATS.md section 4) of the transfer function's colours.
std::string visitColorTable(const TransferFunction& tf, const std::string& name);
/// A VisIt CLI script: open the data, a Volume plot of the field with the colour table and a 256-entry
/// freeform opacity, and View3DAttributes from the camera; a clip box becomes a Box operator.
std::string visitScript(const Session& session, const std::string& colorTableName);

/// OSPRay: a `piecewiseLinear` transfer function (colours and opacities evenly resampled, 256 entries, over
/// the value range), the camera and the clip box ("clipBox": {"lower", "upper"} or null; OSPRay's JSON has
/// no clipping of its own: a volume's clipping geometry is for the application to build), as JSON.
std::string osprayJson(const Session& session);

/// Writes the files for `target` into `folder` (created if needed), each atomically; returns their paths.
/// ParaView: NAME.json (preset), NAME.pvcc, NAME.py; VisIt: NAME.ct, NAME_visit.py; OSPRay: NAME_ospray.json.
/// Throws IoError naming the file that could not be written, RangeError for an invalid session.
std::vector<std::filesystem::path> exportPresets(const Session& session, PresetTarget target,
                                                 const std::filesystem::path& folder, const std::string& name);

/// "paraview", "visit", "ospray"; the parser throws RangeError for other names.
PresetTarget presetTargetFromName(const std::string& name);

} // namespace slabcast
