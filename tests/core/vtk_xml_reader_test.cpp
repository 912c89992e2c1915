// SPDX-License-Identifier: BSD-3-Clause
#include "data/error.h"
#include "io/codec.h"
#include "io/file_buffer.h"
#include "io/volume_reader.h"
#include "io/vtk_xml_reader.h"
#include "io/vtk_xml_writer.h"
#include "test_support.h"

#include <sys/resource.h>

#include <bit>
#include <cmath>
#include <csignal>
#include <cstring>
#include <limits>
#include <random>
#include <tuple>

using namespace slabcast;
using slabcast::test::readFileBytes;
using slabcast::test::scratchDir;
using slabcast::test::writeFile;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool contains(const std::string& haystack, std::string_view needle) {
    return haystack.find(needle) != std::string::npos;
}

/// Reads a file that must fail; checks that the message names the path and a byte offset or line.
std::string expectIoError(const std::filesystem::path& path, const ReadOptions& options = {}) {
    try {
        (void)readVolume(path, options);
    } catch (const IoError& e) {
        const std::string m = e.what();
        EXPECT_TRUE(contains(m, path.string())) << m;
        EXPECT_TRUE(contains(m, "at byte ") || contains(m, ": line ")) << m;
        return m;
    } catch (const std::exception& e) {
        ADD_FAILURE() << "expected IoError, got " << e.what();
        return {};
    }
    ADD_FAILURE() << "expected IoError for " << path;
    return {};
}

std::string replaceOnce(std::string s, std::string_view from, std::string_view to) {
    const auto at = s.find(from);
    EXPECT_NE(at, std::string::npos) << "'" << from << "' not found";
    if (at != std::string::npos) s.replace(at, from.size(), to);
    return s;
}

std::vector<std::byte> toBytes(std::string_view s) {
    std::vector<std::byte> b(s.size());
    std::memcpy(b.data(), s.data(), s.size());
    return b;
}

/// Twelve points far from the origin, one cell of every kept type, fields with NaN, a vector array and
/// a name that needs XML escaping.
Volume makeSmallVolume() {
    Volume v;
    std::vector<glm::dvec3> p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},   {0, 0, 1},     {1, 0, 1},
                                 {1, 1, 1}, {0, 1, 1}, {2, 0, 0}, {2, 1, 0.5}, {2.5, 0.5, 1}, {0.5, 0.5, 2}};
    for (auto& q : p)
        q = q * 0.125 + glm::dvec3(1000.25, -20.5, 3.0);
    v.setPositions(p);
    std::vector<float> temperature = {300, 301, 302, float(kNaN), 304, 305, 306, 307, 308, 309, 310, -1e-30f};
    v.addField("temperature", temperature);
    std::vector<double> velocity;
    for (int i = 0; i < 12; ++i)
        velocity.insert(velocity.end(), {double(i), -0.5 * i, 1e6});
    v.addArray("velocity", 3, velocity);
    v.addField("a&b <\"c\">", std::vector<float>(12, 1.5f));
    const std::uint32_t hex[] = {0, 1, 2, 3, 4, 5, 6, 7}, tet[] = {1, 8, 2, 5}, wedge[] = {1, 8, 2, 5, 10, 6},
                        pyramid[] = {4, 5, 6, 7, 11}, voxel[] = {0, 1, 3, 2, 4, 5, 7, 6};
    v.cells.add(CellType::Hexahedron, hex);
    v.cells.add(CellType::Tetra, tet);
    v.cells.add(CellType::Wedge, wedge);
    v.cells.add(CellType::Pyramid, pyramid);
    v.cells.add(CellType::Voxel, voxel);
    v.finalize();
    return v;
}

void expectSameFloats(const std::vector<float>& a, const std::vector<float>& b, const std::string& what) {
    ASSERT_EQ(a.size(), b.size()) << what;
    for (std::size_t i = 0; i < a.size(); ++i) {
        if (std::isnan(a[i]))
            EXPECT_TRUE(std::isnan(b[i])) << what << " value " << i;
        else
            EXPECT_EQ(a[i], b[i]) << what << " value " << i;
    }
}

void expectSameVolume(const Volume& a, const Volume& b, double tolerance) {
    ASSERT_EQ(a.pointCount(), b.pointCount());
    for (std::size_t i = 0; i < a.pointCount(); ++i) {
        const glm::dvec3 pa = a.absolutePosition(i), pb = b.absolutePosition(i);
        EXPECT_NEAR(pa.x, pb.x, tolerance) << "point " << i;
        EXPECT_NEAR(pa.y, pb.y, tolerance) << "point " << i;
        EXPECT_NEAR(pa.z, pb.z, tolerance) << "point " << i;
    }
    ASSERT_EQ(a.fields.size(), b.fields.size());
    for (std::size_t f = 0; f < a.fields.size(); ++f) {
        EXPECT_EQ(a.fields[f].name, b.fields[f].name);
        expectSameFloats(a.fields[f].values, b.fields[f].values, a.fields[f].name);
    }
    EXPECT_EQ(a.cells.types, b.cells.types);
    EXPECT_EQ(a.cells.offsets, b.cells.offsets);
    EXPECT_EQ(a.cells.connectivity, b.cells.connectivity);
    EXPECT_EQ(a.cells.faceOffsets, b.cells.faceOffsets);
    EXPECT_EQ(a.cells.faceStream, b.cells.faceStream);
}

/// Issue 17: a pentagonal and a hexagonal prism, a hexahedron, and two polyhedra: a cube of 6 quadrilaterals
/// and a hexagonal pyramid on the hexagonal prism (its hexagon and 6 triangles), between plain cells.
Volume makePolyhedralVolume() {
    std::vector<glm::dvec3> p;
    for (int z = 0; z < 2; ++z) // 0..9: pentagonal prism
        for (int k = 0; k < 5; ++k) p.emplace_back(std::cos(k * 1.2566), std::sin(k * 1.2566), z);
    for (int z = 0; z < 2; ++z) // 10..21: hexagonal prism at x = 3
        for (int k = 0; k < 6; ++k) p.emplace_back(3 + std::cos(k * 1.0472), std::sin(k * 1.0472), z);
    p.emplace_back(3, 0, 2); // 22: the pyramid's apex
    for (int k = 0; k < 8; ++k) p.emplace_back(6 + (k & 1), (k >> 1) & 1, k >> 2); // 23..30: a cube at x = 6
    Volume v;
    v.setPositions(p);
    std::vector<float> f;
    for (std::size_t i = 0; i < p.size(); ++i) f.push_back(float(i) * 0.5f);
    v.addField("f", f);
    std::vector<std::uint32_t> pent(10), hexPrism(12);
    for (std::uint32_t i = 0; i < 10; ++i) pent[i] = i;
    for (std::uint32_t i = 0; i < 12; ++i) hexPrism[i] = 10 + i;
    v.cells.add(CellType::Tetra, std::array<std::uint32_t, 4>{0, 1, 2, 5});
    v.cells.add(CellType::PentagonalPrism, pent);
    v.cells.add(CellType::HexagonalPrism, hexPrism);
    std::vector<std::uint32_t> pyramid{6, 16, 17, 18, 19, 20, 21};
    for (std::uint32_t k = 0; k < 6; ++k)
        for (std::uint32_t value : {3u, 16 + k, 16 + (k + 1) % 6, 22u}) pyramid.push_back(value);
    v.cells.addPolyhedron(std::array<std::uint32_t, 7>{16, 17, 18, 19, 20, 21, 22}, pyramid);
    v.cells.add(CellType::Hexahedron, std::array<std::uint32_t, 8>{23, 24, 26, 25, 27, 28, 30, 29});
    v.cells.addPolyhedron(std::array<std::uint32_t, 8>{23, 24, 25, 26, 27, 28, 29, 30},
                          std::array<std::uint32_t, 30>{4, 23, 25, 26, 24, 4, 27, 28, 30, 29, 4, 23, 24, 28, 27,
                                                        4, 25, 29, 30, 26, 4, 23, 27, 29, 25, 4, 24, 26, 30, 28});
    v.finalize();
    return v;
}

template <class T> void appendRaw(std::vector<std::byte>& out, T v, std::endian order) {
    if (order != std::endian::native) v = byteSwapped(v);
    const auto* p = reinterpret_cast<const std::byte*>(&v);
    out.insert(out.end(), p, p + sizeof(T));
}

/// The content of an inline binary (uncompressed, UInt32 header) array of values of type T.
template <class T> std::string binaryArray(const std::vector<T>& values, std::endian order) {
    std::vector<std::byte> raw;
    appendRaw<std::uint32_t>(raw, static_cast<std::uint32_t>(values.size() * sizeof(T)), order);
    for (T v : values)
        appendRaw(raw, v, order);
    return encodeBase64(raw);
}

/// A .vtu with three points, no cells and the given PointData arrays (already formatted).
std::string threePointVtu(const std::string& pointData, std::string_view byteOrder = "LittleEndian") {
    return "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"" +
           std::string(byteOrder) +
           "\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"3\" NumberOfCells=\"0\">\n<PointData>\n" +
           pointData +
           "</PointData>\n<Points>\n<DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">0 "
           "0 0  1 0 0  0 1 0"
           "</DataArray>\n</Points>\n<Cells>\n"
           "<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\"></DataArray>\n"
           "<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\"></DataArray>\n"
           "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\"></DataArray>\n"
           "</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
}

/// A one-tetrahedron volume whose cells are written unchecked (finalize() is not called).
Volume tetVolume(std::uint32_t lastCorner) {
    Volume v;
    std::vector<glm::dvec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    v.setPositions(p);
    v.addField("f", {1, 2, 3, 4});
    const std::uint32_t tet[] = {0, 1, 2, lastCorner};
    v.cells.add(CellType::Tetra, tet);
    return v;
}

} // namespace

// ---- codecs -----------------------------------------------------------------------------------------

TEST(VtkXmlCodec, Base64RoundTripEveryLength) {
    std::mt19937 rng(7);
    for (std::size_t n = 0; n < 70; ++n) {
        std::vector<std::byte> bytes(n);
        for (auto& b : bytes)
            b = static_cast<std::byte>(rng() & 0xff);
        const std::string text = encodeBase64(bytes);
        EXPECT_EQ(text.size(), (n + 2) / 3 * 4);
        Base64Decoder decoder("mem", text, 0, text.size());
        EXPECT_EQ(decoder.readAll(), bytes) << "length " << n;
    }
}

TEST(VtkXmlCodec, Base64ConcatenatedStreamsAndWhitespace) {
    // VTK writes a compressed array's header and data as two padded streams.
    const std::vector<std::byte> a = toBytes("head"), b = toBytes("data!");
    const std::string text = "  " + encodeBase64(a) + "\n\t" + encodeBase64(b) + " \r\n";
    Base64Decoder decoder("mem", text, 0, text.size());
    std::vector<std::byte> out;
    decoder.read(4, out, "header");
    EXPECT_EQ(out, a);
    out.clear();
    decoder.read(5, out, "data");
    EXPECT_EQ(out, b);
    EXPECT_EQ(decoder.maxRemaining(), 3u); // only whitespace left, bound is loose but small
}

TEST(VtkXmlCodec, Base64BadCharacterNamesItsOffset) {
    const std::string text = "QUJD"
                             "RE!G";
    Base64Decoder decoder("mem.vtu", text, 0, text.size());
    try {
        (void)decoder.readAll();
        FAIL() << "expected IoError";
    } catch (const IoError& e) {
        EXPECT_TRUE(contains(e.what(), "mem.vtu: at byte 6")) << e.what();
        EXPECT_TRUE(contains(e.what(), "'!'")) << e.what();
    }
}

TEST(VtkXmlCodec, Base64DegenerateInputs) {
    std::vector<std::byte> out;
    const std::string empty;
    Base64Decoder d0("mem", empty, 0, 0);
    EXPECT_TRUE(d0.readAll().empty());
    EXPECT_THROW(d0.read(1, out, "a byte"), IoError);
    for (std::string bad : {"QUJ", "Q===", "=QUJ", "QU=J", "QUJDRA==RA"}) {
        Base64Decoder d("mem", bad, 0, bad.size());
        EXPECT_THROW((void)d.readAll(), IoError) << bad;
    }
}

TEST(VtkXmlCodec, InflateExactChecksTheSize) {
    std::vector<std::byte> data(10000);
    for (std::size_t i = 0; i < data.size(); ++i)
        data[i] = static_cast<std::byte>(i % 251);
    const auto z = deflateBytes(data);
    std::vector<std::byte> out(data.size());
    inflateExact(z, out, "mem", 0);
    EXPECT_EQ(out, data);

    std::vector<std::byte> small(data.size() - 1), large(data.size() + 1);
    EXPECT_THROW(inflateExact(z, small, "mem", 5), IoError);
    EXPECT_THROW(inflateExact(z, large, "mem", 5), IoError);
    const std::span<const std::byte> truncated(z.data(), z.size() / 2);
    try {
        inflateExact(truncated, out, "mem.vtu", 123);
        FAIL() << "expected IoError";
    } catch (const IoError& e) {
        EXPECT_TRUE(contains(e.what(), "mem.vtu: at byte 123")) << e.what();
    }
    std::vector<std::byte> garbage = z;
    garbage[0] = std::byte{0x12};
    EXPECT_THROW(inflateExact(garbage, out, "mem", 0), IoError);
    // An empty block inflates to zero bytes.
    const auto z0 = deflateBytes({});
    inflateExact(z0, std::span<std::byte>(), "mem", 0);
}

TEST(VtkXmlCodec, MaxInflatedSizeBoundsTheRatio) {
    std::vector<std::byte> zeros(1 << 20);
    const auto z = deflateBytes(zeros, 9);
    EXPECT_LE(zeros.size(), maxInflatedSize(z.size()));
    EXPECT_LT(maxInflatedSize(100), std::uint64_t(1) << 40);
    EXPECT_EQ(maxInflatedSize(std::numeric_limits<std::uint64_t>::max()),
              std::numeric_limits<std::uint64_t>::max());
}

// ---- XML tag scanner --------------------------------------------------------------------------------

TEST(VtkXmlScanner, ElementsAttributesAndOffsets) {
    const std::string text = "<?xml version=\"1.0\"?>\n<!-- c <x> -->\n<A k='1 &amp; 2' j=\"&lt;&#65;\">\n"
                             "  <B/><C x=\"y\">text</C>\n</A>\n";
    const FileBuffer f = FileBuffer::fromBytes("mem.xml", toBytes(text));
    const XmlDocument doc = scanXmlTags(f);
    ASSERT_EQ(doc.elements.size(), 3u);
    EXPECT_EQ(doc.root().name, "A");
    EXPECT_EQ(doc.root().offset, text.find("<A"));
    EXPECT_EQ(doc.root().attribute("k")->value, "1 & 2");
    EXPECT_EQ(doc.root().attribute("j")->value, "<A");
    const XmlElement* c = doc.child(doc.root(), "C");
    ASSERT_NE(c, nullptr);
    EXPECT_EQ(text.substr(c->contentBegin, c->contentEnd - c->contentBegin), "text");
    EXPECT_FALSE(doc.appendedBegin);
}

TEST(VtkXmlScanner, MalformedTagsNameTheirOffset) {
    const std::pair<std::string, std::size_t> cases[] = {
        {"<A><B></A>", 6},         // mismatched end tag
        {"<A x=\"1></A>", 3},      // unterminated quote
        {"<A><B x=\"1\"", 3},      // file ends inside a tag
        {"junk<A/>", 0},           // text before the root
        {"<A/><B/>", 4},           // a second root
        {"<A><!-- never ends", 3}, // unterminated comment
    };
    for (const auto& [text, offset] : cases) {
        const FileBuffer f = FileBuffer::fromBytes("bad.xml", toBytes(text));
        try {
            (void)scanXmlTags(f);
            ADD_FAILURE() << "expected IoError for " << text;
        } catch (const IoError& e) {
            EXPECT_TRUE(contains(e.what(), "bad.xml: at byte " + std::to_string(offset)))
                << text << ": " << e.what();
        }
    }
    const FileBuffer open = FileBuffer::fromBytes("bad.xml", toBytes("<A><B>"));
    EXPECT_THROW((void)scanXmlTags(open), IoError);
    const FileBuffer none = FileBuffer::fromBytes("bad.xml", toBytes("   \n"));
    EXPECT_THROW((void)scanXmlTags(none), IoError);
}

// ---- writer round trips: every encoding x compression x header type x byte order ---------------------

using WriterParams = std::tuple<VtkXmlEncoding, bool, VtkXmlHeaderType, std::endian>;

class VtkXmlRoundTrip : public ::testing::TestWithParam<WriterParams> {};

TEST_P(VtkXmlRoundTrip, SmallVolumeWithEveryCellTypeAndNaN) {
    const auto [encoding, compress, header, order] = GetParam();
    const Volume original = makeSmallVolume();
    for (bool doublePoints : {true, false}) {
        VtkXmlWriteOptions o;
        o.encoding = encoding;
        o.compress = compress;
        o.headerType = header;
        o.byteOrder = order;
        o.doublePoints = doublePoints;
        o.zlibBlockSize = 100; // several blocks per array
        const auto path = scratchDir() / "small.vtu";
        writeVtkXml(original, path, o);
        const Volume back = readVolume(path);
        SCOPED_TRACE(back.format);
        expectSameVolume(original, back, doublePoints ? 1e-6 : 1e-4);
        EXPECT_EQ(back.skippedCells.total(), 0u);
        EXPECT_EQ(back.sourcePath, path.string());
        const std::string& fmt = back.format;
        EXPECT_TRUE(contains(fmt, "VTK XML UnstructuredGrid")) << fmt;
        if (encoding == VtkXmlEncoding::Ascii) {
            EXPECT_TRUE(contains(fmt, "(ascii)")) << fmt;
            continue;
        }
        EXPECT_TRUE(contains(fmt, encoding == VtkXmlEncoding::Binary        ? "binary"
                                  : encoding == VtkXmlEncoding::AppendedRaw ? "appended raw"
                                                                            : "appended base64"))
            << fmt;
        EXPECT_EQ(contains(fmt, "zlib"), compress) << fmt;
        EXPECT_TRUE(contains(fmt, header == VtkXmlHeaderType::UInt64 ? "UInt64 headers" : "UInt32 headers"))
            << fmt;
        EXPECT_TRUE(contains(fmt, order == std::endian::big ? "big-endian" : "little-endian")) << fmt;
    }
}

TEST_P(VtkXmlRoundTrip, DegenerateVolumes) {
    const auto [encoding, compress, header, order] = GetParam();
    VtkXmlWriteOptions o{encoding, compress, header, order, true, 64};
    // Empty: no points, no cells, one empty field.
    Volume empty;
    empty.setPositions(std::span<const glm::dvec3>{});
    empty.addField("nothing", {});
    empty.finalize();
    const auto dir = scratchDir();
    writeVtkXml(empty, dir / "empty.vtu", o);
    const Volume e = readVolume(dir / "empty.vtu");
    EXPECT_EQ(e.pointCount(), 0u);
    ASSERT_EQ(e.fields.size(), 1u);
    EXPECT_EQ(e.fields[0].name, "nothing");
    // Single point, duplicates of it.
    Volume single;
    std::vector<glm::dvec3> p(3, glm::dvec3(-1e6, 2.5, 1e-7));
    single.setPositions(p);
    single.addField("v", {1, kNaN, -1});
    single.finalize();
    writeVtkXml(single, dir / "single.vtu", o);
    expectSameVolume(single, readVolume(dir / "single.vtu"), 1e-6);
}

std::string writerParamName(const ::testing::TestParamInfo<WriterParams>& info) {
    static const char* kEncodings[] = {"Ascii", "Binary", "AppendedRaw", "AppendedBase64"};
    return std::string(kEncodings[static_cast<int>(std::get<0>(info.param))]) +
           (std::get<1>(info.param) ? "_Zlib" : "_Plain") +
           (std::get<2>(info.param) == VtkXmlHeaderType::UInt64 ? "_UInt64" : "_UInt32") +
           (std::get<3>(info.param) == std::endian::big ? "_Big" : "_Little");
}

TEST_P(VtkXmlRoundTrip, Issue17PrismsAndPolyhedraWithTheirFaces) {
    const auto [encoding, compress, header, order] = GetParam();
    const Volume original = makePolyhedralVolume();
    VtkXmlWriteOptions o;
    o.encoding = encoding;
    o.compress = compress;
    o.headerType = header;
    o.byteOrder = order;
    o.zlibBlockSize = 64;
    const auto path = scratchDir() / "polyhedra.vtu";
    writeVtkXml(original, path, o);
    const Volume back = readVolume(path);
    SCOPED_TRACE(back.format);
    expectSameVolume(original, back, 1e-6);
    EXPECT_EQ(back.skippedCells.total(), 0u);
    ASSERT_EQ(back.cells.types.size(), 6u);
    EXPECT_EQ(back.cells.types[1], CellType::PentagonalPrism);
    EXPECT_EQ(back.cells.types[2], CellType::HexagonalPrism);
    EXPECT_EQ(back.cells.types[3], CellType::Polyhedron);
    EXPECT_EQ(back.cells.faces(3).size(), 1u + 6u + 6u * 4u);
    EXPECT_TRUE(back.cells.faces(4).empty());
    // Without polyhedra the writer writes no face arrays.
    EXPECT_FALSE(contains(vtkXmlBytes(makeSmallVolume(), o), "faceoffsets"));
}

INSTANTIATE_TEST_SUITE_P(
    AllEncodings, VtkXmlRoundTrip,
    ::testing::Combine(::testing::Values(VtkXmlEncoding::Ascii, VtkXmlEncoding::Binary,
                                         VtkXmlEncoding::AppendedRaw, VtkXmlEncoding::AppendedBase64),
                       ::testing::Bool(),
                       ::testing::Values(VtkXmlHeaderType::UInt32, VtkXmlHeaderType::UInt64),
                       ::testing::Values(std::endian::little, std::endian::big)),
    writerParamName);

TEST(VtkXmlWriter, RandomCloudManyZlibBlocks) {
    std::mt19937 rng(2024);
    const std::size_t n = 5000;
    std::vector<glm::dvec3> p(n);
    std::vector<float> f(n);
    for (std::size_t i = 0; i < n; ++i) {
        p[i] = glm::dvec3(rng(), rng(), rng()) / 4294967296.0;
        f[i] = static_cast<float>(rng() % 1000) / 10.0f;
    }
    Volume v;
    v.setPositions(p);
    v.addField("f", f);
    v.finalize();
    for (auto enc : {VtkXmlEncoding::Binary, VtkXmlEncoding::AppendedRaw, VtkXmlEncoding::AppendedBase64}) {
        VtkXmlWriteOptions o;
        o.encoding = enc;
        o.zlibBlockSize = 1000;
        const auto path = scratchDir() / "cloud.vtu";
        writeVtkXml(v, path, o);
        expectSameVolume(v, readVolume(path), 1e-6);
    }
}

TEST(VtkXmlWriter, ZeroBlockSizeIsARangeError) {
    VtkXmlWriteOptions o;
    o.zlibBlockSize = 0;
    EXPECT_THROW((void)vtkXmlBytes(makeSmallVolume(), o), RangeError);
}

TEST(VtkXmlWriter, ReplacesAnExistingFileAndLeavesNoTemporary) {
    const auto dir = scratchDir();
    const auto path = writeFile(dir / "out.vtu", "old content");
    writeVtkXml(makeSmallVolume(), path);
    EXPECT_EQ(readVolume(path).pointCount(), 12u);
    std::size_t files = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir))
        files += entry.is_regular_file();
    EXPECT_EQ(files, 1u);
}

TEST(VtkXmlWriter, FailureNamesThePathAndLeavesTargetsIntact) {
    const auto dir = scratchDir();
    // The target is a directory: the rename fails, the directory and its content stay.
    const auto asDir = dir / "target.vtu";
    std::filesystem::create_directories(asDir);
    writeFile(asDir / "inside.txt", "keep");
    try {
        writeVtkXml(makeSmallVolume(), asDir);
        FAIL() << "expected Error";
    } catch (const Error& e) {
        EXPECT_TRUE(contains(e.what(), asDir.string())) << e.what();
    }
    EXPECT_EQ(readFileBytes(asDir / "inside.txt"), "keep");
    // The folder does not exist.
    const auto missing = dir / "no such folder" / "x.vtu";
    try {
        writeVtkXml(makeSmallVolume(), missing);
        FAIL() << "expected Error";
    } catch (const Error& e) {
        EXPECT_TRUE(contains(e.what(), missing.string())) << e.what();
    }
    // Writing itself fails (the file size limit): an existing file keeps its content.
    const auto existing = writeFile(dir / "existing.vtu", "precious");
    rlimit old{};
    ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
    const auto oldHandler = std::signal(SIGXFSZ, SIG_IGN);
    rlimit small = old;
    small.rlim_cur = 256;
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
    bool threw = false;
    try {
        writeVtkXml(makeSmallVolume(), existing, {VtkXmlEncoding::Ascii});
    } catch (const Error& e) {
        threw = contains(e.what(), existing.string());
    }
    setrlimit(RLIMIT_FSIZE, &old);
    std::signal(SIGXFSZ, oldHandler);
    EXPECT_TRUE(threw);
    EXPECT_EQ(readFileBytes(existing), "precious");
    for (const auto& entry : std::filesystem::directory_iterator(dir))
        EXPECT_FALSE(contains(entry.path().filename().string(), ".tmp-")) << entry.path();
}

// ---- hand-written files of the other dataset types -------------------------------------------------

TEST(VtkXmlReader, StructuredGridAscii) {
    std::string pts, f;
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 2; ++j)
            for (int i = 0; i < 2; ++i) {
                pts += std::to_string(i + 0.1 * k) + " " + std::to_string(j) + " " + std::to_string(k * 2) +
                       "\n";
                f += std::to_string(i + 2 * j + 4 * k) + " ";
            }
    const std::string text =
        "<VTKFile type=\"StructuredGrid\" version=\"1.0\">\n<StructuredGrid WholeExtent=\"0 1 0 1 0 2\">\n"
        "<Piece Extent=\"0 1 0 1 0 2\">\n<PointData><DataArray type=\"Float64\" Name=\"f\" "
        "format=\"ascii\">" +
        f +
        "</DataArray></PointData>\n<Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" "
        "format=\"ascii\">\n" +
        pts + "</DataArray></Points>\n</Piece>\n</StructuredGrid>\n</VTKFile>\n";
    const auto path = writeFile(scratchDir() / "grid.vts", text);
    const Volume v = readVolume(path);
    EXPECT_EQ(v.pointCount(), 12u);
    ASSERT_EQ(v.cells.size(), 2u);
    EXPECT_EQ(v.cells.types[0], CellType::Hexahedron);
    const std::vector<std::uint32_t> c0(v.cells.corners(0).begin(), v.cells.corners(0).end());
    EXPECT_EQ(c0, (std::vector<std::uint32_t>{0, 1, 3, 2, 4, 5, 7, 6}));
    EXPECT_EQ(v.cells.corners(1)[0], 4u);
    ASSERT_NE(v.findField("f"), nullptr);
    EXPECT_EQ(v.findField("f")->values[11], 11.0f);
    EXPECT_NEAR(v.absolutePosition(5).x, 1.1, 1e-6);
    EXPECT_TRUE(contains(v.format, "StructuredGrid (ascii)")) << v.format;
    // keepCells false: no cells.
    EXPECT_TRUE(readVolume(path, ReadOptions{{}, false}).cells.empty());
}

TEST(VtkXmlReader, RectilinearGridAscii) {
    const std::string text = "<VTKFile type=\"RectilinearGrid\">\n<RectilinearGrid WholeExtent=\"0 2 0 1 0 "
                             "1\">\n<Piece Extent=\"0 2 0 1 0 1\">\n"
                             "<PointData><DataArray type=\"Int32\" Name=\"id\" format=\"ascii\">0 1 2 3 4 5 "
                             "6 7 8 9 10 11</DataArray></PointData>\n"
                             "<Coordinates>\n<DataArray type=\"Float64\" format=\"ascii\">0 1 3</DataArray>\n"
                             "<DataArray type=\"Float64\" format=\"ascii\">0 2</DataArray>\n"
                             "<DataArray type=\"Float64\" format=\"ascii\">5 "
                             "6</DataArray>\n</Coordinates>\n</Piece>\n</RectilinearGrid>\n</VTKFile>\n";
    const Volume v = readVolume(writeFile(scratchDir() / "grid.vtr", text));
    ASSERT_EQ(v.pointCount(), 12u);
    const glm::dvec3 p11 = v.absolutePosition(11);
    EXPECT_NEAR(p11.x, 3, 1e-6);
    EXPECT_NEAR(p11.y, 2, 1e-6);
    EXPECT_NEAR(p11.z, 6, 1e-6);
    EXPECT_NEAR(v.absolutePosition(1).x, 1, 1e-6);
    EXPECT_EQ(v.cells.size(), 2u);
    EXPECT_EQ(v.findField("id")->values[7], 7.0f);
}

TEST(VtkXmlReader, ImageDataWithDirectionAndExtentOffset) {
    const std::string text =
        "<VTKFile type=\"ImageData\" version=\"1.0\">\n<ImageData WholeExtent=\"0 1 0 1 2 3\" Origin=\"1 2 "
        "3\" "
        "Spacing=\"0.5 1 2\" Direction=\"0 -1 0 1 0 0 0 0 1\">\n<Piece Extent=\"0 1 0 1 2 3\">\n"
        "<PointData><DataArray type=\"Float32\" Name=\"s\" format=\"ascii\">0 1 2 3 4 5 6 "
        "7</DataArray></PointData>\n"
        "</Piece>\n</ImageData>\n</VTKFile>\n";
    const Volume v = readVolume(writeFile(scratchDir() / "image.vti", text));
    ASSERT_EQ(v.pointCount(), 8u);
    // Point 1 is (i, j, k) = (1, 0, 2): index space (0.5, 0, 4), rotated by Direction: (0, 0.5, 4).
    const glm::dvec3 p1 = v.absolutePosition(1);
    EXPECT_NEAR(p1.x, 1.0, 1e-6);
    EXPECT_NEAR(p1.y, 2.5, 1e-6);
    EXPECT_NEAR(p1.z, 7.0, 1e-6);
    const glm::dvec3 p2 = v.absolutePosition(2); // (0, 1, 2) -> (-1, 0, 4)
    EXPECT_NEAR(p2.x, 0.0, 1e-6);
    EXPECT_NEAR(p2.y, 2.0, 1e-6);
    EXPECT_EQ(v.cells.size(), 1u);
}

TEST(VtkXmlReader, ImageDataCellDataOnlyBecomesCellCentres) {
    const std::string text =
        "<VTKFile type=\"ImageData\">\n<ImageData WholeExtent=\"0 2 0 1 0 1\" Origin=\"0 0 0\" Spacing=\"1 1 "
        "1\">\n"
        "<Piece Extent=\"0 2 0 1 0 1\">\n<PointData></PointData>\n"
        "<CellData><DataArray type=\"Float32\" Name=\"density\" format=\"ascii\">5 7</DataArray></CellData>\n"
        "</Piece>\n</ImageData>\n</VTKFile>\n";
    const Volume v = readVolume(writeFile(scratchDir() / "cells.vti", text));
    ASSERT_EQ(v.pointCount(), 2u);
    EXPECT_NEAR(v.absolutePosition(1).x, 1.5, 1e-6);
    EXPECT_NEAR(v.absolutePosition(1).y, 0.5, 1e-6);
    EXPECT_EQ(v.findField("density")->values[1], 7.0f);
    EXPECT_TRUE(v.cells.empty());
}

TEST(VtkXmlReader, FlatImageIsSkippedCellsOrCentresForCellData) {
    // A single slice (nz = 1): no volume cells; its cell data still gives points at the quad centres.
    const std::string head =
        "<VTKFile type=\"ImageData\">\n<ImageData WholeExtent=\"0 2 0 1 0 0\" Origin=\"0 0 0\" "
        "Spacing=\"1 1 1\">\n<Piece Extent=\"0 2 0 1 0 0\">\n";
    const std::string tail = "</Piece>\n</ImageData>\n</VTKFile>\n";
    const auto dir = scratchDir();
    const Volume points = readVolume(
        writeFile(dir / "slice.vti",
                  head +
                      "<PointData><DataArray type=\"Float32\" Name=\"s\" format=\"ascii\">1 2 3 4 5 6"
                      "</DataArray></PointData>\n" +
                      tail));
    EXPECT_EQ(points.pointCount(), 6u);
    EXPECT_TRUE(points.cells.empty());
    EXPECT_EQ(points.skippedCells.total(), 2u);
    const Volume centres = readVolume(writeFile(
        dir / "slice_cells.vti", head +
                                     "<CellData><DataArray type=\"Float32\" Name=\"c\" format=\"ascii\">1 2"
                                     "</DataArray></CellData>\n" +
                                     tail));
    ASSERT_EQ(centres.pointCount(), 2u);
    EXPECT_NEAR(centres.absolutePosition(0).x, 0.5, 1e-6);
    EXPECT_NEAR(centres.absolutePosition(0).z, 0.0, 1e-6);
}

TEST(VtkXmlReader, ParallelUnstructuredTwoPieces) {
    const auto dir = scratchDir();
    std::filesystem::create_directories(dir / "parts");
    for (int p = 0; p < 2; ++p) {
        Volume v;
        std::vector<glm::dvec3> pts = {{0. + p, 0, 0}, {1. + p, 0, 0}, {0. + p, 1, 0}, {0. + p, 0, 1}};
        v.setPositions(pts);
        v.addField("p", {float(10 * p), float(10 * p + 1), float(10 * p + 2), float(10 * p + 3)});
        const std::uint32_t tet[] = {0, 1, 2, 3};
        v.cells.add(CellType::Tetra, tet);
        v.finalize();
        VtkXmlWriteOptions o;
        o.encoding = p == 0 ? VtkXmlEncoding::Ascii : VtkXmlEncoding::AppendedRaw;
        writeVtkXml(v, dir / "parts" / ("piece" + std::to_string(p) + ".vtu"), o);
    }
    const std::string pvtu =
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\">\n"
        "<PUnstructuredGrid GhostLevel=\"0\">\n<PPointData><PDataArray type=\"Float32\" Name=\"p\"/>"
        "</PPointData>\n<PPoints><PDataArray type=\"Float64\" NumberOfComponents=\"3\"/></PPoints>\n"
        "<Piece Source=\"parts/piece0.vtu\"/>\n<Piece Source=\"parts/piece1.vtu\"/>\n"
        "</PUnstructuredGrid>\n</VTKFile>\n";
    const auto path = writeFile(dir / "all.pvtu", pvtu);
    const Volume v = readVolume(path);
    ASSERT_EQ(v.pointCount(), 8u);
    ASSERT_EQ(v.cells.size(), 2u);
    EXPECT_EQ(v.cells.corners(1)[0], 4u);
    EXPECT_EQ(v.cells.corners(1)[3], 7u);
    EXPECT_EQ(v.findField("p")->values[5], 11.0f);
    EXPECT_NEAR(v.absolutePosition(5).x, 2.0, 1e-9);
    EXPECT_TRUE(contains(v.format, "PUnstructuredGrid, 2 pieces")) << v.format;
    EXPECT_TRUE(contains(v.format, "ascii")) << v.format;
    EXPECT_TRUE(contains(v.format, "appended raw")) << v.format;

    // A missing piece: the error names the .pvtu, the <Piece> tag's offset and the piece.
    std::filesystem::remove(dir / "parts" / "piece1.vtu");
    const std::string m = expectIoError(path);
    EXPECT_TRUE(contains(m, "piece1.vtu")) << m;
    EXPECT_TRUE(contains(m, "at byte " + std::to_string(pvtu.find("<Piece Source=\"parts/piece1")))) << m;
}

TEST(VtkXmlReader, PolyDataPointsAndSkippedPolygons) {
    const std::string text =
        "<VTKFile type=\"PolyData\">\n<PolyData>\n<Piece NumberOfPoints=\"3\" NumberOfPolys=\"1\" "
        "NumberOfLines=\"2\">\n"
        "<PointData><DataArray type=\"Float32\" Name=\"h\" format=\"ascii\">1 2 3</DataArray></PointData>\n"
        "<Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">0 0 0 1 0 0 0 1 "
        "0</DataArray></Points>\n"
        "<Polys><DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">0 1 2</DataArray>"
        "<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">3</DataArray></Polys>\n"
        "</Piece>\n</PolyData>\n</VTKFile>\n";
    const Volume v = readVolume(writeFile(scratchDir() / "surface.vtp", text));
    EXPECT_EQ(v.pointCount(), 3u);
    EXPECT_EQ(v.skippedCells.total(), 3u);
    EXPECT_EQ(v.skippedCells.describe(), "2 poly-lines (type 4), 1 polygon (type 7)");
    EXPECT_TRUE(v.cells.empty());
}

TEST(VtkXmlReader, CellDataOnlyUnstructuredBecomesCellCentres) {
    std::string pts;
    for (int k = 0; k < 2; ++k)
        for (int j = 0; j < 2; ++j)
            for (int i = 0; i < 3; ++i)
                pts += std::to_string(i) + " " + std::to_string(j) + " " + std::to_string(k) + " ";
    const std::string text =
        "<VTKFile type=\"UnstructuredGrid\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"12\" "
        "NumberOfCells=\"3\">\n"
        "<CellData><DataArray type=\"Float32\" Name=\"c\" format=\"ascii\">10 99 20</DataArray>"
        "<DataArray type=\"Float32\" Name=\"vec\" NumberOfComponents=\"2\" format=\"ascii\">1 0 9 9 0 "
        "2</DataArray></CellData>\n"
        "<Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">" +
        pts +
        "</DataArray></Points>\n"
        "<Cells><DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">0 1 4 3 6 7 10 9  0 1 2  1 "
        "2 5 4 7 8 11 10</DataArray>"
        "<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">8 11 19</DataArray>"
        "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">12 5 12</DataArray></Cells>\n"
        "</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
    const Volume v = readVolume(writeFile(scratchDir() / "cells.vtu", text));
    ASSERT_EQ(v.pointCount(), 2u); // the triangle (type 5) is skipped with its value
    EXPECT_EQ(v.skippedCells.total(), 1u);
    EXPECT_NEAR(v.absolutePosition(0).x, 0.5, 1e-6);
    EXPECT_NEAR(v.absolutePosition(1).x, 1.5, 1e-6);
    EXPECT_EQ(v.findField("c")->values, (std::vector<float>{10, 20}));
    ASSERT_NE(v.findField("vec_1"), nullptr);
    EXPECT_EQ(v.findField("vec_1")->values, (std::vector<float>{0, 2}));
}

TEST(VtkXmlReader, PointAndCellDataWarnsThatCellArraysAreIgnored) {
    const std::string text = replaceOnce(
        threePointVtu(
            "<DataArray type=\"Float32\" Name=\"p\" format=\"ascii\">1 2 3</DataArray>\n"
            "<DataArray type=\"String\" Name=\"label\" format=\"ascii\">97 0 98 0 99 0</DataArray>\n"),
        "<Cells>",
        "<CellData><DataArray type=\"Float32\" Name=\"q\" format=\"ascii\"></DataArray></CellData>\n<Cells>");
    const Volume v = readVolume(writeFile(scratchDir() / "both.vtu", text));
    EXPECT_EQ(v.fields.size(), 1u);
    bool cellWarning = false, stringWarning = false;
    for (const auto& w : v.warnings) {
        cellWarning |= contains(w, "'q'") && contains(w, "ignored");
        stringWarning |= contains(w, "'label' (String)");
    }
    EXPECT_TRUE(cellWarning);
    EXPECT_TRUE(stringWarning);
}

TEST(VtkXmlReader, AllNumericTypesAsciiAndBinaryBothByteOrders) {
    const char* types[] = {"Int8",  "UInt8",  "Int16",   "UInt16",  "Int32", "UInt32",
                           "Int64", "UInt64", "Float32", "Float64", "Char",  "UnsignedChar",
                           "Short", "Int",    "Float",   "Double"};
    std::string ascii;
    for (const char* t : types)
        ascii += "<DataArray type=\"" + std::string(t) + "\" Name=\"a_" + t +
                 "\" format=\"ascii\">-0 7 100</DataArray>\n";
    const auto dir = scratchDir();
    const Volume va = readVolume(writeFile(dir / "types_ascii.vtu", threePointVtu(ascii)));
    ASSERT_EQ(va.fields.size(), std::size(types));
    for (const Field& f : va.fields)
        EXPECT_EQ(f.values, (std::vector<float>{0, 7, 100})) << f.name;

    for (std::endian order : {std::endian::little, std::endian::big}) {
        auto arr = [&](const char* type, const std::string& content) {
            return "<DataArray type=\"" + std::string(type) + "\" Name=\"" + type +
                   "\" format=\"binary\">\n" + content + "\n</DataArray>\n";
        };
        std::string pd;
        pd += arr("Int8", binaryArray<std::int8_t>({-128, 0, 127}, order));
        pd += arr("UInt8", binaryArray<std::uint8_t>({0, 1, 255}, order));
        pd += arr("Int16", binaryArray<std::int16_t>({-32768, 0, 32767}, order));
        pd += arr("UInt16", binaryArray<std::uint16_t>({0, 1, 65535}, order));
        pd += arr("Int32", binaryArray<std::int32_t>({-2147483647 - 1, 0, 2147483647}, order));
        pd += arr("UInt32", binaryArray<std::uint32_t>({0, 1, 4294967295u}, order));
        pd += arr("Int64",
                  binaryArray<std::int64_t>({-(std::int64_t(1) << 40), 0, std::int64_t(1) << 40}, order));
        pd += arr("UInt64", binaryArray<std::uint64_t>({0, 1, std::uint64_t(1) << 40}, order));
        pd += arr("Float32", binaryArray<float>({-1.5f, 0, 3.25f}, order));
        pd += arr("Float64", binaryArray<double>({-1e30, kNaN, 1e-300}, order));
        const Volume vb = readVolume(
            writeFile(dir / "types_binary.vtu",
                      threePointVtu(pd, order == std::endian::big ? "BigEndian" : "LittleEndian")));
        ASSERT_EQ(vb.fields.size(), 10u);
        auto values = [&](const char* name) { return vb.findField(name)->values; };
        EXPECT_EQ(values("Int8"), (std::vector<float>{-128, 0, 127}));
        EXPECT_EQ(values("UInt8"), (std::vector<float>{0, 1, 255}));
        EXPECT_EQ(values("Int16"), (std::vector<float>{-32768, 0, 32767}));
        EXPECT_EQ(values("UInt16"), (std::vector<float>{0, 1, 65535}));
        EXPECT_EQ(values("Int32"), (std::vector<float>{-2147483648.0f, 0, 2147483647.0f}));
        EXPECT_EQ(values("UInt32"), (std::vector<float>{0, 1, 4294967295.0f}));
        EXPECT_EQ(values("Int64"), (std::vector<float>{-1099511627776.0f, 0, 1099511627776.0f}));
        EXPECT_EQ(values("UInt64"), (std::vector<float>{0, 1, 1099511627776.0f}));
        EXPECT_EQ(values("Float32"), (std::vector<float>{-1.5f, 0, 3.25f}));
        const auto f64 = values("Float64");
        EXPECT_EQ(f64[0], -1e30f);
        EXPECT_TRUE(std::isnan(f64[1]));
        EXPECT_EQ(vb.findField("Float64")->stats.nanCount, 1u);
        EXPECT_TRUE(contains(vb.format, order == std::endian::big ? "big-endian" : "little-endian"))
            << vb.format;
        EXPECT_TRUE(contains(vb.format, "UInt32 headers")) << vb.format; // version 0.1 default
    }
}

TEST(VtkXmlReader, UnsupportedCompressorsAndTypes) {
    VtkXmlWriteOptions o;
    o.encoding = VtkXmlEncoding::Binary;
    const std::string bytes = vtkXmlBytes(makeSmallVolume(), o);
    const auto dir = scratchDir();
    for (const char* name : {"vtkLZ4DataCompressor", "vtkLZMADataCompressor"}) {
        const auto path = writeFile(dir / "lz.vtu", replaceOnce(bytes, "vtkZLibDataCompressor", name));
        const std::string m = expectIoError(path);
        EXPECT_TRUE(contains(m, std::string(name) + " blocks are not supported")) << m;
    }
    const auto multi = writeFile(dir / "multi.vtm",
                                 "<VTKFile type=\"vtkMultiBlockDataSet\"><vtkMultiBlockDataSet/></VTKFile>");
    EXPECT_TRUE(contains(expectIoError(multi), "not supported"));
    const auto badType =
        writeFile(dir / "badtype.vtu",
                  threePointVtu("<DataArray type=\"Complex\" Name=\"z\" format=\"ascii\">1 2 3</DataArray>"));
    EXPECT_TRUE(contains(expectIoError(badType), "unknown data type 'Complex'"));
}

// ---- polyhedra in both of VTK's layouts, and the cells the readers skip (issues 17, 20) -----------------

/// A .vtu of the points of a unit cube and a cube's top apex, with the given <Cells> arrays (ascii).
std::string cubeVtu(const std::string& cells, int cellCount) {
    return "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"2.3\">\n<UnstructuredGrid>\n"
           "<Piece NumberOfPoints=\"9\" NumberOfCells=\"" + std::to_string(cellCount) + "\">\n"
           "<PointData><DataArray type=\"Float32\" Name=\"f\" format=\"ascii\">0 1 2 3 4 5 6 7 8</DataArray>"
           "</PointData>\n<Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">"
           "0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1 0.5 0.5 2</DataArray></Points>\n<Cells>\n" +
           cells + "</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
}

std::string asciiArray(const std::string& type, const std::string& name, const std::string& values) {
    return "<DataArray type=\"" + type + "\" Name=\"" + name + "\" format=\"ascii\">" + values + "</DataArray>\n";
}

// Cells: a polyhedron (the cube), a triangle (skipped), a tetrahedron on the top face, a vertex (skipped).
const std::string kCubeCells = asciiArray("Int64", "connectivity", "0 1 2 3 4 5 6 7  4 5 6  4 5 6 8  8") +
                               asciiArray("Int64", "offsets", "8 11 15 16") +
                               asciiArray("UInt8", "types", "42 5 10 1");
const std::string kCubeFaces = "0 3 2 1  4 5 6 7  0 1 5 4  1 2 6 5  2 3 7 6  3 0 4 7";

TEST(VtkXmlReader, Issue17PolyhedraInTheLayoutOfVtk9Point3AndOfVtk9Point4) {
    const auto dir = scratchDir();
    const std::string legacyFaces = "6  4 0 3 2 1  4 4 5 6 7  4 0 1 5 4  4 1 2 6 5  4 2 3 7 6  4 3 0 4 7";
    const auto before = writeFile(dir / "faces.vtu", cubeVtu(kCubeCells + asciiArray("Int64", "faces", legacyFaces) +
                                                                 asciiArray("Int64", "faceoffsets", "31 -1 -1 -1"),
                                                             4));
    const auto after = writeFile(
        dir / "face_connectivity.vtu",
        cubeVtu(kCubeCells + asciiArray("Int64", "face_connectivity", kCubeFaces) +
                    asciiArray("Int64", "face_offsets", "4 8 12 16 20 24") +
                    asciiArray("Int64", "polyhedron_to_faces", "0 1 2 3 4 5") +
                    asciiArray("Int64", "polyhedron_offsets", "6 6 6 6"),
                4));
    const Volume a = readVolume(before), b = readVolume(after);
    for (const Volume* v : {&a, &b}) {
        ASSERT_EQ(v->cells.size(), 2u);
        EXPECT_EQ(v->cells.types[0], CellType::Polyhedron);
        EXPECT_EQ(v->cells.types[1], CellType::Tetra);
        EXPECT_EQ(v->cells.corners(0).size(), 8u);
        EXPECT_EQ(std::vector<std::uint32_t>(v->cells.faces(0).begin(), v->cells.faces(0).end()),
                  (std::vector<std::uint32_t>{4, 0, 3, 2, 1, 4, 4, 5, 6, 7, 4, 0, 1, 5, 4, 4, 1, 2, 6, 5, 4, 2, 3, 7, 6,
                                              4, 3, 0, 4, 7}));
        EXPECT_EQ(v->skippedCells.describe(), "1 vertex (type 1), 1 triangle (type 5)");
        ASSERT_EQ(v->warnings.size(), 1u);
        EXPECT_EQ(v->warnings[0], "skipped 2 cells that Slabcast does not keep: 1 vertex (type 1), 1 triangle (type 5)");
    }
    // A face listed by two cells is stored once in VTK 9.4's layout; polyhedron_offsets may start with 0.
    const auto shared = writeFile(
        dir / "shared.vtu",
        cubeVtu(asciiArray("Int64", "connectivity", "0 1 2 3 4 5 6 7  0 1 2 3 4 5 6 7") +
                    asciiArray("Int64", "offsets", "8 16") + asciiArray("UInt8", "types", "42 42") +
                    asciiArray("Int64", "face_connectivity", kCubeFaces) +
                    asciiArray("Int64", "face_offsets", "4 8 12 16 20 24") +
                    asciiArray("Int64", "polyhedron_to_faces", "0 1 2 3 4 5  5 4 3 2 1 0") +
                    asciiArray("Int64", "polyhedron_offsets", "0 6 12"),
                2));
    const Volume c = readVolume(shared);
    ASSERT_EQ(c.cells.size(), 2u);
    EXPECT_EQ(c.cells.faces(1).size(), 30u);
    EXPECT_EQ(c.cells.faces(1)[1], 3u); // face 5 first: 3 0 4 7
}

TEST(VtkXmlCorrupt, Issue17PolyhedronFacesAreCheckedAndNamed) {
    const auto dir = scratchDir();
    const std::string legacy = "6  4 0 3 2 1  4 4 5 6 7  4 0 1 5 4  4 1 2 6 5  4 2 3 7 6  4 3 0 4 7";
    const auto check = [&](const std::string& name, const std::string& cells, const std::string& expected) {
        const std::string m = expectIoError(writeFile(dir / name, cubeVtu(kCubeCells + cells, 4)));
        EXPECT_TRUE(contains(m, expected)) << name << ": " << m;
    };
    check("none.vtu", "", "cell 0 is a polyhedron (VTK type 42), but <Cells> has no face arrays");
    check("half.vtu", asciiArray("Int64", "faces", legacy), "<Cells> has 'faces' but no 'faceoffsets'");
    check("point.vtu",
          asciiArray("Int64", "faces", "6  4 0 3 2 1  4 4 5 6 9  4 0 1 5 4  4 1 2 6 5  4 2 3 7 6  4 3 0 4 7") +
              asciiArray("Int64", "faceoffsets", "31 -1 -1 -1"),
          "faces[10] refers to point 9, but the piece has 9 points");
    check("two.vtu",
          asciiArray("Int64", "faces", "6  2 0 3  4 4 5 6 7  4 0 1 5 4  4 1 2 6 5  4 2 3 7 6  4 3 0 4 7 0 0") +
              asciiArray("Int64", "faceoffsets", "31 -1 -1 -1"),
          "faces[1] = 2 corners for face 0, expected at least 3");
    check("beyond.vtu", asciiArray("Int64", "faces", legacy) + asciiArray("Int64", "faceoffsets", "40 -1 -1 -1"),
          "faceoffsets[0] = 40, expected an end offset from 0 up to the 31 values of 'faces'");
    check("count.vtu",
          asciiArray("Int64", "faces", "7  4 0 3 2 1  4 4 5 6 7  4 0 1 5 4  4 1 2 6 5  4 2 3 7 6  4 3 0 4 7") +
              asciiArray("Int64", "faceoffsets", "31 -1 -1 -1"),
          "after 6 of its 7 faces");
    check("modern_missing.vtu",
          asciiArray("Int64", "face_connectivity", kCubeFaces) + asciiArray("Int64", "face_offsets", "4 8 12 16 20 24"),
          "no 'polyhedron_to_faces'");
    check("modern_face.vtu",
          asciiArray("Int64", "face_connectivity", kCubeFaces) + asciiArray("Int64", "face_offsets", "4 8 12 16 20 24") +
              asciiArray("Int64", "polyhedron_to_faces", "0 1 2 3 4 6") +
              asciiArray("Int64", "polyhedron_offsets", "6 6 6 6"),
          "polyhedron_to_faces[5] = 6, but face_offsets lists 6 faces");
    check("modern_offsets.vtu",
          asciiArray("Int64", "face_connectivity", kCubeFaces) + asciiArray("Int64", "face_offsets", "4 8 6 16 20 24") +
              asciiArray("Int64", "polyhedron_to_faces", "0 1 2 3 4 5") +
              asciiArray("Int64", "polyhedron_offsets", "6 6 6 6"),
          "face_offsets[2] = 6: expected offsets that do not decrease");
    check("modern_few.vtu",
          asciiArray("Int64", "face_connectivity", kCubeFaces) + asciiArray("Int64", "face_offsets", "4 8 12 16 20 24") +
              asciiArray("Int64", "polyhedron_to_faces", "0 1 2") + asciiArray("Int64", "polyhedron_offsets", "3 3 3 3"),
          "3 faces, expected at least 4");
}

// ---- corrupt files built by the writer and by hand ----------------------------------------------------

TEST(VtkXmlCorrupt, ConnectivityBeyondThePoints) {
    const auto dir = scratchDir();
    for (auto enc : {VtkXmlEncoding::Ascii, VtkXmlEncoding::Binary, VtkXmlEncoding::AppendedRaw}) {
        VtkXmlWriteOptions o;
        o.encoding = enc;
        const auto path = dir / "beyond.vtu";
        writeFile(path, vtkXmlBytes(tetVolume(99), o));
        const std::string m = expectIoError(path);
        EXPECT_TRUE(contains(m, "refers to point 99")) << m;
    }
}

TEST(VtkXmlCorrupt, UnknownCellType200) {
    const auto dir = scratchDir();
    VtkXmlWriteOptions o;
    o.encoding = VtkXmlEncoding::Ascii;
    std::string text = vtkXmlBytes(tetVolume(3), o);
    text = replaceOnce(text, "Name=\"types\" format=\"ascii\">\n          10",
                       "Name=\"types\" format=\"ascii\">\n          200");
    std::string m = expectIoError(writeFile(dir / "type200.vtu", text));
    EXPECT_TRUE(contains(m, "cell 0 has unknown VTK cell type 200")) << m;
    // The same in raw appended data: the types array is the last byte before the end of the data.
    o.encoding = VtkXmlEncoding::AppendedRaw;
    o.compress = false;
    std::string raw = vtkXmlBytes(tetVolume(3), o);
    const auto end = raw.rfind("\n  </AppendedData>");
    ASSERT_EQ(static_cast<unsigned char>(raw[end - 1]), 10u);
    raw[end - 1] = static_cast<char>(200);
    m = expectIoError(writeFile(dir / "type200raw.vtu", raw));
    EXPECT_TRUE(contains(m, "unknown VTK cell type 200")) << m;
}

TEST(VtkXmlCorrupt, ZlibBlockClaiming2To40Bytes) {
    const auto dir = scratchDir();
    Volume v;
    std::vector<glm::dvec3> p = {{0, 0, 0}, {1, 2, 3}};
    v.setPositions(p);
    v.finalize();
    VtkXmlWriteOptions o;
    o.encoding = VtkXmlEncoding::AppendedRaw;
    o.headerType = VtkXmlHeaderType::UInt64;
    const std::string bytes = vtkXmlBytes(v, o);
    const std::size_t data = bytes.find('_', bytes.find("<AppendedData")) + 1;
    auto patched = [&](std::uint64_t blockSize, std::uint64_t lastSize) {
        std::string s = bytes;
        std::memcpy(s.data() + data + 8, &blockSize, 8);
        std::memcpy(s.data() + data + 16, &lastSize, 8);
        return s;
    };
    const std::uint64_t big = std::uint64_t(1) << 40;
    // The claim does not match the points: refused before anything is allocated.
    std::string m = expectIoError(writeFile(dir / "claim.vtu", patched(big, 0)));
    EXPECT_TRUE(contains(m, "1099511627776")) << m;
    EXPECT_TRUE(contains(m, "at byte " + std::to_string(data))) << m;
    // The claim matches a NumberOfPoints that large: the compressed bytes cannot produce it.
    const std::uint64_t points = (std::uint64_t(1) << 32) - 1;
    std::string huge = replaceOnce(patched(points * 24, 0), "NumberOfPoints=\"2\"",
                                   "NumberOfPoints=\"" + std::to_string(points) + "\"");
    {
        const test::MemoryLimit plenty(test::kUnlimitedMemory); // past the memory check (issue 10)
        m = expectIoError(writeFile(dir / "ratio.vtu", huge));
    }
    EXPECT_TRUE(contains(m, "more than zlib can produce")) << m;
}

TEST(VtkXmlCorrupt, HandWrittenAsciiErrors) {
    const auto dir = scratchDir();
    const std::string good =
        threePointVtu("<DataArray type=\"Float32\" Name=\"p\" format=\"ascii\">1 2 3</DataArray>\n");
    ASSERT_EQ(readVolume(writeFile(dir / "good.vtu", good)).pointCount(), 3u);
    struct Case {
        const char* name;
        std::string text;
        const char* expect;
    };
    const Case cases[] = {
        {"non_numeric", replaceOnce(good, ">1 2 3<", ">1 abc 3<"), "expected a number, found 'abc'"},
        {"too_few", replaceOnce(good, ">1 2 3<", ">1 2     <"), "found 2 values, expected 3"},
        {"too_many", replaceOnce(good, ">1 2 3<", ">1 2 3 4<"), "more than the expected 3"},
        {"nan_point", replaceOnce(good, "0 0 0  1 0 0", "0 0 0  nan 0 0"),
         "point 1 has a non-finite coordinate"},
        {"more_points", replaceOnce(good, "NumberOfPoints=\"3\"", "NumberOfPoints=\"4\""),
         "expected 4 values"},
        {"huge_points", replaceOnce(good, "NumberOfPoints=\"3\"", "NumberOfPoints=\"4000000000\""),
         "can hold at most"},
        {"bad_count", replaceOnce(good, "NumberOfPoints=\"3\"", "NumberOfPoints=\"three\""),
         "non-negative integer"},
        {"wrong_root", replaceOnce(replaceOnce(good, "<VTKFile", "<VTKFool"), "</VTKFile>", "</VTKFool>"),
         "expected the root element <VTKFile>"},
        {"no_dataset",
         replaceOnce(replaceOnce(good, "<UnstructuredGrid>", "<Unstructured>"), "</UnstructuredGrid>",
                     "</Unstructured>"),
         "expected <UnstructuredGrid>"},
        {"bad_format", replaceOnce(good, "Name=\"p\" format=\"ascii\"", "Name=\"p\" format=\"hex\""),
         "expected format ascii, binary or appended"},
        {"bad_byte_order", replaceOnce(good, "LittleEndian", "MiddleEndian"), "byte_order"},
        {"appended_without_data",
         replaceOnce(good, "Name=\"p\" format=\"ascii\"", "Name=\"p\" format=\"appended\" offset=\"0\""),
         "has no <AppendedData>"},
        {"binary_garbage",
         replaceOnce(good, "Name=\"p\" format=\"ascii\">1 2 3", "Name=\"p\" format=\"binary\">DAAAAA#AAAA"),
         "invalid base64 character '#'"},
        {"three_components", replaceOnce(good, "NumberOfComponents=\"3\"", "NumberOfComponents=\"2\""),
         "expected 3"},
        {"missing_points", replaceOnce(replaceOnce(good, "<Points>", "<Pts>"), "</Points>", "</Pts>"),
         "no <Points>"},
        {"binary_junk_file", std::string("\x89PNG\r\n\x1a\n<garbage", 16), "at byte 0"},
    };
    const test::MemoryLimit plenty(test::kUnlimitedMemory); // huge_points: the file-size check (issue 10)
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const std::string m = expectIoError(writeFile(dir / (std::string(c.name) + ".vtu"), c.text));
        EXPECT_TRUE(contains(m, c.expect)) << m;
    }
}

TEST(VtkXmlCorrupt, EmptyFileAndDirectory) {
    const auto dir = scratchDir();
    const auto empty = writeFile(dir / "empty.vtu", "");
    try {
        (void)readVtkXml(FileBuffer::read(empty), {});
        FAIL() << "expected IoError";
    } catch (const IoError& e) {
        EXPECT_TRUE(contains(e.what(), empty.string() + ": at byte 0")) << e.what();
    }
    EXPECT_THROW((void)readVolume(empty), IoError);
    std::filesystem::create_directories(dir / "folder.vtu");
    try {
        (void)readVolume(dir / "folder.vtu");
        FAIL() << "expected IoError";
    } catch (const IoError& e) {
        EXPECT_TRUE(contains(e.what(), (dir / "folder.vtu").string())) << e.what();
    }
}

TEST(VtkXmlCorrupt, TruncatedWriterFilesOfEveryEncoding) {
    const auto dir = scratchDir();
    const Volume v = makeSmallVolume();
    for (auto enc : {VtkXmlEncoding::Ascii, VtkXmlEncoding::Binary, VtkXmlEncoding::AppendedRaw,
                     VtkXmlEncoding::AppendedBase64}) {
        for (bool compress : {false, true}) {
            VtkXmlWriteOptions o;
            o.encoding = enc;
            o.compress = compress;
            const std::string bytes = vtkXmlBytes(v, o);
            // Mid-header, inside the XML, and in the data (for appended files: inside the appended bytes).
            const std::size_t data = bytes.find("<AppendedData") != std::string::npos
                                         ? bytes.find('_', bytes.find("<AppendedData")) + 1
                                         : bytes.find("<Points>");
            for (std::size_t at : {std::size_t(10), std::size_t(60), bytes.size() / 3, data + 7,
                                   data + (bytes.size() - data) / 2, bytes.size() - 30}) {
                SCOPED_TRACE("encoding " + std::to_string(int(enc)) + " zlib " + std::to_string(compress) +
                             " truncated at " + std::to_string(at));
                expectIoError(writeFile(dir / "cut.vtu", bytes.substr(0, at)));
            }
        }
    }
}

TEST(VtkXmlCorrupt, RandomByteMutationsNeverCrash) {
    // Seeded mutations of small files of every encoding: each read either succeeds or throws IoError.
    // The polyhedral volume's face arrays too (issue 17).
    std::mt19937 rng(99);
    const Volume volumes[] = {makeSmallVolume(), makePolyhedralVolume()};
    std::size_t failures = 0, reads = 0;
    for (const Volume& v : volumes)
    for (auto enc : {VtkXmlEncoding::Ascii, VtkXmlEncoding::Binary, VtkXmlEncoding::AppendedRaw,
                     VtkXmlEncoding::AppendedBase64})
        for (bool compress : {false, true}) {
            VtkXmlWriteOptions o;
            o.encoding = enc;
            o.compress = compress;
            o.zlibBlockSize = 128;
            const std::string bytes = vtkXmlBytes(v, o);
            for (int round = 0; round < 150; ++round) {
                std::string mutated = bytes;
                const int edits = 1 + static_cast<int>(rng() % 4);
                for (int e = 0; e < edits; ++e)
                    mutated[rng() % mutated.size()] = static_cast<char>(rng() & 0xff);
                const FileBuffer f = FileBuffer::fromBytes("mutated.vtu", toBytes(mutated));
                ++reads;
                try {
                    (void)readVtkXml(f, {});
                } catch (const IoError& e) {
                    ++failures;
                    EXPECT_TRUE(contains(e.what(), "mutated.vtu")) << e.what();
                } catch (const std::exception& e) {
                    ADD_FAILURE() << "not an IoError: " << e.what();
                }
            }
        }
    EXPECT_GT(failures, reads / 4); // most mutations are detected
}

// ---- real data -------------------------------------------------------------------------------------------

TEST(VtkXmlRealData, BluntfinTets) {
    SLABCAST_REQUIRE_DATA(path, "bluntfin/bluntfin_tets.vtu");
    const Volume v = readVolume(path);
    EXPECT_EQ(v.pointCount(), 40960u);
    EXPECT_EQ(v.cells.size(), 187395u);
    EXPECT_EQ(v.skippedCells.total(), 0u);
    for (CellType t : v.cells.types)
        ASSERT_EQ(t, CellType::Tetra);
    const Field* density = v.findField("Density");
    ASSERT_NE(density, nullptr);
    EXPECT_NEAR(density->stats.min, 0.1926, 1e-4);
    EXPECT_NEAR(density->stats.max, 4.9775, 1e-4);
    const Field* energy = v.findField("StagnationEnergy");
    ASSERT_NE(energy, nullptr);
    EXPECT_NEAR(energy->stats.min, 0.769, 1e-3);
    EXPECT_NEAR(energy->stats.max, 25.161, 1e-3);
    ASSERT_NE(v.findField("Momentum_Magnitude"), nullptr);
    EXPECT_NEAR(v.findField("Momentum_Magnitude")->stats.max, 6.25568, 1e-4); // the file's RangeMax
    EXPECT_NE(v.findField("Momentum_Z"), nullptr);
    EXPECT_EQ(v.format, "VTK XML UnstructuredGrid (binary, zlib, UInt32 headers, little-endian)");
    // keepCells false drops the cells and keeps the points.
    const Volume points = readVolume(path, ReadOptions{{}, false});
    EXPECT_EQ(points.pointCount(), 40960u);
    EXPECT_TRUE(points.cells.empty());
}

TEST(VtkXmlRealData, FireUg) {
    SLABCAST_REQUIRE_DATA(path, "fire_ug/fire_ug.vtu");
    const Volume v = readVolume(path);
    EXPECT_EQ(v.pointCount(), 12323u);
    EXPECT_EQ(v.cells.size(), 10462u);
    for (CellType t : v.cells.types)
        ASSERT_EQ(t, CellType::Hexahedron);
    const Field* t = v.findField("t");
    ASSERT_NE(t, nullptr);
    EXPECT_NEAR(t->stats.min, 298.381, 1e-3); // README: 298..692
    EXPECT_NEAR(t->stats.max, 692.24, 1e-2);
    EXPECT_NEAR(v.findField("mfrac")->stats.max, 0.51559, 1e-5);
    for (const char* name : {"u", "v", "w", "mfrac", "uvw_Magnitude", "uvw_X"})
        EXPECT_NE(v.findField(name), nullptr) << name;
    EXPECT_EQ(v.format, "VTK XML UnstructuredGrid (appended base64, zlib, UInt32 headers, little-endian)");
}

TEST(VtkXmlRealData, RoundTripThroughTheWriter) {
    SLABCAST_REQUIRE_DATA(path, "fire_ug/fire_ug.vtu");
    const Volume v = readVolume(path);
    const auto out = scratchDir() / "fire_copy.vtu";
    writeVtkXml(v, out, {});
    expectSameVolume(v, readVolume(out), 1e-5);
}

TEST(VtkXmlRealData, CorruptedBluntfin) {
    SLABCAST_REQUIRE_DATA(path, "bluntfin/bluntfin_tets.vtu");
    const std::string bytes = readFileBytes(path);
    const auto dir = scratchDir();
    // Truncated: mid-header, mid-XML, inside the base64 data, near the end.
    for (std::size_t at :
         {std::size_t(30), std::size_t(300), std::size_t(1500), bytes.size() / 2, bytes.size() - 20}) {
        SCOPED_TRACE("truncated at " + std::to_string(at));
        expectIoError(writeFile(dir / "cut.vtu", bytes.substr(0, at)));
    }
    // A bad base64 character inside the Density data.
    const std::size_t density = bytes.find('>', bytes.find("Name=\"Density\"")) + 200;
    std::string bad = bytes;
    bad[density] = '!';
    std::string m = expectIoError(writeFile(dir / "bad64.vtu", bad));
    EXPECT_TRUE(contains(m, "at byte " + std::to_string(density) + ": invalid base64 character '!'")) << m;
    // More points than the data holds.
    m = expectIoError(writeFile(dir / "morepoints.vtu",
                                replaceOnce(bytes, "NumberOfPoints=\"40960\"", "NumberOfPoints=\"40961\"")));
    EXPECT_TRUE(contains(m, "point array 'Density'")) << m;
    // More cells than the data holds.
    m = expectIoError(writeFile(dir / "morecells.vtu",
                                replaceOnce(bytes, "NumberOfCells=\"187395\"", "NumberOfCells=\"987395\"")));
    EXPECT_TRUE(contains(m, "cell types")) << m;
    // Wrong magic.
    expectIoError(writeFile(dir / "magic.vtu", replaceOnce(bytes, "<VTKFile", "<VTKFool")));
}

TEST(VtkXmlRealData, CorruptedFireUg) {
    SLABCAST_REQUIRE_DATA(path, "fire_ug/fire_ug.vtu");
    const std::string bytes = readFileBytes(path);
    const auto dir = scratchDir();
    const std::size_t data = bytes.find('_', bytes.find("<AppendedData")) + 1;
    for (std::size_t at : {std::size_t(100), data - 40, data + 3, data + 100000, bytes.size() - 200}) {
        SCOPED_TRACE("truncated at " + std::to_string(at));
        expectIoError(writeFile(dir / "cut.vtu", bytes.substr(0, at)));
    }
    std::string m = expectIoError(
        writeFile(dir / "offset.vtu", replaceOnce(bytes, "offset=\"630220\"", "offset=\"9630220\"")));
    EXPECT_TRUE(contains(m, "beyond the end of the appended data")) << m;
    EXPECT_TRUE(contains(m, "cell types")) << m;
    m = expectIoError(writeFile(dir / "morepoints.vtu",
                                replaceOnce(bytes, "NumberOfPoints=\"12323\"", "NumberOfPoints=\"12324\"")));
    EXPECT_TRUE(contains(m, "point array 't'")) << m;
    // An offset that points into the middle of another array: its header is garbage.
    expectIoError(writeFile(dir / "shifted.vtu", replaceOnce(bytes, "offset=\"39276\"", "offset=\"39277\"")));
    // Non-numeric offset.
    m = expectIoError(
        writeFile(dir / "offsettext.vtu", replaceOnce(bytes, "offset=\"0\"", "offset=\"zero\"")));
    EXPECT_TRUE(contains(m, "non-negative integer")) << m;
}
