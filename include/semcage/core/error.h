#pragma once
// Errors that come from the user's input (files, scripts, commands), as opposed to programmer
// errors, which are asserts. Every message names where the problem is: "file:line: what".

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace semcage {

/// Bad input: a file, a script line or a command the user gave. `where()` is "file:line" (or just
/// "file" when no line applies); `what()` is the whole message, "file:line: detail".
class InputError : public std::runtime_error {
public:
  InputError(std::string file, std::size_t line, const std::string& detail)
      : std::runtime_error(format(file, line, detail)), file_(std::move(file)), line_(line), detail_(detail) {}
  InputError(std::string file, const std::string& detail) : InputError(std::move(file), 0, detail) {}

  const std::string& file() const { return file_; }      ///< as given ("<input>" in what() when empty)
  std::size_t line() const { return line_; }             ///< 1-based; 0 when no line applies
  const std::string& detail() const { return detail_; }  ///< the message without "file:line: "

private:
  static std::string format(const std::string& file, std::size_t line, const std::string& detail) {
    std::string s = file.empty() ? std::string("<input>") : file;
    if (line > 0) s += ":" + std::to_string(line);
    return s + ": " + detail;
  }
  std::string file_;
  std::size_t line_;
  std::string detail_;
};

/// A value from the user's input, quoted for an error message: "'tok'", control bytes escaped
/// as \xNN (UTF-8 is kept: tags may be non-English), long values shortened, so the message
/// stays one readable line.
inline std::string quote(std::string_view t) {
  constexpr std::size_t kMax = 40;
  static constexpr char hex[] = "0123456789abcdef";
  std::string out = "'";
  for (std::size_t i = 0; i < t.size() && i < kMax; ++i) {
    const auto c = static_cast<unsigned char>(t[i]);
    if (c >= 32 && c != 127) {
      out += static_cast<char>(c);
    } else {
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  if (t.size() > kMax) out += "...";
  return out + "'";
}

}  // namespace semcage
