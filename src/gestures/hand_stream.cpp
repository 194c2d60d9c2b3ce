#include "semcage/gestures/hand_stream.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include "semcage/core/error.h"
#include "semcage/core/memory.h"

namespace semcage::gestures {
namespace {

std::string num(double v) {
  char b[32];
  const auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}

// The tokens of one line, with errors that name the source, the line and the token.
class Tokens {
public:
  Tokens(std::string_view text, const std::string& source, std::size_t line)
      : text_(text), source_(source), line_(line) {}

  [[noreturn]] void fail(const std::string& what) const { throw InputError(source_, line_, what); }

  bool at_end() {
    skip();
    return pos_ >= text_.size();
  }
  std::string_view word(const char* what) {
    const std::string_view w = token();
    if (w.empty()) fail(std::string("expected ") + what + ", got the end of the line");
    return w;
  }
  /// The next token; empty at the end of the line.
  std::string_view token() {
    skip();
    const std::size_t b = pos_;
    while (pos_ < text_.size() && text_[pos_] != ' ' && text_[pos_] != '\t') ++pos_;
    return text_.substr(b, pos_ - b);
  }
  void keyword(std::string_view k, const char* what) {
    const std::string_view w = word(what);
    if (w != k) fail(std::string("expected ") + what + ", got " + quote(w));
  }
  /// `what` names the value in errors: a string, or a callable that builds one (only then).
  template <class What>
  double number(const What& what) {
    const std::string_view w = token();
    if (w.empty()) fail("expected a number for " + name(what) + ", got the end of the line");
    double v = 0.0;
    const auto r = std::from_chars(w.data(), w.data() + w.size(), v);
    if (r.ec != std::errc() || r.ptr != w.data() + w.size())
      fail("expected a number for " + name(what) + ", got " + quote(w));
    if (!std::isfinite(v)) fail(name(what) + " must be finite, got " + quote(w));
    return v;
  }
  template <class What>
  long long integer(const What& what) {
    const std::string_view w = token();
    if (w.empty()) fail("expected an integer for " + name(what) + ", got the end of the line");
    long long v = 0;
    const auto r = std::from_chars(w.data(), w.data() + w.size(), v);
    if (r.ec != std::errc() || r.ptr != w.data() + w.size())
      fail("expected an integer for " + name(what) + ", got " + quote(w));
    return v;
  }
  bool dash() {
    skip();
    if (pos_ + 1 <= text_.size() && text_[pos_] == '-' &&
        (pos_ + 1 == text_.size() || text_[pos_ + 1] == ' ' || text_[pos_ + 1] == '\t')) {
      ++pos_;
      return true;
    }
    return false;
  }

private:
  static std::string name(const char* what) { return what; }
  template <class F>
  static std::string name(const F& what) {
    return what();
  }
  void skip() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t')) ++pos_;
  }
  std::string_view text_;
  const std::string& source_;
  std::size_t line_;
  std::size_t pos_ = 0;
};

bool blank_or_comment(std::string_view s) {
  for (const char c : s) {
    if (c == ' ' || c == '\t') continue;
    return c == '#';
  }
  return true;
}

// "left thumb tip qx": built only when an error needs it.
struct JointLabel {
  const char* hand;
  int joint;
  const char* field;
  std::string str() const {
    return std::string(hand) + " " + std::string(joint_name(joint)) + (field[0] ? " " : "") + field;
  }
};

void read_hand(Tokens& tk, HandFrame& hand, const char* name, const HandStreamLimits& lim) {
  if (tk.dash()) {
    hand.active = false;
    for (JointLocation& j : hand.joints) j = JointLocation{};
    return;
  }
  const std::string_view count = tk.word("a joint count (26) or '-'");
  if (count != "26")
    tk.fail(std::string("the ") + name + " hand must have 26 joints (XR_HAND_JOINT_COUNT_EXT) or be '-', got " +
            quote(count));
  hand.active = true;
  static const char* kFields[] = {"x", "y", "z", "qx", "qy", "qz", "qw", "radius"};
  for (int j = 0; j < kJointCount; ++j) {
    JointLocation& J = hand.joints[static_cast<std::size_t>(j)];
    double v[8];
    for (int k = 0; k < 8; ++k) v[k] = tk.number([&] { return JointLabel{name, j, kFields[k]}.str(); });
    J.position = Eigen::Vector3d(v[0], v[1], v[2]);
    J.orientation = Eigen::Quaterniond(v[6], v[3], v[4], v[5]);
    J.radius = v[7];
    const long long flags = tk.integer([&] { return JointLabel{name, j, "flags"}.str(); });
    const auto label = [&] { return JointLabel{name, j, ""}.str(); };
    if (flags < 0 || flags > static_cast<long long>(joint_flags::kAll))
      tk.fail(label() + " flags must be in 0..15 (XrSpaceLocationFlags), got " + std::to_string(flags));
    J.flags = static_cast<std::uint32_t>(flags);
    if (J.position_valid()) {
      if (J.position.cwiseAbs().maxCoeff() > lim.max_abs_coordinate)
        tk.fail(label() + " position is more than " + num(lim.max_abs_coordinate) + " m from the origin, got (" +
                num(J.position.x()) + " " + num(J.position.y()) + " " + num(J.position.z()) + ")");
      if (J.radius < 0.0 || J.radius > lim.max_radius)
        tk.fail(label() + " radius must be in [0, " + num(lim.max_radius) + "] m, got " + num(J.radius));
    }
    if (J.orientation_valid()) {
      const double n = J.orientation.norm();
      if (!(n >= 0.5 && n <= 1.5)) tk.fail(label() + " orientation must be a unit quaternion, got norm " + num(n));
    }
  }
}

}  // namespace

// ---- Reader ---------------------------------------------------------------------------------------

HandStreamReader::HandStreamReader(std::istream& in, std::string source, HandStreamLimits limits)
    : in_(in), source_(std::move(source)), limits_(limits) {
  line_text_.reserve(1024);
  while (read_line()) {
    if (blank_or_comment(line_text_)) continue;
    Tokens tk(line_text_, source_, line_);
    const std::string_view magic = tk.word("the header 'semcage-hands 1'");
    if (magic != kHandStreamMagic) tk.fail("expected the header 'semcage-hands 1', got " + quote(magic));
    const long long version = tk.integer("the format version");
    if (version != kHandStreamVersion)
      tk.fail("unsupported hand stream version " + std::to_string(version) + " (this reader reads version 1)");
    if (!tk.at_end()) tk.fail("unexpected " + quote(tk.token()) + " after the header");
    return;
  }
  throw InputError(source_, "empty hand stream: expected the header 'semcage-hands 1'");
}

bool HandStreamReader::read_line() {
  line_text_.clear();
  std::streambuf* sb = in_.rdbuf();
  if (sb == nullptr || !in_.good()) return false;
  bool any = false;
  for (;;) {
    const int c = sb->sbumpc();
    if (c == std::char_traits<char>::eof()) {
      in_.setstate(std::ios::eofbit);
      if (!any) return false;
      break;
    }
    any = true;
    if (c == '\n') break;
    if (line_text_.size() >= limits_.max_line_bytes)
      throw InputError(source_, line_ + 1, "line longer than " + std::to_string(limits_.max_line_bytes) + " bytes");
    line_text_.push_back(static_cast<char>(c));
  }
  if (!line_text_.empty() && line_text_.back() == '\r') line_text_.pop_back();
  ++line_;
  return true;
}

bool HandStreamReader::next(TrackingFrame& frame) {
  while (read_line()) {
    if (blank_or_comment(line_text_)) continue;
    Tokens tk(line_text_, source_, line_);
    tk.keyword("t", "'t' and the frame time");
    frame.t = tk.number("the frame time");
    if (have_previous_ && !(frame.t > previous_t_))
      tk.fail("time " + num(frame.t) + " is not after the previous frame's " + num(previous_t_));
    tk.keyword("head", "'head' and the head pose (or 'head -')");
    View& v = frame.view;
    if (tk.dash()) {
      v = View{};
    } else {
      v.valid = true;
      v.position.x() = tk.number("head x");
      v.position.y() = tk.number("head y");
      v.position.z() = tk.number("head z");
      const double qx = tk.number("head qx"), qy = tk.number("head qy"), qz = tk.number("head qz"),
                   qw = tk.number("head qw");
      v.orientation = Eigen::Quaterniond(qw, qx, qy, qz);
      if (v.position.cwiseAbs().maxCoeff() > limits_.max_abs_coordinate)
        tk.fail("head position is more than " + num(limits_.max_abs_coordinate) + " m from the origin");
      const double n = v.orientation.norm();
      if (!(n >= 0.5 && n <= 1.5)) tk.fail("head orientation must be a unit quaternion, got norm " + num(n));
      tk.keyword("fov", "'fov' and four angles (left right up down, radians)");
      v.angle_left = tk.number("fov left");
      v.angle_right = tk.number("fov right");
      v.angle_up = tk.number("fov up");
      v.angle_down = tk.number("fov down");
      const double half = 1.5707963267948966;
      for (const double a : {v.angle_left, v.angle_right, v.angle_up, v.angle_down})
        if (!(std::abs(a) < half)) tk.fail("fov angles must be within (-pi/2, pi/2) radians, got " + num(a));
      if (!(v.angle_left < v.angle_right) || !(v.angle_down < v.angle_up))
        tk.fail("fov must have left < right and down < up, got " + num(v.angle_left) + " " + num(v.angle_right) + " " +
                num(v.angle_up) + " " + num(v.angle_down));
    }
    tk.keyword("left", "'left' and the left hand");
    read_hand(tk, frame.left, "left", limits_);
    tk.keyword("right", "'right' and the right hand");
    read_hand(tk, frame.right, "right", limits_);
    if (!tk.at_end()) tk.fail("unexpected " + quote(tk.token()) + " after the right hand");
    have_previous_ = true;
    previous_t_ = frame.t;
    ++frames_;
    return true;
  }
  return false;
}

std::vector<TrackingFrame> read_hand_stream(std::istream& in, const std::string& source,
                                            const HandStreamLimits& limits) {
  HandStreamReader reader(in, source, limits);
  std::vector<TrackingFrame> frames;
  TrackingFrame f;
  while (reader.next(f)) {
    if (frames.size() >= limits.max_frames)
      throw InputError(source, reader.line(),
                       "more than " + std::to_string(limits.max_frames) +
                           " frames; read longer streams frame by frame (HandStreamReader)");
    if (frames.size() == frames.capacity())  // each growth asks first: a few MB of text is GBs of frames
      require_memory(2.0 * static_cast<double>(frames.size() + 1) * sizeof(TrackingFrame), "the hand stream's frames",
                     source);
    frames.push_back(f);
  }
  return frames;
}

std::vector<TrackingFrame> read_hand_stream(const std::string& path, const HandStreamLimits& limits) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open the hand stream for reading");
  return read_hand_stream(in, path, limits);
}

// ---- Writer ---------------------------------------------------------------------------------------

HandStreamWriter::HandStreamWriter(std::ostream& out, HandStreamFormat format) : out_(out), format_(format) {
  if (format_.decimals < 0) format_.decimals = 0;
  if (format_.decimals > 17) format_.decimals = 17;
  put(kHandStreamMagic);
  put(" 1");
  flush_line();
}

void HandStreamWriter::put(std::string_view s) {
  if (n_ + s.size() > buf_.size()) {
    out_.write(buf_.data(), static_cast<std::streamsize>(n_));
    n_ = 0;
    if (s.size() > buf_.size()) {
      out_.write(s.data(), static_cast<std::streamsize>(s.size()));
      return;
    }
  }
  std::copy(s.begin(), s.end(), buf_.begin() + static_cast<std::ptrdiff_t>(n_));
  n_ += s.size();
}

void HandStreamWriter::flush_line() {
  put("\n");
  out_.write(buf_.data(), static_cast<std::streamsize>(n_));
  n_ = 0;
}

void HandStreamWriter::number(double v, bool required, const char* what) {
  if (!std::isfinite(v)) {
    if (required) throw std::invalid_argument(std::string("HandStreamWriter: ") + what + " is not finite");
    v = 0.0;
  }
  char b[400];
  b[0] = ' ';
  std::to_chars_result r;
  if (format_.exact) {
    r = std::to_chars(b + 1, b + sizeof b, v);
  } else {
    r = std::to_chars(b + 1, b + sizeof b, v, std::chars_format::fixed, format_.decimals);
    // Trailing zeros say nothing; "-0" is 0.
    char* e = r.ptr;
    bool dot = false;
    for (char* p = b + 1; p < e; ++p) dot = dot || *p == '.';
    if (dot) {
      while (e > b + 1 && e[-1] == '0') --e;
      if (e > b + 1 && e[-1] == '.') --e;
    }
    if (e - b == 3 && b[1] == '-' && b[2] == '0') {
      b[1] = '0';
      e = b + 2;
    }
    r.ptr = e;
  }
  put(std::string_view(b, static_cast<std::size_t>(r.ptr - b)));
}

void HandStreamWriter::write(const TrackingFrame& f) {
  if (!std::isfinite(f.t)) throw std::invalid_argument("HandStreamWriter: frame time is not finite");
  if (have_previous_ && !(f.t > previous_t_))
    throw std::invalid_argument("HandStreamWriter: frame time " + num(f.t) + " is not after " + num(previous_t_));
  put("t");
  number(f.t, true, "frame time");
  put(" head");
  if (!f.view.valid) {
    put(" -");
  } else {
    for (int k = 0; k < 3; ++k) number(f.view.position[k], true, "head position");
    const Eigen::Quaterniond& q = f.view.orientation;
    for (const double c : {q.x(), q.y(), q.z(), q.w()}) number(c, true, "head orientation");
    put(" fov");
    for (const double a : {f.view.angle_left, f.view.angle_right, f.view.angle_up, f.view.angle_down})
      number(a, true, "fov");
  }
  for (int h = 0; h < 2; ++h) {
    const HandFrame& hand = h == 0 ? f.left : f.right;
    put(h == 0 ? " left" : " right");
    if (!hand.active) {
      put(" -");
      continue;
    }
    put(" 26");
    for (const JointLocation& j : hand.joints) {
      const bool pv = j.position_valid(), ov = j.orientation_valid();
      for (int k = 0; k < 3; ++k) number(j.position[k], pv, "joint position");
      const Eigen::Quaterniond& q = j.orientation;
      for (const double c : {q.x(), q.y(), q.z(), q.w()}) number(c, ov, "joint orientation");
      number(j.radius, pv, "joint radius");
      char b[8];
      const int n = std::snprintf(b, sizeof b, " %u", static_cast<unsigned>(j.flags & joint_flags::kAll));
      put(std::string_view(b, static_cast<std::size_t>(n)));
    }
  }
  flush_line();
  have_previous_ = true;
  previous_t_ = f.t;
}

void HandStreamWriter::comment(std::string_view text) {
  put("#");
  if (!text.empty()) put(" ");
  for (const char c : text) put(c == '\n' || c == '\r' ? std::string_view(" ") : std::string_view(&c, 1));
  flush_line();
}

void write_hand_stream(std::ostream& out, std::span<const TrackingFrame> frames, HandStreamFormat format) {
  HandStreamWriter w(out, format);
  for (const TrackingFrame& f : frames) w.write(f);
}

void write_hand_stream(const std::string& path, std::span<const TrackingFrame> frames, HandStreamFormat format) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error(path + ": cannot open for writing");
  write_hand_stream(out, frames, format);
  out.flush();
  if (!out) throw std::runtime_error(path + ": write failed");
}

}  // namespace semcage::gestures
