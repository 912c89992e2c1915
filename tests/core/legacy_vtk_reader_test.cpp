// SPDX-License-Identifier: BSD-3-Clause
#include "data/memory_budget.h"
#include "io/volume_reader.h"

#include "test_support.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <regex>
#include <string>
#include <vector>

using namespace slabcast;
using namespace slabcast::test;

namespace {

template <class T> std::string formatValue(T v) {
    if constexpr (std::is_floating_point_v<T>) {
        char buf[64];
        auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), static_cast<double>(v));
        return std::string(buf, end);
    } else if constexpr (std::is_signed_v<T>) {
        return std::to_string(static_cast<long long>(v));
    } else {
        return std::to_string(static_cast<unsigned long long>(v));
    }
}

/// Values as a legacy VTK data block: text (`perLine` values a line, 0: all on one line) or big-endian bytes,
/// followed by a newline.
template <class T> std::string block(bool binary, const std::vector<T>& values, std::size_t perLine = 0) {
    std::string out;
    for (std::size_t i = 0; i < values.size(); ++i) {
        if (binary) {
            unsigned char raw[sizeof(T)];
            std::memcpy(raw, &values[i], sizeof(T));
            if constexpr (std::endian::native == std::endian::little) std::reverse(raw, raw + sizeof(T));
            out.append(reinterpret_cast<const char*>(raw), sizeof(T));
        } else {
            if (i > 0) out += (perLine != 0 && i % perLine == 0) ? '\n' : ' ';
            out += formatValue(values[i]);
        }
    }
    return out + "\n";
}

std::string header(const std::string& version, bool binary, const std::string& dataset) {
    return "# vtk DataFile Version " + version + "\nwritten by legacy_vtk_reader_test\n" +
           (binary ? "BINARY\n" : "ASCII\n") + "DATASET " + dataset + "\n";
}

/// A unit cube as a hexahedron, a tetrahedron on its top face up to an apex, and a triangle (skipped).
struct SmallMesh {
    std::vector<float> points{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1, 0.5f, 0.5f, 2};
    std::vector<std::vector<std::int32_t>> cells{{0, 1, 2, 3, 4, 5, 6, 7}, {4, 5, 6, 8}, {4, 5, 8}};
    std::vector<std::int32_t> types{12, 10, 5};
    std::size_t pointCount() const { return points.size() / 3; }
};

/// The cells section of an unstructured grid: "CELLS n size" before 5.0, OFFSETS/CONNECTIVITY in 5.x.
std::string cellsSection(const std::string& version, bool binary, const std::vector<std::vector<std::int32_t>>& cells,
                         const std::vector<std::int32_t>& types, const std::string& offsetType = "vtktypeint64") {
    std::string out;
    if (version.starts_with("5")) {
        std::vector<std::int64_t> offsets{0}, connectivity;
        for (const auto& c : cells) {
            connectivity.insert(connectivity.end(), c.begin(), c.end());
            offsets.push_back(static_cast<std::int64_t>(connectivity.size()));
        }
        out += "CELLS " + std::to_string(offsets.size()) + " " + std::to_string(connectivity.size()) + "\n";
        if (offsetType == "vtktypeint32") {
            std::vector<std::int32_t> o(offsets.begin(), offsets.end()), c(connectivity.begin(), connectivity.end());
            out += "OFFSETS vtktypeint32\n" + block(binary, o) + "CONNECTIVITY vtktypeint32\n" + block(binary, c);
        } else {
            out += "OFFSETS vtktypeint64\n" + block(binary, offsets) + "CONNECTIVITY vtktypeint64\n" +
                   block(binary, connectivity);
        }
    } else {
        std::vector<std::int32_t> flat;
        for (const auto& c : cells) {
            flat.push_back(static_cast<std::int32_t>(c.size()));
            flat.insert(flat.end(), c.begin(), c.end());
        }
        out += "CELLS " + std::to_string(cells.size()) + " " + std::to_string(flat.size()) + "\n";
        out += binary ? block(binary, flat) : [&] {
            std::string s;
            for (const auto& c : cells) {
                std::vector<std::int32_t> row{static_cast<std::int32_t>(c.size())};
                row.insert(row.end(), c.begin(), c.end());
                s += block(false, row);
            }
            return s;
        }();
    }
    out += "CELL_TYPES " + std::to_string(types.size()) + "\n" + block(binary, types, 1);
    return out;
}

std::string pointTemperature(bool binary, std::size_t n) {
    std::vector<float> t(n);
    for (std::size_t i = 0; i < n; ++i) t[i] = 1.5f * static_cast<float>(i);
    return "POINT_DATA " + std::to_string(n) + "\nSCALARS temp float 1\nLOOKUP_TABLE default\n" + block(binary, t);
}

std::string smallUnstructured(const std::string& version, bool binary, const SmallMesh& mesh = {},
                              const std::string& attributes = "use temp") {
    std::string out = header(version, binary, "UNSTRUCTURED_GRID");
    out += "POINTS " + std::to_string(mesh.pointCount()) + " float\n" + block(binary, mesh.points, 3);
    out += cellsSection(version, binary, mesh.cells, mesh.types);
    out += attributes == "use temp" ? pointTemperature(binary, mesh.pointCount()) : attributes;
    return out;
}

std::string replaceOnce(std::string s, const std::string& from, const std::string& to) {
    const std::size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << "test bug: '" << from << "' not found";
    if (at != std::string::npos) s.replace(at, from.size(), to);
    return s;
}

std::size_t lineOf(const std::string& text, const std::string& what, std::size_t from = 0) {
    const std::size_t at = text.find(what, from);
    EXPECT_NE(at, std::string::npos) << "test bug: '" << what << "' not found";
    return 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

/// Byte offset of the data that follows the keyword line starting with `keyword`.
std::size_t dataOffset(const std::string& text, const std::string& keyword, std::size_t from = 0) {
    const std::size_t at = text.find(keyword, from);
    EXPECT_NE(at, std::string::npos) << "test bug: '" << keyword << "' not found";
    return text.find('\n', at) + 1;
}

template <class T> void patchBigEndian(std::string& bytes, std::size_t offset, T value) {
    unsigned char raw[sizeof(T)];
    std::memcpy(raw, &value, sizeof(T));
    if constexpr (std::endian::native == std::endian::little) std::reverse(raw, raw + sizeof(T));
    ASSERT_LE(offset + sizeof(T), bytes.size());
    std::memcpy(bytes.data() + offset, raw, sizeof(T));
}

bool hasLocation(const std::string& message) {
    static const std::regex kLocation(R"((line [0-9]+: )|(at byte [0-9]+: ))");
    return std::regex_search(message, kLocation);
}

const Field& field(const Volume& v, std::string_view name) {
    const Field* f = v.findField(name);
    if (!f) {
        std::string names;
        for (const Field& g : v.fields) names += " " + g.name;
        ADD_FAILURE() << "no field " << name << "; fields:" << names;
        static const Field kNone;
        return kNone;
    }
    return *f;
}

class LegacyVtkReaderTest : public ::testing::Test {
protected:
    void SetUp() override { m_dir = scratchDir(); }

    std::filesystem::path write(const std::string& name, const std::string& bytes) {
        return writeFile(m_dir / name, bytes);
    }

    Volume read(const std::string& name, const std::string& bytes, const ReadOptions& options = {}) {
        return readLegacyVtk(FileBuffer::read(write(name, bytes)), options);
    }

    /// Reads and expects an IoError naming the path and a line or byte; returns its message.
    std::string expectError(const std::string& name, const std::string& bytes, const std::string& contains = {}) {
        const auto path = write(name, bytes);
        try {
            (void)readLegacyVtk(FileBuffer::read(path), {});
        } catch (const IoError& e) {
            const std::string message = e.what();
            EXPECT_NE(message.find(path.string()), std::string::npos) << message;
            EXPECT_TRUE(hasLocation(message)) << message;
            if (!contains.empty()) {
                EXPECT_NE(message.find(contains), std::string::npos) << message;
            }
            return message;
        }
        ADD_FAILURE() << name << ": read without an error";
        return {};
    }

    std::filesystem::path m_dir;
};

std::string postBytes(const std::filesystem::path& path) { return readFileBytes(path); }

} // namespace

// ---- Real data --------------------------------------------------------------------------------------------

TEST_F(LegacyVtkReaderTest, RealPostVtk) {
    SLABCAST_REQUIRE_DATA(path, "post/post.vtk");
    const Volume v = readLegacyVtk(FileBuffer::read(path), {});
    EXPECT_EQ(v.format, "legacy VTK 3.0 UNSTRUCTURED_GRID (BINARY)");
    EXPECT_EQ(v.sourcePath, path.string());
    EXPECT_EQ(v.pointCount(), 2288u);
    ASSERT_EQ(v.cells.size(), 8750u);
    EXPECT_TRUE(std::all_of(v.cells.types.begin(), v.cells.types.end(), [](CellType t) { return t == CellType::Tetra; }));
    EXPECT_EQ(v.cells.connectivity.size(), 4u * 8750u);
    EXPECT_EQ(v.skippedCells.total(), 0u);
    ASSERT_EQ(v.fields.size(), 1u);
    const Field& p = field(v, "Pressure");
    EXPECT_EQ(p.values.size(), 2288u);
    EXPECT_NEAR(p.stats.min, 0.355, 0.001);
    EXPECT_NEAR(p.stats.max, 1.64, 0.005);
    EXPECT_EQ(p.stats.nanCount, 0u);
    EXPECT_FALSE(v.bounds().isEmpty());

    ReadOptions noCells;
    noCells.keepCells = false;
    const Volume w = readLegacyVtk(FileBuffer::read(path), noCells);
    EXPECT_EQ(w.pointCount(), 2288u);
    EXPECT_TRUE(w.cells.empty());
    EXPECT_EQ(w.positions, v.positions);
}

TEST_F(LegacyVtkReaderTest, RealPostVtkCorrupted) {
    SLABCAST_REQUIRE_DATA(path, "post/post.vtk");
    const std::string good = postBytes(path);
    const std::size_t points = dataOffset(good, "POINTS 2288 float");
    const std::size_t cells = dataOffset(good, "CELLS 8750 43750");
    const std::size_t types = dataOffset(good, "CELL_TYPES 8750");
    const std::size_t pointData = good.find("POINT_DATA 2288");
    const std::size_t pressure = dataOffset(good, "Pressure 1 2288 float");
    ASSERT_EQ(pressure + 4 * 2288 + 1, good.size());

    // Truncated: in the first line, the title, the FIELD header, POINTS, CELLS, CELL_TYPES, POINT_DATA, Pressure.
    const std::size_t cuts[] = {0, 10, 30, 40, 60, 80, points - 5, points + 1000, cells + 3, cells + 5000,
                                types + 100, pointData + 5, pressure - 3, pressure + 4000};
    for (std::size_t cut : cuts) {
        SCOPED_TRACE("cut at " + std::to_string(cut));
        const std::string m = expectError("cut_" + std::to_string(cut) + ".vtk", good.substr(0, cut));
        if (cut >= points) {
            EXPECT_NE(m.find("at byte"), std::string::npos) << m;
        }
    }
    // Cut in the middle of POINTS: the message names where the points start and what they need.
    expectError("cut_points.vtk", good.substr(0, points + 1000),
                "at byte " + std::to_string(points) + ": expected 6864 values for POINTS");

    expectError("magic.vtk", replaceOnce(good, "# vtk DataFile", "# vtk DataFiel"), "line 1:");
    expectError("no_dataset.vtk", replaceOnce(good, "DATASET UNSTRUCTURED_GRID", "DATASET UNSTRUCTURED_GRIT"),
                "line 4:");
    // Issue 10: a count no memory holds says what it needs and what is available; with memory to spare, the
    // index limit speaks.
    expectError("huge_points.vtk", replaceOnce(good, "POINTS 2288 float", "POINTS 1000000000000 float"),
                "at byte " + std::to_string(good.find("POINTS 2288") + 7) +
                    ": POINTS 1000000000000: not enough memory for 1,000,000,000,000 points: 32.7 TiB needed, ");
    setAvailableMemoryForTesting(std::numeric_limits<std::uint64_t>::max());
    expectError("huge_points.vtk", replaceOnce(good, "POINTS 2288 float", "POINTS 1000000000000 float"),
                "at byte " + std::to_string(good.find("POINTS 2288") + 7) + ": POINTS 1000000000000 is more than");
    setAvailableMemoryForTesting(std::nullopt);
    expectError("big_points.vtk", replaceOnce(good, "POINTS 2288 float", "POINTS 22880000 float"), "bytes remain");
    expectError("big_cells.vtk", replaceOnce(good, "CELLS 8750 43750", "CELLS 8750 4375000000"), "bytes remain");
    expectError("big_types.vtk", replaceOnce(good, "CELL_TYPES 8750", "CELL_TYPES 87500"), "bytes remain");
    expectError("text_count.vtk", replaceOnce(good, "CELL_TYPES 8750", "CELL_TYPES 87x0"), "found '87x0'");
    expectError("point_data_count.vtk", replaceOnce(good, "POINT_DATA 2288", "POINT_DATA 2289"),
                "at byte " + std::to_string(pointData) + ": POINT_DATA 2289 does not match the 2288 points");

    {
        std::string bad = good;
        patchBigEndian<std::uint32_t>(bad, points + (3 * 5 + 1) * 4, 0x7fc00000u); // y of point 5 = NaN
        expectError("nan.vtk", bad, "at byte " + std::to_string(points + 16 * 4) + ": point 5 has a non-finite");
    }
    {
        std::string bad = good;
        patchBigEndian<std::int32_t>(bad, cells + 4, 5000); // first node of cell 0
        expectError("index.vtk", bad, "at byte " + std::to_string(cells + 4) + ": cell 0 (tetra) refers to point 5000");
    }
    {
        std::string bad = good;
        patchBigEndian<std::int32_t>(bad, cells + 4, -1);
        expectError("negative_index.vtk", bad, "refers to point -1");
    }
    {
        std::string bad = good;
        patchBigEndian<std::int32_t>(bad, types + 7 * 4, 99);
        expectError("type99.vtk", bad, "at byte " + std::to_string(types + 28) + ": cell 7 has unknown VTK cell type 99");
    }
    {
        std::string bad = good;
        patchBigEndian<std::int32_t>(bad, cells + 5 * 20, 400000); // node count of cell 5
        expectError("node_count.vtk", bad, "at byte " + std::to_string(cells + 100) + ": cell 5 of CELLS claims 400000");
    }
}

TEST_F(LegacyVtkReaderTest, RealPostVtkRandomCorruptionNeverCrashes) {
    SLABCAST_REQUIRE_DATA(path, "post/post.vtk");
    const std::string good = postBytes(path);
    std::mt19937 rng(20240611u);
    int errors = 0;
    for (int round = 0; round < 300; ++round) {
        std::string bad = good;
        for (int k = 0; k < 4; ++k) bad[rng() % bad.size()] = static_cast<char>(rng() & 0xff);
        if (round % 3 == 0) bad.resize(rng() % bad.size());
        try {
            (void)readLegacyVtk(FileBuffer::fromBytes(m_dir / "random.vtk", {reinterpret_cast<const std::byte*>(bad.data()),
                                                                               reinterpret_cast<const std::byte*>(bad.data()) + bad.size()}),
                                {});
        } catch (const IoError& e) {
            ++errors;
            const std::string m = e.what();
            EXPECT_TRUE(hasLocation(m) && m.find("random.vtk") != std::string::npos) << m;
        }
    }
    EXPECT_GT(errors, 0);
}

TEST_F(LegacyVtkReaderTest, EmptyFileAndDirectory) {
    expectError("empty.vtk", "", "line 1: the file is empty");
    expectError("only_magic.vtk", "# vtk DataFile Version 3.0\n", "line 2: expected the title");
    expectError("no_encoding.vtk", "# vtk DataFile Version 3.0\ntitle\n", "line 3: expected ASCII or BINARY");
    expectError("bad_encoding.vtk", "# vtk DataFile Version 3.0\ntitle\nHEX\n", "line 3: expected ASCII or BINARY");
    expectError("no_dataset.vtk", "# vtk DataFile Version 3.0\ntitle\nASCII\n", "line 4: expected DATASET, found the end of the file");
    expectError("field_only.vtk", "# vtk DataFile Version 3.0\ntitle\nASCII\nFIELD f 0\n", "only FIELD data");
    expectError("version.vtk", "# vtk DataFile Version 6.0\ntitle\nASCII\nDATASET POLYDATA\n", "newer than 5.1");
    expectError("version_text.vtk", "# vtk DataFile Version x\ntitle\nASCII\nDATASET POLYDATA\n", "version number");
    const auto dir = m_dir / "a_directory.vtk";
    std::filesystem::create_directories(dir);
    try {
        (void)readLegacyVtk(FileBuffer::read(dir), {});
        ADD_FAILURE() << "a directory was read";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find(dir.string()), std::string::npos);
    }
}

// ---- Unstructured grids, every version and encoding --------------------------------------------------------

TEST_F(LegacyVtkReaderTest, UnstructuredEveryVersionAsciiAndBinary) {
    const SmallMesh mesh;
    for (const std::string version : {"2.0", "3.0", "4.2", "5.1"})
        for (bool binary : {false, true}) {
            SCOPED_TRACE(version + (binary ? " binary" : " ascii"));
            const Volume v = read("u.vtk", smallUnstructured(version, binary, mesh));
            EXPECT_EQ(v.format, "legacy VTK " + version + " UNSTRUCTURED_GRID (" + (binary ? "BINARY" : "ASCII") + ")");
            ASSERT_EQ(v.pointCount(), 9u);
            for (std::size_t i = 0; i < 9; ++i) {
                const glm::dvec3 p = v.absolutePosition(i);
                EXPECT_NEAR(p.x, mesh.points[3 * i], 1e-6);
                EXPECT_NEAR(p.y, mesh.points[3 * i + 1], 1e-6);
                EXPECT_NEAR(p.z, mesh.points[3 * i + 2], 1e-6);
            }
            ASSERT_EQ(v.cells.size(), 2u);
            EXPECT_EQ(v.cells.types[0], CellType::Hexahedron);
            EXPECT_EQ(v.cells.types[1], CellType::Tetra);
            const auto tet = v.cells.corners(1);
            EXPECT_EQ(std::vector<std::uint32_t>(tet.begin(), tet.end()), (std::vector<std::uint32_t>{4, 5, 6, 8}));
            EXPECT_EQ(v.skippedCells.total(), 1u); // the triangle
            const Field& t = field(v, "temp");
            ASSERT_EQ(t.values.size(), 9u);
            EXPECT_FLOAT_EQ(t.values[8], 12.0f);
            EXPECT_DOUBLE_EQ(t.stats.max, 12.0);
        }
}

TEST_F(LegacyVtkReaderTest, Version51Int32OffsetsAndKeepCellsFalse) {
    const SmallMesh mesh;
    for (bool binary : {false, true}) {
        std::string text = header("5.1", binary, "UNSTRUCTURED_GRID");
        text += "POINTS 9 float\n" + block(binary, mesh.points) +
                cellsSection("5.1", binary, mesh.cells, mesh.types, "vtktypeint32") + pointTemperature(binary, 9);
        const Volume v = read("u32.vtk", text);
        EXPECT_EQ(v.cells.size(), 2u);
        ReadOptions noCells;
        noCells.keepCells = false;
        const Volume w = read("u32.vtk", text, noCells);
        EXPECT_TRUE(w.cells.empty());
        EXPECT_EQ(w.skippedCells.total(), 1u);
        EXPECT_EQ(w.pointCount(), 9u);
    }
}

// Issue 20, defect 8: a file declaring hexahedra with 20 ids and wedges with 15 (quadratic cells written with
// linear type codes) was read silently, its mid-side nodes (value 0) riddling the preview with holes. Refused,
// naming the cell, the count and the type the writer meant; with the quadratic codes the file reads.
TEST_F(LegacyVtkReaderTest, Issue20LinearTypesWithQuadraticNodeCountsAreRefused) {
    std::string points = "POINTS 20 double\n";
    for (int i = 0; i < 20; ++i) points += std::to_string(i % 3) + " " + std::to_string((i / 3) % 3) + " " + std::to_string(i / 9) + "\n";
    std::string hex = "20";
    for (int i = 0; i < 20; ++i) hex += " " + std::to_string(i);
    std::string wedge = "15";
    for (int i = 0; i < 15; ++i) wedge += " " + std::to_string(i);
    auto file = [&](int hexType, int wedgeType) {
        return std::string("# vtk DataFile Version 3.0\nquadratic cells, linear codes\nASCII\nDATASET UNSTRUCTURED_GRID\n") +
               points + "CELLS 2 37\n" + hex + "\n" + wedge + "\nCELL_TYPES 2\n" + std::to_string(hexType) + "\n" +
               std::to_string(wedgeType) + "\n";
    };
    expectError("hex20.vtk", file(12, 26),
                "cell 0 lists 20 nodes, but a hexahedron (VTK type 12) has 8: quadratic cells written with a linear "
                "type code? (a 20-node quadratic hexahedron is type 25)");
    expectError("wedge15.vtk", file(25, 13),
                "cell 1 lists 15 nodes, but a wedge (VTK type 13) has 6: quadratic cells written with a linear type "
                "code? (a 15-node quadratic wedge is type 26)");
    const Volume v = read("quadratic.vtk", file(25, 26));
    ASSERT_EQ(v.cells.size(), 2u);
    EXPECT_EQ(v.cells.types[0], CellType::Hexahedron);
    EXPECT_EQ(v.cells.corners(0).size(), 8u);
    EXPECT_EQ(v.cells.types[1], CellType::Wedge);
}

TEST_F(LegacyVtkReaderTest, Version51MetadataBlocksAreSkipped) {
    const SmallMesh mesh;
    const std::string metadata = "METADATA\nINFORMATION 1\nNAME L2_NORM_RANGE LOCATION vtkDataArray\nDATA 2 0 1\n\n";
    for (bool binary : {false, true}) {
        std::string text = header("5.1", binary, "UNSTRUCTURED_GRID");
        text += "POINTS 9 float\n" + block(binary, mesh.points) + metadata;
        text += cellsSection("5.1", binary, mesh.cells, mesh.types);
        text += "POINT_DATA 9\nFIELD FieldData 1\nv 2 9 double\n" + block(binary, std::vector<double>(18, 2.0)) +
                "METADATA\nCOMPONENT_NAMES\na\nb\n\n";
        const Volume v = read("meta.vtk", text);
        EXPECT_EQ(v.pointCount(), 9u);
        EXPECT_EQ(v.cells.size(), 2u);
        EXPECT_FLOAT_EQ(field(v, "v_Magnitude").values[3], static_cast<float>(std::sqrt(8.0)));
        EXPECT_FLOAT_EQ(field(v, "v_1").values[3], 2.0f);
    }
}

TEST_F(LegacyVtkReaderTest, QuadraticTetraKeepsItsCorners) {
    SmallMesh mesh;
    mesh.points.resize(3 * 10);
    for (std::size_t i = 0; i < 10; ++i) {
        mesh.points[3 * i] = static_cast<float>(i % 2);
        mesh.points[3 * i + 1] = static_cast<float>(i / 2 % 2);
        mesh.points[3 * i + 2] = static_cast<float>(i / 4);
    }
    mesh.cells = {{0, 1, 2, 4, 3, 5, 6, 7, 8, 9}};
    mesh.types = {24};
    for (bool binary : {false, true}) {
        const Volume v = read("quadratic.vtk", smallUnstructured("4.2", binary, mesh));
        ASSERT_EQ(v.cells.size(), 1u);
        EXPECT_EQ(v.cells.types[0], CellType::Tetra);
        const auto c = v.cells.corners(0);
        EXPECT_EQ(std::vector<std::uint32_t>(c.begin(), c.end()), (std::vector<std::uint32_t>{0, 1, 2, 4}));
    }
    mesh.cells = {{0, 1, 2}};
    expectError("short_quadratic.vtk", smallUnstructured("4.2", false, mesh), "has 3 nodes, expected at least 4");
}

// Issue 17: a polyhedron's CELLS entry is its face stream (face count, then each face's corner count and
// corners), as VTK's legacy writer stores it in every version; prisms are plain cells of 10 and 12 nodes.
TEST_F(LegacyVtkReaderTest, Issue17PrismsAndPolyhedraInEveryVersion) {
    SmallMesh mesh; // the unit cube's corners 0..7, the apex 8; a pentagonal prism's corners 9..18
    for (int z = 0; z < 2; ++z)
        for (int k = 0; k < 5; ++k)
            mesh.points.insert(mesh.points.end(), {3.0f + float(std::cos(k * 1.2566)), float(std::sin(k * 1.2566)), float(z)});
    mesh.cells = {{6, 4, 0, 3, 2, 1, 4, 4, 5, 6, 7, 4, 0, 1, 5, 4, 4, 1, 2, 6, 5, 4, 2, 3, 7, 6, 4, 3, 0, 4, 7},
                  {9, 10, 11, 12, 13, 14, 15, 16, 17, 18},
                  {4, 5, 8},
                  {5, 4, 4, 5, 6, 7, 3, 4, 5, 8, 3, 5, 6, 8, 3, 6, 7, 8, 3, 7, 4, 8}};
    mesh.types = {42, 15, 5, 42}; // the cube, the prism, a triangle (skipped), the pyramid on the cube's top
    for (const std::string version : {"3.0", "4.2", "5.1"})
        for (bool binary : {false, true}) {
            SCOPED_TRACE(version + (binary ? " binary" : " ascii"));
            const Volume v = read("polyhedra.vtk", smallUnstructured(version, binary, mesh));
            ASSERT_EQ(v.cells.size(), 3u);
            EXPECT_EQ(v.cells.types[0], CellType::Polyhedron);
            EXPECT_EQ(v.cells.types[1], CellType::PentagonalPrism);
            EXPECT_EQ(v.cells.types[2], CellType::Polyhedron);
            // The points of a polyhedron: its distinct corners in the order they first appear.
            EXPECT_EQ(std::vector<std::uint32_t>(v.cells.corners(0).begin(), v.cells.corners(0).end()),
                      (std::vector<std::uint32_t>{0, 3, 2, 1, 4, 5, 6, 7}));
            EXPECT_EQ(std::vector<std::uint32_t>(v.cells.faces(0).begin(), v.cells.faces(0).end()),
                      (std::vector<std::uint32_t>(mesh.cells[0].begin() + 1, mesh.cells[0].end())));
            EXPECT_EQ(v.cells.corners(2).size(), 5u);
            EXPECT_EQ(v.cells.faces(2).size(), 4u + 4u * 4u + 1u);
            EXPECT_EQ(v.cells.corners(1).size(), 10u);
            EXPECT_TRUE(v.cells.faces(1).empty());
            EXPECT_EQ(v.skippedCells.describe(), "1 triangle (type 5)");
        }
}

TEST_F(LegacyVtkReaderTest, Issue17HandWrittenVersion51PolyhedronAndItsErrors) {
    const std::string text = "# vtk DataFile Version 5.1\n"
                             "a cube as a polyhedron and a hexagonal prism\n"
                             "ASCII\n"
                             "DATASET UNSTRUCTURED_GRID\n"
                             "POINTS 20 float\n"
                             "0 0 0  1 0 0  1 1 0  0 1 0  0 0 1  1 0 1  1 1 1  0 1 1\n"
                             "3 0 0  3.5 0.866 0  2.5 0.866 0  2 0 0  2.5 -0.866 0  3.5 -0.866 0\n"
                             "3 0 1  3.5 0.866 1  2.5 0.866 1  2 0 1  2.5 -0.866 1  3.5 -0.866 1\n"
                             "CELLS 3 43\n"
                             "OFFSETS vtktypeint64\n"
                             "0 31 43\n"
                             "CONNECTIVITY vtktypeint64\n"
                             "6 4 0 3 2 1 4 4 5 6 7 4 0 1 5 4 4 1 2 6 5 4 2 3 7 6 4 3 0 4 7\n"
                             "8 9 10 11 12 13 14 15 16 17 18 19\n"
                             "CELL_TYPES 2\n"
                             "42\n"
                             "16\n"
                             "POINT_DATA 20\n"
                             "SCALARS f float 1\n"
                             "LOOKUP_TABLE default\n"
                             "0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19\n";
    const Volume v = read("cube51.vtk", text);
    ASSERT_EQ(v.cells.size(), 2u);
    EXPECT_EQ(v.cells.types[0], CellType::Polyhedron);
    EXPECT_EQ(v.cells.faces(0).size(), 30u);
    EXPECT_EQ(v.cells.types[1], CellType::HexagonalPrism);
    EXPECT_EQ(v.cells.corners(1)[11], 19u);
    EXPECT_TRUE(v.skippedCells.empty());
    EXPECT_TRUE(v.warnings.empty());

    const std::size_t line = lineOf(text, "6 4 0 3 2 1");
    const std::string m = expectError("count.vtk", replaceOnce(text, "6 4 0 3 2 1", "7 4 0 3 2 1"),
                                      "cell 0 (polyhedron, VTK type 42) ends after 6 of its 7 faces");
    EXPECT_NE(m.find("line " + std::to_string(line)), std::string::npos) << m;
    expectError("few.vtk", replaceOnce(text, "6 4 0 3 2 1", "3 4 0 3 2 1"), "claims 3 faces, expected at least 4");
    expectError("two.vtk", replaceOnce(text, "4 4 5 6 7 4 0 1", "2 4 5 6 7 4 0 1"),
                "face 1 claims 2 corners, expected at least 3");
    expectError("point.vtk", replaceOnce(text, "4 4 5 6 7 4 0 1", "4 4 5 6 70 4 0 1"),
                "face 1 refers to point 70, but the file has 20 points");
    expectError("left.vtk", replaceOnce(replaceOnce(replaceOnce(text, "CELLS 3 43", "CELLS 3 44"), "0 31 43", "0 32 44"),
                                         "4 3 0 4 7\n", "4 3 0 4 7 0\n"),
                "has 1 values left over after its 6 faces");
    expectError("faces.vtk", replaceOnce(text, "CELL_TYPES 2", "FACES 1 31\nCELL_TYPES 2"),
                "FACES: a separate section of polyhedron faces is not supported");
}

TEST_F(LegacyVtkReaderTest, MixedCellTypesSkipNonVolumeCells) {
    SmallMesh mesh;
    mesh.cells = {{0}, {0, 1}, {4, 5, 8}, {0, 1, 2, 3}, {0, 1, 3, 4, 5, 7}, {0, 1, 2, 3, 8}, {0, 1, 2, 3, 4, 5, 6, 7},
                  {1, 2, 3, 8}};
    mesh.types = {1, 3, 5, 9, 13, 14, 11, 10}; // vertex, line, triangle, quad, wedge, pyramid, voxel, tetra
    for (bool binary : {false, true}) {
        const Volume v = read("mixed.vtk", smallUnstructured("3.0", binary, mesh));
        EXPECT_EQ(v.skippedCells.total(), 4u);
        EXPECT_EQ(v.skippedCells.describe(), "1 vertex (type 1), 1 line (type 3), 1 triangle (type 5), 1 quad (type 9)");
        ASSERT_EQ(v.cells.size(), 4u);
        EXPECT_EQ(v.cells.types[0], CellType::Wedge);
        EXPECT_EQ(v.cells.types[1], CellType::Pyramid);
        EXPECT_EQ(v.cells.types[2], CellType::Voxel);
        EXPECT_EQ(v.cells.types[3], CellType::Tetra);
        EXPECT_FALSE(v.warnings.empty());
    }
}

// ---- Attributes ------------------------------------------------------------------------------------------

TEST_F(LegacyVtkReaderTest, ScalarsVectorsNormalsTensorsAndTextureCoordinates) {
    for (bool binary : {false, true}) {
        std::vector<float> two(18), three(27), nine(81), tex(18);
        for (std::size_t i = 0; i < two.size(); ++i) two[i] = static_cast<float>(i % 2 ? 4 : 3);
        for (std::size_t i = 0; i < three.size(); ++i) three[i] = static_cast<float>(i % 3 == 2 ? 2 : 0);
        for (std::size_t i = 0; i < nine.size(); ++i) nine[i] = i % 9 == 0 ? 1.0f : 0.0f;
        for (std::size_t i = 0; i < tex.size(); ++i) tex[i] = 0.25f;
        const std::string attributes = "POINT_DATA 9\nSCALARS pair float 2\nLOOKUP_TABLE default\n" + block(binary, two) +
                                       "VECTORS velocity float\n" + block(binary, three) + "NORMALS n double\n" +
                                       block(binary, std::vector<double>(three.begin(), three.end())) +
                                       "TENSORS stress float\n" + block(binary, nine) +
                                       "TEXTURE_COORDINATES uv 2 float\n" + block(binary, tex) +
                                       "SCALARS noTable%20name int\n" + block(binary, std::vector<int>(9, -7));
        const Volume v = read("attributes.vtk", smallUnstructured("4.2", binary, {}, attributes));
        EXPECT_FLOAT_EQ(field(v, "pair_Magnitude").values[0], 5.0f);
        EXPECT_FLOAT_EQ(field(v, "pair_1").values[4], 4.0f);
        EXPECT_FLOAT_EQ(field(v, "velocity_Z").values[2], 2.0f);
        EXPECT_FLOAT_EQ(field(v, "velocity_Magnitude").values[2], 2.0f);
        EXPECT_FLOAT_EQ(field(v, "n_Z").values[8], 2.0f);
        EXPECT_FLOAT_EQ(field(v, "stress_Magnitude").values[1], 1.0f);
        EXPECT_FLOAT_EQ(field(v, "stress_8").values[1], 0.0f);
        EXPECT_FLOAT_EQ(field(v, "uv_0").values[1], 0.25f);
        EXPECT_FLOAT_EQ(field(v, "noTable name").values[1], -7.0f);
        EXPECT_EQ(field(v, "velocity_Z").array, "velocity");
        EXPECT_EQ(field(v, "velocity_Z").component, 2);
    }
}

TEST_F(LegacyVtkReaderTest, EveryNumericDataType) {
    struct Case {
        std::string type;
        double value;
        std::string binaryValue; // big-endian bytes of `value` in that type
    };
    auto be = [](auto v) {
        std::string s = block(true, std::vector<decltype(v)>{v});
        s.pop_back();
        return s;
    };
    const std::vector<Case> cases{
        {"unsigned_char", 200, be(std::uint8_t{200})},       {"char", -100, be(std::int8_t{-100})},
        {"unsigned_short", 60000, be(std::uint16_t{60000})}, {"short", -30000, be(std::int16_t{-30000})},
        {"unsigned_int", 4e9, be(std::uint32_t{4000000000u})}, {"int", -2e9, be(std::int32_t{-2000000000})},
        {"unsigned_long", 5e9, be(std::uint64_t{5000000000u})}, {"long", -5e9, be(std::int64_t{-5000000000})},
        {"float", 0.5, be(0.5f)},                            {"double", -0.25, be(-0.25)},
        {"vtkIdType", 123456, be(std::int32_t{123456})},      {"vtktypeint64", -7e9, be(std::int64_t{-7000000000})},
        {"vtktypeuint64", 9e9, be(std::uint64_t{9000000000u})}, {"vtktypeint8", -5, be(std::int8_t{-5})},
        {"vtktypeuint16", 65535, be(std::uint16_t{65535})},    {"vtktypefloat64", 1e-300, be(1e-300)},
    };
    const std::vector<float> pts{0, 0, 0};
    for (const Case& c : cases)
        for (bool binary : {false, true}) {
            SCOPED_TRACE(c.type + (binary ? " binary" : " ascii"));
            std::string text = header("4.2", binary, "POLYDATA") + "POINTS 1 float\n" + block(binary, pts) +
                               "POINT_DATA 1\nSCALARS s " + c.type + "\nLOOKUP_TABLE default\n";
            text += binary ? c.binaryValue + "\n" : formatValue(c.value) + "\n";
            const Volume v = read("type.vtk", text);
            EXPECT_FLOAT_EQ(field(v, "s").values[0], static_cast<float>(c.value));
        }
    expectError("bit.vtk",
                header("4.2", false, "POLYDATA") + "POINTS 1 float\n0 0 0\nPOINT_DATA 1\nSCALARS s bit\nLOOKUP_TABLE default\n1\n",
                "bit arrays are not supported");
    expectError("type.vtk", header("4.2", false, "POLYDATA") + "POINTS 1 quad\n0 0 0\n", "line 5: expected the data type");
}

TEST_F(LegacyVtkReaderTest, FieldDataArrays) {
    for (bool binary : {false, true}) {
        std::string strings = binary ? std::string("\xc3", 1) + "abc" + std::string("\xc0", 1) + "\n" : "abc\n\n";
        const std::string attributes =
            "POINT_DATA 9\nFIELD FieldData 5\ndensity 1 9 double\n" + block(binary, std::vector<double>(9, 0.125)) +
            "NULL_ARRAY\nmomentum 3 9 float\n" + block(binary, std::vector<float>(27, -1.0f)) +
            "labels 1 2 string\n" + strings + "short 1 4 int\n" + block(binary, std::vector<int>(4, 1));
        // The data set's own FIELD (before POINTS) is metadata and skipped.
        std::string text = smallUnstructured("3.0", binary, {}, attributes);
        text = replaceOnce(text, "POINTS 9", "FIELD FieldData 2\ntime 1 1 double\n" +
                                                 block(binary, std::vector<double>{3.5}) + "names 1 1 string\n" +
                                                 (binary ? std::string("\xc2", 1) + "hi\n" : std::string("hi\n")) +
                                                 "POINTS 9");
        const Volume v = read("field.vtk", text);
        EXPECT_FLOAT_EQ(field(v, "density").values[8], 0.125f);
        EXPECT_FLOAT_EQ(field(v, "momentum_Magnitude").values[0], static_cast<float>(std::sqrt(3.0)));
        EXPECT_FLOAT_EQ(field(v, "momentum_X").values[0], -1.0f);
        EXPECT_EQ(v.findField("short"), nullptr);
        EXPECT_EQ(v.findField("labels"), nullptr);
        EXPECT_EQ(v.findField("time"), nullptr);
        EXPECT_EQ(v.fields.size(), 5u); // density, momentum x 4
        const std::string all = [&] {
            std::string s;
            for (const std::string& w : v.warnings) s += w + "\n";
            return s;
        }();
        EXPECT_NE(all.find("'short' has 4 tuples"), std::string::npos) << all;
        EXPECT_NE(all.find("string array 'labels'"), std::string::npos) << all;
    }
}

TEST_F(LegacyVtkReaderTest, ColorScalarsAndLookupTables) {
    for (bool binary : {false, true}) {
        std::string colours = binary ? std::string(9 * 3, '\xff') + "\n" : block(false, std::vector<float>(27, 1.0f));
        std::string table = binary ? std::string(2 * 4, '\x10') + "\n" : block(false, std::vector<float>(8, 0.5f));
        const std::string attributes = "POINT_DATA 9\nSCALARS s float\nLOOKUP_TABLE mine\n" +
                                       block(binary, std::vector<float>(9, 2.0f)) + "LOOKUP_TABLE mine 2\n" + table +
                                       "COLOR_SCALARS rgb 3\n" + colours;
        const Volume v = read("colour.vtk", smallUnstructured("3.0", binary, {}, attributes));
        EXPECT_FLOAT_EQ(field(v, "s").values[0], 2.0f);
        EXPECT_FLOAT_EQ(field(v, "rgb_X").values[3], 1.0f);
    }
}

TEST_F(LegacyVtkReaderTest, CellDataOnlyBecomesCellCentres) {
    for (const std::string version : {"3.0", "5.1"})
        for (bool binary : {false, true}) {
            SCOPED_TRACE(version + (binary ? " binary" : " ascii"));
            // Three cells in the file: hexahedron, tetrahedron, triangle (skipped, its value dropped).
            const std::string attributes = "CELL_DATA 3\nSCALARS heat double\nLOOKUP_TABLE default\n" +
                                           block(binary, std::vector<double>{10, 20, 30}) + "VECTORS flow float\n" +
                                           block(binary, std::vector<float>{1, 0, 0, 0, 3, 4, 9, 9, 9});
            const Volume v = read("cells.vtk", smallUnstructured(version, binary, {}, attributes));
            ASSERT_EQ(v.pointCount(), 2u);
            EXPECT_TRUE(v.cells.empty());
            const glm::dvec3 hexCentre = v.absolutePosition(0), tetCentre = v.absolutePosition(1);
            EXPECT_NEAR(hexCentre.x, 0.5, 1e-6);
            EXPECT_NEAR(hexCentre.z, 0.5, 1e-6);
            EXPECT_NEAR(tetCentre.z, 1.25, 1e-6);
            EXPECT_NEAR(tetCentre.x, (0 + 1 + 1 + 0.5) / 4.0, 1e-6);
            EXPECT_FLOAT_EQ(field(v, "heat").values[0], 10.0f);
            EXPECT_FLOAT_EQ(field(v, "heat").values[1], 20.0f);
            EXPECT_FLOAT_EQ(field(v, "flow_Magnitude").values[1], 5.0f);
        }
}

TEST_F(LegacyVtkReaderTest, PointAndCellDataUsesPointDataAndWarns) {
    for (bool binary : {false, true}) {
        const std::string attributes = pointTemperature(binary, 9) + "CELL_DATA 3\nSCALARS heat double\n" +
                                       "LOOKUP_TABLE default\n" + block(binary, std::vector<double>{10, 20, 30});
        const Volume v = read("both.vtk", smallUnstructured("4.2", binary, {}, attributes));
        EXPECT_EQ(v.pointCount(), 9u);
        EXPECT_EQ(v.cells.size(), 2u);
        EXPECT_NE(v.findField("temp"), nullptr);
        EXPECT_EQ(v.findField("heat"), nullptr);
        EXPECT_TRUE(std::any_of(v.warnings.begin(), v.warnings.end(), [](const std::string& w) {
            return w.find("'heat'") != std::string::npos && w.find("point data") != std::string::npos;
        }));
    }
    expectError("cell_count.vtk",
                smallUnstructured("4.2", false, {}, "CELL_DATA 4\nSCALARS heat double\nLOOKUP_TABLE default\n1 2 3 4\n"),
                "CELL_DATA 4 does not match the 3 cells");
}

// ---- Structured data sets --------------------------------------------------------------------------------

TEST_F(LegacyVtkReaderTest, StructuredGridGeneratesHexahedra) {
    // 3 x 2 x 2 points, slightly bent.
    std::vector<float> pts;
    for (int k = 0; k < 2; ++k)
        for (int j = 0; j < 2; ++j)
            for (int i = 0; i < 3; ++i) {
                pts.push_back(static_cast<float>(i));
                pts.push_back(static_cast<float>(j) + 0.1f * static_cast<float>(i * i));
                pts.push_back(static_cast<float>(k));
            }
    for (const std::string version : {"2.0", "5.1"})
        for (bool binary : {false, true}) {
            const std::string text = header(version, binary, "STRUCTURED_GRID") + "DIMENSIONS 3 2 2\nPOINTS 12 float\n" +
                                     block(binary, pts, 3) + "POINT_DATA 12\nSCALARS idx int 1\nLOOKUP_TABLE default\n" +
                                     block(binary, std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11});
            const Volume v = read("sg.vtk", text);
            EXPECT_EQ(v.format, "legacy VTK " + version + " STRUCTURED_GRID (" + (binary ? "BINARY" : "ASCII") + ")");
            ASSERT_EQ(v.pointCount(), 12u);
            EXPECT_NEAR(v.absolutePosition(2).y, 0.4, 1e-6);
            ASSERT_EQ(v.cells.size(), 2u);
            EXPECT_EQ(v.cells.types[1], CellType::Hexahedron);
            const auto c = v.cells.corners(1);
            EXPECT_EQ(std::vector<std::uint32_t>(c.begin(), c.end()),
                      (std::vector<std::uint32_t>{1, 2, 5, 4, 7, 8, 11, 10}));
            EXPECT_FLOAT_EQ(field(v, "idx").values[11], 11.0f);

            ReadOptions noCells;
            noCells.keepCells = false;
            EXPECT_TRUE(read("sg.vtk", text, noCells).cells.empty());

            // Cell data only: the two hexahedra's centres.
            const std::string cellText = header(version, binary, "STRUCTURED_GRID") +
                                         "DIMENSIONS 3 2 2\nPOINTS 12 float\n" + block(binary, pts) +
                                         "CELL_DATA 2\nSCALARS c float\nLOOKUP_TABLE default\n" +
                                         block(binary, std::vector<float>{5, 6});
            const Volume w = read("sg_cells.vtk", cellText);
            ASSERT_EQ(w.pointCount(), 2u);
            EXPECT_NEAR(w.absolutePosition(1).x, 1.5, 1e-6);
            EXPECT_FLOAT_EQ(field(w, "c").values[1], 6.0f);
        }
    expectError("sg_count.vtk",
                header("3.0", false, "STRUCTURED_GRID") + "DIMENSIONS 3 2 2\nPOINTS 11 float\n" +
                    block(false, std::vector<float>(pts.begin(), pts.begin() + 33)),
                "line 6: POINTS has 11 points, but DIMENSIONS 3 2 2 need 12");
}

TEST_F(LegacyVtkReaderTest, FlatStructuredGridHasNoVolumeCells) {
    const std::string text = header("3.0", false, "STRUCTURED_GRID") + "DIMENSIONS 2 2 1\nPOINTS 4 float\n" +
                             "0 0 0 1 0 0 0 1 0 1 1 0\nCELL_DATA 1\nSCALARS c float\nLOOKUP_TABLE default\n7\n";
    const Volume v = read("flat.vtk", text);
    ASSERT_EQ(v.pointCount(), 1u); // the quad's centre
    EXPECT_NEAR(v.absolutePosition(0).x, 0.5, 1e-9);
    EXPECT_NEAR(v.absolutePosition(0).y, 0.5, 1e-9);
    EXPECT_EQ(v.skippedCells.total(), 1u);
}

TEST_F(LegacyVtkReaderTest, RectilinearGrid) {
    for (bool binary : {false, true}) {
        const std::string text = header("3.0", binary, "RECTILINEAR_GRID") + "DIMENSIONS 3 2 2\n" +
                                 "X_COORDINATES 3 float\n" + block(binary, std::vector<float>{0, 1, 3}) +
                                 "Y_COORDINATES 2 double\n" + block(binary, std::vector<double>{-1, 1}) +
                                 "Z_COORDINATES 2 int\n" + block(binary, std::vector<int>{10, 20}) +
                                 "POINT_DATA 12\nSCALARS s short\nLOOKUP_TABLE default\n" +
                                 block(binary, std::vector<std::int16_t>(12, -3));
        const Volume v = read("rg.vtk", text);
        EXPECT_EQ(v.format, std::string("legacy VTK 3.0 RECTILINEAR_GRID (") + (binary ? "BINARY" : "ASCII") + ")");
        ASSERT_EQ(v.pointCount(), 12u);
        EXPECT_NEAR(v.absolutePosition(2).x, 3.0, 1e-6);
        EXPECT_NEAR(v.absolutePosition(3).y, 1.0, 1e-6);
        EXPECT_NEAR(v.absolutePosition(11).z, 20.0, 1e-6);
        ASSERT_EQ(v.cells.size(), 2u);
        EXPECT_EQ(v.cells.types[0], CellType::Voxel);
        const auto c = v.cells.corners(0);
        EXPECT_EQ(std::vector<std::uint32_t>(c.begin(), c.end()), (std::vector<std::uint32_t>{0, 1, 3, 4, 6, 7, 9, 10}));
        EXPECT_FLOAT_EQ(field(v, "s").values[5], -3.0f);
    }
    expectError("rg_count.vtk",
                header("3.0", false, "RECTILINEAR_GRID") + "DIMENSIONS 3 2 2\nX_COORDINATES 2 float\n0 1\n" +
                    "Y_COORDINATES 2 float\n0 1\nZ_COORDINATES 2 float\n0 1\n",
                "line 6: X_COORDINATES has 2 values, but DIMENSIONS says 3");
    expectError("rg_nan.vtk",
                header("3.0", false, "RECTILINEAR_GRID") + "DIMENSIONS 2 1 1\nX_COORDINATES 2 float\n0\nnan\n",
                "line 8: X_COORDINATES value 1 is not finite");
}

TEST_F(LegacyVtkReaderTest, StructuredPoints) {
    for (const std::string spacing : {"SPACING", "ASPECT_RATIO"})
        for (bool binary : {false, true}) {
            const std::string text = header("2.0", binary, "STRUCTURED_POINTS") + "DIMENSIONS 4 3 2\nORIGIN 10 20 30\n" +
                                     spacing + " 0.5 2 1\nPOINT_DATA 24\nSCALARS density unsigned_char\n" +
                                     "LOOKUP_TABLE default\n" + [&] {
                                         std::vector<std::uint8_t> d(24);
                                         for (std::size_t i = 0; i < 24; ++i) d[i] = static_cast<std::uint8_t>(i * 10);
                                         return block(binary, d);
                                     }();
            const Volume v = read("sp.vtk", text);
            EXPECT_EQ(v.format, std::string("legacy VTK 2.0 STRUCTURED_POINTS (") + (binary ? "BINARY" : "ASCII") + ")");
            ASSERT_EQ(v.pointCount(), 24u);
            const glm::dvec3 last = v.absolutePosition(23);
            EXPECT_NEAR(last.x, 11.5, 1e-5);
            EXPECT_NEAR(last.y, 24.0, 1e-5);
            EXPECT_NEAR(last.z, 31.0, 1e-5);
            EXPECT_EQ(v.cells.size(), 3u * 2u * 1u);
            EXPECT_FLOAT_EQ(field(v, "density").values[23], 230.0f);
        }
    // A header alone may not make a billion points (with memory for them: issue 10 refuses first otherwise).
    setAvailableMemoryForTesting(std::numeric_limits<std::uint64_t>::max());
    expectError("sp_huge.vtk", header("3.0", false, "STRUCTURED_POINTS") + "DIMENSIONS 1000 1000 1000\n",
                "line 5: DIMENSIONS describe 1000000000 points but the file has no data");
    setAvailableMemoryForTesting(std::nullopt);
    expectError("sp_dims.vtk", header("3.0", false, "STRUCTURED_POINTS") + "DIMENSIONS 4 0 2\n", "line 5:");
    // Issue 20, defect 4: an absurd ORIGIN swallows the spacing, and every point was the same.
    expectError("sp_origin.vtk",
                header("3.0", false, "STRUCTURED_POINTS") + "DIMENSIONS 2 2 2\nORIGIN -6.9e152 0 0\nSPACING 1 1 1\n",
                "ORIGIN -6.9e+152 is so large against SPACING 1 that the grid's points coincide");
    expectError("sp_data.vtk",
                header("3.0", false, "STRUCTURED_POINTS") + "DIMENSIONS 100 100 100\nPOINT_DATA 1000000\n" +
                    "SCALARS s float\nLOOKUP_TABLE default\n1 2 3\n",
                "line 8: expected 1000000 values");
    expectError("sp_origin.vtk", header("3.0", false, "STRUCTURED_POINTS") + "DIMENSIONS 2 2 2\nORIGIN 0 nan 0\n",
                "line 6: ORIGIN is not finite");
}

TEST_F(LegacyVtkReaderTest, PolydataKeepsOnlyPoints) {
    for (const std::string version : {"3.0", "5.1"})
        for (bool binary : {false, true}) {
            std::string text = header(version, binary, "POLYDATA") + "POINTS 4 float\n" +
                               block(binary, std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1});
            if (version == "5.1")
                text += "POLYGONS 3 6\nOFFSETS vtktypeint64\n" + block(binary, std::vector<std::int64_t>{0, 3, 6}) +
                        "CONNECTIVITY vtktypeint64\n" + block(binary, std::vector<std::int64_t>{0, 1, 2, 0, 2, 3}) +
                        "LINES 2 2\nOFFSETS vtktypeint64\n" + block(binary, std::vector<std::int64_t>{0, 2}) +
                        "CONNECTIVITY vtktypeint64\n" + block(binary, std::vector<std::int64_t>{0, 3});
            else
                text += "POLYGONS 2 8\n" + block(binary, std::vector<std::int32_t>{3, 0, 1, 2, 3, 0, 2, 3}) +
                        "LINES 1 3\n" + block(binary, std::vector<std::int32_t>{2, 0, 3});
            text += "POINT_DATA 4\nSCALARS s float\nLOOKUP_TABLE default\n" +
                    block(binary, std::vector<float>{1, 2, 3, 4}) +
                    "CELL_DATA 3\nSCALARS c float\nLOOKUP_TABLE default\n" + block(binary, std::vector<float>{1, 2, 3});
            const Volume v = read("poly.vtk", text);
            EXPECT_EQ(v.pointCount(), 4u);
            EXPECT_TRUE(v.cells.empty());
            EXPECT_EQ(v.skippedCells.total(), 3u);
            EXPECT_FLOAT_EQ(field(v, "s").values[3], 4.0f);
            EXPECT_TRUE(std::any_of(v.warnings.begin(), v.warnings.end(),
                                    [](const std::string& w) { return w.find("polygons") != std::string::npos; }));
        }
}

// ---- Corrupted small files ------------------------------------------------------------------------------

TEST_F(LegacyVtkReaderTest, CorruptedAsciiNamesTheLine) {
    const std::string good = smallUnstructured("4.2", false);
    ASSERT_NO_THROW(read("good.vtk", good));
    const std::size_t pointsLine = lineOf(good, "POINTS");
    const std::size_t cellsLine = lineOf(good, "CELLS");
    const std::size_t typesLine = lineOf(good, "CELL_TYPES");

    expectError("magic.vtk", replaceOnce(good, "# vtk", "# VTK file"), "line 1: expected '# vtk DataFile Version");
    expectError("huge_points.vtk", replaceOnce(good, "POINTS 9", "POINTS 1000000000000"),
                "line " + std::to_string(pointsLine) + ":");
    expectError("big_points.vtk", replaceOnce(good, "POINTS 9", "POINTS 900000"),
                "line " + std::to_string(pointsLine) + ": expected 2700000 values for POINTS");
    expectError("negative_points.vtk", replaceOnce(good, "POINTS 9", "POINTS -9"),
                "line " + std::to_string(pointsLine) + ":");
    // The third coordinate line holds point 2: "1 1 0".
    expectError("text.vtk", replaceOnce(good, "\n1 1 0\n", "\n1 x1 0\n"),
                "line " + std::to_string(pointsLine + 3) + ": expected value 8 of 27 of POINTS");
    expectError("nan.vtk", replaceOnce(good, "\n1 1 0\n", "\n1 nan 0\n"),
                "line " + std::to_string(pointsLine + 3) + ": point 2 has a non-finite coordinate");
    expectError("index.vtk", replaceOnce(good, "4 4 5 6 8", "4 4 5 60 8"),
                "line " + std::to_string(cellsLine + 2) + ": cell 1 (tetra) refers to point 60, but the file has 9");
    expectError("type99.vtk", replaceOnce(good, "\n10\n5\n", "\n99\n5\n"),
                "line " + std::to_string(typesLine + 2) + ": cell 1 has unknown VTK cell type 99");
    expectError("type_count.vtk", replaceOnce(good, "CELL_TYPES 3", "CELL_TYPES 2"), "unknown keyword '5'");
    expectError("cells_size.vtk", replaceOnce(good, "CELLS 3 18", "CELLS 3 19"), "line");
    expectError("cells_count.vtk", replaceOnce(good, "CELLS 3 18", "CELLS 30 18"),
                "line " + std::to_string(cellsLine) + ": CELLS claims 30 cells in 18 values");
    expectError("keyword.vtk", replaceOnce(good, "CELL_TYPES", "CELL_TYPOS"),
                "line " + std::to_string(typesLine) + ": unknown keyword 'CELL_TYPOS'");
    expectError("wrong_dataset_keyword.vtk", replaceOnce(good, "CELLS 3", "DIMENSIONS 1 1 1\nCELLS 3"),
                "DIMENSIONS does not belong in a DATASET UNSTRUCTURED_GRID");
    expectError("no_types.vtk", good.substr(0, good.find("CELL_TYPES")), "CELLS has no CELL_TYPES");
    expectError("scalars_outside.vtk", replaceOnce(good, "POINT_DATA 9\n", ""), "outside a POINT_DATA");
    expectError("truncated_header.vtk", good.substr(0, good.find("DATASET") + 9), "line 4:");
    expectError("truncated_points.vtk", good.substr(0, good.find("POINTS") + 40), "values for POINTS (9 points x 3 coordinates) (at least 2 bytes each as text), but only 26 bytes remain");
    expectError("truncated_cells.vtk", good.substr(0, good.find("CELLS") + 30), "CELLS");
}

TEST_F(LegacyVtkReaderTest, CorruptedBinaryNamesTheByte) {
    const std::string good = smallUnstructured("3.0", true);
    ASSERT_NO_THROW(read("good.vtk", good));
    const std::size_t points = dataOffset(good, "POINTS 9");
    const std::size_t cells = dataOffset(good, "CELLS 3");
    const std::size_t types = dataOffset(good, "CELL_TYPES 3");
    expectError("truncated_points.vtk", good.substr(0, points + 50),
                "at byte " + std::to_string(points) + ": expected 27 values for POINTS");
    expectError("truncated_cells.vtk", good.substr(0, cells + 10),
                "at byte " + std::to_string(cells) + ": expected 18 values for CELLS");
    expectError("truncated_types.vtk", good.substr(0, types + 6), "at byte " + std::to_string(types));
    expectError("huge_points.vtk", replaceOnce(good, "POINTS 9", "POINTS 1000000000000"), "line 5:");
    {
        std::string bad = good;
        patchBigEndian<float>(bad, points + 4 * 7, std::numeric_limits<float>::infinity());
        expectError("inf.vtk", bad, "at byte " + std::to_string(points + 28) + ": point 2 has a non-finite");
    }
    {
        std::string bad = good;
        patchBigEndian<std::int32_t>(bad, cells + 4 * 11, 9); // tetra node 1 (5 -> 9)
        expectError("index.vtk", bad, "at byte " + std::to_string(cells + 44) + ": cell 1 (tetra) refers to point 9");
    }
    {
        std::string bad = good;
        patchBigEndian<std::int32_t>(bad, types + 8, 99);
        expectError("type99.vtk", bad, "at byte " + std::to_string(types + 8) + ": cell 2 has unknown VTK cell type 99");
    }
    // A keyword line must end before the binary block.
    expectError("junk.vtk", replaceOnce(good, "POINTS 9 float\n", "POINTS 9 float junk\n"), "before binary data");

    const std::string modern = smallUnstructured("5.1", true);
    ASSERT_NO_THROW(read("modern.vtk", modern));
    const std::size_t offsets = dataOffset(modern, "OFFSETS");
    const std::size_t connectivity = dataOffset(modern, "CONNECTIVITY");
    {
        std::string bad = modern;
        patchBigEndian<std::int64_t>(bad, offsets + 8 * 2, 3); // offsets 0 8 3 15
        expectError("offsets.vtk", bad, "at byte " + std::to_string(offsets + 16) + ": CELLS OFFSETS decrease");
    }
    {
        std::string bad = modern;
        patchBigEndian<std::int64_t>(bad, offsets + 8 * 3, 14);
        expectError("last_offset.vtk", bad, "the last of CELLS OFFSETS is 14");
    }
    {
        std::string bad = modern;
        patchBigEndian<std::int64_t>(bad, connectivity + 8 * 9, 12345);
        expectError("connectivity.vtk", bad,
                    "at byte " + std::to_string(connectivity + 72) + ": cell 1 (tetra) refers to point 12345");
    }
    expectError("no_offsets.vtk", replaceOnce(modern, "OFFSETS", "OFFSET"), "expected OFFSETS after CELLS");
    expectError("truncated_connectivity.vtk", modern.substr(0, connectivity + 20),
                "at byte " + std::to_string(connectivity) + ": expected 15 values for CELLS CONNECTIVITY");
}

// Every prefix of every small file either reads (a file cut after its last array) or throws an IoError that
// names the path and a line or byte; nothing else (no crash, no other exception, no huge allocation).
TEST_F(LegacyVtkReaderTest, EveryTruncationOfSmallFiles) {
    for (const std::string version : {"2.0", "4.2", "5.1"})
        for (bool binary : {false, true}) {
            const std::string good = smallUnstructured(version, binary);
            std::size_t errors = 0;
            for (std::size_t cut = 0; cut < good.size(); ++cut) {
                const auto path = m_dir / "prefix.vtk";
                const std::string prefix = good.substr(0, cut);
                std::vector<std::byte> bytes(reinterpret_cast<const std::byte*>(prefix.data()),
                                             reinterpret_cast<const std::byte*>(prefix.data()) + prefix.size());
                try {
                    (void)readLegacyVtk(FileBuffer::fromBytes(path, std::move(bytes)), {});
                } catch (const IoError& e) {
                    ++errors;
                    const std::string m = e.what();
                    ASSERT_TRUE(hasLocation(m) && m.find(path.string()) != std::string::npos)
                        << "cut " << cut << ": " << m;
                }
            }
            // Only cuts after the CELL_TYPES section (a valid file without point data) may read.
            EXPECT_GE(errors, good.find("POINT_DATA")) << version << (binary ? " binary" : " ascii");
        }
}

// Seeded random byte changes of the small files (text and binary, every version): only IoErrors naming the
// path and a line or byte may come out.
TEST_F(LegacyVtkReaderTest, RandomByteChangesOfSmallFiles) {
    std::mt19937 rng(7u);
    const char kText[] = "0123456789 .-+eE\nxnaNCELLSPOINTS";
    std::size_t errors = 0, reads = 0;
    for (const std::string version : {"2.0", "4.2", "5.1"})
        for (bool binary : {false, true}) {
            const std::string good = smallUnstructured(version, binary);
            for (int round = 0; round < 400; ++round) {
                std::string bad = good;
                const int changes = 1 + static_cast<int>(rng() % 3);
                for (int k = 0; k < changes; ++k) {
                    const std::size_t at = rng() % bad.size();
                    bad[at] = (rng() & 1) ? static_cast<char>(rng() & 0xff) : kText[rng() % (sizeof(kText) - 1)];
                }
                const auto path = m_dir / "changed.vtk";
                std::vector<std::byte> bytes(reinterpret_cast<const std::byte*>(bad.data()),
                                             reinterpret_cast<const std::byte*>(bad.data()) + bad.size());
                try {
                    (void)readLegacyVtk(FileBuffer::fromBytes(path, std::move(bytes)), {});
                    ++reads;
                } catch (const IoError& e) {
                    ++errors;
                    const std::string m = e.what();
                    ASSERT_TRUE(hasLocation(m) && m.find(path.string()) != std::string::npos) << m;
                }
            }
        }
    EXPECT_GT(errors, 0u);
    EXPECT_GT(reads, 0u);
}
