// SPDX-License-Identifier: BSD-3-Clause
#include "data/error.h"
#include "model/transfer_function_io.h"

#include <gtest/gtest.h>

#include <string>

namespace slabcast {
namespace {

std::string errorOf(std::string_view json, const std::string& name = {}) {
    try {
        parseParaViewPreset(json, "preset.json", name);
    } catch (const IoError& e) {
        return e.what();
    }
    return {};
}

TEST(ParaViewPreset, ReadsColoursOpacitiesAndRange) {
    const char* json = R"([{"Name": "density", "ColorSpace": "RGB", "Discretize": 0,
        "RGBPoints": [10, 0, 0, 1,  20, 1, 1, 1,  30, 1, 0, 0],
        "Points": [10, 0, 0.5, 0,  25, 0.8, 0.5, 0,  30, 0.2, 0.5, 0]}])";
    const ImportedTransferFunction in = parseParaViewPreset(json, "preset.json");
    EXPECT_TRUE(in.warnings.empty());
    EXPECT_EQ(in.tf.name, "density");
    EXPECT_DOUBLE_EQ(in.tf.rangeMin, 10.0);
    EXPECT_DOUBLE_EQ(in.tf.rangeMax, 30.0);
    ASSERT_EQ(in.tf.colors.size(), 3u);
    EXPECT_DOUBLE_EQ(in.tf.colors[1].t, 0.5);
    EXPECT_DOUBLE_EQ(in.tf.colors[2].rgb.x, 1.0);
    ASSERT_EQ(in.tf.opacities.size(), 3u);
    EXPECT_DOUBLE_EQ(in.tf.opacities[1].t, 0.75);
    EXPECT_DOUBLE_EQ(in.tf.opacities[1].opacity, 0.8);
}

TEST(ParaViewPreset, RoundTripsThroughTheExport) {
    TransferFunction tf;
    tf.colors = {{0.0, {0.1, 0.2, 0.3}}, {0.4, {0.9, 0.5, 0.1}}, {1.0, {1, 1, 1}}};
    tf.opacities = {{0.0, 0.0}, {0.3, 0.0}, {0.3, 0.7}, {1.0, 0.1}};
    tf.rangeMin = 1e-28;
    tf.rangeMax = 2e-21;
    tf.scale = ScalarScale::Log;
    const std::string json = paraViewPresetJson(tf, "enzo density");
    EXPECT_NE(json.find("\"Discretize\": 0"), std::string::npos);
    EXPECT_NE(json.find("\"AutomaticRescaleRangeMode\": \"Never\""), std::string::npos);
    const ImportedTransferFunction back = parseParaViewPreset(json, "export.json");
    EXPECT_TRUE(back.warnings.empty());
    EXPECT_EQ(back.tf.scale, ScalarScale::Log);
    EXPECT_NEAR(back.tf.rangeMin / tf.rangeMin, 1.0, 1e-12);
    EXPECT_NEAR(back.tf.rangeMax / tf.rangeMax, 1.0, 1e-12);
    ASSERT_EQ(back.tf.colors.size(), tf.colors.size());
    for (std::size_t i = 0; i < tf.colors.size(); ++i) {
        EXPECT_NEAR(back.tf.colors[i].t, tf.colors[i].t, 1e-9);
        EXPECT_DOUBLE_EQ(back.tf.colors[i].rgb.y, tf.colors[i].rgb.y);
    }
    ASSERT_EQ(back.tf.opacities.size(), tf.opacities.size());
    for (std::size_t i = 0; i < tf.opacities.size(); ++i) {
        EXPECT_NEAR(back.tf.opacities[i].t, tf.opacities[i].t, 1e-9);
        EXPECT_DOUBLE_EQ(back.tf.opacities[i].opacity, tf.opacities[i].opacity);
    }
    EXPECT_EQ(transferFunctionHash(tf), transferFunctionHash(tf));
    TransferFunction edited = tf;
    edited.opacities[2].opacity = 0.71;
    EXPECT_NE(transferFunctionHash(tf), transferFunctionHash(edited));
    edited = tf;
    edited.unitDistance = 2.0;
    EXPECT_NE(transferFunctionHash(tf), transferFunctionHash(edited));
    EXPECT_EQ(transferFunctionHash(tf).size(), 16u);
}

TEST(ParaViewPreset, PicksByNameAndDefaultsTheOpacity) {
    const char* json = R"([{"Name": "a", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]},
                           {"Name": "b", "RGBPoints": [0, 1, 0, 0, 2, 0, 1, 0], "ColorSpace": "Diverging",
                            "Points": [0, 0, 0.3, 0, 2, 1, 0.5, 0]}])";
    const ImportedTransferFunction a = parseParaViewPreset(json, "p.json");
    EXPECT_EQ(a.tf.name, "a");
    ASSERT_EQ(a.tf.opacities.size(), 2u); // ParaView's default ramp
    EXPECT_DOUBLE_EQ(a.tf.opacities[1].opacity, 1.0);
    const ImportedTransferFunction b = parseParaViewPreset(json, "p.json", "b");
    EXPECT_DOUBLE_EQ(b.tf.rangeMax, 2.0);
    EXPECT_EQ(b.warnings.size(), 2u); // the midpoint, the colour space
}

TEST(ParaViewPreset, BadInputNamesTheProblem) {
    EXPECT_NE(errorOf("[{\"Name\": ").find("preset.json"), std::string::npos);
    EXPECT_NE(errorOf("[{\"Name\": ").find("at byte"), std::string::npos);
    EXPECT_NE(errorOf("[{\"Name\": \"x\"}]").find("RGBPoints"), std::string::npos);
    EXPECT_NE(errorOf(R"([{"RGBPoints": [0, 0, 0]}])").find("groups of 4"), std::string::npos);
    EXPECT_NE(errorOf(R"([{"RGBPoints": [0, 0, 2, 0]}])").find("[0, 1]"), std::string::npos);
    EXPECT_NE(errorOf(R"([{"RGBPoints": [0, 0, 0, 0], "Points": [0, 1.5, 0.5, 0]}])").find("opacity"),
              std::string::npos);
    EXPECT_NE(errorOf(R"([{"RGBPoints": [1, 0, 0, 0, 0, 1, 1, 1]}])").find("must not decrease"),
              std::string::npos);
    EXPECT_NE(errorOf(R"([{"RGBPoints": [0, 0, "red", 0]}])").find("expected a number"), std::string::npos);
    EXPECT_NE(errorOf(R"([{"RGBPoints": [0, 0, 0, 0]}])", "missing").find("no preset named"), std::string::npos);
    EXPECT_NE(errorOf(R"([{"RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1], "UseLogScale": true}])").find("positive"),
              std::string::npos);
    EXPECT_THROW(readParaViewPreset("/nonexistent/preset.json"), IoError);
}

} // namespace
} // namespace slabcast
