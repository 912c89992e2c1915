// SPDX-License-Identifier: BSD-3-Clause
#include "demo/demo_scenes.h"

#include "data/error.h"
#include "hierarchy/delaunay_3d.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

namespace slabcast {

namespace {

constexpr std::size_t kMinPoints = 4;
constexpr std::size_t kMaxPoints = 100'000'000;
constexpr double kPi = std::numbers::pi;

// Random numbers from raw std::mt19937 draws, mapped by our own code: the standard distributions differ
// between standard libraries, and the scenes must be the same everywhere.
class Draws {
public:
    explicit Draws(std::uint32_t seed) : m_rng(seed) {}

    /// Uniform in [0, 1), 53 random bits.
    double uniform() {
        const std::uint64_t hi = m_rng() >> 5; // 27 bits
        const std::uint64_t lo = m_rng() >> 6; // 26 bits
        return static_cast<double>((hi << 26) | lo) * (1.0 / 9007199254740992.0);
    }
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
    /// Uniform in (0, 1]: safe for log().
    double positive() { return 1.0 - uniform(); }
    /// Standard normal (Box-Muller; the second value is dropped to keep the stream simple).
    double normal() { return std::sqrt(-2.0 * std::log(positive())) * std::cos(2.0 * kPi * uniform()); }
    /// Uniform direction on the unit sphere.
    glm::dvec3 direction() {
        const double z = uniform(-1.0, 1.0);
        const double phi = 2.0 * kPi * uniform();
        const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
        return {r * std::cos(phi), r * std::sin(phi), z};
    }
    glm::dvec3 normal3() { return {normal(), normal(), normal()}; }

private:
    std::mt19937 m_rng;
};

std::string describe(const DemoOptions& options) {
    std::string s = "demo:" + std::string(demoSceneName(options.scene)) + "?points=" + std::to_string(options.points) +
                    "&seed=" + std::to_string(options.seed);
    if (options.tetrahedra) s += "&tetrahedra=1";
    return s;
}

// ---- Halos ------------------------------------------------------------------------------------------------
// A unit box of "matter" (total mass 1, so the mean density is 1) made of three kinds of components:
//  - halos: Dehnen profiles with inner slope 1.5 (the Moore et al. 1998 cusp), rho ~ r^-1.5 (r + a)^-2.5,
//    truncated at 15 scale radii, with a uniform core inside 0.3% of the scale radius so that the
//    innermost float positions stay distinct. Their cumulative mass (r / (r + a))^1.5 inverts in closed
//    form, so sampling costs one draw per coordinate. Big halos sit on a few nodes, the others along the
//    filaments between them or scattered.
//  - filaments: Gaussian tubes (truncated at 4 sigma) between neighbouring nodes;
//  - a faint background whose density is the exponential of a few random plane waves (voids and walls).
// Points are drawn from the total mass distribution (each point picks a component by mass, then a
// position from it), so point density follows matter density as in a Lagrangian-refined AMR simulation:
// the nearest-neighbour spacing goes from ~1e-2 in the voids to ~1e-5 in the halo cores. The fields are
// evaluated at the stored (float) positions from the analytic sum over all components.

constexpr double kDehnenGamma = 1.5;
constexpr double kHaloTruncation = 15.0; // truncation radius / scale radius
constexpr double kHaloCore = 0.003;      // core radius / scale radius
constexpr double kFilamentCut = 4.0;     // truncation of the tube, in sigmas
constexpr int kNodes = 6;
constexpr int kHalos = 40;
constexpr int kWaves = 4;
constexpr double kHaloMass = 0.75, kFilamentMass = 0.15, kBackgroundMass = 0.10;

struct Halo {
    glm::dvec3 centre;
    double mass = 0;       // of the box's total 1
    double a = 0;          // scale radius
    double rt = 0, rc = 0; // truncation and core radii
    double massInside = 0; // fraction of the untruncated profile's mass inside rt
    double coreDensity = 0;
    double tvir = 0;  // K
    double vmax = 0;  // km/s
    glm::dvec3 bulk;  // km/s
    glm::dvec3 spin;  // unit rotation axis
};

struct Filament {
    glm::dvec3 a, b, dir; // dir: unit, from a to b
    double length = 0, sigma = 0, mass = 0;
    glm::dvec3 e1, e2; // unit, perpendicular to dir and each other
};

struct Wave {
    glm::dvec3 k;
    double phase = 0;
};

class HaloModel {
public:
    explicit HaloModel(Draws& draws);

    glm::dvec3 samplePosition(Draws& draws) const;
    struct Sample {
        double density, temperature;
        glm::dvec3 velocity;
    };
    Sample evaluate(const glm::dvec3& p) const;

private:
    double backgroundShape(const glm::dvec3& p) const; // exp(sum of waves), normalised to mean 1 later
    double haloProfile(const Halo& h, double r) const;  // density of a unit mass halo
    glm::dvec3 sampleHalo(const Halo& h, Draws& draws) const;
    glm::dvec3 sampleFilament(const Filament& f, Draws& draws) const;

    std::array<Wave, kWaves> m_waves;
    double m_waveAmplitude = 1.6;
    double m_backgroundNorm = 1; // density = kBackgroundMass * shape * norm
    double m_shapeMax = 1;
    std::array<glm::dvec3, kNodes> m_nodes;
    std::vector<Filament> m_filaments;
    std::vector<Halo> m_halos;
    std::vector<double> m_cumulative; // component choice: background, filaments, halos
};

HaloModel::HaloModel(Draws& draws) {
    for (Wave& w : m_waves) {
        // Wave vectors of 1 to 3 cycles per box along a random direction.
        w.k = 2.0 * kPi * draws.uniform(1.0, 3.0) * draws.direction();
        w.phase = draws.uniform(0.0, 2.0 * kPi);
    }
    m_shapeMax = std::exp(m_waveAmplitude);
    // The mean of the background shape over the box, on a 32^3 grid: the normalisation of its mass.
    double sum = 0;
    constexpr int kGrid = 32;
    for (int i = 0; i < kGrid; ++i)
        for (int j = 0; j < kGrid; ++j)
            for (int k = 0; k < kGrid; ++k)
                sum += backgroundShape(glm::dvec3(i + 0.5, j + 0.5, k + 0.5) / double(kGrid));
    m_backgroundNorm = 1.0 / (sum / (kGrid * kGrid * kGrid));

    for (glm::dvec3& n : m_nodes) n = {draws.uniform(0.2, 0.8), draws.uniform(0.2, 0.8), draws.uniform(0.2, 0.8)};

    // Each node connects to its two nearest nodes (each pair once).
    for (int i = 0; i < kNodes; ++i) {
        std::array<std::pair<double, int>, kNodes> d;
        for (int j = 0; j < kNodes; ++j) d[j] = {j == i ? 1e30 : glm::distance(m_nodes[i], m_nodes[j]), j};
        std::sort(d.begin(), d.end());
        for (int n = 0; n < 2; ++n) {
            const int j = d[n].second;
            const bool seen = std::any_of(m_filaments.begin(), m_filaments.end(), [&](const Filament& f) {
                return (f.a == m_nodes[j] && f.b == m_nodes[i]) || (f.a == m_nodes[i] && f.b == m_nodes[j]);
            });
            if (seen) continue;
            Filament f;
            f.a = m_nodes[i];
            f.b = m_nodes[j];
            f.length = glm::distance(f.a, f.b);
            f.dir = (f.b - f.a) / f.length;
            const glm::dvec3 helper = std::abs(f.dir.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
            f.e1 = glm::normalize(glm::cross(f.dir, helper));
            f.e2 = glm::cross(f.dir, f.e1);
            f.sigma = std::exp(draws.uniform(std::log(0.004), std::log(0.010)));
            m_filaments.push_back(f);
        }
    }
    double totalLength = 0;
    for (const Filament& f : m_filaments) totalLength += f.length;
    for (Filament& f : m_filaments) f.mass = kFilamentMass * f.length / totalLength;

    // Halos: the first kNodes sit on the nodes and are the heaviest; the rest lie along filaments or
    // anywhere. Relative masses are log-uniform over 2.5 decades.
    double massSum = 0;
    for (int h = 0; h < kHalos; ++h) {
        Halo halo;
        double m = std::pow(10.0, draws.uniform(-2.5, 0.0));
        if (h < kNodes) {
            halo.centre = m_nodes[h];
            m = 1.0 + 2.0 * draws.uniform();
        } else if (draws.uniform() < 0.7) {
            const Filament& f = m_filaments[static_cast<std::size_t>(draws.uniform() * m_filaments.size())];
            halo.centre = f.a + draws.uniform() * f.length * f.dir + 1.5 * f.sigma * draws.normal3();
        } else {
            halo.centre = {draws.uniform(), draws.uniform(), draws.uniform()};
        }
        halo.centre = glm::clamp(halo.centre, glm::dvec3(0.12), glm::dvec3(0.88));
        halo.mass = m;
        halo.a = 0.004 * std::cbrt(m) * std::pow(10.0, draws.uniform(-0.15, 0.15));
        halo.rt = std::min(kHaloTruncation * halo.a, 0.1); // inside the box: centres are >= 0.12 from it
        halo.rc = kHaloCore * halo.a;
        halo.tvir = 2e7 * std::pow(m / 3.0, 2.0 / 3.0);
        halo.vmax = 1200.0 * std::cbrt(m / 3.0);
        halo.bulk = 250.0 * draws.normal3();
        halo.spin = draws.direction();
        massSum += m;
        m_halos.push_back(halo);
    }
    const double g3 = 3.0 - kDehnenGamma;
    for (Halo& h : m_halos) {
        h.mass *= kHaloMass / massSum;
        h.massInside = std::pow(h.rt / (h.rt + h.a), g3);
        const double coreMass = std::pow(h.rc / (h.rc + h.a), g3) / h.massInside;
        h.coreDensity = coreMass / (4.0 / 3.0 * kPi * h.rc * h.rc * h.rc);
    }

    m_cumulative.push_back(kBackgroundMass);
    for (const Filament& f : m_filaments) m_cumulative.push_back(m_cumulative.back() + f.mass);
    for (const Halo& h : m_halos) m_cumulative.push_back(m_cumulative.back() + h.mass);
    for (double& c : m_cumulative) c /= m_cumulative.back();
}

double HaloModel::backgroundShape(const glm::dvec3& p) const {
    double s = 0;
    for (const Wave& w : m_waves) s += std::sin(glm::dot(w.k, p) + w.phase);
    return std::exp(m_waveAmplitude * s / kWaves);
}

double HaloModel::haloProfile(const Halo& h, double r) const {
    if (r >= h.rt) return 0.0;
    if (r < h.rc) return h.coreDensity;
    // Dehnen: rho(r) = (3 - g) a / (4 pi r^g (r + a)^(4 - g)) for unit mass, renormalised to the truncation.
    // With g = 1.5: r^g = r sqrt(r), (r + a)^(4 - g) = (r + a)^2 sqrt(r + a) (pow is the hot spot otherwise).
    static_assert(kDehnenGamma == 1.5);
    const double ra = r + h.a;
    return 1.5 * h.a / (4.0 * kPi * r * std::sqrt(r) * ra * ra * std::sqrt(ra)) / h.massInside;
}

glm::dvec3 HaloModel::sampleHalo(const Halo& h, Draws& draws) const {
    // M(<r) / M = (r / (r + a))^(3 - g)  =>  r = a s / (1 - s), s = u^(1 / (3 - g)).
    const double u = draws.uniform() * h.massInside;
    const double s = std::cbrt(u * u); // u^(1 / (3 - g)) for g = 1.5
    double r = h.a * s / (1.0 - s);
    if (r < h.rc) r = h.rc * std::cbrt(draws.uniform()); // the uniform core holds the same mass
    return h.centre + std::min(r, h.rt) * draws.direction();
}

glm::dvec3 HaloModel::sampleFilament(const Filament& f, Draws& draws) const {
    double x, y;
    do {
        x = draws.normal();
        y = draws.normal();
    } while (x * x + y * y > kFilamentCut * kFilamentCut);
    return f.a + draws.uniform() * f.length * f.dir + f.sigma * (x * f.e1 + y * f.e2);
}

glm::dvec3 HaloModel::samplePosition(Draws& draws) const {
    const double u = draws.uniform();
    const auto c = static_cast<std::size_t>(std::upper_bound(m_cumulative.begin(), m_cumulative.end(), u) -
                                            m_cumulative.begin());
    if (c == 0) {
        // Background by rejection against the shape's maximum (accepts about one draw in three).
        for (;;) {
            const glm::dvec3 p(draws.uniform(), draws.uniform(), draws.uniform());
            if (draws.uniform() * m_shapeMax <= backgroundShape(p)) return p;
        }
    }
    if (c <= m_filaments.size()) return sampleFilament(m_filaments[c - 1], draws);
    return sampleHalo(m_halos[std::min(c - 1 - m_filaments.size(), m_halos.size() - 1)], draws);
}

HaloModel::Sample HaloModel::evaluate(const glm::dvec3& p) const {
    // Mass-weighted mixture of the components' temperatures and velocities.
    const double bg = kBackgroundMass * m_backgroundNorm * backgroundShape(p);
    double rho = bg;
    // Intergalactic gas: T = T0 (rho / mean)^(gamma - 1) with gamma = 1.5; a large-scale flow.
    double rhoT = bg * 1e4 * std::sqrt(bg);
    glm::dvec3 rhoV = bg * 300.0 *
                      glm::dvec3(std::sin(m_waves[0].phase + 2 * kPi * p.y), std::sin(m_waves[1].phase + 2 * kPi * p.z),
                                 std::sin(m_waves[2].phase + 2 * kPi * p.x));

    for (const Filament& f : m_filaments) {
        const glm::dvec3 d = p - f.a;
        const double t = glm::dot(d, f.dir);
        if (t < 0 || t > f.length) continue;
        const double r2 = glm::dot(d, d) - t * t;
        const double cut2 = kFilamentCut * kFilamentCut * f.sigma * f.sigma;
        if (r2 > cut2) continue;
        const double norm = 1.0 - std::exp(-0.5 * kFilamentCut * kFilamentCut);
        const double rf = f.mass / f.length / (2 * kPi * f.sigma * f.sigma * norm) * std::exp(-0.5 * r2 / (f.sigma * f.sigma));
        rho += rf;
        rhoT += rf * 3e5;                                            // warm-hot gas
        rhoV += rf * 400.0 * (t < 0.5 * f.length ? -f.dir : f.dir); // flowing to the nearer node
    }

    for (const Halo& h : m_halos) {
        const glm::dvec3 d = p - h.centre;
        const double r2 = glm::dot(d, d);
        if (r2 >= h.rt * h.rt) continue;
        const double r = std::sqrt(r2);
        const double rh = h.mass * haloProfile(h, r);
        rho += rh;
        rhoT += rh * h.tvir / std::sqrt(1.0 + r / (3.0 * h.a)); // hottest in the centre
        // Rotation about the spin axis with the Hernquist-like rotation curve 2 sqrt(r a) / (r + a).
        const double vc = h.vmax * 2.0 * std::sqrt(r * h.a) / (r + h.a);
        const glm::dvec3 around = glm::cross(h.spin, d);
        const double len = glm::length(around);
        rhoV += rh * (h.bulk + (len > 0 ? vc / len : 0.0) * around);
    }
    return {rho, rhoT / rho, rhoV / rho};
}

Volume generateHalos(const DemoOptions& options) {
    Draws draws(options.seed);
    const HaloModel model(draws);
    Volume volume;
    {
        std::vector<glm::dvec3> points(options.points);
        for (glm::dvec3& p : points) p = model.samplePosition(draws);
        volume.setPositions(points);
    }
    const std::size_t n = volume.pointCount();
    std::vector<float> density(n), temperature(n), level(n);
    std::vector<double> velocity(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
        // At the stored (float) position, so that the values belong to the points as they are kept.
        const HaloModel::Sample s = model.evaluate(volume.absolutePosition(i));
        density[i] = static_cast<float>(s.density);
        temperature[i] = static_cast<float>(s.temperature);
        // The AMR level a refine-by-overdensity-8 criterion would give a cell at this density.
        level[i] = static_cast<float>(std::clamp(std::floor(std::log2(s.density) / 3.0) + 1.0, 0.0, 20.0));
        velocity[3 * i] = s.velocity.x;
        velocity[3 * i + 1] = s.velocity.y;
        velocity[3 * i + 2] = s.velocity.z;
    }
    volume.addField("density", std::move(density));
    volume.addField("temperature", std::move(temperature));
    volume.addField("amr_level", std::move(level));
    volume.addArray("velocity", 3, velocity);
    return volume;
}

// ---- Marschner-Lobb ------------------------------------------------------------------------------------
// Marschner & Lobb 1994, "An evaluation of reconstruction filters for volume rendering":
//   rho(x,y,z) = (1 - sin(pi z / 2) + alpha (1 + rho_r(sqrt(x^2 + y^2)))) / (2 (1 + alpha)),
//   rho_r(r) = cos(2 pi f_M cos(pi r / 2)), f_M = 6, alpha = 0.25, over [-1,1]^3, values in [0, 1].
// Sampled on a jittered grid: g = ceil(cbrt(N)) cells per axis, one uniformly placed point per cell, and
// the g^3 - N surplus cells (at most about 3/g of them) left empty by selection sampling, so exactly N
// points remain; the empty cells are isolated and scattered at random.

double marschnerLobb(const glm::dvec3& p) {
    constexpr double kFm = 6.0, kAlpha = 0.25;
    const double r = std::sqrt(p.x * p.x + p.y * p.y);
    const double rhoR = std::cos(2.0 * kPi * kFm * std::cos(kPi * r / 2.0));
    const double v = (1.0 - std::sin(kPi * p.z / 2.0) + kAlpha * (1.0 + rhoR)) / (2.0 * (1.0 + kAlpha));
    return std::clamp(v, 0.0, 1.0);
}

Volume generateMarschnerLobb(const DemoOptions& options) {
    Draws draws(options.seed);
    const std::size_t n = options.points;
    std::size_t g = static_cast<std::size_t>(std::cbrt(static_cast<double>(n)));
    while (g * g * g < n) ++g;
    while (g > 1 && (g - 1) * (g - 1) * (g - 1) >= n) --g;
    const std::size_t cells = g * g * g;

    std::vector<glm::dvec3> points;
    points.reserve(n);
    std::size_t needed = n;
    std::size_t remaining = cells;
    const double h = 2.0 / static_cast<double>(g);
    for (std::size_t k = 0; k < g; ++k)
        for (std::size_t j = 0; j < g; ++j)
            for (std::size_t i = 0; i < g; ++i, --remaining) {
                if (draws.uniform() * static_cast<double>(remaining) >= static_cast<double>(needed)) continue;
                --needed;
                points.emplace_back(-1.0 + h * (static_cast<double>(i) + draws.uniform()),
                                    -1.0 + h * (static_cast<double>(j) + draws.uniform()),
                                    -1.0 + h * (static_cast<double>(k) + draws.uniform()));
            }
    Volume volume;
    volume.setPositions(points);
    points = {};
    std::vector<float> values(n);
    for (std::size_t i = 0; i < n; ++i) values[i] = static_cast<float>(marschnerLobb(volume.absolutePosition(i)));
    volume.addField("marschner_lobb", std::move(values));
    return volume;
}


// ---- Boundary layer -----------------------------------------------------------------------------------
// Flow past a heated post: the disc a <= r <= R, |z| <= h around a cylinder of radius a along z, as a
// structured grid of hexahedra in (r, theta, z), periodic in theta. The radial spacing grows geometrically
// from the post's wall (first cell a quarter of the thinnest thermal layer) to the rim. The fields:
//  - potential flow past a cylinder, free stream U = 1 along +x: u_r = (1 - a^2/r^2) cos t,
//    u_t = -(1 + a^2/r^2) sin t, times a wall layer 1 - exp(-(r - a)/delta(t)) so that it is 0 at the wall;
//  - its pressure coefficient 1 - |u_potential|^2 (no layer; 1 at the stagnation point, -3 at the flanks);
//  - temperature 300 + 400 exp(-(r - a)/delta(t)): the post is at 700, the thermal layer is
//    delta(t) = delta0 (1.5 + 0.5 cos t), twice as thick downstream (t = 0) as upstream.
// Nothing random: the seed is ignored.

struct BoundaryLayerGrid {
    std::size_t nr = 4, nt = 12, nz = 2;
};

BoundaryLayerGrid boundaryLayerGrid(std::size_t points) {
    // nr : nt : nz = 1 : 3 : 1/2, so nr^3 * 3/2 points.
    BoundaryLayerGrid g;
    const double nr = std::cbrt(static_cast<double>(points) / 1.5);
    g.nr = std::max<std::size_t>(4, static_cast<std::size_t>(std::lround(nr)));
    g.nt = std::max<std::size_t>(12, 3 * g.nr);
    g.nz = std::max<std::size_t>(2, static_cast<std::size_t>(std::lround(0.5 * static_cast<double>(g.nr))));
    return g;
}

/// Radii of `n` nodes from a to R, the first step `first` (or uniform when that cannot reach R), growing by
/// a constant ratio.
std::vector<double> gradedRadii(std::size_t n, double a, double rim, double first) {
    const double span = rim - a;
    const double steps = static_cast<double>(n - 1);
    double ratio = 1.0;
    if (first * steps < span) {
        // Solve first * (q^steps - 1) / (q - 1) = span for q > 1 by bisection.
        double lo = 1.0, hi = 2.0;
        auto reach = [&](double q) { return first * (std::pow(q, steps) - 1.0) / (q - 1.0); };
        while (reach(hi) < span) hi *= 2.0;
        for (int i = 0; i < 200; ++i) {
            const double mid = 0.5 * (lo + hi);
            (reach(mid) < span ? lo : hi) = mid;
        }
        ratio = 0.5 * (lo + hi);
    } else {
        first = span / steps;
    }
    std::vector<double> r(n);
    double step = first, at = a;
    for (std::size_t i = 0; i < n; ++i) {
        r[i] = at;
        at += step;
        step *= ratio;
    }
    r.back() = rim;
    return r;
}

Volume generateBoundaryLayer(const DemoOptions& options) {
    constexpr double kA = 0.25, kRim = 1.0, kHalfHeight = 0.2, kDelta0 = 0.005;
    const BoundaryLayerGrid g = boundaryLayerGrid(options.points);
    const std::vector<double> radii = gradedRadii(g.nr, kA, kRim, kDelta0 / 4.0);
    auto node = [&](std::size_t i, std::size_t j, std::size_t k) {
        return static_cast<std::uint32_t>((k * g.nt + j) * g.nr + i);
    };
    const std::size_t n = g.nr * g.nt * g.nz;
    Volume volume;
    volume.setPositions(n, [&](std::size_t p) {
        const std::size_t i = p % g.nr, j = (p / g.nr) % g.nt, k = p / (g.nr * g.nt);
        const double t = 2.0 * kPi * static_cast<double>(j) / static_cast<double>(g.nt);
        const double z = -kHalfHeight + 2.0 * kHalfHeight * static_cast<double>(k) / static_cast<double>(g.nz - 1);
        return glm::dvec3(radii[i] * std::cos(t), radii[i] * std::sin(t), z);
    });
    std::vector<float> temperature(n), speed(n), pressure(n);
    for (std::size_t p = 0; p < n; ++p) {
        const glm::dvec3 x = volume.absolutePosition(p); // the stored (float) position
        const double r = std::max(kA, std::hypot(x.x, x.y));
        const double t = std::atan2(x.y, x.x);
        const double delta = kDelta0 * (1.5 + 0.5 * std::cos(t));
        const double wall = std::exp(-(r - kA) / delta);
        const double q = kA * kA / (r * r);
        const double ur = (1.0 - q) * std::cos(t), ut = -(1.0 + q) * std::sin(t);
        const double potential2 = ur * ur + ut * ut;
        temperature[p] = static_cast<float>(300.0 + 400.0 * wall);
        speed[p] = static_cast<float>(std::sqrt(potential2) * (1.0 - wall));
        pressure[p] = static_cast<float>(1.0 - potential2);
    }
    volume.addField("temperature", std::move(temperature));
    volume.addField("speed", std::move(speed));
    volume.addField("pressure", std::move(pressure));

    // Hexahedra in VTK's order: the face at k counter-clockwise seen from +z (r, then theta), then the face
    // at k + 1. Theta wraps around.
    volume.cells.types.reserve((g.nr - 1) * g.nt * (g.nz - 1));
    for (std::size_t k = 0; k + 1 < g.nz; ++k)
        for (std::size_t j = 0; j < g.nt; ++j) {
            const std::size_t j1 = (j + 1) % g.nt;
            for (std::size_t i = 0; i + 1 < g.nr; ++i) {
                const std::array<std::uint32_t, 8> c{node(i, j, k),      node(i + 1, j, k),      node(i + 1, j1, k),
                                                     node(i, j1, k),     node(i, j, k + 1),      node(i + 1, j, k + 1),
                                                     node(i + 1, j1, k + 1), node(i, j1, k + 1)};
                volume.cells.add(CellType::Hexahedron, c);
            }
        }
    return volume;
}

} // namespace

std::optional<DemoScene> demoSceneFromName(std::string_view name) {
    if (name == "halos") return DemoScene::Halos;
    if (name == "marschner-lobb") return DemoScene::MarschnerLobb;
    if (name == "boundary-layer") return DemoScene::BoundaryLayer;
    return std::nullopt;
}

std::string_view demoSceneName(DemoScene scene) {
    switch (scene) {
    case DemoScene::Halos: return "halos";
    case DemoScene::MarschnerLobb: return "marschner-lobb";
    case DemoScene::BoundaryLayer: return "boundary-layer";
    }
    return "unknown";
}

DemoOptions demoOptionsFromDescription(std::string_view description, const DemoOptions& defaults) {
    DemoOptions options = defaults;
    const std::size_t query = description.find('?');
    const std::string_view name = description.substr(0, query);
    const auto scene = demoSceneFromName(name);
    if (!scene)
        throw RangeError("unknown demo scene '" + std::string(name) + "': expected " + std::string(kDemoSceneNames));
    options.scene = *scene;
    if (query == std::string_view::npos) return options;
    std::string_view rest = description.substr(query + 1);
    while (!rest.empty()) {
        const std::size_t amp = rest.find('&');
        const std::string_view pair = rest.substr(0, amp);
        rest = amp == std::string_view::npos ? std::string_view{} : rest.substr(amp + 1);
        const std::size_t eq = pair.find('=');
        const std::string_view key = pair.substr(0, eq);
        const std::string_view text = eq == std::string_view::npos ? std::string_view{} : pair.substr(eq + 1);
        auto number = [&](std::uint64_t lo, std::uint64_t hi) {
            std::uint64_t value = 0;
            const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
            if (text.empty() || error != std::errc{} || end != text.data() + text.size() || value < lo || value > hi)
                throw RangeError("demo scene option '" + std::string(pair) + "': expected " + std::string(key) +
                                 "=N with N a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                 "]");
            return value;
        };
        if (key == "points") options.points = static_cast<std::size_t>(number(kMinPoints, kMaxPoints));
        else if (key == "seed") options.seed = static_cast<std::uint32_t>(number(0, 0xffffffffu));
        else if (key == "tetrahedra") options.tetrahedra = number(0, 1) == 1;
        else
            throw RangeError("demo scene option '" + std::string(pair) +
                             "': expected points=N, seed=N or tetrahedra=0|1");
    }
    return options;
}

Volume generateDemoScene(const DemoOptions& options) {
    if (options.points < kMinPoints || options.points > kMaxPoints)
        throw RangeError("demo scene points " + std::to_string(options.points) + " outside [4, 10^8]");
    Volume volume = [&] {
        switch (options.scene) {
        case DemoScene::Halos: return generateHalos(options);
        case DemoScene::MarschnerLobb: return generateMarschnerLobb(options);
        case DemoScene::BoundaryLayer: return generateBoundaryLayer(options);
        }
        throw RangeError("unknown demo scene");
    }();
    volume.sourcePath = describe(options);
    volume.format = "Slabcast demo scene";
    if (options.tetrahedra && volume.cells.types.empty()) {
        const Tetrahedra tets = delaunayTetrahedra(volume.positions);
        volume.cells.types.reserve(tets.cells.size());
        volume.cells.offsets.reserve(tets.cells.size() + 1);
        volume.cells.connectivity.reserve(4 * tets.cells.size());
        for (const auto& c : tets.cells) volume.cells.add(CellType::Tetra, c);
        if (tets.duplicatePoints > 0)
            volume.warnings.push_back(std::to_string(tets.duplicatePoints) +
                                      " points duplicate another exactly and belong to no tetrahedron");
    }
    volume.finalize();
    return volume;
}

} // namespace slabcast
