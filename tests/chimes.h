#pragma once
// Checks of the gesture acknowledgement sound written by --sound-out (voice/acknowledgement.h),
// shared by the editor's and the VR app's tests. Needs semcage_voice.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <numbers>
#include <string>
#include <vector>

#include "semcage/voice/wav.h"

namespace semcage {

/// Where each sound starts: the first loud sample after at least 0.2 s of silence.
inline std::vector<std::size_t> sound_onsets(const voice::Pcm& pcm) {
  std::vector<std::size_t> starts;
  std::size_t last_loud = 0;
  for (std::size_t i = 0; i < pcm.samples.size(); ++i) {
    if (std::abs(int(pcm.samples[i])) < 1000) continue;
    if (starts.empty() || i - last_loud > std::size_t(0.2 * pcm.sample_rate)) starts.push_back(i);
    last_loud = i;
  }
  return starts;
}

/// The magnitude of the `hz` component of 30 ms of sound from `start` (Goertzel's single bin).
inline double tone_energy(const voice::Pcm& pcm, std::size_t start, double hz) {
  const std::size_t n = std::size_t(0.03 * pcm.sample_rate);
  double re = 0, im = 0;
  for (std::size_t k = 0; k < n && start + k < pcm.samples.size(); ++k) {
    const double phase = 2.0 * std::numbers::pi * hz * double(k) / pcm.sample_rate;
    re += pcm.samples[start + k] * std::cos(phase);
    im += pcm.samples[start + k] * std::sin(phase);
  }
  return std::hypot(re, im);
}

/// The demo session (gestures/demo_sequences.h) performs a pinch at about 1 s, a finger-drag
/// from about 3 s and a two-hand rotation from about 6 s: each must be acknowledged by the
/// gesture chime (one high tone, not the voice command's rising two), once, soon after it starts.
inline void expect_demo_chimes(const std::string& wav) {
  const voice::Pcm pcm = voice::read_wav(wav);
  ASSERT_GT(pcm.seconds(), 4.0);
  const std::vector<std::size_t> starts = sound_onsets(pcm);
  ASSERT_EQ(starts.size(), 3u);
  const auto at = [&](std::size_t k) { return double(starts[k]) / pcm.sample_rate; };
  EXPECT_GT(at(0), 0.5);
  EXPECT_LT(at(0), 1.6);  // the pinch
  EXPECT_GT(at(1), 2.0);
  EXPECT_LT(at(1), 3.5);  // the drag engages
  EXPECT_GT(at(2), 5.0);
  EXPECT_LT(at(2), 6.8);  // the rotation engages
  // Each is the high tone: far more energy at 1760 Hz than at the voice earcon's 880 Hz.
  for (std::size_t s : starts) EXPECT_GT(tone_energy(pcm, s, 1760.0), 10.0 * tone_energy(pcm, s, 880.0));
}

}  // namespace semcage
