// SPDX-License-Identifier: BSD-3-Clause
// Allocations sized by input or by a request check the memory first (issue 10): what is available, the
// refusal messages (file, offset, needed, available), and the real limit in a child under RLIMIT_AS.
#include "data/error.h"
#include "data/memory_budget.h"
#include "demo/demo_scenes.h"
#include "hierarchy/hierarchy.h"
#include "hierarchy/hierarchy_file.h"
#include "io/volume_reader.h"
#include "render/cpu_compositor.h"
#include "render/frame_export.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace slabcast {
namespace {

using test::scratchDir;
using test::MemoryLimit;
using test::writeFile;

constexpr std::uint64_t kGiB = std::uint64_t{1} << 30;
constexpr std::uint64_t kMiB = std::uint64_t{1} << 20;

std::string readError(const std::filesystem::path& path) {
    try {
        (void)readVolume(path);
    } catch (const IoError& e) {
        return e.what();
    }
    return "(no error)";
}

// A legacy VTK file whose header claims `points` points (followed by one point only).
std::filesystem::path hugeHeaderFile(const std::filesystem::path& path, std::uint64_t points) {
    return writeFile(path, "# vtk DataFile Version 3.0\nhuge\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS " +
                                              std::to_string(points) + " float\n0 0 0\n");
}

TEST(MemoryBudget, FormatsBytesAndCounts) {
    EXPECT_EQ(formatBytes(0), "0 bytes");
    EXPECT_EQ(formatBytes(512), "512 bytes");
    EXPECT_EQ(formatBytes(1536), "1.5 KiB");
    EXPECT_EQ(formatBytes(1024 * 1024 - 1), "1.0 MiB");
    EXPECT_EQ(formatBytes(24 * kGiB), "24.0 GiB");
    EXPECT_EQ(formatBytes(std::uint64_t(7.8 * double(kGiB))), "7.8 GiB");
    EXPECT_EQ(formatBytes(36000000000000ull), "32.7 TiB");
    EXPECT_EQ(formatCount(0), "0");
    EXPECT_EQ(formatCount(999), "999");
    EXPECT_EQ(formatCount(1000), "1,000");
    EXPECT_EQ(formatCount(1000000000000ull), "1,000,000,000,000");
    EXPECT_EQ(saturatingMultiply(std::uint64_t(1) << 40, std::uint64_t(1) << 40), UINT64_MAX);
    EXPECT_EQ(saturatingAdd(UINT64_MAX - 1, 5), UINT64_MAX);
}

TEST(MemoryBudget, RealAvailabilityIsPositiveAndAtMostMemAvailable) {
    const AvailableMemory m = availableMemory();
    EXPECT_GT(m.bytes, 0u);
    std::ifstream meminfo("/proc/meminfo");
    std::string key;
    std::uint64_t kb = 0;
    while (meminfo >> key >> kb)
        if (key == "MemAvailable:") break;
    if (key == "MemAvailable:") {
        EXPECT_LE(m.bytes, kb * 1024 + 64 * kMiB); // it moves between the two reads
    }
}

TEST(MemoryBudget, TheHookReplacesTheAvailableMemory) {
    {
        MemoryLimit limit(123456);
        EXPECT_EQ(availableMemory().bytes, 123456u);
        EXPECT_EQ(availableMemory().limitedBy, "test limit");
        EXPECT_FALSE(memoryShortfall(123456, "for it"));
        const auto message = memoryShortfall(123457, "for it");
        ASSERT_TRUE(message);
        EXPECT_EQ(*message, "not enough memory for it: 120.6 KiB needed, 120.6 KiB available (test limit)");
        EXPECT_THROW(requireMemory(200000, "for it"), Error);
    }
    EXPECT_NE(availableMemory().limitedBy, "test limit");
}

TEST(MemoryBudget, PointEstimateNamesPointsAndFields) {
    MemoryLimit limit(std::uint64_t(7.8 * double(kGiB)));
    const auto message = pointMemoryShortfall(1000000000, 5);
    ASSERT_TRUE(message);
    // 36 + 4 x 5 bytes a point.
    EXPECT_EQ(*message, "not enough memory for 1,000,000,000 points with 5 fields: 52.2 GiB needed, 7.8 GiB "
                        "available (test limit)");
    EXPECT_FALSE(pointMemoryShortfall(1000000, 5));
}

TEST(MemoryBudget, RealFileIsRefusedUnderATinyLimitAndReadWithout) {
    SLABCAST_REQUIRE_DATA(path, "fire_ug/fire_ug.vtu");
    {
        MemoryLimit limit(64 * 1024);
        const std::string m = readError(path);
        EXPECT_NE(m.find(path.string() + ": not enough memory to read the file: "), std::string::npos) << m;
        EXPECT_NE(m.find(" needed, 64.0 KiB available (test limit)"), std::string::npos) << m;
    }
    EXPECT_EQ(readVolume(path).pointCount(), 12323u);
}

TEST(MemoryBudget, TrillionPointHeaderSaysNeededAndAvailable) {
    const auto path = hugeHeaderFile(scratchDir() / "trillion.vtk", 1000000000000ull);
    {
        MemoryLimit limit(8 * kGiB);
        const std::string m = readError(path);
        EXPECT_NE(m.find(path.string() + ": line 5: POINTS 1000000000000: not enough memory for "
                                         "1,000,000,000,000 points: 32.7 TiB needed, 8.0 GiB available"),
                  std::string::npos)
            << m;
    }
    // The real figures: no machine here has 33 TiB.
    const std::string m = readError(path);
    EXPECT_NE(m.find("32.7 TiB needed, "), std::string::npos) << m;
    EXPECT_NE(m.find(" available"), std::string::npos) << m;
}

TEST(MemoryBudget, OtherReadersCheckTheirHeaderCounts) {
    MemoryLimit limit(1 * kMiB);
    // Gmsh 2.x: 100,000 nodes claimed, so the file-size check would speak otherwise too; memory comes first.
    const auto dir = scratchDir();
    const auto msh = writeFile(dir / "many_nodes.msh",
                               "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n100000\n1 0 0 0\n$EndNodes\n");
    std::string m = readError(msh);
    EXPECT_NE(m.find("many_nodes.msh: line 5: 100000 nodes: not enough memory for 100,000 points"), std::string::npos)
        << m;
    const auto vtu = writeFile(dir / "many_points.vtu",
                               "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\">\n<PolyData>\n"
                               "<Piece NumberOfPoints=\"1000000\">\n<PointData><DataArray type=\"Float32\" "
                               "Name=\"rho\" format=\"ascii\">1</DataArray></PointData>\n</Piece>\n</PolyData>\n"
                               "</VTKFile>\n");
    m = readError(vtu);
    EXPECT_NE(m.find("not enough memory for 1,000,000 points with 1 field: 38.1 MiB needed, 1.0 MiB available"),
              std::string::npos)
        << m;
}

TEST(MemoryBudget, HierarchyBuildIsRefusedUnderALimit) {
    DemoOptions d;
    d.points = 20000;
    Volume v = generateDemoScene(d);
    v.sourcePath = "halos.vtu";
    {
        MemoryLimit limit(4 * kMiB);
        try {
            (void)buildHierarchy(v);
            FAIL() << "built under 4 MiB";
        } catch (const Error& e) {
            const std::string m = e.what();
            EXPECT_NE(m.find("halos.vtu: not enough memory to build the hierarchy of 20,000 points: "), std::string::npos)
                << m;
            EXPECT_NE(m.find("needed, 4.0 MiB available"), std::string::npos) << m;
        }
    }
    {
        MemoryLimit limit(64 * kMiB); // 20,000 points at about 700 bytes each fit
        EXPECT_GT(buildHierarchy(v).levelCount(), 1u);
    }
}

TEST(MemoryBudget, HierarchyFileIsRefusedBeforeItsBlocks) {
    DemoOptions d;
    d.points = 20000;
    HierarchyOptions options;
    options.threads = 1;
    const Hierarchy h = buildHierarchy(generateDemoScene(d), options);
    const auto path = scratchDir() / "budget.slabh";
    writeHierarchy(path, h, {"halos.vtu", 0, 0});
    {
        MemoryLimit limit(64 * 1024);
        try {
            (void)readHierarchy(path);
            FAIL() << "read under 64 KiB";
        } catch (const IoError& e) {
            const std::string m = e.what();
            EXPECT_NE(m.find("budget.slabh: at byte "), std::string::npos) << m;
            EXPECT_NE(m.find("not enough memory for " + std::to_string(h.levelCount()) + " levels of up to 20,000 points"),
                      std::string::npos)
                << m;
            EXPECT_NE(m.find("needed, 64.0 KiB available"), std::string::npos) << m;
        }
    }
    EXPECT_EQ(readHierarchy(path).levels[0]->pointCount(), h.levels[0]->pointCount());
}

TEST(MemoryBudget, LargeExportIsRefusedBeforeRendering) {
    DemoOptions d;
    d.points = 2000;
    auto volume = std::make_shared<const Volume>(generateDemoScene(d));
    FramePipeline pipeline;
    pipeline.setVolume(volume);
    CpuCompositor cpu;
    cpu.setTransferTable(std::make_shared<const TransferTable>(TransferFunction::ramp(0, 1, 0.5)));
    const Camera camera = Camera::isometric(volume->bounds(), Projection::Orthographic);
    const auto path = scratchDir() / "budget.exr";
    std::filesystem::remove(path);
    MemoryLimit limit(64 * kMiB);
    try {
        (void)exportFrameExr(pipeline, cpu, camera, 8192, 8192, path);
        FAIL() << "exported under 64 MiB";
    } catch (const Error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("budget.exr: not enough memory for a 8192 x 8192 frame in bands of "), std::string::npos) << m;
        EXPECT_NE(m.find("needed, 64.0 MiB available"), std::string::npos) << m;
    }
    EXPECT_FALSE(std::filesystem::exists(path));
    EXPECT_THROW(renderFrame(pipeline, cpu, camera, 8192, 8192), Error); // 1 GiB in one image
    // A small frame still renders under the same limit.
    EXPECT_EQ(renderFrame(pipeline, cpu, camera, 64, 64).width(), 64);
}

// The real path, no hook: a child process under RLIMIT_AS sees the address-space limit as the available
// memory, refuses a header that needs more and still reads a small real file.
TEST(MemoryBudget, AddressSpaceLimitIsTheAvailableMemoryInAChild) {
    const auto dir = scratchDir();
    const auto huge = hugeHeaderFile(dir / "hundred_million.vtk", 100000000); // 3.4 GiB
    const auto small = hugeHeaderFile(dir / "one_point.vtk", 1);
    // The limit's headroom must be the tightest of the limits whatever the machine has free: 512 MiB, or
    // half of what is available when that is less.
    const std::uint64_t headroom = std::min<std::uint64_t>(512 * kMiB, availableMemory().bytes / 2);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
        std::ifstream statm("/proc/self/statm");
        std::uint64_t pages = 0;
        statm >> pages;
        const std::uint64_t used = pages * std::uint64_t(sysconf(_SC_PAGESIZE));
        const rlimit r{used + headroom, used + headroom};
        if (setrlimit(RLIMIT_AS, &r) != 0) _exit(10);
        const AvailableMemory m = availableMemory();
        if (m.limitedBy != "address-space limit" || m.bytes > headroom) _exit(11);
        const std::string message = readError(huge);
        if (message.find("100,000,000 points: 3.4 GiB needed, ") == std::string::npos) {
            std::fprintf(stderr, "child: %s\n", message.c_str());
            _exit(12);
        }
        if (message.find(" available (address-space limit)") == std::string::npos) _exit(13);
        try {
            if (readVolume(small).pointCount() != 1) _exit(14);
        } catch (...) {
            _exit(15);
        }
        _exit(0);
    }
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0) << "10 setrlimit, 11 limit not seen, 12-13 message, 14-15 small file";
}

} // namespace
} // namespace slabcast
