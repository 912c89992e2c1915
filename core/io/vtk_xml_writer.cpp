// SPDX-License-Identifier: BSD-3-Clause
#include "io/vtk_xml_writer.h"

#include "io/atomic_file.h"

#include "data/error.h"
#include "io/codec.h"
#include "io/file_buffer.h"
#include "io/vtk_cell_types.h"

#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <system_error>

namespace slabcast {

namespace {

std::string escapeXml(std::string_view s) {
    std::string out;
    for (char c : s) {
        switch (c) {
        case '&':
            out += "&amp;";
            break;
        case '<':
            out += "&lt;";
            break;
        case '>':
            out += "&gt;";
            break;
        case '"':
            out += "&quot;";
            break;
        case '\'':
            out += "&apos;";
            break;
        default:
            out += c;
        }
    }
    return out;
}

/// One array, ready in both forms: values as text and raw bytes in the file's byte order.
struct ArrayData {
    std::string type;
    std::string name;
    int components = 1;
    std::string text;
    std::vector<std::byte> raw;
};

template <class T> void appendNumber(std::string& text, T v) {
    char buf[64];
    auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
    text.append(buf, ec == std::errc() ? end : buf);
}

template <class T>
ArrayData makeArray(std::string type, std::string name, int components, std::span<const T> values,
                    std::endian order, bool wantText) {
    ArrayData a{std::move(type), std::move(name), components, {}, {}};
    if (wantText) {
        for (std::size_t i = 0; i < values.size(); ++i) {
            a.text += (i % 9 == 0) ? "\n          " : " ";
            appendNumber(a.text, values[i]);
        }
        a.text += "\n        ";
    } else {
        a.raw.resize(values.size() * sizeof(T));
        for (std::size_t i = 0; i < values.size(); ++i) {
            const T v = order == std::endian::native ? values[i] : byteSwapped(values[i]);
            std::memcpy(a.raw.data() + i * sizeof(T), &v, sizeof(T));
        }
    }
    return a;
}

class Encoder {
  public:
    explicit Encoder(const VtkXmlWriteOptions& o) : m_o(o) {}

    /// Header and data of one binary array: raw bytes, or base64 text for the base64 encodings.
    std::string encode(const std::vector<std::byte>& raw) const {
        std::vector<std::byte> header;
        if (!m_o.compress) {
            putWord(header, raw.size());
            if (m_o.encoding == VtkXmlEncoding::AppendedRaw)
                return bytesToString(header) + bytesToString(raw);
            header.insert(header.end(), raw.begin(), raw.end());
            return encodeBase64(header); // VTK encodes the header and the data as one stream
        }
        const std::size_t bs = m_o.zlibBlockSize;
        const std::size_t blocks = (raw.size() + bs - 1) / bs;
        std::vector<std::byte> data;
        std::vector<std::uint64_t> sizes;
        for (std::size_t b = 0; b < blocks; ++b) {
            const std::size_t begin = b * bs, n = std::min(bs, raw.size() - begin);
            const auto z = deflateBytes(std::span<const std::byte>(raw).subspan(begin, n));
            sizes.push_back(z.size());
            data.insert(data.end(), z.begin(), z.end());
        }
        putWord(header, blocks);
        putWord(header, bs);
        putWord(header, raw.size() % bs);
        for (std::uint64_t s : sizes)
            putWord(header, s);
        if (m_o.encoding == VtkXmlEncoding::AppendedRaw) return bytesToString(header) + bytesToString(data);
        return encodeBase64(header) + encodeBase64(data); // compressed: two streams, as VTK writes them
    }

  private:
    void putWord(std::vector<std::byte>& out, std::uint64_t v) const {
        if (m_o.headerType == VtkXmlHeaderType::UInt32) {
            if (v > std::numeric_limits<std::uint32_t>::max())
                throw RangeError("an array of " + std::to_string(v) + " bytes needs UInt64 headers");
            auto w = static_cast<std::uint32_t>(v);
            if (m_o.byteOrder != std::endian::native) w = byteSwapped(w);
            const auto* p = reinterpret_cast<const std::byte*>(&w);
            out.insert(out.end(), p, p + 4);
        } else {
            if (m_o.byteOrder != std::endian::native) v = byteSwapped(v);
            const auto* p = reinterpret_cast<const std::byte*>(&v);
            out.insert(out.end(), p, p + 8);
        }
    }
    static std::string bytesToString(const std::vector<std::byte>& b) {
        return std::string(reinterpret_cast<const char*>(b.data()), b.size());
    }
    const VtkXmlWriteOptions& m_o;
};

} // namespace

std::string vtkXmlBytes(const Volume& volume, const VtkXmlWriteOptions& o) {
    if (o.zlibBlockSize == 0) throw RangeError("zlib block size 0 outside [1, 2^32)");
    const bool ascii = o.encoding == VtkXmlEncoding::Ascii;
    const bool appended =
        o.encoding == VtkXmlEncoding::AppendedRaw || o.encoding == VtkXmlEncoding::AppendedBase64;
    const bool compress = o.compress && !ascii;
    VtkXmlWriteOptions eff = o;
    eff.compress = compress;
    const Encoder encoder(eff);

    const std::size_t n = volume.pointCount();
    std::vector<ArrayData> pointData;
    for (const Field& f : volume.fields)
        pointData.push_back(makeArray<float>("Float32", f.name, 1, f.values, o.byteOrder, ascii));

    ArrayData points;
    if (o.doublePoints) {
        std::vector<double> xyz(3 * n);
        for (std::size_t i = 0; i < n; ++i) {
            const glm::dvec3 p = volume.absolutePosition(i);
            xyz[3 * i] = p.x, xyz[3 * i + 1] = p.y, xyz[3 * i + 2] = p.z;
        }
        points = makeArray<double>("Float64", "Points", 3, xyz, o.byteOrder, ascii);
    } else {
        std::vector<float> xyz(3 * n);
        for (std::size_t i = 0; i < n; ++i) {
            const glm::dvec3 p = volume.absolutePosition(i);
            xyz[3 * i] = float(p.x), xyz[3 * i + 1] = float(p.y), xyz[3 * i + 2] = float(p.z);
        }
        points = makeArray<float>("Float32", "Points", 3, xyz, o.byteOrder, ascii);
    }

    const Cells& cells = volume.cells;
    std::vector<std::int64_t> connectivity(cells.connectivity.begin(), cells.connectivity.end());
    std::vector<std::int64_t> offsets(cells.offsets.begin() + 1, cells.offsets.end());
    std::vector<std::uint8_t> types;
    for (CellType t : cells.types)
        types.push_back(static_cast<std::uint8_t>(vtkTypeId(t)));
    std::vector<ArrayData> cellArrays;
    cellArrays.push_back(
        makeArray<std::int64_t>("Int64", "connectivity", 1, connectivity, o.byteOrder, ascii));
    cellArrays.push_back(makeArray<std::int64_t>("Int64", "offsets", 1, offsets, o.byteOrder, ascii));
    // UInt8 text would be written as characters by to_chars on a char type: write them as numbers.
    if (ascii) {
        std::vector<int> wide(types.begin(), types.end());
        ArrayData t = makeArray<int>("UInt8", "types", 1, wide, o.byteOrder, true);
        cellArrays.push_back(std::move(t));
    } else {
        cellArrays.push_back(makeArray<std::uint8_t>("UInt8", "types", 1, types, o.byteOrder, false));
    }
    // Polyhedra in the layout every VTK since 5.8 reads (VTK 9.4 also reads it): `faces` holds, per
    // polyhedron, its face count and then each face's corner count and corners; `faceoffsets` the end of
    // each cell's entry in `faces`, or -1 for a cell that is not a polyhedron.
    if (!cells.faceOffsets.empty()) {
        std::vector<std::int64_t> faces, faceOffsets;
        faces.reserve(cells.faceStream.size() + cells.size());
        faceOffsets.reserve(cells.size());
        for (std::size_t c = 0; c < cells.size(); ++c) {
            if (cells.types[c] != CellType::Polyhedron) {
                faceOffsets.push_back(-1);
                continue;
            }
            const auto stream = cells.faces(c);
            std::int64_t count = 0;
            forEachFace(stream, [&](std::span<const std::uint32_t>) { ++count; });
            faces.push_back(count);
            faces.insert(faces.end(), stream.begin(), stream.end());
            faceOffsets.push_back(static_cast<std::int64_t>(faces.size()));
        }
        cellArrays.push_back(makeArray<std::int64_t>("Int64", "faces", 1, faces, o.byteOrder, ascii));
        cellArrays.push_back(makeArray<std::int64_t>("Int64", "faceoffsets", 1, faceOffsets, o.byteOrder, ascii));
    }

    std::string appendedData;
    auto dataArray = [&](const ArrayData& a) {
        std::string s = "        <DataArray type=\"" + a.type + "\" Name=\"" + escapeXml(a.name) + "\"";
        if (a.components != 1) s += " NumberOfComponents=\"" + std::to_string(a.components) + "\"";
        if (ascii) return s + " format=\"ascii\">" + a.text + "</DataArray>\n";
        if (appended) {
            s += " format=\"appended\" offset=\"" + std::to_string(appendedData.size()) + "\"/>\n";
            appendedData += encoder.encode(a.raw);
            return s;
        }
        return s + " format=\"binary\">\n          " + encoder.encode(a.raw) + "\n        </DataArray>\n";
    };

    std::string xml =
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"";
    xml += o.byteOrder == std::endian::big ? "BigEndian" : "LittleEndian";
    xml += "\" header_type=\"";
    xml += o.headerType == VtkXmlHeaderType::UInt64 ? "UInt64" : "UInt32";
    xml += "\"";
    if (compress) xml += " compressor=\"vtkZLibDataCompressor\"";
    xml += ">\n  <UnstructuredGrid>\n    <Piece NumberOfPoints=\"" + std::to_string(n) +
           "\" NumberOfCells=\"" + std::to_string(cells.size()) + "\">\n      <PointData>\n";
    for (const ArrayData& a : pointData)
        xml += dataArray(a);
    xml += "      </PointData>\n      <Points>\n" + dataArray(points) + "      </Points>\n      <Cells>\n";
    for (const ArrayData& a : cellArrays)
        xml += dataArray(a);
    xml += "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n";
    if (appended) {
        xml += "  <AppendedData encoding=\"";
        xml += o.encoding == VtkXmlEncoding::AppendedRaw ? "raw" : "base64";
        xml += "\">\n   _" + appendedData + "\n  </AppendedData>\n";
    }
    xml += "</VTKFile>\n";
    return xml;
}

void writeVtkXml(const Volume& volume, const std::filesystem::path& path, const VtkXmlWriteOptions& options) {
    writeFileAtomically(path, vtkXmlBytes(volume, options));
}

} // namespace slabcast
