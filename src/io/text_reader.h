#pragma once
// Small helpers shared by the text readers: whole-stream loading, line splitting with 1-based line
// numbers, and strict number parsing (std::from_chars: no locale, no silent partial parses).

#include <cstddef>
#include <cstdint>
#include <istream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "semcage/core/error.h"

namespace semcage::io {

/// Reads the rest of `in` into a string. Throws InputError(name) when the stream fails.
std::string read_all(std::istream& in, const std::string& name);

/// Refuses what cannot be a text format's file, naming it: UTF-16 or UTF-32 text (by its byte order
/// mark: "save it as UTF-8"), and, unless `binary_allowed`, a NUL byte (binary data; the line
/// is named). Text readers call it before reading lines, which would make such a file an empty mesh.
void require_text(std::string_view text, const std::string& name, bool binary_allowed = false);

/// The offset of the first byte that breaks UTF-8 (a stray continuation byte, a truncated or
/// overlong sequence, a surrogate, a code point past U+10FFFF, or the bytes 0xC0, 0xC1, 0xF5-0xFF),
/// or nullopt when `text` is well-formed UTF-8.
std::optional<std::size_t> invalid_utf8_offset(std::string_view text);

/// Iterates over the lines of a buffer, stripping "\r\n" / "\n". line_number() is 1-based and
/// refers to the line last returned by next().
class LineCursor {
public:
  /// A UTF-8 byte order mark (some Windows editors write one) is skipped: it is no part of the
  /// first keyword ("\xEF\xBB\xBFv" was an unknown OBJ keyword, and the first vertex went).
  /// Only text is read by lines; binary data (.scw) keeps every byte.
  explicit LineCursor(std::string_view text) : text_(text), pos_(text.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0) {}
  bool next(std::string_view& line);
  std::size_t line_number() const { return line_; }
  std::size_t offset() const { return pos_; }  ///< byte offset just past the last line returned
  std::size_t remaining_bytes() const { return text_.size() - pos_; }

private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t line_ = 0;
};

/// Splits on spaces and tabs; empty tokens are dropped.
std::vector<std::string_view> split_whitespace(std::string_view s);
std::string_view trim(std::string_view s);

/// Strict parses: the whole token must be a number. Doubles must also be finite.
std::optional<double> parse_double(std::string_view token);
std::optional<std::int64_t> parse_int(std::string_view token);

using semcage::quote;  ///< see core/error.h

}  // namespace semcage::io
