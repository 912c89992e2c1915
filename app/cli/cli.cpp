// SPDX-License-Identifier: BSD-3-Clause
#include "cli/cli.h"

#include "data/boundary_surface.h"

#include "cli/options.h"
#include "cli/accuracy_command.h"
#include "cli/reference_command.h"
#include "cli/render_command.h"
#include "cli/render_setup.h"

#include "data/error.h"
#include "data/volume_summary.h"
#include "demo/demo_scenes.h"
#include "io/text_scanner.h"
#include "io/volume_reader.h"
#include "io/vtk_xml_writer.h"
#include "hierarchy/hierarchy.h"
#include "hierarchy/hierarchy_file.h"
#include "model/preset_export.h"
#include "model/session.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include <chrono>
#include <map>
#include <optional>
#include <vector>

namespace slabcast::cli {

namespace {

constexpr const char* kUsageHead = R"(Usage: slabcast-cli COMMAND [OPTIONS]

Commands:
  info FILE [--json] [--q SOLUTION.q] [--no-cells]
      Format, points, cells by type, fields with ranges and NaN counts, bounds,
      nearest-neighbour spacing and memory of a data file.
  generate --scene halos|marschner-lobb|boundary-layer [--points N] [--seed S] [--tets]
           [--encoding appended|binary|ascii] [--no-compress] -o OUT.vtu
      Writes a built-in demo scene as a VTK XML unstructured grid; --tets adds
      the 3D Delaunay tetrahedra of its points.
  build FILE [--min-points N] [--threads N] [--q SOLUTION.q]
        [--surface auto|convex|concave[=ALPHA]] -o OUT.slabh
      Builds the multi-resolution hierarchy (maximal independent sets of the
      3D Delaunay graph, down to N points, default 4000; --threads 1 for a
      sequential, deterministic build, default all cores) and writes it as a
      progressive .slabh file, coarsest level first. info OUT.slabh lists it.
      It stores the data's boundary surface for the occupancy: the cells'
      boundary, else the points' convex hull, or what --surface chooses (as
      for render).
)";
constexpr const char* kUsageTail = R"(  export-presets SESSION [--to paraview|visit|ospray|all] [--name NAME] -o FOLDER
      Hands a session's view to another renderer: ParaView (preset JSON, .pvcc
      camera, a pvpython script rendering with Projected tetra), VisIt (.ct and a
      CLI script), OSPRay (piecewiseLinear transfer function and camera, JSON).
      render SESSION draws a session; render ... --save-session S.slabcast saves one.
  help
      This text.

Exit status: 0 on success, 2 for bad input or options, 1 for an internal error.
)";

std::string usage() {
    return std::string(kUsageHead) + kRenderUsage + kReferenceUsage + kBenchAccuracyUsage + kUsageTail;
}

std::string seconds(double s) {
    std::ostringstream o;
    o << std::fixed << std::setprecision(s < 10 ? 2 : 1) << s << " s";
    return o.str();
}

std::string jsonText(std::string_view text) {
    std::string o = "\"";
    for (unsigned char c : text) {
        if (c == '"' || c == '\\') o += '\\';
        if (c < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            o += buf;
        } else {
            o += char(c);
        }
    }
    return o + "\"";
}

std::string shortNumber(double v, int digits = 6) {
    if (!std::isfinite(v)) return "-";
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    return buf;
}

std::string jsonNumber(double v) {
    return std::isfinite(v) ? shortNumber(v, 17) : "null";
}

// `info` on a hierarchy: the header and the levels, finest first, numbered as in the file (a truncated
// file lacks its finest levels: they are listed as missing).
int hierarchyInfo(const std::string& path, bool json, std::ostream& out) {
    const auto t0 = std::chrono::steady_clock::now();
    const Hierarchy h = readHierarchy(path);
    const double readSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const Volume& finest = *h.levels[0];
    const std::size_t all = h.levelCount() + h.missingFinest;
    if (json) {
        out << "{\n  \"path\": " << jsonText(path) << ",\n  \"format\": \"Slabcast hierarchy (.slabh)\",\n"
            << "  \"levels\": " << all << ",\n  \"levels_present\": " << h.levelCount()
            << ",\n  \"missing_finest\": " << h.missingFinest << ",\n  \"points\": " << finest.pointCount()
            << ",\n  \"duplicates_merged\": " << h.duplicatesMerged << ",\n  \"level_points\": [";
        for (std::size_t k = 0; k < all; ++k)
            out << (k ? ", " : "") << (k < h.missingFinest ? std::string("null") : std::to_string(h.levelCounts[k - h.missingFinest]));
        out << "],\n  \"bounds\": {\"min\": [" << jsonNumber(finest.bounds().min.x) << ", "
            << jsonNumber(finest.bounds().min.y) << ", " << jsonNumber(finest.bounds().min.z) << "], \"max\": ["
            << jsonNumber(finest.bounds().max.x) << ", " << jsonNumber(finest.bounds().max.y) << ", "
            << jsonNumber(finest.bounds().max.z) << "]},\n  \"fields\": [";
        for (std::size_t i = 0; i < finest.fields.size(); ++i) {
            const Field& f = finest.fields[i];
            out << (i ? ",\n" : "\n") << "    {\"name\": " << jsonText(f.name) << ", \"min\": " << jsonNumber(f.stats.min)
                << ", \"max\": " << jsonNumber(f.stats.max) << ", \"nan\": " << f.stats.nanCount
                << ", \"inf\": " << f.stats.infCount << "}";
        }
        out << (finest.fields.empty() ? "],\n" : "\n  ],\n") << "  \"warnings\": [";
        for (std::size_t i = 0; i < h.warnings.size(); ++i) out << (i ? ", " : "") << jsonText(h.warnings[i]);
        out << "]\n}\n";
        return kExitOk;
    }
    out << "File:     " << path << "\nFormat:   Slabcast hierarchy (.slabh), " << all << " level" << (all == 1 ? "" : "s");
    if (h.missingFinest > 0) out << " (" << h.levelCount() << " present)";
    out << " (read in " << seconds(readSeconds) << ")\n";
    for (const std::string& w : h.warnings)
        out << "Warning:  " << w << "\n";
    out << "Points:   " << withThousands(finest.pointCount()) << " (" << withThousands(h.duplicatesMerged)
        << " duplicates merged when it was built)\nLevels:\n";
    for (std::size_t k = 0; k < all; ++k) {
        out << "  " << k << (k == 0 ? " (finest)  " : "            ");
        if (k < h.missingFinest) {
            out << "missing (the file is truncated)\n";
            continue;
        }
        const std::size_t i = k - h.missingFinest;
        out << withThousands(h.levelCounts[i]) << " points";
        if (i > 0)
            out << ", 1/" << std::fixed << std::setprecision(2) << double(h.levelCounts[i - 1]) / double(h.levelCounts[i])
                << " of level " << k - 1;
        out << std::defaultfloat << "\n";
    }
    out << "Fields:   " << finest.fields.size() << "\n";
    std::size_t width = 4;
    for (const Field& f : finest.fields) width = std::max(width, f.name.size());
    for (const Field& f : finest.fields)
        out << "  " << f.name << std::string(width - f.name.size() + 2, ' ') << shortNumber(f.stats.min) << " .. "
            << shortNumber(f.stats.max) << "\n";
    return kExitOk;
}

int build(std::span<const std::string> args, std::ostream& out) {
    const Parsed p = parse(args, {"-o", "--output", "--min-points", "--q", "--threads", "--surface"}, {});
    if (p.positional.size() != 1) throw UsageError("build takes one input FILE");
    const auto output = p.value("-o") ? p.value("-o") : p.value("--output");
    if (!output) throw UsageError("build needs -o OUT.slabh");
    HierarchyOptions options;
    options.minPoints = std::size_t(integerOption(p, "--min-points", 4000, 4, 1000000000));
    // A batch build has the cores to itself: parallel Delaunay insertion by default (0 = all cores).
    options.threads = int(integerOption(p, "--threads", 0, 0, 256));
    ReadOptions read;
    if (auto q = p.value("--q")) read.plot3dSolution = *q;
    const SurfaceChoice surface = surfaceOption(p);
    const std::string& input = p.positional[0];
    const auto t0 = std::chrono::steady_clock::now();
    Volume volume = readVolume(input, read);
    // The cells (or the points, as --surface says) give the boundary surface the file stores for the occupancy;
    // the levels are points alone.
    options.boundary = std::make_shared<const BoundarySurface>(boundaryWithWarning(volume, surface, out));
    volume.cells = {};
    const double readSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out << "Read " << input << ": " << withThousands(volume.pointCount()) << " points in " << seconds(readSeconds)
        << "\nBoundary surface: " << occupancyDescription(options.boundary.get())
        << "\n  level       points    ratio       time   adjacency\n";
    out.flush();
    options.progress = [&](std::size_t level, const LevelReport& r) {
        out << "  " << std::setw(5) << level << std::setw(13) << withThousands(r.points) << std::setw(9)
            << (level == 0 ? std::string("-") : [&] {
                   std::ostringstream o;
                   o << std::fixed << std::setprecision(2) << r.ratio;
                   return o.str();
               }())
            << std::setw(11) << seconds(r.seconds) << std::setw(12) << humanBytes(r.adjacencyBytes) << "\n";
        out.flush();
    };
    const Hierarchy h = buildHierarchy(volume, options);
    const double buildSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() - readSeconds;
    HierarchySource source;
    source.name = std::filesystem::path(input).filename().string();
    std::error_code ec;
    source.bytes = std::filesystem::file_size(input, ec);
    source.crc32 = ec ? 0 : fileCrc32(input);
    writeHierarchy(*output, h, source);
    out << "Wrote " << *output << ": " << h.levelCount() << " level" << (h.levelCount() == 1 ? "" : "s") << ", " << withThousands(h.levelCounts[0])
        << " points (" << withThousands(h.duplicatesMerged) << " duplicates merged), built in "
        << seconds(buildSeconds) << ", " << humanBytes(std::filesystem::file_size(*output)) << "\n";
    return kExitOk;
}

int exportPresetsCommand(std::span<const std::string> args, std::ostream& out) {
    const Parsed p = parse(args, {"--to", "-o", "--output", "--name"}, {});
    if (p.positional.size() != 1) throw UsageError("export-presets takes one SESSION file");
    const auto output = p.value("-o") ? p.value("-o") : p.value("--output");
    if (!output) throw UsageError("export-presets needs -o FOLDER");
    const std::string to = p.value("--to").value_or("all");
    std::vector<PresetTarget> targets;
    if (to == "all") targets = {PresetTarget::ParaView, PresetTarget::VisIt, PresetTarget::OSPRay};
    else targets = {presetTargetFromName(to)};
    const LoadedSession loaded = loadSession(p.positional[0]);
    for (const std::string& w : loaded.warnings)
        out << "warning: " << p.positional[0] << ": " << w << "\n";
    const std::string name = p.value("--name").value_or(std::filesystem::path(p.positional[0]).stem().string());
    for (PresetTarget t : targets)
        for (const std::filesystem::path& f : exportPresets(loaded.session, t, *output, name))
            out << "Wrote " << f.string() << "\n";
    return kExitOk;
}

int info(std::span<const std::string> args, std::ostream& out) {
    const Parsed p = parse(args, {"--q"}, {"--json", "--no-cells"});
    if (p.positional.size() != 1) throw UsageError("info takes one FILE");
    if (looksLikeHierarchy(p.positional[0])) return hierarchyInfo(p.positional[0], p.has("--json"), out);
    ReadOptions options;
    if (auto q = p.value("--q")) options.plot3dSolution = *q;
    options.keepCells = !p.has("--no-cells");
    const Volume volume = readVolume(p.positional[0], options);
    out << (p.has("--json") ? volumeToJson(volume) : describeVolume(volume));
    return kExitOk;
}

int generate(std::span<const std::string> args, std::ostream& out) {
    const Parsed p = parse(args, {"--scene", "--points", "--seed", "-o", "--output", "--encoding"},
                           {"--tets", "--no-compress"});
    if (!p.positional.empty()) throw UsageError("generate takes no positional argument '" + p.positional[0] + "'");
    DemoOptions options;
    const std::string sceneName = p.value("--scene").value_or("halos");
    const auto scene = demoSceneFromName(sceneName);
    if (!scene) throw UsageError("unknown scene '" + sceneName + "': expected " + std::string(kDemoSceneNames));
    options.scene = *scene;
    options.points = static_cast<std::size_t>(integerOption(p, "--points", 200000, 4, 100000000));
    options.seed = static_cast<std::uint32_t>(integerOption(p, "--seed", 1, 0, 0xffffffffLL));
    options.tetrahedra = p.has("--tets");
    const auto output = p.value("-o") ? p.value("-o") : p.value("--output");
    if (!output) throw UsageError("generate needs -o OUT.vtu");

    VtkXmlWriteOptions write;
    const std::string encoding = p.value("--encoding").value_or("appended");
    if (encoding == "appended") write.encoding = VtkXmlEncoding::AppendedRaw;
    else if (encoding == "binary") write.encoding = VtkXmlEncoding::Binary;
    else if (encoding == "ascii") write.encoding = VtkXmlEncoding::Ascii;
    else throw UsageError("unknown encoding '" + encoding + "': expected appended, binary or ascii");
    write.compress = !p.has("--no-compress");

    const auto start = std::chrono::steady_clock::now();
    const Volume volume = generateDemoScene(options);
    const auto generated = std::chrono::steady_clock::now();
    writeVtkXml(volume, *output, write);
    const auto written = std::chrono::steady_clock::now();
    using Seconds = std::chrono::duration<double>;
    out << "Wrote " << *output << ": " << demoSceneName(options.scene) << ", " << withThousands(volume.pointCount())
        << " points, " << withThousands(volume.cells.size()) << " cells (generated in "
        << Seconds(generated - start).count() << " s, written in " << Seconds(written - generated).count()
        << " s)\n";
    return kExitOk;
}

} // namespace

int run(std::span<const std::string> args, std::ostream& out, std::ostream& err) {
    if (args.empty()) {
        err << usage();
        return kExitBadInput;
    }
    const std::string& command = args[0];
    const auto rest = args.subspan(1);
    try {
        if (command == "info") return info(rest, out);
        if (command == "generate") return generate(rest, out);
        if (command == "render") return render(rest, out);
        if (command == "reference") return reference(rest, out);
        if (command == "bench-accuracy") return benchAccuracy(rest, out);
        if (command == "build") return build(rest, out);
        if (command == "export-presets") return exportPresetsCommand(rest, out);
        if (command == "help" || command == "--help" || command == "-h") {
            out << usage();
            return kExitOk;
        }
        err << "slabcast-cli: unknown command '" << command << "'\n\n" << usage();
        return kExitBadInput;
    } catch (const UsageError& e) {
        err << "slabcast-cli " << command << ": " << e.what() << "\n(see slabcast-cli help)\n";
        return kExitBadInput;
    } catch (const IoError& e) {
        err << "slabcast-cli " << command << ": " << e.what() << "\n";
        return kExitBadInput;
    } catch (const RangeError& e) {
        err << "slabcast-cli " << command << ": " << e.what() << "\n";
        return kExitBadInput;
    } catch (const Error& e) {
        err << "slabcast-cli " << command << ": " << e.what() << "\n";
        return kExitBadInput;
    } catch (const std::bad_alloc&) {
        err << "slabcast-cli " << command << ": out of memory\n";
        return kExitFailure;
    } catch (const std::exception& e) {
        err << "slabcast-cli " << command << ": internal error: " << e.what() << "\n";
        return kExitFailure;
    }
}

} // namespace slabcast::cli
