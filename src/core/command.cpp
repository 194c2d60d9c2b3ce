#include "semcage/core/command.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iterator>
#include <sstream>

#include "semcage/core/error.h"

namespace semcage {
namespace {

struct Token {
  std::string text;
  bool quoted = false;
};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

class Parser {
public:
  Parser(std::string_view text, const std::string& source, std::size_t line) : source_(source), line_(line) {
    if (const auto hash = find_comment(text); hash != std::string_view::npos) text = text.substr(0, hash);
    rest_ = text;
    std::size_t i = 0;
    while (i < text.size()) {
      while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
      if (i >= text.size()) break;
      Token t;
      if (text[i] == '"') {
        // Inside quotes, \" is a quote and \\ a backslash; any other backslash is itself.
        const auto open = i++;
        bool closed = false;
        while (i < text.size()) {
          if (text[i] == '\\' && i + 1 < text.size() && (text[i + 1] == '"' || text[i + 1] == '\\')) {
            t.text += text[i + 1];
            i += 2;
          } else if (text[i] == '"') {
            closed = true;
            ++i;
            break;
          } else {
            t.text += text[i++];
          }
        }
        if (!closed) fail("unterminated quote in " + std::string(text.substr(open)));
        t.quoted = true;
      } else {
        const auto b = i;
        while (i < text.size() && !std::isspace(static_cast<unsigned char>(text[i]))) ++i;
        t.text = std::string(text.substr(b, i - b));
      }
      starts_.push_back(t.quoted ? i : i - t.text.size());
      tokens_.push_back(std::move(t));
    }
  }

  bool empty() const { return tokens_.empty(); }
  bool done() const { return pos_ >= tokens_.size(); }
  std::string peek_word() const { return done() ? "" : lower(tokens_[pos_].text); }
  std::string word(const char* expected) {
    if (done()) fail(std::string("expected ") + expected);
    return lower(tokens_[pos_++].text);
  }
  bool accept(const char* w) {
    if (!done() && !tokens_[pos_].quoted && lower(tokens_[pos_].text) == w) {
      ++pos_;
      return true;
    }
    return false;
  }
  double number(const char* what) {
    if (done()) fail(std::string("expected ") + what);
    const std::string& t = tokens_[pos_].text;
    double v = 0.0;
    const char* b = t.data() + (t.size() && t[0] == '+' ? 1 : 0);
    const auto [p, ec] = std::from_chars(b, t.data() + t.size(), v);
    if (ec != std::errc() || p != t.data() + t.size() || !std::isfinite(v))
      fail(std::string("expected ") + what + ", got '" + t + "'");
    ++pos_;
    return v;
  }
  int integer(const char* what) {
    const std::string t = done() ? "" : tokens_[pos_].text;
    const double v = number(what);
    if (v != std::floor(v) || std::abs(v) > 1e9) fail(std::string("expected ") + what + ", got '" + t + "'");
    return static_cast<int>(v);
  }
  Eigen::Vector3d vector3(const char* what) {
    Eigen::Vector3d v;
    for (int k = 0; k < 3; ++k) v(k) = number(what);
    return v;
  }
  /// A part reference: one quoted token, or every remaining bare word joined by single spaces,
  /// stopping at `stop` (e.g. nothing) -- names such as Index finger need no quotes.
  std::string name(const char* what) {
    if (done()) fail(std::string("expected ") + what);
    if (tokens_[pos_].quoted) return tokens_[pos_++].text;
    std::string out;
    while (!done() && !tokens_[pos_].quoted) out += (out.empty() ? "" : " ") + tokens_[pos_++].text;
    return out;
  }
  std::string rest(const char* what) {
    if (done()) fail(std::string("expected ") + what);
    if (tokens_[pos_].quoted) return tokens_[pos_++].text;
    std::string out = std::string(rest_.substr(starts_[pos_]));
    pos_ = tokens_.size();
    while (!out.empty() && std::isspace(static_cast<unsigned char>(out.back()))) out.pop_back();
    return out;
  }
  void finish() {
    if (!done()) fail("unexpected '" + tokens_[pos_].text + "' at the end of the command");
  }
  [[noreturn]] void fail(const std::string& detail) const { throw InputError(source_, line_, detail); }

private:
  static std::size_t find_comment(std::string_view t) {
    bool in_quote = false;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (in_quote && t[i] == '\\' && i + 1 < t.size()) {
        ++i;  // an escaped character inside quotes
        continue;
      }
      if (t[i] == '"' && (in_quote || i == 0 || std::isspace(static_cast<unsigned char>(t[i - 1]))))
        in_quote = !in_quote;
      if (t[i] != '#' || in_quote) continue;
      // '#' opens a comment at the start of the line or as its own word ("# note"); glued to a
      // word ("#7") it is a part index.
      const bool line_start = t.find_first_not_of(" \t") == i;
      const bool word_start = i > 0 && std::isspace(static_cast<unsigned char>(t[i - 1]));
      const bool alone = i + 1 == t.size() || std::isspace(static_cast<unsigned char>(t[i + 1]));
      if (line_start || (word_start && alone)) return i;
    }
    return std::string_view::npos;
  }
  std::string_view rest_;
  std::vector<Token> tokens_;
  std::vector<std::size_t> starts_;
  std::size_t pos_ = 0;
  const std::string& source_;
  std::size_t line_;
};

constexpr const char* kCommands =
    "select, discard, level, next level, previous level, threshold, translate, rotate, scale, "
    "stretch, undo, redo, reset, save, hide, show, stop";

void parse_target(Parser& p, Command& c) {
  if (p.done()) {
    c.target = Target::Hovered;
  } else if (p.accept("point")) {
    c.target = Target::Point;
    c.point = p.integer("a control point index");
    if (c.point < 0) p.fail("control point index must be >= 0, got " + std::to_string(c.point));
  } else if (p.accept("part")) {
    c.target = Target::Part;
    c.part = p.name("a part name");
  } else if (p.accept("all")) {
    c.target = Target::All;
  } else {
    p.fail("expected 'point N', 'part NAME' or 'all' after the verb, got '" + p.peek_word() + "'");
  }
}

Command parse(Parser& p) {
  Command c;
  const std::string verb = p.word("a command");
  if (verb == "select" || verb == "discard") {
    c.kind = verb == "select" ? CommandKind::Select : CommandKind::Discard;
    parse_target(p, c);
  } else if (verb == "level") {
    c.kind = CommandKind::Level;
    c.level = p.integer("a level number");
    if (c.level < 0) p.fail("level must be >= 0, got " + std::to_string(c.level));
  } else if (verb == "next" || verb == "previous") {
    c.kind = verb == "next" ? CommandKind::NextLevel : CommandKind::PreviousLevel;
    if (!p.accept("level")) p.fail("expected '" + verb + " level'");
  } else if (verb == "threshold") {
    c.kind = CommandKind::Threshold;
    if (p.accept("auto"))
      c.automatic = true;
    else {
      c.value = p.number("a threshold in [0, 1] or 'auto'");
      if (c.value < 0.0 || c.value > 1.0) p.fail("threshold must be in [0, 1], got " + std::to_string(c.value));
    }
    if (p.accept("part")) {
      c.target = Target::Part;
      c.part = p.name("a part name");
    } else {
      c.target = Target::All;
    }
  } else if (verb == "translate") {
    c.kind = CommandKind::Translate;
    c.a = p.vector3("three numbers dx dy dz");
  } else if (verb == "rotate") {
    c.kind = CommandKind::Rotate;
    c.a = p.vector3("six numbers: the start axis a_s and the end axis a_e");
    c.b = p.vector3("six numbers: the start axis a_s and the end axis a_e");
    if (c.a.norm() == 0.0 || c.b.norm() == 0.0) p.fail("rotation axes must be non-zero");
  } else if (verb == "scale" || verb == "stretch") {
    c.kind = verb == "scale" ? CommandKind::Scale : CommandKind::Stretch;
    c.value = p.number("a scale factor");
    if (!(c.value > 0.0)) p.fail("scale factor must be > 0, got " + std::to_string(c.value));
    if (c.kind == CommandKind::Stretch) {
      c.a = p.vector3("a scale factor then an axis ax ay az");
      if (c.a.norm() == 0.0) p.fail("stretch axis must be non-zero");
    }
    c.target = p.accept("selection") ? Target::Selection : Target::Model;
    if (c.target == Target::Model) p.accept("model");
  } else if (verb == "undo") {
    c.kind = CommandKind::Undo;
  } else if (verb == "redo") {
    c.kind = CommandKind::Redo;
  } else if (verb == "reset") {
    c.kind = CommandKind::Reset;
  } else if (verb == "save") {
    c.kind = CommandKind::Save;
    if (p.accept("cage"))
      c.save = SaveWhat::Cage;
    else if (p.accept("annotations"))
      c.save = SaveWhat::Annotations;
    else if (p.accept("weights"))
      c.save = SaveWhat::Weights;
    else if (p.accept("morph"))
      c.save = SaveWhat::Morph;
    else if (p.accept("mesh")) {
      c.save = SaveWhat::Mesh;
      if (p.accept("and")) {
        if (!p.accept("cage")) p.fail("expected 'save mesh and cage FILE'");
        c.save = SaveWhat::MeshAndCage;
      }
    }
    c.path = p.rest("a file name");
  } else if (verb == "hide" || verb == "show") {
    c.kind = verb == "hide" ? CommandKind::Hide : CommandKind::Show;
    if (p.accept("cage"))
      c.view = ViewItem::Cage;
    else if (p.accept("control")) {
      if (!p.accept("points")) p.fail("expected 'control points'");
      c.view = ViewItem::ControlPoints;
    } else if (p.accept("points"))
      c.view = ViewItem::ControlPoints;
    else if (p.accept("texture") || p.accept("textures"))
      c.view = ViewItem::Texture;
    else
      p.fail("expected 'cage', 'control points' or 'texture' after '" + verb + "'");
  } else if (verb == "stop") {
    c.kind = CommandKind::Stop;
  } else {
    p.fail("unknown command '" + verb + "'; commands are: " + kCommands);
  }
  p.finish();
  return c;
}

std::string num(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string vec(const Eigen::Vector3d& v) { return num(v(0)) + " " + num(v(1)) + " " + num(v(2)); }

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

Command parse_command(std::string_view text, const std::string& source, std::size_t line) {
  Parser p(text, source, line);
  if (p.empty()) p.fail("empty command");
  return parse(p);
}

std::vector<ScriptLine> parse_script(std::istream& in, const std::string& source) {
  std::vector<ScriptLine> out;
  std::string text;
  for (std::size_t n = 1; std::getline(in, text); ++n) {
    Parser p(text, source, n);
    if (p.empty()) continue;
    out.push_back({n, parse(p)});
  }
  return out;
}

std::string to_string(const Command& c) {
  auto target = [&]() -> std::string {
    switch (c.target) {
      case Target::Hovered:
        return "";
      case Target::Point:
        return " point " + std::to_string(c.point);
      case Target::Part:
        return " part " + quoted(c.part);
      case Target::All:
        return " all";
      default:
        return "";
    }
  };
  switch (c.kind) {
    case CommandKind::Select:
      return "select" + target();
    case CommandKind::Discard:
      return "discard" + target();
    case CommandKind::Level:
      return "level " + std::to_string(c.level);
    case CommandKind::NextLevel:
      return "next level";
    case CommandKind::PreviousLevel:
      return "previous level";
    case CommandKind::Threshold:
      return "threshold " + (c.automatic ? std::string("auto") : num(c.value)) +
             (c.target == Target::Part ? " part " + quoted(c.part) : "");
    case CommandKind::Translate:
      return "translate " + vec(c.a);
    case CommandKind::Rotate:
      return "rotate " + vec(c.a) + "  " + vec(c.b);
    case CommandKind::Scale:
      return "scale " + num(c.value) + (c.target == Target::Selection ? " selection" : "");
    case CommandKind::Stretch:
      return "stretch " + num(c.value) + " " + vec(c.a) + (c.target == Target::Selection ? " selection" : "");
    case CommandKind::Undo:
      return "undo";
    case CommandKind::Redo:
      return "redo";
    case CommandKind::Reset:
      return "reset";
    case CommandKind::Save: {
      static const char* what[] = {"", "cage ", "annotations ", "weights ", "morph ", "mesh and cage "};
      return "save " + std::string(what[static_cast<int>(c.save)]) + quoted(c.path);
    }
    case CommandKind::Show:
    case CommandKind::Hide:
      return std::string(c.kind == CommandKind::Show ? "show " : "hide ") + (c.view == ViewItem::Cage ? "cage"
                                                                             : c.view == ViewItem::ControlPoints
                                                                                 ? "control points"
                                                                                 : "texture");
    case CommandKind::Stop:
      return "stop";
  }
  return "";
}

bool operator==(const Command& a, const Command& b) {
  return a.kind == b.kind && a.target == b.target && a.point == b.point && a.part == b.part && a.level == b.level &&
         a.value == b.value && a.automatic == b.automatic && a.a == b.a && a.b == b.b && a.save == b.save &&
         a.path == b.path && a.view == b.view;
}

}  // namespace semcage
