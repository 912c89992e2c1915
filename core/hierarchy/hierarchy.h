// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/boundary_surface.h"
#include "data/volume.h"
#include "hierarchy/delaunay_3d.h"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <memory>
#include <stop_token>
#include <vector>

namespace slabcast {

/// One maximal independent set of `graph` by the paper's mark-and-sweep (section 4.2): all points start
/// black; a FIFO queue starts from a point; a black point taken from the queue is selected and its
/// neighbours turn white; a point that is not yet grey queues its neighbours and turns grey. When the queue
/// runs dry (a disconnected part), it restarts from the lowest point not yet grey, so no component is lost.
/// Queueing a point only once gives the same selection as the paper's (a point's first time out of the
/// queue decides; later ones find it grey). Returns the selected points, ascending. O(points + edges).
std::vector<std::uint32_t> maximalIndependentSet(const Adjacency& graph);

/// No two of `selected` are neighbours in `graph`.
bool isIndependent(const Adjacency& graph, std::span<const std::uint32_t> selected);
/// Every point not in `selected` has a neighbour in it (`selected` ascending). Points without neighbours
/// must be selected.
bool isMaximal(const Adjacency& graph, std::span<const std::uint32_t> selected);

/// What building one level took.
struct LevelReport {
    std::size_t points = 0;
    double ratio = 0.0;   ///< points of the finer level / points of this one (0 for level 0)
    double seconds = 0.0; ///< Delaunay of the finer level + selection
    std::size_t adjacencyBytes = 0;
};

struct HierarchyOptions {
    std::size_t minPoints = 4000; ///< stop at a level of at most this many points, in [4, 10^9]
    /// Stop when a level keeps more than this fraction of the finer one's points (it stopped shrinking).
    double maxKeptFraction = 0.9;
    int maxLevels = 32;
    /// Threads for the Delaunay tetrahedrization of large levels (CGAL's parallel insertion, oneTBB): 1 is
    /// sequential and deterministic; more is faster when the cores are free and slower when they are busy
    /// (measured, README), and on cospherical points (structured grids) may pick another of the valid
    /// triangulations. 0 = one per hardware thread. In [0, 256].
    int threads = 1;
    std::function<void(std::size_t level, const LevelReport&)> progress; ///< after each level
    std::stop_token stop; ///< checked between levels
    /// The input's boundary surface when the caller has it already (kept as Hierarchy::boundary); null: the
    /// build computes it (boundaryOf).
    std::shared_ptr<const BoundarySurface> boundary;

    /// Throws RangeError for minPoints outside [4, 10^9], maxKeptFraction outside (0, 1), maxLevels outside
    /// [1, 64], threads outside [0, 256].
    void validate() const;
};

/// A multi-resolution hierarchy (section 4): levels P_0 (all distinct points) ⊃ P_1 ⊃ ... ⊃ P_n, each the
/// maximal independent set of the previous level's 3D Delaunay graph.
///
/// Storage order is the file's (figure 8): P_n first, then P_(n-1) \ P_n, ..., then P_0 \ P_1, each block
/// in ascending order of the input points. Every level is therefore a prefix of the finest: level k is the
/// first levelCounts[k] points of levels[0], and its Volume holds exactly those, so that a level read from a
/// file and the same level built in memory give identical frames.
struct Hierarchy {
    /// levels[0] is the finest (P_0), levels.back() the coarsest; every level has all the input's fields,
    /// the input's origin and bounds, no cells.
    std::vector<std::shared_ptr<const Volume>> levels;
    std::vector<std::size_t> levelCounts;     ///< points per level, levelCounts[0] = all distinct points
    std::vector<std::uint32_t> inputIndex;    ///< per point of levels[0]: its index in the input volume
    std::size_t duplicatesMerged = 0;         ///< input points equal to an earlier one (the earliest is kept)
    std::vector<LevelReport> reports;         ///< per level
    std::string sourcePath;
    std::vector<std::string> warnings; ///< e.g. the levels a truncated file lacked
    /// The finest levels a truncated file's header names but that did not arrive: levels[k] is the file's
    /// level k + missingFinest (issue 20: `--level 0` of a truncated file drew level 1). 0 when complete.
    std::size_t missingFinest = 0;
    /// The data's boundary surface (issue 17), the same for every level: the input's cells' boundary, or the
    /// convex hull of its points. Null when unknown (a version-1 file, or a hierarchy wrapped from levels).
    std::shared_ptr<const BoundarySurface> boundary;

    std::size_t levelCount() const { return levels.size(); }
    /// The chain of prefixes: counts strictly decreasing, each level's points the prefix of the finest.
    bool isValid() const;
};

/// Builds the hierarchy of `volume`'s points: exact duplicates merged into level 0, then levels until one has
/// at most `minPoints` points, stops shrinking, or cannot be triangulated in 3D (coplanar points still decimate
/// on their 2D graph). Each level is finalized without spacing statistics. The cells give the boundary surface
/// alone (Hierarchy::boundary, boundaryOf). A stop request throws Error("hierarchy build cancelled"). Throws
/// RangeError for bad options.
Hierarchy buildHierarchy(const Volume& volume, const HierarchyOptions& options = {});

/// Wraps level Volumes whose points are already in file order (the hierarchy reader): levels[0] finest.
/// Throws Error when they do not form a chain of prefixes.
Hierarchy hierarchyFromLevels(std::vector<std::shared_ptr<const Volume>> levels);

} // namespace slabcast
