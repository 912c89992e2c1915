// SPDX-License-Identifier: BSD-3-Clause
#include "io/text_scanner.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>

namespace slabcast {

namespace {

bool equalsIgnoreCase(std::string_view a, std::string_view b) {
    return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
               return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
           });
}

} // namespace

std::string quotedToken(std::string_view token) {
    constexpr std::size_t kMax = 40;
    std::string out(token.substr(0, kMax));
    for (char& c : out)
        if (!std::isprint(static_cast<unsigned char>(c))) c = '?';
    return "'" + out + (token.size() > kMax ? "...'" : "'");
}

TextScanner::TextScanner(std::filesystem::path path, std::string_view text, std::size_t startOffset,
                         std::uint64_t firstLine)
    : m_path(std::move(path)), m_text(text), m_pos(std::min(startOffset, text.size())), m_line(firstLine),
      m_tokenLine(firstLine) {}

bool TextScanner::isSeparator(char c) const {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v' ||
           (!m_separators.empty() && m_separators.find(c) != std::string_view::npos);
}

void TextScanner::skipSeparators() {
    while (m_pos < m_text.size() && isSeparator(m_text[m_pos])) {
        if (m_text[m_pos] == '\n') ++m_line;
        ++m_pos;
    }
}

bool TextScanner::atEnd() {
    skipSeparators();
    return m_pos >= m_text.size();
}

std::optional<std::string_view> TextScanner::next() {
    skipSeparators();
    if (m_pos >= m_text.size()) return std::nullopt;
    const std::size_t start = m_pos;
    while (m_pos < m_text.size() && !isSeparator(m_text[m_pos])) ++m_pos;
    m_tokenLine = m_line;
    return m_text.substr(start, m_pos - start);
}

std::string_view TextScanner::expectToken(std::string_view what) {
    auto token = next();
    if (!token) fail("expected " + std::string(what) + ", found the end of the file");
    return *token;
}

void TextScanner::expectWord(std::string_view word) {
    auto token = expectToken(word);
    if (!equalsIgnoreCase(token, word))
        failAt(m_tokenLine, "expected '" + std::string(word) + "', found " + quotedToken(token));
}

std::optional<double> TextScanner::parseDouble(std::string_view token) {
    if (!token.empty() && token.front() == '+') token.remove_prefix(1);
    if (token.empty()) return std::nullopt;
    double value = 0.0;
    auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec == std::errc::result_out_of_range) {
        // Denormal or overflowing literals: keep the nearest representable value rather than failing.
        value = std::strtod(std::string(token).c_str(), nullptr);
        return value;
    }
    if (ec == std::errc() && ptr == token.data() + token.size()) return value;
    // Fortran writes exponents as D or d.
    if (token.find_first_of("dD") != std::string_view::npos) {
        std::string copy(token);
        std::replace_if(copy.begin(), copy.end(), [](char c) { return c == 'd' || c == 'D'; }, 'e');
        auto [p2, ec2] = std::from_chars(copy.data(), copy.data() + copy.size(), value);
        if (ec2 == std::errc() && p2 == copy.data() + copy.size()) return value;
    }
    return std::nullopt;
}

std::optional<std::int64_t> TextScanner::parseInt(std::string_view token) {
    if (!token.empty() && token.front() == '+') token.remove_prefix(1);
    std::int64_t value = 0;
    auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec == std::errc() && ptr == token.data() + token.size() && !token.empty()) return value;
    return std::nullopt;
}

double TextScanner::nextDouble(std::string_view what) {
    auto token = expectToken(what);
    auto value = parseDouble(token);
    if (!value) failAt(m_tokenLine, "expected " + std::string(what) + " (a number), found " + quotedToken(token));
    return *value;
}

std::int64_t TextScanner::nextInt(std::string_view what) {
    auto token = expectToken(what);
    auto value = parseInt(token);
    if (!value) failAt(m_tokenLine, "expected " + std::string(what) + " (an integer), found " + quotedToken(token));
    return *value;
}

std::int64_t TextScanner::nextInt(std::string_view what, std::int64_t lo, std::int64_t hi) {
    const std::int64_t value = nextInt(what);
    if (value < lo || value > hi)
        failAt(m_tokenLine, "expected " + std::string(what) + " in [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "], found " + std::to_string(value));
    return value;
}

std::string_view TextScanner::restOfLine() {
    const std::size_t start = m_pos;
    while (m_pos < m_text.size() && m_text[m_pos] != '\n') ++m_pos;
    std::string_view line = m_text.substr(start, m_pos - start);
    if (m_pos < m_text.size()) {
        ++m_pos;
        ++m_line;
    }
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return line;
}

void TextScanner::fail(const std::string& message) const { failAt(m_line, message); }

void TextScanner::failAt(std::uint64_t line, const std::string& message) const {
    throw IoError::atLine(m_path, line, message);
}

} // namespace slabcast
