// SPDX-License-Identifier: BSD-3-Clause
#include "io/volume_reader.h"

#include "test_support.h"

#include <glm/geometric.hpp>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

using namespace slabcast;
using slabcast::test::readFileBytes;
using slabcast::test::scratchDir;
using slabcast::test::writeFile;

namespace {

// ---- a small PLOT3D writer for the tests ----

struct Spec {
    bool markers = false;
    std::endian order = std::endian::big;
    bool doublePrecision = false;
    bool iblank = false;
    bool multiGrid = false; // a leading grid count (and, here, two grids)

    std::string name() const {
        return std::string(markers ? "markers" : "plain") + (order == std::endian::big ? "-be" : "-le") +
               (doublePrecision ? "-f64" : "-f32") + (iblank ? "-iblank" : "") + (multiGrid ? "-multi" : "-single");
    }
};

struct TestGrid {
    int ni = 0, nj = 0, nk = 0;
    std::vector<double> x, y, z;
    std::vector<std::int32_t> iblank;
    std::vector<double> q[5]; // density, momentum x/y/z, stagnation energy
    std::size_t points() const { return std::size_t(ni) * nj * nk; }
    std::size_t cells() const { return std::size_t(ni - 1) * (nj - 1) * (nk - 1); }
};

/// A curvilinear grid with values from raw mt19937 draws (exactly representable in float).
TestGrid makeGrid(int ni, int nj, int nk, std::uint32_t seed, bool withBlanks) {
    std::mt19937 rng(seed);
    TestGrid g;
    g.ni = ni, g.nj = nj, g.nk = nk;
    const std::size_t n = g.points();
    for (int k = 0; k < nk; ++k)
        for (int j = 0; j < nj; ++j)
            for (int i = 0; i < ni; ++i) {
                const double r = 1.0 + i * 0.5 + double(rng() % 64) / 1024.0;
                const double theta = j * 0.25;
                g.x.push_back(r * std::cos(theta) + seed); // offset grids so that their points differ
                g.y.push_back(r * std::sin(theta));
                g.z.push_back(k * 0.75 + double(rng() % 64) / 4096.0);
            }
    for (std::size_t p = 0; p < n; ++p) {
        g.iblank.push_back(withBlanks && (rng() % 5 == 0) ? 0 : ((rng() % 3 == 0) ? -2 : 1));
        g.q[0].push_back(0.25 + double(rng() % 4096) / 1024.0);
        for (int c = 1; c <= 3; ++c) g.q[c].push_back(double(int(rng() % 2048) - 1024) / 512.0);
        g.q[4].push_back(2.0 + double(rng() % 8192) / 256.0);
    }
    return g;
}

class Writer {
public:
    explicit Writer(const Spec& s) : m_spec(s) {}

    void putInt(std::int32_t v) { put(v); }
    void putReal(double v) {
        if (m_spec.doublePrecision) put(v);
        else put(static_cast<float>(v));
    }
    /// Starts a record: a placeholder marker when the spec has markers.
    void begin() {
        m_recordStart = m_bytes.size();
        if (m_spec.markers) putInt(0);
    }
    void end() {
        if (!m_spec.markers) return;
        const std::int32_t length = std::int32_t(m_bytes.size() - m_recordStart - 4);
        std::int32_t v = m_spec.order == std::endian::native ? length : byteSwapped(length);
        std::memcpy(m_bytes.data() + m_recordStart, &v, 4);
        putInt(length);
    }
    std::string bytes() const { return m_bytes; }

private:
    template <class T> void put(T v) {
        if (m_spec.order != std::endian::native) v = byteSwapped(v);
        char raw[sizeof(T)];
        std::memcpy(raw, &v, sizeof(T));
        m_bytes.append(raw, sizeof(T));
    }
    Spec m_spec;
    std::string m_bytes;
    std::size_t m_recordStart = 0;
};

void writeHeader(Writer& w, const Spec& s, const std::vector<TestGrid>& grids) {
    if (s.multiGrid) {
        w.begin();
        w.putInt(std::int32_t(grids.size()));
        w.end();
    }
    w.begin();
    for (const TestGrid& g : grids) {
        w.putInt(g.ni);
        w.putInt(g.nj);
        w.putInt(g.nk);
    }
    w.end();
}

std::string gridBytes(const Spec& s, const std::vector<TestGrid>& grids) {
    Writer w(s);
    writeHeader(w, s, grids);
    for (const TestGrid& g : grids) {
        w.begin();
        for (double v : g.x) w.putReal(v);
        for (double v : g.y) w.putReal(v);
        for (double v : g.z) w.putReal(v);
        if (s.iblank)
            for (std::int32_t v : g.iblank) w.putInt(v);
        w.end();
    }
    return w.bytes();
}

std::string solutionBytes(const Spec& s, const std::vector<TestGrid>& grids) {
    Writer w(s);
    writeHeader(w, s, grids);
    for (const TestGrid& g : grids) {
        w.begin();
        for (double v : {2.5, 10.0, 1.5e6, 0.125}) w.putReal(v);
        w.end();
        w.begin();
        for (int c = 0; c < 5; ++c)
            for (double v : g.q[c]) w.putReal(v);
        w.end();
    }
    return w.bytes();
}

std::vector<TestGrid> gridsFor(const Spec& s) {
    std::vector<TestGrid> grids{makeGrid(5, 4, 3, 11, s.iblank)};
    if (s.multiGrid) grids.push_back(makeGrid(3, 6, 2, 29, s.iblank));
    return grids;
}

/// The PLOT3D set of a spec in `dir`: NAMExyz.bin + NAMEq.bin.
std::filesystem::path writeSet(const std::filesystem::path& dir, const std::string& name, const Spec& s,
                               const std::vector<TestGrid>& grids) {
    writeFile(dir / (name + "q.bin"), solutionBytes(s, grids));
    return writeFile(dir / (name + "xyz.bin"), gridBytes(s, grids));
}

Volume read(const std::filesystem::path& path, const ReadOptions& options = {}) {
    return readPlot3d(FileBuffer::read(path), options);
}

/// Asserts that reading throws an IoError naming `path` and a byte offset, and whose message contains `part`.
void expectIoError(const std::function<void()>& f, const std::filesystem::path& path, const std::string& part) {
    try {
        f();
        ADD_FAILURE() << "no IoError for " << path << " (expected one mentioning '" << part << "')";
    } catch (const IoError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find(path.string()), std::string::npos) << m;
        EXPECT_NE(m.find("at byte "), std::string::npos) << m;
        EXPECT_NE(m.find(part), std::string::npos) << m;
    }
}

double roundToFloat(double v, bool doublePrecision) { return doublePrecision ? v : double(float(v)); }

/// Checks a volume against the grids it was written from.
void expectMatches(const Volume& v, const Spec& s, const std::vector<TestGrid>& grids) {
    std::size_t expectedPoints = 0, expectedCells = 0;
    std::vector<double> density, momentumX, pressure, temperature, speed;
    std::vector<glm::dvec3> pts;
    for (const TestGrid& g : grids) {
        for (std::size_t p = 0; p < g.points(); ++p) {
            if (s.iblank && g.iblank[p] == 0) continue;
            ++expectedPoints;
            pts.push_back({g.x[p], g.y[p], g.z[p]});
            double q[5];
            for (int c = 0; c < 5; ++c) q[c] = roundToFloat(g.q[c][p], s.doublePrecision);
            density.push_back(q[0]);
            momentumX.push_back(q[1]);
            const double u = q[1] / q[0], vv = q[2] / q[0], w = q[3] / q[0];
            const double p2 = 0.4 * (q[4] - 0.5 * q[0] * (u * u + vv * vv + w * w));
            pressure.push_back(p2);
            temperature.push_back(p2 / q[0]);
            speed.push_back(std::sqrt(u * u + vv * vv + w * w));
        }
        const int ni = g.ni, nj = g.nj;
        for (int k = 0; k + 1 < g.nk; ++k)
            for (int j = 0; j + 1 < g.nj; ++j)
                for (int i = 0; i + 1 < g.ni; ++i) {
                    bool blanked = false;
                    for (int dk = 0; dk < 2; ++dk)
                        for (int dj = 0; dj < 2; ++dj)
                            for (int di = 0; di < 2; ++di)
                                blanked |= s.iblank && g.iblank[(i + di) + (j + dj) * ni + (k + dk) * ni * nj] == 0;
                    expectedCells += blanked ? 0 : 1;
                }
    }
    ASSERT_EQ(v.pointCount(), expectedPoints);
    EXPECT_EQ(v.cells.size(), expectedCells);
    for (std::size_t p = 0; p < expectedPoints; ++p) {
        const glm::dvec3 a = v.absolutePosition(p);
        const double tol = 1e-5 * (1.0 + glm::length(pts[p]));
        ASSERT_NEAR(a.x, pts[p].x, tol) << "point " << p;
        ASSERT_NEAR(a.y, pts[p].y, tol) << "point " << p;
        ASSERT_NEAR(a.z, pts[p].z, tol) << "point " << p;
    }
    const Field* d = v.findField("Density");
    const Field* mx = v.findField("Momentum_X");
    const Field* pr = v.findField("Pressure");
    const Field* t = v.findField("Temperature");
    const Field* vm = v.findField("VelocityMagnitude");
    ASSERT_TRUE(d && mx && pr && t && vm && v.findField("StagnationEnergy") && v.findField("Momentum_Magnitude") &&
                v.findField("Velocity_Z"));
    for (std::size_t p = 0; p < expectedPoints; ++p) {
        ASSERT_EQ(d->values[p], float(density[p])) << "point " << p;
        ASSERT_EQ(mx->values[p], float(momentumX[p])) << "point " << p;
        ASSERT_NEAR(pr->values[p], pressure[p], 1e-5 * (1 + std::abs(pressure[p]))) << "point " << p;
        ASSERT_NEAR(t->values[p], temperature[p], 1e-5 * (1 + std::abs(temperature[p]))) << "point " << p;
        ASSERT_NEAR(vm->values[p], speed[p], 1e-5 * (1 + speed[p])) << "point " << p;
    }
}

std::vector<Spec> allSpecs() {
    std::vector<Spec> out;
    for (bool markers : {false, true})
        for (std::endian order : {std::endian::big, std::endian::little})
            for (bool dbl : {false, true})
                for (bool iblank : {false, true})
                    for (bool multi : {false, true}) out.push_back({markers, order, dbl, iblank, multi});
    return out;
}

} // namespace

// ---- real data ----

TEST(Plot3dReader, BluntFinGridAndSolution) {
    SLABCAST_REQUIRE_DATA(xyz, "bluntfin/bluntfinxyz.bin");
    const Volume v = read(xyz);
    EXPECT_EQ(v.pointCount(), 40960u);
    EXPECT_EQ(v.cells.size(), 37479u);
    for (std::size_t c = 0; c < v.cells.size(); c += 997) EXPECT_EQ(v.cells.types[c], CellType::Hexahedron);
    EXPECT_NE(v.format.find("big-endian"), std::string::npos) << v.format;
    EXPECT_NE(v.format.find("float32"), std::string::npos) << v.format;
    EXPECT_NE(v.format.find("40x32x32"), std::string::npos) << v.format;
    EXPECT_NE(v.format.find("Mach 2.95"), std::string::npos) << v.format;

    const Field* density = v.findField("Density");
    const Field* energy = v.findField("StagnationEnergy");
    ASSERT_TRUE(density && energy);
    // data/README.md: density 0.19..4.98, stagnation energy 0.77..25.2.
    EXPECT_NEAR(density->stats.min, 0.19, 0.005);
    EXPECT_NEAR(density->stats.max, 4.98, 0.005);
    EXPECT_NEAR(energy->stats.min, 0.77, 0.005);
    EXPECT_NEAR(energy->stats.max, 25.2, 0.05);
    for (const char* name : {"Momentum_Magnitude", "Momentum_X", "Momentum_Y", "Momentum_Z", "Pressure",
                             "Temperature", "VelocityMagnitude", "Velocity_X"}) {
        const Field* f = v.findField(name);
        ASSERT_TRUE(f) << name;
        EXPECT_EQ(f->stats.nanCount + f->stats.infCount, 0u) << name;
    }
    // Plausible physics: positive pressure and temperature, and a free stream at Mach 2.95: with the
    // PLOT3D normalisation (free-stream speed of sound 1) the fastest flow is about 2.95.
    EXPECT_GT(v.findField("Pressure")->stats.min, 0.0);
    EXPECT_GT(v.findField("Temperature")->stats.min, 0.0);
    EXPECT_EQ(v.findField("Velocity_Magnitude"), nullptr) << "listed twice: it is VelocityMagnitude";
    EXPECT_NEAR(v.findField("VelocityMagnitude")->stats.max, 2.95, 0.3);
    // Trailing bytes of bluntfinq.bin are reported, not fatal.
    bool trailing = false;
    for (const std::string& w : v.warnings) trailing |= w.find("484 bytes") != std::string::npos;
    EXPECT_TRUE(trailing);
}

TEST(Plot3dReader, BluntFinDensityMatchesTetrahedralVtu) {
    SLABCAST_REQUIRE_DATA(xyz, "bluntfin/bluntfinxyz.bin");
    SLABCAST_REQUIRE_DATA(vtu, "bluntfin/bluntfin_tets.vtu");
    Volume tets;
    try {
        tets = readVtkXml(FileBuffer::read(vtu), {});
    } catch (const IoError& e) {
        if (std::string(e.what()).find("reader not written yet") != std::string::npos)
            GTEST_SKIP() << "the VTK XML reader is not written yet";
        throw;
    }
    const Volume v = read(xyz);
    ASSERT_EQ(tets.pointCount(), v.pointCount());
    const Field* a = v.findField("Density");
    const Field* b = tets.findField("Density");
    ASSERT_TRUE(a && b);
    for (std::size_t p = 0; p < v.pointCount(); ++p) {
        ASSERT_EQ(a->values[p], b->values[p]) << "point " << p;
        ASSERT_NEAR(glm::length(v.absolutePosition(p) - tets.absolutePosition(p)), 0.0, 1e-4) << "point " << p;
    }
}

TEST(Plot3dReader, BluntFinSniffedAndReadThroughReadVolume) {
    SLABCAST_REQUIRE_DATA(xyz, "bluntfin/bluntfinxyz.bin");
    SLABCAST_REQUIRE_DATA(q, "bluntfin/bluntfinq.bin");
    EXPECT_TRUE(looksLikePlot3dGrid(FileBuffer::read(xyz)));
    EXPECT_EQ(sniffFormat(FileBuffer::read(xyz)), FileFormat::Plot3d);
    const Volume v = readVolume(xyz);
    EXPECT_EQ(v.pointCount(), 40960u);
    ReadOptions noCells;
    noCells.keepCells = false;
    const Volume pointsOnly = read(xyz, noCells);
    EXPECT_EQ(pointsOnly.pointCount(), 40960u);
    EXPECT_TRUE(pointsOnly.cells.empty());
    // The solution opened by mistake: told to open the grid.
    expectIoError([&] { read(q); }, q, "open its grid");
}

TEST(Plot3dReader, BluntFinExplicitSolutionOption) {
    SLABCAST_REQUIRE_DATA(xyz, "bluntfin/bluntfinxyz.bin");
    SLABCAST_REQUIRE_DATA(q, "bluntfin/bluntfinq.bin");
    // Copied under another name, so that no sibling is found: the option is needed.
    const auto dir = scratchDir();
    const auto grid = writeFile(dir / "fin.grid", readFileBytes(xyz));
    const Volume alone = read(grid);
    EXPECT_EQ(alone.pointCount(), 40960u);
    EXPECT_TRUE(alone.fields.empty());
    bool warned = false;
    for (const std::string& w : alone.warnings) warned |= w.find("no PLOT3D solution") != std::string::npos;
    EXPECT_TRUE(warned);
    ReadOptions options;
    options.plot3dSolution = q;
    EXPECT_NE(read(grid, options).findField("Density"), nullptr);
    options.plot3dSolution = dir / "missing.q";
    EXPECT_THROW(read(grid, options), IoError);
}

TEST(Plot3dReader, BluntFinCorruptedVariants) {
    SLABCAST_REQUIRE_DATA(xyz, "bluntfin/bluntfinxyz.bin");
    SLABCAST_REQUIRE_DATA(q, "bluntfin/bluntfinq.bin");
    const std::string grid = readFileBytes(xyz), solution = readFileBytes(q);
    const auto dir = scratchDir();
    // Truncated grid: mid-header, right after the header, mid-data, one byte short.
    for (std::size_t cut : {std::size_t(6), std::size_t(12), std::size_t(1000), grid.size() / 2, grid.size() - 1}) {
        SCOPED_TRACE(cut);
        const auto p = writeFile(dir / ("cutxyz" + std::to_string(cut) + ".bin"), grid.substr(0, cut));
        expectIoError([&] { read(p); }, p, cut < 12 ? "header" : "expected");
    }
    // Truncated solution: mid-header, mid-data. The sibling is found through the option.
    for (std::size_t cut : {std::size_t(8), std::size_t(20), std::size_t(5000), solution.size() / 2}) {
        SCOPED_TRACE(cut);
        const auto qp = writeFile(dir / ("cut" + std::to_string(cut) + ".q"), solution.substr(0, cut));
        ReadOptions options;
        options.plot3dSolution = qp;
        expectIoError([&] { read(xyz, options); }, qp, "");
    }
    // Header claiming 10^6 x 10^6 x 10^6 points: refused before anything is allocated.
    {
        std::string huge = grid;
        const std::int32_t million = byteSwapped(std::int32_t(1000000)); // big-endian on a little-endian host
        static_assert(std::endian::native == std::endian::little);
        for (int c = 0; c < 3; ++c) std::memcpy(huge.data() + 4 * c, &million, 4);
        const auto p = writeFile(dir / "hugexyz.bin", huge);
        expectIoError([&] { read(p); }, p, "1000000x1000000x1000000");
        EXPECT_FALSE(looksLikePlot3dGrid(FileBuffer::read(p)));
    }
    // Solution dimensions that are not the grid's.
    {
        std::string other = solution;
        const std::int32_t dim = byteSwapped(std::int32_t(20));
        std::memcpy(other.data(), &dim, 4);
        const auto qp = writeFile(dir / "other.q", other);
        ReadOptions options;
        options.plot3dSolution = qp;
        expectIoError([&] { read(xyz, options); }, qp, "20x32x32");
    }
    // NaN coordinate: named by grid, i, j, k and byte.
    {
        std::string nan = grid;
        const float value = byteSwapped(std::numeric_limits<float>::quiet_NaN());
        std::memcpy(nan.data() + 12 + 4 * (1 + 40), &value, 4); // x of point (1, 1, 0)
        const auto p = writeFile(dir / "nanxyz.bin", nan);
        expectIoError([&] { read(p); }, p, "(1, 1, 0)");
        expectIoError([&] { read(p); }, p, "at byte 176");
    }
    // Empty file and a directory.
    {
        const auto p = writeFile(dir / "emptyxyz.bin", "");
        EXPECT_FALSE(looksLikePlot3dGrid(FileBuffer::read(p)));
        expectIoError([&] { read(p); }, p, "empty");
        EXPECT_THROW(read(dir), IoError);
    }
    // Trailing bytes on the grid are tolerated (with a warning).
    {
        const auto p = writeFile(dir / "paddedxyz.bin", grid + std::string(100, '\0'));
        const Volume v = read(p, ReadOptions{q, false});
        EXPECT_EQ(v.pointCount(), 40960u);
    }
}

// ---- written files: every encoding ----

TEST(Plot3dReader, EveryLayoutCombination) {
    const auto dir = scratchDir();
    for (const Spec& s : allSpecs()) {
        SCOPED_TRACE(s.name());
        const auto grids = gridsFor(s);
        const auto path = writeSet(dir, s.name(), s, grids);
        EXPECT_TRUE(looksLikePlot3dGrid(FileBuffer::read(path)));
        const Volume v = read(path);
        expectMatches(v, s, grids);
        EXPECT_NE(v.format.find(s.order == std::endian::big ? "big-endian" : "little-endian"), std::string::npos)
            << v.format;
        EXPECT_NE(v.format.find(s.doublePrecision ? "float64" : "float32"), std::string::npos) << v.format;
        EXPECT_NE(v.format.find(s.iblank ? ", IBLANK" : "no IBLANK"), std::string::npos) << v.format;
        EXPECT_NE(v.format.find(s.markers ? "Fortran records" : "no record markers"), std::string::npos) << v.format;
        EXPECT_NE(v.format.find("Mach 2.5"), std::string::npos) << v.format;
        EXPECT_TRUE(v.findField("Velocity_X") != nullptr);
    }
}

TEST(Plot3dReader, MultiGridCellsAreOffset) {
    Spec s;
    s.multiGrid = true;
    const auto grids = gridsFor(s);
    const auto path = writeSet(scratchDir(), "two", s, grids);
    const Volume v = read(path);
    ASSERT_EQ(v.cells.size(), grids[0].cells() + grids[1].cells());
    // First cell of the second grid: VTK's hexahedron order, offset by the first grid's points.
    const std::uint32_t base = std::uint32_t(grids[0].points());
    const std::uint32_t ni = 3, nij = 18;
    const auto c = v.cells.corners(grids[0].cells());
    const std::vector<std::uint32_t> expected{base,       base + 1,       base + 1 + ni,       base + ni,
                                              base + nij, base + nij + 1, base + nij + 1 + ni, base + nij + ni};
    EXPECT_EQ(std::vector<std::uint32_t>(c.begin(), c.end()), expected);
    for (std::uint32_t corner : v.cells.corners(v.cells.size() - 1)) EXPECT_LT(corner, v.pointCount());
}

TEST(Plot3dReader, IblankZeroPointsLeftOutWithTheirCells) {
    Spec s;
    s.iblank = true;
    std::vector<TestGrid> grids{makeGrid(4, 4, 4, 5, false)};
    for (auto& b : grids[0].iblank) b = 1;
    grids[0].iblank[0] = 0;  // a corner point: one cell
    grids[0].iblank[21] = 0; // interior (1, 1, 1): eight cells
    grids[0].iblank[22] = -3; // a donor-grid number: kept
    const auto path = writeSet(scratchDir(), "blank", s, grids);
    const Volume v = read(path);
    EXPECT_EQ(v.pointCount(), 62u);
    EXPECT_EQ(v.cells.size(), 27u - 8u); // cell (0,0,0) is among the eight of point (1,1,1)
    bool warned = false;
    for (const std::string& w : v.warnings) warned |= w.find("2 of 64 points are blanked") != std::string::npos;
    EXPECT_TRUE(warned);
    // Every point blanked: an empty, valid volume.
    for (auto& b : grids[0].iblank) b = 0;
    const Volume none = read(writeSet(scratchDir(), "allblank", s, grids));
    EXPECT_EQ(none.pointCount(), 0u);
    EXPECT_TRUE(none.cells.empty());
}

TEST(Plot3dReader, SiblingSolutionNames) {
    const auto dir = scratchDir();
    Spec s;
    const auto grids = gridsFor(s);
    // name.xyz -> name.q
    writeFile(dir / "wing.xyz", gridBytes(s, grids));
    writeFile(dir / "wing.q", solutionBytes(s, grids));
    EXPECT_NE(read(dir / "wing.xyz").findField("Density"), nullptr);
    // upper case: CASE.XYZ -> CASE.Q
    writeFile(dir / "CASE.XYZ", gridBytes(s, grids));
    writeFile(dir / "CASE.Q", solutionBytes(s, grids));
    EXPECT_NE(read(dir / "CASE.XYZ").findField("Density"), nullptr);
    // grid.x -> grid.q
    writeFile(dir / "grid.x", gridBytes(s, grids));
    writeFile(dir / "grid.q", solutionBytes(s, grids));
    EXPECT_NE(read(dir / "grid.x").findField("Density"), nullptr);
    // no sibling: grid alone, with a warning
    const Volume alone = read(writeFile(dir / "lonelyxyz.bin", gridBytes(s, grids)));
    EXPECT_TRUE(alone.fields.empty());
    EXPECT_EQ(alone.pointCount(), grids[0].points());
    ASSERT_FALSE(alone.warnings.empty());
    EXPECT_NE(alone.warnings[0].find("lonelyq.bin"), std::string::npos) << alone.warnings[0];
}

TEST(Plot3dReader, SolutionWithOtherPrecisionOrGridCountIsAccepted) {
    // Some writers put the grid count in the q file only, or write the q file in double.
    const auto dir = scratchDir();
    Spec gridSpec;
    Spec qSpec;
    qSpec.multiGrid = true;
    qSpec.doublePrecision = true;
    const std::vector<TestGrid> grids{makeGrid(5, 4, 3, 11, false)};
    writeFile(dir / "mixedxyz.bin", gridBytes(gridSpec, grids));
    writeFile(dir / "mixedq.bin", solutionBytes(qSpec, grids));
    const Volume v = read(dir / "mixedxyz.bin");
    ASSERT_NE(v.findField("Density"), nullptr);
    EXPECT_EQ(v.findField("Density")->values[3], float(grids[0].q[0][3]));
}

TEST(Plot3dReader, WrittenCorruptions) {
    const auto dir = scratchDir();
    for (const Spec& s : {Spec{false, std::endian::big, false, false, false}, Spec{true, std::endian::little, true, true, true}}) {
        SCOPED_TRACE(s.name());
        const auto grids = gridsFor(s);
        const std::string grid = gridBytes(s, grids), solution = solutionBytes(s, grids);
        // Grid truncated at every 7th byte: always an IoError with the path and an offset, never a crash.
        for (std::size_t cut = 0; cut < grid.size(); cut += 7) {
            const auto p = writeFile(dir / ("t" + s.name() + "xyz.bin"), grid.substr(0, cut));
            std::filesystem::remove(dir / ("t" + s.name() + "q.bin"));
            expectIoError([&] { read(p); }, p, cut == 0 ? "empty" : "");
        }
        // Solution truncated at every 11th byte.
        const auto gp = writeFile(dir / (s.name() + "xyz.bin"), grid);
        for (std::size_t cut = 1; cut < solution.size(); cut += 11) {
            const auto qp = writeFile(dir / (s.name() + "q.bin"), solution.substr(0, cut));
            expectIoError([&] { read(gp); }, qp, "");
        }
        // Solution for other dimensions.
        std::vector<TestGrid> other = grids;
        other[0] = makeGrid(4, 4, 3, 11, s.iblank);
        const auto qp = writeFile(dir / (s.name() + "q.bin"), solutionBytes(s, other));
        expectIoError([&] { read(gp); }, qp, "4x4x3");
    }
    // A Fortran record marker that disagrees with the data.
    {
        Spec s{true, std::endian::big, false, false, false};
        std::string grid = gridBytes(s, gridsFor(s));
        grid[grid.size() - 1] ^= 0x10; // closing marker of the coordinate record
        const auto p = writeFile(dir / "badmarkerxyz.bin", grid);
        expectIoError([&] { read(p); }, p, "record marker");
    }
    // Non-positive dimensions.
    {
        Spec s;
        std::vector<TestGrid> grids = gridsFor(s);
        std::string grid = gridBytes(s, grids);
        const std::int32_t zero = 0;
        std::memcpy(grid.data() + 4, &zero, 4);
        const auto p = writeFile(dir / "zeroxyz.bin", grid);
        EXPECT_FALSE(looksLikePlot3dGrid(FileBuffer::read(p)));
        expectIoError([&] { read(p); }, p, "not a PLOT3D");
    }
}

// Issue 20, defect 5: a grid with IBLANK and no record markers, cut short, read as a grid without IBLANK and
// trailing bytes. It is refused now, at every cut; zero padding after a grid without IBLANK stays accepted.
TEST(Plot3dReader, Issue20TruncatedIblankGridIsRefused) {
    const auto dir = scratchDir();
    for (std::endian order : {std::endian::big, std::endian::little})
        for (bool dbl : {false, true})
            for (bool multi : {false, true}) {
                const Spec s{false, order, dbl, true, multi};
                SCOPED_TRACE(s.name());
                const auto grids = gridsFor(s);
                const std::string grid = gridBytes(s, grids);
                const auto gp = writeFile(dir / (s.name() + "xyz.bin"), grid);
                writeFile(dir / (s.name() + "q.bin"), solutionBytes(s, grids));
                expectMatches(read(gp), s, grids); // whole: read with its IBLANK
                for (std::size_t cut : {std::size_t(1), std::size_t(100), grid.size() / 10}) {
                    const auto p = writeFile(dir / (s.name() + "xyz.bin"), grid.substr(0, grid.size() - cut));
                    expectIoError([&] { read(p); }, p, "short of a grid with IBLANK");
                }
                // Every 7th cut: a single grid is refused by itself; a multi-grid file cut short can read as one
                // grid of other dimensions (its grid count taken for a dimension), which its solution refuses.
                if (!multi) std::filesystem::remove(dir / (s.name() + "q.bin"));
                for (std::size_t cut = 1; cut < grid.size(); cut += 7) {
                    SCOPED_TRACE(cut);
                    const auto p = writeFile(dir / (s.name() + "xyz.bin"), grid.substr(0, cut));
                    try {
                        const Volume v = read(p);
                        // Accepted only where the cut leaves zeros, as padding would (IBLANK 0 values): said so.
                        ASSERT_FALSE(v.warnings.empty());
                        EXPECT_NE(v.warnings.back().find("zero bytes after the grid ignored"), std::string::npos)
                            << v.warnings.back();
                    } catch (const IoError& e) {
                        EXPECT_NE(std::string(e.what()).find(dir.string() + "/" + s.name()), std::string::npos);
                        EXPECT_NE(std::string(e.what()).find("at byte "), std::string::npos) << e.what();
                    }
                }
            }
    // Zero padding after a grid without IBLANK: accepted, as before.
    const Spec plain;
    const auto grids = gridsFor(plain);
    const auto padded = writeFile(dir / "paddedxyz.bin", gridBytes(plain, grids) + std::string(16, '\0'));
    writeFile(dir / "paddedq.bin", solutionBytes(plain, grids));
    const Volume v = read(padded);
    expectMatches(v, plain, grids);
    ASSERT_FALSE(v.warnings.empty());
    EXPECT_EQ(v.warnings.back(), "the grid file: 16 zero bytes after the grid ignored (padding, or an IBLANK array cut "
                                 "at its start?)");
    // Other bytes there are refused: they may be an IBLANK or a next grid cut short.
    const auto garbage = writeFile(dir / "paddedxyz.bin", gridBytes(plain, grids) + std::string(16, '\1'));
    expectIoError([&] { read(garbage); }, garbage, "short of a grid with IBLANK");
}

TEST(Plot3dReader, Issue20TruncatedBluntFinWithIblankIsRefused) {
    SLABCAST_REQUIRE_DATA(xyz, "bluntfin/bluntfinxyz.bin");
    // bluntfin (big-endian float32, no markers, 40,960 points) with an IBLANK of ones appended, then cut.
    std::string bytes = readFileBytes(xyz);
    ASSERT_EQ(bytes.size(), 12u + 12u * 40960u);
    for (int p = 0; p < 40960; ++p) bytes += std::string("\0\0\0\1", 4);
    const auto dir = scratchDir();
    const auto whole = writeFile(dir / "blankedxyz.bin", bytes);
    const Volume v = read(whole);
    EXPECT_EQ(v.pointCount(), 40960u);
    EXPECT_NE(v.format.find(", IBLANK"), std::string::npos) << v.format;
    for (std::size_t cut : {std::size_t(1), std::size_t(100), bytes.size() / 10}) {
        const auto p = writeFile(dir / "blankedxyz.bin", bytes.substr(0, bytes.size() - cut));
        expectIoError([&] { read(p); }, p, "short of a grid with IBLANK");
    }
}

TEST(Plot3dReader, SniffingRejectsTextAndOtherBinaries) {
    const auto dir = scratchDir();
    auto sniff = [&](const std::string& name, const std::string& bytes) {
        return looksLikePlot3dGrid(FileBuffer::read(writeFile(dir / name, bytes)));
    };
    EXPECT_FALSE(sniff("points.csv", "x,y,z,density\n0,0,0,1\n1,0,0,2\n0,1,0,3\n0,0,1,4\n"));
    EXPECT_FALSE(sniff("legacy.vtk", "# vtk DataFile Version 3.0\nfoo\nBINARY\nDATASET UNSTRUCTURED_GRID\n"));
    EXPECT_FALSE(sniff("short.bin", std::string("\0\0\0\1", 4)));
    EXPECT_FALSE(sniff("zeros.bin", std::string(4096, '\0')));
    EXPECT_FALSE(sniff("png.bin", std::string("\x89PNG\r\n\x1a\n", 8) + std::string(200, '\x7f')));
    std::mt19937 rng(7);
    std::string noise;
    for (int i = 0; i < 65536; ++i) noise.push_back(char(rng() & 0xff));
    EXPECT_FALSE(sniff("noise.bin", noise));
    // ASCII PLOT3D: not supported, said so.
    const auto ascii = writeFile(dir / "asciixyz.txt", "2 2 2\n0 1 0 1 0 1 0 1\n0 0 1 1 0 0 1 1\n0 0 0 0 1 1 1 1\n");
    EXPECT_FALSE(looksLikePlot3dGrid(FileBuffer::read(ascii)));
    expectIoError([&] { read(ascii); }, ascii, "ASCII PLOT3D");
    // A grid with trailing bytes is still a grid; one with more padding than data is not.
    Spec s;
    const std::string grid = gridBytes(s, gridsFor(s));
    EXPECT_TRUE(sniff("paddedxyz.bin", grid + std::string(16, '\0')));
    EXPECT_FALSE(sniff("mostlypaddingxyz.bin", grid + std::string(grid.size() * 2, '\0')));
}

TEST(Plot3dReader, RandomByteMutationsGiveAVolumeOrAnIoError) {
    // Seeded raw draws: overwrite 1-4 bytes of a grid or its solution; reading must succeed or throw IoError.
    const auto dir = scratchDir();
    std::mt19937 rng(2024);
    for (const Spec& s : {Spec{true, std::endian::little, false, true, true}, Spec{false, std::endian::big, true, false, true}}) {
        const auto grids = gridsFor(s);
        const std::string grid = gridBytes(s, grids), solution = solutionBytes(s, grids);
        int ok = 0, failed = 0;
        for (int round = 0; round < 300; ++round) {
            std::string g = grid, q = solution;
            std::string& target = (rng() & 1) ? g : q;
            // Mostly the headers, where the structure is decided.
            const std::size_t span = (rng() & 1) ? std::min<std::size_t>(target.size(), 48) : target.size();
            for (std::uint32_t k = 0, n = 1 + rng() % 4; k < n; ++k) target[rng() % span] = char(rng() & 0xff);
            writeFile(dir / "mq.bin", q);
            const auto p = writeFile(dir / "mxyz.bin", g);
            try {
                const Volume v = read(p);
                for (std::size_t c = 0; c < v.cells.size(); ++c)
                    for (std::uint32_t corner : v.cells.corners(c)) ASSERT_LT(corner, v.pointCount());
                ++ok;
            } catch (const IoError& e) {
                EXPECT_NE(std::string(e.what()).find("at byte "), std::string::npos) << e.what();
                ++failed;
            }
        }
        EXPECT_GT(ok, 0);
        EXPECT_GT(failed, 0);
    }
}
