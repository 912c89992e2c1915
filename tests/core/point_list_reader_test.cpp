// SPDX-License-Identifier: BSD-3-Clause
#include "io/volume_reader.h"

#include "test_support.h"

#include <glm/geometric.hpp>

#include <cmath>
#include <cstdio>
#include <random>

using namespace slabcast;
using slabcast::test::readFileBytes;
using slabcast::test::scratchDir;
using slabcast::test::writeFile;

namespace {

Volume readText(const std::string& name, const std::string& text) {
    return readPointList(FileBuffer::read(writeFile(scratchDir() / name, text)), {});
}

/// Reading `text` throws an IoError naming the file and `line`, whose message contains `part`.
void expectLineError(const std::string& text, std::uint64_t line, const std::string& part) {
    const auto path = writeFile(scratchDir() / "bad.csv", text);
    try {
        readPointList(FileBuffer::read(path), {});
        ADD_FAILURE() << "no IoError (expected line " << line << ": ..." << part << ")";
    } catch (const IoError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find(path.string()), std::string::npos) << m;
        EXPECT_NE(m.find("line " + std::to_string(line) + ":"), std::string::npos) << m;
        EXPECT_NE(m.find(part), std::string::npos) << m;
    }
}

std::vector<float> values(const Volume& v, const std::string& field) {
    const Field* f = v.findField(field);
    EXPECT_NE(f, nullptr) << field;
    return f ? f->values : std::vector<float>{};
}

} // namespace

TEST(PointListReader, EnzoPointsCsv) {
    SLABCAST_REQUIRE_DATA(csv, "enzo_amr/enzo_points.csv");
    const Volume v = readPointList(FileBuffer::read(csv), {});
    EXPECT_EQ(v.pointCount(), 27077u);
    EXPECT_TRUE(v.cells.empty());
    ASSERT_EQ(v.fields.size(), 4u);
    EXPECT_EQ(v.fields[0].name, "dark_matter_density");
    EXPECT_EQ(v.fields[1].name, "density");
    EXPECT_EQ(v.fields[2].name, "temperature");
    EXPECT_EQ(v.fields[3].name, "totalenergy");
    // data/README.md: density 6e-28 .. 1.6e-21 g/cm^3.
    const FieldStats& d = v.fields[1].stats;
    EXPECT_GT(d.min, 5.5e-28);
    EXPECT_LT(d.min, 6.5e-28);
    EXPECT_GT(d.max, 1.55e-21);
    EXPECT_LT(d.max, 1.65e-21);
    EXPECT_EQ(d.nanCount, 0u);
    for (const Field& f : v.fields) EXPECT_EQ(f.stats.nanCount, 0u) << f.name;
    // The first data row: 0.03125,0.03125,0.03125,0.0291078,6.240405e-28,998.3686,0.0001206865
    EXPECT_NEAR(v.absolutePosition(0).x, 0.03125, 1e-7);
    EXPECT_FLOAT_EQ(v.fields[1].values[0], 6.240405e-28f);
    EXPECT_FLOAT_EQ(v.fields[2].values[0], 998.3686f);
    EXPECT_EQ(sniffFormat(FileBuffer::read(csv)), FileFormat::PointList);
    EXPECT_EQ(readVolume(csv).pointCount(), 27077u);
}

TEST(PointListReader, EnzoPointsCsvCorrupted) {
    SLABCAST_REQUIRE_DATA(csv, "enzo_amr/enzo_points.csv");
    const std::string text = readFileBytes(csv);
    const auto dir = scratchDir();
    // Truncated mid-row: line 3 ends after its x.
    {
        const std::size_t third = text.find('\n', text.find('\n', text.find('\n') + 1) + 1);
        const std::string cut = text.substr(0, text.find(',', third + 1));
        const auto p = writeFile(dir / "cut.csv", cut);
        try {
            readPointList(FileBuffer::read(p), {});
            ADD_FAILURE();
        } catch (const IoError& e) {
            EXPECT_NE(std::string(e.what()).find("line 4: expected 7 columns"), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
        }
    }
    // Non-numeric text in the middle of the file.
    {
        std::string bad = text;
        const std::size_t at = bad.find("998.3686");
        bad.replace(at, 8, "998.3x86");
        const auto p = writeFile(dir / "text.csv", bad);
        try {
            readPointList(FileBuffer::read(p), {});
            ADD_FAILURE();
        } catch (const IoError& e) {
            EXPECT_NE(std::string(e.what()).find("line 2: column 'temperature': expected a number, found '998.3x86'"),
                      std::string::npos)
                << e.what();
        }
    }
    // Header only: an empty cloud.
    const Volume empty = readPointList(FileBuffer::read(writeFile(dir / "header.csv", text.substr(0, text.find('\n') + 1))), {});
    EXPECT_EQ(empty.pointCount(), 0u);
    EXPECT_EQ(empty.fields.size(), 4u);
    // Empty file; a directory.
    EXPECT_THROW(readPointList(FileBuffer::read(writeFile(dir / "empty.csv", "")), {}), IoError);
    EXPECT_THROW(readPointList(FileBuffer::read(dir), {}), IoError);
}

TEST(PointListReader, Separators) {
    const std::string rows[] = {"x,y,z,t\n1,2,3,4\n5,6,7,8\n", "x;y;z;t\n1;2;3;4\n5;6;7;8\n",
                                "x\ty\tz\tt\n1\t2\t3\t4\n5\t6\t7\t8\n", "x y z t\n1 2 3 4\n  5   6\t7 8  \n",
                                "x, y, z, t\n1, 2, 3, 4\n5 , 6 , 7 , 8\n"};
    const char* expectedFormat[] = {"comma", "semicolon", "tab", "whitespace", "comma"};
    for (std::size_t i = 0; i < std::size(rows); ++i) {
        SCOPED_TRACE(rows[i]);
        const Volume v = readText("sep.txt", rows[i]);
        ASSERT_EQ(v.pointCount(), 2u);
        EXPECT_EQ(v.absolutePosition(1), glm::dvec3(5, 6, 7));
        EXPECT_EQ(values(v, "t"), (std::vector<float>{4, 8}));
        EXPECT_NE(v.format.find(expectedFormat[i]), std::string::npos) << v.format;
    }
}

TEST(PointListReader, QuotedHeadersAndParaViewNames) {
    // As ParaView's CSV writer writes them: quoted names, Points:0..2, vector components NAME:0..2.
    const Volume v = readText("pv.csv",
                              "\"Density\",\"Velocity:0\",\"Velocity:1\",\"Velocity:2\",\"Points:0\",\"Points:1\",\"Points:2\"\n"
                              "1.5,3,0,4,0,0,0\n"
                              "2.5,0,1,0,1,0,0\n");
    ASSERT_EQ(v.pointCount(), 2u);
    EXPECT_EQ(v.absolutePosition(1), glm::dvec3(1, 0, 0));
    EXPECT_EQ(values(v, "Density"), (std::vector<float>{1.5f, 2.5f}));
    EXPECT_EQ(values(v, "Velocity_Magnitude"), (std::vector<float>{5, 1}));
    EXPECT_EQ(values(v, "Velocity_Z"), (std::vector<float>{4, 0}));
    EXPECT_EQ(v.findField("Velocity:0"), nullptr);
    // Quoted names with the separator, an escaped quote, upper case and units.
    const Volume w = readText("q.csv", "\"X [m]\",\"Y(m)\",\"z\",\"a,b\",\"say \"\"hi\"\"\",\"Points:5\"\n1,2,3,4,5,6\n");
    ASSERT_EQ(w.pointCount(), 1u);
    EXPECT_EQ(w.absolutePosition(0), glm::dvec3(1, 2, 3));
    EXPECT_EQ(values(w, "a,b"), (std::vector<float>{4}));
    EXPECT_EQ(values(w, "say \"hi\""), (std::vector<float>{5}));
    EXPECT_EQ(values(w, "Points:5"), (std::vector<float>{6})); // a lone component stays a scalar
    // Quoted numbers are numbers.
    EXPECT_EQ(values(readText("qn.csv", "x,y,z,v\n\"1\",\"2\",\"3\",\"4.5\"\n"), "v"), (std::vector<float>{4.5f}));
}

TEST(PointListReader, CommentsBlankLinesAndCrlf) {
    const Volume v = readText("c.csv",
                              "# written by a test\r\n% another comment\r\n\r\nx,y,z,v\r\n1,2,3,4\r\n# mid-file comment\r\n"
                              "\r\n5,6,7,8\r\n");
    ASSERT_EQ(v.pointCount(), 2u);
    EXPECT_EQ(values(v, "v"), (std::vector<float>{4, 8}));
    EXPECT_EQ(v.absolutePosition(1), glm::dvec3(5, 6, 7));
    // No final newline; a UTF-8 byte order mark.
    const Volume w = readText("bom.csv", "\xEF\xBB\xBFx,y,z\n1,2,3");
    EXPECT_EQ(w.pointCount(), 1u);
    EXPECT_TRUE(w.fields.empty());
    // Line numbers count comments and the CR LF ends.
    expectLineError("# c\r\n# c\r\nx,y,z\r\n1,2,3\r\n1,2\r\n", 5, "expected 3 columns");
}

TEST(PointListReader, MissingValuesAreNaN) {
    const Volume v = readText("m.csv", "x,y,z,a,b\n0,0,0,,1\n1,0,0,nan,NaN\n2,0,0,3,\n");
    ASSERT_EQ(v.pointCount(), 3u);
    const Field* a = v.findField("a");
    const Field* b = v.findField("b");
    ASSERT_TRUE(a && b);
    EXPECT_TRUE(std::isnan(a->values[0]));
    EXPECT_TRUE(std::isnan(a->values[1]));
    EXPECT_EQ(a->values[2], 3.0f);
    EXPECT_EQ(a->stats.nanCount, 2u);
    EXPECT_EQ(b->stats.nanCount, 2u);
    EXPECT_EQ(b->stats.min, 1.0);
    bool warned = false;
    for (const std::string& w : v.warnings) warned |= w.find("'a': 2 NaN") != std::string::npos;
    EXPECT_TRUE(warned);
    // Tab-separated: two tabs are an empty value.
    const Volume t = readText("t.tsv", "x\ty\tz\ta\tb\n0\t0\t0\t\t1\n");
    EXPECT_TRUE(std::isnan(values(t, "a")[0]));
    EXPECT_EQ(values(t, "b")[0], 1.0f);
    // A trailing separator on every line (spreadsheet export) is not a column.
    const Volume s = readText("trail.csv", "x,y,z,a,\n0,0,0,1,\n1,1,1,2\n");
    EXPECT_EQ(s.fields.size(), 1u);
    EXPECT_EQ(values(s, "a"), (std::vector<float>{1, 2}));
}

TEST(PointListReader, DecimalCommaWithSemicolons) {
    const Volume v = readText("de.csv", "x;y;z;T\n1,5;2;3;20,25\n");
    ASSERT_EQ(v.pointCount(), 1u);
    EXPECT_EQ(v.absolutePosition(0), glm::dvec3(1.5, 2, 3));
    EXPECT_EQ(values(v, "T")[0], 20.25f);
}

TEST(PointListReader, WrongColumnCounts) {
    expectLineError("x,y,z,v\n1,2,3,4\n1,2,3\n", 3, "expected 4 columns (as named by the header on line 1), found 3");
    expectLineError("x,y,z,v\n1,2,3,4,5\n", 2, "expected 4 columns");
    expectLineError("# c\nx y z\n1 2 3 4\n", 3, "found 4");
}

TEST(PointListReader, NonNumericValues) {
    expectLineError("x,y,z,density\n1,2,3,4\n1,2,3,abc\n", 3, "column 'density': expected a number, found 'abc'");
    expectLineError("x,y,z\n1,2,3\n1,two,3\n", 3, "column 'y'");
    expectLineError("x,y,z\n1,2,3\n1,2,\"3\n", 3, "unterminated quote");
}

TEST(PointListReader, NaNCoordinates) {
    expectLineError("x,y,z\n1,2,3\n1,nan,3\n", 3, "the y coordinate (column 'y') is 'nan'");
    expectLineError("x,y,z\n1,2,3\n4,5,6\n,2,3\n", 4, "the x coordinate (column 'x') is empty");
    expectLineError("x,y,z\n1,2,inf\n", 2, "z coordinate");
}

TEST(PointListReader, HeaderProblems) {
    expectLineError("a,b,c\n1,2,3\n", 1, "the header names no x column");
    expectLineError("x,y,density\n1,2,3\n", 1, "no z column");
    expectLineError("x,y,z,X\n1,2,3,4\n", 1, "columns 1 and 4 both name the x coordinate");
    expectLineError("# only comments\n\n% here\n", 3, "expected a header line");
    expectLineError("\"x,y,z\n", 1, "unterminated quote");
    // A binary file given as a point list.
    const auto p = writeFile(scratchDir() / "bin.csv", std::string("x,y,z\n\0\1\2", 9));
    EXPECT_THROW(readPointList(FileBuffer::read(p), {}), IoError);
}

TEST(PointListReader, DuplicateValueNamesAreKeptApart) {
    const Volume v = readText("d.csv", "x,y,z,v,v\n0,0,0,1,2\n");
    EXPECT_EQ(values(v, "v"), (std::vector<float>{1}));
    EXPECT_EQ(values(v, "v_2"), (std::vector<float>{2}));
}

TEST(PointListReader, RandomCloudRoundTrip) {
    // Seeded raw draws; values printed with enough digits survive exactly in float.
    std::mt19937 rng(1234);
    std::string text = "# random cloud\nX Y Z value\n";
    std::vector<glm::dvec3> pts;
    std::vector<float> vals;
    for (int i = 0; i < 2000; ++i) {
        const glm::dvec3 p(double(rng() % 100000) / 1000.0, double(rng() % 100000) / 1000.0 - 1e5,
                           double(rng() % 100000) / 1000.0 + 1e6);
        const float val = float(rng() % 1000000) * 1e-30f;
        pts.push_back(p);
        vals.push_back(val);
        char line[160];
        std::snprintf(line, sizeof line, "%.3f\t%.3f %.3f   %.9g\n", p.x, p.y, p.z, double(val));
        text += line;
    }
    const Volume v = readText("r.txt", text);
    ASSERT_EQ(v.pointCount(), pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) {
        ASSERT_NEAR(glm::length(v.absolutePosition(i) - pts[i]), 0.0, 1e-2) << i;
        ASSERT_EQ(v.fields[0].values[i], vals[i]) << i;
    }
}

TEST(PointListReader, RandomByteMutationsGiveAVolumeOrAnIoError) {
    std::mt19937 rng(99);
    const std::string base = "# c\n\"x\",\"y\",\"z\",\"v:0\",\"v:1\",w\n1,2,3,4,5,6\n7,8,9,10,11,12\n-1,2.5e3,3,,nan,0\n";
    const char alphabet[] = ",;\t \"\n\r#%xyz0123456789.e-+naINF:";
    int ok = 0, failed = 0;
    for (int round = 0; round < 500; ++round) {
        std::string t = base;
        for (std::uint32_t k = 0, n = 1 + rng() % 3; k < n; ++k)
            t[rng() % t.size()] = alphabet[rng() % (sizeof(alphabet) - 1)];
        try {
            const Volume v = readText("m.csv", t);
            for (const Field& f : v.fields) ASSERT_EQ(f.values.size(), v.pointCount());
            ++ok;
        } catch (const IoError& e) {
            EXPECT_NE(std::string(e.what()).find("line "), std::string::npos) << e.what();
            ++failed;
        }
    }
    EXPECT_GT(ok, 0);
    EXPECT_GT(failed, 0);
}
