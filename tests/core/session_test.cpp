// SPDX-License-Identifier: BSD-3-Clause
#include "data/error.h"
#include "demo/demo_scenes.h"
#include "model/session.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <array>
#include <vector>

namespace slabcast {
namespace {

using test::scratchDir;

Session sample(const std::filesystem::path& data) {
    DemoOptions d;
    d.points = 2000;
    const Volume v = generateDemoScene(d);
    Session s = defaultSession(v, 1);
    s.dataFile = data;
    s.level = {false, 2, 50.0, 1};
    s.clipBox = Bounds{{0.1, 0.2, 0.3}, {0.7, 0.8, 0.9}};
    s.boundary = BoundaryMode::Transparent;
    s.classification = Classification::PerVertex;
    s.occupancy = false;
    s.surface = {SurfaceChoice::Kind::Concave, 0.5};
    s.background = {0.2, 0.3, 0.4};
    s.width = 640;
    s.height = 480;
    s.camera.projection = Projection::Orthographic;
    s.camera.parallelScale = 0.37;
    s.transferFunction.opacities = {{0.0, 0.0}, {0.4, 0.0}, {0.4, 0.8}, {1.0, 0.3}};
    return s;
}

void expectEqual(const Session& a, const Session& b) {
    EXPECT_EQ(a.dataFile, b.dataFile);
    EXPECT_EQ(a.field, b.field);
    EXPECT_EQ(a.level.automatic, b.level.automatic);
    EXPECT_EQ(a.level.fixed, b.level.fixed);
    EXPECT_EQ(a.level.budgetMs, b.level.budgetMs);
    EXPECT_EQ(a.camera.eye, b.camera.eye);
    EXPECT_EQ(a.camera.centre, b.camera.centre);
    EXPECT_EQ(a.camera.up, b.camera.up);
    EXPECT_EQ(a.camera.viewAngle, b.camera.viewAngle);
    EXPECT_EQ(a.camera.projection, b.camera.projection);
    EXPECT_EQ(a.camera.parallelScale, b.camera.parallelScale);
    EXPECT_EQ(a.transferFunction.rangeMin, b.transferFunction.rangeMin);
    EXPECT_EQ(a.transferFunction.rangeMax, b.transferFunction.rangeMax);
    EXPECT_EQ(a.transferFunction.scale, b.transferFunction.scale);
    EXPECT_EQ(a.transferFunction.unitDistance, b.transferFunction.unitDistance);
    ASSERT_EQ(a.transferFunction.opacities.size(), b.transferFunction.opacities.size());
    for (std::size_t i = 0; i < a.transferFunction.opacities.size(); ++i) {
        EXPECT_EQ(a.transferFunction.opacities[i].t, b.transferFunction.opacities[i].t);
        EXPECT_EQ(a.transferFunction.opacities[i].opacity, b.transferFunction.opacities[i].opacity);
    }
    ASSERT_EQ(a.transferFunction.colors.size(), b.transferFunction.colors.size());
    EXPECT_EQ(a.transferFunction.colors[1].rgb, b.transferFunction.colors[1].rgb);
    ASSERT_EQ(a.clipBox.has_value(), b.clipBox.has_value());
    if (a.clipBox) {
        EXPECT_EQ(a.clipBox->max, b.clipBox->max);
    }
    EXPECT_EQ(a.slicing.targetSlabCount, b.slicing.targetSlabCount);
    EXPECT_EQ(a.boundary, b.boundary);
    EXPECT_EQ(a.classification, b.classification);
    EXPECT_EQ(a.occupancy, b.occupancy);
    EXPECT_EQ(a.surface, b.surface);
    EXPECT_EQ(a.background, b.background);
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
}

TEST(Session, RoundTripsEveryMemberAndStoresTheDataRelative) {
    const auto dir = scratchDir();
    std::filesystem::create_directories(dir / "data");
    const Session s = sample(dir / "data" / "halos.vtu");
    const auto path = dir / "view.slabcast";
    saveSession(path, s);
    const std::string text = test::readFileBytes(path);
    EXPECT_NE(text.find("\"file\": \"data/halos.vtu\""), std::string::npos) << text;
    EXPECT_NE(text.find("\"version\": 1"), std::string::npos);
    const LoadedSession back = loadSession(path);
    EXPECT_TRUE(back.warnings.empty());
    expectEqual(s, back.session);
    // Moving the folder keeps the pair working: the path is relative.
    const auto moved = dir / "moved";
    std::filesystem::create_directories(moved / "data");
    std::filesystem::copy_file(path, moved / "view.slabcast");
    EXPECT_EQ(loadSession(moved / "view.slabcast").session.dataFile, moved / "data" / "halos.vtu");
    // Data elsewhere is stored absolute.
    Session far = s;
    far.dataFile = "/elsewhere/x.vtu";
    EXPECT_NE(sessionJson(far, path).find("\"/elsewhere/x.vtu\""), std::string::npos);
    // A built-in demo scene is named as it is, never resolved as a file.
    Session demo = s;
    demo.dataFile = "demo:halos";
    saveSession(path, demo);
    EXPECT_EQ(loadSession(path).session.dataFile, std::filesystem::path("demo:halos"));
}

// A session written before the occupancy existed opens with it on (the default), and with the boundary mode it
// names; a new session has the occupancy on and the nearest boundary mode (the most accurate with it).
TEST(Session, OccupancyDefaultsOnForOlderSessions) {
    const auto dir = scratchDir();
    const auto path = dir / "old.slabcast";
    std::string json = sessionJson(sample(dir / "halos.vtu"), path);
    const auto at = json.find("\"occupancy\": false,");
    ASSERT_NE(at, std::string::npos) << json;
    json.erase(at, std::string("\"occupancy\": false,").size());
    const LoadedSession back = parseSession(json, path);
    EXPECT_TRUE(back.warnings.empty());
    EXPECT_TRUE(back.session.occupancy);
    EXPECT_EQ(back.session.boundary, BoundaryMode::Transparent);
    EXPECT_TRUE(Session{}.occupancy);
    EXPECT_EQ(Session{}.boundary, BoundaryMode::Nearest);
}

// Issue 17: the occupancy's boundary surface is part of the picture. Every choice round-trips; a session
// without the keys (written before they existed) gets auto.
TEST(Session, Issue17SurfaceChoiceRoundTripsAndDefaultsToAuto) {
    const auto dir = scratchDir();
    const auto path = dir / "surface.slabcast";
    Session s = sample(dir / "halos.vtu");
    const std::string json = sessionJson(s, path);
    EXPECT_NE(json.find("\"surface\": \"concave\""), std::string::npos) << json;
    EXPECT_NE(json.find("\"surfaceAlpha\": 0.5"), std::string::npos) << json;
    for (const SurfaceChoice& choice : {SurfaceChoice{}, SurfaceChoice{SurfaceChoice::Kind::Convex, std::nullopt},
                                        SurfaceChoice{SurfaceChoice::Kind::Concave, std::nullopt},
                                        SurfaceChoice{SurfaceChoice::Kind::Concave, 1e-7}}) {
        s.surface = choice;
        saveSession(path, s);
        const LoadedSession back = loadSession(path);
        EXPECT_TRUE(back.warnings.empty());
        EXPECT_EQ(back.session.surface, choice) << surfaceKindName(choice.kind);
    }
    s.surface = {};
    EXPECT_EQ(sessionJson(s, path).find("surfaceAlpha"), std::string::npos);

    // The render object's keys come sorted: the two are its last; cut them with the comma before them.
    std::string old = sessionJson(sample(dir / "halos.vtu"), path);
    const auto from = old.find(",\n        \"surface\": \"concave\"");
    ASSERT_NE(from, std::string::npos) << old;
    const auto to = old.find("\n    }", from);
    ASSERT_NE(old.substr(from, to - from).find("\"surfaceAlpha\": 0.5"), std::string::npos) << old;
    old.erase(from, to - from);
    const LoadedSession back = parseSession(old, path);
    EXPECT_TRUE(back.warnings.empty());
    EXPECT_EQ(back.session.surface, SurfaceChoice{});
    EXPECT_EQ(Session{}.surface.kind, SurfaceChoice::Kind::Auto);
}

TEST(Session, UnknownKeysWarnNewerVersionsAreRefused) {
    const auto dir = scratchDir();
    const auto path = dir / "s.slabcast";
    std::string json = sessionJson(sample(dir / "d.vtu"), path);
    std::string extra = json;
    extra.insert(extra.find("\"eye\""), "\"roll\": 3, ");
    extra.insert(1, "\"plugins\": [], ");
    const LoadedSession l = parseSession(extra, path);
    ASSERT_EQ(l.warnings.size(), 2u);
    EXPECT_NE(l.warnings[0].find("skipping it"), std::string::npos);
    bool camera = false;
    for (const std::string& w : l.warnings)
        camera |= w.find("camera.roll") != std::string::npos;
    EXPECT_TRUE(camera);

    std::string newer = json;
    newer.replace(newer.find("\"version\": 1"), 12, "\"version\": 7");
    try {
        parseSession(newer, path);
        FAIL();
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("newer than this Slabcast"), std::string::npos) << e.what();
    }
}

std::string errorOf(const std::string& json) {
    try {
        parseSession(json, "bad.slabcast");
    } catch (const IoError& e) {
        return e.what();
    }
    return {};
}

TEST(Session, BadSessionsNameTheProblem) {
    const std::string good = sessionJson(sample("/d.vtu"), "/s.slabcast");
    EXPECT_NE(errorOf(good.substr(0, good.size() / 2)).find("at byte"), std::string::npos);
    EXPECT_NE(errorOf("[1, 2]").find("expected a JSON object"), std::string::npos);
    EXPECT_NE(errorOf("{\"format\": \"other\", \"version\": 1}").find("slabcast-session"), std::string::npos);
    std::string noCamera = good;
    noCamera.replace(noCamera.find("\"camera\""), 8, "\"kamera\"");
    EXPECT_NE(errorOf(noCamera).find("camera: missing"), std::string::npos) << errorOf(noCamera);
    std::string badEye = good;
    const auto eye = badEye.find("\"eye\": [");
    badEye.insert(eye + 8, "\"x\", ");
    EXPECT_NE(errorOf(badEye).find("camera.eye"), std::string::npos) << errorOf(badEye);
    std::string badMode = good;
    badMode.replace(badMode.find("\"transparent\""), 13, "\"fuzzy\"");
    EXPECT_NE(errorOf(badMode).find("boundary mode 'fuzzy'"), std::string::npos) << errorOf(badMode);
    std::string badOccupancy = good;
    badOccupancy.replace(badOccupancy.find("\"occupancy\": false"), 18, "\"occupancy\": 3");
    EXPECT_NE(errorOf(badOccupancy).find("occupancy"), std::string::npos) << errorOf(badOccupancy);
    // Issue 17: the surface's keys name themselves and what they expect.
    const auto errorWith = [&good](const std::string& from, const std::string& to) {
        std::string json = good;
        json.replace(json.find(from), from.size(), to);
        return errorOf(json);
    };
    const std::vector<std::array<std::string, 3>> surfaceErrors = {
        {"\"concave\"", "\"round\"", "render.surface: expected \"auto\", \"convex\" or \"concave\", got \"round\""},
        {"\"concave\"", "7", "render.surface: expected a string"},
        {"\"surfaceAlpha\": 0.5", "\"surfaceAlpha\": -2", "render.surfaceAlpha: expected a positive number"},
        {"\"surfaceAlpha\": 0.5", "\"surfaceAlpha\": \"wide\"", "render.surfaceAlpha: expected a finite number"},
        {"\"concave\"", "\"convex\"", "render.surfaceAlpha: only with \"surface\": \"concave\""},
    };
    for (const auto& [from, to, expected] : surfaceErrors)
        EXPECT_NE(errorWith(from, to).find(expected), std::string::npos) << errorWith(from, to);
    Session invalid = sample("/d.vtu");
    invalid.surface = {SurfaceChoice::Kind::Convex, 0.5};
    EXPECT_THROW(invalid.validate(), RangeError);
    invalid.surface = {SurfaceChoice::Kind::Concave, -1.0};
    EXPECT_THROW(sessionJson(invalid, "/s.slabcast"), RangeError);
    std::string badSize = good;
    badSize.replace(badSize.find("640"), 3, "-64");
    EXPECT_NE(errorOf(badSize).find("image size"), std::string::npos) << errorOf(badSize);
    EXPECT_NE(errorOf(good).find(""), std::string::npos);
    EXPECT_TRUE(errorOf(good).empty());
}

TEST(Session, SavingIsAtomic) {
    const auto dir = scratchDir();
    const auto path = dir / "s.slabcast";
    test::writeFile(path, "previous");
    EXPECT_THROW(saveSession(dir / "missing" / "s.slabcast", sample("/d.vtu")), IoError);
    Session bad = sample("/d.vtu");
    bad.width = 0;
    EXPECT_THROW(saveSession(path, bad), RangeError);
    EXPECT_EQ(test::readFileBytes(path), "previous");
    std::size_t files = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir))
        ++files;
    EXPECT_EQ(files, 1u);
    saveSession(path, sample("/d.vtu"));
    EXPECT_NO_THROW(loadSession(path));
    EXPECT_THROW(loadSession(dir / "none.slabcast"), IoError);
}

TEST(Session, DefaultsFollowTheData) {
    DemoOptions d;
    d.points = 3000;
    const Volume v = generateDemoScene(d);
    const Session s = defaultSession(v, 0); // density: spans many decades
    EXPECT_EQ(s.field, "density");
    EXPECT_EQ(s.transferFunction.scale, ScalarScale::Log);
    EXPECT_NO_THROW(s.validate());
    EXPECT_EQ(defaultSession(v, 2).transferFunction.scale, ScalarScale::Linear); // amr_level 0..11
    EXPECT_THROW(defaultSession(v, 99), RangeError);
}

// Issue 20, defect 2: a constant first field gave a blank picture; the default is the first that varies.
TEST(Session, Issue20DefaultFieldIsTheFirstThatVaries) {
    Volume v;
    v.setPositions(std::vector<glm::dvec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}});
    v.addField("zero", {0, 0, 0, 0});
    v.addField("pressure", {-2, 1, 3, 5});
    v.finalize();
    const Session s = defaultSession(v);
    EXPECT_EQ(s.field, "pressure");
    EXPECT_EQ(s.transferFunction.scale, ScalarScale::Linear); // negatives: never log by default
    EXPECT_EQ(s.transferFunction.rangeMin, -2.0);
    EXPECT_EQ(defaultSession(v, 0).field, "zero"); // asked for: given
    Volume none;
    EXPECT_THROW(defaultSession(none), RangeError);
}

} // namespace
} // namespace slabcast
