// Energy endpointer with hysteresis (Rabiner & Sambur 1975) and a minimum-statistics noise
// floor (Martin 2001, one band). Band-pass biquads from R. Bristow-Johnson, "Cookbook formulae
// for audio EQ biquad filter coefficients" (1994).

#include "semcage/voice/vad.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace semcage::voice {
namespace {

// b0 b1 b2 a1 a2, normalised by a0.
void biquad(bool highpass, double f0, double fs, double* c) {
  const double w0 = 2.0 * std::numbers::pi * f0 / fs;
  const double alpha = std::sin(w0) / std::numbers::sqrt2;  // sin(w0) / (2 Q), Q = 1/sqrt(2)
  const double cw = std::cos(w0);
  const double a0 = 1.0 + alpha;
  if (highpass) {
    c[0] = (1.0 + cw) / 2.0 / a0;
    c[1] = -(1.0 + cw) / a0;
    c[2] = (1.0 + cw) / 2.0 / a0;
  } else {
    c[0] = (1.0 - cw) / 2.0 / a0;
    c[1] = (1.0 - cw) / a0;
    c[2] = (1.0 - cw) / 2.0 / a0;
  }
  c[3] = -2.0 * cw / a0;
  c[4] = (1.0 - alpha) / a0;
}

inline double run(const double* c, double* s, double x) {
  // Direct form I: s = {x1, x2, y1, y2}
  const double y = c[0] * x + c[1] * s[0] + c[2] * s[1] - c[3] * s[2] - c[4] * s[3];
  s[1] = s[0];
  s[0] = x;
  s[3] = s[2];
  s[2] = y;
  return y;
}

}  // namespace

VoiceActivityDetector::VoiceActivityDetector(VadOptions options) : options_(options) {
  const double fs = double(options_.frame_samples) * 100.0;  // frames are 10 ms
  biquad(true, 200.0, fs, hb_);
  biquad(false, 3500.0, fs, lb_);
  reset();
}

void VoiceActivityDetector::reset() {
  state_ = State::Silence;
  partial_.clear();
  preroll_.clear();
  history_db_.clear();
  recent_loud_.clear();
  smooth_db_ = floor_db_ = last_db_ = -200.0;
  position_ = speech_start_ = last_loud_end_ = 0;
  quiet_run_ = speech_frames_ = loud_frames_ = hangover_override_ = 0;
  std::fill(std::begin(hp_), std::end(hp_), 0.0);
  std::fill(std::begin(lp_), std::end(lp_), 0.0);
}

void VoiceActivityDetector::set_muted(bool muted) {
  if (muted_ && !muted) {
    preroll_.clear();
    recent_loud_.clear();
  }
  muted_ = muted;
}

double VoiceActivityDetector::frame_energy_db(const std::int16_t* f) {
  double sum = 0.0;
  for (int i = 0; i < options_.frame_samples; ++i) {
    const double y = run(lb_, lp_, run(hb_, hp_, f[i] / 32768.0));
    sum += y * y;
  }
  return 10.0 * std::log10(sum / options_.frame_samples + 1e-14);
}

void VoiceActivityDetector::process(const std::int16_t* samples, std::size_t n, std::vector<VadEvent>& events) {
  const auto fs = static_cast<std::size_t>(options_.frame_samples);
  std::size_t i = 0;
  if (!partial_.empty()) {
    const std::size_t take = std::min(n, fs - partial_.size());
    partial_.insert(partial_.end(), samples, samples + take);
    i = take;
    if (partial_.size() < fs) return;
    frame(partial_.data(), events);
    partial_.clear();
  }
  for (; i + fs <= n; i += fs) frame(samples + i, events);
  partial_.assign(samples + i, samples + n);
}

void VoiceActivityDetector::frame(const std::int16_t* f, std::vector<VadEvent>& events) {
  const auto fs = static_cast<std::size_t>(options_.frame_samples);
  const double e = frame_energy_db(f);
  last_db_ = e;
  // Light smoothing before the minimum: the minimum of raw frame energies sits several dB
  // under the noise mean (Martin 2001 corrects that bias; smoothing shrinks it instead).
  smooth_db_ = smooth_db_ < -150.0 ? e : 0.7 * smooth_db_ + 0.3 * e;
  if (state_ == State::Silence) {
    // The floor is frozen during speech, so a long utterance never becomes its own floor.
    history_db_.push_back(smooth_db_);
    if (history_db_.size() > static_cast<std::size_t>(options_.floor_window_frames)) history_db_.pop_front();
    floor_db_ = std::max(*std::min_element(history_db_.begin(), history_db_.end()) + 1.0, options_.floor_min_dbfs);
  }
  const std::int64_t frame_start = position_;
  position_ += options_.frame_samples;

  if (state_ == State::Silence) {
    preroll_.emplace_back(f, f + fs);
    if (preroll_.size() > static_cast<std::size_t>(options_.preroll_frames)) preroll_.pop_front();
    const bool loud = !muted_ && e > floor_db_ + options_.onset_db && history_db_.size() >= 10;
    recent_loud_.push_back(loud);
    if (recent_loud_.size() > static_cast<std::size_t>(options_.onset_window)) recent_loud_.pop_front();
    const auto n_loud = std::count(recent_loud_.begin(), recent_loud_.end(), true);
    if (n_loud >= options_.onset_frames) {
      state_ = State::Speech;
      VadEvent ev;
      ev.kind = VadEvent::Start;
      for (const auto& p : preroll_) ev.samples.insert(ev.samples.end(), p.begin(), p.end());
      speech_start_ = frame_start + options_.frame_samples - static_cast<std::int64_t>(ev.samples.size());
      ev.start_sample = speech_start_;
      events.push_back(std::move(ev));
      preroll_.clear();
      recent_loud_.clear();
      quiet_run_ = 0;
      speech_frames_ = static_cast<int>(n_loud);
      peak_db_ = smooth_db_;
      loud_frames_ = static_cast<int>(n_loud);
      last_loud_end_ = position_;
    }
    return;
  }

  // In speech: hand the frame over, then decide whether it closes the utterance.
  if (events.empty() || events.back().kind != VadEvent::Audio) events.push_back(VadEvent{});
  events.back().samples.insert(events.back().samples.end(), f, f + fs);
  ++speech_frames_;
  peak_db_ = std::max(peak_db_, smooth_db_);
  if (e < floor_db_ + options_.offset_db) {
    ++quiet_run_;
  } else {
    quiet_run_ = 0;
    last_loud_end_ = position_;
    if (e > floor_db_ + options_.onset_db) ++loud_frames_;
  }
  const int hangover = hangover_override_ > 0                         ? hangover_override_
                       : peak_db_ - floor_db_ < options_.noisy_snr_db ? options_.noisy_hangover_frames
                                                                      : options_.hangover_frames;
  if (quiet_run_ >= hangover || speech_frames_ >= options_.max_speech_frames) close(events);
}

void VoiceActivityDetector::close(std::vector<VadEvent>& events) {
  VadEvent ev;
  ev.kind = loud_frames_ >= options_.min_speech_frames ? VadEvent::End : VadEvent::Dropped;
  ev.start_sample = speech_start_;
  ev.end_sample = last_loud_end_;
  ev.peak_db = peak_db_;
  events.push_back(std::move(ev));
  state_ = State::Silence;
  quiet_run_ = speech_frames_ = loud_frames_ = hangover_override_ = 0;
}

void VoiceActivityDetector::flush(std::vector<VadEvent>& events) {
  if (!partial_.empty()) {
    std::vector<std::int16_t> pad(partial_);
    pad.resize(static_cast<std::size_t>(options_.frame_samples), 0);
    partial_.clear();
    frame(pad.data(), events);
  }
  if (state_ == State::Speech) close(events);
}

}  // namespace semcage::voice
