// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/field_stats.h"

#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace slabcast {

/// Axis-aligned box in absolute (double precision) data coordinates. Empty when min > max.
struct Bounds {
    glm::dvec3 min{std::numeric_limits<double>::infinity()};
    glm::dvec3 max{-std::numeric_limits<double>::infinity()};

    bool isEmpty() const { return min.x > max.x || min.y > max.y || min.z > max.z; }
    void extend(const glm::dvec3& p);
    glm::dvec3 centre() const { return 0.5 * (min + max); }
    glm::dvec3 size() const { return isEmpty() ? glm::dvec3(0.0) : max - min; }
    double diagonal() const;
};

/// The volume cell kinds Slabcast keeps, with VTK's corner-node order. Higher-order cells are kept by
/// their corner nodes (a quadratic tetrahedron becomes a Tetra of its first four nodes). A pentagonal
/// (hexagonal) prism lists its first ring of 5 (6) corners, then the second ring, corner i + 5 (i + 6)
/// joined to corner i. A polyhedron lists its points and carries its faces (Cells::faces).
enum class CellType : std::uint8_t { Tetra, Hexahedron, Wedge, Pyramid, Voxel, PentagonalPrism, HexagonalPrism, Polyhedron };

/// Corner count of a cell type (4, 8, 6, 5, 8, 10, 12); 0 for a polyhedron, which has any number.
int cornerCount(CellType type);
/// "tetra", "hexahedron", "wedge", "pyramid", "voxel", "pentagonal prism", "hexagonal prism", "polyhedron".
std::string_view cellTypeName(CellType type);

/// Cells in compressed rows: cell i uses connectivity[offsets[i] .. offsets[i+1]).
///
/// Polyhedra also have faces: cell i's are faceStream[faceOffsets[i] .. faceOffsets[i+1]), each face its
/// corner count and then its corners (point indices) in cyclic order, [n0, ids..., n1, ids...] (VTK's legacy
/// face stream without the leading face count). `faceOffsets` stays empty while no cell is a polyhedron (so
/// meshes without polyhedra pay nothing); from the first polyhedron on it has size() + 1 entries, and every
/// other cell's range is empty.
struct Cells {
    std::vector<CellType> types;
    std::vector<std::uint64_t> offsets{0};
    std::vector<std::uint32_t> connectivity;
    std::vector<std::uint64_t> faceOffsets;
    std::vector<std::uint32_t> faceStream;

    std::size_t size() const { return types.size(); }
    bool empty() const { return types.empty(); }
    /// Adds a cell of a fixed-corner type (not a polyhedron: see addPolyhedron).
    void add(CellType type, std::span<const std::uint32_t> corners);
    /// Adds a polyhedron with its points (VTK's connectivity: each point once) and its faces as
    /// [n0, ids..., n1, ids...]. The face stream is stored as given; readers check it (checkFaceStream).
    void addPolyhedron(std::span<const std::uint32_t> points, std::span<const std::uint32_t> faces);
    /// Appends every cell of `other` with its point indices (corners and faces) shifted by `base`.
    void append(const Cells& other, std::uint32_t base);
    std::span<const std::uint32_t> corners(std::size_t cell) const {
        return {connectivity.data() + offsets[cell], connectivity.data() + offsets[cell + 1]};
    }
    /// The face stream of cell `cell`: empty unless it is a polyhedron.
    std::span<const std::uint32_t> faces(std::size_t cell) const {
        if (faceOffsets.empty()) return {};
        return {faceStream.data() + faceOffsets[cell], faceStream.data() + faceOffsets[cell + 1]};
    }
    void clear();
    std::size_t memoryBytes() const;
};

/// Calls `visit(std::span<const std::uint32_t> corners)` for each face of a face stream [n0, ids..., ...].
/// The stream must be well formed (checkFaceStream returns nullopt).
template <class Visit> void forEachFace(std::span<const std::uint32_t> stream, Visit&& visit) {
    for (std::size_t k = 0; k < stream.size();) {
        const std::size_t n = stream[k];
        visit(stream.subspan(k + 1, n));
        k += 1 + n;
    }
}

/// Why a polyhedron's face stream is not usable, or nullopt when it is: at least 4 faces, every face at
/// least 3 corners, the counts adding up to the stream's length, every corner < `pointCount`. The message
/// names the value's position in the stream: "face 2 at value 9 claims 5 corners, but 3 values remain".
std::optional<std::string> checkFaceStream(std::span<const std::uint32_t> stream, std::size_t pointCount);

/// How a file format numbers its cell types, for SkippedCells.
enum class CellTypeScheme : std::uint8_t { Vtk, Gmsh };

/// Cells of a file that Slabcast does not keep (surface and line cells, vertices, unsupported higher-order or
/// parametric kinds), counted by the file's cell type.
struct SkippedCells {
    struct Type {
        CellTypeScheme scheme = CellTypeScheme::Vtk;
        int id = 0;
        auto operator<=>(const Type&) const = default;
    };
    std::map<Type, std::size_t> byType;

    void add(CellTypeScheme scheme, int id, std::size_t count = 1);
    void add(const SkippedCells& other);
    std::size_t total() const;
    bool empty() const { return byType.empty(); }
    /// "10 triangles (type 5), 2 lines (type 3)"; Gmsh types read "(Gmsh type 2)".
    std::string describe() const;
};

/// Singular and plural name of a cell type the readers skip: "triangle"/"triangles", "vertex"/"vertices";
/// "cell type"/"cells of type" for an id it does not know.
std::string_view skippedTypeName(SkippedCells::Type type, bool plural);

/// One scalar field over the points. A vector array of a file becomes several fields: "NAME_Magnitude"
/// and "NAME_X", "NAME_Y", "NAME_Z" (or "NAME_0" ... for other component counts); `array` and
/// `component` remember where the field came from, for exporting to other tools.
struct Field {
    std::string name;
    std::string array;   ///< name of the array in the file
    int component = -1; ///< -1: the array itself (scalar) or its magnitude; otherwise a component index
    std::vector<float> values;
    FieldStats stats; ///< filled by Volume::finalize()
};

/// Nearest-neighbour distances between the distinct points, in data units.
struct SpacingStats {
    std::size_t sampled = 0;    ///< points whose nearest neighbour was found (all, or a random sample)
    std::size_t duplicates = 0; ///< points whose position equals an earlier point's exactly
    double min = 0.0, median = 0.0, max = 0.0;
};

/// A volume data set as Slabcast sees it: a cloud of points with scalar fields, and, when the file has
/// them, the cells (only the exact reference renderer needs those).
///
/// Positions are stored in float relative to a double-precision origin (the centre of the bounds), so a
/// data set placed at 1e6 with spacing 1e-3 keeps its spacing exactly enough for rendering.
class Volume {
public:
    std::string sourcePath; ///< file the volume was read from (or a generator's description)
    std::string format;     ///< human-readable format, e.g. "VTK XML UnstructuredGrid (binary, zlib)"
    std::vector<std::string> warnings; ///< batched, human-readable, e.g. "12 NaN values in field p"

    glm::dvec3 origin{0.0};
    std::vector<glm::vec3> positions; ///< relative to origin
    std::vector<Field> fields;
    Cells cells;
    SkippedCells skippedCells; ///< cells of the file that Slabcast does not keep, by type

    std::size_t pointCount() const { return positions.size(); }

    /// Sets the points from absolute coordinates: computes the bounds, puts the origin at their centre and
    /// stores the offsets in float. `get(i)` returns point i. Throws Error for NaN/Inf coordinates, naming
    /// the first bad point, and for a point the data's extent cannot hold (findFarPoint) or a span beyond
    /// float.
    void setPositions(std::size_t count, const std::function<glm::dvec3(std::size_t)>& get);
    void setPositions(std::span<const glm::dvec3> points);
    /// Sets positions already relative to `origin`, and the bounds of the data they belong to (hierarchy
    /// levels and files that store relative coordinates keep the whole data set's origin and bounds).
    /// Throws Error for a non-finite coordinate, naming the point.
    void setRelativePositions(const glm::dvec3& origin, std::vector<glm::vec3> relative, const Bounds& bounds);
    /// The points `indices` of this volume (in that order) with every field, the same origin and bounds,
    /// no cells, not finalized. Throws Error for an index out of range.
    Volume gather(std::span<const std::uint32_t> indices) const;

    /// Absolute position of point i, in double.
    glm::dvec3 absolutePosition(std::size_t i) const { return origin + glm::dvec3(positions[i]); }
    const Bounds& bounds() const { return m_bounds; }

    /// Adds a scalar field; `values.size()` must equal pointCount() (throws Error otherwise).
    Field& addField(std::string name, std::vector<float> values, std::string array = {}, int component = -1);
    /// Adds an array of `components` interleaved components per point: a scalar field when components == 1,
    /// otherwise the magnitude and every component as separate fields.
    void addArray(const std::string& name, int components, std::span<const double> interleaved);

    const Field* findField(std::string_view name) const;

    /// Computes every field's statistics and the spacing statistics, and checks the cells' indices and
    /// polyhedra's face streams. Readers call it once, last. Throws Error when a cell refers to a point that
    /// does not exist or a face stream is malformed.
    void finalize();
    /// As finalize(), optionally without the nearest-neighbour spacing statistics (0.6 s per million points),
    /// for hierarchy levels that must be drawable at once.
    void finalize(bool computeSpacingStatistics);

    const SpacingStats& spacing() const { return m_spacing; }

    /// Bytes held by positions, fields and cells.
    std::size_t memoryBytes() const;

private:
    Bounds m_bounds;
    SpacingStats m_spacing;
};

/// A point whose coordinates the data's own extent cannot hold (issue 20): farther from the median of the
/// points than 10^6 times their robust extent (of the central 98% of the coordinates on each axis), so that
/// float offsets from the centre of the bounds would merge the other points. Returns the index of the first
/// such point and a message naming it ("point 17 at (0.7, 1e+37, 0.4) lies ..."), or nullopt. O(n).
/// Volume::setPositions refuses such points; readers call it first to name the place in the file.
struct FarPoint {
    std::size_t index = 0;
    std::string message;
};
std::optional<FarPoint> findFarPoint(std::size_t count, const std::function<glm::dvec3(std::size_t)>& get);

/// The field shown by default: the first whose finite values vary (FieldStats::isConstant() false), else 0.
/// The volume must be finalized. Throws RangeError when it has no field.
std::size_t defaultFieldIndex(const Volume& volume);

/// Replaces a volume's points by the centres of its cells, for cell-centred data (AMR, CFD output):
/// `cellFields` are arrays with one tuple per cell. The cells themselves are dropped (they no longer
/// match the points).
struct CellArray {
    std::string name;
    int components = 1;
    std::vector<double> values; ///< cellCount * components
};
void convertCellDataToPoints(Volume& volume, std::span<const glm::dvec3> points, const Cells& cells,
                             std::span<const CellArray> cellFields);

/// Nearest-neighbour spacing of a point cloud; uses every point up to `maxSamples`, a seeded random sample
/// above that (the nearest neighbour of each sampled point is still searched among all points).
SpacingStats computeSpacing(std::span<const glm::vec3> positions, std::size_t maxSamples = 200000);

} // namespace slabcast
