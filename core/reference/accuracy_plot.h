// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace slabcast {

/// One measured run: its time per frame, its error against the reference and the series it belongs to
/// (e.g. its boundary mode), for the error-against-time plot of bench-accuracy.
struct AccuracyPoint {
    double seconds = 0.0; ///< time per frame, seconds (> 0 to be plotted on the log axis)
    double error = 0.0;   ///< error against the reference (RMSE), >= 0
    std::string series;   ///< one marker style per distinct series, in order of first appearance
    std::string label;    ///< free text, kept in the marker's <title> (a tooltip)
};

/// How paretoPlotSvg() draws.
struct PlotOptions {
    std::string title = "Error against time per frame";
    std::string xLabel = "time per frame (ms, log scale)";
    std::string yLabel = "RMSE against the reference";
    int width = 800;  ///< SVG size in pixels, [200, 10000]
    int height = 560; ///< [200, 10000]
};

/// Indices of the Pareto front of `points` (minimum error for a given time): the points with a finite
/// seconds > 0 and a finite error whose error is strictly below that of every point at least as fast,
/// ordered by increasing time (ties in time: the lower error). Points that are not finite are never on it.
/// Empty input: an empty front.
std::vector<std::size_t> paretoFront(const std::vector<AccuracyPoint>& points);

/// A self-contained SVG 1.1 document: error (linear y from 0) against time (log x, decades labelled in
/// ms), one marker per plottable point (finite seconds > 0 and finite error; each an element with
/// class="marker"), a marker style per series (circle, square, triangle, diamond, cross, repeating), the
/// Pareto front as a polyline (class="front"), axis labels and a legend (one class="legend-marker" per
/// series). Text is XML-escaped. Throws RangeError for a width or height outside [200, 10000].
std::string paretoPlotSvg(const std::vector<AccuracyPoint>& points, const PlotOptions& options = {});

} // namespace slabcast
