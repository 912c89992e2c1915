// SPDX-License-Identifier: BSD-3-Clause
// The data's boundary surface (issue 17): the faces of exactly one cell, for every cell type the readers keep;
// closed (every edge of an even number of triangles) and of the right topology (Euler characteristic 2 for a
// block, 0 for a ring) on meshes we make and on the real ones.
#include "data/boundary_surface.h"
#include "data/error.h"
#include "data/volume.h"
#include "io/volume_reader.h"
#include "test_support.h"

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <utility>

namespace slabcast {
namespace {

/// Every undirected edge of the surface with the number of triangles that use it.
std::map<std::pair<std::uint32_t, std::uint32_t>, int> edgeUses(const BoundarySurface& s) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> uses;
    for (std::size_t t = 0; t < s.triangles.size(); t += 3)
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = s.triangles[t + std::size_t(k)], b = s.triangles[t + std::size_t((k + 1) % 3)];
            ++uses[{std::min(a, b), std::max(a, b)}];
        }
    return uses;
}

/// Closed: no edge on an odd number of triangles (a ray's entries and exits then pair up).
bool closed(const BoundarySurface& s) {
    for (const auto& [edge, n] : edgeUses(s))
        if (n % 2 != 0) return false;
    return true;
}

/// V - E + F of the surface.
long euler(const BoundarySurface& s) {
    const std::set<std::uint32_t> vertices(s.triangles.begin(), s.triangles.end());
    return long(vertices.size()) - long(edgeUses(s).size()) + long(s.triangleCount());
}

/// Total area of the surface's triangles, in data units.
double area(const BoundarySurface& s) {
    double sum = 0.0;
    for (std::size_t t = 0; t < s.triangles.size(); t += 3) {
        const glm::dvec3 a = s.positions[s.triangles[t]], b = s.positions[s.triangles[t + 1]],
                         c = s.positions[s.triangles[t + 2]];
        sum += 0.5 * glm::length(glm::cross(b - a, c - a));
    }
    return sum;
}

/// Connected components of the surface's triangles (triangles that share a vertex are connected).
std::size_t components(const BoundarySurface& s) {
    std::vector<std::uint32_t> parent(s.positions.size());
    std::iota(parent.begin(), parent.end(), 0u);
    const auto find = [&](std::uint32_t a) {
        while (parent[a] != a) a = parent[a] = parent[parent[a]];
        return a;
    };
    for (std::size_t t = 0; t < s.triangles.size(); t += 3)
        for (int k = 1; k < 3; ++k) parent[find(s.triangles[t + std::size_t(k)])] = find(s.triangles[t]);
    std::set<std::uint32_t> roots;
    for (std::uint32_t v : s.triangles) roots.insert(find(v));
    return roots.size();
}

/// Every edge on exactly two triangles (a closed 2-manifold, where closed() allows four or more).
bool manifold(const BoundarySurface& s) {
    for (const auto& [edge, n] : edgeUses(s))
        if (n != 2) return false;
    return true;
}

/// A point cloud of `points` with a constant field, finalized with its spacing statistics.
Volume cloud(const std::vector<glm::dvec3>& points) {
    Volume v;
    v.setPositions(points);
    v.addField("f", std::vector<float>(points.size(), 1.0f));
    v.finalize();
    return v;
}

/// `n` points uniform in the box [0, size] that `keep` accepts.
template <typename Keep>
std::vector<glm::dvec3> uniformPoints(std::size_t n, glm::dvec3 size, std::uint32_t seed, Keep keep) {
    std::mt19937 rng(seed);
    std::vector<glm::dvec3> p;
    while (p.size() < n) {
        const glm::dvec3 q(test::unit(rng) * size.x, test::unit(rng) * size.y, test::unit(rng) * size.z);
        if (keep(q)) p.push_back(q);
    }
    return p;
}

/// An nx x ny x nz block of unit hexahedra (VTK order) or voxels; `skip(i, j, k)` leaves cells out.
template <typename Skip>
Volume grid(int nx, int ny, int nz, CellType type, Skip skip) {
    std::vector<glm::dvec3> p;
    for (int k = 0; k <= nz; ++k)
        for (int j = 0; j <= ny; ++j)
            for (int i = 0; i <= nx; ++i) p.emplace_back(i, j, k);
    Volume v;
    v.setPositions(p);
    v.addField("f", std::vector<float>(p.size(), 1.0f));
    const auto id = [&](int i, int j, int k) { return std::uint32_t((k * (ny + 1) + j) * (nx + 1) + i); };
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                if (skip(i, j, k)) continue;
                if (type == CellType::Voxel) {
                    const std::array<std::uint32_t, 8> c{id(i, j, k),         id(i + 1, j, k),
                                                         id(i, j + 1, k),     id(i + 1, j + 1, k),
                                                         id(i, j, k + 1),     id(i + 1, j, k + 1),
                                                         id(i, j + 1, k + 1), id(i + 1, j + 1, k + 1)};
                    v.cells.add(CellType::Voxel, c);
                } else {
                    const std::array<std::uint32_t, 8> c{id(i, j, k),         id(i + 1, j, k),
                                                         id(i + 1, j + 1, k), id(i, j + 1, k),
                                                         id(i, j, k + 1),     id(i + 1, j, k + 1),
                                                         id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)};
                    v.cells.add(CellType::Hexahedron, c);
                }
            }
    v.finalize();
    return v;
}

Volume grid(int nx, int ny, int nz, CellType type) {
    return grid(nx, ny, nz, type, [](int, int, int) { return false; });
}

TEST(BoundarySurface, OneTetrahedronIsItsFourFaces) {
    Volume v;
    v.setPositions(std::vector<glm::dvec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}});
    v.addField("f", {1, 2, 3, 4});
    v.cells.add(CellType::Tetra, std::array<std::uint32_t, 4>{0, 1, 2, 3});
    v.finalize();
    const BoundarySurface s = boundaryOfCells(v);
    EXPECT_EQ(s.source, BoundarySurface::Source::Cells);
    EXPECT_EQ(boundarySourceName(s.source), "cells");
    EXPECT_EQ(s.triangleCount(), 4u);
    EXPECT_EQ(s.quadFaces, 0u);
    EXPECT_TRUE(closed(s));
    EXPECT_EQ(euler(s), 2);
    EXPECT_NEAR(area(s), 1.5 + std::sqrt(3.0) / 2.0, 1e-6);
}

TEST(BoundarySurface, TwoTetrahedraHideTheirSharedFace) {
    Volume v;
    v.setPositions(std::vector<glm::dvec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, -1}});
    v.addField("f", {1, 2, 3, 4, 5});
    v.cells.add(CellType::Tetra, std::array<std::uint32_t, 4>{0, 1, 2, 3});
    v.cells.add(CellType::Tetra, std::array<std::uint32_t, 4>{0, 2, 1, 4}); // the other side of (0, 1, 2)
    v.finalize();
    const BoundarySurface s = boundaryOfCells(v);
    EXPECT_EQ(s.triangleCount(), 6u);
    for (std::size_t t = 0; t < s.triangles.size(); t += 3) {
        // The shared face (0, 1, 2) is the only one in the plane z = 0.
        const bool inPlane = std::abs(s.positions[s.triangles[t]].z - s.positions[0].z) < 1e-6f &&
                             std::abs(s.positions[s.triangles[t + 1]].z - s.positions[0].z) < 1e-6f &&
                             std::abs(s.positions[s.triangles[t + 2]].z - s.positions[0].z) < 1e-6f;
        EXPECT_FALSE(inPlane) << "the shared face is inside";
    }
    EXPECT_EQ(s.positions.size(), 5u);
    EXPECT_TRUE(closed(s));
    EXPECT_EQ(euler(s), 2);
}

TEST(BoundarySurface, BlockOfHexahedraOrVoxelsIsItsSixSides) {
    for (CellType type : {CellType::Hexahedron, CellType::Voxel}) {
        const Volume v = grid(4, 3, 2, type);
        const BoundarySurface s = boundaryOfCells(v);
        // 2 (4x3 + 4x2 + 3x2) = 52 quadrilaterals on the outside, none inside.
        EXPECT_EQ(s.quadFaces, 52u) << cellTypeName(type);
        EXPECT_EQ(s.triangleCount(), 104u);
        EXPECT_TRUE(closed(s));
        EXPECT_EQ(euler(s), 2);
        EXPECT_NEAR(area(s), 52.0, 1e-9);
    }
}

TEST(BoundarySurface, RingOfHexahedraHasItsHole) {
    // A 3x3x1 block without its centre: the surface of a thick ring (a torus, Euler characteristic 0), with the
    // hole's four inner walls.
    const Volume v = grid(3, 3, 1, CellType::Hexahedron, [](int i, int j, int) { return i == 1 && j == 1; });
    const BoundarySurface s = boundaryOfCells(v);
    EXPECT_EQ(s.quadFaces, 8u + 8u + 12u + 4u); // top, bottom, outer walls, inner walls
    EXPECT_TRUE(closed(s));
    EXPECT_EQ(euler(s), 0);
}

TEST(BoundarySurface, TwoSeparateBlocksAreTwoSurfaces) {
    const Volume v = grid(5, 1, 1, CellType::Hexahedron, [](int i, int, int) { return i >= 1 && i <= 3; });
    const BoundarySurface s = boundaryOfCells(v);
    EXPECT_EQ(s.quadFaces, 12u);
    EXPECT_TRUE(closed(s));
    EXPECT_EQ(euler(s), 4); // two spheres
}

TEST(BoundarySurface, MixedCellsMatchAcrossTypes) {
    // A hexahedron with a pyramid on its top face and a wedge against its side x = 1 (quadrilateral against
    // quadrilateral), and a tetrahedron on one of the pyramid's triangles.
    std::vector<glm::dvec3> p{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1},
                              {0.5, 0.5, 2},  // 8: the pyramid's apex
                              {2, 0, 0}, {2, 0, 1}, // 9, 10: the wedge's far edge (against the face x = 1)
                              {1, -1, 1.5}}; // 11: a tetrahedron's apex on the pyramid's face (4, 5, 8)
    Volume v;
    v.setPositions(p);
    v.addField("f", std::vector<float>(p.size(), 1.0f));
    v.cells.add(CellType::Hexahedron, std::array<std::uint32_t, 8>{0, 1, 2, 3, 4, 5, 6, 7});
    v.cells.add(CellType::Pyramid, std::array<std::uint32_t, 5>{4, 5, 6, 7, 8});
    // The wedge's triangles (1, 9, 2) and (5, 10, 6); its quadrilateral (2, 6, 5, 1) is the hexahedron's x = 1.
    v.cells.add(CellType::Wedge, std::array<std::uint32_t, 6>{1, 9, 2, 5, 10, 6});
    v.cells.add(CellType::Tetra, std::array<std::uint32_t, 4>{4, 5, 8, 11});
    v.finalize();
    const BoundarySurface s = boundaryOfCells(v);
    // Hexahedron: 6 faces, less the top (pyramid) and x = 1 (wedge): 4 quadrilaterals. Pyramid: 4 triangles
    // less (4, 5, 8): 3. Wedge: 2 triangles and 3 quadrilaterals less the shared one: 2 + 2 quads.
    // Tetrahedron: 3 triangles.
    EXPECT_EQ(s.quadFaces, 4u + 2u);
    EXPECT_EQ(s.triangleCount(), 2 * 6u + 3u + 2u + 3u);
    EXPECT_TRUE(closed(s));
    EXPECT_EQ(euler(s), 2);
}

TEST(BoundarySurface, CollapsedCellMatchesItsNeighbour) {
    // A hexahedron whose top face is collapsed to one corner (a pyramid written as a hexahedron, as meshing
    // tools do), on top of a regular hexahedron: the shared quadrilateral still matches, the collapsed faces
    // are left out, and the side faces become triangles.
    std::vector<glm::dvec3> p{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1},
                              {1, 0, 1}, {1, 1, 1}, {0, 1, 1}, {0.5, 0.5, 2}};
    Volume v;
    v.setPositions(p);
    v.addField("f", std::vector<float>(p.size(), 1.0f));
    v.cells.add(CellType::Hexahedron, std::array<std::uint32_t, 8>{0, 1, 2, 3, 4, 5, 6, 7});
    v.cells.add(CellType::Hexahedron, std::array<std::uint32_t, 8>{4, 5, 6, 7, 8, 8, 8, 8});
    v.finalize();
    const BoundarySurface s = boundaryOfCells(v);
    EXPECT_EQ(s.degenerateFaces, 1u); // the top face (8, 8, 8, 8)
    EXPECT_EQ(s.quadFaces, 5u);       // the lower hexahedron's sides and bottom
    EXPECT_EQ(s.triangleCount(), 10u + 4u);
    EXPECT_TRUE(closed(s));
    EXPECT_EQ(euler(s), 2);
}

/// Appends a polyhedron of the points `faces` use, with those faces (point indices, cyclic order).
void addPolyhedron(Cells& cells, const std::vector<std::vector<std::uint32_t>>& faces) {
    std::vector<std::uint32_t> points, stream;
    for (const auto& f : faces) {
        stream.push_back(std::uint32_t(f.size()));
        for (std::uint32_t p : f) {
            stream.push_back(p);
            if (std::find(points.begin(), points.end(), p) == points.end()) points.push_back(p);
        }
    }
    cells.addPolyhedron(points, stream);
}

TEST(BoundarySurface, Issue17PrismsPolyhedraAndHexahedraSharingFacesAreClosed) {
    // A hexagonal prism H (regular hexagon of radius 1, z in [0, 1]) with: a polyhedron Q on its top hexagon
    // (a hexagonal pyramid: the hexagon and 6 triangles), a pentagonal prism P on its side quad 0, a hexahedron
    // X on its side quad 3, and a cube C given as a polyhedron of 6 quadrilaterals on X's far side.
    std::vector<glm::dvec3> p;
    const auto point = [&](glm::dvec3 q) { p.push_back(q); return std::uint32_t(p.size() - 1); };
    std::uint32_t h[12];
    for (int z = 0; z < 2; ++z)
        for (int k = 0; k < 6; ++k)
            h[6 * z + k] = point({std::cos(k * M_PI / 3), std::sin(k * M_PI / 3), double(z)});
    const auto outward = [](int edge) { // the outward normal of hexagon edge k -> k + 1
        return glm::dvec3(std::cos((edge + 0.5) * M_PI / 3), std::sin((edge + 0.5) * M_PI / 3), 0.0);
    };
    const std::uint32_t apex = point({0, 0, 2});
    // P: the "house" pentagon H0, H0 + 0.5 n, M + 0.9 n, H1 + 0.5 n, H1 over edge 0, at z = 0 and z = 1.
    std::uint32_t pent[10];
    for (int z = 0; z < 2; ++z) {
        const glm::dvec3 a = p[h[6 * z]], b = p[h[6 * z + 1]], n = outward(0);
        pent[5 * z] = h[6 * z];
        pent[5 * z + 1] = point(a + 0.5 * n);
        pent[5 * z + 2] = point(0.5 * (a + b) + 0.9 * n);
        pent[5 * z + 3] = point(b + 0.5 * n);
        pent[5 * z + 4] = h[6 * z + 1];
    }
    // X over edge 3 (H3, H4), one unit outwards; C one more unit out.
    std::uint32_t x[8], c[8];
    for (int z = 0; z < 2; ++z) {
        const glm::dvec3 n = outward(3);
        const std::uint32_t a = h[6 * z + 3], b = h[6 * z + 4];
        x[4 * z] = a, x[4 * z + 1] = b, x[4 * z + 2] = point(p[b] + n), x[4 * z + 3] = point(p[a] + n);
        c[4 * z] = x[4 * z + 3], c[4 * z + 1] = x[4 * z + 2], c[4 * z + 2] = point(p[b] + 2.0 * n),
        c[4 * z + 3] = point(p[a] + 2.0 * n);
    }
    Volume v;
    v.setPositions(p);
    v.addField("f", std::vector<float>(p.size(), 1.0f));
    v.cells.add(CellType::HexagonalPrism, h);
    v.cells.add(CellType::PentagonalPrism, pent);
    v.cells.add(CellType::Hexahedron, x);
    std::vector<std::vector<std::uint32_t>> pyramid{{h[6], h[7], h[8], h[9], h[10], h[11]}};
    for (int k = 0; k < 6; ++k) pyramid.push_back({h[6 + k], h[6 + (k + 1) % 6], apex});
    addPolyhedron(v.cells, pyramid);
    // The cube's shared face is listed in another cyclic order and from another corner than X's.
    addPolyhedron(v.cells, {{c[3], c[0], c[1], c[2]}, {c[4], c[5], c[6], c[7]}, {c[0], c[4], c[7], c[3]},
                            {c[1], c[2], c[6], c[5]}, {c[0], c[1], c[5], c[4]}, {c[3], c[7], c[6], c[2]}});
    v.finalize();
    const BoundarySurface s = boundaryOfCells(v);
    // H: bottom hexagon (4 triangles) and 4 side quads; Q: 6 triangles; P: 2 pentagons (3 each) and 4 quads;
    // X: 4 quads; C: 5 quads.
    EXPECT_EQ(s.triangleCount(), 4u + 8u + 6u + 6u + 8u + 8u + 10u);
    EXPECT_EQ(s.quadFaces, 4u + 4u + 4u + 5u);
    EXPECT_EQ(s.polygonFaces, 3u);
    EXPECT_EQ(s.degenerateFaces, 0u);
    for (const auto& [edge, n] : edgeUses(s)) EXPECT_EQ(n, 2) << edge.first << "-" << edge.second;
    EXPECT_EQ(euler(s), 2);
    // Removing the polyhedron on top opens the prism's top hexagon: 4 triangles instead of Q's 6.
    Volume open = v;
    open.cells = {};
    for (std::size_t i = 0; i < v.cells.size(); ++i)
        if (i != 3) {
            if (v.cells.types[i] == CellType::Polyhedron) {
                std::vector<std::vector<std::uint32_t>> faces;
                forEachFace(v.cells.faces(i), [&](std::span<const std::uint32_t> f) { faces.emplace_back(f.begin(), f.end()); });
                addPolyhedron(open.cells, faces);
            } else {
                open.cells.add(v.cells.types[i], v.cells.corners(i));
            }
        }
    const BoundarySurface o = boundaryOfCells(open);
    EXPECT_EQ(o.triangleCount(), s.triangleCount() - 6u + 4u);
    EXPECT_TRUE(closed(o));
    EXPECT_EQ(euler(o), 2);
}

TEST(BoundarySurface, Issue17DuplicatePolyhedraWithManyCornersAreCountedOnce) {
    // Cells are compared by all their corners: an exact copy of a polyhedron (7 points here, a cone over the
    // prism's bottom) is a duplicate, the other cone is not, nor is the 12-corner prism.
    std::vector<glm::dvec3> p;
    for (int z = 0; z < 2; ++z)
        for (int k = 0; k < 6; ++k) p.emplace_back(std::cos(k * M_PI / 3), std::sin(k * M_PI / 3), z);
    p.emplace_back(0, 0, 3);
    p.emplace_back(0, 0, -2);
    Volume v;
    v.setPositions(p);
    v.addField("f", std::vector<float>(p.size(), 1.0f));
    v.cells.add(CellType::HexagonalPrism, std::array<std::uint32_t, 12>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11});
    std::vector<std::vector<std::uint32_t>> up{{6, 7, 8, 9, 10, 11}}, down{{0, 1, 2, 3, 4, 5}};
    for (std::uint32_t k = 0; k < 6; ++k) {
        up.push_back({6 + k, 6 + (k + 1) % 6, 12});
        down.push_back({k, (k + 1) % 6, 13});
    }
    addPolyhedron(v.cells, up);
    addPolyhedron(v.cells, down);
    addPolyhedron(v.cells, down);
    v.finalize();
    const BoundarySurface s = boundaryOfCells(v);
    EXPECT_EQ(s.duplicateCells, 1u);
    EXPECT_EQ(s.triangleCount(), 6u + 6u + 12u); // the two cones and the prism's 6 sides
    EXPECT_EQ(s.polygonFaces, 0u);
    EXPECT_TRUE(closed(s));
    EXPECT_EQ(euler(s), 2);
}

TEST(BoundarySurface, DuplicateCellIsCountedOnce) {
    Volume v = grid(1, 1, 1, CellType::Hexahedron);
    const auto corners = v.cells.corners(0);
    const std::vector<std::uint32_t> copy(corners.begin(), corners.end());
    v.cells.add(CellType::Hexahedron, copy);
    const BoundarySurface s = boundaryOfCells(v);
    EXPECT_EQ(s.duplicateCells, 1u);
    EXPECT_EQ(s.quadFaces, 6u);
    EXPECT_TRUE(closed(s));
}

TEST(BoundarySurface, NonConformingNeighboursKeepBothSides) {
    // A 2x2x2 block of cells against one big cell (an AMR level jump): the big face and the four small faces
    // coincide without matching, so both stay; the surface is still closed and bounds the same space.
    Volume v = grid(2, 2, 2, CellType::Hexahedron);
    std::vector<glm::dvec3> p;
    for (std::size_t i = 0; i < v.pointCount(); ++i) p.push_back(v.absolutePosition(i));
    const std::uint32_t base = std::uint32_t(p.size());
    for (glm::dvec3 q : {glm::dvec3(4, 0, 0), glm::dvec3(4, 2, 0), glm::dvec3(4, 2, 2), glm::dvec3(4, 0, 2)})
        p.push_back(q);
    Volume mixed;
    mixed.setPositions(p);
    mixed.addField("f", std::vector<float>(p.size(), 1.0f));
    for (std::size_t c = 0; c < v.cells.size(); ++c) mixed.cells.add(v.cells.types[c], v.cells.corners(c));
    // The big cell's face x = 2 has the block's corners (2,0,0), (2,2,0), (2,2,2), (2,0,2): ids in the 3x3x3 grid.
    const auto id = [](int i, int j, int k) { return std::uint32_t((k * 3 + j) * 3 + i); };
    mixed.cells.add(CellType::Hexahedron, std::array<std::uint32_t, 8>{id(2, 0, 0), base + 0, base + 1, id(2, 2, 0),
                                                                       id(2, 0, 2), base + 3, base + 2, id(2, 2, 2)});
    mixed.finalize();
    const BoundarySurface s = boundaryOfCells(mixed);
    EXPECT_EQ(s.quadFaces, 24u + 6u); // the block's 24 small faces and the big cell's 6
    EXPECT_TRUE(closed(s));
}

TEST(BoundarySurface, PointCloudHasNoCellBoundary) {
    Volume v;
    v.setPositions(std::vector<glm::dvec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}});
    v.addField("f", {1, 2, 3, 4});
    v.finalize();
    const BoundarySurface s = boundaryOfCells(v);
    EXPECT_EQ(s.source, BoundarySurface::Source::None);
    EXPECT_TRUE(s.empty());
}

TEST(BoundarySurface, PointCloudsGetTheirConvexHull) {
    // A cube's corners and points inside it: the hull is the cube (12 triangles over its 8 corners).
    std::vector<glm::dvec3> p;
    for (int i = 0; i < 8; ++i) p.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
    std::mt19937 rng(5);
    for (int i = 0; i < 500; ++i) p.emplace_back(0.1 + 0.8 * test::unit(rng), 0.1 + 0.8 * test::unit(rng), 0.5);
    for (int i = 0; i < 500; ++i)
        p.emplace_back(test::unit(rng), test::unit(rng), 0.05 + 0.9 * test::unit(rng));
    Volume v;
    v.setPositions(p);
    v.addField("f", std::vector<float>(p.size(), 1.0f));
    v.finalize(false);
    const BoundarySurface s = boundaryOf(v); // no cells: the hull
    EXPECT_EQ(s.source, BoundarySurface::Source::ConvexHull);
    EXPECT_EQ(boundarySourceName(s.source), "convex hull");
    EXPECT_EQ(s.positions.size(), 8u);
    EXPECT_EQ(s.triangleCount(), 12u);
    EXPECT_TRUE(closed(s));
    EXPECT_EQ(euler(s), 2);
    EXPECT_NEAR(area(s), 6.0, 1e-5);
    EXPECT_EQ(s.origin, v.origin);

    // Coplanar points bound no volume: nothing is inside (the occupancy draws nothing, as the reference).
    Volume flat;
    std::vector<glm::dvec3> q;
    for (int i = 0; i < 50; ++i) q.emplace_back(test::unit(rng), test::unit(rng), 2.0);
    flat.setPositions(q);
    flat.addField("f", std::vector<float>(q.size(), 1.0f));
    flat.finalize(false);
    EXPECT_TRUE(convexHullOfPoints(flat).empty());
    EXPECT_EQ(convexHullOfPoints(flat).source, BoundarySurface::Source::NoVolume);
    EXPECT_TRUE(convexHullOfPoints(flat).usable());
    EXPECT_EQ(occupancyDescription(nullptr), "off");
    EXPECT_FALSE(boundaryOfCells(flat).usable()); // no cells: nothing known, not "nothing inside"
}

TEST(BoundarySurface, WithCellsBoundaryOfIsTheCells) {
    const Volume v = grid(2, 2, 2, CellType::Voxel);
    EXPECT_EQ(boundaryOf(v).source, BoundarySurface::Source::Cells);
    EXPECT_EQ(boundaryOf(v).triangleCount(), 48u);
}

TEST(BoundarySurface, TooLittleMemoryIsAClearError) {
    const Volume v = grid(40, 40, 40, CellType::Hexahedron);
    const test::MemoryLimit limit(1024);
    try {
        (void)boundaryOfCells(v);
        FAIL() << "no memory check";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("for the boundary of 64,000 cells"), std::string::npos) << e.what();
    }
}

// ---- The concave hull (issue 17): the points' alpha shape ---------------------------------------------------

TEST(BoundarySurface, Issue17ConcaveHullOfAUniformCubeIsOneClosedSurface) {
    const Volume v = cloud(uniformPoints(20000, glm::dvec3(1.0), 3, [](glm::dvec3) { return true; }));
    const double alpha = defaultConcaveAlpha(v);
    EXPECT_NEAR(std::sqrt(alpha), std::max(concaveAlphaSpacings(20000) * v.spacing().median, 1.2 * v.spacing().max),
                1e-9);
    const BoundarySurface s = concaveHullOfPoints(v, alpha);
    EXPECT_EQ(s.source, BoundarySurface::Source::ConcaveHull);
    EXPECT_EQ(boundarySourceName(s.source), "concave hull");
    EXPECT_EQ(s.alpha, alpha);
    EXPECT_EQ(s.origin, v.origin);
    // Closed: every edge on two triangles, but where two tetrahedra at the rough surface touch along an edge
    // (parity still pairs the crossings); such edges are rare.
    EXPECT_TRUE(closed(s));
    std::size_t pinched = 0;
    for (const auto& [edge, uses] : edgeUses(s)) pinched += uses != 2;
    EXPECT_LE(pinched, edgeUses(s).size() / 1000);
    EXPECT_EQ(components(s), 1u);
    EXPECT_EQ(euler(s), 2); // a sphere: no hole, no cavity (no interior point left out)
    EXPECT_NEAR(area(s), 6.0, 0.1 * 6.0);
    std::printf("  uniform cube, 20,000 points, median spacing %.4f, alpha %.5f: %zu triangles, area %.3f, %zu "
                "edges on more than two triangles\n", v.spacing().median, alpha, s.triangleCount(), area(s), pinched);
    const std::string description = occupancyDescription(&s);
    EXPECT_EQ(description.rfind("the concave hull of the points (alpha 0.00", 0), 0u) << description;
    EXPECT_NE(description.find(" triangles"), std::string::npos) << description;
}

TEST(BoundarySurface, Issue17ConcaveHullKeepsASphericalVoid) {
    // A unit box of points without a ball of radius 0.25 at its centre: the convex hull fills the void, the
    // concave hull has its surface as a second component.
    const glm::dvec3 centre(0.5);
    const double r = 0.25;
    const Volume v = cloud(uniformPoints(30000, glm::dvec3(1.0), 7,
                                         [&](glm::dvec3 q) { return glm::length(q - centre) > r; }));
    const BoundarySurface s = concaveHullOfPoints(v, defaultConcaveAlpha(v));
    const double expected = 6.0 + 4.0 * M_PI * r * r;
    std::printf("  box with a void: %zu triangles in %zu components, area %.3f (box and sphere %.3f)\n",
                s.triangleCount(), components(s), area(s), expected);
    EXPECT_TRUE(closed(s));
    EXPECT_EQ(components(s), 2u);
    EXPECT_NEAR(area(s), expected, 0.15 * expected);
    EXPECT_EQ(components(convexHullOfPoints(v)), 1u); // the convex hull fills the void
}

/// The surface's crossings with the line through `xy` (absolute) along z.
std::size_t crossingsAlongZ(const BoundarySurface& s, glm::dvec2 xy) {
    const glm::dvec2 q = xy - glm::dvec2(s.origin);
    std::size_t n = 0;
    for (std::size_t t = 0; t < s.triangles.size(); t += 3) {
        const glm::dvec2 a(s.positions[s.triangles[t]]), b(s.positions[s.triangles[t + 1]]),
            c(s.positions[s.triangles[t + 2]]);
        const auto side = [&](glm::dvec2 u, glm::dvec2 w) { return (w.x - u.x) * (q.y - u.y) - (w.y - u.y) * (q.x - u.x); };
        const double d0 = side(a, b), d1 = side(b, c), d2 = side(c, a);
        if ((d0 > 0 && d1 > 0 && d2 > 0) || (d0 < 0 && d1 < 0 && d2 < 0)) ++n;
    }
    return n;
}

TEST(BoundarySurface, Issue17ConcaveHullOfAnLShapeFollowsItsNotch) {
    // An L: the unit square in x, y without its quarter x, y > 0.5, over z in [0, 1]. Its surface: top and
    // bottom 0.75 each, outer sides 1 + 1 + 0.5 + 0.5, the notch's two sides 0.5 each: 5.5. The convex hull
    // cuts the notch with a diagonal: top and bottom 0.875 each, the sides 3 and the diagonal sqrt(0.5): 5.46,
    // about the same area, so the rays tell them apart: a line through the notch crosses the convex hull twice
    // and the concave hull never.
    const Volume v = cloud(uniformPoints(20000, glm::dvec3(1.0), 11,
                                         [](glm::dvec3 q) { return q.x <= 0.5 || q.y <= 0.5; }));
    const BoundarySurface s = concaveHullOfPoints(v, defaultConcaveAlpha(v));
    const BoundarySurface hull = convexHullOfPoints(v);
    const double lShape = 2 * 0.75 + (1.0 + 1.0 + 0.5 + 0.5) + 2 * 0.5;
    std::printf("  L shape: concave hull area %.3f (the L's %.3f), convex hull %.3f\n", area(s), lShape, area(hull));
    EXPECT_TRUE(closed(s));
    EXPECT_EQ(components(s), 1u);
    EXPECT_NEAR(area(s), lShape, 0.1 * lShape);
    EXPECT_EQ(crossingsAlongZ(s, {0.7, 0.7}), 0u);
    EXPECT_EQ(crossingsAlongZ(hull, {0.7, 0.7}), 2u);
    EXPECT_EQ(crossingsAlongZ(s, {0.25, 0.75}), 2u); // inside the L
}

TEST(BoundarySurface, Issue17ConcaveHullAlphaIsSettable) {
    const Volume v = cloud(uniformPoints(5000, glm::dvec3(1.0), 13,
                                         [](glm::dvec3 q) { return q.x <= 0.5 || q.y <= 0.5; }));
    // A huge alpha: every tetrahedron is inside, the convex hull.
    const BoundarySurface huge = concaveHullOfPoints(v, 1e6);
    EXPECT_TRUE(manifold(huge));
    // (Flat tetrahedra on the hull have circumradii beyond any alpha and may stay outside: a few triangles
    // differ, by a negligible area.)
    EXPECT_NEAR(area(huge), area(convexHullOfPoints(v)), 1e-3 * area(huge));
    // A tiny one: nothing is inside; the surface is not usable (the occupancy is off), not "nothing drawn".
    const BoundarySurface tiny = concaveHullOfPoints(v, 1e-12);
    EXPECT_EQ(tiny.source, BoundarySurface::Source::ConcaveHull);
    EXPECT_TRUE(tiny.empty());
    EXPECT_FALSE(tiny.usable());
    EXPECT_EQ(occupancyDescription(&tiny), "off");
    for (double bad : {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()})
        EXPECT_THROW((void)concaveHullOfPoints(v, bad), RangeError) << bad;
}

TEST(BoundarySurface, Issue17ConcaveHullOfCoplanarOrFewPointsSpansNoVolume) {
    std::mt19937 rng(17);
    std::vector<glm::dvec3> q;
    for (int i = 0; i < 50; ++i) q.emplace_back(test::unit(rng), test::unit(rng), 2.0);
    const Volume flat = cloud(q);
    const BoundarySurface s = concaveHullOfPoints(flat, 1.0);
    EXPECT_EQ(s.source, BoundarySurface::Source::NoVolume);
    EXPECT_TRUE(s.empty());
    EXPECT_TRUE(s.usable());
    const Volume three = cloud({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
    EXPECT_EQ(concaveHullOfPoints(three, 1.0).source, BoundarySurface::Source::NoVolume);
    Volume none;
    EXPECT_EQ(defaultConcaveAlpha(none), 0.0);
}

TEST(BoundarySurface, Issue17DefaultConcaveAlphaClosesUniformClouds) {
    // The default alpha against the smallest alpha radius, in median spacings, at which a uniform random cloud's
    // concave hull is one closed 2-manifold sphere (no hole, no interior point left out as a cavity), searched
    // in steps of 0.1 from 1: measured 2.7, 2.8 and 3.3 for 2,000, 20,000 and 50,000 points; the default is 3.1,
    // 3.4 and 3.5 there (concaveAlphaSpacings), or 1.2 times the largest spacing where that is more.
    for (std::size_t n : {2000u, 20000u, 50000u}) {
        const Volume v = cloud(uniformPoints(n, glm::dvec3(1.0), std::uint32_t(n), [](glm::dvec3) { return true; }));
        const BoundarySurface s = concaveHullOfPoints(v, defaultConcaveAlpha(v));
        std::printf("  %zu uniform points: alpha radius %.2f median spacings (%.2f x the largest), %zu triangles, %zu "
                    "components, Euler %ld\n", n, std::sqrt(defaultConcaveAlpha(v)) / v.spacing().median,
                    std::sqrt(defaultConcaveAlpha(v)) / v.spacing().max, s.triangleCount(), components(s), euler(s));
        EXPECT_TRUE(manifold(s)) << n;
        EXPECT_EQ(components(s), 1u) << n;
        EXPECT_EQ(euler(s), 2) << n;
        // Two thirds of it leaves cavities or holes: the default is not far above what is needed.
        const double radius = 2.0 / 3.0 * std::sqrt(defaultConcaveAlpha(v));
        const BoundarySurface smaller = concaveHullOfPoints(v, radius * radius);
        EXPECT_FALSE(manifold(smaller) && components(smaller) == 1 && euler(smaller) == 2) << n;
    }
}

TEST(BoundarySurface, Issue17ConcaveHullRefusesWithoutMemory) {
    const Volume v = cloud(uniformPoints(100000, glm::dvec3(1.0), 19, [](glm::dvec3) { return true; }));
    const test::MemoryLimit limit(1024);
    try {
        (void)concaveHullOfPoints(v, 0.01);
        FAIL() << "no memory check";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("for the concave hull of 100,000 points"), std::string::npos) << e.what();
    }
}

TEST(BoundarySurface, RealMeshesAreClosed) {
    for (const char* file : {"post/post.vtk", "fire_ug/fire_ug.vtu", "bluntfin/bluntfin_tets.vtu",
                             "bluntfin/bluntfinxyz.bin"}) {
        const auto path = test::sharedData(file);
        if (path.empty()) {
            std::printf("  %s not found: skipped\n", file);
            continue;
        }
        const Volume v = readVolume(path);
        if (v.cells.empty()) continue;
        const BoundarySurface s = boundaryOfCells(v);
        std::printf("  %s: %zu cells, %zu boundary triangles (%zu from quadrilaterals), %zu duplicate cells, "
                    "%zu collapsed faces, Euler characteristic %ld\n",
                    file, v.cells.size(), s.triangleCount(), 2 * s.quadFaces, s.duplicateCells, s.degenerateFaces,
                    euler(s));
        EXPECT_GT(s.triangleCount(), 0u) << file;
        EXPECT_TRUE(closed(s)) << file;
        EXPECT_LE(s.triangleCount(), 4 * v.cells.size()) << file;
    }
}

} // namespace
} // namespace slabcast
