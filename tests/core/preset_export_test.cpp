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

#include <span>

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

// Every step in `text`, each after the one before it.
void expectInOrder(const std::string& text, std::span<const char* const> steps) {
    std::size_t at = 0;
    for (const char* step : steps) {
        const std::size_t found = text.find(step, at);
        ASSERT_NE(found, std::string::npos) << "missing or out of order: " << step;
        at = found;
    }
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
    const char* steps[] = {"_DisableFirstRenderCameraReset()", "data_file = r'/data/post.vtk'", "LegacyVTKReader(FileNames=[data_file])",
                           "slabcast_field(data, field)", "Delaunay3D",
                           "bunyk_exact = True", "perspective = True", "examine_mesh(data, 5 if delaunay else 10)",
                           "pv.Threshold(", "SetRepresentationType('Volume')", "SelectMapper = mapper",
                           "ImportPresets(r'/out/x.json')", "AutomaticRescaleRangeMode = 'Never'",
                           "lut.ApplyPreset('Slabcast x 1234', False)", "pwf.ApplyPreset('Slabcast x 1234', False)",
                           "lut.UseLogScale = 0", "pwf.UseLogScale = 0", "ScalarOpacityUnitDistance = 0.25", "UseColorPaletteForBackground = 0",
                           "ReadConfiguration(r'/out/x.pvcc')", "ImageResolution=[320, 200]"};
    expectInOrder(py, steps);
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

// Issue 19, item 4: every export reproduces the clip box.
TEST(PresetExport, ClipBoxInEveryExport) {
    Session s = session();
    for (const auto& [name, text] : {std::pair{"paraview", paraViewScript(s, "n", "/p.json", "/c.pvcc", "/o.png")},
                                     std::pair{"visit", visitScript(s, "x")}})
        EXPECT_EQ(text.find("Box"), std::string::npos) << name << ": no clip box, no box";
    EXPECT_TRUE(QJsonDocument::fromJson(QByteArray::fromStdString(osprayJson(s))).object()["clipBox"].isNull());

    s.clipBox = Bounds{{-1.0, -2.0, 0.0}, {2.5, 1.5, 0.8}};
    const std::string py = paraViewScript(s, "n", "/p.json", "/c.pvcc", "/o.png");
    const char* steps[] = {"slabcast_field(data, field)", "pv.Clip(Input=data, ClipType='Box')",
                           "UseReferenceBounds = 0", "Position = [-1, -2, 0]", "Length = [3.5, 3.5, 0.8",
                           "Exact = 1", "Invert = 1", "Crinkleclip = 0", "pv.Tetrahedralize(Input=data)",
                           "examine_mesh(data", "pv.Show(data, view)"};
    expectInOrder(py, steps);
    const std::string visit = visitScript(s, "x");
    for (const char* line : {"AddOperator('Box')", "box.minx, box.maxx = -1, 2.5", "box.miny, box.maxy = -2, 1.5",
                             "box.minz, box.maxz = 0, 0.8", "SetOperatorOptions(box)"})
        EXPECT_NE(visit.find(line), std::string::npos) << line;
    EXPECT_LT(visit.find("AddOperator('Box')"), visit.find("DrawPlots()"));
    const QJsonObject box = QJsonDocument::fromJson(QByteArray::fromStdString(osprayJson(s))).object()["clipBox"].toObject();
    EXPECT_EQ(box["lower"].toArray(), (QJsonArray{-1.0, -2.0, 0.0}));
    EXPECT_EQ(box["upper"].toArray(), (QJsonArray{2.5, 1.5, 0.8}));
}

// Issue 19, item 13: the script opens every format as Slabcast reads it.
TEST(PresetExport, ParaViewSourceByContentAndName) {
    const auto dir = test::scratchDir();
    // PLOT3D has no magic word: a grid Slabcast cannot sniff is PLOT3D by its name, with the q file beside it.
    test::writeFile(dir / "finXYZ.bin", "not a grid");
    test::writeFile(dir / "finQ.bin", "q");
    ParaViewSource src = paraViewSource(dir / "finXYZ.bin");
    EXPECT_EQ(src.format, FileFormat::Plot3d);
    EXPECT_EQ(src.solution, dir / "finQ.bin");
    test::writeFile(dir / "wing.x", "grid");
    EXPECT_TRUE(paraViewSource(dir / "wing.x").solution.empty()) << "no wing.q";
    test::writeFile(dir / "wing.q", "q");
    EXPECT_EQ(paraViewSource(dir / "wing.x").solution, dir / "wing.q");

    Session s = session();
    s.dataFile = dir / "finXYZ.bin";
    s.field = "Momentum_X";
    std::string py = paraViewScript(s, "n", "/p.json", "/c.pvcc", "/o.png");
    for (const char* line : {"pv.PLOT3DReader(FileName=data_file, QFileName=[", "finQ.bin'])", "AutoDetectFormat = 1",
                             "'Scalar - Pressure', 'Scalar - Temperature', 'Scalar - Velocity magnitude', 'Vector - Velocity'",
                             "pv.MergeBlocks(Input=data)", "field = 'Momentum_X'", "pv.Calculator(Input=data, ResultArrayName=name",
                             "'\"%s\"[%d]' % (base, c)", "pv.ColorBy(display, ('POINTS', field_array))",
                             "GetColorTransferFunction(field_array)"})
        EXPECT_NE(py.find(line), std::string::npos) << line;

    // Content first: a point list named .dat, a legacy VTK file named .txt.
    test::writeFile(dir / "cloud.dat", "# points\nX [m];y;z;t\n1,5;2;3;4\n");
    EXPECT_EQ(paraViewSource(dir / "cloud.dat").format, FileFormat::PointList);
    test::writeFile(dir / "mesh.txt", "# vtk DataFile Version 3.0\nx\nASCII\nDATASET POLYDATA\nPOINTS 0 float\n");
    EXPECT_EQ(paraViewSource(dir / "mesh.txt").format, FileFormat::LegacyVtk);
    s.dataFile = dir / "cloud.dat";
    py = paraViewScript(s, "n", "/p.json", "/c.pvcc", "/o.png");
    for (const char* line : {"def slabcast_point_list(path)", "pv.CSVReader(FileName=[path])", "pv.TableToPoints(Input=table",
                             "data = slabcast_point_list(data_file)", "pv.Delaunay3D(Input=data)"})
        EXPECT_NE(py.find(line), std::string::npos) << line;
    EXPECT_EQ(paraViewSource("/nowhere/cells.vtu").format, FileFormat::VtkXml) << "missing: by its name";

    // What ParaView cannot open: the script says so and stops.
    for (const char* data : {"demo:halos?points=3000&seed=1", "/nowhere/thing.bin"}) {
        s.dataFile = data;
        const ParaViewSource none = paraViewSource(s.dataFile);
        EXPECT_FALSE(none.format) << data;
        py = paraViewScript(s, "n", "/p.json", "/c.pvcc", "/o.png");
        EXPECT_NE(py.find("raise SystemExit('slabcast: ParaView cannot open ' + data_file + ': " + none.problem),
                  std::string::npos)
            << py;
    }
}

TEST(PresetExport, ParaViewSourceOfTheRealFiles) {
    SLABCAST_REQUIRE_DATA(grid, "bluntfin/bluntfinxyz.bin");
    const ParaViewSource src = paraViewSource(grid);
    EXPECT_EQ(src.format, FileFormat::Plot3d);
    EXPECT_EQ(src.solution, grid.parent_path() / "bluntfinq.bin");
    SLABCAST_REQUIRE_DATA(points, "enzo_amr/enzo_points.csv");
    EXPECT_EQ(paraViewSource(points).format, FileFormat::PointList);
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
