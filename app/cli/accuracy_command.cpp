// SPDX-License-Identifier: BSD-3-Clause
#include "cli/accuracy_command.h"

#include "data/boundary_surface.h"

#include "cli/cli.h"
#include "cli/options.h"
#include "cli/render_setup.h"
#include "data/volume_summary.h"
#include "hierarchy/hierarchy.h"
#include "hierarchy/hierarchy_file.h"
#include "pipeline/frame_pipeline.h"
#include "reference/accuracy_plot.h"
#include "reference/image_metrics.h"
#include "reference/reference_renderer.h"
#include "reference/tet_mesh.h"
#include "render/cpu_compositor.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <tuple>
#include <memory>
#include <sstream>

namespace slabcast::cli {

const char* const kBenchAccuracyUsage = R"(  bench-accuracy DATA [--views K] [--size WxH] [--levels all|N] [--field F]
         [--tf PRESET.json] [--log|--linear] [--unit-distance D] [--min-points N]
         [--slabs 25,50,100,200] [--boundaries hull,nearest,transparent]
         [--classifications fragment,vertex] [--occupancy on,off] [--tilt DEG]
         [--surface auto|convex|concave[=ALPHA]] [--threads N] [--q SOLUTION.q]
         [-o PREFIX]
      Run time against error. For K views (default 3: iso, +z, +x; perspective)
      renders the exact reference, then every hierarchy level (--levels N: the N
      finest; built in memory, or read from a .slabh) with every target slab
      count, a fixed max points per slab of points/40, each boundary mode and
      classification, with and without thickness correction (without: every
      slab counts as one unit distance thick, the paper's per-slab opacity), with
      the occupancy on (default; off, or both with --occupancy on,off), on
      the CPU compositor at --size (default 256x256); --surface chooses the
      occupancy's boundary surface as for render. --tilt turns the axis views
      by DEG degrees (generic views of gridded data). Writes PREFIX.csv and
      PREFIX.svg (RMSE against time, Pareto front); default PREFIX: accuracy.
)";

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Forwards a frame to `next` with every slab's thickness replaced by `unitDistance`, so that a slab's alpha
/// is 1 - exp(-opacity) (divided by the ray's cosine for perspective) whatever its true thickness: the
/// paper's per-slab opacity, without the correction for slab thickness.
class UncorrectedThickness : public SlabConsumer {
  public:
    UncorrectedThickness(SlabConsumer& next, double unitDistance) : m_next(next), m_unitDistance(unitDistance) {}
    void beginFrame(const FrameInfo& frame) override { m_next.beginFrame(frame); }
    void consumeSlab(const MeshedSlab& slab) override {
        MeshedSlab copy = slab;
        copy.thickness = m_unitDistance;
        m_next.consumeSlab(copy);
    }
    void endFrame(bool complete) override { m_next.endFrame(complete); }

  private:
    SlabConsumer& m_next;
    double m_unitDistance;
};

/// Rotates the eye about the centre by `degrees` around the up vector, then by 0.6 `degrees` around the
/// right vector (an axis view made generic: no data plane stays parallel to the slabs).
Camera tilted(Camera camera, double degrees) {
    auto rotate = [](const glm::dvec3& v, const glm::dvec3& axis, double radians) {
        const glm::dvec3 k = glm::normalize(axis);
        return v * std::cos(radians) + glm::cross(k, v) * std::sin(radians) +
               k * glm::dot(k, v) * (1.0 - std::cos(radians));
    };
    const double r = degrees * 3.14159265358979323846 / 180.0;
    glm::dvec3 offset = camera.eye - camera.centre;
    offset = rotate(offset, camera.up, r);
    const glm::dvec3 right = glm::cross(offset, camera.up);
    offset = rotate(offset, right, 0.6 * r);
    camera.up = glm::normalize(rotate(camera.up, right, 0.6 * r));
    camera.eye = camera.centre + offset;
    camera.validate();
    return camera;
}

std::vector<std::string> splitList(const std::string& option, const std::string& text,
                                   const std::vector<std::string>& allowed) {
    std::vector<std::string> out;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ',')) {
        if (std::find(allowed.begin(), allowed.end(), item) == allowed.end()) {
            std::string names;
            for (const std::string& a : allowed)
                names += (names.empty() ? "" : ", ") + a;
            throw UsageError("option " + option + ": unknown value '" + item + "' (expected " + names + ")");
        }
        if (std::find(out.begin(), out.end(), item) == out.end()) out.push_back(item);
    }
    if (out.empty()) throw UsageError("option " + option + " needs at least one value");
    return out;
}

std::vector<int> slabCounts(const std::string& text) {
    std::vector<int> out;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ',')) {
        const auto v = TextScanner::parseInt(item);
        if (!v) throw UsageError("option --slabs expects integers separated by commas, got '" + text + "'");
        if (*v < 1 || *v > 1000000) throw RangeError("option --slabs: " + item + " outside [1, 1000000]");
        out.push_back(int(*v));
    }
    if (out.empty()) throw UsageError("option --slabs needs at least one value");
    return out;
}

struct Run {
    std::string view;
    std::size_t level = 0;
    std::size_t points = 0;
    std::string slicing; ///< "target" or "max-points"
    int targetSlabs = 0;
    std::size_t maxPointsPerSlab = 0;
    std::size_t slabs = 0;
    std::string boundary;
    std::string classification;
    bool corrected = true;
    bool occupancy = true;
    double transform = 0, slice = 0, mesh = 0, cull = 0, pipeline = 0, compositing = 0, frame = 0;
    std::size_t triangles = 0;
    double rmse = 0, maxError = 0, psnrDb = 0, ssim = 0;
    double referenceSeconds = 0;
};

std::string num(double v, int precision = 6) {
    std::ostringstream s;
    s << std::setprecision(precision) << v;
    return s.str();
}

std::string csvField(const std::string& text) {
    if (text.find_first_of(",\"\n") == std::string::npos) return text;
    std::string out = "\"";
    for (char c : text)
        out += c == '"' ? std::string("\"\"") : std::string(1, c);
    return out + "\"";
}

void writeAtomically(const std::filesystem::path& path, const std::string& text) {
    std::filesystem::path tmp = path;
    tmp += ".tmp";
    {
        std::ofstream file(tmp, std::ios::binary | std::ios::trunc);
        if (!file) throw IoError(path, "cannot open the temporary file for writing");
        file << text;
        file.flush();
        if (!file) throw IoError(path, "cannot write");
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        std::filesystem::remove(tmp, ec);
        throw IoError(path, "cannot rename the temporary file into place");
    }
}

} // namespace

/// The CSV columns, in order.
const char* const kAccuracyCsvHeader =
    "data,field,view,level,points,slicing,target_slabs,max_points_per_slab,slabs,boundary,classification,"
    "compositor,thickness_correction,occupancy,transform_ms,slice_ms,mesh_ms,cull_ms,pipeline_ms,compositing_ms,frame_ms,"
    "triangles,rmse,max_error,psnr_db,ssim,reference_ms";

int benchAccuracy(std::span<const std::string> args, std::ostream& out) {
    const Parsed p = parse(args,
                           {"--views", "--size", "--levels", "--field", "--tf", "--unit-distance", "--min-points",
                            "--slabs", "--boundaries", "--classifications", "--threads", "--q", "--points", "--tilt", "-o",
                            "--output", "--occupancy", "--surface"},
                           {"--log", "--linear"});
    if (p.positional.size() != 1) throw UsageError("bench-accuracy takes one DATA file (or demo:halos)");
    const std::string data = p.positional[0];
    const int viewCount = int(integerOption(p, "--views", 3, 1, 7));
    const auto [width, height] = parseSize(p.value("--size").value_or("256x256"));
    if (std::int64_t(width) * height > (std::int64_t{1} << 24))
        throw RangeError("--size " + std::to_string(width) + "x" + std::to_string(height) +
                         " above 2^24 pixels: too large for a benchmark");
    const std::string levelsText = p.value("--levels").value_or("all");
    std::size_t maxLevels = 64;
    if (levelsText != "all") {
        const auto v = TextScanner::parseInt(levelsText);
        if (!v) throw UsageError("option --levels expects all or a number, got '" + levelsText + "'");
        if (*v < 1 || *v > 64) throw RangeError("option --levels " + levelsText + " outside [1, 64]");
        maxLevels = std::size_t(*v);
    }
    const auto minPoints = std::size_t(integerOption(p, "--min-points", 4000, 4, 1000000000));
    const std::vector<int> targets = slabCounts(p.value("--slabs").value_or("25,50,100,200"));
    const std::vector<std::string> boundaries =
        splitList("--boundaries", p.value("--boundaries").value_or("hull,nearest,transparent"),
                  {"hull", "nearest", "transparent"});
    const std::vector<std::string> classifications = splitList(
        "--classifications", p.value("--classifications").value_or("fragment,vertex"), {"fragment", "vertex"});
    std::vector<bool> occupancies;
    for (const std::string& o : splitList("--occupancy", p.value("--occupancy").value_or("on"), {"on", "off"}))
        occupancies.push_back(o == "on");
    const SurfaceChoice surfaceChoice = surfaceOption(p);
    const int threads = int(integerOption(p, "--threads", 0, 0, 256));
    double tilt = 0.0;
    if (auto text = p.value("--tilt")) {
        const auto v = TextScanner::parseDouble(*text);
        if (!v) throw UsageError("option --tilt expects degrees, got '" + *text + "'");
        if (!(*v >= 0.0 && *v <= 45.0)) throw RangeError("option --tilt " + *text + " outside [0, 45] degrees");
        tilt = *v;
    }
    const std::string prefix = p.value("-o").value_or(p.value("--output").value_or("accuracy"));
    const std::filesystem::path csvPath = prefix + ".csv", svgPath = prefix + ".svg";
    if (!csvPath.parent_path().empty() && !std::filesystem::is_directory(csvPath.parent_path()))
        throw IoError(csvPath, "the folder does not exist");

    // The data with its cells (for the reference) and its levels (for the previewer).
    const auto t0 = std::chrono::steady_clock::now();
    std::shared_ptr<const Volume> full;
    std::shared_ptr<const BoundarySurface> surface; // the data's boundary, the same for every level
    std::vector<std::shared_ptr<const Volume>> levels;
    if (data.rfind("demo:", 0) != 0 && looksLikeHierarchy(data)) {
        const Hierarchy h = readHierarchy(data);
        for (const std::string& w : h.warnings)
            out << "warning: " << w << "\n";
        if (h.levels.empty()) throw RangeError(data + " holds no level");
        full = h.levels[0];
        levels = h.levels;
        // The stored surface is the data's; one chosen by --surface is the finest level's (the data's points).
        if (surfaceChoice.kind != SurfaceChoice::Kind::Auto)
            surface = std::make_shared<const BoundarySurface>(boundaryWithWarning(*full, surfaceChoice, out));
        else
            surface = h.boundary ? h.boundary : std::make_shared<const BoundarySurface>(convexHullOfPoints(*full));
    } else {
        full = std::make_shared<const Volume>(loadData(data, p, 0, out, /*keepCells=*/true, &surface, surfaceChoice));
        if (maxLevels > 1) {
            HierarchyOptions ho;
            ho.minPoints = minPoints;
            levels = buildHierarchy(*full, ho).levels;
            levels[0] = full; // all points: the same as the hierarchy's finest level but for duplicates
        } else {
            levels = {full};
        }
    }
    if (levels.size() > maxLevels) levels.resize(maxLevels);
    const std::size_t field = fieldIndex(p, *full, data);
    std::vector<std::size_t> levelFields;
    for (const auto& level : levels) {
        const Field* f = level->findField(full->fields[field].name);
        if (!f) throw RangeError("a level of " + data + " lacks field '" + full->fields[field].name + "'");
        levelFields.push_back(std::size_t(f - level->fields.data()));
    }
    warnIfConstant(*full, field, out);
    const TransferFunction tf = makeTransferFunction(p, full->fields[field], full->bounds(), out);
    const auto table = std::make_shared<const TransferTable>(tf);
    const TetMesh mesh = TetMesh::fromVolume(*full, field);
    out << "bench-accuracy " << data << " (field '" << full->fields[field].name << "', "
        << withThousands(full->pointCount()) << " points, " << levels.size() << " level"
        << (levels.size() == 1 ? "" : "s") << ", reference mesh " << withThousands(mesh.tets.size()) << " tets"
        << (mesh.fromDelaunay ? " (Delaunay)" : " (cells)") << ", prepared in " << ms(secondsSince(t0)) << ")\n";
    if (std::find(occupancies.begin(), occupancies.end(), true) != occupancies.end())
        out << "Occupancy: " << occupancyDescription(surface.get()) << "\n";

    static const std::vector<std::pair<std::string, ViewAxis>> kAxes = {
        {"+z", ViewAxis::PlusZ}, {"+x", ViewAxis::PlusX}, {"+y", ViewAxis::PlusY},
        {"-x", ViewAxis::MinusX}, {"-y", ViewAxis::MinusY}, {"-z", ViewAxis::MinusZ}};
    CompositorSettings cs;
    cs.width = width;
    cs.height = height;
    cs.threads = threads;
    cs.validate();

    std::vector<Run> runs;
    for (int v = 0; v < viewCount; ++v) {
        const std::string viewName =
            v == 0 ? "iso" : kAxes[std::size_t(v - 1)].first + (tilt > 0.0 ? "~" + num(tilt, 3) : std::string());
        Camera camera = v == 0 ? Camera::isometric(full->bounds(), Projection::Perspective)
                               : Camera::axisView(full->bounds(), kAxes[std::size_t(v - 1)].second,
                                                  Projection::Perspective);
        if (v > 0 && tilt > 0.0) camera = tilted(camera, tilt);
        ReferenceStats refStats;
        const ImageRgba reference = ReferenceRenderer::render(mesh, camera, tf, cs, &refStats);
        out << "view " << viewName << ": reference " << withThousands(refStats.intervals) << " intervals in "
            << ms(refStats.seconds) << "\n";

        for (std::size_t li = 0; li < levels.size(); ++li) {
            const std::shared_ptr<const Volume>& level = levels[li];
            const std::size_t n = level->pointCount();
            FramePipeline pipeline;
            pipeline.setVolume(level, levelFields[li]);
            pipeline.setTransferTable(table);
            CpuCompositor compositor;
            compositor.setTransferTable(table);

            // Slicing settings: each target slab count, then a fixed limit of n / 40 points per slab.
            std::vector<SlicingParameters> slicings;
            for (int t : targets) {
                SlicingParameters s;
                s.targetSlabCount = t;
                slicings.push_back(s);
            }
            SlicingParameters fixed;
            fixed.maxPointsPerSlab = std::clamp<std::size_t>(n / 40, 16, 10000000);
            slicings.push_back(fixed);

            for (const SlicingParameters& slicing : slicings) {
                for (const std::string& boundary : boundaries) {
                    for (const bool occupancy : occupancies) {
                        PipelineSettings ps;
                        ps.threads = threads;
                        ps.slicing = slicing;
                        ps.boundary = boundary == "hull"      ? BoundaryMode::Hull
                                      : boundary == "nearest" ? BoundaryMode::Nearest
                                                              : BoundaryMode::Transparent;
                        ps.coverSlabDepth = occupancy && surface && surface->usable();
                        pipeline.setSettings(ps);
                        // The first run of a geometry meshes (cold); the others re-use its meshes. Every run's
                        // frame time is the cold run's pipeline time plus its own compositing time.
                        pipeline.invalidate();
                        FrameStats cold;
                        bool haveCold = false;
                        compositor.setBoundary(occupancy ? surface : nullptr);
                        for (const std::string& classification : classifications) {
                            for (bool corrected : {true, false}) {
                                CompositorSettings c = cs;
                                c.classification = classification == "vertex" ? Classification::PerVertex
                                                                              : Classification::PerFragment;
                                compositor.setSettings(c);
                                UncorrectedThickness uncorrected(compositor, tf.unitDistance);
                                SlabConsumer& consumer =
                                    corrected ? static_cast<SlabConsumer&>(compositor) : uncorrected;
                                const auto r0 = std::chrono::steady_clock::now();
                                const FrameStats st = pipeline.render(camera, consumer);
                                const double wall = secondsSince(r0);
                                if (!haveCold) {
                                    cold = st;
                                    haveCold = true;
                                }
                                Run run;
                                run.view = viewName;
                                run.level = li;
                                run.points = n;
                                run.slicing = slicing.targetSlabCount ? "target" : "max-points";
                                run.targetSlabs = slicing.targetSlabCount.value_or(0);
                                run.maxPointsPerSlab = effectiveMaxPointsPerSlab(slicing, n);
                                run.slabs = st.slabs;
                                run.boundary = boundary;
                                run.classification = classification;
                                run.corrected = corrected;
                                run.occupancy = occupancy;
                                run.transform = cold.transformSeconds;
                                run.slice = cold.sliceSeconds;
                                run.mesh = cold.meshSeconds;
                                run.cull = cold.cullSeconds;
                                run.pipeline = cold.totalSeconds - cold.consumeSeconds;
                                run.compositing = std::max(0.0, wall - (st.totalSeconds - st.consumeSeconds));
                                run.frame = run.pipeline + run.compositing;
                                run.triangles = st.triangles;
                                const ImageRgba& image = compositor.image();
                                const ImageDifference d = compareImages(image, reference);
                                run.rmse = d.rmse;
                                run.maxError = d.maxError;
                                run.psnrDb = psnr(d.rmse);
                                run.ssim = ssimLuminance(image, reference);
                                run.referenceSeconds = refStats.seconds;
                                runs.push_back(run);
                            }
                        }
                    }
                }
            }
            out << "  level " << li << " (" << withThousands(n) << " points): " << runs.size()
                << " runs so far\n";
        }
    }

    // PREFIX.csv
    std::ostringstream csv;
    csv << kAccuracyCsvHeader << "\n";
    for (const Run& r : runs) {
        csv << csvField(data) << "," << csvField(full->fields[field].name) << "," << r.view << "," << r.level << ","
            << r.points << "," << r.slicing << "," << r.targetSlabs << "," << r.maxPointsPerSlab << "," << r.slabs
            << "," << r.boundary << "," << r.classification << ",cpu," << (r.corrected ? "on" : "off") << ","
            << (r.occupancy ? "on" : "off") << ","
            << num(1e3 * r.transform) << "," << num(1e3 * r.slice) << "," << num(1e3 * r.mesh) << ","
            << num(1e3 * r.cull) << "," << num(1e3 * r.pipeline) << "," << num(1e3 * r.compositing) << ","
            << num(1e3 * r.frame) << "," << r.triangles << "," << num(r.rmse) << "," << num(r.maxError) << ","
            << num(r.psnrDb) << "," << num(r.ssim) << "," << num(1e3 * r.referenceSeconds) << "\n";
    }
    writeAtomically(csvPath, csv.str());

    // Every configuration (level, slicing, boundary, classification, correction) averaged over the views:
    // the runs of each view come in the same order.
    const std::size_t perView = runs.size() / std::size_t(viewCount);
    std::vector<Run> configs(runs.begin(), runs.begin() + std::ptrdiff_t(perView));
    for (std::size_t c = 0; c < perView; ++c) {
        Run& m = configs[c];
        m.view = viewCount == 1 ? runs[c].view : "mean";
        m.frame = m.rmse = m.psnrDb = m.ssim = m.maxError = 0.0;
        for (int v = 0; v < viewCount; ++v) {
            const Run& r = runs[std::size_t(v) * perView + c];
            m.frame += r.frame / viewCount;
            m.rmse += r.rmse / viewCount;
            m.ssim += r.ssim / viewCount;
            m.maxError = std::max(m.maxError, r.maxError);
        }
        m.psnrDb = psnr(m.rmse);
    }
    auto slicingText = [](const Run& r) {
        return r.targetSlabs ? std::to_string(r.targetSlabs) + " slabs"
                             : std::to_string(r.maxPointsPerSlab) + " pts/slab";
    };

    // PREFIX.svg: one series per boundary mode for the corrected runs, one for all uncorrected runs.
    std::vector<AccuracyPoint> points;
    for (const Run& r : configs) {
        AccuracyPoint a;
        a.seconds = r.frame;
        a.error = r.rmse;
        a.series = !r.corrected ? "uncorrected (any mode)" : r.occupancy ? r.boundary : r.boundary + ", no occupancy";
        a.label = "level " + std::to_string(r.level) + " (" + std::to_string(r.points) + " points) " + slicingText(r) +
                  " " + r.boundary + " " + r.classification + (r.corrected ? "" : " uncorrected") +
                  (r.occupancy ? "" : " no occupancy");
        points.push_back(a);
    }
    PlotOptions po;
    po.title = "Error against time: " + std::filesystem::path(data).filename().string() + " (" +
               std::to_string(width) + "x" + std::to_string(height) + ", mean of " + std::to_string(viewCount) +
               " view" + (viewCount == 1 ? "" : "s") + ")";
    po.yLabel = "RMSE against the exact reference (premultiplied RGBA)";
    writeAtomically(svgPath, paretoPlotSvg(points, po));

    // The Pareto front.
    out << "\nPareto front (lowest mean RMSE over the views for the time):\n"
        << "  level  points     slicing        boundary     class     corr  occ.  frame ms   RMSE      PSNR  SSIM\n";
    for (std::size_t i : paretoFront(points)) {
        const Run& r = configs[i];
        std::ostringstream line;
        line << "  " << std::left << std::setw(7) << r.level << std::setw(11) << r.points << std::setw(15)
             << slicingText(r) << std::setw(13) << r.boundary << std::setw(10) << r.classification << std::setw(6)
             << (r.corrected ? "on" : "off") << std::setw(6) << (r.occupancy ? "on" : "off") << std::setw(11) << std::fixed << std::setprecision(2) << 1e3 * r.frame
             << std::setw(10) << std::setprecision(5) << r.rmse << std::setw(6) << std::setprecision(1) << r.psnrDb
             << std::setprecision(3) << r.ssim << "\n";
        out << line.str();
    }

    // Mean error at level 0 per boundary mode and slicing, with and without thickness correction.
    struct Sum {
        double on = 0, off = 0, frame = 0;
        int count = 0;
    };
    using Key = std::tuple<std::string, std::string, bool>; // boundary, slicing, occupancy
    std::map<Key, Sum> sums;
    std::vector<Key> keys; // in the order of the grid
    for (std::size_t i = 0; i + 1 < runs.size(); i += 2) {
        const Run& on = runs[i];
        const Run& off = runs[i + 1];
        if (on.level != 0 || on.classification != classifications.front()) continue;
        const std::string slicing = on.targetSlabs ? std::to_string(on.targetSlabs) + " slabs"
                                                   : std::to_string(on.maxPointsPerSlab) + " pts/slab";
        const Key key{on.boundary, slicing, on.occupancy};
        if (!sums.count(key)) keys.push_back(key);
        Sum& s = sums[key];
        s.on += on.rmse;
        s.off += off.rmse;
        s.frame += on.frame;
        ++s.count;
    }
    out << "\nLevel 0, " << classifications.front() << " classification, mean over " << viewCount << " view"
        << (viewCount == 1 ? "" : "s") << ":\n  boundary     slicing          occupancy  frame ms   RMSE corrected   RMSE uncorrected\n";
    for (const auto& key : keys) {
        const Sum& s = sums[key];
        std::ostringstream line;
        line << "  " << std::left << std::setw(13) << std::get<0>(key) << std::setw(17) << std::get<1>(key)
             << std::setw(11) << (std::get<2>(key) ? "on" : "off") << std::fixed
             << std::setw(11) << std::setprecision(2) << 1e3 * s.frame / s.count << std::setw(17)
             << std::setprecision(5) << s.on / s.count << s.off / s.count << "\n";
        out << line.str();
    }
    out << "Wrote " << csvPath.string() << " (" << runs.size() << " runs) and " << svgPath.string() << "\n";
    return kExitOk;
}

} // namespace slabcast::cli
