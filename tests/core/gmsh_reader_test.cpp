// SPDX-License-Identifier: BSD-3-Clause
#include "data/memory_budget.h"
#include "io/volume_reader.h"

#include "test_support.h"

#include <glm/geometric.hpp>

#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <random>

namespace slabcast {
namespace {

using test::scratchDir;
using test::writeFile;

// ---- a small MSH 4.1 writer, ASCII or binary in either byte order ----

enum class Encoding { Ascii, BinaryLittle, BinaryBig };

struct MshNode {
    std::uint64_t tag;
    glm::dvec3 p;
};
struct MshElementBlock {
    int dim = 3;
    int entity = 1;
    int type = 4;
    std::vector<std::pair<std::uint64_t, std::vector<std::uint64_t>>> elements; ///< element tag, node tags
};
struct MshNodeData {
    std::string name;
    double time = 0.0;
    int step = 0;
    int components = 1;
    std::vector<std::pair<std::int64_t, std::vector<double>>> entries;
};
struct MshSpec {
    std::vector<std::vector<MshNode>> nodeBlocks;
    std::vector<MshElementBlock> elementBlocks;
    std::vector<MshNodeData> data;
    bool entities = true;
    bool endNodes = true;
    std::optional<std::uint64_t> nodeCount; ///< overrides the $Nodes header's count
    std::string version = "4.1";
    std::string extraSections; ///< ASCII sections appended as they are
};

class MshWriter {
public:
    explicit MshWriter(Encoding e) : m_binary(e != Encoding::Ascii), m_big(e == Encoding::BinaryBig) {}

    void text(std::string_view t) { m_out += t; }
    void sizeT(std::uint64_t v) { m_binary ? raw(v) : word(std::to_string(v)); }
    void integer(std::int32_t v) { m_binary ? raw(v) : word(std::to_string(v)); }
    void real(double v) {
        if (m_binary) return raw(v);
        char buffer[40];
        std::snprintf(buffer, sizeof buffer, "%.17g", v);
        word(buffer);
    }
    /// End of a line of values: a newline in ASCII, nothing in binary.
    void endl() {
        if (!m_binary) m_out += '\n';
    }
    bool binary() const { return m_binary; }
    std::string take() { return std::move(m_out); }

private:
    void word(const std::string& w) {
        if (!m_out.empty() && m_out.back() != '\n') m_out += ' ';
        m_out += w;
    }
    template <class T> void raw(T v) {
        if (m_big != (std::endian::native == std::endian::big)) {
            unsigned char b[sizeof(T)];
            std::memcpy(b, &v, sizeof(T));
            for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
            std::memcpy(&v, b, sizeof(T));
        }
        m_out.append(reinterpret_cast<const char*>(&v), sizeof(T));
    }
    bool m_binary;
    bool m_big;
    std::string m_out;
};

std::string writeMsh(const MshSpec& spec, Encoding encoding) {
    MshWriter w(encoding);
    w.text("$MeshFormat\n" + spec.version + (w.binary() ? " 1 8\n" : " 0 8\n"));
    if (w.binary()) {
        w.integer(1);
        w.text("\n");
    }
    w.text("$EndMeshFormat\n");
    w.text("$PhysicalNames\n2\n3 1 \"fluid\"\n2 2 \"wall\"\n$EndPhysicalNames\n");
    if (spec.entities) {
        // One point, one curve, one surface, one volume; physical tags on the surface and the volume.
        w.text("$Entities\n");
        w.sizeT(1), w.sizeT(1), w.sizeT(1), w.sizeT(1), w.endl();
        w.integer(1), w.real(0), w.real(0), w.real(0), w.sizeT(0), w.endl();
        w.integer(1);
        for (double v : {0.0, 0.0, 0.0, 1.0, 0.0, 0.0}) w.real(v);
        w.sizeT(0), w.sizeT(2), w.integer(1), w.integer(-2), w.endl();
        w.integer(2);
        for (double v : {0.0, 0.0, 0.0, 1.0, 1.0, 0.0}) w.real(v);
        w.sizeT(1), w.integer(2), w.sizeT(1), w.integer(1), w.endl();
        w.integer(3);
        for (double v : {0.0, 0.0, -1.0, 2.0, 1.0, 2.0}) w.real(v);
        w.sizeT(1), w.integer(1), w.sizeT(1), w.integer(-2), w.endl();
        w.text(w.binary() ? "\n$EndEntities\n" : "$EndEntities\n");
    }
    std::size_t nodes = 0;
    std::uint64_t minTag = ~std::uint64_t{0}, maxTag = 0;
    for (const auto& b : spec.nodeBlocks)
        for (const MshNode& n : b) {
            ++nodes;
            minTag = std::min(minTag, n.tag);
            maxTag = std::max(maxTag, n.tag);
        }
    if (nodes == 0) minTag = maxTag = 0;
    w.text("$Nodes\n");
    w.sizeT(spec.nodeBlocks.size()), w.sizeT(spec.nodeCount.value_or(nodes)), w.sizeT(minTag), w.sizeT(maxTag), w.endl();
    for (const auto& b : spec.nodeBlocks) {
        w.integer(3), w.integer(3), w.integer(0), w.sizeT(b.size()), w.endl();
        for (const MshNode& n : b) w.sizeT(n.tag), w.endl();
        for (const MshNode& n : b) w.real(n.p.x), w.real(n.p.y), w.real(n.p.z), w.endl();
    }
    if (spec.endNodes) w.text(w.binary() ? "\n$EndNodes\n" : "$EndNodes\n");
    std::size_t elements = 0;
    for (const auto& b : spec.elementBlocks) elements += b.elements.size();
    w.text("$Elements\n");
    w.sizeT(spec.elementBlocks.size()), w.sizeT(elements), w.sizeT(1), w.sizeT(elements), w.endl();
    for (const auto& b : spec.elementBlocks) {
        w.integer(b.dim), w.integer(b.entity), w.integer(b.type), w.sizeT(b.elements.size()), w.endl();
        for (const auto& [tag, nodeTags] : b.elements) {
            w.sizeT(tag);
            for (std::uint64_t t : nodeTags) w.sizeT(t);
            w.endl();
        }
    }
    w.text(w.binary() ? "\n$EndElements\n" : "$EndElements\n");
    for (const MshNodeData& d : spec.data) {
        // The header is ASCII in binary files too.
        char time[40];
        std::snprintf(time, sizeof time, "%.17g", d.time);
        w.text("$NodeData\n1\n\"" + d.name + "\"\n1\n" + time + "\n3\n" + std::to_string(d.step) + "\n" +
               std::to_string(d.components) + "\n" + std::to_string(d.entries.size()) + "\n");
        for (const auto& [tag, values] : d.entries) {
            w.binary() ? w.integer(static_cast<std::int32_t>(tag)) : w.sizeT(static_cast<std::uint64_t>(tag));
            for (double v : values) w.real(v);
            w.endl();
        }
        w.text(w.binary() ? "\n$EndNodeData\n" : "$EndNodeData\n");
    }
    w.text(spec.extraSections);
    return w.take();
}

// ---- the test mesh: a hexahedron, a prism, a pyramid, a tetrahedron, a tet10, and surface elements ----

/// Node tags: sparse (7i + 3) for the first ones, beyond any dense table (2e9 + i) for the others.
std::uint64_t tagOf(std::size_t i) { return i < 10 ? 7 * i + 3 : 2000000000ull + i; }

std::vector<glm::dvec3> meshPoints() {
    std::vector<glm::dvec3> p = {
        {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}, // 0-7 cube
        {0.5, 0.5, 2},                                                                           // 8 apex
        {2, 0, 0}, {2, 0, 1},                                                                    // 9, 10 prism
        {0, 0, -1},                                                                              // 11 tet apex
    };
    // 12-17: the tet10's edge midpoints of (0, 3, 1, 11), in Gmsh's order 0-1, 1-2, 2-0, 3-0, 3-2, 3-1.
    const int corners[4] = {0, 3, 1, 11};
    const int edges[6][2] = {{0, 1}, {1, 2}, {2, 0}, {3, 0}, {3, 2}, {3, 1}};
    for (const auto& e : edges) p.push_back(0.5 * (p[static_cast<std::size_t>(corners[e[0]])] + p[static_cast<std::size_t>(corners[e[1]])]));
    return p;
}

double scalarAt(const glm::dvec3& p) { return p.x + 10 * p.y + 100 * p.z; }

MshSpec testMesh() {
    const std::vector<glm::dvec3> points = meshPoints();
    MshSpec spec;
    // Two node blocks, listed in a shuffled order so that tags and indices differ.
    std::vector<MshNode> a, b;
    for (std::size_t i = 0; i < points.size(); ++i) (i % 2 ? a : b).push_back({tagOf(i), points[i]});
    std::reverse(a.begin(), a.end());
    spec.nodeBlocks = {a, b};
    auto tags = [](std::initializer_list<int> indices) {
        std::vector<std::uint64_t> out;
        for (int i : indices) out.push_back(tagOf(static_cast<std::size_t>(i)));
        return out;
    };
    spec.elementBlocks = {
        {3, 1, 5, {{1, tags({0, 1, 2, 3, 4, 5, 6, 7})}}},         // hexahedron
        {3, 1, 6, {{2, tags({1, 9, 2, 5, 10, 6})}}},              // prism, Gmsh order
        {3, 1, 7, {{3, tags({4, 5, 6, 7, 8})}}},                  // pyramid on the cube's top
        {3, 1, 4, {{4, tags({0, 3, 1, 11})}}},                    // tetrahedron below
        {3, 1, 11, {{5, tags({0, 3, 1, 11, 12, 13, 14, 15, 16, 17})}}}, // tet10 on the same corners
        {2, 2, 2, {{6, tags({0, 1, 2})}, {7, tags({0, 2, 3})}}},   // surface triangles: skipped
        {1, 1, 1, {{8, tags({0, 1})}}},                           // a line: skipped
        {0, 1, 15, {{9, tags({0})}}},                             // a point: skipped
    };
    // Two time steps of a scalar (the last is kept) and a vector given at some nodes only.
    MshNodeData t0{"temperature", 0.0, 0, 1, {}}, t1{"temperature", 0.5, 1, 1, {}}, v{"velocity", 0.5, 1, 3, {}};
    for (std::size_t i = 0; i < points.size(); ++i) {
        t0.entries.push_back({static_cast<std::int64_t>(tagOf(i)), {-1.0}});
        t1.entries.push_back({static_cast<std::int64_t>(tagOf(i)), {scalarAt(points[i])}});
        if (i < 9) v.entries.push_back({static_cast<std::int64_t>(tagOf(i)), {points[i].x, points[i].y, -points[i].z}});
    }
    spec.data = {t0, t1, v};
    spec.extraSections = "$Comments\nanything $Nodes here is ignored\n$EndComments\n"
                         "$PartitionedEntities\n2\n0\n0 0 0 0\n$EndPartitionedEntities\n"
                         "$Periodic\n0\n$EndPeriodic\n"
                         "$ElementData\n1\n\"pressure\"\n1\n0\n3\n0\n1\n1\n1 5.0\n$EndElementData\n";
    return spec;
}

std::vector<std::byte> bytesOf(std::string_view s) {
    std::vector<std::byte> out(s.size());
    std::memcpy(out.data(), s.data(), s.size());
    return out;
}

Volume readText(const std::string& text, const std::string& name = "mesh.msh", ReadOptions options = {}) {
    return readGmsh(FileBuffer::fromBytes(name, bytesOf(text)), options);
}

/// Index of the point at `p`, or -1.
long findPoint(const Volume& v, const glm::dvec3& p) {
    for (std::size_t i = 0; i < v.pointCount(); ++i)
        if (glm::length(v.absolutePosition(i) - p) < 1e-6) return static_cast<long>(i);
    return -1;
}

void checkTestMesh(const Volume& v) {
    const std::vector<glm::dvec3> points = meshPoints();
    ASSERT_EQ(v.pointCount(), points.size());
    for (const glm::dvec3& p : points) EXPECT_GE(findPoint(v, p), 0) << p.x << " " << p.y << " " << p.z;
    EXPECT_EQ(v.skippedCells.total(), 4u); // two triangles, a line, a point
    EXPECT_EQ(v.skippedCells.byType.at({CellTypeScheme::Gmsh, 2}), 2u);
    EXPECT_EQ(v.skippedCells.byType.at({CellTypeScheme::Gmsh, 1}), 1u);
    EXPECT_EQ(v.skippedCells.byType.at({CellTypeScheme::Gmsh, 15}), 1u);
    ASSERT_EQ(v.cells.size(), 5u);
    const CellType types[5] = {CellType::Hexahedron, CellType::Wedge, CellType::Pyramid, CellType::Tetra, CellType::Tetra};
    // VTK's corner order: the prism's triangles swap their second and third corners.
    const std::vector<std::vector<int>> corners = {{0, 1, 2, 3, 4, 5, 6, 7}, {1, 2, 9, 5, 6, 10}, {4, 5, 6, 7, 8},
                                                   {0, 3, 1, 11}, {0, 3, 1, 11}};
    for (std::size_t c = 0; c < 5; ++c) {
        EXPECT_EQ(v.cells.types[c], types[c]) << c;
        const auto got = v.cells.corners(c);
        ASSERT_EQ(got.size(), corners[c].size()) << c;
        for (std::size_t k = 0; k < got.size(); ++k)
            EXPECT_LT(glm::length(v.absolutePosition(got[k]) - points[static_cast<std::size_t>(corners[c][k])]), 1e-6)
                << "cell " << c << " corner " << k;
    }
    // Orientations as VTK defines them: the tetra's and pyramid's base normals point to the apex, the wedge's
    // (0,1,2) normal points away from (3,4,5).
    auto baseNormalTowards = [&](std::size_t c, std::size_t apex) {
        const auto k = v.cells.corners(c);
        const glm::dvec3 p0 = v.absolutePosition(k[0]), p1 = v.absolutePosition(k[1]), p2 = v.absolutePosition(k[2]);
        return glm::dot(glm::cross(p1 - p0, p2 - p0), v.absolutePosition(k[apex]) - p0);
    };
    EXPECT_LT(baseNormalTowards(1, 3), 0.0) << "wedge";
    EXPECT_GT(baseNormalTowards(2, 4), 0.0) << "pyramid";
    EXPECT_GT(baseNormalTowards(3, 3), 0.0) << "tetra";

    const Field* t = v.findField("temperature");
    ASSERT_NE(t, nullptr);
    for (std::size_t i = 0; i < v.pointCount(); ++i)
        EXPECT_NEAR(t->values[i], scalarAt(v.absolutePosition(i)), 1e-4) << i; // the last step, not -1
    const Field* vx = v.findField("velocity_X");
    const Field* vz = v.findField("velocity_Z");
    const Field* vm = v.findField("velocity_Magnitude");
    ASSERT_TRUE(vx && vz && vm);
    const long apex = findPoint(v, points[8]);
    const long tetApex = findPoint(v, points[11]);
    EXPECT_FLOAT_EQ(vx->values[static_cast<std::size_t>(apex)], 0.5f);
    EXPECT_FLOAT_EQ(vz->values[static_cast<std::size_t>(apex)], -2.0f);
    EXPECT_FLOAT_EQ(vm->values[static_cast<std::size_t>(apex)], static_cast<float>(std::sqrt(0.5 * 0.5 * 2 + 4)));
    EXPECT_TRUE(std::isnan(vx->values[static_cast<std::size_t>(tetApex)])); // no value given there
    EXPECT_EQ(vx->stats.nanCount, points.size() - 9);

    auto warned = [&](std::string_view what) {
        return std::any_of(v.warnings.begin(), v.warnings.end(),
                           [&](const std::string& w) { return w.find(what) != std::string::npos; });
    };
    EXPECT_TRUE(warned("kept the last time step (step 1")) << "time steps";
    EXPECT_TRUE(warned("velocity': 9 of 18 nodes have no value")) << "partial data";
    EXPECT_TRUE(warned("$ElementData")) << "element data";
}

TEST(GmshReader, Ascii41MixedVolumeMesh) {
    const std::string text = writeMsh(testMesh(), Encoding::Ascii);
    const Volume v = readText(text);
    checkTestMesh(v);
    EXPECT_EQ(v.format, "Gmsh MSH 4.1 (ASCII)");
}

TEST(GmshReader, Binary41LittleEndian) {
    const Volume v = readText(writeMsh(testMesh(), Encoding::BinaryLittle));
    checkTestMesh(v);
    EXPECT_EQ(v.format, "Gmsh MSH 4.1 (binary, little-endian)");
}

TEST(GmshReader, Binary41BigEndian) {
    const Volume v = readText(writeMsh(testMesh(), Encoding::BinaryBig));
    checkTestMesh(v);
    EXPECT_EQ(v.format, "Gmsh MSH 4.1 (binary, big-endian)");
}

TEST(GmshReader, ReadVolumeSniffsAFileOnDisk) {
    const auto dir = scratchDir();
    for (Encoding e : {Encoding::Ascii, Encoding::BinaryLittle}) {
        const auto path = writeFile(dir / (e == Encoding::Ascii ? "ascii.msh" : "binary.msh"), writeMsh(testMesh(), e));
        EXPECT_EQ(sniffFormat(FileBuffer::read(path)), FileFormat::Gmsh);
        const Volume v = readVolume(path);
        EXPECT_EQ(v.sourcePath, path.string());
        checkTestMesh(v);
    }
}

TEST(GmshReader, KeepCellsFalseDropsTheCellsButCountsTheSkippedOnes) {
    ReadOptions options;
    options.keepCells = false;
    const Volume v = readText(writeMsh(testMesh(), Encoding::BinaryLittle), "mesh.msh", options);
    EXPECT_EQ(v.pointCount(), meshPoints().size());
    EXPECT_TRUE(v.cells.empty());
    EXPECT_EQ(v.skippedCells.total(), 4u);
}

TEST(GmshReader, WithoutEntitiesAndWithoutNodeData) {
    MshSpec spec = testMesh();
    spec.entities = false;
    spec.data.clear();
    spec.extraSections.clear();
    const Volume v = readText(writeMsh(spec, Encoding::Ascii));
    EXPECT_EQ(v.cells.size(), 5u);
    EXPECT_TRUE(v.fields.empty());
    // Only Volume::finalize()'s note about the skipped surface elements.
    ASSERT_EQ(v.warnings.size(), 1u);
    EXPECT_EQ(v.warnings[0], "skipped 4 cells that Slabcast does not keep: 1 line (Gmsh type 1), 2 triangles "
                             "(Gmsh type 2), 1 point (Gmsh type 15)");
}

TEST(GmshReader, ManyRandomTetrahedraInBothEncodings) {
    // A seeded random cloud of tetrahedra with random, sparse tags: the same volume from ASCII and binary.
    std::mt19937 rng(20240611);
    MshSpec spec;
    spec.entities = false;
    std::vector<MshNode> nodes;
    std::vector<std::uint64_t> tags;
    for (int i = 0; i < 500; ++i) {
        const std::uint64_t tag = 1 + (static_cast<std::uint64_t>(rng()) << 10 | static_cast<std::uint64_t>(i));
        tags.push_back(tag);
        nodes.push_back({tag, {rng() / 4294967296.0, rng() / 4294967296.0, rng() / 4294967296.0}});
    }
    spec.nodeBlocks = {nodes};
    MshElementBlock block;
    for (std::uint64_t e = 0; e < 1000; ++e) {
        std::vector<std::uint64_t> corners;
        for (int k = 0; k < 4; ++k) corners.push_back(tags[rng() % tags.size()]);
        block.elements.push_back({e + 1, corners});
    }
    spec.elementBlocks = {block};
    const Volume a = readText(writeMsh(spec, Encoding::Ascii));
    const Volume b = readText(writeMsh(spec, Encoding::BinaryLittle));
    ASSERT_EQ(a.pointCount(), 500u);
    ASSERT_EQ(a.cells.size(), 1000u);
    EXPECT_EQ(a.cells.connectivity, b.cells.connectivity);
    EXPECT_EQ(a.positions, b.positions);
    for (std::size_t k = 0; k < 4; ++k) // the first element's corners are the nodes its tags name
        EXPECT_LT(glm::length(a.absolutePosition(a.cells.corners(0)[k]) -
                              nodes[static_cast<std::size_t>(std::find(tags.begin(), tags.end(), block.elements[0].second[k]) - tags.begin())].p),
                  1e-6);
}

TEST(GmshReader, HigherOrderElementsKeepTheirCorners) {
    // hex20, hex27, prism15, prism18, pyramid13, pyramid14, tet20: corner nodes first, extra nodes anywhere.
    const std::vector<glm::dvec3> points = meshPoints();
    MshSpec spec;
    spec.entities = false;
    std::vector<MshNode> nodes;
    for (std::size_t i = 0; i < points.size(); ++i) nodes.push_back({i + 1, points[i]});
    spec.nodeBlocks = {nodes};
    auto filled = [](std::vector<std::uint64_t> corners, std::size_t n) {
        while (corners.size() < n) corners.push_back(13 + corners.size() % 5);
        return corners;
    };
    const std::vector<std::uint64_t> hex = {1, 2, 3, 4, 5, 6, 7, 8}, prism = {2, 10, 3, 6, 11, 7}, pyr = {5, 6, 7, 8, 9},
                                     tet = {1, 4, 2, 12};
    spec.elementBlocks = {{3, 1, 17, {{1, filled(hex, 20)}}},  {3, 1, 12, {{2, filled(hex, 27)}}},
                          {3, 1, 18, {{3, filled(prism, 15)}}}, {3, 1, 13, {{4, filled(prism, 18)}}},
                          {3, 1, 19, {{5, filled(pyr, 13)}}},   {3, 1, 14, {{6, filled(pyr, 14)}}},
                          {3, 1, 29, {{7, filled(tet, 20)}}},   {2, 1, 9, {{8, filled({1, 2, 3}, 6)}}}};
    for (Encoding e : {Encoding::Ascii, Encoding::BinaryBig}) {
        const Volume v = readText(writeMsh(spec, e));
        ASSERT_EQ(v.cells.size(), 7u);
        EXPECT_EQ(v.skippedCells.total(), 1u);
        const CellType types[7] = {CellType::Hexahedron, CellType::Hexahedron, CellType::Wedge, CellType::Wedge,
                                   CellType::Pyramid,    CellType::Pyramid,    CellType::Tetra};
        const std::vector<std::vector<std::uint64_t>> corners = {hex, hex, {2, 3, 10, 6, 7, 11}, {2, 3, 10, 6, 7, 11}, pyr, pyr, tet};
        for (std::size_t c = 0; c < 7; ++c) {
            EXPECT_EQ(v.cells.types[c], types[c]) << c;
            const auto got = v.cells.corners(c);
            ASSERT_EQ(got.size(), corners[c].size());
            for (std::size_t k = 0; k < got.size(); ++k)
                EXPECT_LT(glm::length(v.absolutePosition(got[k]) - points[corners[c][k] - 1]), 1e-6) << c << " " << k;
        }
    }
}

TEST(GmshReader, Ascii22IsRead) {
    const std::string text = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n"
                             "$PhysicalNames\n1\n3 1 \"fluid\"\n$EndPhysicalNames\n"
                             "$Nodes\n6\n10 0 0 0\n20 1 0 0\n30 0 1 0\n40 0 0 1\n50 1 1 1\n60 0 1 1\n$EndNodes\n"
                             "$Elements\n3\n1 4 2 1 1 10 20 30 40\n2 2 2 2 2 10 20 30\n3 6 2 1 1 10 20 30 40 50 60\n"
                             "$EndElements\n"
                             "$NodeData\n1\n\"p\"\n1\n0.0\n3\n0\n1\n6\n10 1\n20 2\n30 3\n40 4\n50 5\n60 6\n$EndNodeData\n";
    const Volume v = readText(text);
    EXPECT_EQ(v.format, "Gmsh MSH 2.2 (ASCII)");
    EXPECT_EQ(v.pointCount(), 6u);
    ASSERT_EQ(v.cells.size(), 2u);
    EXPECT_EQ(v.skippedCells.total(), 1u);
    EXPECT_EQ(v.cells.types[0], CellType::Tetra);
    EXPECT_EQ(v.cells.types[1], CellType::Wedge);
    const auto wedge = v.cells.corners(1);
    EXPECT_EQ(std::vector<std::uint32_t>(wedge.begin(), wedge.end()), (std::vector<std::uint32_t>{0, 2, 1, 3, 5, 4}));
    const Field* p = v.findField("p");
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(p->values, (std::vector<float>{1, 2, 3, 4, 5, 6}));
}

TEST(GmshReader, EmptyMeshIsAValidEmptyVolume) {
    MshSpec spec;
    spec.entities = false;
    const Volume v = readText(writeMsh(spec, Encoding::Ascii));
    EXPECT_EQ(v.pointCount(), 0u);
    EXPECT_TRUE(v.cells.empty());
}

// ---- bad input ----

/// Throws IoError naming the file and a line or byte offset (and `what`, when given).
void expectIoError(const std::string& bytes, const std::string& what = {}, bool viaReadVolume = true) {
    const auto path = scratchDir() / "bad.msh";
    writeFile(path, bytes);
    for (int via = 0; via < (viaReadVolume ? 2 : 1); ++via) {
        try {
            if (via == 0) (void)readGmsh(FileBuffer::read(path), {});
            else (void)readVolume(path);
            ADD_FAILURE() << "no IoError (" << (via ? "readVolume" : "readGmsh") << ")";
        } catch (const IoError& e) {
            const std::string message = e.what();
            if (via == 0 && std::getenv("SLABCAST_SHOW_ERRORS")) std::printf("    %s\n", message.c_str());
            EXPECT_NE(message.find(path.string()), std::string::npos) << message;
            EXPECT_TRUE(message.find(": line ") != std::string::npos || message.find(": at byte ") != std::string::npos)
                << message;
            if (!what.empty()) {
                EXPECT_NE(message.find(what), std::string::npos) << message;
            }
        } catch (const std::exception& e) {
            ADD_FAILURE() << "expected IoError, got " << e.what();
        }
    }
}

std::size_t offsetOf(const std::string& bytes, const std::string& what, std::size_t from = 0) {
    const auto at = bytes.find(what, from);
    EXPECT_NE(at, std::string::npos) << what;
    return at == std::string::npos ? 0 : at;
}

TEST(GmshReader, TruncatedFilesAreErrors) {
    for (Encoding e : {Encoding::Ascii, Encoding::BinaryLittle}) {
        SCOPED_TRACE(e == Encoding::Ascii ? "ASCII" : "binary");
        const std::string bytes = writeMsh(testMesh(), e);
        const std::size_t nodes = offsetOf(bytes, "$Nodes"), elements = offsetOf(bytes, "$Elements");
        const std::size_t data = offsetOf(bytes, "$NodeData");
        // Mid-header, in $Entities, mid-$Nodes (twice), mid-$Elements (twice), mid-$NodeData.
        for (std::size_t cut : {std::size_t{5}, std::size_t{20}, offsetOf(bytes, "$Entities") + 30, nodes + 20,
                                (nodes + elements) / 2, elements + 30, (elements + data) / 2, data + 40}) {
            SCOPED_TRACE("cut at byte " + std::to_string(cut));
            expectIoError(bytes.substr(0, cut));
        }
    }
}

TEST(GmshReader, HeaderCountsLargerThanTheFileAreRefused) {
    for (Encoding e : {Encoding::Ascii, Encoding::BinaryLittle}) {
        MshSpec spec = testMesh();
        spec.nodeCount = 1000000000000ull; // 10^12 nodes
        expectIoError(writeMsh(spec, e), "1000000000000");
        spec.nodeCount = 4000000000ull; // fits the index type, not the file (with memory to spare: issue 10)
        setAvailableMemoryForTesting(std::numeric_limits<std::uint64_t>::max());
        expectIoError(writeMsh(spec, e), "4000000000 nodes, more than the");
        setAvailableMemoryForTesting(std::nullopt);
        expectIoError(writeMsh(spec, e), "4000000000 nodes: not enough memory for 4,000,000,000 points");
    }
}

TEST(GmshReader, ElementWithAMissingNodeTagIsAnError) {
    for (Encoding e : {Encoding::Ascii, Encoding::BinaryLittle}) {
        MshSpec spec = testMesh();
        spec.elementBlocks[3].elements[0].second[2] = 999;
        expectIoError(writeMsh(spec, e), "element 4 refers to node tag 999, which $Nodes does not define");
    }
}

TEST(GmshReader, UnknownAndUnsupportedElementTypesAreErrors) {
    for (Encoding e : {Encoding::Ascii, Encoding::BinaryLittle}) {
        MshSpec spec = testMesh();
        spec.elementBlocks[0].type = 255;
        expectIoError(writeMsh(spec, e), "unknown Gmsh element type 255");
        spec.elementBlocks[0].type = 35;
        expectIoError(writeMsh(spec, e), "element type 35 (polyhedron) is not supported");
    }
}

TEST(GmshReader, NonNumericTextIsAnError) {
    const std::string bytes = writeMsh(testMesh(), Encoding::Ascii);
    std::string bad = bytes;
    const std::size_t at = offsetOf(bad, "\n", offsetOf(bad, "$Nodes") + 7) + 1; // the first block header
    bad.replace(at, 1, "x");
    expectIoError(bad, "expected the entity dimension (0 to 3) (an integer), found 'x");
    bad = bytes;
    bad.replace(offsetOf(bad, "0.5 0.5 2"), 3, "abc");
    expectIoError(bad, "expected a node's x coordinate (a number), found 'abc'");
    bad = "$MeshFormat\nfour 0 8\n$EndMeshFormat\n";
    expectIoError(bad, "expected the MSH version");
}

TEST(GmshReader, NonFiniteCoordinateIsAnError) {
    MshSpec spec = testMesh();
    spec.nodeBlocks[0][2].p.y = std::numeric_limits<double>::quiet_NaN();
    for (Encoding e : {Encoding::Ascii, Encoding::BinaryLittle})
        expectIoError(writeMsh(spec, e), "node tag " + std::to_string(spec.nodeBlocks[0][2].tag) + " has a non-finite coordinate");
}

TEST(GmshReader, MissingEndNodesIsAnError) {
    MshSpec spec = testMesh();
    spec.endNodes = false;
    expectIoError(writeMsh(spec, Encoding::Ascii), "expected $EndNodes, found '$Elements'");
    expectIoError(writeMsh(spec, Encoding::BinaryLittle), "expected $EndNodes");
}

TEST(GmshReader, DuplicateNodeTagIsAnError) {
    MshSpec spec = testMesh();
    spec.nodeBlocks[1][0].tag = spec.nodeBlocks[0][0].tag;
    expectIoError(writeMsh(spec, Encoding::BinaryLittle), "appears twice");
}

TEST(GmshReader, NodeDataForAMissingNodeIsAnError) {
    MshSpec spec = testMesh();
    spec.data[2].entries[0].first = 424242;
    expectIoError(writeMsh(spec, Encoding::Ascii), "node tag 424242");
}

TEST(GmshReader, OtherVersionsAreRefusedByName) {
    MshSpec spec = testMesh();
    spec.version = "4.0";
    expectIoError(writeMsh(spec, Encoding::Ascii), "MSH 4.0 is not supported");
    spec.version = "2.2";
    expectIoError(writeMsh(spec, Encoding::BinaryLittle), "binary MSH 2.2 files are not supported");
    spec.version = "3.0";
    expectIoError(writeMsh(spec, Encoding::Ascii), "MSH version 3.0 is not supported");
}

TEST(GmshReader, WrongByteOrderMarkAndDataSizeAreErrors) {
    std::string bytes = writeMsh(testMesh(), Encoding::BinaryLittle);
    std::string bad = bytes;
    bad[offsetOf(bad, "4.1 1 8\n") + 8] = '\x07';
    expectIoError(bad, "expected the integer 1");
    bad = bytes;
    bad[offsetOf(bad, "4.1 1 8\n") + 6] = '2';
    expectIoError(bad, "expected a data size of 4 or 8");
}

TEST(GmshReader, UnterminatedUnknownSectionIsAnError) {
    const std::string text = writeMsh(testMesh(), Encoding::Ascii) + "$Foo\n1 2 3\n";
    expectIoError(text, "the $Foo section has no $EndFoo line");
}

TEST(GmshReader, EmptyFileAndDirectoryAreErrors) {
    expectIoError("", "expected '$MeshFormat'", /*viaReadVolume=*/false); // readVolume: "the file is empty"
    EXPECT_THROW((void)readVolume(test::writeFile(scratchDir() / "empty.msh", "")), IoError);
    EXPECT_THROW((void)readVolume(scratchDir()), IoError);
}

} // namespace
} // namespace slabcast
