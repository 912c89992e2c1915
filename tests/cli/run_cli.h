// SPDX-License-Identifier: BSD-3-Clause
// Runs slabcast-cli in-process for the CLI tests.
#pragma once

#include "cli/cli.h"

#include <sstream>
#include <string>
#include <vector>

namespace slabcast::test {

struct CliResult {
    int code;
    std::string out, err;
};

inline CliResult runCli(std::vector<std::string> args) {
    std::ostringstream out, err;
    const int code = cli::run(args, out, err);
    return {code, out.str(), err.str()};
}

} // namespace slabcast::test
