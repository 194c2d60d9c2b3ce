#include "semcage/io/annotations_io.h"

#include "semcage/io/atomic_file.h"

#include <algorithm>
#include <climits>
#include <cstdint>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <nlohmann/json.hpp>

#include "semcage/core/error.h"
#include "io/text_reader.h"

namespace semcage::io {
namespace {

using nlohmann::json;

// A JSON value for an error message: strings quoted like the other readers do, everything else
// as compact JSON, shortened so a huge array cannot flood the terminal.
std::string show(const json& v) {
  if (v.is_string()) return quote(v.get_ref<const std::string&>());
  constexpr std::size_t kMax = 40;
  std::string s = v.dump(-1, ' ', false, json::error_handler_t::replace);
  if (s.size() > kMax) s = s.substr(0, kMax) + "...";
  return s;
}

// nlohmann's messages start "[json.exception.parse_error.101] parse error at line L, column C: "
// (or "[json.exception.out_of_range.406] " for a number too large for a double) and may echo raw
// input bytes; keep the explanation, escape odd bytes. Line and column are computed by the caller.
std::string json_error_detail(const json::exception& e) {
  std::string w = e.what();
  if (!w.empty() && w.front() == '[') {
    const std::size_t close = w.find("] ");
    if (close != std::string::npos) w.erase(0, close + 2);
  }
  if (w.rfind("parse error", 0) == 0) {
    const std::size_t colon = w.find(": ");
    if (colon != std::string::npos) w.erase(0, colon + 2);
  }
  std::string out;
  for (const char ch : w) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c >= 32 && c < 127) {
      out += ch;
    } else {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

// Where the parser stopped, for errors that do not carry it (number overflow is reported as
// out_of_range, without a byte). Replays the parse through a SAX handler that only records the
// position: public API, and only run once the document is known to be bad.
class ErrorLocator : public nlohmann::json_sax<json> {
public:
  std::size_t byte = 0;
  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(number_integer_t) override { return true; }
  bool number_unsigned(number_unsigned_t) override { return true; }
  bool number_float(number_float_t, const string_t&) override { return true; }
  bool string(string_t&) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override { return true; }
  bool key(string_t&) override { return true; }
  bool end_object() override { return true; }
  bool start_array(std::size_t) override { return true; }
  bool end_array() override { return true; }
  bool parse_error(std::size_t position, const std::string&, const nlohmann::detail::exception&) override {
    byte = position;
    return false;
  }
};

// `byte` is nlohmann's 1-based count of characters read, the offending one included; that
// character (possibly a newline) is on the line being reported. Returns {line, column}, 1-based.
std::pair<std::size_t, std::size_t> position_of_byte(const std::string& text, std::size_t byte) {
  const std::size_t at = std::min(byte > 0 ? byte - 1 : 0, text.size());
  const std::size_t line = 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + at, '\n'));
  const std::size_t nl = at == 0 ? std::string::npos : text.rfind('\n', at - 1);
  const std::size_t column = at - (nl == std::string::npos ? 0 : nl + 1) + 1;
  return {line, column};
}

// An integer JSON value within [lo, hi], or nothing. Floats are refused even when whole (1.0):
// the authors' tool never writes them, so one is more likely a mistake than an id.
std::optional<std::int64_t> integer_in(const json& v, std::int64_t lo, std::int64_t hi) {
  if (v.is_number_unsigned()) {
    const std::uint64_t u = v.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(hi)) return std::nullopt;
    return static_cast<std::int64_t>(u);
  }
  if (!v.is_number_integer()) return std::nullopt;
  const std::int64_t i = v.get<std::int64_t>();
  if (i < lo || i > hi) return std::nullopt;
  return i;
}

class EntryReader {
public:
  EntryReader(const std::string& name, std::size_t index) : name_(name), index_(index) {}

  [[noreturn]] void fail(const std::string& detail) const {
    std::string who = "annotation " + std::to_string(index_);
    if (tag_) who += " (" + quote(*tag_) + ")";
    throw InputError(name_, who + ": " + detail);
  }

  Annotation read(const json& entry) {
    if (!entry.is_object()) fail("expected an object, got " + show(entry));
    Annotation a;
    const auto tag = entry.find("tag");
    if (tag == entry.end()) fail("missing \"tag\"");
    if (!tag->is_string()) fail("\"tag\" " + show(*tag) + " is not a string");
    a.tag = tag->get<std::string>();
    tag_ = a.tag;

    const auto tris = entry.find("triangles");
    if (tris == entry.end()) fail("missing \"triangles\"");
    if (!tris->is_array()) fail("\"triangles\" " + show(*tris) + " is not an array");
    a.triangles.reserve(tris->size());
    for (std::size_t k = 0; k < tris->size(); ++k) a.triangles.push_back(triangle(*tris, k, a));

    a.id = optional_int(entry, "id", 0, INT_MAX, "a non-negative integer");
    a.father = optional_int(entry, "father", -1, INT_MAX, "an annotation id or -1");
    a.level = optional_int(entry, "level", 0, INT_MAX, "a non-negative integer");

    if (const auto c = entry.find("color"); c != entry.end()) {
      if (!c->is_array() || c->size() != 3) fail("\"color\" " + show(*c) + " is not [r, g, b]");
      Rgb rgb{};
      for (std::size_t k = 0; k < 3; ++k) {
        const auto v = integer_in((*c)[k], 0, 255);
        if (!v) fail("\"color\" " + show(*c) + ": component " + show((*c)[k]) + " is not an integer in 0-255");
        rgb[k] = static_cast<std::uint8_t>(*v);
      }
      a.color = rgb;
    }
    return a;
  }

private:
  int triangle(const json& tris, std::size_t k, Annotation& a) const {
    const json& v = tris[k];
    const std::string where = " (triangles[" + std::to_string(k) + "])";
    std::optional<std::int64_t> t;
    if (v.is_string()) {
      a.triangle_ids_as_strings = true;
      t = parse_int(v.get_ref<const std::string&>());
      if (!t) fail("triangle id " + show(v) + where + " is not an integer");
    } else if (v.is_number_integer()) {
      t = v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(INT_MAX)
              ? std::int64_t{INT_MAX} + 1
              : v.get<std::int64_t>();
    } else {
      fail("triangle id " + show(v) + where + " is not an integer");
    }
    if (*t < 0) fail("triangle id " + show(v) + where + " is negative");
    if (*t > INT_MAX) fail("triangle id " + show(v) + where + " is too large");
    return static_cast<int>(*t);
  }

  std::optional<int> optional_int(const json& entry, const char* key, std::int64_t lo, std::int64_t hi,
                                  const char* what) const {
    const auto it = entry.find(key);
    if (it == entry.end()) return std::nullopt;
    const auto v = integer_in(*it, lo, hi);
    if (!v) fail(std::string("\"") + key + "\" " + show(*it) + " is not " + what);
    return static_cast<int>(*v);
  }

  const std::string& name_;
  std::size_t index_;
  std::optional<std::string> tag_;
};

}  // namespace

AnnotationFile read_annotations(std::istream& in, const std::string& name) {
  const std::string text = read_all(in, name);
  json doc;
  try {
    doc = json::parse(text);  // strict: no comments, no trailing commas
  } catch (const json::exception& e) {
    std::size_t byte = 0;
    if (const auto* pe = dynamic_cast<const json::parse_error*>(&e)) {
      byte = pe->byte;
    } else {
      ErrorLocator locator;
      json::sax_parse(text, &locator);
      byte = locator.byte;
    }
    const auto [line, column] = position_of_byte(text, byte);
    throw InputError(name, line, "malformed JSON at column " + std::to_string(column) + ": " + json_error_detail(e));
  }
  if (!doc.is_object()) throw InputError(name, "top level is not a JSON object");
  const auto list = doc.find("annotations");
  if (list == doc.end()) throw InputError(name, "missing \"annotations\" array");
  if (!list->is_array()) throw InputError(name, "\"annotations\" " + show(*list) + " is not an array");
  AnnotationFile file;
  file.annotations.reserve(list->size());
  for (std::size_t i = 0; i < list->size(); ++i) file.annotations.push_back(EntryReader(name, i).read((*list)[i]));
  return file;
}

AnnotationFile read_annotations(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open");
  return read_annotations(in, path);
}

void write_annotations(std::ostream& out, const AnnotationFile& file, Eigen::Index num_faces) {
  // ordered_json keeps the authors' key order (id, father, level, tag, color, triangles).
  using ordered = nlohmann::ordered_json;
  std::vector<Annotation> annotations = file.annotations;
  apply_triangle_order(annotations, file.order, num_faces);  // its own inverse: back to file ids
  ordered list = ordered::array();
  for (const Annotation& a : annotations) {
    ordered e = ordered::object();
    if (a.id) e["id"] = *a.id;
    if (a.father) e["father"] = *a.father;
    if (a.level) e["level"] = *a.level;
    e["tag"] = a.tag;
    if (a.color) e["color"] = {(*a.color)[0], (*a.color)[1], (*a.color)[2]};
    ordered tris = ordered::array();
    for (const int t : a.triangles) {
      if (a.triangle_ids_as_strings)
        tris.push_back(std::to_string(t));
      else
        tris.push_back(t);
    }
    e["triangles"] = std::move(tris);
    list.push_back(std::move(e));
  }
  ordered doc = ordered::object();
  doc["annotations"] = std::move(list);
  // replace: a tag set in code might not be valid UTF-8; the file must still be written.
  out << doc.dump(4, ' ', false, ordered::error_handler_t::replace) << '\n';
}

void write_annotations(const std::string& path, const AnnotationFile& file, Eigen::Index num_faces) {
  write_file_atomically(path, [&](std::ostream& out) { write_annotations(out, file, num_faces); });
}

}  // namespace semcage::io
