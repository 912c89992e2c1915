// SPDX-License-Identifier: BSD-3-Clause
#include "data/error.h"
#include "model/preset_export.h"
#include "model/visit_color_table.h"

#include <gtest/gtest.h>

#include <random>
#include <string>

namespace slabcast {
namespace {

std::string table(const std::string& points, const std::string& extra = {}) {
    return "<?xml version=\"1.0\"?>\n<Object name=\"ColorTable\">\n<Object name=\"ColorControlPointList\">\n" + points +
           extra + "</Object>\n</Object>\n";
}

std::string point(const std::string& colors, const std::string& position) {
    return "<Object name=\"ColorControlPoint\">\n<Field name=\"colors\" type=\"unsignedCharArray\" length=\"4\">" +
           colors + "</Field>\n<Field name=\"position\" type=\"float\">" + position + "</Field>\n</Object>\n";
}

TEST(VisItColorTable, RoundTripsTheExportedTable) {
    // Seeded colours on the 0-255 grid (what a .ct can hold) at sorted positions.
    std::mt19937 rng(2024);
    TransferFunction tf = TransferFunction::ramp(0.0, 1.0);
    tf.colors.clear();
    const int n = 7;
    for (int i = 0; i < n; ++i) {
        const auto byte = [&] { return double(rng() % 256u) / 255.0; };
        tf.colors.push_back({double(i) / double(n - 1), {byte(), byte(), byte()}});
    }
    const VisItColorTable back = parseVisItColorTable(visitColorTable(tf, "random"), "random.ct");
    ASSERT_EQ(back.colors.size(), tf.colors.size());
    for (std::size_t i = 0; i < tf.colors.size(); ++i) {
        EXPECT_NEAR(back.colors[i].t, tf.colors[i].t, 1e-6);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(back.colors[i].rgb[c], tf.colors[i].rgb[c], 1e-12);
    }
    EXPECT_TRUE(back.warnings.empty());
}

TEST(VisItColorTable, SinglePointIsAConstantTable) {
    const VisItColorTable t = parseVisItColorTable(table(point("255 0 0 255", "0.5")), "one.ct");
    ASSERT_EQ(t.colors.size(), 1u);
    EXPECT_EQ(t.colors[0].t, 0.5);
    EXPECT_EQ(t.colors[0].rgb, glm::dvec3(1.0, 0.0, 0.0));
}

TEST(VisItColorTable, UnsortedPointsAreSortedWithAWarning) {
    const VisItColorTable t =
        parseVisItColorTable(table(point("0 0 0 255", "1") + point("255 255 255 255", "0")), "unsorted.ct");
    ASSERT_EQ(t.colors.size(), 2u);
    EXPECT_EQ(t.colors[0].t, 0.0);
    EXPECT_EQ(t.colors[0].rgb, glm::dvec3(1.0));
    ASSERT_EQ(t.warnings.size(), 1u);
    EXPECT_NE(t.warnings[0].find("sorted"), std::string::npos);
}

TEST(VisItColorTable, AlphaAndDiscreteGiveWarnings) {
    const VisItColorTable t = parseVisItColorTable(
        table(point("10 20 30 128", "0") + point("40 50 60", "1"), "<Field name=\"discreteFlag\" type=\"bool\">true</Field>\n"),
        "alpha.ct");
    ASSERT_EQ(t.colors.size(), 2u);
    EXPECT_EQ(t.warnings.size(), 2u);
}

TEST(VisItColorTable, ErrorsNameTheFileAndLine) {
    const auto message = [](const std::string& xml) {
        try {
            parseVisItColorTable(xml, "bad.ct");
        } catch (const IoError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    // Component out of range on line 5 (the colors field of the first point).
    const std::string range = message(table(point("0 300 0 255", "0")));
    EXPECT_NE(range.find("bad.ct"), std::string::npos) << range;
    EXPECT_NE(range.find("line 5"), std::string::npos) << range;
    EXPECT_NE(range.find("300"), std::string::npos) << range;
    EXPECT_NE(message(table(point("0 0 0 255", "1.5"))).find("position"), std::string::npos);
    EXPECT_NE(message(table(point("0 0 255", "abc"))).find("position"), std::string::npos);
    EXPECT_NE(message(table(point("0 0", "0"))).find("colors"), std::string::npos);
    EXPECT_NE(message(table("")).find("no ColorControlPoint"), std::string::npos); // empty list
    EXPECT_NE(message("<Object name=\"ColorTable\"><Object").find("malformed"), std::string::npos); // truncated
    EXPECT_NE(message("<Object name=\"Other\"/>").find("not a VisIt colour table"), std::string::npos);
    EXPECT_NE(message(table("<Object name=\"ColorControlPoint\"></Object>")).find("without colors"), std::string::npos);
}

TEST(VisItColorTable, MissingFileIsAnIoErrorNamingIt) {
    try {
        readVisItColorTable("/nonexistent/table.ct");
        FAIL() << "no error";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent/table.ct"), std::string::npos);
    }
}

} // namespace
} // namespace slabcast
