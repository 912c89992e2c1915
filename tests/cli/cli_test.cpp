// SPDX-License-Identifier: BSD-3-Clause
#include "cli/cli.h"
#include "test_support.h"

#include <sstream>

using namespace slabcast;

namespace {

struct Result {
    int code;
    std::string out, err;
};

Result runCli(std::vector<std::string> args) {
    std::ostringstream out, err;
    const int code = cli::run(args, out, err);
    return {code, out.str(), err.str()};
}

} // namespace

TEST(Cli, UsageAndUnknownCommand) {
    EXPECT_EQ(runCli({}).code, cli::kExitBadInput);
    const Result help = runCli({"help"});
    EXPECT_EQ(help.code, 0);
    EXPECT_NE(help.out.find("info FILE"), std::string::npos);
    const Result bad = runCli({"frobnicate"});
    EXPECT_EQ(bad.code, cli::kExitBadInput);
    EXPECT_NE(bad.err.find("unknown command 'frobnicate'"), std::string::npos);
    EXPECT_EQ(runCli({"info", "a", "--bogus"}).code, cli::kExitBadInput);
}

TEST(Cli, InfoOnBadInputExitsTwoWithTheMessage) {
    const auto dir = test::scratchDir();
    const auto empty = test::writeFile(dir / "empty.vtu", "");
    const Result r = runCli({"info", empty.string()});
    EXPECT_EQ(r.code, cli::kExitBadInput);
    EXPECT_NE(r.err.find("empty.vtu: the file is empty"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());
}

TEST(Cli, GenerateThenInfoRoundTrip) {
    const auto dir = test::scratchDir();
    const std::string out = (dir / "ml.vtu").string();
    const Result g = runCli({"generate", "--scene", "marschner-lobb", "--points", "5000", "--tets", "-o", out});
    ASSERT_EQ(g.code, 0) << g.err;
    const Result info = runCli({"info", out, "--json"});
    ASSERT_EQ(info.code, 0) << info.err;
    EXPECT_NE(info.out.find("\"points\": 5000"), std::string::npos) << info.out;
    EXPECT_NE(info.out.find("\"tetra\": "), std::string::npos) << info.out;
    EXPECT_NE(info.out.find("marschner_lobb"), std::string::npos) << info.out;
    EXPECT_EQ(runCli({"generate", "--scene", "nope", "-o", out}).code, cli::kExitBadInput);
    EXPECT_EQ(runCli({"generate", "--points", "3", "-o", out}).code, cli::kExitBadInput);
    EXPECT_EQ(runCli({"generate", "--points", "many", "-o", out}).code, cli::kExitBadInput);
}

TEST(Cli, InfoOnRealFiles) {
    SLABCAST_REQUIRE_DATA(post, "post/post.vtk");
    const Result r = runCli({"info", post.string()});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("Points:   2,288"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("tetra 8,750"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("Pressure"), std::string::npos) << r.out;
}
