// SPDX-License-Identifier: BSD-3-Clause
#include "model/preset_export.h"

#include "data/error.h"
#include "hierarchy/hierarchy_file.h"
#include "io/atomic_file.h"
#include "model/transfer_function_io.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QXmlStreamReader>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <sstream>

namespace slabcast {
namespace {

std::string num(double v) {
    std::ostringstream s;
    s.precision(17);
    s << v;
    return s.str();
}

std::string property(const std::string& name, const std::vector<double>& values) {
    std::string s = "    <Property name=\"" + name + "\" id=\"0." + name + "\" number_of_elements=\"" +
                    std::to_string(values.size()) + "\">\n";
    for (std::size_t i = 0; i < values.size(); ++i)
        s += "      <Element index=\"" + std::to_string(i) + "\" value=\"" + num(values[i]) + "\"/>\n";
    return s + "    </Property>\n";
}

// Python string literal of a path.
std::string py(const std::filesystem::path& p) {
    std::string out = "r'";
    for (char c : p.string()) {
        if (c == '\'') out += "\\'";
        else out += c;
    }
    return out + "'";
}


// A point list as Slabcast's reader takes it (core/io/point_list_reader.cpp), for ParaView's CSV Reader and
// Table To Points; Python, run by the script.
constexpr const char* kPointList = R"PY(
def slabcast_point_list(path):
    """ParaView's points of a point list, read as Slabcast reads it: the separator is the most frequent of
    comma, semicolon and tab in the header, else runs of spaces; the coordinates are the columns x, y, z or
    Points:0..2 (any case, a unit in brackets allowed: "x [m]"). Comment (# %) and blank lines, and the
    decimal commas Slabcast accepts with semicolons, are not for ParaView's reader: they go to a cleaned copy."""
    import atexit, csv, os, tempfile
    with open(path, newline='', encoding='utf-8-sig') as f:
        lines = f.read().splitlines()
    rows = [l for l in lines if l.strip() and not l.lstrip().startswith(('#', '%'))]
    header = rows[0]
    counts = {c: header.count(c) for c in ',;\t'}
    sep = max(counts, key=counts.get) if max(counts.values()) > 0 else None
    names = next(csv.reader([header], delimiter=sep)) if sep else header.split()
    def axis(name):
        n = name.strip().lower()
        unit = min([i for i in (n.find('['), n.find('(')) if i > 0], default=-1)
        n = n[:unit].strip() if unit > 0 else n
        for i, aliases in enumerate((('x', 'points:0', 'points_0', 'coordinates:0'),
                                     ('y', 'points:1', 'points_1', 'coordinates:1'),
                                     ('z', 'points:2', 'points_2', 'coordinates:2'))):
            if n in aliases:
                return i
        return -1
    xyz = [next(n for n in names if axis(n) == i) for i in range(3)]
    if len(rows) != len(lines) or sep in (';', None):
        cleaned = []
        for l in rows:
            fields = next(csv.reader([l], delimiter=sep)) if sep else l.split()
            if sep == ';':
                fields = [v.replace(',', '.') if '.' not in v else v for v in fields]
            cleaned.append(','.join('"%s"' % v.replace('"', '""') if ',' in v else v for v in fields))
        handle, copy = tempfile.mkstemp(suffix='.csv', prefix='slabcast_')
        with os.fdopen(handle, 'w') as f:
            f.write('\n'.join(cleaned) + '\n')
        atexit.register(os.remove, copy)
        print('slabcast: %s read through the cleaned copy %s' % (path, copy))
        path, sep = copy, ','
    table = pv.CSVReader(FileName=[path])
    table.FieldDelimiterCharacters = sep
    return pv.TableToPoints(Input=table, XColumn=xyz[0], YColumn=xyz[1], ZColumn=xyz[2])
)PY";

// Slabcast's field names for vector arrays (Volume::addArray) in ParaView's terms; Python, run by the script.
constexpr const char* kFieldArray = R"PY(
def slabcast_field(data, name):
    """(data, array) that colours by Slabcast's field `name`. Slabcast splits a vector array NAME into
    NAME_Magnitude and NAME_X, NAME_Y, NAME_Z (NAME_0, NAME_1, ... for other component counts); a point
    list's columns NAME:0, NAME:1, ... are one such array in Slabcast and separate columns in ParaView.
    A Calculator makes the field under Slabcast's name: ColorBy with a component gives the same picture
    with Projected tetra, but ParaView 5.11's Bunyk ray cast ignores the component (58/255 RMSE off on
    bluntfin's Momentum_X, measured)."""
    arrays = data.PointData
    if name in arrays.keys():
        return data, name
    base, _, suffix = name.rpartition('_')
    index = {'X': 0, 'Y': 1, 'Z': 2}.get(suffix, int(suffix) if suffix.isdigit() else None)
    columns = []
    if base in arrays.keys() and arrays[base].GetNumberOfComponents() > 1:
        columns = ['"%s"[%d]' % (base, c) for c in range(arrays[base].GetNumberOfComponents())]
    while not columns and '%s:%d' % (base, len(columns)) in arrays.keys():
        columns.append('"%s:%d"' % (base, len(columns)))
    if len(columns) >= 2 and suffix == 'Magnitude':
        function = 'sqrt(%s)' % ' + '.join('%s^2' % c for c in columns)
    elif len(columns) >= 2 and index is not None and index < len(columns):
        function = columns[index]
    else:
        raise SystemExit('slabcast: ParaView has no array for the field %r (arrays: %s)' % (name, ', '.join(arrays.keys())))
    return pv.Calculator(Input=data, ResultArrayName=name, Function=function), name
)PY";

std::string lowerName(const std::filesystem::path& p) {
    std::string s = p.filename().string();
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

// The PLOT3D reader's rule for the solution beside a grid (its solutionCandidates): "xyz" in the name
// becomes "q" (the same case), and .x/.g/.grd/.xyz becomes .q; the first that exists.
std::filesystem::path plot3dSolutionBeside(const std::filesystem::path& grid) {
    std::vector<std::filesystem::path> candidates;
    const std::string name = grid.filename().string(), lower = lowerName(grid);
    if (const auto at = lower.rfind("xyz"); at != std::string::npos)
        candidates.push_back(grid.parent_path() /
                             (name.substr(0, at) + (std::isupper((unsigned char)name[at]) ? "Q" : "q") + name.substr(at + 3)));
    const std::string ext = lowerName(grid.extension());
    if (ext == ".x" || ext == ".g" || ext == ".grd" || ext == ".xyz")
        candidates.push_back(std::filesystem::path(grid).replace_extension(".q"));
    for (const auto& c : candidates) {
        std::error_code ec;
        if (std::filesystem::is_regular_file(c, ec)) return c;
    }
    return {};
}

// The generated script's choice of mapper at run time, once the mesh is known (see paraViewMapperChoice).
// Python; the mesh is examined by ParaView's Programmable Filter with numpy, which comes with ParaView.
constexpr const char* kChooseMapper = R"PY(
def examine_mesh(data, sliver_limit):
    """(the mesh's longest edge over the median longest edge of its cells, or None for cells other than
    tetrahedra or without numpy; the data with the hull slivers marked; how many). VTK's Projected tetra, in
    perspective, takes each tetrahedron's thickness from a 2048-entry table of squared lengths up to the
    longest edge of the whole mesh, rounded down: a tetrahedron thinner than 1/45 of that edge gets thickness
    0. The hull slivers of a Delaunay mesh (what Delaunay 3D makes of a point cloud) have edges about 30 times
    the median, and then most tetrahedra get 0 (41/255 RMSE from exact on a 1M-tet Delaunay scene). When the
    longest edge is over `sliver_limit` times the median, the slivers are the long flat tetrahedra (longest
    edge over 5 times the median, volume under 1% of a regular tetrahedron of that edge): thin, they hold
    little of the picture (1.9/255 without them)."""
    try:
        import numpy  # noqa: F401
    except ImportError:
        return None, data, 0
    f = pv.ProgrammableFilter(Input=data)
    f.Script = r"""
import numpy as np
inp = inputs[0]
output.ShallowCopy(inp.VTKObject)
n = inp.GetNumberOfCells()
keep = np.ones(n, dtype=np.uint8)
ratio = -1.0
if n > 0 and np.all(np.asarray(inp.CellTypes) == 10):
    conn = np.asarray(inp.Cells).reshape(-1, 5)[:, 1:]
    p = np.asarray(inp.Points, dtype=np.float64)
    a, b, c, d = (p[conn[:, i]] for i in range(4))
    longest = np.max([np.linalg.norm(u - v, axis=1) for u, v in ((a, b), (b, c), (c, a), (a, d), (b, d), (c, d))], axis=0)
    median = np.median(longest)
    ratio = longest.max() / median
    if ratio > SLIVER_LIMIT:
        volume = np.abs(np.einsum('ij,ij->i', b - a, np.cross(c - a, d - a))) / 6
        keep[(longest > 5 * median) & (volume < 0.01 * longest ** 3 / (6 * 2 ** 0.5))] = 0
output.CellData.append(keep, 'slabcast_keep')
output.FieldData.append(np.array([ratio]), 'slabcast_edge_ratio')
output.FieldData.append(np.array([float(n - keep.sum())]), 'slabcast_slivers')
""".replace('SLIVER_LIMIT', repr(float(sliver_limit)))
    f.UpdatePipeline()
    ratio = f.FieldData['slabcast_edge_ratio'].GetRange()[0]
    return (ratio if ratio > 0 else None), f, int(f.FieldData['slabcast_slivers'].GetRange()[0])


# Bunyk ray cast has no thickness table: where it is exact for the transfer function (bunyk_exact), it is
# chosen when Projected tetra's table is coarse (longest edge over 5 times the median: measured bluntfin, 9x,
# Projected tetra 1.70/255 against Bunyk's 0.64; post.vtk, 3.6x, 0.75 against 1.94) or the cells are not
# all tetrahedra (fire_ug.vtu, hexahedra: 1.70 against 1.24). Otherwise Projected tetra, without the hull
# slivers in perspective: those of Delaunay 3D's mesh (artifacts of triangulating the convex hull) once the
# longest edge is over 5 times the median (a 40K-point cloud, 8x: 2.86 -> 2.46), a file's flat cells only when
# its longest edge is over 10 times the median (dropping bluntfin's, 9x, cost 1.70 -> 1.90). (An orthographic
# camera has no table, but it is another view: 10.6/255 off this one on the Delaunay scene.)
ratio, marked, slivers = examine_mesh(data, 5 if delaunay else 10)
if bunyk_exact and (ratio is None or ratio > 5):
    mapper = 'Bunyk ray cast'
else:
    mapper = 'Projected tetra'
    if perspective and slivers > 0:
        data = pv.Threshold(Input=marked, Scalars=['CELLS', 'slabcast_keep'], LowerThreshold=0.5, UpperThreshold=1.5)
print('slabcast: %s (%s%s)' % (
    mapper, 'not only tetrahedra' if ratio is None else 'longest edge %.1f x the median' % ratio,
    ', %d hull slivers dropped' % slivers if mapper == 'Projected tetra' and perspective and slivers else ''))
)PY";

// Every opacity point after the first at a range end or a colour point: what ParaView 5.11's Bunyk ray cast
// honours (../shared/FORMATS.md section 1: it behaves as if the others were dropped).
bool bunykHonoursOpacity(const TransferFunction& tf) {
    for (std::size_t i = 1; i < tf.opacities.size(); ++i) {
        const double t = tf.opacities[i].t;
        bool knot = t <= 0.0 || t >= 1.0;
        for (const ColorPoint& c : tf.colors)
            knot = knot || c.t == t;
        if (!knot) return false;
    }
    return true;
}

} // namespace

ParaViewMapperChoice paraViewMapperChoice(const Session& s) {
    s.validate();
    const TransferFunction& tf = s.transferFunction;
    ParaViewMapperChoice c;
    c.perspective = s.camera.projection == Projection::Perspective;
    c.bunykExact = tf.scale == ScalarScale::Linear && bunykHonoursOpacity(tf);
    c.reason = c.bunykExact
                   ? "# Bunyk ray cast is exact for this transfer function (linear scale, every opacity point after the first\n"
                     "# at a range end or a colour point); it is slower than Projected tetra (one thread).\n"
                   : std::string("# Bunyk ray cast and Z sweep would be wrong for this transfer function (") +
                         (tf.scale == ScalarScale::Log
                              ? "a log scale, which they\n# ignore in ParaView 5.11: 36/255 RMSE off"
                              : "opacity points between the\n# colour points, which they drop in ParaView 5.11") +
                         "): Projected tetra, which honours every opacity point and the log scale.\n";
    return c;
}

ParaViewSource paraViewSource(const std::filesystem::path& dataFile) {
    ParaViewSource src;
    const std::string file = dataFile.string();
    if (file.rfind("demo:", 0) == 0) {
        src.problem = "a demo scene, which Slabcast generates: write it to a file with slabcast-cli generate "
                      "(the same scene options), render that file and export its session";
        return src;
    }
    std::error_code ec;
    if (std::filesystem::is_regular_file(dataFile, ec)) {
        try {
            if (looksLikeHierarchy(dataFile)) {
                src.problem = "a Slabcast hierarchy (.slabh), which ParaView cannot read: export the session of "
                              "the file it was built from";
                return src;
            }
            src.format = sniffFormat(FileBuffer::read(dataFile));
        } catch (const Error&) {
            src.format.reset(); // unreadable now: decided by the name below, as the script will find it
        }
    }
    // Not there (yet) or unrecognised: the name says what it is meant to be (as readVolume's fallback).
    if (!src.format) {
        const std::string name = lowerName(dataFile), ext = lowerName(dataFile.extension());
        if (ext == ".vtk") src.format = FileFormat::LegacyVtk;
        else if (ext.rfind(".vt", 0) == 0 || ext.rfind(".pvt", 0) == 0) src.format = FileFormat::VtkXml;
        else if (name.find("xyz") != std::string::npos || ext == ".x" || ext == ".g" || ext == ".grd") src.format = FileFormat::Plot3d;
        else if (ext == ".csv" || ext == ".txt" || ext == ".xyz" || ext == ".dat") src.format = FileFormat::PointList;
        else if (ext == ".msh") src.format = FileFormat::Gmsh;
        else if (ext == ".hierarchy") src.format = FileFormat::Enzo;
        else src.problem = "not a format Slabcast recognises";
    }
    if (src.format == FileFormat::Plot3d) src.solution = plot3dSolutionBeside(dataFile);
    return src;
}

std::string paraViewCameraXml(const Camera& c) {
    c.validate();
    std::string xml = "<?xml version=\"1.0\"?>\n<PVCameraConfiguration description=\"ParaView camera configuration\" "
                      "version=\"1.0\">\n  <Proxy group=\"views\" type=\"RenderView\" id=\"0\" servers=\"21\">\n";
    xml += property("CameraPosition", {c.eye.x, c.eye.y, c.eye.z});
    xml += property("CameraFocalPoint", {c.centre.x, c.centre.y, c.centre.z});
    xml += property("CameraViewUp", {c.up.x, c.up.y, c.up.z});
    xml += property("CenterOfRotation", {c.centre.x, c.centre.y, c.centre.z});
    xml += property("RotationFactor", {1.0});
    xml += property("CameraViewAngle", {c.viewAngle});
    xml += property("CameraParallelScale", {c.parallelScale});
    xml += property("CameraParallelProjection", {c.projection == Projection::Orthographic ? 1.0 : 0.0});
    return xml + "  </Proxy>\n</PVCameraConfiguration>\n";
}

Camera parseParaViewCamera(std::string_view xml, const std::string& source) {
    QXmlStreamReader reader(QByteArray(xml.data(), qsizetype(xml.size())));
    std::map<std::string, std::vector<double>> properties;
    std::string current;
    while (!reader.atEnd()) {
        reader.readNext();
        if (!reader.isStartElement()) continue;
        if (reader.name() == QLatin1String("Property")) {
            current = reader.attributes().value("name").toString().toStdString();
        } else if (reader.name() == QLatin1String("Element") && !current.empty()) {
            bool ok = false;
            const double v = reader.attributes().value("value").toDouble(&ok);
            if (!ok) throw IoError(source, "line " + std::to_string(reader.lineNumber()) + ": " + current +
                                               ": expected a number in the Element's value");
            properties[current].push_back(v);
        }
    }
    if (reader.hasError())
        throw IoError(source, "line " + std::to_string(reader.lineNumber()) + ": not a camera file: " +
                                  reader.errorString().toStdString());
    const auto get = [&](const char* name, std::size_t n) {
        const auto it = properties.find(name);
        if (it == properties.end() || it->second.size() != n)
            throw IoError(source, std::string("expected the property ") + name + " with " + std::to_string(n) +
                                      (n == 1 ? " value" : " values"));
        return it->second;
    };
    Camera c;
    const auto p = get("CameraPosition", 3), f = get("CameraFocalPoint", 3), u = get("CameraViewUp", 3);
    c.eye = {p[0], p[1], p[2]};
    c.centre = {f[0], f[1], f[2]};
    c.up = {u[0], u[1], u[2]};
    c.viewAngle = get("CameraViewAngle", 1)[0];
    if (properties.count("CameraParallelScale")) c.parallelScale = get("CameraParallelScale", 1)[0];
    if (properties.count("CameraParallelProjection"))
        c.projection = get("CameraParallelProjection", 1)[0] != 0.0 ? Projection::Orthographic : Projection::Perspective;
    try {
        c.validate();
    } catch (const RangeError& e) {
        throw IoError(source, e.what());
    }
    return c;
}

namespace {

// The script's step 2: the data opened as Slabcast reads it, the field's array, and a point cloud's cells.
std::string openDataPython(const Session& s, const ParaViewSource& src) {
    std::ostringstream o;
    o << "data_file = " << py(s.dataFile) << "\n"
      << "field = '" << s.field << "'\n";
    if (!src.format) {
        o << "# 2. The data: " << src.problem << ".\n"
          << "raise SystemExit('slabcast: ParaView cannot open ' + data_file + ': " << src.problem << "')\n";
        return o.str();
    }
    o << "# 2. The data, opened as Slabcast reads it (the format from the file's content: "
      << formatName(*src.format) << ").\n";
    switch (*src.format) {
    case FileFormat::LegacyVtk: o << "data = pv.LegacyVTKReader(FileNames=[data_file])\n"; break;
    case FileFormat::Plot3d:
        o << "# PLOT3D: the grid and the solution Slabcast reads beside it (without QFileName ParaView has no\n"
             "# Density, Momentum, StagnationEnergy). AutoDetectFormat finds the byte order, precision, record\n"
             "# markers and IBLANK from the sizes, as Slabcast's reader does (bluntfin: big-endian, float, none of\n"
             "# either); Functions adds the arrays Slabcast derives (VTK's formulas, gamma 1.4, R 1); MergeBlocks\n"
             "# makes one grid of every block, as Slabcast reads them.\n";
        if (src.solution.empty())
            o << "# No solution file was found beside the grid: the grid alone, as Slabcast reads it.\n"
                 "data = pv.PLOT3DReader(FileName=data_file)\n";
        else
            o << "data = pv.PLOT3DReader(FileName=data_file, QFileName=[" << py(src.solution) << "])\n";
        o << "data.AutoDetectFormat = 1\n"
             "data.Functions = ['Scalar - Pressure', 'Scalar - Temperature', 'Scalar - Velocity magnitude', "
             "'Vector - Velocity']\n"
             "data = pv.MergeBlocks(Input=data)\n";
        break;
    case FileFormat::PointList:
        o << "# A point list: ParaView's CSV Reader makes a table of it, Table To Points the points.\n"
          << kPointList << "\ndata = slabcast_point_list(data_file)\n";
        break;
    case FileFormat::Enzo:
        o << "# ParaView reads Enzo as AMR boxes; Slabcast takes the leaf cells as points: the pictures differ.\n"
             "data = pv.OpenDataFile(data_file)\n";
        break;
    case FileFormat::Gmsh:
        o << "# Gmsh needs ParaView's Gmsh reader plugin (Tools > Manage Plugins), else no reader is found.\n"
             "data = pv.OpenDataFile(data_file)\n";
        break;
    case FileFormat::VtkXml: o << "data = pv.OpenDataFile(data_file)\n"; break;
    }
    o << kFieldArray
      << "\n# (ParaView's Programmable Filter, run below, leaves numpy's names in this script's globals: no 'array'.)\n"
         "data.UpdatePipeline()\n"
         "data, field_array = slabcast_field(data, field)\n"
         "data.UpdatePipeline()  # before this, a new filter's data information counts no cells\n"
         "# Volume rendering needs cells: a point cloud (a point list's points have none) gets Delaunay 3D,\n"
         "# as Slabcast's reference.\n"
         "info = data.GetDataInformation()\n"
         "delaunay = info.GetNumberOfCells() == 0 or info.GetDataSetTypeAsString() == 'vtkPolyData'\n"
         "if delaunay:\n"
         "    data = pv.Delaunay3D(Input=data)\n";
    return o.str();
}

// The script's clip box (empty without one).
std::string clipPython(const std::optional<Bounds>& box) {
    if (!box) return {};
    const glm::dvec3 size = box->max - box->min;
    std::ostringstream o;
    o << "\n# The clip box. Slabcast drops the points outside it and trims every slab to it, so its picture is\n"
         "# the data cut exactly at the box's faces: ParaView's Clip by a box with Exact on cuts the cells there.\n"
         "# Measured against Slabcast's PNG of a clipped post.vtk (256x256, /255 RMSE): exact clip 1.81; the\n"
         "# inexact clip (planes through the cells) 3.85; crinkle clip and Extract Cells By Region, which keep\n"
         "# whole cells across the faces, 17.8.\n"
         "data = pv.Clip(Input=data, ClipType='Box')\n"
         "data.ClipType.UseReferenceBounds = 0\n"
         "data.ClipType.Position = [" << num(box->min.x) << ", " << num(box->min.y) << ", " << num(box->min.z) << "]\n"
         "data.ClipType.Length = [" << num(size.x) << ", " << num(size.y) << ", " << num(size.z) << "]\n"
         "data.ClipType.Rotation = [0, 0, 0]\n"
         "data.Exact = 1\n"
         "data.Invert = 1  # keep the inside\n"
         "data.Crinkleclip = 0\n"
         "# The cut leaves wedges and pyramids at the faces, where Bunyk ray cast draws stripes (10.3 off the\n"
         "# same PNG): as tetrahedra, the mapper is chosen below as without a clip box.\n"
         "data = pv.Tetrahedralize(Input=data)\n";
    return o.str();
}

} // namespace

std::string paraViewScript(const Session& s, const std::string& presetName, const std::filesystem::path& presetFile,
                           const std::filesystem::path& cameraFile, const std::filesystem::path& pngFile) {
    s.validate();
    const ParaViewMapperChoice choice = paraViewMapperChoice(s);
    std::ostringstream o;
    o << "# Reproduces a Slabcast view in ParaView 5.11 (generated by Slabcast; see its README).\n"
         "# Run: xvfb-run -a -s \"-screen 0 1280x1024x24\" pvpython --dr --force-offscreen-rendering THIS.py\n"
         "# Each step below was found necessary; the order matters.\n"
         "import paraview.simple as pv\n"
         "from paraview import servermanager\n"
         "pv._DisableFirstRenderCameraReset()  # 1. otherwise the first Render() resets the camera\n\n"
      << openDataPython(s, paraViewSource(s.dataFile)) << clipPython(s.clipBox)
      << "\n# The mapper: ParaView's most faithful picture of this view, measured against Slabcast's exact reference\n"
         "# (Slabcast's tests/bench/README.md).\n"
      << choice.reason << "bunyk_exact = " << (choice.bunykExact ? "True" : "False") << "\n"
      << "perspective = " << (choice.perspective ? "True" : "False") << "\n"
      << kChooseMapper << "\n"
      << "view = pv.GetActiveViewOrCreate('RenderView')\n"
         "view.ViewSize = [" << s.width << ", " << s.height << "]\n"
         "display = pv.Show(data, view)\n"
         "pv.ColorBy(display, ('POINTS', field_array))\n"
         "display.SetRepresentationType('Volume')\n"
         "display.SelectMapper = mapper  # chosen above\n\n"
         "# 3. The transfer function: colour and opacity need separate ApplyPreset calls; False keeps data values.\n"
         "pv.ImportPresets(" << py(presetFile) << ")\n"
         "lut = pv.GetColorTransferFunction(field_array)\n"
         "pwf = pv.GetOpacityTransferFunction(field_array)\n"
         "lut.AutomaticRescaleRangeMode = 'Never'\n"
         "lut.ApplyPreset('" << presetName << "', False)\n"
         "pwf.ApplyPreset('" << presetName << "', False)\n"
      << "# ApplyPreset in 5.11 does not carry the preset's log-scale flag: set it on both functions.\n"
      << (s.transferFunction.scale == ScalarScale::Log ? "lut.UseLogScale = 1\npwf.UseLogScale = 1\n"
                                                       : "lut.UseLogScale = 0\npwf.UseLogScale = 0\n")
      << "\n# 4. Opacity per unit distance, and the background (the palette would override it).\n"
         "display.ScalarOpacityUnitDistance = " << num(s.transferFunction.unitDistance) << "\n"
         "view.UseColorPaletteForBackground = 0\n"
         "view.Background = [" << num(s.background.x) << ", " << num(s.background.y) << ", " << num(s.background.z)
      << "]\n"
         "view.OrientationAxesVisibility = 0\n\n"
         "# 5. The camera.\n"
         "reader = servermanager.vtkSMCameraConfigurationReader()\n"
         "reader.SetRenderViewProxy(view.SMProxy)\n"
         "reader.ReadConfiguration(" << py(cameraFile) << ")\n\n"
         "# 6. The picture, at the session's size.\n"
         "pv.Render(view)\n"
         "pv.SaveScreenshot(" << py(pngFile) << ", view, ImageResolution=[" << s.width << ", " << s.height << "])\n";
    return o.str();
}

std::string visitColorTable(const TransferFunction& tf, const std::string& name) {
    tf.validate();
    std::ostringstream o;
    o << "<?xml version=\"1.0\"?>\n<Object name=\"ColorTable\">\n    <Field name=\"Version\" type=\"string\">3.3.3</Field>\n"
         "    <!-- " << name << ", exported by Slabcast -->\n"
         "    <Object name=\"ColorControlPointList\">\n";
    for (const ColorPoint& c : tf.colors) {
        o << "        <Object name=\"ColorControlPoint\">\n            <Field name=\"colors\" type=\"unsignedCharArray\" "
             "length=\"4\">"
          << std::lround(255 * c.rgb.x) << " " << std::lround(255 * c.rgb.y) << " " << std::lround(255 * c.rgb.z)
          << " 255 </Field>\n            <Field name=\"position\" type=\"float\">" << num(c.t)
          << "</Field>\n        </Object>\n";
    }
    o << "        <Field name=\"smoothing\" type=\"int\">1</Field>\n"
         "        <Field name=\"equalSpacingFlag\" type=\"bool\">false</Field>\n"
         "        <Field name=\"discreteFlag\" type=\"bool\">false</Field>\n"
         "    </Object>\n</Object>\n";
    return o.str();
}

std::string visitScript(const Session& s, const std::string& colorTableName) {
    s.validate();
    const TransferFunction& tf = s.transferFunction;
    const Camera& c = s.camera;
    const glm::dvec3 normal = glm::normalize(c.eye - c.centre); // VisIt stores the direction to the eye
    std::ostringstream o;
    o << "# Reproduces a Slabcast view in VisIt (generated by Slabcast). Run: visit -cli -nowin -s THIS.py\n"
         "# VisIt's volume plot scales opacity by its own sample count: compare the pictures, not the numbers.\n"
         "OpenDatabase(" << py(s.dataFile) << ")\n"
         "AddPlot('Volume', '" << s.field << "')\n";
    if (s.clipBox) {
        const Bounds& b = *s.clipBox;
        // VisIt's Box operator keeps whole cells (Some: those with a point inside): close to Slabcast's cut
        // at the box faces where the cells are small.
        o << "# Slabcast's clip box: VisIt's Box operator, keeping the cells with any part inside (Slabcast cuts\n"
             "# them exactly at the faces).\n"
             "AddOperator('Box')\n"
             "box = BoxAttributes()\n"
             "box.amount = box.Some\n"
             "box.minx, box.maxx = " << num(b.min.x) << ", " << num(b.max.x) << "\n"
             "box.miny, box.maxy = " << num(b.min.y) << ", " << num(b.max.y) << "\n"
             "box.minz, box.maxz = " << num(b.min.z) << ", " << num(b.max.z) << "\n"
             "box.inverse = 0\n"
             "SetOperatorOptions(box)\n";
    }
    o << "v = VolumeAttributes()\n"
         "v.colorControlPoints.ClearControlPoints()\n";
    for (const ColorPoint& p : tf.colors)
        o << "cp = ColorControlPoint(); cp.colors = (" << std::lround(255 * p.rgb.x) << ", " << std::lround(255 * p.rgb.y)
          << ", " << std::lround(255 * p.rgb.z) << ", 255); cp.position = " << num(p.t)
          << "; v.colorControlPoints.AddControlPoints(cp)\n";
    o << "v.opacityMode = v.FreeformMode\nv.freeformOpacity = (";
    for (int i = 0; i < 256; ++i)
        o << (i ? ", " : "") << std::lround(255.0 * tf.opacityAt(i / 255.0));
    o << ")\nv.useColorVarMin = 1\nv.colorVarMin = " << num(tf.rangeMin) << "\nv.useColorVarMax = 1\nv.colorVarMax = "
      << num(tf.rangeMax) << "\nv.scaling = " << (tf.scale == ScalarScale::Log ? "v.Log" : "v.Linear")
      << "\nSetPlotOptions(v)\n"
         "# The colour table is also in " << colorTableName << ".ct (copy it to ~/.visit/ to use it elsewhere).\n"
         "view = View3DAttributes()\n"
         "view.viewNormal = (" << num(normal.x) << ", " << num(normal.y) << ", " << num(normal.z) << ")\n"
         "view.focus = (" << num(c.centre.x) << ", " << num(c.centre.y) << ", " << num(c.centre.z) << ")\n"
         "view.viewUp = (" << num(c.up.x) << ", " << num(c.up.y) << ", " << num(c.up.z) << ")\n"
         "view.viewAngle = " << num(c.viewAngle) << "\n"
         "view.parallelScale = " << num(c.projection == Projection::Orthographic
                                            ? c.parallelScale
                                            : c.distance() * std::tan(c.viewAngle * 3.14159265358979323846 / 360.0))
      << "\nview.perspective = " << (c.projection == Projection::Perspective ? 1 : 0) << "\n"
         "SetView3D(view)\nDrawPlots()\n"
         "s = SaveWindowAttributes(); s.fileName = 'slabcast_visit'; s.format = s.PNG; s.width = " << s.width
      << "; s.height = " << s.height << "; s.resConstraint = s.NoConstraint\nSetSaveWindowAttributes(s)\nSaveWindow()\n";
    return o.str();
}

std::string osprayJson(const Session& s) {
    s.validate();
    const TransferFunction& tf = s.transferFunction;
    QJsonArray colours, opacities;
    constexpr int n = 256;
    // OSPRay's arrays are evenly spaced over the value range in data units: resample there.
    for (int i = 0; i < n; ++i) {
        const double value = tf.rangeMin + (tf.rangeMax - tf.rangeMin) * i / (n - 1);
        const double t = tf.normalize(value);
        const glm::dvec3 c = tf.colorAt(t);
        colours.append(QJsonArray{c.x, c.y, c.z});
        opacities.append(tf.opacityAt(t));
    }
    const Camera& c = s.camera;
    const glm::dvec3 dir = c.viewDirection();
    QJsonObject camera{{"type", c.projection == Projection::Perspective ? "perspective" : "orthographic"},
                       {"position", QJsonArray{c.eye.x, c.eye.y, c.eye.z}},
                       {"direction", QJsonArray{dir.x, dir.y, dir.z}},
                       {"up", QJsonArray{c.up.x, c.up.y, c.up.z}},
                       {"aspect", double(s.width) / double(s.height)}};
    if (c.projection == Projection::Perspective)
        camera.insert("fovy", c.viewAngle);
    else
        camera.insert("height", 2.0 * c.parallelScale);
    QJsonObject root{{"generator", "Slabcast"},
                     {"data", QString::fromStdString(s.dataFile.string())},
                     {"field", QString::fromStdString(s.field)},
                     {"transferFunction",
                      QJsonObject{{"type", "piecewiseLinear"},
                                  {"value", QJsonArray{tf.rangeMin, tf.rangeMax}},
                                  {"color", colours},
                                  {"opacity", opacities},
                                  {"opacityUnitDistance", tf.unitDistance},
                                  {"note", tf.scale == ScalarScale::Log
                                               ? "resampled from a log-scale transfer function: detail near the low "
                                                 "end is lost"
                                               : "resampled evenly from Slabcast's control points"}}},
                     {"camera", camera},
                     {"imageSize", QJsonArray{s.width, s.height}}};
    // OSPRay has no clip box of its own: an application clips a volume with a clipping geometry (a box,
    // inverted to keep the inside) in the volume's group. Recorded here for it, in data coordinates.
    if (s.clipBox)
        root.insert("clipBox", QJsonObject{{"lower", QJsonArray{s.clipBox->min.x, s.clipBox->min.y, s.clipBox->min.z}},
                                           {"upper", QJsonArray{s.clipBox->max.x, s.clipBox->max.y, s.clipBox->max.z}},
                                           {"note", "Slabcast drops the points outside this box and cuts the data "
                                                    "at its faces; in OSPRay, a box geometry as the volume "
                                                    "group's clippingGeometry, with invertNormals on"}});
    else
        root.insert("clipBox", QJsonValue::Null);
    return QJsonDocument(root).toJson(QJsonDocument::Indented).toStdString();
}

PresetTarget presetTargetFromName(const std::string& name) {
    if (name == "paraview") return PresetTarget::ParaView;
    if (name == "visit") return PresetTarget::VisIt;
    if (name == "ospray") return PresetTarget::OSPRay;
    throw RangeError("preset target '" + name + "' is not one of paraview, visit, ospray");
}

std::vector<std::filesystem::path> exportPresets(const Session& s, PresetTarget target,
                                                 const std::filesystem::path& folder, const std::string& name) {
    s.validate();
    std::error_code ec;
    std::filesystem::create_directories(folder, ec);
    if (ec) throw IoError(folder, "cannot create the folder: " + ec.message());
    std::vector<std::filesystem::path> written;
    const auto write = [&](const std::string& file, const std::string& bytes) {
        const std::filesystem::path path = folder / file;
        writeFileAtomically(path, bytes);
        written.push_back(path);
    };
    // ParaView keeps an older preset of the same name: make the name unique with the function's hash.
    const std::string presetName = "Slabcast " + name + " " + transferFunctionHash(s.transferFunction).substr(0, 8);
    switch (target) {
    case PresetTarget::ParaView: {
        const auto absolute = std::filesystem::absolute(folder);
        write(name + ".json", paraViewPresetJson(s.transferFunction, presetName));
        write(name + ".pvcc", paraViewCameraXml(s.camera));
        write(name + ".py", paraViewScript(s, presetName, absolute / (name + ".json"), absolute / (name + ".pvcc"),
                                           absolute / (name + "_paraview.png")));
        break;
    }
    case PresetTarget::VisIt:
        write(name + ".ct", visitColorTable(s.transferFunction, presetName));
        write(name + "_visit.py", visitScript(s, name));
        break;
    case PresetTarget::OSPRay:
        write(name + "_ospray.json", osprayJson(s));
        break;
    }
    return written;
}

} // namespace slabcast
