// SPDX-License-Identifier: BSD-3-Clause
// VTK XML reader: .vtu, .vts, .vtr, .vti, .vtp and their parallel forms (.pvtu ...). The XML part is read
// by a small tag scanner (vtk_xml_reader.h); data arrays may be ascii, inline base64 ("binary") or
// appended (raw bytes or base64), optionally zlib-compressed in VTK's block layout.
#include "io/vtk_xml_reader.h"

#include "data/memory_budget.h"
#include "io/codec.h"
#include "io/text_scanner.h"
#include "io/volume_reader.h"
#include "io/vtk_cell_types.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <deque>
#include <limits>
#include <memory>
#include <optional>

namespace slabcast {

// ---- XML tag scanner --------------------------------------------------------------------------------

const XmlAttribute* XmlElement::attribute(std::string_view attributeName) const {
    for (const XmlAttribute& a : attributes)
        if (a.name == attributeName) return &a;
    return nullptr;
}

std::vector<const XmlElement*> XmlDocument::children(const XmlElement& parent, std::string_view name) const {
    std::vector<const XmlElement*> out;
    for (std::size_t i : parent.children)
        if (elements[i].name == name) out.push_back(&elements[i]);
    return out;
}

const XmlElement* XmlDocument::child(const XmlElement& parent, std::string_view name) const {
    for (std::size_t i : parent.children)
        if (elements[i].name == name) return &elements[i];
    return nullptr;
}

namespace {

bool isSpace(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n';
}
bool isNameStart(char c) {
    const auto u = static_cast<unsigned char>(c);
    return std::isalpha(u) || c == '_' || c == ':' || u >= 0x80;
}
bool isNameChar(char c) {
    return isNameStart(c) || std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '.';
}

/// A token or character for messages: at most 40 printable characters, quoted.
std::string shown(std::string_view s) {
    std::string out(s.substr(0, 40));
    for (char& c : out)
        if (!std::isprint(static_cast<unsigned char>(c))) c = '?';
    return "'" + out + (s.size() > 40 ? "...'" : "'");
}

std::string decodeEntities(std::string_view raw) {
    if (raw.find('&') == std::string_view::npos) return std::string(raw);
    std::string out;
    for (std::size_t i = 0; i < raw.size(); ++i) {
        if (raw[i] != '&') {
            out += raw[i];
            continue;
        }
        const std::size_t semi = raw.find(';', i);
        const std::string_view name =
            semi == std::string_view::npos ? std::string_view() : raw.substr(i + 1, semi - i - 1);
        char c = 0;
        if (name == "amp")
            c = '&';
        else if (name == "lt")
            c = '<';
        else if (name == "gt")
            c = '>';
        else if (name == "quot")
            c = '"';
        else if (name == "apos")
            c = '\'';
        else if (name.size() > 1 && name[0] == '#') {
            const bool hex = name[1] == 'x' || name[1] == 'X';
            unsigned long code = 0;
            try {
                code = std::stoul(std::string(name.substr(hex ? 2 : 1)), nullptr, hex ? 16 : 10);
            } catch (...) {
                code = 0;
            }
            if (code > 0 && code < 128) c = static_cast<char>(code);
        }
        if (c == 0) {
            out += '&'; // not an entity we know: keep the text as it is
            continue;
        }
        out += c;
        i = semi;
    }
    return out;
}

std::string_view readName(std::string_view t, std::size_t& p) {
    const std::size_t start = p;
    if (p < t.size() && isNameStart(t[p])) {
        ++p;
        while (p < t.size() && isNameChar(t[p]))
            ++p;
    }
    return t.substr(start, p - start);
}

} // namespace

XmlDocument scanXmlTags(const FileBuffer& file) {
    const std::string_view t = file.text();
    const auto& path = file.path();
    auto fail = [&](std::size_t at, const std::string& message) -> void {
        throw IoError::atByte(path, at, message);
    };
    constexpr auto npos = std::string_view::npos;

    XmlDocument doc;
    std::vector<std::size_t> open;
    bool rootDone = false;
    std::size_t pos = t.starts_with("\xEF\xBB\xBF") ? 3 : 0;
    while (pos < t.size()) {
        const std::size_t lt = t.find('<', pos);
        if (open.empty()) {
            const std::size_t textEnd = lt == npos ? t.size() : lt;
            for (std::size_t i = pos; i < textEnd; ++i)
                if (!isSpace(t[i]))
                    fail(i, rootDone ? "unexpected text " + shown(t.substr(i, 20)) + " after the root element"
                                     : "expected '<' of an XML tag, found " + shown(t.substr(i, 20)));
        }
        if (lt == npos) break;
        pos = lt;
        auto skipPast = [&](std::string_view terminator, std::string_view what) {
            const std::size_t e = t.find(terminator, pos + 2);
            if (e == npos) fail(pos, "unterminated " + std::string(what));
            pos = e + terminator.size();
        };
        if (t.compare(pos, 4, "<!--") == 0) {
            skipPast("-->", "comment");
            continue;
        }
        if (t.compare(pos, 9, "<![CDATA[") == 0) {
            skipPast("]]>", "CDATA section");
            continue;
        }
        if (t.compare(pos, 2, "<?") == 0) {
            skipPast("?>", "processing instruction");
            continue;
        }
        if (t.compare(pos, 2, "<!") == 0) {
            skipPast(">", "declaration");
            continue;
        }

        if (t.compare(pos, 2, "</") == 0) {
            std::size_t p = pos + 2;
            const std::string_view name = readName(t, p);
            if (name.empty()) fail(pos, "expected an element name after '</'");
            while (p < t.size() && isSpace(t[p]))
                ++p;
            if (p >= t.size() || t[p] != '>') fail(pos, "unterminated end tag </" + std::string(name) + ">");
            if (open.empty()) fail(pos, "end tag </" + std::string(name) + "> without a start tag");
            XmlElement& e = doc.elements[open.back()];
            if (e.name != name)
                fail(pos, "expected </" + std::string(e.name) + "> (opened at byte " +
                              std::to_string(e.offset) + "), found </" + std::string(name) + ">");
            e.contentEnd = pos;
            open.pop_back();
            rootDone = open.empty();
            pos = p + 1;
            continue;
        }

        if (rootDone && open.empty()) fail(pos, "a second root element after the first one ended");
        XmlElement e;
        e.offset = pos;
        std::size_t p = pos + 1;
        e.name = readName(t, p);
        if (e.name.empty()) fail(pos, "expected an element name after '<', found " + shown(t.substr(p, 20)));
        const std::string tagName(e.name);
        bool selfClosing = false;
        for (;;) {
            while (p < t.size() && isSpace(t[p]))
                ++p;
            if (p >= t.size()) fail(pos, "unterminated tag <" + tagName + "> (the file ends inside it)");
            if (t[p] == '>') {
                ++p;
                break;
            }
            if (t[p] == '/') {
                if (p + 1 < t.size() && t[p + 1] == '>') {
                    selfClosing = true;
                    p += 2;
                    break;
                }
                fail(p, "expected '/>' in <" + tagName + ">");
            }
            const std::size_t attrOffset = p;
            const std::string_view attrName = readName(t, p);
            if (attrName.empty())
                fail(p, "expected an attribute name, '>' or '/>' in <" + tagName + ">, found " +
                            shown(t.substr(p, 20)));
            while (p < t.size() && isSpace(t[p]))
                ++p;
            if (p >= t.size() || t[p] != '=')
                fail(p, "expected '=' after attribute " + std::string(attrName) + " of <" + tagName + ">");
            ++p;
            while (p < t.size() && isSpace(t[p]))
                ++p;
            if (p >= t.size() || (t[p] != '"' && t[p] != '\''))
                fail(p, "expected a quoted value for attribute " + std::string(attrName) + " of <" + tagName +
                            ">");
            const std::size_t close = t.find(t[p], p + 1);
            if (close == npos)
                fail(attrOffset,
                     "unterminated value of attribute " + std::string(attrName) + " of <" + tagName + ">");
            const std::string_view raw = t.substr(p + 1, close - p - 1);
            if (raw.find('<') != npos)
                fail(attrOffset, "'<' in the value of attribute " + std::string(attrName) + " of <" +
                                     tagName + "> (a missing quote?)");
            e.attributes.push_back({attrName, decodeEntities(raw), attrOffset});
            p = close + 1;
        }
        e.contentBegin = e.contentEnd = p;
        const std::size_t index = doc.elements.size();
        if (!open.empty()) doc.elements[open.back()].children.push_back(index);
        doc.elements.push_back(std::move(e));
        pos = p;
        if (selfClosing) {
            rootDone = rootDone || open.empty();
            continue;
        }
        open.push_back(index);
        if (tagName == "AppendedData") {
            std::size_t u = p;
            while (u < t.size() && isSpace(t[u]))
                ++u;
            if (u >= t.size() || t[u] != '_')
                fail(u, "expected '_' to begin the appended data of <AppendedData> (at byte " +
                            std::to_string(doc.elements[index].offset) + ")");
            doc.appendedBegin = u + 1;
            doc.appendedElement = index;
            const XmlAttribute* encoding = doc.elements[index].attribute("encoding");
            const std::string opened =
                "<AppendedData> opened at byte " + std::to_string(doc.elements[index].offset);
            if (encoding && encoding->value == "base64") {
                // base64 text cannot contain '<': the data ends at the end tag.
                const std::size_t end = t.find('<', u + 1);
                if (end == npos) fail(t.size(), "the file ends inside " + opened + " (truncated?)");
                if (t.compare(end, 15, "</AppendedData>") != 0)
                    fail(end, "expected </AppendedData> after the base64 data of " + opened);
                doc.appendedEnd = end;
            } else {
                // Raw bytes may contain anything; the end tag is searched from the back of the file.
                const std::size_t end = t.rfind("</AppendedData>");
                if (end == npos || end < u)
                    fail(t.size(), "the file ends inside " + opened + ": no </AppendedData> (truncated?)");
                doc.appendedEnd = end;
            }
            doc.elements[index].contentEnd = doc.appendedEnd;
            return doc; // nothing after the appended data matters
        }
    }
    if (doc.elements.empty()) fail(pos, "no XML element found, expected <VTKFile ...>");
    if (!open.empty()) {
        const XmlElement& e = doc.elements[open.back()];
        fail(t.size(), "the file ends inside <" + std::string(e.name) + "> opened at byte " +
                           std::to_string(e.offset) + " (truncated?)");
    }
    return doc;
}

// ---- Data arrays ------------------------------------------------------------------------------------

namespace {

enum class DataType {
    Int8,
    UInt8,
    Int16,
    UInt16,
    Int32,
    UInt32,
    Int64,
    UInt64,
    Float32,
    Float64,
    String,
    Bit
};

std::optional<DataType> parseDataType(std::string_view s) {
    static const std::pair<std::string_view, DataType> kNames[] = {
        {"Int8", DataType::Int8},
        {"UInt8", DataType::UInt8},
        {"Int16", DataType::Int16},
        {"UInt16", DataType::UInt16},
        {"Int32", DataType::Int32},
        {"UInt32", DataType::UInt32},
        {"Int64", DataType::Int64},
        {"UInt64", DataType::UInt64},
        {"Float32", DataType::Float32},
        {"Float64", DataType::Float64},
        {"String", DataType::String},
        {"Bit", DataType::Bit},
        // Names of old VTK versions and of some third-party writers (C type names).
        {"Char", DataType::Int8},
        {"SignedChar", DataType::Int8},
        {"UnsignedChar", DataType::UInt8},
        {"Short", DataType::Int16},
        {"UnsignedShort", DataType::UInt16},
        {"Int", DataType::Int32},
        {"UnsignedInt", DataType::UInt32},
        {"Long", DataType::Int64},
        {"UnsignedLong", DataType::UInt64},
        {"LongLong", DataType::Int64},
        {"UnsignedLongLong", DataType::UInt64},
        {"IdType", DataType::Int64},
        {"vtkIdType", DataType::Int64},
        {"Float", DataType::Float32},
        {"Double", DataType::Float64},
    };
    for (const auto& [name, type] : kNames)
        if (s.size() == name.size() && std::equal(s.begin(), s.end(), name.begin(), [](char a, char b) {
                return std::tolower(static_cast<unsigned char>(a)) ==
                       std::tolower(static_cast<unsigned char>(b));
            }))
            return type;
    return std::nullopt;
}

std::size_t typeSize(DataType t) {
    switch (t) {
    case DataType::Int8:
    case DataType::UInt8:
        return 1;
    case DataType::Int16:
    case DataType::UInt16:
        return 2;
    case DataType::Int32:
    case DataType::UInt32:
    case DataType::Float32:
        return 4;
    case DataType::Int64:
    case DataType::UInt64:
    case DataType::Float64:
        return 8;
    case DataType::String:
    case DataType::Bit:
        return 1;
    }
    return 1;
}

bool isNumeric(DataType t) {
    return t != DataType::String && t != DataType::Bit;
}
bool isInteger(DataType t) {
    return isNumeric(t) && t != DataType::Float32 && t != DataType::Float64;
}

std::string_view typeName(DataType t) {
    static constexpr std::string_view kNames[] = {"Int8",  "UInt8",  "Int16",   "UInt16",  "Int32",  "UInt32",
                                                  "Int64", "UInt64", "Float32", "Float64", "String", "Bit"};
    return kNames[static_cast<int>(t)];
}

enum EncodingBit : unsigned { kAscii = 1, kBinary = 2, kAppendedRaw = 4, kAppendedBase64 = 8 };

/// One file's parsed XML and the attributes of its <VTKFile> element.
struct FileContext {
    explicit FileContext(const FileBuffer& f) : file(f), doc(scanXmlTags(f)) { parseRoot(); }

    const FileBuffer& file;
    XmlDocument doc;
    std::string type;
    std::endian order = std::endian::little;
    std::size_t headerBytes = 4;
    std::string compressor;
    bool appendedBase64 = false;
    unsigned encodings = 0;
    bool compressedUsed = false;
    std::size_t lineCacheOffset = 0;
    std::uint64_t lineCacheLine = 1;

    const std::filesystem::path& path() const { return file.path(); }
    [[noreturn]] void fail(std::size_t offset, const std::string& message) const {
        throw IoError::atByte(file.path(), offset, message);
    }

    void parseRoot() {
        const XmlElement& root = doc.root();
        if (root.name != "VTKFile")
            fail(root.offset, "expected the root element <VTKFile>, found <" + std::string(root.name) + ">");
        const XmlAttribute* t = root.attribute("type");
        if (!t) fail(root.offset, "<VTKFile> has no type attribute");
        type = t->value;
        if (const XmlAttribute* a = root.attribute("byte_order")) {
            if (a->value == "LittleEndian")
                order = std::endian::little;
            else if (a->value == "BigEndian")
                order = std::endian::big;
            else
                fail(a->offset, "expected byte_order LittleEndian or BigEndian, found " + shown(a->value));
        }
        if (const XmlAttribute* a = root.attribute("header_type")) {
            if (a->value == "UInt32")
                headerBytes = 4;
            else if (a->value == "UInt64")
                headerBytes = 8;
            else
                fail(a->offset, "expected header_type UInt32 or UInt64, found " + shown(a->value));
        }
        if (const XmlAttribute* a = root.attribute("compressor")) compressor = a->value;
        if (doc.appendedElement) {
            const XmlElement& ap = doc.elements[*doc.appendedElement];
            const XmlAttribute* enc = ap.attribute("encoding");
            if (!enc || enc->value == "raw")
                appendedBase64 = false;
            else if (enc->value == "base64")
                appendedBase64 = true;
            else
                fail(enc->offset, "expected AppendedData encoding raw or base64, found " + shown(enc->value));
        }
    }

    std::uint64_t lineAt(std::size_t offset) {
        const std::string_view t = file.text();
        if (offset < lineCacheOffset) {
            lineCacheOffset = 0;
            lineCacheLine = 1;
        }
        lineCacheLine +=
            static_cast<std::uint64_t>(std::count(t.begin() + static_cast<std::ptrdiff_t>(lineCacheOffset),
                                                  t.begin() + static_cast<std::ptrdiff_t>(offset), '\n'));
        lineCacheOffset = offset;
        return lineCacheLine;
    }

    /// Throws unless the arrays are zlib-compressed or not compressed at all.
    bool zlib(std::size_t offset) const {
        if (compressor.empty()) return false;
        if (compressor == "vtkZLibDataCompressor") return true;
        if (compressor == "vtkLZ4DataCompressor" || compressor == "vtkLZMADataCompressor")
            fail(offset, compressor +
                             " blocks are not supported (only vtkZLibDataCompressor); save the file with "
                             "zlib or without compression");
        fail(offset, "compressor " + shown(compressor) + " is not supported (only vtkZLibDataCompressor)");
    }
};

/// Sequential bytes of one binary array: raw appended bytes or decoded base64.
class ByteSource {
  public:
    virtual ~ByteSource() = default;
    virtual std::size_t offset() const = 0;         ///< absolute file offset, for messages
    virtual std::uint64_t maxRemaining() const = 0; ///< upper bound on the bytes left
    /// Exactly `n` bytes; the span stays valid until the next read.
    virtual std::span<const std::byte> read(std::size_t n, std::string_view what) = 0;
};

class RawSource final : public ByteSource {
  public:
    RawSource(const FileBuffer& f, std::size_t begin, std::size_t end)
        : m_file(f), m_pos(begin), m_end(end) {}
    std::size_t offset() const override { return m_pos; }
    std::uint64_t maxRemaining() const override { return m_end - m_pos; }
    std::span<const std::byte> read(std::size_t n, std::string_view what) override {
        if (n > m_end - m_pos)
            throw IoError::atByte(m_file.path(), m_pos,
                                  "expected " + std::string(what) + " (" + std::to_string(n) +
                                      " bytes), but only " + std::to_string(m_end - m_pos) +
                                      " bytes of appended data remain");
        auto out = m_file.bytes().subspan(m_pos, n);
        m_pos += n;
        return out;
    }

  private:
    const FileBuffer& m_file;
    std::size_t m_pos, m_end;
};

class Base64Source final : public ByteSource {
  public:
    Base64Source(const FileBuffer& f, std::size_t begin, std::size_t end)
        : m_decoder(f.path(), f.text(), begin, end) {}
    std::size_t offset() const override { return m_decoder.offset(); }
    std::uint64_t maxRemaining() const override { return m_decoder.maxRemaining(); }
    std::span<const std::byte> read(std::size_t n, std::string_view what) override {
        m_buffer.clear();
        m_decoder.read(n, m_buffer, what);
        return m_buffer;
    }

  private:
    Base64Decoder m_decoder;
    std::vector<std::byte> m_buffer;
};

std::uint64_t readHeaderWord(FileContext& ctx, ByteSource& src, std::string_view what) {
    const auto bytes = src.read(ctx.headerBytes, what);
    std::uint64_t v = 0;
    if (ctx.headerBytes == 4) {
        std::uint32_t w;
        std::memcpy(&w, bytes.data(), 4);
        v = ctx.order == std::endian::native ? w : byteSwapped(w);
    } else {
        std::memcpy(&v, bytes.data(), 8);
        if (ctx.order != std::endian::native) v = byteSwapped(v);
    }
    return v;
}

struct Decoded {
    std::vector<std::byte> storage;
    std::span<const std::byte> bytes;
};

std::string describeCount(std::uint64_t values, DataType type) {
    return std::to_string(values) + " values of " + std::string(typeName(type));
}

/// Reads a binary array's header and data (uncompressed or zlib blocks). `expectedValues`, when known, is
/// checked against the header before anything is allocated.
Decoded decodeBinary(FileContext& ctx, ByteSource& src, DataType type,
                     std::optional<std::uint64_t> expectedValues, const std::string& what) {
    const std::size_t size = typeSize(type);
    const std::size_t headerOffset = src.offset();
    const bool zlib = ctx.zlib(headerOffset);
    std::optional<std::uint64_t> expectedBytes;
    if (expectedValues) {
        if (*expectedValues > std::numeric_limits<std::uint64_t>::max() / size)
            ctx.fail(headerOffset,
                     what + ": " + std::to_string(*expectedValues) + " values are more than 2^64 bytes");
        expectedBytes = *expectedValues * size;
    }
    auto checkTotal = [&](std::uint64_t total, const char* source) {
        if (expectedBytes && total != *expectedBytes)
            ctx.fail(headerOffset, what + ": the " + source + " says " + std::to_string(total) +
                                       " bytes, expected " + std::to_string(*expectedBytes) + " (" +
                                       describeCount(*expectedValues, type) + ")");
        if (!expectedBytes && total % size != 0)
            ctx.fail(headerOffset, what + ": the " + source + " says " + std::to_string(total) +
                                       " bytes, not a multiple of the " + std::to_string(size) + "-byte " +
                                       std::string(typeName(type)));
    };

    Decoded out;
    if (!zlib) {
        const std::uint64_t n = readHeaderWord(ctx, src, what + " (byte count header)");
        checkTotal(n, "header");
        if (n > src.maxRemaining())
            ctx.fail(headerOffset, what + ": the header claims " + std::to_string(n) +
                                       " bytes, but at most " + std::to_string(src.maxRemaining()) +
                                       " remain");
        // The span stays valid while `src` lives (the caller converts the values before it goes).
        out.bytes = src.read(static_cast<std::size_t>(n), what);
        return out;
    }

    ctx.compressedUsed = true;
    const std::uint64_t blocks = readHeaderWord(ctx, src, what + " (zlib header: block count)");
    const std::uint64_t blockSize = readHeaderWord(ctx, src, what + " (zlib header: block size)");
    const std::uint64_t lastSize = readHeaderWord(ctx, src, what + " (zlib header: last block size)");
    if (blocks > src.maxRemaining() / ctx.headerBytes)
        ctx.fail(headerOffset, what + ": the zlib header claims " + std::to_string(blocks) +
                                   " blocks, more than the remaining " + std::to_string(src.maxRemaining()) +
                                   " bytes can describe");
    if (lastSize > blockSize)
        ctx.fail(headerOffset, what + ": the zlib header's last block size " + std::to_string(lastSize) +
                                   " exceeds its block size " + std::to_string(blockSize));
    std::uint64_t total = 0;
    if (blocks > 0) {
        const std::uint64_t last = lastSize == 0 ? blockSize : lastSize;
        if (blockSize != 0 && blocks - 1 > (std::numeric_limits<std::uint64_t>::max() - last) / blockSize)
            ctx.fail(headerOffset, what + ": the zlib header claims more than 2^64 bytes");
        total = (blocks - 1) * blockSize + last;
    }
    checkTotal(total, "zlib header");
    std::vector<std::uint64_t> compressed(static_cast<std::size_t>(blocks));
    std::uint64_t compressedTotal = 0;
    for (std::size_t b = 0; b < blocks; ++b) {
        compressed[b] = readHeaderWord(ctx, src, what + " (zlib header: compressed block sizes)");
        const std::uint64_t uncompressed = b + 1 == blocks ? total - b * blockSize : blockSize;
        if (uncompressed > maxInflatedSize(compressed[b]))
            ctx.fail(headerOffset, what + ": zlib block " + std::to_string(b) + " claims " +
                                       std::to_string(uncompressed) + " bytes from " +
                                       std::to_string(compressed[b]) +
                                       " compressed bytes, more than zlib can produce (about 1032:1)");
        compressedTotal += compressed[b];
        if (compressed[b] > src.maxRemaining() || compressedTotal > src.maxRemaining())
            ctx.fail(headerOffset, what + ": the zlib blocks claim " + std::to_string(compressedTotal) +
                                       " compressed bytes, but at most " +
                                       std::to_string(src.maxRemaining()) + " remain");
    }
    out.storage.resize(static_cast<std::size_t>(total));
    std::size_t pos = 0;
    for (std::size_t b = 0; b < blocks; ++b) {
        const std::size_t blockOffset = src.offset();
        const std::size_t uncompressed = static_cast<std::size_t>(b + 1 == blocks ? total - pos : blockSize);
        const auto data = src.read(static_cast<std::size_t>(compressed[b]), what + " (zlib block)");
        inflateExact(data, std::span<std::byte>(out.storage).subspan(pos, uncompressed), ctx.path(),
                     blockOffset);
        pos += uncompressed;
    }
    out.bytes = out.storage;
    return out;
}

template <class T, class Out>
void convertAs(std::span<const std::byte> raw, bool swap, std::vector<Out>& out) {
    const std::size_t n = raw.size() / sizeof(T);
    out.resize(n);
    const std::byte* p = raw.data();
    for (std::size_t i = 0; i < n; ++i, p += sizeof(T)) {
        T v;
        std::memcpy(&v, p, sizeof(T));
        if (swap) v = byteSwapped(v);
        out[i] = static_cast<Out>(v);
    }
}

template <class Out>
void convertRaw(std::span<const std::byte> raw, DataType t, std::endian order, std::vector<Out>& out) {
    const bool swap = order != std::endian::native;
    switch (t) {
    case DataType::Int8:
        convertAs<std::int8_t>(raw, swap, out);
        break;
    case DataType::UInt8:
        convertAs<std::uint8_t>(raw, swap, out);
        break;
    case DataType::Int16:
        convertAs<std::int16_t>(raw, swap, out);
        break;
    case DataType::UInt16:
        convertAs<std::uint16_t>(raw, swap, out);
        break;
    case DataType::Int32:
        convertAs<std::int32_t>(raw, swap, out);
        break;
    case DataType::UInt32:
        convertAs<std::uint32_t>(raw, swap, out);
        break;
    case DataType::Int64:
        convertAs<std::int64_t>(raw, swap, out);
        break;
    case DataType::UInt64:
        convertAs<std::uint64_t>(raw, swap, out);
        break;
    case DataType::Float32:
        convertAs<float>(raw, swap, out);
        break;
    case DataType::Float64:
        convertAs<double>(raw, swap, out);
        break;
    case DataType::String:
    case DataType::Bit:
        break;
    }
}

/// A <DataArray> element with its parsed type and component count.
struct ArrayElement {
    const XmlElement* element = nullptr;
    std::string name;
    DataType type = DataType::Float32;
    int components = 1;
};

std::uint64_t parseUnsigned(const FileContext& ctx, const XmlAttribute& a, std::string_view element) {
    const auto v = TextScanner::parseInt(a.value);
    if (!v || *v < 0)
        ctx.fail(a.offset, "expected a non-negative integer for " + std::string(a.name) + " of <" +
                               std::string(element) + ">, found " + shown(a.value));
    return static_cast<std::uint64_t>(*v);
}

ArrayElement describeArray(const FileContext& ctx, const XmlElement& e, std::size_t index) {
    ArrayElement a;
    a.element = &e;
    const XmlAttribute* name = e.attribute("Name");
    a.name = name ? name->value : "array" + std::to_string(index);
    const XmlAttribute* type = e.attribute("type");
    if (!type) ctx.fail(e.offset, "<DataArray> '" + a.name + "' has no type attribute");
    const auto t = parseDataType(type->value);
    if (!t) ctx.fail(type->offset, "unknown data type " + shown(type->value) + " of array '" + a.name + "'");
    a.type = *t;
    if (const XmlAttribute* c = e.attribute("NumberOfComponents")) {
        const std::uint64_t n = parseUnsigned(ctx, *c, "DataArray");
        if (n < 1 || n > 4096)
            ctx.fail(c->offset, "NumberOfComponents " + std::to_string(n) + " of array '" + a.name +
                                    "' outside [1, 4096]");
        a.components = static_cast<int>(n);
    }
    return a;
}

/// Reads a numeric array as doubles (fields, points) or int64 (cell indices and types). `expectedValues`:
/// tuples x components when the context knows them; nullopt takes what the data holds.
template <class Out>
std::vector<Out> readArray(FileContext& ctx, const ArrayElement& a,
                           std::optional<std::uint64_t> expectedValues, const std::string& what) {
    const XmlElement& e = *a.element;
    if (!isNumeric(a.type))
        ctx.fail(e.offset, what + ": expected a numeric array, found type " + std::string(typeName(a.type)));
    if constexpr (std::is_integral_v<Out>)
        if (!isInteger(a.type))
            ctx.fail(e.offset, what + ": expected an integer type, found " + std::string(typeName(a.type)));
    if (!expectedValues)
        if (const XmlAttribute* tuples = e.attribute("NumberOfTuples")) {
            const std::uint64_t n = parseUnsigned(ctx, *tuples, "DataArray");
            if (n > std::numeric_limits<std::uint64_t>::max() / static_cast<std::uint64_t>(a.components))
                ctx.fail(tuples->offset, what + ": NumberOfTuples is too large");
            expectedValues = n * static_cast<std::uint64_t>(a.components);
        }

    const XmlAttribute* format = e.attribute("format");
    const std::string_view fmt = format ? std::string_view(format->value) : std::string_view("ascii");
    std::vector<Out> out;
    if (fmt == "ascii") {
        ctx.encodings |= kAscii;
        const std::uint64_t firstLine = ctx.lineAt(e.contentBegin);
        TextScanner scanner(ctx.path(), ctx.file.text().substr(0, e.contentEnd), e.contentBegin, firstLine);
        if (expectedValues) {
            const std::uint64_t room = (e.contentEnd - e.contentBegin + 1) / 2;
            if (*expectedValues > room)
                throw IoError::atLine(ctx.path(), firstLine,
                                      what + ": expected " + std::to_string(*expectedValues) +
                                          " values, but the element's text can hold at most " +
                                          std::to_string(room));
            out.reserve(static_cast<std::size_t>(*expectedValues));
        }
        while (auto token = scanner.next()) {
            if (expectedValues && out.size() == *expectedValues)
                scanner.fail(what + ": more than the expected " + std::to_string(*expectedValues) +
                             " values");
            if constexpr (std::is_integral_v<Out>) {
                const auto v = TextScanner::parseInt(*token);
                if (!v) scanner.fail(what + ": expected an integer, found " + shown(*token));
                out.push_back(*v);
            } else {
                const auto v = TextScanner::parseDouble(*token);
                if (!v) scanner.fail(what + ": expected a number, found " + shown(*token));
                out.push_back(*v);
            }
        }
        if (expectedValues && out.size() != *expectedValues)
            scanner.fail(what + ": found " + std::to_string(out.size()) + " values, expected " +
                         std::to_string(*expectedValues));
    } else if (fmt == "binary") {
        ctx.encodings |= kBinary;
        Base64Source src(ctx.file, e.contentBegin, e.contentEnd);
        const Decoded d = decodeBinary(ctx, src, a.type, expectedValues, what);
        convertRaw(d.bytes, a.type, ctx.order, out);
    } else if (fmt == "appended") {
        if (!ctx.doc.appendedBegin)
            ctx.fail(e.offset, what + ": format=\"appended\" but the file has no <AppendedData>");
        const XmlAttribute* off = e.attribute("offset");
        if (!off) ctx.fail(e.offset, what + ": an appended <DataArray> needs an offset attribute");
        const std::uint64_t offset = parseUnsigned(ctx, *off, "DataArray");
        const std::size_t begin = *ctx.doc.appendedBegin, end = ctx.doc.appendedEnd;
        if (offset > end - begin)
            ctx.fail(off->offset, what + ": appended offset " + std::to_string(offset) +
                                      " is beyond the end of the appended data (" +
                                      std::to_string(end - begin) + " bytes)");
        const std::size_t start = begin + static_cast<std::size_t>(offset);
        std::unique_ptr<ByteSource> src;
        if (ctx.appendedBase64) {
            ctx.encodings |= kAppendedBase64;
            src = std::make_unique<Base64Source>(ctx.file, start, end);
        } else {
            ctx.encodings |= kAppendedRaw;
            src = std::make_unique<RawSource>(ctx.file, start, end);
        }
        const Decoded d = decodeBinary(ctx, *src, a.type, expectedValues, what);
        convertRaw(d.bytes, a.type, ctx.order, out);
    } else {
        ctx.fail(format->offset, what + ": expected format ascii, binary or appended, found " + shown(fmt));
    }
    if (out.size() % static_cast<std::size_t>(a.components) != 0)
        ctx.fail(e.offset, what + ": " + std::to_string(out.size()) + " values are not a multiple of its " +
                               std::to_string(a.components) + " components");
    return out;
}

// ---- Pieces -----------------------------------------------------------------------------------------

enum class Kind { Unstructured, Structured, Rectilinear, Image, Poly };

std::optional<Kind> parseKind(std::string_view type) {
    if (type == "UnstructuredGrid") return Kind::Unstructured;
    if (type == "StructuredGrid") return Kind::Structured;
    if (type == "RectilinearGrid") return Kind::Rectilinear;
    if (type == "ImageData") return Kind::Image;
    if (type == "PolyData") return Kind::Poly;
    return std::nullopt;
}

struct NamedArray {
    std::string name;
    int components = 1;
    std::vector<double> values;
};

struct PieceData {
    std::vector<glm::dvec3> points;
    std::vector<NamedArray> pointArrays, cellArrays;
    Cells cells;
    SkippedCells skipped;
};

struct PieceRef {
    FileContext* ctx;
    const XmlElement* piece;
    const XmlElement* dataset;
};

constexpr std::uint64_t kMaxPoints = std::numeric_limits<std::uint32_t>::max();
/// Generated (ImageData, RectilinearGrid) points not backed by any data array are capped, so that a
/// header claiming a huge extent cannot make us allocate.
constexpr std::uint64_t kMaxUnbackedPoints = std::uint64_t(1) << 24;

/// Numeric arrays of a <PointData> or <CellData> element; non-numeric ones are reported in `skipped`.
std::vector<ArrayElement> numericArrays(const FileContext& ctx, const XmlElement* parent,
                                        std::vector<std::string>* skipped) {
    std::vector<ArrayElement> out;
    if (!parent) return out;
    std::size_t index = 0;
    for (const XmlElement* e : ctx.doc.children(*parent, "DataArray")) {
        ArrayElement a = describeArray(ctx, *e, index++);
        if (isNumeric(a.type))
            out.push_back(std::move(a));
        else if (skipped)
            skipped->push_back("'" + a.name + "' (" + std::string(typeName(a.type)) + ")");
    }
    if (skipped)
        for (const XmlElement* e : ctx.doc.children(*parent, "Array")) {
            const XmlAttribute* name = e->attribute("Name");
            skipped->push_back("'" + (name ? name->value : std::string("?")) + "' (Array)");
        }
    return out;
}

std::array<std::int64_t, 6> parseExtent(const FileContext& ctx, const XmlElement& e, std::string_view attr) {
    const XmlAttribute* a = e.attribute(attr);
    if (!a) ctx.fail(e.offset, "<" + std::string(e.name) + "> has no " + std::string(attr) + " attribute");
    TextScanner scanner(ctx.path(), a->value);
    std::array<std::int64_t, 6> ext{};
    for (int i = 0; i < 6; ++i) {
        const auto token = scanner.next();
        const auto v = token ? TextScanner::parseInt(*token) : std::nullopt;
        if (!v || std::abs(*v) > (std::int64_t(1) << 40))
            ctx.fail(a->offset,
                     "expected 6 integers for " + std::string(attr) + ", found " + shown(a->value));
        ext[i] = *v;
    }
    for (int d = 0; d < 3; ++d)
        if (ext[2 * d + 1] < ext[2 * d])
            ctx.fail(a->offset, std::string(attr) + " " + shown(a->value) +
                                    " has an empty range in dimension " + std::to_string(d));
    return ext;
}

std::array<double, 9> parseDoubles(const FileContext& ctx, const XmlElement& e, std::string_view attr,
                                   std::array<double, 9> fallback, int count) {
    const XmlAttribute* a = e.attribute(attr);
    if (!a) return fallback;
    TextScanner scanner(ctx.path(), a->value);
    std::array<double, 9> out = fallback;
    for (int i = 0; i < count; ++i) {
        const auto token = scanner.next();
        const auto v = token ? TextScanner::parseDouble(*token) : std::nullopt;
        if (!v || !std::isfinite(*v))
            ctx.fail(a->offset, "expected " + std::to_string(count) + " finite numbers for " +
                                    std::string(attr) + ", found " + shown(a->value));
        out[i] = *v;
    }
    return out;
}

std::vector<glm::dvec3> toPoints(const FileContext& ctx, const XmlElement& e,
                                 const std::vector<double>& xyz) {
    std::vector<glm::dvec3> points(xyz.size() / 3);
    for (std::size_t i = 0; i < points.size(); ++i) {
        points[i] = {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]};
        if (!std::isfinite(xyz[3 * i]) || !std::isfinite(xyz[3 * i + 1]) || !std::isfinite(xyz[3 * i + 2]))
            ctx.fail(e.offset, "point " + std::to_string(i) + " has a non-finite coordinate (" +
                                   std::to_string(xyz[3 * i]) + ", " + std::to_string(xyz[3 * i + 1]) + ", " +
                                   std::to_string(xyz[3 * i + 2]) + ")");
    }
    if (const auto far = findFarPoint(points.size(), [&](std::size_t i) { return points[i]; }))
        ctx.fail(e.offset, far->message);
    return points;
}

struct PieceRequest {
    bool pointArrays = true; ///< read PointData
    bool cellArrays = false; ///< read CellData (cell-centred mode)
    bool cells = true;       ///< build the cells
};

/// The faces of a piece's polyhedra, from either layout VTK writes: `faces` + `faceoffsets` (VTK 5.8 to
/// 9.3: per polyhedron its face count, then each face's corner count and corners; per cell the end of its
/// entry, -1 for other cells) or VTK 9.4's `face_connectivity` + `face_offsets` (the faces, each once) with
/// `polyhedron_to_faces` + `polyhedron_offsets` (each cell's face ids). Checks every count and index.
class PolyhedronFaces {
public:
    PolyhedronFaces(FileContext& ctx, const XmlElement& cellsElement, std::uint64_t cellCount,
                    std::uint64_t pointCount, const std::vector<ArrayElement>& arrays)
        : m_ctx(ctx), m_cellsOffset(cellsElement.offset), m_pointCount(pointCount) {
        auto find = [&](std::string_view name) -> const ArrayElement* {
            for (const ArrayElement& a : arrays)
                if (a.name == name) return &a;
            return nullptr;
        };
        m_faces = find("faces");
        m_faceOffsets = find("faceoffsets");
        m_faceConnectivity = find("face_connectivity");
        m_faceEnds = find("face_offsets");
        m_toFaces = find("polyhedron_to_faces");
        m_polyOffsets = find("polyhedron_offsets");
        const bool modern = m_faceConnectivity || m_faceEnds || m_toFaces || m_polyOffsets;
        if (modern) {
            const char* missing = !m_faceConnectivity ? "face_connectivity"
                                  : !m_faceEnds       ? "face_offsets"
                                  : !m_toFaces        ? "polyhedron_to_faces"
                                  : !m_polyOffsets    ? "polyhedron_offsets"
                                                      : nullptr;
            if (missing)
                ctx.fail(cellsElement.offset, std::string("<Cells> has polyhedron face arrays of VTK 9.4 but no '") +
                                                  missing + "' (expected face_connectivity, face_offsets, "
                                                  "polyhedron_to_faces and polyhedron_offsets)");
            m_modern = true;
            m_faceConn = readArray<std::int64_t>(ctx, *m_faceConnectivity, std::nullopt, "face_connectivity");
            m_faceEndValues = readArray<std::int64_t>(ctx, *m_faceEnds, std::nullopt, "face_offsets");
            m_toFaceValues = readArray<std::int64_t>(ctx, *m_toFaces, std::nullopt, "polyhedron_to_faces");
            m_polyOffsetValues = readArray<std::int64_t>(ctx, *m_polyOffsets, std::nullopt, "polyhedron_offsets");
            m_polyWithStart = m_polyOffsetValues.size() == cellCount + 1 && m_polyOffsetValues[0] == 0;
            if (m_polyOffsetValues.size() != cellCount && !m_polyWithStart)
                ctx.fail(m_polyOffsets->element->offset,
                         "polyhedron_offsets: " + std::to_string(m_polyOffsetValues.size()) + " entries, expected " +
                             std::to_string(cellCount) + " (NumberOfCells)");
            std::int64_t previous = 0;
            for (std::size_t f = 0; f < m_faceEndValues.size(); ++f) {
                const std::int64_t end = m_faceEndValues[f];
                if (end < previous || end > static_cast<std::int64_t>(m_faceConn.size()))
                    ctx.fail(m_faceEnds->element->offset,
                             "face_offsets[" + std::to_string(f) + "] = " + std::to_string(end) +
                                 ": expected offsets that do not decrease, from " + std::to_string(previous) +
                                 " up to the " + std::to_string(m_faceConn.size()) + " values of face_connectivity");
                if (end - previous < 3)
                    ctx.fail(m_faceEnds->element->offset, "face " + std::to_string(f) + " (face_offsets[" +
                                                              std::to_string(f) + "]) has " +
                                                              std::to_string(end - previous) +
                                                              " corners, expected at least 3");
                previous = end;
            }
            for (std::size_t k = 0; k < m_faceConn.size(); ++k)
                if (m_faceConn[k] < 0 || static_cast<std::uint64_t>(m_faceConn[k]) >= pointCount)
                    ctx.fail(m_faceConnectivity->element->offset,
                             "face_connectivity[" + std::to_string(k) + "] refers to point " +
                                 std::to_string(m_faceConn[k]) + ", but the piece has " + std::to_string(pointCount) +
                                 " points");
        } else if (m_faces || m_faceOffsets) {
            if (!m_faces || !m_faceOffsets)
                ctx.fail(cellsElement.offset, std::string("<Cells> has '") + (m_faces ? "faces" : "faceoffsets") +
                                                  "' but no '" + (m_faces ? "faceoffsets" : "faces") + "'");
            m_legacyFaces = readArray<std::int64_t>(ctx, *m_faces, std::nullopt, "faces");
            m_legacyOffsets = readArray<std::int64_t>(ctx, *m_faceOffsets, cellCount, "faceoffsets");
        }
        m_present = modern || m_faces;
    }

    /// The face stream ([n0, ids..., n1, ids...]) of polyhedron `cell` into `out`.
    void facesOf(std::size_t cell, std::vector<std::uint32_t>& out) {
        out.clear();
        if (!m_present)
            m_ctx.fail(m_cellsOffset, "cell " + std::to_string(cell) +
                                            " is a polyhedron (VTK type 42), but <Cells> has no face arrays "
                                            "(faces and faceoffsets, or VTK 9.4's face_connectivity, face_offsets, "
                                            "polyhedron_to_faces and polyhedron_offsets)");
        if (m_modern) modernFaces(cell, out);
        else legacyFaces(cell, out);
    }

    /// Called for every cell in order, so that the legacy layout's start offsets follow the cells.
    void skipCell(std::size_t cell) {
        if (m_present && !m_modern && m_legacyOffsets[cell] >= 0) m_legacyStart = m_legacyOffsets[cell];
    }

private:

    void legacyFaces(std::size_t cell, std::vector<std::uint32_t>& out) {
        const std::size_t at = m_faceOffsets->element->offset;
        const std::int64_t end = m_legacyOffsets[cell], begin = m_legacyStart;
        const std::string where = "cell " + std::to_string(cell) + " (polyhedron): ";
        if (end < begin || end > static_cast<std::int64_t>(m_legacyFaces.size()))
            m_ctx.fail(at, where + "faceoffsets[" + std::to_string(cell) + "] = " + std::to_string(end) +
                               ", expected an end offset from " + std::to_string(begin) + " up to the " +
                               std::to_string(m_legacyFaces.size()) + " values of 'faces'");
        m_legacyStart = end;
        const std::size_t fat = m_faces->element->offset;
        if (end == begin) m_ctx.fail(fat, where + "no face count at faces[" + std::to_string(begin) + "]");
        const std::int64_t count = m_legacyFaces[static_cast<std::size_t>(begin)];
        if (count < 4 || count > end - begin)
            m_ctx.fail(fat, where + "faces[" + std::to_string(begin) + "] = " + std::to_string(count) +
                                " faces, expected at least 4 and at most the " + std::to_string(end - begin - 1) +
                                " values of the cell's entry");
        std::size_t k = static_cast<std::size_t>(begin) + 1;
        for (std::int64_t f = 0; f < count; ++f) {
            if (k >= static_cast<std::size_t>(end))
                m_ctx.fail(fat, where + "the entry ends at faces[" + std::to_string(end) + "] after " +
                                    std::to_string(f) + " of its " + std::to_string(count) + " faces");
            const std::int64_t n = m_legacyFaces[k];
            if (n < 3 || n > end - static_cast<std::int64_t>(k) - 1)
                m_ctx.fail(fat, where + "faces[" + std::to_string(k) + "] = " + std::to_string(n) + " corners for face " +
                                    std::to_string(f) + ", expected at least 3 and at most the " +
                                    std::to_string(end - static_cast<std::int64_t>(k) - 1) + " values left");
            out.push_back(static_cast<std::uint32_t>(n));
            for (std::int64_t j = 1; j <= n; ++j) {
                const std::int64_t v = m_legacyFaces[k + static_cast<std::size_t>(j)];
                if (v < 0 || static_cast<std::uint64_t>(v) >= m_pointCount)
                    m_ctx.fail(fat, where + "faces[" + std::to_string(k + static_cast<std::size_t>(j)) +
                                        "] refers to point " + std::to_string(v) + ", but the piece has " +
                                        std::to_string(m_pointCount) + " points");
                out.push_back(static_cast<std::uint32_t>(v));
            }
            k += 1 + static_cast<std::size_t>(n);
        }
        if (k != static_cast<std::size_t>(end))
            m_ctx.fail(fat, where + std::to_string(end - static_cast<std::int64_t>(k)) +
                                " values of 'faces' left over after its " + std::to_string(count) + " faces");
    }

    void modernFaces(std::size_t cell, std::vector<std::uint32_t>& out) {
        const std::int64_t begin = m_polyWithStart ? m_polyOffsetValues[cell] : (cell == 0 ? 0 : m_polyOffsetValues[cell - 1]);
        const std::int64_t end = m_polyWithStart ? m_polyOffsetValues[cell + 1] : m_polyOffsetValues[cell];
        const std::string where = "cell " + std::to_string(cell) + " (polyhedron): ";
        if (begin < 0 || end < begin || end > static_cast<std::int64_t>(m_toFaceValues.size()))
            m_ctx.fail(m_polyOffsets->element->offset,
                       where + "polyhedron_offsets give [" + std::to_string(begin) + ", " + std::to_string(end) +
                           "), outside the " + std::to_string(m_toFaceValues.size()) + " values of polyhedron_to_faces");
        if (end - begin < 4)
            m_ctx.fail(m_polyOffsets->element->offset,
                       where + std::to_string(end - begin) + " faces, expected at least 4");
        std::uint64_t values = 0;
        for (std::int64_t k = begin; k < end; ++k) {
            const std::int64_t f = m_toFaceValues[static_cast<std::size_t>(k)];
            if (f < 0 || static_cast<std::uint64_t>(f) >= m_faceEndValues.size())
                m_ctx.fail(m_toFaces->element->offset,
                           where + "polyhedron_to_faces[" + std::to_string(k) + "] = " + std::to_string(f) +
                               ", but face_offsets lists " + std::to_string(m_faceEndValues.size()) + " faces");
            values += 1 + static_cast<std::uint64_t>(faceEnd(f) - faceBegin(f));
        }
        // A face may be listed by many cells: the stream this builds is bounded by the data, not by a header,
        // but can still exceed it many times over.
        m_built = saturatingAdd(m_built, values);
        if (auto shortfall = memoryShortfall(saturatingMultiply(m_built, sizeof(std::uint32_t)),
                                             "for the faces of the polyhedra"))
            m_ctx.fail(m_toFaces->element->offset, where + *shortfall);
        for (std::int64_t k = begin; k < end; ++k) {
            const std::int64_t f = m_toFaceValues[static_cast<std::size_t>(k)];
            out.push_back(static_cast<std::uint32_t>(faceEnd(f) - faceBegin(f)));
            for (std::int64_t j = faceBegin(f); j < faceEnd(f); ++j)
                out.push_back(static_cast<std::uint32_t>(m_faceConn[static_cast<std::size_t>(j)]));
        }
    }

    std::int64_t faceBegin(std::int64_t f) const { return f == 0 ? 0 : m_faceEndValues[static_cast<std::size_t>(f - 1)]; }
    std::int64_t faceEnd(std::int64_t f) const { return m_faceEndValues[static_cast<std::size_t>(f)]; }

    FileContext& m_ctx;
    std::size_t m_cellsOffset;
    std::uint64_t m_pointCount;
    const ArrayElement *m_faces = nullptr, *m_faceOffsets = nullptr, *m_faceConnectivity = nullptr,
                       *m_faceEnds = nullptr, *m_toFaces = nullptr, *m_polyOffsets = nullptr;
    bool m_present = false, m_modern = false, m_polyWithStart = false;
    std::vector<std::int64_t> m_legacyFaces, m_legacyOffsets;
    std::int64_t m_legacyStart = 0;
    std::vector<std::int64_t> m_faceConn, m_faceEndValues, m_toFaceValues, m_polyOffsetValues;
    std::uint64_t m_built = 0;
};

void readUnstructuredCells(FileContext& ctx, const XmlElement& piece, std::uint64_t pointCount,
                           std::uint64_t cellCount, bool keepIds, PieceData& out,
                           std::vector<std::uint64_t>& kept) {
    const XmlElement* cellsElement = ctx.doc.child(piece, "Cells");
    if (!cellsElement)
        ctx.fail(piece.offset, "<Piece> has " + std::to_string(cellCount) + " cells but no <Cells> element");
    std::vector<ArrayElement> arrays;
    for (const XmlElement* e : ctx.doc.children(*cellsElement, "DataArray"))
        arrays.push_back(describeArray(ctx, *e, arrays.size()));
    auto find = [&](std::string_view name) {
        for (const ArrayElement& a : arrays)
            if (a.name == name) return a;
        ctx.fail(cellsElement->offset, "<Cells> has no DataArray named '" + std::string(name) + "'");
    };
    const ArrayElement typesArray = find("types"), offsetsArray = find("offsets"),
                       connArray = find("connectivity");
    const std::vector<std::int64_t> types = readArray<std::int64_t>(ctx, typesArray, cellCount, "cell types");
    const std::vector<std::int64_t> offsets =
        readArray<std::int64_t>(ctx, offsetsArray, std::nullopt, "cell offsets");
    // VTK writes end offsets (one per cell); a leading 0 (one more entry) is accepted too.
    const bool withStart = offsets.size() == cellCount + 1 && !offsets.empty() && offsets[0] == 0;
    if (offsets.size() != cellCount && !withStart)
        ctx.fail(offsetsArray.element->offset, "cell offsets: " + std::to_string(offsets.size()) +
                                                   " entries, expected " + std::to_string(cellCount) +
                                                   " (NumberOfCells)");
    const std::vector<std::int64_t> conn =
        readArray<std::int64_t>(ctx, connArray, std::nullopt, "cell connectivity");
    std::optional<PolyhedronFaces> polyhedra;
    if (std::find(types.begin(), types.end(), 42) != types.end())
        polyhedra.emplace(ctx, *cellsElement, cellCount, pointCount, arrays);
    out.cells.types.reserve(static_cast<std::size_t>(cellCount));
    out.cells.offsets.reserve(static_cast<std::size_t>(cellCount) + 1);
    out.cells.connectivity.reserve(conn.size());
    std::vector<std::uint32_t> corners, faces;
    std::int64_t previousEnd = 0;
    for (std::size_t c = 0; c < cellCount; ++c) {
        const std::int64_t begin = withStart ? offsets[c] : previousEnd;
        const std::int64_t end = withStart ? offsets[c + 1] : offsets[c];
        previousEnd = end;
        if (end < begin || end > static_cast<std::int64_t>(conn.size()))
            ctx.fail(offsetsArray.element->offset, "cell " + std::to_string(c) + ": offsets [" +
                                                       std::to_string(begin) + ", " + std::to_string(end) +
                                                       ") outside the connectivity (" +
                                                       std::to_string(conn.size()) + " entries)");
        const VtkCellInfo info = vtkCellInfo(types[c]);
        if (info.kind == VtkCellKind::Unknown)
            ctx.fail(typesArray.element->offset,
                     "cell " + std::to_string(c) + " has unknown VTK cell type " + std::to_string(types[c]));
        if (info.kind == VtkCellKind::Skipped || info.type != CellType::Polyhedron)
            if (polyhedra) polyhedra->skipCell(c);
        if (info.kind == VtkCellKind::Skipped) {
            out.skipped.add(CellTypeScheme::Vtk, static_cast<int>(types[c]));
            continue;
        }
        const bool polyhedron = info.type == CellType::Polyhedron;
        const std::int64_t k = polyhedron ? end - begin : cornerCount(info.type);
        if (end - begin < (polyhedron ? 4 : k))
            ctx.fail(offsetsArray.element->offset,
                     "cell " + std::to_string(c) + " (" + std::string(cellTypeName(info.type)) +
                         ", VTK type " + std::to_string(types[c]) + ") has " + std::to_string(end - begin) +
                         " nodes, expected at least " + std::to_string(polyhedron ? 4 : k));
        if (const auto problem = linearNodeCountProblem(types[c], std::uint64_t(end - begin)))
            ctx.fail(offsetsArray.element->offset, "cell " + std::to_string(c) + " " + *problem);
        corners.resize(static_cast<std::size_t>(k));
        for (std::int64_t j = 0; j < k; ++j) {
            const std::int64_t v = conn[static_cast<std::size_t>(begin + j)];
            if (v < 0 || static_cast<std::uint64_t>(v) >= pointCount)
                ctx.fail(connArray.element->offset,
                         "cell " + std::to_string(c) + " (" + std::string(cellTypeName(info.type)) +
                             ") refers to point " + std::to_string(v) + ", but the piece has " +
                             std::to_string(pointCount) + " points");
            corners[static_cast<std::size_t>(j)] = static_cast<std::uint32_t>(v);
        }
        if (polyhedron) {
            polyhedra->facesOf(c, faces);
            out.cells.addPolyhedron(corners, faces);
        } else {
            out.cells.add(info.type, corners);
        }
        if (keepIds) kept.push_back(c);
    }
}

/// Hexahedra of a structured block of nx x ny x nz points (VTK's hexahedron order). With `clamp`, flat
/// dimensions give degenerate hexahedra (used only for their centres); otherwise flat blocks have no
/// volume cells and count as skipped, by the type VTK gives them (pixels or quads, lines, vertices).
void structuredCells(std::uint64_t nx, std::uint64_t ny, std::uint64_t nz, bool clamp, bool pixels, PieceData& out) {
    const std::uint64_t cx = std::max<std::uint64_t>(nx - 1, 1), cy = std::max<std::uint64_t>(ny - 1, 1),
                        cz = std::max<std::uint64_t>(nz - 1, 1);
    const std::uint64_t count = cx * cy * cz;
    if (!clamp && (nx < 2 || ny < 2 || nz < 2)) {
        const int extended = int(nx > 1) + int(ny > 1) + int(nz > 1);
        out.skipped.add(CellTypeScheme::Vtk, extended == 2 ? (pixels ? 8 : 9) : extended == 1 ? 3 : 1, count);
        return;
    }
    out.cells.types.reserve(count);
    out.cells.connectivity.reserve(count * 8);
    out.cells.offsets.reserve(count + 1);
    auto id = [&](std::uint64_t i, std::uint64_t j, std::uint64_t k) {
        return static_cast<std::uint32_t>(i + nx * (j + ny * k));
    };
    for (std::uint64_t k = 0; k < cz; ++k)
        for (std::uint64_t j = 0; j < cy; ++j)
            for (std::uint64_t i = 0; i < cx; ++i) {
                const std::uint64_t i1 = std::min(i + 1, nx - 1), j1 = std::min(j + 1, ny - 1),
                                    k1 = std::min(k + 1, nz - 1);
                const std::uint32_t c[8] = {id(i, j, k),  id(i1, j, k),  id(i1, j1, k),  id(i, j1, k),
                                            id(i, j, k1), id(i1, j, k1), id(i1, j1, k1), id(i, j1, k1)};
                out.cells.add(CellType::Hexahedron, c);
            }
}

PieceData readPiece(FileContext& ctx, Kind kind, const XmlElement& dataset, const XmlElement& piece,
                    const PieceRequest& request, std::vector<std::string>& warnings) {
    PieceData out;
    std::uint64_t pointCount = 0, cellCount = 0;
    std::array<std::int64_t, 6> extent{};
    std::uint64_t dims[3] = {1, 1, 1};
    const bool structured = kind == Kind::Structured || kind == Kind::Rectilinear || kind == Kind::Image;
    // Memory before anything is decoded (a compressed array can claim far more than its bytes), and before
    // the index limit: a count no memory holds is refused by what it needs.
    const auto requirePointMemory = [&](std::uint64_t points, std::uint64_t offset) {
        std::int64_t fields = 0;
        if (request.pointArrays)
            for (const ArrayElement& a : numericArrays(ctx, ctx.doc.child(piece, "PointData"), nullptr))
                fields += a.components == 1 ? 1 : a.components + 1;
        if (auto shortfall = pointMemoryShortfall(points, fields))
            ctx.fail(offset, "<Piece> of " + std::to_string(points) + " points: " + *shortfall);
    };
    if (structured) {
        extent = parseExtent(ctx, piece, "Extent");
        pointCount = 1;
        cellCount = 1;
        for (int d = 0; d < 3; ++d) {
            dims[d] = static_cast<std::uint64_t>(extent[2 * d + 1] - extent[2 * d] + 1);
            if (pointCount > kMaxPoints / dims[d])
                ctx.fail(piece.offset, "the piece's Extent has more than 2^32 points");
            pointCount *= dims[d];
            cellCount *= std::max<std::uint64_t>(dims[d] - 1, 1);
        }
    } else {
        const XmlAttribute* np = piece.attribute("NumberOfPoints");
        if (!np) ctx.fail(piece.offset, "<Piece> has no NumberOfPoints attribute");
        pointCount = parseUnsigned(ctx, *np, "Piece");
        requirePointMemory(pointCount, np->offset);
        if (pointCount > kMaxPoints)
            ctx.fail(np->offset, "NumberOfPoints " + std::to_string(pointCount) + " exceeds 2^32 - 1");
        if (kind == Kind::Unstructured) {
            const XmlAttribute* nc = piece.attribute("NumberOfCells");
            if (!nc) ctx.fail(piece.offset, "<Piece> has no NumberOfCells attribute");
            cellCount = parseUnsigned(ctx, *nc, "Piece");
        } else {
            // PolyData's cell arrays, counted as VTK's general kinds: vertices, poly-lines, triangle strips,
            // polygons (the file does not say which of them are single vertices, lines or triangles).
            static constexpr std::pair<const char*, int> kPolyCells[] = {
                {"NumberOfVerts", 1}, {"NumberOfLines", 4}, {"NumberOfStrips", 6}, {"NumberOfPolys", 7}};
            for (const auto& [attr, vtkType] : kPolyCells)
                if (const XmlAttribute* a = piece.attribute(attr))
                    out.skipped.add(CellTypeScheme::Vtk, vtkType, parseUnsigned(ctx, *a, "Piece"));
        }
    }

    if (structured) requirePointMemory(pointCount, piece.offset);

    bool backed = false;
    if (request.pointArrays)
        for (const ArrayElement& a : numericArrays(ctx, ctx.doc.child(piece, "PointData"), nullptr)) {
            NamedArray na{a.name, a.components, {}};
            na.values = readArray<double>(ctx, a, pointCount * static_cast<std::uint64_t>(a.components),
                                          "point array '" + a.name + "'");
            out.pointArrays.push_back(std::move(na));
            backed = true;
        }
    if (request.cellArrays && kind != Kind::Poly)
        for (const ArrayElement& a : numericArrays(ctx, ctx.doc.child(piece, "CellData"), nullptr)) {
            if (cellCount > std::numeric_limits<std::uint64_t>::max() / 4096)
                ctx.fail(piece.offset, "NumberOfCells is too large");
            NamedArray na{a.name, a.components, {}};
            na.values = readArray<double>(ctx, a, cellCount * static_cast<std::uint64_t>(a.components),
                                          "cell array '" + a.name + "'");
            out.cellArrays.push_back(std::move(na));
            backed = true;
        }

    // Points.
    if (kind == Kind::Unstructured || kind == Kind::Structured || kind == Kind::Poly) {
        const XmlElement* pointsElement = ctx.doc.child(piece, "Points");
        const XmlElement* array = pointsElement ? ctx.doc.child(*pointsElement, "DataArray") : nullptr;
        if (!array && pointCount > 0)
            ctx.fail(piece.offset,
                     "<Piece> has " + std::to_string(pointCount) + " points but no <Points> DataArray");
        if (array) {
            const ArrayElement a = describeArray(ctx, *array, 0);
            if (a.components != 3)
                ctx.fail(array->offset,
                         "the points have " + std::to_string(a.components) + " components, expected 3");
            out.points = toPoints(ctx, *array, readArray<double>(ctx, a, pointCount * 3, "points"));
        }
    } else {
        if (!backed && pointCount > kMaxUnbackedPoints)
            ctx.fail(piece.offset, "the piece's Extent claims " + std::to_string(pointCount) +
                                       " points but it has no data arrays");
        std::vector<double> axes[3];
        if (kind == Kind::Rectilinear) {
            const XmlElement* coords = ctx.doc.child(piece, "Coordinates");
            if (!coords) ctx.fail(piece.offset, "<Piece> of a RectilinearGrid has no <Coordinates>");
            const auto arrays = ctx.doc.children(*coords, "DataArray");
            if (arrays.size() != 3)
                ctx.fail(coords->offset, "<Coordinates> has " + std::to_string(arrays.size()) +
                                             " DataArrays, expected 3 (x, y, z)");
            static const char* kAxis[] = {"x coordinates", "y coordinates", "z coordinates"};
            for (int d = 0; d < 3; ++d) {
                axes[d] = readArray<double>(ctx, describeArray(ctx, *arrays[d], d), dims[d], kAxis[d]);
                for (double v : axes[d])
                    if (!std::isfinite(v))
                        ctx.fail(arrays[d]->offset, std::string(kAxis[d]) + ": a non-finite value");
            }
            out.points.resize(pointCount);
            std::size_t n = 0;
            for (std::uint64_t k = 0; k < dims[2]; ++k)
                for (std::uint64_t j = 0; j < dims[1]; ++j)
                    for (std::uint64_t i = 0; i < dims[0]; ++i)
                        out.points[n++] = {axes[0][i], axes[1][j], axes[2][k]};
        } else {
            const auto origin = parseDoubles(ctx, dataset, "Origin", {0, 0, 0}, 3);
            const auto spacing = parseDoubles(ctx, dataset, "Spacing", {1, 1, 1}, 3);
            const auto dir = parseDoubles(ctx, dataset, "Direction", {1, 0, 0, 0, 1, 0, 0, 0, 1}, 9);
            out.points.resize(pointCount);
            std::size_t n = 0;
            for (std::uint64_t k = 0; k < dims[2]; ++k)
                for (std::uint64_t j = 0; j < dims[1]; ++j)
                    for (std::uint64_t i = 0; i < dims[0]; ++i) {
                        const double s[3] = {(extent[0] + double(i)) * spacing[0],
                                             (extent[2] + double(j)) * spacing[1],
                                             (extent[4] + double(k)) * spacing[2]};
                        glm::dvec3 p;
                        for (int r = 0; r < 3; ++r)
                            p[r] =
                                origin[r] + dir[3 * r] * s[0] + dir[3 * r + 1] * s[1] + dir[3 * r + 2] * s[2];
                        out.points[n++] = p;
                    }
        }
    }

    // Cells.
    std::vector<std::uint64_t> kept;
    const bool cellMode = request.cellArrays && kind != Kind::Poly;
    if (request.cells && kind == Kind::Unstructured && cellCount > 0)
        readUnstructuredCells(ctx, piece, pointCount, cellCount, cellMode && !out.cellArrays.empty(), out,
                              kept);
    else if (request.cells && structured)
        structuredCells(dims[0], dims[1], dims[2], cellMode, kind != Kind::Structured, out);

    // Cell arrays follow the file's cells: drop the tuples of cells that were skipped.
    if (cellMode && kind == Kind::Unstructured && !out.skipped.empty())
        for (NamedArray& a : out.cellArrays) {
            std::vector<double> filtered;
            filtered.reserve(kept.size() * static_cast<std::size_t>(a.components));
            for (std::uint64_t c : kept)
                filtered.insert(filtered.end(),
                                a.values.begin() + static_cast<std::ptrdiff_t>(c * a.components),
                                a.values.begin() + static_cast<std::ptrdiff_t>((c + 1) * a.components));
            a.values = std::move(filtered);
        }
    return out;
}

std::string describeFormat(const std::string& type, std::size_t pieces, bool parallel,
                           const FileContext& first, unsigned encodings, bool compressed) {
    std::string s = "VTK XML " + type;
    if (parallel || pieces > 1) s += ", " + std::to_string(pieces) + (pieces == 1 ? " piece" : " pieces");
    std::vector<std::string> parts;
    if (encodings & kAscii) parts.push_back("ascii");
    if (encodings & kBinary) parts.push_back("binary");
    if (encodings & kAppendedRaw) parts.push_back("appended raw");
    if (encodings & kAppendedBase64) parts.push_back("appended base64");
    if (encodings & (kBinary | kAppendedRaw | kAppendedBase64)) {
        if (compressed) parts.push_back("zlib");
        parts.push_back(first.headerBytes == 8 ? "UInt64 headers" : "UInt32 headers");
        parts.push_back(first.order == std::endian::big ? "big-endian" : "little-endian");
    }
    if (parts.empty()) return s;
    s += " (";
    for (std::size_t i = 0; i < parts.size(); ++i)
        s += (i ? ", " : "") + parts[i];
    return s + ")";
}

/// Keeps the arrays every piece has (same name and components), in the first piece's order.
std::vector<NamedArray> mergeArrays(std::vector<PieceData>& pieces, bool cell,
                                    std::vector<std::string>& warnings) {
    std::vector<NamedArray> out;
    if (pieces.empty()) return out;
    auto& first = cell ? pieces[0].cellArrays : pieces[0].pointArrays;
    for (NamedArray& a : first) {
        bool everywhere = true;
        for (std::size_t p = 1; p < pieces.size() && everywhere; ++p) {
            const auto& arrays = cell ? pieces[p].cellArrays : pieces[p].pointArrays;
            everywhere = std::any_of(arrays.begin(), arrays.end(), [&](const NamedArray& b) {
                return b.name == a.name && b.components == a.components;
            });
        }
        if (!everywhere) {
            warnings.push_back("array '" + a.name + "' is missing from some pieces; it was ignored");
            continue;
        }
        NamedArray merged{a.name, a.components, std::move(a.values)};
        for (std::size_t p = 1; p < pieces.size(); ++p) {
            auto& arrays = cell ? pieces[p].cellArrays : pieces[p].pointArrays;
            for (NamedArray& b : arrays)
                if (b.name == a.name && b.components == a.components) {
                    merged.values.insert(merged.values.end(), b.values.begin(), b.values.end());
                    b.values.clear();
                    b.values.shrink_to_fit();
                    break;
                }
        }
        out.push_back(std::move(merged));
    }
    return out;
}

Volume readVtkXmlImpl(const FileBuffer& file, const ReadOptions& options) {
    if (file.empty()) throw IoError::atByte(file.path(), 0, "the file is empty, expected a VTK XML file");
    FileContext ctx(file);
    const XmlElement& root = ctx.doc.root();
    const bool parallel = ctx.type.size() > 1 && ctx.type[0] == 'P' && parseKind(ctx.type.substr(1));
    const std::string serialType = parallel ? ctx.type.substr(1) : ctx.type;
    const auto kind = parseKind(serialType);
    if (!kind)
        ctx.fail(
            root.attribute("type")->offset,
            "VTK XML type " + shown(ctx.type) +
                " is not supported (expected UnstructuredGrid, StructuredGrid, RectilinearGrid, ImageData, "
                "PolyData or their parallel P* forms)");
    const XmlElement* dataset = ctx.doc.child(root, ctx.type);
    if (!dataset) ctx.fail(root.offset, "expected <" + ctx.type + "> inside <VTKFile>");

    // Collect the pieces; a parallel file's pieces are separate files beside it.
    std::deque<FileBuffer> pieceFiles;
    std::deque<FileContext> pieceContexts;
    std::vector<PieceRef> refs;
    if (parallel) {
        for (const XmlElement* p : ctx.doc.children(*dataset, "Piece")) {
            const XmlAttribute* source = p->attribute("Source");
            if (!source) ctx.fail(p->offset, "<Piece> of a parallel file has no Source attribute");
            const std::filesystem::path piecePath = file.path().parent_path() / source->value;
            try {
                pieceFiles.push_back(FileBuffer::read(piecePath));
            } catch (const IoError& e) {
                ctx.fail(p->offset, "cannot read piece '" + source->value + "': " + e.what());
            }
            if (pieceFiles.back().empty())
                throw IoError::atByte(piecePath, 0, "piece '" + source->value + "' is empty");
            FileContext& pc = pieceContexts.emplace_back(pieceFiles.back());
            if (pc.type != serialType)
                pc.fail(pc.doc.root().offset, "piece '" + source->value + "' is a " + shown(pc.type) +
                                                  ", expected " + serialType + " (listed in " +
                                                  file.path().string() + ")");
            const XmlElement* ds = pc.doc.child(pc.doc.root(), serialType);
            if (!ds) pc.fail(pc.doc.root().offset, "expected <" + serialType + "> inside <VTKFile>");
            for (const XmlElement* q : pc.doc.children(*ds, "Piece"))
                refs.push_back({&pc, q, ds});
        }
        if (refs.empty()) ctx.fail(dataset->offset, "the parallel file lists no readable <Piece Source=...>");
    } else {
        for (const XmlElement* q : ctx.doc.children(*dataset, "Piece"))
            refs.push_back({&ctx, q, dataset});
    }

    Volume volume;
    volume.sourcePath = file.path().string();
    std::vector<std::string>& warnings = volume.warnings;

    // Point data wins; cell data only when there is no point data (then points become cell centres).
    PieceRequest request;
    std::vector<std::string> ignoredCellArrays, skippedArrays;
    if (!refs.empty()) {
        FileContext& c0 = *refs[0].ctx;
        const auto pointArrays = numericArrays(c0, c0.doc.child(*refs[0].piece, "PointData"), &skippedArrays);
        const auto cellArrays = numericArrays(c0, c0.doc.child(*refs[0].piece, "CellData"), &skippedArrays);
        request.cellArrays = pointArrays.empty() && !cellArrays.empty() && *kind != Kind::Poly;
        request.pointArrays = !request.cellArrays;
        request.cells = request.cellArrays || options.keepCells;
        if (!pointArrays.empty())
            for (const auto& a : cellArrays)
                ignoredCellArrays.push_back("'" + a.name + "'");
        else if (*kind == Kind::Poly && !cellArrays.empty())
            warnings.push_back("PolyData cell arrays are not supported; they were ignored");
    }
    if (!skippedArrays.empty()) {
        std::string list;
        for (const auto& s : skippedArrays)
            list += (list.empty() ? "" : ", ") + s;
        warnings.push_back("skipped non-numeric arrays: " + list);
    }
    if (!ignoredCellArrays.empty()) {
        std::string list;
        for (const auto& s : ignoredCellArrays)
            list += (list.empty() ? "" : ", ") + s;
        warnings.push_back("cell arrays " + list + " were ignored (the file has point data)");
    }

    std::vector<PieceData> pieces;
    pieces.reserve(refs.size());
    for (const PieceRef& r : refs)
        pieces.push_back(readPiece(*r.ctx, *kind, *r.dataset, *r.piece, request, warnings));
    if (pieces.size() > 1 && *kind != Kind::Unstructured && *kind != Kind::Poly)
        warnings.push_back("points shared by neighbouring structured pieces are repeated");

    // Concatenate the pieces: points, then cells with their indices offset.
    std::vector<glm::dvec3> points;
    Cells cells;
    SkippedCells skipped;
    std::uint64_t total = 0;
    for (const PieceData& p : pieces)
        total += p.points.size();
    if (total > kMaxPoints) ctx.fail(dataset->offset, "the pieces have more than 2^32 - 1 points in all");
    points.reserve(static_cast<std::size_t>(total));
    for (PieceData& p : pieces) {
        const auto base = static_cast<std::uint32_t>(points.size());
        points.insert(points.end(), p.points.begin(), p.points.end());
        p.points.clear();
        p.points.shrink_to_fit();
        skipped.add(p.skipped);
        if (pieces.size() == 1) {
            cells = std::move(p.cells);
            continue;
        }
        cells.append(p.cells, base);
        p.cells.clear();
    }

    if (request.cellArrays) {
        std::vector<NamedArray> arrays = mergeArrays(pieces, true, warnings);
        std::vector<CellArray> cellFields;
        for (NamedArray& a : arrays)
            cellFields.push_back({a.name, a.components, std::move(a.values)});
        convertCellDataToPoints(volume, points, cells, cellFields);
        warnings.push_back("the file has cell data only: the points are the centres of its " +
                           std::to_string(volume.pointCount()) + " volume cells");
    } else {
        volume.setPositions(points);
        std::vector<NamedArray> arrays = mergeArrays(pieces, false, warnings);
        for (const NamedArray& a : arrays)
            volume.addArray(a.name, a.components, a.values);
        if (options.keepCells) volume.cells = std::move(cells);
    }
    volume.skippedCells = skipped;

    unsigned encodings = ctx.encodings;
    bool compressed = ctx.compressedUsed;
    const FileContext* described = &ctx;
    for (const FileContext& pc : pieceContexts) {
        if (described == &ctx && (pc.encodings & ~unsigned(kAscii))) described = &pc;
        encodings |= pc.encodings;
        compressed = compressed || pc.compressedUsed;
    }
    volume.format = describeFormat(ctx.type, refs.size(), parallel, *described, encodings, compressed);
    volume.finalize();
    return volume;
}

} // namespace

Volume readVtkXml(const FileBuffer& file, const ReadOptions& options) {
    try {
        return readVtkXmlImpl(file, options);
    } catch (const IoError&) {
        throw;
    } catch (const Error& e) {
        // Data-model checks know no file; every check that matters was done above with an offset.
        throw IoError(file.path(), e.what());
    } catch (const std::bad_alloc&) {
        throw IoError(file.path(), "not enough memory to read this file");
    }
}

} // namespace slabcast
