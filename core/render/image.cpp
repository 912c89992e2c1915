// SPDX-License-Identifier: BSD-3-Clause
#include "render/image.h"

#include "data/error.h"

#include <cassert>
#include <string>

namespace slabcast {

void validateImageSize(int width, int height) {
    const auto side = std::to_string(ImageRgba::kMaxImageSide);
    if (width < 1 || width > ImageRgba::kMaxImageSide)
        throw RangeError("image width " + std::to_string(width) + " outside [1, " + side + "]");
    if (height < 1 || height > ImageRgba::kMaxImageSide)
        throw RangeError("image height " + std::to_string(height) + " outside [1, " + side + "]");
    const std::int64_t pixels = std::int64_t{width} * height;
    if (pixels > ImageRgba::kMaxImagePixels)
        throw RangeError("image of " + std::to_string(width) + " x " + std::to_string(height) + " = " +
                         std::to_string(pixels) + " pixels outside [1, 2^28 = " +
                         std::to_string(ImageRgba::kMaxImagePixels) + "] (render larger frames in tiles)");
}

ImageRgba::ImageRgba(int width, int height, glm::vec4 fill) {
    validateImageSize(width, height);
    m_pixels.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), fill);
    m_width = width;
    m_height = height;
}

glm::vec4& ImageRgba::at(int col, int row) {
    assert(col >= 0 && col < m_width && row >= 0 && row < m_height);
    return m_pixels[static_cast<std::size_t>(row) * static_cast<std::size_t>(m_width) +
                    static_cast<std::size_t>(col)];
}

const glm::vec4& ImageRgba::at(int col, int row) const {
    assert(col >= 0 && col < m_width && row >= 0 && row < m_height);
    return m_pixels[static_cast<std::size_t>(row) * static_cast<std::size_t>(m_width) +
                    static_cast<std::size_t>(col)];
}

void ImageRgba::fill(glm::vec4 value) {
    for (glm::vec4& p : m_pixels) p = value;
}

ImageRgba ImageRgba::flattenOver(const glm::dvec3& background) const {
    ImageRgba out;
    out.m_width = m_width;
    out.m_height = m_height;
    out.m_pixels.resize(m_pixels.size());
    const glm::vec3 bg(background);
    for (std::size_t i = 0; i < m_pixels.size(); ++i) {
        const glm::vec4& c = m_pixels[i];
        out.m_pixels[i] = glm::vec4(glm::vec3(c) + (1.0f - c.w) * bg, 1.0f);
    }
    return out;
}

} // namespace slabcast
