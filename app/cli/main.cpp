// SPDX-License-Identifier: BSD-3-Clause
// slabcast-cli: the headless client of the same core the workbench uses.
#include "cli/cli.h"
#include "data/memory_budget.h"

#include <iostream>
#include <string>
#include <vector>

int main(int argc, char** argv) {
    slabcast::tuneAllocatorForLongSessions(); // before any thread starts
    std::vector<std::string> args(argv + 1, argv + argc);
    return slabcast::cli::run(args, std::cout, std::cerr);
}
