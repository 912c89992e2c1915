// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/volume.h"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace slabcast {

/// Built-in synthetic data sets, for trying Slabcast without a file and for tests and benchmarks.
enum class DemoScene {
    /// AMR-like cosmology: a few dozen clustered dark-matter halos and filaments over a faint background,
    /// points placed where the matter is (spacing over more than three decades), fields "density",
    /// "temperature", "amr_level" and the vector "velocity".
    Halos,
    /// The Marschner-Lobb test function over [-1,1]^3 on a jittered grid, field "marschner_lobb" in [0,1].
    MarschnerLobb,
    /// Flow past a heated post: a disc of hexahedral cells around a cylinder (the post is a hole through
    /// the disc), radially graded so that the cells at the post's wall are about 46 times thinner than at
    /// the rim (at 200,000 points), with thin boundary layers there. Fields "temperature" (a thermal layer of 2-4% of the post's
    /// radius, thicker downstream), "speed" (potential flow past the cylinder, zero at its wall) and
    /// "pressure" (its pressure coefficient). A mesh with cells, the kind of CFD data whose thin opaque
    /// layers a slab preview smears.
    BoundaryLayer,
};

/// "halos" -> Halos, "marschner-lobb" -> MarschnerLobb, "boundary-layer" -> BoundaryLayer; nullopt for
/// anything else.
std::optional<DemoScene> demoSceneFromName(std::string_view name);
/// "halos", "marschner-lobb", "boundary-layer".
std::string_view demoSceneName(DemoScene scene);
/// The names, for messages: "halos, marschner-lobb or boundary-layer".
inline constexpr std::string_view kDemoSceneNames = "halos, marschner-lobb or boundary-layer";

struct DemoOptions {
    DemoScene scene = DemoScene::Halos;
    /// Number of points, in [4, 10^8]: exact for the point clouds; BoundaryLayer is a whole grid, the one
    /// nearest to it (at least 4 x 12 x 2 points).
    std::size_t points = 200000;
    std::uint32_t seed = 1;      ///< same seed, same options: the same bytes on the same platform
    /// Point clouds: also store the 3D Delaunay tetrahedra (for the exact reference renderer). BoundaryLayer
    /// always has its cells.
    bool tetrahedra = false;
};

/// The options a demo scene's description names, the inverse of Volume::sourcePath of a generated scene:
/// "halos", "boundary-layer?points=5000", "halos?points=200000&seed=1&tetrahedra=1" (without the "demo:").
/// Options it does not name keep `defaults`. Throws RangeError naming the part it cannot read: an unknown
/// scene or key, or a value that is not a whole number in range.
DemoOptions demoOptionsFromDescription(std::string_view description, const DemoOptions& defaults = {});

/// Generates a demo scene: `options.points` points (see DemoOptions::points), deterministic given the options (std::mt19937
/// raw draws, no standard distributions). Linear in the points (a few hundred ms per million) unless
/// `tetrahedra` is set (then about 7 s per million more, for CGAL). The result is finalized; its
/// sourcePath describes the options ("demo:halos?points=200000&seed=1"). Throws RangeError for a point
/// count outside [4, 10^8].
Volume generateDemoScene(const DemoOptions& options);

} // namespace slabcast
