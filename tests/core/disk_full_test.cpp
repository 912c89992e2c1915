// SPDX-License-Identifier: BSD-3-Clause
// A full disk while saving: every writer that goes through writeFileAtomically (sessions, hierarchies, VTK XML,
// presets) gives a clear error naming the file, leaves no partial or temporary file, and keeps the previous
// file intact. The full disk is a file-size limit (RLIMIT_FSIZE), which works for root and in containers where
// a small tmpfs cannot be mounted.
#include "data/error.h"
#include "demo/demo_scenes.h"
#include "hierarchy/hierarchy.h"
#include "hierarchy/hierarchy_file.h"
#include "io/vtk_xml_writer.h"
#include "model/preset_export.h"
#include "model/session.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <csignal>
#include <functional>

#include <sys/resource.h>

namespace slabcast {
namespace {

std::size_t entries(const std::filesystem::path& dir) {
    std::size_t n = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir))
        ++n;
    return n;
}

// Runs `write` with files limited to `limit` bytes; returns the IoError's message ("" when it did not throw).
std::string withFullDisk(std::size_t limit, const std::function<void()>& write) {
    rlimit saved{};
    if (::getrlimit(RLIMIT_FSIZE, &saved) != 0) return "getrlimit failed";
    auto* handler = std::signal(SIGXFSZ, SIG_IGN);
    rlimit limited = saved;
    limited.rlim_cur = limit;
    ::setrlimit(RLIMIT_FSIZE, &limited);
    std::string message;
    try {
        write();
    } catch (const IoError& e) {
        message = e.what();
    }
    ::setrlimit(RLIMIT_FSIZE, &saved);
    std::signal(SIGXFSZ, handler);
    return message;
}

void expectKept(const std::filesystem::path& dir, const std::filesystem::path& path, const std::string& before,
                const std::string& message) {
    EXPECT_FALSE(message.empty()) << "the write must fail";
    EXPECT_NE(message.find(path.filename().string()), std::string::npos) << message;
    EXPECT_EQ(test::readFileBytes(path), before) << "the previous file is intact";
    EXPECT_EQ(entries(dir), 1u) << "no temporary file is left";
}

TEST(DiskFull, SavingASessionKeepsThePreviousOne) {
    const auto dir = test::scratchDir();
    DemoOptions d;
    d.points = 500;
    Session s = defaultSession(generateDemoScene(d), 0);
    s.dataFile = dir / "data.vtu";
    const auto path = dir / "view.slabcast";
    saveSession(path, s);
    const std::string before = test::readFileBytes(path);
    s.transferFunction.name = std::string(200000, 'x'); // far over the limit
    expectKept(dir, path, before, withFullDisk(16384, [&] { saveSession(path, s); }));
}

TEST(DiskFull, WritingAHierarchyOrAVtuKeepsThePreviousFile) {
    const auto dir = test::scratchDir();
    DemoOptions d;
    d.points = 20000;
    const Volume v = generateDemoScene(d);
    const auto slabh = dir / "h.slabh";
    test::writeFile(slabh, "previous hierarchy");
    const Hierarchy h = buildHierarchy(v);
    expectKept(dir, slabh, "previous hierarchy", withFullDisk(65536, [&] { writeHierarchy(slabh, h, {}); }));
    std::filesystem::remove(slabh);
    const auto vtu = dir / "h.vtu";
    test::writeFile(vtu, "previous vtu");
    expectKept(dir, vtu, "previous vtu", withFullDisk(65536, [&] { writeVtkXml(v, vtu, {}); }));
}

TEST(DiskFull, ExportingPresetsNamesTheFile) {
    const auto dir = test::scratchDir();
    DemoOptions d;
    d.points = 500;
    Session s = defaultSession(generateDemoScene(d), 0);
    s.dataFile = dir / "data.vtu";
    const std::string message = withFullDisk(64, [&] { exportPresets(s, PresetTarget::OSPRay, dir, "view"); });
    EXPECT_NE(message.find("view_ospray.json"), std::string::npos) << message;
    EXPECT_EQ(entries(dir), 0u);
}

} // namespace
} // namespace slabcast
