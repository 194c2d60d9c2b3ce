#pragma once
// A recorded hand stream played back into a session, in real time or to a given moment: what
// the desktop editor does with `--hands FILE` (and the headless renderer with --hands-time),
// so gestures can be tried, shown and tested without a headset.
//
// Playback is by the stream's own clock: advance(dt) feeds every frame up to time() + dt x speed.
// Going back (seek to an earlier time, restart) replays from the first frame; edits already made
// stay in the session's history, where undo reaches them like any others.

#include <string>
#include <vector>

#include "semcage/core/edit_session.h"
#include "semcage/gestures/hand_driver.h"
#include "semcage/view/appearance.h"

namespace semcage::gestures {

/// A recorded stream played into a session (see the top of this file).
class HandReplay {
public:
  /// `frames` must be in increasing time (as read_hand_stream gives them).
  HandReplay(std::vector<TrackingFrame> frames, std::string source);
  /// Reads a stream; InputError names the file and line of a bad one.
  static HandReplay load(const std::string& path);

  /// Binds to a session: the model is placed in front of the stream's first view, gaze picking
  /// uses `pick_radius` (model units), and playback starts from the beginning.
  void attach(EditSession& session, double pick_radius);

  /// Plays dt seconds (x speed) of the stream when playing.
  HandDriver::Step advance(double dt);
  /// Plays up to `t` seconds after the stream's first frame (replaying from the start when t is
  /// earlier than now).
  HandDriver::Step seek(double t);
  /// Back to the first frame, the driver reset (edits already made stay in the history).
  void restart();

  bool playing = true;  ///< advance() plays; false: paused
  double speed = 1.0;   ///< stream seconds per second
  bool loop = false;    ///< restart at the end

  double time() const { return clock_; }  ///< s since the first frame
  double duration() const;                ///< s from the first frame to the last
  bool finished() const { return next_ >= frames_.size(); }
  std::size_t frame_count() const { return frames_.size(); }
  const std::string& source() const { return source_; }
  /// The last frame played, or nullptr before the first.
  const TrackingFrame* current() const { return next_ == 0 ? nullptr : &frames_[next_ - 1]; }
  const HandDriver& driver() const { return driver_; }
  HandDriver& driver() { return driver_; }

  /// The current frame's tracked hands as capsule hands, in model coordinates: a sphere per
  /// valid joint and a capsule per bone between valid joints. The hand(s) of an active gesture
  /// are green, otherwise left blue and right orange; white for a moment after an engagement.
  std::vector<view::Capsule> capsules() const;

private:
  HandDriver::Step play_until(double t);
  std::vector<TrackingFrame> frames_;
  std::string source_;
  HandDriver driver_;
  EditSession* session_ = nullptr;
  std::size_t next_ = 0;
  double clock_ = 0.0;
  double flash_until_ = -1.0;  ///< stream time until which engaged hands are drawn white
};

}  // namespace semcage::gestures
