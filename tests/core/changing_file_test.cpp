// SPDX-License-Identifier: BSD-3-Clause
// Issue 10, faults survived: a data file truncated, or replaced by another, while it is being read. Every read
// ends with the whole old data, the whole new data, or an error naming the file — never a crash, a hang or a
// volume made of both. The volume's changes come at fixed points inside the read (a read hook after each
// chunk), so they meet the read whatever the machine's speed; then each case runs at many random moments (the
// reads are milliseconds long), which may fall before, inside or after the read.
#include "data/error.h"
#include "demo/demo_scenes.h"
#include "hierarchy/hierarchy.h"
#include "hierarchy/hierarchy_file.h"
#include "io/file_buffer.h"
#include "io/volume_reader.h"
#include "io/vtk_xml_writer.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

using namespace slabcast;

namespace {

Volume scene(std::size_t points, std::uint32_t seed) {
    DemoOptions o;
    o.scene = DemoScene::Halos;
    o.points = points;
    o.seed = seed;
    return generateDemoScene(o);
}

/// Runs `read` while another thread applies `change` to the file after a random delay in [0, maxDelay).
template <typename Read, typename Change>
void raceOnce(std::mt19937& rng, std::chrono::microseconds maxDelay, Read&& read, Change&& change) {
    const auto delay = std::chrono::microseconds(std::uniform_int_distribution<long>(0, maxDelay.count() - 1)(rng));
    std::thread changer([&] {
        std::this_thread::sleep_for(delay);
        change();
    });
    read();
    changer.join();
}

/// How long reading the file's bytes takes (the window in which a change can meet the read), at least 200 us.
std::chrono::microseconds rawReadTime(const std::filesystem::path& path) {
    std::vector<char> bytes(std::size_t(std::filesystem::file_size(path)));
    const auto t0 = std::chrono::steady_clock::now();
    std::ifstream(path, std::ios::binary).read(bytes.data(), std::streamsize(bytes.size()));
    const auto t = std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0);
    return std::max(t, std::chrono::microseconds(200));
}

} // namespace

// Truncated to a third after chunk k of the read: refused, naming the file, for every k (before or after the
// read passed the third). Replaced after chunk k by renaming another file over it: the read keeps the file it
// opened, so it gives the whole old data.
TEST(ChangingFile, VolumeTruncatedOrReplacedAtAFixedPointOfTheRead) {
    const auto dir = test::scratchDir();
    const Volume a = scene(100'000, 1), b = scene(70'000, 2);
    const auto pathA = dir / "a.vtu", pathB = dir / "b.vtu", target = dir / "data.vtu", fresh = dir / "fresh.vtu";
    writeVtkXml(a, pathA);
    writeVtkXml(b, pathB);
    constexpr std::size_t kChunk = 64 * 1024;
    const std::size_t chunks = std::size_t(std::filesystem::file_size(pathA)) / kChunk;
    ASSERT_GE(chunks, 8u);
    int changes = 0;
    for (const std::size_t k : {std::size_t{1}, std::size_t{2}, chunks / 3, chunks / 2, chunks - 1}) {
        for (const bool truncate : {true, false}) {
            std::filesystem::copy_file(pathA, target, std::filesystem::copy_options::overwrite_existing);
            if (!truncate) std::filesystem::copy_file(pathB, fresh, std::filesystem::copy_options::overwrite_existing);
            bool changed = false;
            setFileReadHookForTesting([&](const std::filesystem::path& p, std::size_t bytes) {
                if (changed || p != target || bytes < k * kChunk) return;
                changed = true;
                if (truncate) std::filesystem::resize_file(target, std::filesystem::file_size(target) / 3);
                else std::filesystem::rename(fresh, target);
            });
            const std::string what = std::string(truncate ? "truncated" : "replaced") + " after chunk " +
                                     std::to_string(k) + " of " + std::to_string(chunks);
            try {
                const Volume v = readVolume(target);
                EXPECT_FALSE(truncate) << what << ": read " << v.pointCount() << " points";
                EXPECT_EQ(v.pointCount(), a.pointCount()) << what;
                if (v.pointCount() == a.pointCount()) {
                    EXPECT_EQ(v.positions, a.positions) << what;
                }
            } catch (const Error& e) {
                EXPECT_TRUE(truncate) << what << ": " << e.what();
                EXPECT_NE(std::string(e.what()).find("data.vtu"), std::string::npos) << what << ": " << e.what();
            }
            setFileReadHookForTesting({});
            EXPECT_TRUE(changed) << what;
            changes += changed;
        }
    }
    EXPECT_EQ(changes, 10);
}

TEST(ChangingFile, VolumeTruncatedOrReplacedWhileItIsRead) {
    const auto dir = test::scratchDir();
    const Volume a = scene(100'000, 1), b = scene(70'000, 2);
    const auto pathA = dir / "a.vtu", pathB = dir / "b.vtu", target = dir / "data.vtu";
    writeVtkXml(a, pathA);
    writeVtkXml(b, pathB);
    // The changes are spread over the time it takes to read the bytes (twice that, so that some come after).
    const auto window = 2 * rawReadTime(pathA);
    const auto fresh = dir / "fresh.vtu";

    std::mt19937 rng(10);
    int whole = 0, other = 0, errors = 0;
    for (int i = 0; i < 60; ++i) {
        std::filesystem::copy_file(pathA, target, std::filesystem::copy_options::overwrite_existing);
        const bool truncate = i % 2 == 0;
        if (!truncate) std::filesystem::copy_file(pathB, fresh, std::filesystem::copy_options::overwrite_existing);
        raceOnce(
            rng, window,
            [&] {
                try {
                    const Volume v = readVolume(target);
                    if (v.pointCount() == a.pointCount()) ++whole;
                    else if (v.pointCount() == b.pointCount()) ++other;
                    else ADD_FAILURE() << "a volume of " << v.pointCount() << " points is neither file";
                } catch (const Error& e) {
                    ++errors;
                    EXPECT_NE(std::string(e.what()).find("data.vtu"), std::string::npos) << e.what();
                }
            },
            [&] {
                if (truncate) {
                    std::filesystem::resize_file(target, std::filesystem::file_size(target) / 3);
                } else { // an editor's save or a simulation's output step: a new file renamed over the old one
                    std::filesystem::rename(fresh, target);
                }
            });
    }
    EXPECT_EQ(whole + other + errors, 60);
    std::printf("60 reads raced: %d whole, %d the replacement, %d refused with the file named\n", whole, other, errors);
}

TEST(ChangingFile, HierarchyTruncatedWhileItLoads) {
    const auto dir = test::scratchDir();
    const Hierarchy h = buildHierarchy(scene(60'000, 3));
    const auto original = dir / "h.slabh", target = dir / "loading.slabh";
    writeHierarchy(original, h, {"halos", 0, 0});
    const auto size = std::filesystem::file_size(original);
    const auto window = 2 * rawReadTime(original);
    std::mt19937 rng(11);
    int complete = 0, truncated = 0, errors = 0;
    for (int i = 0; i < 40; ++i) {
        std::filesystem::copy_file(original, target, std::filesystem::copy_options::overwrite_existing);
        const auto cut = std::uniform_int_distribution<std::uintmax_t>(0, size - 1)(rng);
        raceOnce(
            rng, window,
            [&] {
                try {
                    const Hierarchy got = readHierarchy(target);
                    EXPECT_TRUE(got.isValid());
                    if (got.warnings.empty()) {
                        ++complete;
                        EXPECT_EQ(got.levels.front()->pointCount(), h.levels.front()->pointCount());
                    } else {
                        ++truncated; // the complete coarse levels, and a warning naming what is missing
                        EXPECT_NE(got.warnings.front().find("loading.slabh"), std::string::npos);
                    }
                } catch (const Error& e) {
                    ++errors;
                    EXPECT_NE(std::string(e.what()).find("loading.slabh"), std::string::npos) << e.what();
                }
            },
            [&] { std::filesystem::resize_file(target, cut); });
    }
    EXPECT_EQ(complete + truncated + errors, 40);
    std::printf("40 loads raced: %d complete, %d truncated with a warning, %d refused\n", complete, truncated, errors);
}
