// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/memory_budget.h"

#include <glm/vec2.hpp>
#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace slabcast::test {

/// A raw mt19937 draw in [0, 1), mapped by our own code: identical on every standard library (the
/// distributions of <random> are not).
inline double unit(std::mt19937& rng) { return static_cast<double>(rng()) / 4294967296.0; }

/// `n` points uniform in the unit square, the same for a seed everywhere.
inline std::vector<glm::vec2> randomPoints(std::size_t n, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::vector<glm::vec2> pts(n);
    for (auto& p : pts)
        p = {static_cast<float>(unit(rng)), static_cast<float>(unit(rng))};
    return pts;
}

/// 0, 1, ..., n - 1 as values: each vertex's value names it.
inline std::vector<float> indexValues(std::size_t n) {
    std::vector<float> v(n);
    for (std::size_t i = 0; i < n; ++i)
        v[i] = static_cast<float>(i);
    return v;
}

/// A file of ../shared/data, or an empty path when the data folder does not have it.
inline std::filesystem::path sharedData(std::string_view relative) {
    const std::filesystem::path p = std::filesystem::path(SLABCAST_SHARED_DATA) / relative;
    return std::filesystem::exists(p) ? p : std::filesystem::path();
}

/// Declares `var` as the path of a shared data file, or skips the test with a clear message.
#define SLABCAST_REQUIRE_DATA(var, relative)                                                              \
    const std::filesystem::path var = ::slabcast::test::sharedData(relative);                          \
    if (!var.empty()) {                                                                               \
    } else                                                                                            \
        GTEST_SKIP() << "real data " << (relative) << " not found under " SLABCAST_SHARED_DATA

/// setAvailableMemoryForTesting() for one scope: a tiny limit to see a refusal, or UINT64_MAX so that a test
/// of a later check (file size, index range) does not meet the memory check first on a smaller machine.
struct MemoryLimit {
    explicit MemoryLimit(std::uint64_t bytes) { ::slabcast::setAvailableMemoryForTesting(bytes); }
    ~MemoryLimit() { ::slabcast::setAvailableMemoryForTesting(std::nullopt); }
    MemoryLimit(const MemoryLimit&) = delete;
    MemoryLimit& operator=(const MemoryLimit&) = delete;
};
inline constexpr std::uint64_t kUnlimitedMemory = ~std::uint64_t{0};

/// A fresh scratch folder for the running test.
inline std::filesystem::path scratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::filesystem::path dir = std::filesystem::path(SLABCAST_TEST_TMP) /
                                (std::string(info->test_suite_name()) + "." + info->name());
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

inline std::filesystem::path writeFile(const std::filesystem::path& path, std::string_view bytes) {
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return path;
}

inline std::string readFileBytes(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

} // namespace slabcast::test
