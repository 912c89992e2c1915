// SPDX-License-Identifier: BSD-3-Clause
#include "cli/reference_command.h"

#include "cli/cli.h"
#include "cli/options.h"
#include "cli/render_setup.h"
#include "render/frame_attributes.h"
#include "model/session.h"
#include "data/volume_summary.h"
#include "io/exr_writer.h"
#include "model/transfer_function_io.h"
#include "reference/reference_renderer.h"
#include "reference/tet_mesh.h"

#include <algorithm>
#include <chrono>
#include <filesystem>

namespace slabcast::cli {

const char* const kReferenceUsage = R"(  reference DATA [--field F] [--view ...| --camera ...] [--ortho] [--parallel-scale S]
         [--tf PRESET.json] [--log|--linear] [--unit-distance D] [--size WxH] [--level N]
         [--background r,g,b] [--clip x0,y0,z0,x1,y1,z1] [--threads N] [--float] [--q SOLUTION.q]
         -o OUT.exr|OUT.png
      The exact reference image: a ray caster over the file's cells split into
      tetrahedra (or the 3D Delaunay tetrahedra of the points), integrating the
      same transfer function exactly. Same camera, transfer function and clip
      box (the data inside it; a SESSION's unless --clip) as render.
)";

int reference(std::span<const std::string> args, std::ostream& out) {
    const Parsed p = parse(args,
                           {"--field", "--view", "--camera", "--parallel-scale", "--tf", "--unit-distance", "--size",
                            "--background", "--threads", "--level", "--q", "--points", "--clip", "-o", "--output"},
                           {"--ortho", "--log", "--linear", "--float"});
    if (p.positional.size() != 1) throw UsageError("reference takes one DATA file (or demo:halos, or a SESSION)");
    const auto [outPath, extension] = imageOutput(p, "reference");
    // A session gives the data, field, camera, transfer function, size and background; options override.
    const FrameArguments arguments = frameArguments(p, out);
    const std::optional<Session>& session = arguments.session;
    const std::string& data = arguments.data;
    const std::size_t level = arguments.level;
    const int width = arguments.width, height = arguments.height;
    if (std::int64_t(width) * height > ImageRgba::kMaxImagePixels)
        throw RangeError("a reference image of " + std::to_string(width) + "x" + std::to_string(height) +
                         " does not fit in memory");
    CompositorSettings cs;
    cs.width = width;
    cs.height = height;
    cs.threads = int(integerOption(p, "--threads", 0, 0, 256));
    if (auto bg = p.value("--background")) {
        const std::vector<double> v = numberList("--background", *bg, 3);
        cs.background = {v[0], v[1], v[2]};
    } else {
        cs.background = session ? session->background : glm::dvec3(0.1, 0.1, 0.1);
    }
    cs.validate();

    const auto t0 = std::chrono::steady_clock::now();
    const Volume volume = loadData(data, p, level, out, /*keepCells=*/true);
    const double loadSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::size_t field = fieldIndex(p, volume, data);
    if (session && !p.value("--field") && !session->field.empty()) {
        const Field* f = volume.findField(session->field);
        if (!f) throw IoError(p.positional[0], "field '" + session->field + "' is not in " + data);
        field = std::size_t(f - volume.fields.data());
    }
    const Camera camera =
        session && !p.value("--view") && !p.value("--camera") ? session->camera : makeCamera(p, volume.bounds());
    warnIfConstant(volume, field, out);
    const TransferFunction tf = session && !p.value("--tf")
                                    ? session->transferFunction
                                    : makeTransferFunction(p, volume.fields[field], volume.bounds(), out);
    if (session && !p.value("--tf")) out << "Scale:    " << scaleNote(tf, volume.fields[field], "the session's") << "\n";

    const auto m0 = std::chrono::steady_clock::now();
    const TetMesh mesh = TetMesh::fromVolume(volume, field);
    const double meshSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - m0).count();
    out << "Reference of " << data << " (field '" << volume.fields[field].name << "', "
        << withThousands(volume.pointCount()) << " points, read in " << ms(loadSeconds) << "): "
        << withThousands(mesh.tets.size()) << " tets "
        << (mesh.fromDelaunay ? "(3D Delaunay of the points)"
                              : "(from " + withThousands(mesh.sourceCells) + " cells)")
        << " in " << ms(meshSeconds) << ", " << withThousands(mesh.flatTets) << " flat and "
        << withThousands(mesh.nonFiniteTets) << " non-finite dropped\n";

    // The clip box, as render takes it: the data inside it (the session's unless --clip says otherwise).
    std::optional<Bounds> clip;
    if (auto c = p.value("--clip")) {
        const std::vector<double> v = numberList("--clip", *c, 6);
        clip = Bounds{{v[0], v[1], v[2]}, {v[3], v[4], v[5]}};
        if (clip->isEmpty()) throw UsageError("--clip " + *c + ": the box is inverted");
    } else if (session) {
        clip = session->clipBox;
    }
    if (clip) out << "Clip box: the data inside it\n";

    ReferenceStats stats;
    const ImageRgba image = ReferenceRenderer::render(mesh, camera, tf, cs, &stats, nullptr, clip ? &*clip : nullptr);
    out << withThousands(stats.intervals) << " intervals, " << withThousands(stats.projectedTets) << " tets projected, "
        << withThousands(stats.skippedTets) << " skipped, rendered " << width << "x" << height << " in "
        << ms(stats.seconds) << "\n";

    if (extension == ".exr") {
        ExrWriteOptions exr;
        exr.pixelType = p.has("--float") ? ExrPixelType::Float : ExrPixelType::Half;
        exr.attributes = exrFrameAttributes(camera, tf, volume, field, level, clip, "reference", SLABCAST_VERSION);
        exr.attributes.emplace_back("slabcast.renderer", "reference");
        writeExr(outPath, image, exr);
    } else {
        writePng(outPath, image.flattenOver(cs.background));
    }
    out << "Wrote " << outPath.string() << "\n";
    return kExitOk;
}

} // namespace slabcast::cli
