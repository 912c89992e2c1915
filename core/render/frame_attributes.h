// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/volume.h"
#include "model/camera.h"
#include "model/transfer_function.h"

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace slabcast {

/// The camera as one line of text, for file attributes: "eye x,y,z centre x,y,z up x,y,z viewAngle A
/// projection perspective|orthographic parallelScale S", numbers with 17 significant digits (the text of
/// slabcast-cli render's slabcast.camera attribute).
std::string exrCameraText(const Camera& camera);

/// The EXR header attributes a rendered frame carries, in this order: slabcast.version (`version`),
/// slabcast.camera (exrCameraText), slabcast.transferFunction (its name), slabcast.transferFunctionHash
/// (transferFunctionHash, 16 hex digits), slabcast.data (`volume.sourcePath`), slabcast.field (the field's
/// name), slabcast.level (`level`, 0 = finest) and slabcast.compositor (`compositorName`, e.g. "cpu" or
/// "gl (llvmpipe ...)"). Shared by slabcast-cli render and the workbench's File > Export Frame.
/// Throws RangeError when `field` is not a field of `volume`.
std::vector<std::pair<std::string, std::string>> exrFrameAttributes(const Camera& camera,
                                                                     const TransferFunction& transferFunction,
                                                                     const Volume& volume, std::size_t field,
                                                                     std::size_t level,
                                                                     std::string_view compositorName,
                                                                     std::string_view version);

} // namespace slabcast
