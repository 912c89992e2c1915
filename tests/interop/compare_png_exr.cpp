// SPDX-License-Identifier: BSD-3-Clause
// Compares another renderer's 8-bit PNG with a Slabcast EXR flattened over the same background. ParaView
// blends display values without a transfer to linear light, so the EXR's values are compared as they are
// (no sRGB encoding). Prints the RMSE and maximum difference in 1/255 units; exits 1 when the RMSE exceeds
// the tolerance.
// Usage: compare_png_exr OTHER.png SLABCAST.exr BACKGROUND_GREY TOLERANCE_RMSE
#include "io/exr_writer.h"

#include <QImage>

#include <cmath>
#include <cstdio>
#include <cstdlib>

int main(int argc, char** argv) {
    if (argc != 5) {
        std::fprintf(stderr, "usage: compare_png_exr OTHER.png SLABCAST.exr BACKGROUND TOLERANCE\n");
        return 2;
    }
    QImage other(argv[1]);
    if (other.isNull()) {
        std::fprintf(stderr, "cannot read %s\n", argv[1]);
        return 2;
    }
    other = other.convertToFormat(QImage::Format_RGB888);
    const double grey = std::atof(argv[3]);
    const slabcast::ImageRgba ours = slabcast::readExr(argv[2]).flattenOver({grey, grey, grey});
    if (other.width() != ours.width() || other.height() != ours.height()) {
        std::fprintf(stderr, "sizes differ: %dx%d and %dx%d\n", other.width(), other.height(), ours.width(),
                     ours.height());
        return 1;
    }
    double sum = 0.0, max = 0.0;
    for (int row = 0; row < ours.height(); ++row)
        for (int col = 0; col < ours.width(); ++col) {
            const QRgb q = other.pixel(col, row);
            const glm::vec4 p = ours.at(col, row);
            const double d[3] = {qRed(q) - 255.0 * p.x, qGreen(q) - 255.0 * p.y, qBlue(q) - 255.0 * p.z};
            for (double e : d) {
                sum += e * e;
                max = std::max(max, std::abs(e));
            }
        }
    const double rmse = std::sqrt(sum / (3.0 * double(ours.pixelCount())));
    std::printf("RMSE %.2f / 255, max %.0f / 255 (tolerance %s)\n", rmse, max, argv[4]);
    return rmse <= std::atof(argv[4]) ? 0 : 1;
}
