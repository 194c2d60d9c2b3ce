#pragma once
// The sound that acknowledges a gesture (Scalas et al. 2020 §4.4: "an acoustic signal confirming
// the gesture detection"), for every front end that lets the hands edit: played on the default
// output when there is one, and kept as a timeline that can be written to a WAV, so a replayed
// session's sounds can be heard (or checked) afterwards without an audio device.
//
// The gesture chime is one short high tone, unlike the rising two-tone earcon of a voice
// command, so the user can tell which of the two was understood.

#include <memory>
#include <string>
#include <vector>

#include "semcage/voice/earcon.h"
#include "semcage/voice/wav.h"

namespace semcage::voice {

class SoundPlayer;

/// One tone of `duration_s` at `first_hz` (second_hz unused), with the earcon's soft edges.
Pcm make_gesture_earcon(const EarconOptions& options = {.first_hz = 1760.0, .duration_s = 0.040});

/// Adds `sound` into `track` from `at_s` seconds on (clipped to int16), growing it as needed.
void mix_into(Pcm& track, const Pcm& sound, double at_s);

/// The gesture chime: played live where there is a sound output, and kept as a timeline.
class GestureAcknowledgement {
public:
  /// `live`: play on the default sound output when there is one (never blocks).
  explicit GestureAcknowledgement(bool live);
  ~GestureAcknowledgement();
  GestureAcknowledgement(const GestureAcknowledgement&) = delete;
  GestureAcknowledgement& operator=(const GestureAcknowledgement&) = delete;

  /// A gesture engaged or triggered at `t` seconds (the session's or stream's clock).
  void acknowledge(double t);
  const std::vector<double>& times() const { return times_; }  ///< every acknowledge() time, in order
  /// Whether the chime is heard, and if not, why ("no sound output device ...").
  bool audible() const { return player_ != nullptr; }
  const std::string& why_silent() const { return why_; }
  /// The acknowledgements as sound: silence from 0 to `duration_s` (at least up to the last
  /// chime's end), the chime at each time.
  Pcm track(double duration_s) const;

private:
  Pcm chime_;
  std::unique_ptr<SoundPlayer> player_;
  std::string why_;
  std::vector<double> times_;
};

}  // namespace semcage::voice
