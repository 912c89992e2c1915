// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace slabcast {

/// A picture of premultiplied RGBA floats (the transfer function's colour values blended as they are, not
/// linear light: see README "Colour"), row 0 at the top, pixels row by row (pixel (col, row) at
/// index row * width + col). A default-constructed image is empty (0 x 0); a constructed one has 1 to
/// kMaxImageSide pixels per side and at most kMaxImagePixels pixels (4 GiB of RGBA floats): larger frames are
/// rendered and written in tiles.
class ImageRgba {
  public:
    static constexpr int kMaxImageSide = 65536;
    static constexpr std::int64_t kMaxImagePixels = std::int64_t{1} << 28;

    ImageRgba() = default;
    /// A width x height image filled with `fill`. Throws RangeError when a side is outside [1, 65536] or
    /// width * height exceeds 2^28 pixels.
    ImageRgba(int width, int height, glm::vec4 fill = glm::vec4(0.0f));

    int width() const { return m_width; }
    int height() const { return m_height; }
    bool empty() const { return m_pixels.empty(); }
    std::size_t pixelCount() const { return m_pixels.size(); }

    /// Pixel (col, row), row 0 at the top; no bounds check beyond an assert.
    glm::vec4& at(int col, int row);
    const glm::vec4& at(int col, int row) const;

    std::vector<glm::vec4>& pixels() { return m_pixels; }
    const std::vector<glm::vec4>& pixels() const { return m_pixels; }

    /// Sets every pixel to `value`.
    void fill(glm::vec4 value);

    /// This image composited over an opaque `background` (rgb): C + (1 - a) background, alpha 1.
    ImageRgba flattenOver(const glm::dvec3& background) const;

  private:
    int m_width = 0;
    int m_height = 0;
    std::vector<glm::vec4> m_pixels;
};

/// Throws RangeError, with the range in the message, when width x height is not a valid ImageRgba size.
void validateImageSize(int width, int height);

} // namespace slabcast
