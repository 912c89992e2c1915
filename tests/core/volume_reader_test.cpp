// SPDX-License-Identifier: BSD-3-Clause
// Format sniffing and the errors every format shares (empty, directory, garbage).
#include "data/error.h"
#include "io/volume_reader.h"
#include "test_support.h"

using namespace slabcast;

namespace {

std::optional<FileFormat> sniff(std::string_view content, const char* name = "f.dat") {
    return sniffFormat(FileBuffer::fromBytes(name, std::vector<std::byte>(
                                                        reinterpret_cast<const std::byte*>(content.data()),
                                                        reinterpret_cast<const std::byte*>(content.data()) +
                                                            content.size())));
}

std::string readError(const std::filesystem::path& path) {
    try {
        (void)readVolume(path);
    } catch (const IoError& e) {
        return e.what();
    }
    return "no error";
}

} // namespace

TEST(Sniff, FromContentNotExtension) {
    EXPECT_EQ(sniff("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\">", "a.txt"), FileFormat::VtkXml);
    EXPECT_EQ(sniff("\xEF\xBB\xBF  <VTKFile type=\"ImageData\">"), FileFormat::VtkXml);
    EXPECT_EQ(sniff("# vtk DataFile Version 3.0\nx\nASCII\n", "a.vtu"), FileFormat::LegacyVtk);
    EXPECT_EQ(sniff("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n"), FileFormat::Gmsh);
    EXPECT_EQ(sniff("x,y,z,density\n0,0,0,1\n", "a.vtk"), FileFormat::PointList);
    EXPECT_EQ(sniff("# comment\n\"X\" \"Y\" \"Z\" \"T\"\n0 0 0 1\n"), FileFormat::PointList);
    EXPECT_EQ(sniff("Points:0,Points:1,Points:2,p\n"), FileFormat::PointList);
    EXPECT_EQ(sniff("hello world\n"), std::nullopt);
    EXPECT_EQ(sniff("a,b,c\n1,2,3\n"), std::nullopt);
}

TEST(ReadVolume, EmptyFileDirectoryAndGarbage) {
    const auto dir = test::scratchDir();
    const auto empty = test::writeFile(dir / "empty.vtu", "");
    EXPECT_NE(readError(empty).find("empty.vtu: the file is empty"), std::string::npos) << readError(empty);
    EXPECT_NE(readError(dir).find("is a directory"), std::string::npos) << readError(dir);
    EXPECT_NE(readError(dir / "missing.vtk").find("missing.vtk: no such file"), std::string::npos);
    const auto garbage = test::writeFile(dir / "garbage.vtu", std::string("\x01\x02\x03 not a mesh", 15));
    const std::string m = readError(garbage);
    EXPECT_NE(m.find("garbage.vtu: at byte 0: unrecognised content"), std::string::npos) << m;
}

TEST(ReadVolume, DamagedPlot3dGridGetsThePlot3dMessage) {
    // PLOT3D has no magic word: a damaged grid is recognised by its name and gets the reader's precise error.
    const auto dir = test::scratchDir();
    const auto grid = test::writeFile(dir / "wingxyz.bin", std::string("\x0c\x00\x00\x00\x05\x00", 6));
    const std::string m = readError(grid);
    EXPECT_NE(m.find("wingxyz.bin: at byte"), std::string::npos) << m;
    EXPECT_EQ(m.find("unrecognised content"), std::string::npos) << m;
}

TEST(ReadVolume, KnownContainersWeCannotReadSayWhatTheyAre) {
    const auto dir = test::scratchDir();
    const auto exodus = test::writeFile(dir / "reactor.ex2", std::string("CDF\x01\x00\x00\x00\x00", 8));
    EXPECT_NE(readError(exodus).find("Exodus II (netCDF classic) files are not supported yet"), std::string::npos)
        << readError(exodus);
    const auto hdf = test::writeFile(dir / "grid.cpu0000", std::string("\x89HDF\r\n\x1a\n\0\0\0\0", 12));
    EXPECT_NE(readError(hdf).find("HDF5 files are not supported on their own"), std::string::npos) << readError(hdf);
}

TEST(ReadVolume, RealExodusFileIsRefusedClearly) {
    SLABCAST_REQUIRE_DATA(path, "disk_out_ref/disk_out_ref.ex2");
    EXPECT_NE(readError(path).find("Exodus II"), std::string::npos) << readError(path);
}
