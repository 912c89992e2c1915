// SPDX-License-Identifier: BSD-3-Clause
#include "io/volume_reader.h"

#include "test_support.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <tuple>
#include <sstream>

namespace slabcast {
namespace {

using test::readFileBytes;
using test::scratchDir;
using test::writeFile;

constexpr const char* kHierarchy = "enzo_amr/DD0010/moving7_0010.hierarchy";
constexpr const char* kParameters = "enzo_amr/DD0010/moving7_0010";
constexpr const char* kHdf5 = "enzo_amr/DD0010/moving7_0010.cpu0000";
constexpr const char* kCsv = "enzo_amr/enzo_points.csv";

struct CsvPoint {
    std::array<double, 3> p;
    std::array<double, 4> v; // dark_matter_density, density, temperature, totalenergy
};

/// The reference CSV (x,y,z,dark_matter_density,density,temperature,totalenergy), parsed here rather than
/// with the point-list reader so that this test stands on its own.
std::vector<CsvPoint> readCsv(const std::filesystem::path& path) {
    std::istringstream in(readFileBytes(path));
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line.rfind("x,y,z,dark_matter_density,density,temperature,totalenergy", 0), 0u) << line;
    std::vector<CsvPoint> out;
    while (std::getline(in, line)) {
        if (line.empty()) continue;
        CsvPoint row{};
        const char* s = line.c_str();
        char* end = nullptr;
        for (int c = 0; c < 7; ++c) {
            const double value = std::strtod(s, &end);
            EXPECT_NE(end, s) << "bad CSV line " << line;
            (c < 3 ? row.p[static_cast<std::size_t>(c)] : row.v[static_cast<std::size_t>(c - 3)]) = value;
            s = end + (*end == ',' ? 1 : 0);
        }
        out.push_back(row);
    }
    return out;
}

bool lessPoint(const std::array<double, 3>& a, const std::array<double, 3>& b) {
    return std::tie(a[2], a[1], a[0]) < std::tie(b[2], b[1], b[0]);
}

/// readVolume(path) throws IoError naming `named` (the path's file name by default) with a line or byte offset.
void expectIoError(const std::filesystem::path& path, const std::string& mustContain = {}, std::string named = {}) {
    if (named.empty()) named = path.filename().string();
    try {
        (void)readVolume(path);
        ADD_FAILURE() << "no IoError for " << path;
    } catch (const IoError& e) {
        const std::string message = e.what();
        if (std::getenv("SLABCAST_SHOW_ERRORS")) std::printf("    %s\n", message.c_str());
        const bool located = message.find(": line ") != std::string::npos || message.find(": at byte ") != std::string::npos;
        EXPECT_TRUE(located) << message;
        EXPECT_NE(message.find(named), std::string::npos) << message;
        if (!mustContain.empty()) {
            EXPECT_NE(message.find(mustContain), std::string::npos) << message;
        }
    } catch (const std::exception& e) {
        ADD_FAILURE() << "expected IoError, got " << e.what();
    }
}

/// Copies the real data set's files into `dir`, optionally with a different hierarchy text.
std::filesystem::path copyDataSet(const std::filesystem::path& dir, const std::filesystem::path& hierarchy,
                                  const std::string* hierarchyText = nullptr, bool withHdf5 = true) {
    const std::filesystem::path src = hierarchy.parent_path();
    const std::filesystem::path out = dir / "moving7_0010.hierarchy";
    writeFile(out, hierarchyText ? *hierarchyText : readFileBytes(hierarchy));
    writeFile(dir / "moving7_0010", readFileBytes(src / "moving7_0010"));
    if (withHdf5) writeFile(dir / "moving7_0010.cpu0000", readFileBytes(src / "moving7_0010.cpu0000"));
    return out;
}

std::string replaceOnce(std::string text, const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return text;
}

TEST(EnzoReader, RealHierarchyGivesTheLeafCellsOfTheCsv) {
    SLABCAST_REQUIRE_DATA(hierarchy, kHierarchy);
    SLABCAST_REQUIRE_DATA(csv, kCsv);
    const FileBuffer file = FileBuffer::read(hierarchy);
    ASSERT_TRUE(looksLikeEnzo(file));
    ASSERT_EQ(sniffFormat(file), FileFormat::Enzo);
    const Volume v = readEnzo(file, {});
    EXPECT_EQ(v.pointCount(), 27077u);
    EXPECT_TRUE(v.cells.empty());
    EXPECT_NE(v.format.find("10 grids"), std::string::npos) << v.format;
    EXPECT_NE(v.format.find("8 levels"), std::string::npos) << v.format;
    EXPECT_TRUE(v.warnings.empty()) << v.warnings.front();
    for (const char* name : {"Density", "Temperature", "Dark_Matter_Density", "TotalEnergy", "x-velocity",
                             "y-velocity", "z-velocity"})
        EXPECT_NE(v.findField(name), nullptr) << name;
    EXPECT_EQ(v.fields.size(), 7u); // no particle datasets
    const Field* density = v.findField("Density");
    ASSERT_NE(density, nullptr);
    EXPECT_GT(density->stats.min, 6.0e-28); // CGS, through #DataCGSConversionFactor[0]
    EXPECT_LT(density->stats.min, 6.3e-28);
    EXPECT_NEAR(density->stats.max, 1.6e-21, 0.1e-21);
    EXPECT_NEAR(v.bounds().min.x, 1.0 / 32, 1e-7); // the first centre of the 16^3 root grid
    EXPECT_NEAR(v.bounds().max.x, 1.0 - 1.0 / 32, 1e-7);

    const std::vector<CsvPoint> expected = readCsv(csv);
    ASSERT_EQ(expected.size(), 27077u);
    std::vector<CsvPoint> got(v.pointCount());
    const char* names[4] = {"Dark_Matter_Density", "Density", "Temperature", "TotalEnergy"};
    for (std::size_t i = 0; i < v.pointCount(); ++i) {
        const glm::dvec3 p = v.absolutePosition(i);
        got[i].p = {p.x, p.y, p.z};
        for (int f = 0; f < 4; ++f) got[i].v[static_cast<std::size_t>(f)] = v.findField(names[f])->values[i];
    }
    auto byPosition = [](const CsvPoint& a, const CsvPoint& b) { return lessPoint(a.p, b.p); };
    std::vector<CsvPoint> want = expected;
    std::sort(want.begin(), want.end(), byPosition);
    std::sort(got.begin(), got.end(), byPosition);
    std::size_t bad = 0;
    for (std::size_t i = 0; i < want.size() && bad < 10; ++i) {
        for (int a = 0; a < 3; ++a) {
            const double w = want[i].p[static_cast<std::size_t>(a)], g = got[i].p[static_cast<std::size_t>(a)];
            // 1e-9 relative, plus what float offsets from the centre of the unit box keep (half an ulp of 0.5).
            if (std::abs(w - g) > 1e-9 * std::abs(w) + 3.0e-8) {
                ADD_FAILURE() << "point " << i << " axis " << a << ": " << g << " vs " << w;
                ++bad;
            }
        }
        for (int f = 0; f < 4; ++f) {
            const double w = want[i].v[static_cast<std::size_t>(f)], g = got[i].v[static_cast<std::size_t>(f)];
            // The CSV keeps 7 significant digits, we keep float: 1e-6 relative covers both.
            if (std::abs(w - g) > 1e-6 * std::abs(w)) {
                ADD_FAILURE() << "point " << i << " field " << names[f] << ": " << g << " vs " << w;
                ++bad;
            }
        }
    }
    EXPECT_EQ(bad, 0u);
}

TEST(EnzoReader, LeafCentresAreDistinctAndTheFinestSpacingIsOneOver2048) {
    SLABCAST_REQUIRE_DATA(hierarchy, kHierarchy);
    // Cell centres of the finest grid (1/4096 wide) must stay distinct after float storage.
    const Volume v = readVolume(hierarchy);
    std::vector<std::array<double, 3>> got;
    for (std::size_t i = 0; i < v.pointCount(); ++i) {
        const glm::dvec3 p = v.absolutePosition(i);
        got.push_back({p.x, p.y, p.z});
    }
    std::sort(got.begin(), got.end(), lessPoint);
    EXPECT_EQ(std::adjacent_find(got.begin(), got.end()), got.end()) << "duplicate leaf centres";
    EXPECT_EQ(v.spacing().duplicates, 0u);
    // The finest level (7, grid 10) has cells 1/16 / 2^7 = 1/2048 wide: the smallest spacing.
    EXPECT_NEAR(v.spacing().min, 1.0 / 2048, 1e-7);
}

TEST(EnzoReader, ParameterFileReadsTheSiblingHierarchy) {
    SLABCAST_REQUIRE_DATA(parameters, kParameters);
    const FileBuffer file = FileBuffer::read(parameters);
    EXPECT_TRUE(looksLikeEnzo(file));
    EXPECT_EQ(sniffFormat(file), FileFormat::Enzo);
    const Volume v = readVolume(parameters);
    EXPECT_EQ(v.pointCount(), 27077u);
    EXPECT_NE(v.findField("Density"), nullptr);
}

TEST(EnzoReader, SniffingRejectsOtherFiles) {
    SLABCAST_REQUIRE_DATA(hdf5, kHdf5);
    EXPECT_FALSE(looksLikeEnzo(FileBuffer::read(hdf5)));
    EXPECT_FALSE(looksLikeEnzo(FileBuffer::read(hdf5.parent_path() / "moving7_0010.boundary")));
    EXPECT_FALSE(looksLikeEnzo(FileBuffer::fromBytes("x.txt", {})));
    const std::string text = "Grid = 2\nGridRank = 3\n";
    std::vector<std::byte> bytes(text.size());
    std::memcpy(bytes.data(), text.data(), text.size());
    EXPECT_FALSE(looksLikeEnzo(FileBuffer::fromBytes("x.hierarchy", bytes)));
    // A parameter-like text without a sibling hierarchy.
    const auto dir = scratchDir();
    writeFile(dir / "lonely", "InitialTime = 0\n");
    EXPECT_FALSE(looksLikeEnzo(FileBuffer::read(dir / "lonely")));
}

TEST(EnzoReader, RootGridAloneGivesAllItsCells) {
    SLABCAST_REQUIRE_DATA(hierarchy, kHierarchy);
    // Only grid 1, with no children: every one of its 16^3 active cells is a leaf.
    std::string text = readFileBytes(hierarchy);
    text = text.substr(0, text.find("\nGrid = 2"));
    text = replaceOnce(text, "NextGridNextLevel = 2", "NextGridNextLevel = 0");
    const auto path = copyDataSet(scratchDir(), hierarchy, &text);
    const Volume v = readVolume(path);
    EXPECT_EQ(v.pointCount(), 4096u);
    EXPECT_NEAR(v.bounds().min.x, 1.0 / 32, 1e-7);
    EXPECT_NEAR(v.bounds().max.z, 1.0 - 1.0 / 32, 1e-7);
}

TEST(EnzoReader, HierarchyWithoutPointersInfersLevelsFromCellWidths) {
    SLABCAST_REQUIRE_DATA(hierarchy, kHierarchy);
    std::string text = readFileBytes(hierarchy);
    std::string stripped;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);)
        if (line.rfind("Pointer:", 0) != 0) stripped += line + "\n";
    const auto path = copyDataSet(scratchDir(), hierarchy, &stripped);
    const Volume v = readVolume(path);
    EXPECT_EQ(v.pointCount(), 27077u);
    ASSERT_FALSE(v.warnings.empty());
    EXPECT_NE(v.warnings.front().find("no grid pointers"), std::string::npos);
}

TEST(EnzoReader, WithoutParameterFileFieldsStayInCodeUnits) {
    SLABCAST_REQUIRE_DATA(hierarchy, kHierarchy);
    const auto dir = scratchDir();
    const auto path = copyDataSet(dir, hierarchy);
    std::filesystem::remove(dir / "moving7_0010");
    const Volume v = readVolume(path);
    const Volume cgs = readVolume(hierarchy);
    ASSERT_EQ(v.pointCount(), 27077u);
    ASSERT_EQ(cgs.pointCount(), 27077u);
    const Field& code = *v.findField("Density");
    const Field& converted = *cgs.findField("Density");
    for (std::size_t i = 0; i < v.pointCount(); i += 97)
        ASSERT_NEAR(converted.values[i] / code.values[i], 6.24041e-27, 6.24041e-27 * 1e-6) << i;
    EXPECT_EQ(v.findField("TotalEnergy")->values, cgs.findField("TotalEnergy")->values); // no factor for it
    ASSERT_FALSE(v.warnings.empty());
    EXPECT_NE(v.warnings.front().find("code units"), std::string::npos);
}

TEST(EnzoReader, MissingHdf5FileIsAnError) {
    SLABCAST_REQUIRE_DATA(hierarchy, kHierarchy);
    const auto path = copyDataSet(scratchDir(), hierarchy, nullptr, /*withHdf5=*/false);
    expectIoError(path, "moving7_0010.cpu0000");
}

TEST(EnzoReader, AbsurdDimensionsAreRefusedBeforeAllocating) {
    SLABCAST_REQUIRE_DATA(hierarchy, kHierarchy);
    const std::string text = readFileBytes(hierarchy);
    const auto dir = scratchDir();
    // Only GridDimension grown: the ghost zones would be absurd.
    {
        const std::string t = replaceOnce(text, "GridDimension     = 22 22 22", "GridDimension     = 1000000 1000000 1000000");
        std::filesystem::create_directories(dir / "a");
        expectIoError(copyDataSet(dir / "a", hierarchy, &t), "line 6: grid 1: GridStartIndex 3 and GridEndIndex 18");
    }
    // GridDimension and GridEndIndex grown together: 10^18 active cells.
    {
        std::string t = replaceOnce(text, "GridDimension     = 22 22 22", "GridDimension     = 1000000 1000000 1000000");
        t = replaceOnce(t, "GridEndIndex      = 18 18 18", "GridEndIndex      = 999996 999996 999996");
        std::filesystem::create_directories(dir / "b");
        expectIoError(copyDataSet(dir / "b", hierarchy, &t), "line 6: grid 1's active zone of 999994 x 999994 x 999994");
    }
    // Beyond 2^20 along one axis.
    {
        const std::string t = replaceOnce(text, "GridDimension     = 22 22 22", "GridDimension     = 22 22 5000000000");
        std::filesystem::create_directories(dir / "c");
        expectIoError(copyDataSet(dir / "c", hierarchy, &t), "line 4: grid 1: GridDimension 5000000000 along z");
    }
}

TEST(EnzoReader, DatasetSizeMustMatchTheHierarchy) {
    SLABCAST_REQUIRE_DATA(hierarchy, kHierarchy);
    // Grid 2's active zone shrunk by one cell: its 10^3 datasets no longer match.
    std::string text = readFileBytes(hierarchy);
    const auto grid2 = text.find("Grid = 2");
    const auto at = text.find("GridEndIndex      = 12 12 12", grid2);
    ASSERT_NE(at, std::string::npos);
    text.replace(at, 28, "GridEndIndex      = 11 12 12");
    const auto path = copyDataSet(scratchDir(), hierarchy, &text);
    expectIoError(path, "Grid00000002/Dark_Matter_Density", "moving7_0010.cpu0000: at byte ");
}

TEST(EnzoReader, Hdf5FileWithoutTheGridsGroupIsAnError) {
    SLABCAST_REQUIRE_DATA(hierarchy, kHierarchy);
    // Grid 2 pointed at the boundary file: an HDF5 file without /Grid00000002 or any 3D dataset.
    std::string text = readFileBytes(hierarchy);
    const auto grid2 = text.find("Grid = 2");
    const auto at = text.find("moving7_0010.cpu0000", grid2);
    text.replace(at, 20, "moving7_0010.boundary.hdf");
    const auto dir = scratchDir();
    const auto path = copyDataSet(dir, hierarchy, &text);
    writeFile(dir / "moving7_0010.boundary.hdf", readFileBytes(hierarchy.parent_path() / "moving7_0010.boundary.hdf"));
    expectIoError(path, "line 35: grid 2: ");
}

TEST(EnzoReader, TruncatedHierarchyIsAnError) {
    SLABCAST_REQUIRE_DATA(hierarchy, kHierarchy);
    const std::string text = readFileBytes(hierarchy);
    const auto dir = scratchDir();
    // Mid-header of grid 1, mid-value, inside grid 5, just before the last pointer line.
    const std::vector<std::size_t> cuts = {20, text.find("GridLeftEdge") + 22, text.find("Grid = 5") + 60,
                                           text.rfind("Pointer: Grid[2]->NextGridNextLevel")};
    for (std::size_t i = 0; i < cuts.size(); ++i) {
        const std::string t = text.substr(0, cuts[i]);
        const auto sub = dir / std::to_string(i);
        std::filesystem::create_directories(sub);
        SCOPED_TRACE("cut at byte " + std::to_string(cuts[i]));
        // readEnzo directly: a text cut before "GridRank" no longer sniffs as Enzo.
        const auto path = copyDataSet(sub, hierarchy, &t);
        try {
            (void)readEnzo(FileBuffer::read(path), {});
            ADD_FAILURE() << "no IoError";
        } catch (const IoError& e) {
            if (std::getenv("SLABCAST_SHOW_ERRORS")) std::printf("    %s\n", e.what());
            EXPECT_NE(std::string(e.what()).find(": line "), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find("moving7_0010.hierarchy"), std::string::npos) << e.what();
        }
    }
}

TEST(EnzoReader, CorruptHierarchyTextIsAnError) {
    SLABCAST_REQUIRE_DATA(hierarchy, kHierarchy);
    const std::string text = readFileBytes(hierarchy);
    const auto dir = scratchDir();
    const std::vector<std::pair<std::string, std::string>> edits = {
        {"GridLeftEdge      = 0 0 0", "GridLeftEdge      = a b c"},                // non-numeric
        {"GridRank          = 3", "GridRank          = 2"},                        // unsupported rank
        {"NextGridNextLevel = 2", "NextGridNextLevel = 42"},                       // missing grid
        {"Pointer: Grid[3]->NextGridThisLevel = 4", "Pointer: Grid[3]->NextGridThisLevel = 2"}, // loop
        {"Grid = 3", "Grid = 7"},                                                  // numbering
        {"GridRightEdge     = 1 1 1", "GridRightEdge     = 0 1 1"},                // empty box
        {"GravityBoundaryType = 0", "GravityBoundaryType"},                        // not key = value
    };
    for (std::size_t i = 0; i < edits.size(); ++i) {
        SCOPED_TRACE(edits[i].second);
        const std::string t = replaceOnce(text, edits[i].first, edits[i].second);
        const auto sub = dir / std::to_string(i);
        std::filesystem::create_directories(sub);
        expectIoError(copyDataSet(sub, hierarchy, &t));
    }
}

TEST(EnzoReader, TruncatedOrForeignHdf5FileIsAnError) {
    SLABCAST_REQUIRE_DATA(hierarchy, kHierarchy);
    SLABCAST_REQUIRE_DATA(hdf5, kHdf5);
    const std::string bytes = readFileBytes(hdf5);
    const auto dir = scratchDir();
    const std::vector<std::pair<std::string, std::string>> variants = {
        {"half", bytes.substr(0, bytes.size() / 2)},
        {"superblock", bytes.substr(0, 40)},
        {"empty", std::string()},
        {"wrong magic", "\x89XDF\r\n\x1a\n" + bytes.substr(8)},
    };
    for (std::size_t i = 0; i < variants.size(); ++i) {
        SCOPED_TRACE(variants[i].first);
        const auto sub = dir / std::to_string(i);
        std::filesystem::create_directories(sub);
        const auto path = copyDataSet(sub, hierarchy, nullptr, false);
        writeFile(sub / "moving7_0010.cpu0000", variants[i].second);
        expectIoError(path, "moving7_0010.cpu0000");
    }
}

TEST(EnzoReader, EmptyFileAndDirectoryAreErrors) {
    const auto dir = scratchDir();
    const auto empty = writeFile(dir / "empty.hierarchy", "");
    EXPECT_THROW((void)readVolume(empty), IoError);
    EXPECT_THROW((void)readEnzo(FileBuffer::read(empty), {}), IoError);
    EXPECT_THROW((void)readVolume(dir), IoError);
}

} // namespace
} // namespace slabcast
