// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "cli/options.h"
#include "data/boundary_surface.h"
#include "model/session.h"
#include "data/volume.h"
#include "model/camera.h"
#include "model/transfer_function.h"
#include "render/image.h"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <ostream>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace slabcast::cli {

/// The data, camera and transfer-function setup that `render`, `reference` and `bench-accuracy` share.

/// `count` finite numbers separated by commas from the value `text` of `option`. Throws UsageError otherwise.
std::vector<double> numberList(const std::string& option, const std::string& text, std::size_t count);

/// --surface auto|convex|concave[=ALPHA] (names: surfaceKindName), else the session's choice, else auto.
/// Throws UsageError for another value or an ALPHA that is not a number, RangeError for one that is not
/// positive and finite.
SurfaceChoice surfaceOption(const Parsed& p, const std::optional<Session>& session = std::nullopt);

/// boundaryFor(volume, choice), with a warning on `out` when a concave hull has no triangles (alpha too
/// small: the occupancy is off). Throws Error when the surface does not fit in memory.
BoundarySurface boundaryWithWarning(const Volume& volume, const SurfaceChoice& choice, std::ostream& out);

/// Loads DATA: level `level` (0 = finest) of a .slabh hierarchy, a demo scene "demo:NAME" (its point count
/// from --points, default 200,000) or a data file (--q for a PLOT3D solution), with the file's cells only
/// when `keepCells`. With `boundary`, also the data's boundary surface for the occupancy: a data file's cells'
/// boundary (or its points' convex hull), a hierarchy's stored surface (a version-1 file has none: the hull of
/// the level's points), a demo scene's hull; a `surface` other than auto (surfaceOption) takes the points'
/// convex or concave hull instead (a hierarchy's: of its finest level). Warnings go to `out`. Throws
/// UsageError for an unknown demo scene or a level of a file that is not a hierarchy, RangeError for a level
/// beyond the hierarchy, IoError for unreadable files.
Volume loadData(const std::string& data, const Parsed& p, std::size_t level, std::ostream& out,
                bool keepCells = false, std::shared_ptr<const BoundarySurface>* boundary = nullptr,
                const SurfaceChoice& surface = {});

/// The occupancy of --occupancy on|off, else the session's, else on. Throws UsageError for other values.
bool occupancyOption(const Parsed& p, const std::optional<Session>& session);

/// The camera of --camera, --view (default iso), --ortho and --parallel-scale for data of `bounds`
/// (absolute data coordinates). Throws UsageError for malformed options, RangeError for an invalid camera.
Camera makeCamera(const Parsed& p, const Bounds& bounds);

/// The transfer function of --tf, or defaultTransferFunction() over the field's range (log scale with --log,
/// linear with --linear, else defaultScale(): log only for a field with no negative value spanning more than
/// 3 decades; unit distance diagonal / 10), with --unit-distance applied. Writes the "Scale:" line (the scale
/// and why, scaleNote) and warnings to `out`. Throws UsageError (--log with --linear), RangeError (no finite
/// value; --log without a positive value) or IoError (unreadable preset).
TransferFunction makeTransferFunction(const Parsed& p, const Field& field, const Bounds& bounds, std::ostream& out);

/// The scale of `tf` for `field` and why, for the "Scale:" line: describeScale(), then `source` (the option
/// or the session it came from) or "by default" with the option that changes it.
std::string scaleNote(const TransferFunction& tf, const Field& field, const std::string& source);

/// A warning on `out` when field `field` of `volume` is constant (or has no finite value): it draws nothing.
/// Names the fields that vary.
void warnIfConstant(const Volume& volume, std::size_t field, std::ostream& out);

/// WIDTHxHEIGHT in pixels. Throws UsageError when malformed, RangeError outside [1, 65536] per side.
std::pair<int, int> parseSize(const std::string& text);

/// What render and reference take from their positional argument: the session it names (a `.slabcast` file,
/// its warnings written to `out`), the data file, and the level and image size — from the session unless
/// --level / --size override them. Throws IoError for a bad session.
struct FrameArguments {
    std::optional<Session> session;
    std::string data;
    std::size_t level = 0;
    int width = 1024, height = 768;
};
FrameArguments frameArguments(const Parsed& p, std::ostream& out);

/// The -o / --output image of `command` and its lower-case extension, ".exr" or ".png". Throws UsageError
/// when it is missing or has another extension.
std::pair<std::filesystem::path, std::string> imageOutput(const Parsed& p, const std::string& command);

/// Writes the opaque image `flat` as an 8-bit PNG of its values as they are (clamped to [0, 1], no sRGB or
/// other transfer curve: the transfer function's colours and the background show as ParaView shows them),
/// atomically. Throws IoError naming `path`.
void writePng(const std::filesystem::path& path, const ImageRgba& flat);

/// The camera as text, for EXR attributes.
std::string cameraText(const Camera& c);

/// `seconds` as milliseconds with a unit, for messages.
std::string ms(double seconds);

/// The index of field --field of `volume` (without the option the first field that varies,
/// defaultFieldIndex). Throws UsageError naming the fields when
/// there is no such field, RangeError when the volume has no field.
std::size_t fieldIndex(const Parsed& p, const Volume& volume, const std::string& dataName);

} // namespace slabcast::cli
