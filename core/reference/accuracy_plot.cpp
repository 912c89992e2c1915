// SPDX-License-Identifier: BSD-3-Clause
#include "reference/accuracy_plot.h"

#include "data/error.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace slabcast {

namespace {

bool plottable(const AccuracyPoint& p) {
    return std::isfinite(p.seconds) && p.seconds > 0.0 && std::isfinite(p.error);
}

std::string escapeXml(const std::string& text) {
    std::string out;
    out.reserve(text.size());
    for (char c : text) {
        switch (c) {
        case '&': out += "&amp;"; break;
        case '<': out += "&lt;"; break;
        case '>': out += "&gt;"; break;
        case '"': out += "&quot;"; break;
        case '\'': out += "&apos;"; break;
        default:
            // Control characters are not allowed in XML 1.0 text.
            if (static_cast<unsigned char>(c) >= 0x20 || c == '\t' || c == '\n') out += c;
        }
    }
    return out;
}

constexpr const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};
constexpr int kShapes = 5;

// One marker of shape `shape` centred at (x, y), radius r.
std::string marker(int shape, double x, double y, double r, const char* colour, const std::string& cls,
                   const std::string& title) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(2);
    const std::string attrs = " class=\"" + cls + "\" fill=\"none\" stroke=\"" + colour + "\" stroke-width=\"1.5\"";
    const std::string inner = title.empty() ? "" : "<title>" + escapeXml(title) + "</title>";
    switch (shape % kShapes) {
    case 0:
        s << "<circle cx=\"" << x << "\" cy=\"" << y << "\" r=\"" << r << "\"" << attrs;
        break;
    case 1:
        s << "<rect x=\"" << x - r << "\" y=\"" << y - r << "\" width=\"" << 2 * r << "\" height=\"" << 2 * r
          << "\"" << attrs;
        break;
    case 2:
        s << "<polygon points=\"" << x << "," << y - r << " " << x + r << "," << y + r << " " << x - r << ","
          << y + r << "\"" << attrs;
        break;
    case 3:
        s << "<polygon points=\"" << x << "," << y - r << " " << x + r << "," << y << " " << x << "," << y + r
          << " " << x - r << "," << y << "\"" << attrs;
        break;
    default:
        s << "<path d=\"M" << x - r << "," << y - r << "L" << x + r << "," << y + r << "M" << x - r << ","
          << y + r << "L" << x + r << "," << y - r << "\"" << attrs;
        break;
    }
    if (inner.empty()) {
        s << "/>";
    } else {
        s << ">" << inner << "</" << (shape % kShapes == 0 ? "circle" : shape % kShapes == 1 ? "rect"
                                      : shape % kShapes == 4 ? "path" : "polygon") << ">";
    }
    return s.str();
}

std::string tickLabelMs(double seconds) {
    std::ostringstream s;
    const double msValue = seconds * 1e3;
    if (msValue >= 1.0) s << std::fixed << std::setprecision(0) << msValue;
    else s << std::setprecision(3) << msValue;
    return s.str();
}

} // namespace

std::vector<std::size_t> paretoFront(const std::vector<AccuracyPoint>& points) {
    std::vector<std::size_t> order;
    for (std::size_t i = 0; i < points.size(); ++i)
        if (plottable(points[i])) order.push_back(i);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        if (points[a].seconds != points[b].seconds) return points[a].seconds < points[b].seconds;
        return points[a].error < points[b].error;
    });
    std::vector<std::size_t> front;
    double best = INFINITY;
    for (std::size_t i : order) {
        if (points[i].error < best) {
            front.push_back(i);
            best = points[i].error;
        }
    }
    return front;
}

std::string paretoPlotSvg(const std::vector<AccuracyPoint>& points, const PlotOptions& options) {
    if (options.width < 200 || options.width > 10000 || options.height < 200 || options.height > 10000)
        throw RangeError("plot size " + std::to_string(options.width) + "x" + std::to_string(options.height) +
                         " outside [200, 10000] per side");
    const double w = options.width, h = options.height;
    const double left = 80, right = 180, top = 40, bottom = 60;
    const double plotW = w - left - right, plotH = h - top - bottom;

    // Data ranges: log10 of the time over whole decades, the error from 0.
    double tMin = INFINITY, tMax = -INFINITY, eMax = 0.0;
    std::vector<std::string> series;
    for (const AccuracyPoint& p : points) {
        if (std::find(series.begin(), series.end(), p.series) == series.end()) series.push_back(p.series);
        if (!plottable(p)) continue;
        tMin = std::min(tMin, p.seconds);
        tMax = std::max(tMax, p.seconds);
        eMax = std::max(eMax, p.error);
    }
    if (!(tMin <= tMax)) tMin = tMax = 1e-3;
    double d0 = std::floor(std::log10(tMin)), d1 = std::ceil(std::log10(tMax));
    if (d1 <= d0) d1 = d0 + 1;
    if (!(eMax > 0.0)) eMax = 1.0;
    // A round upper bound for the error axis: 1, 2 or 5 times a power of ten.
    const double magnitude = std::pow(10.0, std::floor(std::log10(eMax)));
    double eTop = magnitude;
    for (double f : {1.0, 2.0, 5.0, 10.0}) {
        eTop = f * magnitude;
        if (eTop >= eMax) break;
    }
    auto px = [&](double seconds) { return left + (std::log10(seconds) - d0) / (d1 - d0) * plotW; };
    auto py = [&](double error) { return top + plotH - error / eTop * plotH; };

    std::ostringstream s;
    s << std::fixed << std::setprecision(2);
    s << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" << options.width << "\" height=\""
      << options.height << "\" viewBox=\"0 0 " << options.width << " " << options.height << "\">\n"
      << "<rect x=\"0\" y=\"0\" width=\"" << w << "\" height=\"" << h << "\" fill=\"white\"/>\n"
      << "<text x=\"" << left + plotW / 2 << "\" y=\"24\" text-anchor=\"middle\" font-family=\"sans-serif\" "
      << "font-size=\"16\">" << escapeXml(options.title) << "</text>\n";
    // Axes, ticks and grid.
    s << "<g font-family=\"sans-serif\" font-size=\"11\" stroke-linecap=\"square\">\n";
    s << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << plotW << "\" height=\"" << plotH
      << "\" fill=\"none\" stroke=\"black\"/>\n";
    for (double d = d0; d <= d1 + 0.5; d += 1.0) {
        const double x = px(std::pow(10.0, d));
        s << "<line x1=\"" << x << "\" y1=\"" << top << "\" x2=\"" << x << "\" y2=\"" << top + plotH
          << "\" stroke=\"#dddddd\"/>\n"
          << "<text x=\"" << x << "\" y=\"" << top + plotH + 16 << "\" text-anchor=\"middle\">"
          << tickLabelMs(std::pow(10.0, d)) << "</text>\n";
        if (d < d1)
            for (int k = 2; k < 10; ++k) {
                const double xm = px(k * std::pow(10.0, d));
                s << "<line x1=\"" << xm << "\" y1=\"" << top + plotH << "\" x2=\"" << xm << "\" y2=\""
                  << top + plotH - 4 << "\" stroke=\"black\"/>\n";
            }
    }
    for (int k = 0; k <= 5; ++k) {
        const double e = eTop * k / 5.0;
        const double y = py(e);
        std::ostringstream label;
        label << std::setprecision(3) << e;
        s << "<line x1=\"" << left << "\" y1=\"" << y << "\" x2=\"" << left + plotW << "\" y2=\"" << y
          << "\" stroke=\"#dddddd\"/>\n"
          << "<text x=\"" << left - 6 << "\" y=\"" << y + 4 << "\" text-anchor=\"end\">" << label.str()
          << "</text>\n";
    }
    s << "<text x=\"" << left + plotW / 2 << "\" y=\"" << h - 18 << "\" text-anchor=\"middle\" font-size=\"13\">"
      << escapeXml(options.xLabel) << "</text>\n"
      << "<text x=\"20\" y=\"" << top + plotH / 2 << "\" text-anchor=\"middle\" font-size=\"13\" transform=\"rotate(-90 20 "
      << top + plotH / 2 << ")\">" << escapeXml(options.yLabel) << "</text>\n";
    s << "</g>\n";

    // The Pareto front, under the markers.
    const std::vector<std::size_t> front = paretoFront(points);
    if (!front.empty()) {
        s << "<polyline class=\"front\" fill=\"none\" stroke=\"black\" stroke-width=\"1.2\" points=\"";
        for (std::size_t i = 0; i < front.size(); ++i) {
            // A staircase: the best error so far holds until the next faster-and-better point.
            const AccuracyPoint& p = points[front[i]];
            if (i > 0) s << " " << px(p.seconds) << "," << py(points[front[i - 1]].error);
            s << (i > 0 ? " " : "") << px(p.seconds) << "," << py(p.error);
        }
        s << " " << left + plotW << "," << py(points[front.back()].error) << "\"/>\n";
    }

    // Markers.
    s << "<g>\n";
    for (const AccuracyPoint& p : points) {
        if (!plottable(p)) continue;
        const int k = int(std::find(series.begin(), series.end(), p.series) - series.begin());
        s << marker(k, px(p.seconds), py(p.error), 4.0, kColours[k % 6], "marker", p.label) << "\n";
    }
    s << "</g>\n";

    // Legend.
    s << "<g font-family=\"sans-serif\" font-size=\"12\">\n";
    double y = top + 12;
    for (std::size_t k = 0; k < series.size(); ++k, y += 20) {
        s << marker(int(k), left + plotW + 20, y, 5.0, kColours[k % 6], "legend-marker", "") << "\n"
          << "<text x=\"" << left + plotW + 32 << "\" y=\"" << y + 4 << "\">" << escapeXml(series[k])
          << "</text>\n";
    }
    s << "<line x1=\"" << left + plotW + 12 << "\" y1=\"" << y << "\" x2=\"" << left + plotW + 28 << "\" y2=\"" << y
      << "\" stroke=\"black\" stroke-width=\"1.2\"/>\n"
      << "<text x=\"" << left + plotW + 32 << "\" y=\"" << y + 4 << "\">Pareto front</text>\n";
    s << "</g>\n</svg>\n";
    return s.str();
}

} // namespace slabcast
