// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/field_stats.h"

#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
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
/// their corner nodes (a quadratic tetrahedron becomes a Tetra of its first four nodes).
enum class CellType : std::uint8_t { Tetra, Hexahedron, Wedge, Pyramid, Voxel };

/// Corner count of a cell type (4, 8, 6, 5, 8).
int cornerCount(CellType type);
/// "tetra", "hexahedron", "wedge", "pyramid", "voxel".
std::string_view cellTypeName(CellType type);

/// Cells in compressed rows: cell i uses connectivity[offsets[i] .. offsets[i+1]).
struct Cells {
    std::vector<CellType> types;
    std::vector<std::uint64_t> offsets{0};
    std::vector<std::uint32_t> connectivity;

    std::size_t size() const { return types.size(); }
    bool empty() const { return types.empty(); }
    void add(CellType type, std::span<const std::uint32_t> corners);
    std::span<const std::uint32_t> corners(std::size_t cell) const {
        return {connectivity.data() + offsets[cell], connectivity.data() + offsets[cell + 1]};
    }
    void clear();
    std::size_t memoryBytes() const;
};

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
    std::size_t skippedCells = 0; ///< cells of the file that are not volume cells (triangles, lines, ...)

    std::size_t pointCount() const { return positions.size(); }

    /// Sets the points from absolute coordinates: computes the bounds, puts the origin at their centre and
    /// stores the offsets in float. `get(i)` returns point i. Throws Error for NaN/Inf coordinates, naming
    /// the first bad point.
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

    /// Computes every field's statistics and the spacing statistics, and checks the cells' indices.
    /// Readers call it once, last. Throws Error when a cell refers to a point that does not exist.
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
