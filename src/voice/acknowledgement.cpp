#include "semcage/voice/acknowledgement.h"

#include <algorithm>
#include <cmath>

#include "semcage/voice/audio_device.h"

namespace semcage::voice {

Pcm make_gesture_earcon(const EarconOptions& o) {
  EarconOptions one = o;
  one.second_hz = o.first_hz;  // two equal halves of the same pitch: one tone
  Pcm p = make_earcon(one);
  return p;
}

void mix_into(Pcm& track, const Pcm& sound, double at_s) {
  if (at_s < 0.0 || sound.samples.empty()) return;
  const auto start = static_cast<std::size_t>(std::lround(at_s * track.sample_rate));
  if (track.samples.size() < start + sound.samples.size()) track.samples.resize(start + sound.samples.size(), 0);
  for (std::size_t i = 0; i < sound.samples.size(); ++i) {
    const int v = int(track.samples[start + i]) + int(sound.samples[i]);
    track.samples[start + i] = static_cast<std::int16_t>(std::clamp(v, -32768, 32767));
  }
}

GestureAcknowledgement::GestureAcknowledgement(bool live) : chime_(make_gesture_earcon()) {
  if (!live) {
    why_ = "sound off";
    return;
  }
  player_ = std::make_unique<SoundPlayer>();
  if (!player_->available()) {
    why_ = player_->why();
    player_.reset();
  }
}

GestureAcknowledgement::~GestureAcknowledgement() = default;

void GestureAcknowledgement::acknowledge(double t) {
  times_.push_back(t);
  if (player_) player_->play(chime_);
}

Pcm GestureAcknowledgement::track(double duration_s) const {
  Pcm out;
  out.sample_rate = chime_.sample_rate;
  out.samples.assign(static_cast<std::size_t>(std::lround(std::max(duration_s, 0.0) * out.sample_rate)), 0);
  for (double t : times_) mix_into(out, chime_, t);
  return out;
}

}  // namespace semcage::voice
