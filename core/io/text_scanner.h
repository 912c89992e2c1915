// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "data/error.h"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace slabcast {

/// A token for an error message: quoted, at most 40 characters, unprintable bytes shown as '?'.
std::string quotedToken(std::string_view token);

/// Whitespace-separated tokens of a text (or of the text part of a file) with line numbers for errors.
/// Every failure throws IoError "PATH: line N: expected WHAT, found 'TOKEN'".
class TextScanner {
public:
    TextScanner(std::filesystem::path path, std::string_view text, std::size_t startOffset = 0,
                std::uint64_t firstLine = 1);

    /// Next token, or nullopt at the end. Tokens are separated by spaces, tabs, CR and LF, and, when
    /// `separators` is set, by those characters too (e.g. ",").
    std::optional<std::string_view> next();
    /// Next token; throws "expected WHAT, found end of file" at the end.
    std::string_view expectToken(std::string_view what);
    /// Next token must equal `word` (case-insensitive).
    void expectWord(std::string_view word);

    double nextDouble(std::string_view what);
    std::int64_t nextInt(std::string_view what);
    /// An integer in [lo, hi]; larger counts from a header are refused before anything is allocated.
    std::int64_t nextInt(std::string_view what, std::int64_t lo, std::int64_t hi);

    /// The rest of the current line (without the newline) and moves to the next line.
    std::string_view restOfLine();
    /// Skips to the beginning of the next line.
    void skipLine() { (void)restOfLine(); }
    bool atEnd();

    void setSeparators(std::string_view separators) { m_separators = separators; }

    std::uint64_t line() const { return m_line; }
    std::size_t offset() const { return m_pos; } ///< byte offset in the text
    std::size_t remainingBytes() const { return m_text.size() - m_pos; }
    const std::filesystem::path& path() const { return m_path; }
    [[noreturn]] void fail(const std::string& message) const;
    [[noreturn]] void failAt(std::uint64_t line, const std::string& message) const;

    /// Parses a whole token as a number (from_chars; accepts "nan", "inf", a leading '+', Fortran 'D'
    /// exponents). Returns nullopt when the token is not a number.
    static std::optional<double> parseDouble(std::string_view token);
    static std::optional<std::int64_t> parseInt(std::string_view token);

private:
    bool isSeparator(char c) const;
    void skipSeparators();

    std::filesystem::path m_path;
    std::string_view m_text;
    std::size_t m_pos;
    std::uint64_t m_line;
    std::uint64_t m_tokenLine; ///< line of the last token returned
    std::string_view m_separators;
};

} // namespace slabcast
