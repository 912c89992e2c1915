// SPDX-License-Identifier: BSD-3-Clause
#include "io/volume_reader.h"

#include "data/memory_budget.h"
#include "io/text_scanner.h"

#include <algorithm>
#include <cctype>
#include <string>

namespace slabcast {

namespace {

std::string_view leadingText(const FileBuffer& file) {
    std::string_view t = file.text().substr(0, 4096);
    if (t.starts_with("\xEF\xBB\xBF")) t.remove_prefix(3);
    while (!t.empty() && std::isspace(static_cast<unsigned char>(t.front()))) t.remove_prefix(1);
    return t;
}

std::string lower(std::string_view s) {
    std::string out(s);
    std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return std::tolower(c); });
    return out;
}

/// A text point list: the first line that is not a comment names columns, among them x, y and z.
bool looksLikePointList(const FileBuffer& file) {
    std::string_view t = leadingText(file);
    if (t.find('\0') != std::string_view::npos) return false;
    while (!t.empty() && (t.front() == '#' || t.front() == '%')) {
        const auto nl = t.find('\n');
        if (nl == std::string_view::npos) return false;
        t.remove_prefix(nl + 1);
    }
    const std::string header = lower(t.substr(0, t.find('\n')));
    TextScanner scanner(file.path(), header);
    scanner.setSeparators(",;\"'");
    bool x = false, y = false, z = false;
    while (auto token = scanner.next()) {
        x |= *token == "x" || token->starts_with("x[") || token->starts_with("x(") || *token == "points:0";
        y |= *token == "y" || token->starts_with("y[") || token->starts_with("y(") || *token == "points:1";
        z |= *token == "z" || token->starts_with("z[") || token->starts_with("z(") || *token == "points:2";
    }
    return x && y && z;
}

} // namespace

std::string_view formatName(FileFormat format) {
    switch (format) {
    case FileFormat::VtkXml: return "VTK XML";
    case FileFormat::LegacyVtk: return "legacy VTK";
    case FileFormat::Plot3d: return "PLOT3D";
    case FileFormat::PointList: return "point list (CSV or text)";
    case FileFormat::Gmsh: return "Gmsh";
    case FileFormat::Enzo: return "Enzo AMR";
    }
    return "unknown";
}

std::optional<FileFormat> sniffFormat(const FileBuffer& file) {
    const std::string_view t = leadingText(file);
    if (t.starts_with("<?xml") || t.starts_with("<VTKFile")) return FileFormat::VtkXml;
    if (t.starts_with("# vtk DataFile") || t.starts_with("# vtk datafile")) return FileFormat::LegacyVtk;
    if (t.starts_with("$MeshFormat")) return FileFormat::Gmsh;
    if (looksLikeEnzo(file)) return FileFormat::Enzo;
    if (looksLikePlot3dGrid(file)) return FileFormat::Plot3d;
    if (looksLikePointList(file)) return FileFormat::PointList;
    return std::nullopt;
}

Volume readVolume(const std::filesystem::path& path, const ReadOptions& options) {
    const FileBuffer file = FileBuffer::read(path);
    if (file.empty()) throw IoError(path, "the file is empty");
    auto format = sniffFormat(file);
    // PLOT3D has no signature: a damaged grid matches nothing, yet its name says what it was meant to be, and
    // the PLOT3D reader's message (which byte, which layout) helps more than "unrecognised content".
    if (!format) {
        const std::string name = lower(path.filename().string());
        const std::string ext = lower(path.extension().string());
        if (name.find("xyz") != std::string::npos || ext == ".x" || ext == ".g" || ext == ".grd")
            format = FileFormat::Plot3d;
    }
    if (!format) {
        // Recognised containers Slabcast cannot read yet: say what they are rather than "unrecognised".
        const std::string_view head = file.text().substr(0, 8);
        const std::string ext = lower(path.extension().string());
        const bool exodusName = ext == ".ex2" || ext == ".exo" || ext == ".e" || ext == ".g";
        if (head.starts_with("CDF\x01") || head.starts_with("CDF\x02") || head.starts_with("CDF\x05"))
            throw IoError::atByte(path, 0,
                                  std::string(exodusName ? "Exodus II (netCDF classic)" : "netCDF classic") +
                                      " files are not supported yet; convert to .vtu in ParaView (File > Save Data)");
        if (head.starts_with("\x89HDF\r\n\x1a\n"))
            throw IoError::atByte(path, 0,
                                  std::string(exodusName ? "Exodus II (netCDF-4/HDF5)" : "HDF5") +
                                      " files are not supported on their own; Enzo data opens from its .hierarchy "
                                      "file, other data converts to .vtu in ParaView");
    }
    if (!format)
        throw IoError::atByte(path, 0,
                              "unrecognised content: expected VTK XML (.vtu/.vts/.vtr/.vti/.pvtu), legacy VTK, "
                              "PLOT3D (.xyz + .q), a point list with an x,y,z header, Gmsh (.msh) or Enzo "
                              "(.hierarchy)");
    try {
        switch (*format) {
        case FileFormat::VtkXml: return readVtkXml(file, options);
        case FileFormat::LegacyVtk: return readLegacyVtk(file, options);
        case FileFormat::Plot3d: return readPlot3d(file, options);
        case FileFormat::PointList: return readPointList(file, options);
        case FileFormat::Gmsh: return readGmsh(file, options);
        case FileFormat::Enzo: return readEnzo(file, options);
        }
    } catch (const IoError&) {
        throw;
    } catch (const Error& e) {
        // Data-model checks (array lengths, cell indices, NaN coordinates) know no file: name it here.
        throw IoError(path, e.what());
    } catch (const std::bad_alloc&) {
        // An allocation the checks before it did not foresee (they are lower bounds).
        throw IoError(path, "not enough memory to read this file (" + formatBytes(availableMemory().bytes) +
                                " available)");
    }
    throw IoError(path, "unsupported format");
}

} // namespace slabcast
