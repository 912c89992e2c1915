// SPDX-License-Identifier: BSD-3-Clause
// Small hexahedral test data of a known shape (blocks, rings, notches) and a constant transfer function, for
// the occupancy tests of both compositors.
#pragma once

#include "data/volume.h"
#include "model/transfer_function.h"

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

namespace slabcast::test {

/// An n^3-point lattice over [0, size] of hexahedra, without the cells `skip(i, j, k)` rejects (their points
/// stay only where another cell uses them), with a constant field.
inline std::shared_ptr<const Volume> block(int n, glm::dvec3 size, const std::function<bool(int, int, int)>& skip) {
    const int c = n - 1;
    std::vector<bool> used(std::size_t(n) * n * n, false);
    const auto id = [n](int i, int j, int k) { return std::size_t((k * n + j) * n + i); };
    std::vector<std::array<std::size_t, 8>> cells;
    for (int k = 0; k < c; ++k)
        for (int j = 0; j < c; ++j)
            for (int i = 0; i < c; ++i) {
                if (skip(i, j, k)) continue;
                const std::array<std::size_t, 8> h{id(i, j, k),         id(i + 1, j, k),         id(i + 1, j + 1, k),
                                                   id(i, j + 1, k),     id(i, j, k + 1),         id(i + 1, j, k + 1),
                                                   id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)};
                for (std::size_t p : h) used[p] = true;
                cells.push_back(h);
            }
    std::vector<std::uint32_t> renumber(used.size(), 0);
    std::vector<glm::dvec3> points;
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                if (used[id(i, j, k)]) {
                    renumber[id(i, j, k)] = std::uint32_t(points.size());
                    points.push_back(glm::dvec3(i, j, k) / double(c) * size);
                }
    auto v = std::make_shared<Volume>();
    v->setPositions(points);
    v->addField("f", std::vector<float>(points.size(), 0.5f));
    for (const auto& h : cells) {
        std::array<std::uint32_t, 8> corners{};
        for (int q = 0; q < 8; ++q) corners[std::size_t(q)] = renumber[h[std::size_t(q)]];
        v->cells.add(CellType::Hexahedron, corners);
    }
    v->finalize(false);
    return v;
}

inline TransferFunction constantTf(double opacity) {
    TransferFunction tf;
    tf.colors = {{0.0, {0.9, 0.6, 0.2}}, {1.0, {0.9, 0.6, 0.2}}};
    tf.opacities = {{0.0, opacity}, {1.0, opacity}};
    tf.unitDistance = 1.0;
    return tf;
}

} // namespace slabcast::test
