// SPDX-License-Identifier: BSD-3-Clause
// Compares another renderer's 8-bit PNG with Slabcast's picture of the same session: Slabcast's own PNG (as a
// user compares them, side by side), or a Slabcast EXR flattened over the background. Both renderers blend
// the transfer function's colours as display values without a transfer to linear light, and Slabcast's PNG
// holds its values as they are, so the values are compared as they are (no sRGB encoding). Prints the RMSE
// and maximum difference over r, g, b in 1/255 units; exits 1 when the RMSE exceeds the tolerance.
// Usage: compare_images OTHER.png SLABCAST.png|SLABCAST.exr BACKGROUND_GREY TOLERANCE_RMSE
//   (BACKGROUND_GREY: the grey an EXR is flattened over; unused for a PNG)
#include "data/error.h"
#include "io/exr_writer.h"

#include <QImage>
#include <QString>

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace {

// An image's pixels in 0..255 units, opaque.
slabcast::ImageRgba load(const char* path, double grey) {
    if (QString(path).endsWith(".exr", Qt::CaseInsensitive))
        return slabcast::readExr(path).flattenOver({grey, grey, grey}); // throws IoError
    QImage png(path);
    if (png.isNull()) throw slabcast::IoError(path, "cannot read the image");
    png = png.convertToFormat(QImage::Format_RGB888);
    slabcast::ImageRgba out(png.width(), png.height());
    for (int row = 0; row < png.height(); ++row)
        for (int col = 0; col < png.width(); ++col) {
            const QRgb q = png.pixel(col, row);
            out.at(col, row) = glm::vec4(qRed(q), qGreen(q), qBlue(q), 255.0f) / 255.0f;
        }
    return out;
}

} // namespace

int main(int argc, char** argv) {
    if (argc != 5) {
        std::fprintf(stderr, "usage: compare_images OTHER.png SLABCAST.png|SLABCAST.exr BACKGROUND TOLERANCE\n");
        return 2;
    }
    try {
        const double grey = std::atof(argv[3]);
        const slabcast::ImageRgba other = load(argv[1], grey);
        const slabcast::ImageRgba ours = load(argv[2], grey);
        if (other.width() != ours.width() || other.height() != ours.height()) {
            std::fprintf(stderr, "sizes differ: %dx%d and %dx%d\n", other.width(), other.height(), ours.width(),
                         ours.height());
            return 1;
        }
        double sum = 0.0, max = 0.0;
        for (int row = 0; row < ours.height(); ++row)
            for (int col = 0; col < ours.width(); ++col)
                for (int c = 0; c < 3; ++c) {
                    const double e = 255.0 * (double(other.at(col, row)[c]) - double(ours.at(col, row)[c]));
                    sum += e * e;
                    max = std::max(max, std::abs(e));
                }
        const double rmse = std::sqrt(sum / (3.0 * double(ours.pixelCount())));
        std::printf("RMSE %.2f / 255, max %.0f / 255 (tolerance %s)\n", rmse, max, argv[4]);
        return rmse <= std::atof(argv[4]) ? 0 : 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 2;
    }
}
