// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/volume.h"
#include "model/camera.h"
#include "model/transfer_function.h"

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace slabcast {

/// The camera as one line of text, for file attributes: "eye x,y,z centre x,y,z up x,y,z viewAngle A
/// projection perspective|orthographic parallelScale S", numbers with 17 significant digits (the text of
/// slabcast-cli render's slabcast.camera attribute).
std::string exrCameraText(const Camera& camera);

/// The clip box as one line of text: "min x,y,z max x,y,z" in absolute data coordinates, 17 significant
/// digits; "none" without one.
std::string exrClipBoxText(const std::optional<Bounds>& clipBox);

/// The value of a frame's slabcast.colorEncoding attribute: what its R, G, B, A hold. Slabcast composites the
/// transfer function's colours as they are, as ParaView does (its presets hold display values, and ParaView
/// blends them and the background without a transfer to linear light): the EXR holds those values,
/// premultiplied, not linearized. Shown with no display transform, over the background, they are the PNG
/// slabcast-cli writes and the picture ParaView draws; a viewer that treats them as linear light and
/// encodes them to sRGB shows them paler.
inline constexpr const char* kExrColorEncoding =
    "premultiplied RGBA in the transfer function's own colour values (display values blended as they are, "
    "as ParaView does), not linearized: show with no display transform";

/// The EXR header attributes a rendered frame carries, in this order: slabcast.version (`version`),
/// slabcast.camera (exrCameraText), slabcast.transferFunction (its name), slabcast.transferFunctionHash
/// (transferFunctionHash, 16 hex digits), slabcast.data (`volume.sourcePath`), slabcast.field (the field's
/// name), slabcast.level (`level`, 0 = finest) and slabcast.compositor (`compositorName`, e.g. "cpu" or
/// "gl (llvmpipe ...)"), slabcast.colorEncoding (kExrColorEncoding), slabcast.clipBox (exrClipBoxText),
/// slabcast.colorMapRange ("min,max" of the transfer function, data units, 17 significant digits) and
/// slabcast.colorMapScale ("linear" or "log"). Shared by slabcast-cli render and reference and the
/// workbench's File > Export Frame. Throws RangeError when `field` is not a field of `volume`.
std::vector<std::pair<std::string, std::string>> exrFrameAttributes(const Camera& camera,
                                                                     const TransferFunction& transferFunction,
                                                                     const Volume& volume, std::size_t field,
                                                                     std::size_t level,
                                                                     const std::optional<Bounds>& clipBox,
                                                                     std::string_view compositorName,
                                                                     std::string_view version);

} // namespace slabcast
