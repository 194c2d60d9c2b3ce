#pragma once
// Recorded hand tracking: a text stream, one frame per line (docs/gestures.md, "The hand
// stream format"), with a writer (the recorder) and a reader (the replayer).
//
//   semcage-hands 1
//   # a comment; blank lines are skipped
//   t 0.0111 head 0 1.6 0 0 0 0 1 fov -0.87 0.87 0.79 -0.87 left - right 26 J1 ... J26
//
// where `head -` is a frame without a valid view, a hand is `-` (inactive) or `26` followed by
// its 26 joints in XR_EXT_hand_tracking order, each `px py pz qx qy qz qw radius flags`
// (metres; the quaternion as XrQuaternionf, x y z w; flags as XrSpaceLocationFlags, 0..15).
//
// The reader is strict and bounded: every number must parse whole and be finite; valid
// positions lie within max_abs_coordinate, valid orientations have a norm in [0.5, 1.5], valid
// radii in [0, max_radius]; times increase strictly; lines are at most max_line_bytes; a hand
// has exactly 26 joints. Errors are InputError "file:line: what, got 'value'".

#include <cstddef>
#include <istream>
#include <ostream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "semcage/gestures/hand.h"

namespace semcage::gestures {

inline constexpr std::string_view kHandStreamMagic = "semcage-hands";
inline constexpr int kHandStreamVersion = 1;

/// What the reader accepts: bounds that keep a corrupt or hostile stream cheap to refuse.
struct HandStreamLimits {
  std::size_t max_line_bytes = std::size_t{1} << 16;  ///< a full frame written exactly is ~7 KB
  /// read_hand_stream only: 37 min at 90 Hz, at most 0.9 GB of frames (a frame is 4.3 KB in
  /// memory whatever its size in the file: "left - right -" is a dozen bytes; longer streams:
  /// HandStreamReader, frame by frame).
  std::size_t max_frames = 200000;
  double max_abs_coordinate = 1e4;  ///< m, for valid positions and the head
  double max_radius = 1.0;          ///< m, for the radii of valid joints
};

/// Reads a hand stream frame by frame, in constant memory.
class HandStreamReader {
public:
  /// Reads and checks the header line. `source` names the stream in errors.
  explicit HandStreamReader(std::istream& in, std::string source = "<hand stream>", HandStreamLimits limits = {});

  /// The next frame into `frame`; false at the end of the stream. Throws InputError.
  bool next(TrackingFrame& frame);

  std::size_t line() const { return line_; }             ///< 1-based line of the last frame read
  std::size_t frames() const { return frames_; }         ///< frames read so far
  const std::string& source() const { return source_; }  ///< the name used in errors

private:
  bool read_line();  // into line_text_; false at the end

  std::istream& in_;
  std::string source_;
  HandStreamLimits limits_;
  std::string line_text_;
  std::size_t line_ = 0;
  std::size_t frames_ = 0;
  bool have_previous_ = false;
  double previous_t_ = 0.0;
};

/// Every frame of a stream (at most limits.max_frames). Throws InputError.
std::vector<TrackingFrame> read_hand_stream(std::istream& in, const std::string& source = "<hand stream>",
                                            const HandStreamLimits& limits = {});
/// The same from a file; an unreadable file is an InputError naming it.
std::vector<TrackingFrame> read_hand_stream(const std::string& path, const HandStreamLimits& limits = {});

/// How the writer writes numbers.
struct HandStreamFormat {
  /// Shortest text that reads back to the same double (exact round trip), instead of fixed
  /// decimals.
  bool exact = false;
  /// Decimals when not exact: 6 is a micrometre and a millionth of a quaternion component,
  /// well below any tracker's noise; trailing zeros are dropped.
  int decimals = 6;
};

/// Writes a hand stream (the recorder): the header on construction, then one line per frame.
/// Never allocates per frame. Values of fields the flags mark invalid are written as they are
/// when finite and as 0 otherwise (runtimes leave garbage there); any other non-finite value,
/// or a time not after the previous frame's, is a std::invalid_argument: the stream stays readable.
class HandStreamWriter {
public:
  /// Writes the header line to `out`, which must outlive the writer.
  explicit HandStreamWriter(std::ostream& out, HandStreamFormat format = {});
  /// One frame's line; throws std::invalid_argument as said above.
  void write(const TrackingFrame& frame);
  /// A '#' comment line (newlines in `text` become spaces).
  void comment(std::string_view text);

private:
  void number(double v, bool required, const char* what);
  void put(std::string_view s);
  void flush_line();

  std::ostream& out_;
  HandStreamFormat format_;
  std::array<char, 16384> buf_{};
  std::size_t n_ = 0;
  bool have_previous_ = false;
  double previous_t_ = 0.0;
};

/// All frames to a stream, or to a file (std::runtime_error when it cannot be written).
void write_hand_stream(std::ostream& out, std::span<const TrackingFrame> frames, HandStreamFormat format = {});
void write_hand_stream(const std::string& path, std::span<const TrackingFrame> frames, HandStreamFormat format = {});

}  // namespace semcage::gestures
