// SPDX-License-Identifier: BSD-3-Clause
#include "io/exr_writer.h"

#include "data/error.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdint>
#include <filesystem>
#include <random>
#include <span>

namespace slabcast {
namespace {

namespace fs = std::filesystem;

// Uniform in [lo, hi) from raw 32-bit draws (distributions differ across standard libraries).
float draw(std::mt19937& rng, float lo, float hi) {
    return lo + (hi - lo) * static_cast<float>(static_cast<double>(rng()) / 4294967296.0);
}

ImageRgba randomImage(int width, int height, unsigned seed, float lo = -2.0f, float hi = 3.0f) {
    std::mt19937 rng(seed);
    ImageRgba image(width, height);
    for (glm::vec4& p : image.pixels())
        p = glm::vec4(draw(rng, lo, hi), draw(rng, lo, hi), draw(rng, lo, hi), draw(rng, 0.0f, 1.0f));
    return image;
}

bool bitwiseEqual(const ImageRgba& a, const ImageRgba& b) {
    if (a.width() != b.width() || a.height() != b.height()) return false;
    for (std::size_t i = 0; i < a.pixelCount(); ++i)
        for (int c = 0; c < 4; ++c)
            if (a.pixels()[i][c] != b.pixels()[i][c]) return false;
    return true;
}

std::size_t countEntries(const fs::path& dir) {
    std::size_t n = 0;
    for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir)) ++n;
    return n;
}

TEST(ExrWriter, FloatRoundTripIsExactForLosslessCompressions) {
    const fs::path dir = test::scratchDir();
    // Odd sizes, so that the last block of 16 (zip) or 32 (piz) lines is partial.
    const ImageRgba image = randomImage(37, 53, 7);
    for (ExrCompression c : {ExrCompression::None, ExrCompression::Rle, ExrCompression::Zips, ExrCompression::Zip,
                             ExrCompression::Piz}) {
        SCOPED_TRACE(exrCompressionName(c));
        const fs::path path = dir / (std::string("float_") + exrCompressionName(c) + ".exr");
        writeExr(path, image, {.pixelType = ExrPixelType::Float, .compression = c});
        EXPECT_TRUE(bitwiseEqual(readExr(path), image));
        const ExrInfo info = readExrInfo(path);
        EXPECT_EQ(info.width, 37);
        EXPECT_EQ(info.height, 53);
        EXPECT_EQ(info.pixelType, ExrPixelType::Float);
        EXPECT_EQ(info.compression, c);
        EXPECT_FALSE(info.tiled);
        EXPECT_EQ(info.channels, (std::vector<std::string>{"A", "B", "G", "R"}));
    }
}

TEST(ExrWriter, HalfRoundTripIsWithinHalfPrecision) {
    const fs::path dir = test::scratchDir();
    const ImageRgba image = randomImage(64, 33, 11, -100.0f, 100.0f);
    const fs::path path = dir / "half.exr";
    writeExr(path, image); // defaults: half, zip, scanline
    const ImageRgba back = readExr(path);
    ASSERT_EQ(back.width(), 64);
    ASSERT_EQ(back.height(), 33);
    bool anyDifferent = false;
    for (std::size_t i = 0; i < image.pixelCount(); ++i)
        for (int c = 0; c < 4; ++c) {
            const float x = image.pixels()[i][c], y = back.pixels()[i][c];
            // Round to nearest with an 11-bit significand: relative error <= 2^-11; absolute 2^-25 near 0.
            EXPECT_LE(std::abs(x - y), std::abs(x) * 0x1p-11f + 0x1p-25f) << "pixel " << i << " channel " << c;
            anyDifferent = anyDifferent || x != y;
        }
    EXPECT_TRUE(anyDifferent) << "random floats should not all be representable as half";
    const ExrInfo info = readExrInfo(path);
    EXPECT_EQ(info.pixelType, ExrPixelType::Half);
    EXPECT_EQ(info.compression, ExrCompression::Zip);
}

TEST(ExrWriter, TiledRoundTripWithPartialTiles) {
    const fs::path dir = test::scratchDir();
    const ImageRgba image = randomImage(70, 45, 13);
    for (ExrCompression c : {ExrCompression::None, ExrCompression::Zip, ExrCompression::Piz}) {
        SCOPED_TRACE(exrCompressionName(c));
        const fs::path path = dir / (std::string("tiled_") + exrCompressionName(c) + ".exr");
        writeExr(path, image, {.pixelType = ExrPixelType::Float, .compression = c, .tiled = true, .tileSize = 16});
        EXPECT_TRUE(bitwiseEqual(readExr(path), image));
        const ExrInfo info = readExrInfo(path);
        EXPECT_TRUE(info.tiled);
        EXPECT_EQ(info.tileWidth, 16);
        EXPECT_EQ(info.tileHeight, 16);
    }
}

TEST(ExrWriter, TiledEqualsScanline) {
    const fs::path dir = test::scratchDir();
    const ImageRgba image = randomImage(50, 20, 17);
    writeExr(dir / "scan.exr", image);
    writeExr(dir / "tile.exr", image, {.tiled = true, .tileSize = 8});
    EXPECT_TRUE(bitwiseEqual(readExr(dir / "scan.exr"), readExr(dir / "tile.exr")));
}

TEST(ExrWriter, SinglePixelImage) {
    const fs::path dir = test::scratchDir();
    ImageRgba image(1, 1, glm::vec4(0.25f, 0.5f, 0.125f, 0.75f));
    writeExr(dir / "one.exr", image, {.pixelType = ExrPixelType::Float});
    EXPECT_TRUE(bitwiseEqual(readExr(dir / "one.exr"), image));
}

TEST(ExrWriter, StringAttributesArePresent) {
    const fs::path dir = test::scratchDir();
    const fs::path path = dir / "attrs.exr";
    ExrWriteOptions options;
    options.attributes = {{"slabcast:camera", "eye 1,2,3 centre 0,0,0 up 0,0,1 angle 30"},
                          {"slabcast:transferFunction", "ramp"},
                          {"comments", "with \"quotes\" and\nnewline"},
                          {"slabcast:empty", ""}};
    writeExr(path, randomImage(4, 4, 3), options);
    const ExrInfo info = readExrInfo(path);
    const std::vector<std::pair<std::string, std::string>> expected = {
        {"comments", "with \"quotes\" and\nnewline"},
        {"slabcast:camera", "eye 1,2,3 centre 0,0,0 up 0,0,1 angle 30"},
        {"slabcast:empty", ""},
        {"slabcast:transferFunction", "ramp"}};
    EXPECT_EQ(info.attributes, expected);
}

TEST(ExrWriter, BadOptionsThrowRangeErrorAndWriteNothing) {
    const fs::path dir = test::scratchDir();
    const ImageRgba image = randomImage(4, 4, 5);
    EXPECT_THROW(writeExr(dir / "a.exr", ImageRgba()), RangeError);
    EXPECT_THROW(writeExr(dir / "a.exr", image, {.tiled = true, .tileSize = 7}), RangeError);
    EXPECT_THROW(writeExr(dir / "a.exr", image, {.tiled = true, .tileSize = 4097}), RangeError);
    ExrWriteOptions reserved;
    reserved.attributes = {{"compression", "zip"}};
    EXPECT_THROW(writeExr(dir / "a.exr", image, reserved), RangeError);
    ExrWriteOptions empty;
    empty.attributes = {{"", "x"}};
    EXPECT_THROW(writeExr(dir / "a.exr", image, empty), RangeError);
    ExrWriteOptions duplicate;
    duplicate.attributes = {{"k", "1"}, {"k", "2"}};
    EXPECT_THROW(writeExr(dir / "a.exr", image, duplicate), RangeError);
    // A tile size is ignored for scanline files.
    EXPECT_NO_THROW(writeExr(dir / "b.exr", image, {.tiled = false, .tileSize = 1}));
    EXPECT_EQ(countEntries(dir), 1u);
}

TEST(ExrWriter, MissingFolderThrowsIoErrorNamingThePath) {
    const fs::path dir = test::scratchDir();
    const fs::path path = dir / "no_such_folder" / "out.exr";
    try {
        writeExr(path, randomImage(4, 4, 1));
        FAIL() << "expected IoError";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
        EXPECT_EQ(e.path(), path);
    }
    EXPECT_FALSE(fs::exists(dir / "no_such_folder"));
    EXPECT_EQ(countEntries(dir), 0u);
}

TEST(ExrWriter, FolderThatIsAFileThrowsIoError) {
    const fs::path dir = test::scratchDir();
    test::writeFile(dir / "plain_file", "not a folder");
    EXPECT_THROW(writeExr(dir / "plain_file" / "out.exr", randomImage(4, 4, 1)), IoError);
    EXPECT_EQ(countEntries(dir), 1u);
    EXPECT_EQ(test::readFileBytes(dir / "plain_file"), "not a folder");
}

TEST(ExrWriter, OverwriteReplacesTheFile) {
    const fs::path dir = test::scratchDir();
    const fs::path path = dir / "out.exr";
    writeExr(path, randomImage(8, 8, 1), {.pixelType = ExrPixelType::Float});
    const ImageRgba second = randomImage(9, 5, 2);
    writeExr(path, second, {.pixelType = ExrPixelType::Float});
    EXPECT_TRUE(bitwiseEqual(readExr(path), second));
    EXPECT_EQ(countEntries(dir), 1u);
}

// A write that fails half way (the file size limit makes write() fail with EFBIG; this works as root too,
// unlike a read-only folder) leaves the previous file intact and no temporary file.
TEST(ExrWriter, FailedWriteKeepsThePreviousFile) {
    const fs::path dir = test::scratchDir();
    const fs::path path = dir / "out.exr";
    const ImageRgba old = randomImage(8, 8, 21);
    writeExr(path, old, {.pixelType = ExrPixelType::Float});
    const std::string oldBytes = test::readFileBytes(path);

    rlimit saved{};
    ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
    if (saved.rlim_max != RLIM_INFINITY && saved.rlim_max < 65536) GTEST_SKIP() << "file size limit too low";
    auto* previousHandler = std::signal(SIGXFSZ, SIG_IGN);
    rlimit limited = saved;
    limited.rlim_cur = 64 * 1024;
    ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &limited), 0);
    bool threw = false;
    try {
        // 256 x 256 x 16 bytes uncompressed = 1 MiB, well over the 64 KiB limit.
        writeExr(path, randomImage(256, 256, 22), {.pixelType = ExrPixelType::Float,
                                                    .compression = ExrCompression::None});
    } catch (const IoError& e) {
        threw = true;
        EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    }
    ::setrlimit(RLIMIT_FSIZE, &saved);
    std::signal(SIGXFSZ, previousHandler);
    EXPECT_TRUE(threw);
    EXPECT_EQ(test::readFileBytes(path), oldBytes);
    EXPECT_TRUE(bitwiseEqual(readExr(path), old));
    EXPECT_EQ(countEntries(dir), 1u);
}

TEST(ExrWriter, UnwritableFolderKeepsThePreviousFile) {
    if (::geteuid() == 0) GTEST_SKIP() << "root ignores folder permissions (FailedWriteKeepsThePreviousFile covers it)";
    const fs::path dir = test::scratchDir() / "locked";
    fs::create_directories(dir);
    const fs::path path = dir / "out.exr";
    const ImageRgba old = randomImage(8, 8, 31);
    writeExr(path, old, {.pixelType = ExrPixelType::Float});
    fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_THROW(writeExr(path, randomImage(8, 8, 32)), IoError);
    fs::permissions(dir, fs::perms::owner_all);
    EXPECT_TRUE(bitwiseEqual(readExr(path), old));
    EXPECT_EQ(countEntries(dir), 1u);
}

TEST(ExrStreamWriter, BandsOfAnyHeightGiveTheSameFileContent) {
    const fs::path dir = test::scratchDir();
    const ImageRgba image = randomImage(45, 70, 51);
    for (bool tiled : {false, true})
        for (ExrPixelType type : {ExrPixelType::Float, ExrPixelType::Half}) {
            SCOPED_TRACE(tiled ? "tiled" : "scanline");
            ExrWriteOptions options;
            options.pixelType = type;
            options.tiled = tiled;
            options.tileSize = 16;
            writeExr(dir / "whole.exr", image, options);
            fs::remove(dir / "bands.exr");
            {
                ExrStreamWriter writer(dir / "bands.exr", 45, 70, options);
                int row = 0;
                for (int band : {7, 1, 16, 30, 0, 16}) { // uneven bands straddling tile rows
                    writer.writeRows(std::span(image.pixels()).subspan(std::size_t(row) * 45, std::size_t(band) * 45));
                    row += band;
                }
                EXPECT_EQ(writer.rowsWritten(), 70);
                EXPECT_FALSE(fs::exists(dir / "bands.exr")); // not before commit
                writer.commit();
            }
            EXPECT_TRUE(bitwiseEqual(readExr(dir / "bands.exr"), readExr(dir / "whole.exr")));
            EXPECT_EQ(readExrInfo(dir / "bands.exr").tiled, tiled);
            EXPECT_EQ(countEntries(dir), 2u);
        }
}

TEST(ExrStreamWriter, UnfinishedWritesLeaveNoFile) {
    const fs::path dir = test::scratchDir();
    const ImageRgba image = randomImage(10, 10, 61);
    writeExr(dir / "old.exr", image);
    const std::string oldBytes = test::readFileBytes(dir / "old.exr");
    {
        ExrStreamWriter writer(dir / "old.exr", 10, 10);
        writer.writeRows(std::span(image.pixels()).first(50));
        EXPECT_THROW(writer.writeRows(std::span(image.pixels()).first(7)), RangeError); // not whole rows
        EXPECT_THROW(writer.writeRows(image.pixels()), RangeError);                     // 10 rows, 5 left
        EXPECT_THROW(writer.commit(), RangeError);                                      // 5 rows missing
        EXPECT_THROW(writer.commit(), RangeError);                                      // finished
    }
    { ExrStreamWriter abandoned(dir / "old.exr", 10, 10); } // destroyed before commit
    EXPECT_EQ(test::readFileBytes(dir / "old.exr"), oldBytes);
    EXPECT_EQ(countEntries(dir), 1u);
    EXPECT_THROW(ExrStreamWriter(dir / "x.exr", 0, 10), RangeError);
    EXPECT_THROW(ExrStreamWriter(dir / "x.exr", 65537, 10), RangeError);
    EXPECT_THROW(ExrStreamWriter(dir / "missing" / "x.exr", 10, 10), IoError);
    EXPECT_EQ(countEntries(dir), 1u);
}

TEST(ExrReader, NotAnExrFileThrowsIoError) {
    const fs::path dir = test::scratchDir();
    const fs::path path = test::writeFile(dir / "fake.exr", "this is not an EXR file at all");
    try {
        readExr(path);
        FAIL() << "expected IoError";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    }
    EXPECT_THROW(readExrInfo(path), IoError);
    EXPECT_THROW(readExr(dir / "missing.exr"), IoError);
}

TEST(ExrReader, TruncatedFileThrowsIoError) {
    const fs::path dir = test::scratchDir();
    const fs::path path = dir / "full.exr";
    writeExr(path, randomImage(32, 32, 41), {.pixelType = ExrPixelType::Float, .compression = ExrCompression::None});
    const std::string bytes = test::readFileBytes(path);
    const fs::path cut = test::writeFile(dir / "cut.exr", std::string_view(bytes).substr(0, bytes.size() / 2));
    EXPECT_THROW(readExr(cut), IoError);
}

} // namespace
} // namespace slabcast
