// SPDX-License-Identifier: BSD-3-Clause
#include "io/exr_writer.h"

#include "data/error.h"

#include <Iex.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>
#include <ImfTileDescription.h>
#include <ImfTiledOutputFile.h>
#include <half.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <set>
#include <string_view>
#include <system_error>
#include <vector>

namespace slabcast {
namespace {

constexpr int kMinTileSize = 8;
constexpr int kMaxTileSize = 4096;

// Attributes every EXR header carries or that OpenEXR manages itself: a string attribute of that name
// would change the file's meaning or fail to write.
constexpr std::array<std::string_view, 13> kReservedKeys = {
    "channels",         "compression",        "dataWindow", "displayWindow", "lineOrder",
    "pixelAspectRatio", "screenWindowCenter", "screenWindowWidth", "tiles", "type", "name", "version",
    "chunkCount"};

Imf::Compression toImf(ExrCompression c) {
    switch (c) {
    case ExrCompression::None: return Imf::NO_COMPRESSION;
    case ExrCompression::Rle: return Imf::RLE_COMPRESSION;
    case ExrCompression::Zips: return Imf::ZIPS_COMPRESSION;
    case ExrCompression::Zip: return Imf::ZIP_COMPRESSION;
    case ExrCompression::Piz: return Imf::PIZ_COMPRESSION;
    case ExrCompression::Pxr24: return Imf::PXR24_COMPRESSION;
    case ExrCompression::B44: return Imf::B44_COMPRESSION;
    case ExrCompression::B44a: return Imf::B44A_COMPRESSION;
    case ExrCompression::Dwaa: return Imf::DWAA_COMPRESSION;
    case ExrCompression::Dwab: return Imf::DWAB_COMPRESSION;
    }
    return Imf::ZIP_COMPRESSION;
}

ExrCompression fromImf(Imf::Compression c) {
    switch (c) {
    case Imf::NO_COMPRESSION: return ExrCompression::None;
    case Imf::RLE_COMPRESSION: return ExrCompression::Rle;
    case Imf::ZIPS_COMPRESSION: return ExrCompression::Zips;
    case Imf::ZIP_COMPRESSION: return ExrCompression::Zip;
    case Imf::PIZ_COMPRESSION: return ExrCompression::Piz;
    case Imf::PXR24_COMPRESSION: return ExrCompression::Pxr24;
    case Imf::B44_COMPRESSION: return ExrCompression::B44;
    case Imf::B44A_COMPRESSION: return ExrCompression::B44a;
    case Imf::DWAA_COMPRESSION: return ExrCompression::Dwaa;
    case Imf::DWAB_COMPRESSION: return ExrCompression::Dwab;
    default: return ExrCompression::None;
    }
}

std::string errnoText(int err) { return std::error_code(err, std::generic_category()).message(); }

// An OpenEXR output stream on a file we created ourselves (O_EXCL, so the temporary name is ours alone),
// buffered by stdio, that remembers any failure: OpenEXR writes the offset table from its destructors and
// swallows the exceptions there, so a failed final write is only visible through failed().
class TempFileStream : public Imf::OStream {
  public:
    TempFileStream(int fd, const std::string& displayName) : Imf::OStream(displayName.c_str()) {
        m_file = ::fdopen(fd, "wb");
        if (!m_file) {
            m_error = errno;
            ::close(fd);
        }
    }
    ~TempFileStream() override {
        if (m_file) std::fclose(m_file);
    }
    TempFileStream(const TempFileStream&) = delete;
    TempFileStream& operator=(const TempFileStream&) = delete;

    void write(const char c[], int n) override {
        if (failed()) return;
        if (n > 0 && std::fwrite(c, 1, static_cast<std::size_t>(n), m_file) != static_cast<std::size_t>(n))
            fail();
    }
    uint64_t tellp() override {
        if (failed()) return 0;
        const off_t pos = ::ftello(m_file);
        if (pos < 0) fail();
        return static_cast<uint64_t>(pos);
    }
    void seekp(uint64_t pos) override {
        if (failed()) return;
        if (::fseeko(m_file, static_cast<off_t>(pos), SEEK_SET) != 0) fail();
    }

    /// Flushes stdio, then the file to disk, and closes it; returns errno of the first failure, 0 if none.
    int finish() {
        if (m_file && m_error == 0) {
            if (std::fflush(m_file) != 0 || ::fsync(::fileno(m_file)) != 0) m_error = errno ? errno : EIO;
        }
        if (m_file) {
            if (std::fclose(m_file) != 0 && m_error == 0) m_error = errno ? errno : EIO;
            m_file = nullptr;
        }
        return m_error;
    }
    int error() const { return m_error; }

  private:
    // After the first failure every call is a no-op: OpenEXR's file destructors still write the offset
    // table, possibly while the first exception unwinds, where a second exception would terminate.
    bool failed() const { return m_error != 0 || !m_file; }
    [[noreturn]] void fail() {
        m_error = errno ? errno : EIO;
        throw Iex::IoExc(errnoText(m_error));
    }

    std::FILE* m_file = nullptr;
    int m_error = 0;
};

// Creates a new, uniquely named file next to `path`; returns its descriptor and sets `tempPath`.
int createTempFile(const std::filesystem::path& path, std::filesystem::path& tempPath) {
    static std::atomic<unsigned> counter{0};
    const std::filesystem::path folder = path.has_parent_path() ? path.parent_path() : ".";
    for (int attempt = 0; attempt < 100; ++attempt) {
        tempPath = folder / ("." + path.filename().string() + ".tmp" + std::to_string(::getpid()) + "-" +
                             std::to_string(counter.fetch_add(1)));
        const int fd = ::open(tempPath.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd >= 0) return fd;
        if (errno != EEXIST)
            throw IoError(path, "cannot create a temporary file in " + folder.string() + ": " + errnoText(errno));
    }
    throw IoError(path, "cannot find a free temporary file name in " + folder.string());
}

void validateOptions(int width, int height, const ExrWriteOptions& options) {
    const auto side = std::to_string(ImageRgba::kMaxImageSide);
    if (width < 1 || width > ImageRgba::kMaxImageSide || height < 1 || height > ImageRgba::kMaxImageSide)
        throw RangeError("EXR image of " + std::to_string(width) + " x " + std::to_string(height) +
                         " pixels: sides must be in [1, " + side + "]");
    if (options.tiled && (options.tileSize < kMinTileSize || options.tileSize > kMaxTileSize))
        throw RangeError("EXR tile size " + std::to_string(options.tileSize) + " outside [" +
                         std::to_string(kMinTileSize) + ", " + std::to_string(kMaxTileSize) + "]");
    std::set<std::string_view> seen;
    for (const auto& [key, value] : options.attributes) {
        if (key.empty()) throw RangeError("EXR attribute key is empty");
        if (std::find(kReservedKeys.begin(), kReservedKeys.end(), key) != kReservedKeys.end())
            throw RangeError("EXR attribute key \"" + key + "\" is reserved by the EXR format");
        if (!seen.insert(key).second) throw RangeError("EXR attribute key \"" + key + "\" given twice");
    }
}

} // namespace

struct ExrStreamWriter::Impl {
    std::filesystem::path path, tempPath;
    int width = 0, height = 0;
    ExrWriteOptions options;
    std::unique_ptr<TempFileStream> stream;
    std::unique_ptr<Imf::OutputFile> scanlineFile;
    std::unique_ptr<Imf::TiledOutputFile> tiledFile;
    int rowsWritten = 0;
    std::vector<glm::vec4> pending; // tiled: rows of the current tile row not written yet
    int pendingRows = 0;
    std::vector<Imath::half> halves;
    bool done = false;

    // Closes the OpenEXR file (its destructor writes the offset table) and the stream, removes the
    // temporary file. Never throws.
    void discard() {
        scanlineFile.reset();
        tiledFile.reset();
        stream.reset();
        std::error_code ignored;
        if (!tempPath.empty()) std::filesystem::remove(tempPath, ignored);
        done = true;
    }

    // Writes `rows` full rows starting at image row y0 from `first` (width pixels per row).
    void writeBand(const glm::vec4* first, int y0, int rows) {
        const bool half = options.pixelType == ExrPixelType::Half;
        const Imf::PixelType type = half ? Imf::HALF : Imf::FLOAT;
        const std::size_t count = static_cast<std::size_t>(rows) * static_cast<std::size_t>(width);
        if (half) {
            // OpenEXR does not convert pixel types on output: round to nearest here.
            halves.resize(count * 4);
            for (std::size_t i = 0; i < count; ++i)
                for (int c = 0; c < 4; ++c) halves[4 * i + std::size_t(c)] = Imath::half(first[i][c]);
        }
        const std::size_t xStride = half ? 4 * sizeof(Imath::half) : sizeof(glm::vec4);
        const std::size_t yStride = xStride * static_cast<std::size_t>(width);
        // OpenEXR only reads through the slices while writing.
        const char* base = half ? reinterpret_cast<const char*>(halves.data()) : reinterpret_cast<const char*>(first);
        const std::size_t channelBytes = half ? sizeof(Imath::half) : sizeof(float);
        const char* const names[] = {"R", "G", "B", "A"};
        Imf::FrameBuffer frameBuffer;
        for (int c = 0; c < 4; ++c)
            frameBuffer.insert(names[c], Imf::Slice::Make(type, base + std::size_t(c) * channelBytes,
                                                          Imath::V2i(0, y0), width, rows, xStride, yStride));
        if (tiledFile) {
            tiledFile->setFrameBuffer(frameBuffer);
            const int ty = y0 / options.tileSize;
            tiledFile->writeTiles(0, tiledFile->numXTiles() - 1, ty, ty);
        } else {
            scanlineFile->setFrameBuffer(frameBuffer);
            scanlineFile->writePixels(rows);
        }
    }
};

ExrStreamWriter::ExrStreamWriter(const std::filesystem::path& path, int width, int height,
                                 const ExrWriteOptions& options)
    : m_impl(std::make_unique<Impl>()) {
    validateOptions(width, height, options);
    Impl& d = *m_impl;
    d.path = path;
    d.width = width;
    d.height = height;
    d.options = options;
    const int fd = createTempFile(path, d.tempPath);
    try {
        d.stream = std::make_unique<TempFileStream>(fd, path.string());
        if (d.stream->error() != 0)
            throw IoError(path, "cannot open the temporary file: " + errnoText(d.stream->error()));
        try {
            Imf::Header header(width, height);
            header.compression() = toImf(options.compression);
            const Imf::PixelType type = options.pixelType == ExrPixelType::Half ? Imf::HALF : Imf::FLOAT;
            for (const char* name : {"R", "G", "B", "A"}) header.channels().insert(name, Imf::Channel(type));
            for (const auto& [key, value] : options.attributes) header.insert(key, Imf::StringAttribute(value));
            if (options.tiled) {
                header.setTileDescription(Imf::TileDescription(static_cast<unsigned>(options.tileSize),
                                                               static_cast<unsigned>(options.tileSize),
                                                               Imf::ONE_LEVEL));
                d.tiledFile = std::make_unique<Imf::TiledOutputFile>(*d.stream, header);
            } else {
                d.scanlineFile = std::make_unique<Imf::OutputFile>(*d.stream, header);
            }
        } catch (const std::exception& e) {
            throw IoError(path, std::string("cannot write EXR header: ") + e.what());
        }
    } catch (...) {
        d.discard();
        throw;
    }
}

ExrStreamWriter::~ExrStreamWriter() {
    if (m_impl && !m_impl->done) m_impl->discard();
}

int ExrStreamWriter::width() const { return m_impl->width; }
int ExrStreamWriter::height() const { return m_impl->height; }
int ExrStreamWriter::rowsWritten() const { return m_impl->rowsWritten; }

void ExrStreamWriter::writeRows(std::span<const glm::vec4> pixels) {
    Impl& d = *m_impl;
    if (d.done) throw RangeError("ExrStreamWriter: writeRows after commit or a failure");
    const std::size_t w = static_cast<std::size_t>(d.width);
    if (pixels.size() % w != 0)
        throw RangeError("ExrStreamWriter: " + std::to_string(pixels.size()) +
                         " pixels are not whole rows of " + std::to_string(d.width));
    const std::size_t rows = pixels.size() / w;
    if (rows > static_cast<std::size_t>(d.height - d.rowsWritten))
        throw RangeError("ExrStreamWriter: " + std::to_string(rows) + " rows given, " +
                         std::to_string(d.height - d.rowsWritten) + " left of " + std::to_string(d.height));
    try {
        if (!d.tiledFile) {
            // Bands of 64 scanlines bound the half conversion buffer.
            for (std::size_t r = 0; r < rows; r += 64) {
                const int n = int(std::min<std::size_t>(64, rows - r));
                d.writeBand(pixels.data() + r * w, d.rowsWritten, n);
                d.rowsWritten += n;
            }
        } else {
            // Tiles need whole tile rows: gather rows until one is complete (or the image ends).
            const int tile = d.options.tileSize;
            std::size_t r = 0;
            while (r < rows) {
                const int y0 = d.rowsWritten - d.pendingRows;
                const int bandRows = std::min(tile, d.height - y0);
                const int take = int(std::min<std::size_t>(std::size_t(bandRows - d.pendingRows), rows - r));
                if (d.pendingRows == 0 && take == bandRows) {
                    d.writeBand(pixels.data() + r * w, y0, bandRows); // no copy needed
                } else {
                    d.pending.insert(d.pending.end(), pixels.begin() + std::ptrdiff_t(r * w),
                                     pixels.begin() + std::ptrdiff_t((r + std::size_t(take)) * w));
                    d.pendingRows += take;
                    if (d.pendingRows == bandRows) {
                        d.writeBand(d.pending.data(), y0, bandRows);
                        d.pending.clear();
                        d.pendingRows = 0;
                    }
                }
                d.rowsWritten += take;
                r += std::size_t(take);
            }
        }
    } catch (const std::exception& e) {
        d.discard();
        throw IoError(d.path, std::string("cannot write EXR: ") + e.what());
    }
}

void ExrStreamWriter::commit() {
    Impl& d = *m_impl;
    if (d.done) throw RangeError("ExrStreamWriter: commit after commit or a failure");
    if (d.rowsWritten != d.height) {
        d.discard();
        throw RangeError("ExrStreamWriter: commit after " + std::to_string(d.rowsWritten) + " of " +
                         std::to_string(d.height) + " rows");
    }
    d.scanlineFile.reset(); // writes the offset table
    d.tiledFile.reset();
    const int err = d.stream->finish();
    if (err != 0) {
        d.discard();
        throw IoError(d.path, "cannot write EXR: " + errnoText(err));
    }
    d.stream.reset();
    std::error_code ec;
    std::filesystem::rename(d.tempPath, d.path, ec);
    if (ec) {
        const std::string temp = d.tempPath.filename().string();
        d.discard();
        throw IoError(d.path, "cannot rename " + temp + " onto it: " + ec.message());
    }
    d.done = true;
}

const char* exrCompressionName(ExrCompression compression) {
    switch (compression) {
    case ExrCompression::None: return "none";
    case ExrCompression::Rle: return "rle";
    case ExrCompression::Zips: return "zips";
    case ExrCompression::Zip: return "zip";
    case ExrCompression::Piz: return "piz";
    case ExrCompression::Pxr24: return "pxr24";
    case ExrCompression::B44: return "b44";
    case ExrCompression::B44a: return "b44a";
    case ExrCompression::Dwaa: return "dwaa";
    case ExrCompression::Dwab: return "dwab";
    }
    return "?";
}

void writeExr(const std::filesystem::path& path, const ImageRgba& image, const ExrWriteOptions& options) {
    if (image.empty()) throw RangeError("cannot write an empty image (0 x 0) as EXR; sides must be >= 1");
    ExrStreamWriter writer(path, image.width(), image.height(), options);
    writer.writeRows(image.pixels());
    writer.commit();
}

namespace {

ImageRgba readImage(const std::filesystem::path& path) {
    Imf::InputFile file(path.c_str());
    const Imath::Box2i dw = file.header().dataWindow();
    const std::int64_t w = std::int64_t{dw.max.x} - dw.min.x + 1, h = std::int64_t{dw.max.y} - dw.min.y + 1;
    if (w < 1 || h < 1 || w > ImageRgba::kMaxImageSide || h > ImageRgba::kMaxImageSide ||
        w * h > ImageRgba::kMaxImagePixels)
        throw IoError(path, "data window of " + std::to_string(w) + " x " + std::to_string(h) +
                                " pixels outside the supported image size (sides [1, 65536], at most 2^28 pixels)");
    ImageRgba image(static_cast<int>(w), static_cast<int>(h));
    const std::size_t xStride = sizeof(glm::vec4), yStride = xStride * static_cast<std::size_t>(w);
    char* base = reinterpret_cast<char*>(image.pixels().data());
    Imf::FrameBuffer frameBuffer;
    const char* names[] = {"R", "G", "B", "A"};
    for (int c = 0; c < 4; ++c)
        frameBuffer.insert(names[c], Imf::Slice::Make(Imf::FLOAT, base + c * sizeof(float), dw, xStride, yStride,
                                                      1, 1, c == 3 ? 1.0 : 0.0));
    file.setFrameBuffer(frameBuffer);
    file.readPixels(dw.min.y, dw.max.y);
    return image;
}

} // namespace

ImageRgba readExr(const std::filesystem::path& path) {
    try {
        return readImage(path);
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw IoError(path, std::string("cannot read EXR: ") + e.what());
    }
}

ExrInfo readExrInfo(const std::filesystem::path& path) {
    try {
        Imf::InputFile file(path.c_str());
        const Imf::Header& header = file.header();
        ExrInfo info;
        const Imath::Box2i dw = header.dataWindow();
        info.width = dw.max.x - dw.min.x + 1;
        info.height = dw.max.y - dw.min.y + 1;
        info.compression = fromImf(header.compression());
        const Imf::ChannelList& channels = header.channels();
        const Imf::Channel* typed = channels.findChannel("R");
        for (auto it = channels.begin(); it != channels.end(); ++it) {
            info.channels.emplace_back(it.name());
            if (!typed) typed = &it.channel();
        }
        if (typed) info.pixelType = typed->type == Imf::HALF ? ExrPixelType::Half : ExrPixelType::Float;
        if (header.hasTileDescription()) {
            info.tiled = true;
            info.tileWidth = static_cast<int>(header.tileDescription().xSize);
            info.tileHeight = static_cast<int>(header.tileDescription().ySize);
        }
        for (auto it = header.begin(); it != header.end(); ++it) {
            // OpenEXR's own bookkeeping ("type" of a part) is not one of ours.
            if (std::find(kReservedKeys.begin(), kReservedKeys.end(), std::string_view(it.name())) !=
                kReservedKeys.end())
                continue;
            if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
                info.attributes.emplace_back(it.name(), s->value());
        }
        std::sort(info.attributes.begin(), info.attributes.end());
        return info;
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw IoError(path, std::string("cannot read EXR header: ") + e.what());
    }
}

} // namespace slabcast
