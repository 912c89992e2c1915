// SPDX-License-Identifier: BSD-3-Clause
#include "reference/accuracy_plot.h"

#include "data/error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

using namespace slabcast;

namespace {

std::size_t count(const std::string& text, const std::string& what) {
    std::size_t n = 0;
    for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size()))
        ++n;
    return n;
}

} // namespace

TEST(ParetoFront, KnownPoints) {
    // (time, error): the front is the staircase 1 ms/0.5, 2 ms/0.3, 8 ms/0.1.
    const std::vector<AccuracyPoint> points = {
        {0.002, 0.3, "a", ""}, {0.001, 0.5, "a", ""}, {0.004, 0.4, "b", ""},
        {0.008, 0.1, "b", ""}, {0.016, 0.1, "c", ""}, {0.003, 0.3, "c", ""},
    };
    const std::vector<std::size_t> front = paretoFront(points);
    ASSERT_EQ(front.size(), 3u);
    EXPECT_EQ(front[0], 1u);
    EXPECT_EQ(front[1], 0u);
    EXPECT_EQ(front[2], 3u);
}

TEST(ParetoFront, EmptyAndNonFinite) {
    EXPECT_TRUE(paretoFront({}).empty());
    const std::vector<AccuracyPoint> points = {
        {0.0, 0.01, "a", ""}, {NAN, 0.01, "a", ""}, {0.01, NAN, "a", ""}, {0.02, 0.2, "a", ""}, {-1.0, 0.0, "a", ""}};
    const std::vector<std::size_t> front = paretoFront(points);
    ASSERT_EQ(front.size(), 1u);
    EXPECT_EQ(front[0], 3u);
}

TEST(ParetoFront, RandomPointsAreNotDominated) {
    std::mt19937 rng(20261213);
    std::vector<AccuracyPoint> points;
    for (int i = 0; i < 200; ++i) {
        const double t = 1e-4 * (1.0 + double(rng() % 100000));
        const double e = 1e-3 * double(rng() % 1000);
        points.push_back({t, e, "s", ""});
    }
    const std::vector<std::size_t> front = paretoFront(points);
    ASSERT_FALSE(front.empty());
    for (std::size_t f : front)
        for (const AccuracyPoint& p : points)
            EXPECT_FALSE(p.seconds <= points[f].seconds && p.error < points[f].error);
    for (std::size_t i = 1; i < front.size(); ++i) {
        EXPECT_GT(points[front[i]].seconds, points[front[i - 1]].seconds);
        EXPECT_LT(points[front[i]].error, points[front[i - 1]].error);
    }
}

TEST(ParetoPlotSvg, WellFormedWithOneMarkerPerPlottablePoint) {
    const std::vector<AccuracyPoint> points = {
        {0.002, 0.3, "hull", "a<b"}, {0.001, 0.5, "nearest", ""}, {0.004, 0.4, "transparent", "x&y"},
        {0.008, 0.1, "hull", ""},    {NAN, 0.1, "hull", ""},
    };
    PlotOptions options;
    options.title = "RMSE <&> time";
    const std::string svg = paretoPlotSvg(points, options);
    EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
    EXPECT_NE(svg.find("<svg xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
    EXPECT_NE(svg.find("</svg>"), std::string::npos);
    EXPECT_EQ(count(svg, "class=\"marker\""), 4u);
    EXPECT_EQ(count(svg, "class=\"legend-marker\""), 3u);
    EXPECT_EQ(count(svg, "class=\"front\""), 1u);
    EXPECT_NE(svg.find("RMSE &lt;&amp;&gt; time"), std::string::npos);
    EXPECT_EQ(svg.find("a<b"), std::string::npos);
    EXPECT_NE(svg.find(options.xLabel), std::string::npos);
    EXPECT_NE(svg.find(options.yLabel), std::string::npos);
    EXPECT_NE(svg.find("Pareto front"), std::string::npos);
    // Balanced elements: every opened tag is closed or self-closing.
    std::size_t open = 0, close = 0, selfClose = 0;
    for (std::size_t i = 0; i + 1 < svg.size(); ++i) {
        if (svg[i] == '<' && svg[i + 1] != '/' && svg[i + 1] != '?') ++open;
        if (svg[i] == '<' && svg[i + 1] == '/') ++close;
        if (svg[i] == '/' && svg[i + 1] == '>') ++selfClose;
    }
    EXPECT_EQ(open, close + selfClose);
}

TEST(ParetoPlotSvg, EmptyInputAndBadSize) {
    const std::string svg = paretoPlotSvg({});
    EXPECT_EQ(count(svg, "class=\"marker\""), 0u);
    EXPECT_EQ(count(svg, "class=\"front\""), 0u);
    EXPECT_NE(svg.find("</svg>"), std::string::npos);
    PlotOptions bad;
    bad.width = 100;
    EXPECT_THROW(paretoPlotSvg({}, bad), RangeError);
}
