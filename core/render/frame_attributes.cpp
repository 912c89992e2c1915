// SPDX-License-Identifier: BSD-3-Clause
#include "render/frame_attributes.h"

#include "data/error.h"
#include "model/transfer_function_io.h"

#include <sstream>

namespace slabcast {

std::string exrCameraText(const Camera& c) {
    std::ostringstream s;
    s.precision(17);
    s << "eye " << c.eye.x << "," << c.eye.y << "," << c.eye.z << " centre " << c.centre.x << "," << c.centre.y
      << "," << c.centre.z << " up " << c.up.x << "," << c.up.y << "," << c.up.z << " viewAngle " << c.viewAngle
      << " projection " << (c.projection == Projection::Perspective ? "perspective" : "orthographic")
      << " parallelScale " << c.parallelScale;
    return s.str();
}

std::string exrClipBoxText(const std::optional<Bounds>& box) {
    if (!box) return "none";
    std::ostringstream s;
    s.precision(17);
    s << "min " << box->min.x << "," << box->min.y << "," << box->min.z << " max " << box->max.x << ","
      << box->max.y << "," << box->max.z;
    return s.str();
}

std::vector<std::pair<std::string, std::string>> exrFrameAttributes(const Camera& camera,
                                                                     const TransferFunction& transferFunction,
                                                                     const Volume& volume, std::size_t field,
                                                                     std::size_t level,
                                                                     const std::optional<Bounds>& clipBox,
                                                                     std::string_view compositorName,
                                                                     std::string_view version) {
    if (field >= volume.fields.size())
        throw RangeError("field index " + std::to_string(field) + " outside [0, " +
                         std::to_string(volume.fields.size()) + ")");
    std::ostringstream range;
    range.precision(17);
    range << transferFunction.rangeMin << "," << transferFunction.rangeMax;
    return {{"slabcast.version", std::string(version)},
            {"slabcast.camera", exrCameraText(camera)},
            {"slabcast.transferFunction", transferFunction.name},
            {"slabcast.transferFunctionHash", transferFunctionHash(transferFunction)},
            {"slabcast.data", volume.sourcePath},
            {"slabcast.field", volume.fields[field].name},
            {"slabcast.level", std::to_string(level)},
            {"slabcast.compositor", std::string(compositorName)},
            {"slabcast.colorEncoding", kExrColorEncoding},
            {"slabcast.clipBox", exrClipBoxText(clipBox)},
            {"slabcast.colorMapRange", range.str()},
            {"slabcast.colorMapScale", transferFunction.scale == ScalarScale::Log ? "log" : "linear"}};
}

} // namespace slabcast
