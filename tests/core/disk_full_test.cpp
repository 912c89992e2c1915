// SPDX-License-Identifier: BSD-3-Clause
// A full disk, or a folder we may not write to, while saving: every writer that goes through
// writeFileAtomically (sessions, hierarchies, VTK XML, presets, EXR frames) gives a clear error naming the file,
// leaves no partial or temporary file, and keeps the previous file intact. The full disk is a file-size limit
// (RLIMIT_FSIZE), which works for root and in containers where a small tmpfs cannot be mounted; permission
// denied is a read-only folder, written by a child process that drops to the user "nobody" when the tests run
// as root (root ignores folder permissions).
#include "data/error.h"
#include "demo/demo_scenes.h"
#include "hierarchy/hierarchy.h"
#include "hierarchy/hierarchy_file.h"
#include "io/exr_writer.h"
#include "io/vtk_xml_writer.h"
#include "model/preset_export.h"
#include "model/session.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <csignal>
#include <functional>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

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

constexpr const char* kCannotDropRoot = "(root cannot become nobody here)";

// Runs `write` in a child process that may not write to `dir` (made read-only; a root child becomes "nobody");
// returns the IoError's message ("" when it did not throw, "(other exception)" for any other).
std::string withoutPermission(const std::filesystem::path& dir, const std::function<void()>& write) {
    namespace fs = std::filesystem;
    fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                             fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
    int pipeFds[2];
    if (::pipe(pipeFds) != 0) return "pipe failed";
    const pid_t child = ::fork();
    if (child == 0) {
        ::close(pipeFds[0]);
        if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(3);
        std::string message;
        try {
            write();
        } catch (const IoError& e) {
            message = e.what();
        } catch (...) {
            message = "(other exception)";
        }
        [[maybe_unused]] const auto n = ::write(pipeFds[1], message.data(), message.size());
        ::_exit(0);
    }
    ::close(pipeFds[1]);
    std::string message;
    char buffer[4096];
    for (ssize_t n; (n = ::read(pipeFds[0], buffer, sizeof buffer)) > 0;) message.append(buffer, std::size_t(n));
    ::close(pipeFds[0]);
    int status = 0;
    ::waitpid(child, &status, 0);
    fs::permissions(dir, fs::perms::owner_all);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 3) return kCannotDropRoot;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return "child failed with status " + std::to_string(status);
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

TEST(PermissionDenied, SavingASessionAHierarchyAFrameOrPresetsKeepsThePreviousFiles) {
    const auto dir = test::scratchDir();
    DemoOptions d;
    d.points = 2000;
    const Volume v = generateDemoScene(d);
    Session s = defaultSession(v, 0);
    s.dataFile = dir / "data.vtu";

    const auto session = dir / "view.slabcast";
    saveSession(session, s);
    const std::string sessionBefore = test::readFileBytes(session);
    std::string message = withoutPermission(dir, [&] { saveSession(session, s); });
    if (message == kCannotDropRoot) GTEST_SKIP() << "running as root without the right to switch to nobody";
    EXPECT_NE(message.find("ermission denied"), std::string::npos) << message;
    expectKept(dir, session, sessionBefore, message);
    std::filesystem::remove(session);

    const auto slabh = dir / "h.slabh";
    test::writeFile(slabh, "previous hierarchy");
    const Hierarchy h = buildHierarchy(v);
    expectKept(dir, slabh, "previous hierarchy", withoutPermission(dir, [&] { writeHierarchy(slabh, h, {}); }));
    std::filesystem::remove(slabh);

    const auto exr = dir / "frame.exr";
    test::writeFile(exr, "previous frame");
    ImageRgba image(16, 16);
    expectKept(dir, exr, "previous frame", withoutPermission(dir, [&] { writeExr(exr, image); }));
    std::filesystem::remove(exr);

    message = withoutPermission(dir, [&] { exportPresets(s, PresetTarget::ParaView, dir, "view"); });
    EXPECT_NE(message.find("view"), std::string::npos) << message;
    EXPECT_EQ(entries(dir), 0u);
}

} // namespace
} // namespace slabcast
