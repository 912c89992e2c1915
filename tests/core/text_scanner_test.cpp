// SPDX-License-Identifier: BSD-3-Clause
#include "data/error.h"
#include "io/file_buffer.h"
#include "io/text_scanner.h"
#include "test_support.h"

#include <cmath>
#include <functional>

using namespace slabcast;

namespace {

std::string messageOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const IoError& e) {
        return e.what();
    }
    return {};
}

} // namespace

TEST(TextScanner, TokensNumbersAndLines) {
    TextScanner s("f.txt", "POINTS 3 float\r\n1.5 -2e3 +4\n  1D2 nan\n");
    s.expectWord("points");
    EXPECT_EQ(s.nextInt("count", 0, 10), 3);
    EXPECT_EQ(s.expectToken("type"), "float");
    EXPECT_DOUBLE_EQ(s.nextDouble("x"), 1.5);
    EXPECT_DOUBLE_EQ(s.nextDouble("y"), -2000.0);
    EXPECT_DOUBLE_EQ(s.nextDouble("z"), 4.0);
    EXPECT_EQ(s.line(), 2u);
    EXPECT_DOUBLE_EQ(s.nextDouble("fortran"), 100.0);
    EXPECT_TRUE(std::isnan(s.nextDouble("nan")));
    EXPECT_TRUE(s.atEnd());
    EXPECT_FALSE(s.next().has_value());
}

TEST(TextScanner, ErrorsNameFileLineAndExpectation) {
    const std::string m1 = messageOf([] {
        TextScanner s("data.vtk", "a\nb\nPOINTS x");
        s.skipLine();
        s.skipLine();
        s.expectWord("POINTS");
        (void)s.nextInt("the point count");
    });
    EXPECT_NE(m1.find("data.vtk: line 3: expected the point count (an integer), found 'x'"), std::string::npos) << m1;
    const std::string m2 = messageOf([] {
        TextScanner s("data.vtk", "7");
        (void)s.nextInt("count", 0, 5);
    });
    EXPECT_NE(m2.find("in [0, 5], found 7"), std::string::npos) << m2;
    const std::string m3 = messageOf([] {
        TextScanner s("data.vtk", "1 2");
        (void)s.nextDouble("x");
        (void)s.nextDouble("y");
        (void)s.nextDouble("z");
    });
    EXPECT_NE(m3.find("expected z, found the end of the file"), std::string::npos) << m3;
}

TEST(TextScanner, Separators) {
    TextScanner s("a.csv", "x,y;z\n1,,2");
    s.setSeparators(",;");
    EXPECT_EQ(s.expectToken("a"), "x");
    EXPECT_EQ(s.expectToken("b"), "y");
    EXPECT_EQ(s.expectToken("c"), "z");
    EXPECT_EQ(s.restOfLine(), "");
    EXPECT_EQ(s.restOfLine(), "1,,2");
}

TEST(ByteCursor, BoundsAndByteOrder) {
    std::vector<std::byte> bytes = {std::byte{0}, std::byte{0}, std::byte{1}, std::byte{2}, std::byte{0xff}};
    const FileBuffer file = FileBuffer::fromBytes("b.bin", bytes);
    ByteCursor big(file, 0, std::endian::big);
    EXPECT_EQ(big.read<std::uint32_t>(), 0x00000102u);
    ByteCursor little(file, 0, std::endian::little);
    EXPECT_EQ(little.read<std::uint32_t>(), 0x02010000u);
    const std::string m = messageOf([&] { (void)little.read<std::uint32_t>("the cell count"); });
    EXPECT_NE(m.find("b.bin: at byte 4: expected the cell count (4 bytes), but only 1 bytes remain"),
              std::string::npos)
        << m;
    // A header claiming 2^62 values is refused without allocating.
    const std::string huge = messageOf([&] { little.require(std::uint64_t(1) << 62, 8, "points"); });
    EXPECT_NE(huge.find("more than 2^64"), std::string::npos) << huge;
    std::vector<double> out(1);
    ByteCursor c(file, 1, std::endian::big);
    c.readArray<std::uint16_t, double>(out, "a short");
    EXPECT_EQ(out[0], 1.0);
}

TEST(FileBuffer, MissingDirectoryAndEmpty) {
    const auto dir = test::scratchDir();
    EXPECT_NE(messageOf([&] { FileBuffer::read(dir / "nope.vtu"); }).find("no such file"), std::string::npos);
    EXPECT_NE(messageOf([&] { FileBuffer::read(dir); }).find("is a directory"), std::string::npos);
    test::writeFile(dir / "empty.vtk", "");
    EXPECT_TRUE(FileBuffer::read(dir / "empty.vtk").empty());
    test::writeFile(dir / "some.txt", "hello");
    EXPECT_EQ(FileBuffer::read(dir / "some.txt").text(), "hello");
}
