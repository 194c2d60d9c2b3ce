// libFuzzer target for the command language: each line of the input through parse_command, and
// the whole input through parse_script. Bad commands must surface as InputError. Every command
// that parses must come back unchanged from its canonical text: parse_command(to_string(c)) == c
// (the contract in core/command.h); and a script line must parse to the same command on its own.
// Anything else -- a crash, another exception, a sanitizer report, a failed round trip -- is a bug.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "semcage/core/command.h"
#include "semcage/core/error.h"

namespace {

// The text in double quotes, C-escaped, so odd bytes show in the report.
std::string escaped(std::string_view t) {
  std::string out = "\"";
  for (const char ch : t) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\')
      out += '\\', out += ch;
    else if (c >= 32 && c < 127)
      out += ch;
    else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    }
  }
  return out + "\"";
}

void print_command(const char* label, const semcage::Command& c) {
  std::fprintf(stderr,
               "  %s: kind %d target %d point %d part %s level %d value %.17g automatic %d "
               "a (%.17g %.17g %.17g) b (%.17g %.17g %.17g) save %d path %s view %d\n",
               label, static_cast<int>(c.kind), static_cast<int>(c.target), c.point, escaped(c.part).c_str(), c.level,
               c.value, c.automatic ? 1 : 0, c.a(0), c.a(1), c.a(2), c.b(0), c.b(1), c.b(2), static_cast<int>(c.save),
               escaped(c.path).c_str(), static_cast<int>(c.view));
}

// parse_command(to_string(c)) must give c back.
void check_round_trip(const semcage::Command& c, std::string_view from) {
  const std::string text = semcage::to_string(c);
  try {
    const semcage::Command back = semcage::parse_command(text, "to_string");
    if (back == c) return;
    std::fprintf(stderr, "fuzz_command: parse_command(to_string(c)) != c\n  input:     %s\n  to_string: %s\n",
                 escaped(from).c_str(), escaped(text).c_str());
    print_command("c   ", c);
    print_command("back", back);
  } catch (const semcage::InputError& e) {
    std::fprintf(stderr, "fuzz_command: to_string(c) does not parse\n  input:     %s\n  to_string: %s\n  %s\n",
                 escaped(from).c_str(), escaped(text).c_str(), e.what());
    print_command("c", c);
  }
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);

  // Lines as std::getline (and so parse_script) sees them.
  std::vector<std::string_view> lines;
  for (std::size_t b = 0; b < input.size();) {
    const std::size_t e = std::min(input.find('\n', b), input.size());
    lines.emplace_back(input.data() + b, e - b);
    b = e + 1;
  }

  for (std::size_t n = 0; n < lines.size(); ++n) {
    try {
      const semcage::Command c = semcage::parse_command(lines[n], "fuzz", n + 1);
      check_round_trip(c, lines[n]);
    } catch (const semcage::InputError&) {}
  }

  std::vector<semcage::ScriptLine> script;
  try {
    std::istringstream in(input);
    script = semcage::parse_script(in, "fuzz.script");
  } catch (const semcage::InputError&) {
    return 0;
  }
  std::size_t previous = 0;
  for (const semcage::ScriptLine& s : script) {
    if (s.line <= previous || s.line > lines.size()) {
      std::fprintf(stderr, "fuzz_command: parse_script gave line %zu after line %zu (%zu lines)\n", s.line, previous,
                   lines.size());
      std::abort();
    }
    previous = s.line;
    // The script's command for a line is the one parse_command gives for that line.
    const std::string_view text = lines[s.line - 1];
    bool same = false;
    try {
      same = semcage::parse_command(text, "fuzz", s.line) == s.command;
    } catch (const semcage::InputError&) {}
    if (!same) {
      std::fprintf(stderr, "fuzz_command: parse_script and parse_command disagree on line %zu: %s\n", s.line,
                   escaped(text).c_str());
      std::abort();
    }
    check_round_trip(s.command, text);
  }
  return 0;
}
