// SPDX-License-Identifier: BSD-3-Clause
#include "render/compositor_settings.h"

#include "data/error.h"
#include "render/image.h"

#include <cmath>
#include <string>

namespace slabcast {

void CompositorSettings::validate() const {
    validateImageSize(width, height);
    if (threads < 0 || threads > 1024)
        throw RangeError("compositor threads " + std::to_string(threads) + " outside [0, 1024] (0 = hardware)");
    if (!std::isfinite(background.x) || !std::isfinite(background.y) || !std::isfinite(background.z))
        throw RangeError("compositor background colour is not finite");
}

} // namespace slabcast
