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
    constexpr int kMaxFrameSide = 1 << 20;
    if (frameWidth < 0 || frameWidth > kMaxFrameSide || frameHeight < 0 || frameHeight > kMaxFrameSide)
        throw RangeError("frame size " + std::to_string(frameWidth) + "x" + std::to_string(frameHeight) +
                         " outside [0, 2^20] per side");
    if (regionX < 0 || regionY < 0 || regionX + width > fullWidth() || regionY + height > fullHeight())
        throw RangeError("region " + std::to_string(width) + "x" + std::to_string(height) + " at (" +
                         std::to_string(regionX) + ", " + std::to_string(regionY) + ") outside the " +
                         std::to_string(fullWidth()) + "x" + std::to_string(fullHeight()) + " frame");
}

glm::dmat4 CompositorSettings::regionMatrix() const {
    const double W = fullWidth(), H = fullHeight(), w = width, h = height;
    glm::dmat4 m(1.0); // column-major: m[column][row]
    m[0][0] = W / w;
    m[1][1] = H / h;
    m[3][0] = (W - 2.0 * regionX) / w - 1.0;
    m[3][1] = 1.0 - (H - 2.0 * regionY) / h;
    return m;
}

} // namespace slabcast
