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
};

/// "halos" -> Halos, "marschner-lobb" -> MarschnerLobb; nullopt for anything else.
std::optional<DemoScene> demoSceneFromName(std::string_view name);
/// "halos", "marschner-lobb".
std::string_view demoSceneName(DemoScene scene);

struct DemoOptions {
    DemoScene scene = DemoScene::Halos;
    std::size_t points = 200000; ///< exact number of points, in [4, 10^8]
    std::uint32_t seed = 1;      ///< same seed, same options: the same bytes on the same platform
    bool tetrahedra = false;     ///< also store the 3D Delaunay tetrahedra (for the exact reference renderer)
};

/// Generates a demo scene: exactly `options.points` points, deterministic given the options (std::mt19937
/// raw draws, no standard distributions). Linear in the points (a few hundred ms per million) unless
/// `tetrahedra` is set (then about 7 s per million more, for CGAL). The result is finalized; its
/// sourcePath describes the options ("demo:halos?points=200000&seed=1"). Throws RangeError for a point
/// count outside [4, 10^8].
Volume generateDemoScene(const DemoOptions& options);

} // namespace slabcast
