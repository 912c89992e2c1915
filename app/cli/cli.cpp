// SPDX-License-Identifier: BSD-3-Clause
#include "cli/cli.h"

#include "cli/options.h"
#include "cli/render_command.h"

#include "data/error.h"
#include "data/volume_summary.h"
#include "demo/demo_scenes.h"
#include "io/text_scanner.h"
#include "io/volume_reader.h"
#include "io/vtk_xml_writer.h"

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
  generate --scene halos|marschner-lobb [--points N] [--seed S] [--tets]
           [--encoding appended|binary|ascii] [--no-compress] -o OUT.vtu
      Writes a built-in demo scene as a VTK XML unstructured grid; --tets adds
      the 3D Delaunay tetrahedra of its points.
)";
constexpr const char* kUsageTail = R"(  help
      This text.

Exit status: 0 on success, 2 for bad input or options, 1 for an internal error.
)";

std::string usage() {
    return std::string(kUsageHead) + kRenderUsage + kUsageTail;
}

int info(std::span<const std::string> args, std::ostream& out) {
    const Parsed p = parse(args, {"--q"}, {"--json", "--no-cells"});
    if (p.positional.size() != 1) throw UsageError("info takes one FILE");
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
    if (!scene) throw UsageError("unknown scene '" + sceneName + "': expected halos or marschner-lobb");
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
