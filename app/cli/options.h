// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/error.h"
#include "io/text_scanner.h"

#include <algorithm>
#include <cstdint>
#include <initializer_list>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace slabcast::cli {

/// Options of one command: flags ("--json"), valued options ("--points 10") and positional arguments.
struct Parsed {
    std::map<std::string, std::string> values;
    std::vector<std::string> flags;
    std::vector<std::string> positional;

    bool has(const std::string& flag) const {
        return std::find(flags.begin(), flags.end(), flag) != flags.end();
    }
    std::optional<std::string> value(const std::string& key) const {
        auto it = values.find(key);
        return it == values.end() ? std::nullopt : std::optional(it->second);
    }
};

class UsageError : public Error {
public:
    using Error::Error;
};

inline Parsed parse(std::span<const std::string> args, std::initializer_list<std::string_view> valued,
             std::initializer_list<std::string_view> flags) {
    Parsed p;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        if (a.size() > 1 && a[0] == '-') {
            if (std::find(valued.begin(), valued.end(), a) != valued.end()) {
                if (i + 1 >= args.size()) throw UsageError("option " + a + " needs a value");
                p.values[a] = args[++i];
            } else if (std::find(flags.begin(), flags.end(), a) != flags.end()) {
                p.flags.push_back(a);
            } else {
                throw UsageError("unknown option " + a);
            }
        } else {
            p.positional.push_back(a);
        }
    }
    return p;
}

inline std::int64_t integerOption(const Parsed& p, const std::string& key, std::int64_t fallback, std::int64_t lo,
                           std::int64_t hi) {
    auto text = p.value(key);
    if (!text) return fallback;
    auto v = TextScanner::parseInt(*text);
    if (!v) throw UsageError("option " + key + " expects an integer, got '" + *text + "'");
    if (*v < lo || *v > hi)
        throw RangeError("option " + key + " " + *text + " outside [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "]");
    return *v;
}

} // namespace slabcast::cli
