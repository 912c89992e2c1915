// SPDX-License-Identifier: BSD-3-Clause
#include "data/error.h"
#include "model/preset_export.h"
#include "model/transfer_function_io.h"
#include "test_support.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QXmlStreamReader>

#include <gtest/gtest.h>

namespace slabcast {
namespace {

Session session() {
    Session s;
    s.dataFile = "/data/post.vtk";
    s.field = "Pressure";
    s.camera.eye = {3.6, -4.4, 2.8};
    s.camera.centre = {0.1, 0.2, 0.3};
    s.camera.up = {0, 0, 1};
    s.camera.viewAngle = 27.5;
    s.transferFunction = TransferFunction::ramp(0.35, 1.64, 0.8);
    s.transferFunction.unitDistance = 0.25;
    s.width = 320;
    s.height = 200;
    return s;
}

bool wellFormed(const std::string& xml) {
    QXmlStreamReader r(QByteArray::fromStdString(xml));
    while (!r.atEnd())
        r.readNext();
    return !r.hasError();
}

TEST(PresetExport, ParaViewCameraRoundTrips) {
    for (Projection p : {Projection::Perspective, Projection::Orthographic}) {
        Camera c = session().camera;
        c.projection = p;
        c.parallelScale = 1.75;
        const std::string xml = paraViewCameraXml(c);
        EXPECT_TRUE(wellFormed(xml));
        const Camera back = parseParaViewCamera(xml, "c.pvcc");
        EXPECT_EQ(back.eye, c.eye);
        EXPECT_EQ(back.centre, c.centre);
        EXPECT_EQ(back.up, c.up);
        EXPECT_EQ(back.viewAngle, c.viewAngle);
        EXPECT_EQ(back.parallelScale, c.parallelScale);
        EXPECT_EQ(back.projection, c.projection);
    }
    EXPECT_THROW(parseParaViewCamera("<PVCameraConfiguration><Proxy>", "bad.pvcc"), IoError);
    try {
        parseParaViewCamera("<?xml version=\"1.0\"?><PVCameraConfiguration/>", "empty.pvcc");
        FAIL();
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("CameraPosition"), std::string::npos);
    }
}

TEST(PresetExport, ParaViewScriptFollowsEveryStepInOrder) {
    const std::string py = paraViewScript(session(), "Slabcast x 1234", "/out/x.json", "/out/x.pvcc", "/out/x.png");
    const char* steps[] = {"_DisableFirstRenderCameraReset()", "data_file = r'/data/post.vtk'", "OpenDataFile(data_file)", "Delaunay3D",
                           "bunyk_exact = True", "perspective = True", "examine_mesh(data, 5 if delaunay else 10)",
                           "pv.Threshold(", "SetRepresentationType('Volume')", "SelectMapper = mapper",
                           "ImportPresets(r'/out/x.json')", "AutomaticRescaleRangeMode = 'Never'",
                           "lut.ApplyPreset('Slabcast x 1234', False)", "pwf.ApplyPreset('Slabcast x 1234', False)",
                           "lut.UseLogScale = 0", "pwf.UseLogScale = 0", "ScalarOpacityUnitDistance = 0.25", "UseColorPaletteForBackground = 0",
                           "ReadConfiguration(r'/out/x.pvcc')", "ImageResolution=[320, 200]"};
    std::size_t at = 0;
    for (const char* step : steps) {
        const std::size_t found = py.find(step, at);
        ASSERT_NE(found, std::string::npos) << "missing or out of order: " << step;
        at = found;
    }
    EXPECT_NE(py.find("Bunyk ray cast"), std::string::npos) << "the other mappers are named with their limit";
}

// Issue 17: ParaView 5.11's most faithful mapper for the view. Bunyk ray cast only where it is exact (linear
// scale, opacity points only at the range ends or colour points), the log-scale flag set by the script
// (ApplyPreset drops it), and Projected tetra's hull slivers dropped only in perspective.
TEST(PresetExport, ParaViewMapperChoiceFollowsTheTransferFunctionAndTheCamera) {
    Session s = session();
    ParaViewMapperChoice c = paraViewMapperChoice(s);
    EXPECT_TRUE(c.bunykExact) << "a linear two-point ramp";
    EXPECT_TRUE(c.perspective);

    s.transferFunction.scale = ScalarScale::Log;
    c = paraViewMapperChoice(s);
    EXPECT_FALSE(c.bunykExact) << "Bunyk ignores a log scale";
    EXPECT_NE(c.reason.find("log scale"), std::string::npos) << c.reason;
    const std::string log = paraViewScript(s, "n", "/p.json", "/c.pvcc", "/o.png");
    EXPECT_NE(log.find("bunyk_exact = False"), std::string::npos);
    EXPECT_NE(log.find("lut.UseLogScale = 1\npwf.UseLogScale = 1"), std::string::npos);

    s.transferFunction.scale = ScalarScale::Linear;
    s.transferFunction.opacities = {{0.0, 0.0}, {0.5, 0.9}, {1.0, 0.2}};
    EXPECT_FALSE(paraViewMapperChoice(s).bunykExact) << "an opacity point between the colour points";
    s.transferFunction.colors.insert(s.transferFunction.colors.begin() + 1, ColorPoint{0.5, {0.6, 0.6, 0.6}});
    EXPECT_TRUE(paraViewMapperChoice(s).bunykExact) << "every opacity point at a colour point or a range end";

    s.camera.projection = Projection::Orthographic;
    const std::string ortho = paraViewScript(s, "n", "/p.json", "/c.pvcc", "/o.png");
    EXPECT_FALSE(paraViewMapperChoice(s).perspective);
    EXPECT_NE(ortho.find("perspective = False"), std::string::npos) << "no thickness table: the slivers stay";
}

TEST(PresetExport, VisItAndOSPRay) {
    const Session s = session();
    const std::string ct = visitColorTable(s.transferFunction, "x");
    EXPECT_TRUE(wellFormed(ct));
    EXPECT_EQ(std::count(ct.begin(), ct.end(), '\n') > 5, true);
    std::size_t points = 0;
    for (std::size_t at = ct.find("ColorControlPoint\""); at != std::string::npos; at = ct.find("ColorControlPoint\"", at + 1))
        ++points;
    EXPECT_EQ(points, s.transferFunction.colors.size());
    const std::string visit = visitScript(s, "x");
    EXPECT_NE(visit.find("AddPlot('Volume', 'Pressure')"), std::string::npos);
    EXPECT_NE(visit.find("freeformOpacity = ("), std::string::npos);
    EXPECT_NE(visit.find("SetView3D(view)"), std::string::npos);

    const QJsonObject o = QJsonDocument::fromJson(QByteArray::fromStdString(osprayJson(s))).object();
    const QJsonObject tf = o["transferFunction"].toObject();
    EXPECT_EQ(tf["type"].toString().toStdString(), "piecewiseLinear");
    EXPECT_EQ(tf["color"].toArray().size(), 256);
    EXPECT_EQ(tf["opacity"].toArray().size(), 256);
    EXPECT_DOUBLE_EQ(tf["opacity"].toArray().last().toDouble(), 0.8);
    EXPECT_DOUBLE_EQ(tf["value"].toArray()[1].toDouble(), 1.64);
    EXPECT_DOUBLE_EQ(o["camera"].toObject()["fovy"].toDouble(), 27.5);
}

TEST(PresetExport, FilesAndThePresetRoundTrip) {
    const auto scratch = test::scratchDir();
    const auto dir = scratch / "out";
    const auto files = exportPresets(session(), PresetTarget::ParaView, dir, "view");
    ASSERT_EQ(files.size(), 3u);
    for (const auto& f : files)
        EXPECT_TRUE(std::filesystem::exists(f)) << f;
    const ImportedTransferFunction back = readParaViewPreset(dir / "view.json");
    EXPECT_EQ(back.tf.name.rfind("Slabcast view ", 0), 0u) << "a unique name: " << back.tf.name;
    EXPECT_NEAR(back.tf.rangeMax, 1.64, 1e-12);
    EXPECT_EQ(parseParaViewCamera(test::readFileBytes(dir / "view.pvcc"), "view.pvcc").eye, session().camera.eye);
    EXPECT_EQ(exportPresets(session(), PresetTarget::VisIt, dir, "view").size(), 2u);
    EXPECT_EQ(exportPresets(session(), PresetTarget::OSPRay, dir, "view").size(), 1u);
    EXPECT_THROW(presetTargetFromName("blender"), RangeError);
    test::writeFile(scratch / "file", "x");
    EXPECT_THROW(exportPresets(session(), PresetTarget::OSPRay, scratch / "file" / "sub", "v"), IoError);
}

} // namespace
} // namespace slabcast
