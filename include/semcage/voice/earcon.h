#pragma once
// The acknowledgement sound (the paper's "acoustic echo", Scalas et al. 2020 §4.2): a short
// rising two-tone chirp that says "heard you" without words, generated, never a file.

#include "semcage/voice/wav.h"

namespace semcage::voice {

/// The chirp's tones, length and level.
struct EarconOptions {
  int sample_rate = kSampleRate;
  double first_hz = 880.0;  ///< A5, then up a fifth: a rising interval reads as "yes"
  double second_hz = 1320.0;
  double duration_s = 0.060;
  double amplitude = 0.3;  ///< of full scale; quiet enough not to startle
};

/// The acceptance chirp: two equal halves, a raised-cosine envelope on each so neither click.
Pcm make_earcon(const EarconOptions& options = {});

/// The rejection cue used only where a front end wants one (off by default): one low 330 Hz
/// tone of the same length.
Pcm make_reject_earcon(const EarconOptions& options = {});

}  // namespace semcage::voice
