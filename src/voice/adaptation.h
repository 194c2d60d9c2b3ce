#pragma once
// Speaker and room adaptation ("enrolment"): the user reads a few sentences where they will
// use the headset, and one global linear transform of the acoustic model's Gaussian means is
// estimated from them -- maximum likelihood linear regression, C. J. Leggetter and P. C.
// Woodland, "Maximum likelihood linear regression for speaker adaptation of continuous density
// hidden Markov models", Computer Speech and Language 9, 1995. The decoder applies it at load
// (RecognizerOptions::adaptation). It moves the model towards this voice, this microphone and
// this room's noise at once; enrol again when one of them changes.
//
// The statistics are gathered and the transform solved by CMU's own trainer (Debian package
// sphinxtrain: bw, mllr_solve), on features made by sphinx_fe (sphinxbase-utils) with the
// model's feat.params, from exactly the samples the decoder hears (denoised, with its noise
// floor: Recognition::audio). The PTM model's mixture weights ship only in the decoder's
// compressed form (sendump), which the trainer cannot read; write_mixture_weights expands it.
//
//   auto utts = voice::enrolment_utterances(recording, voice::enrolment_prompts(), ropt);
//   voice::estimate_adaptation(utts, "me.mllr", ropt.model_dir);   // a few seconds
//   ropt.adaptation = "me.mllr";                                    // every recogniser after

#include <cstdint>
#include <string>
#include <vector>

#include "voice/recognizer.h"
#include "voice/wav.h"

namespace semcage::voice {

/// The sentences a user reads to enrol: 30 everyday sentences (about two minutes) with no
/// command word in them, every word in the model's dictionary, every phone of the model read at
/// least twice.
const std::vector<std::string>& enrolment_prompts();

/// One sentence as read, and what the decoder heard of it.
struct EnrolmentUtterance {
  std::string text;                   ///< lower case, dictionary words separated by spaces
  std::vector<std::int16_t> samples;  ///< 16 kHz mono, as the decoder hears it
};

/// The utterances of `recording` (the prompts read in order, with a pause between them), cut by
/// the recogniser's VAD and taken as its decoder hears them (`options` as for recognition, so
/// the denoiser and the noise floor match). Pieces less than 0.4 s apart are one sentence.
/// Throws InputError naming `source` when the number
/// of utterances found is not the number of prompts (a sentence split by a long pause, or one
/// left out), with the times of those found.
std::vector<EnrolmentUtterance> enrolment_utterances(const Pcm& recording, const std::vector<std::string>& prompts,
                                                     RecognizerOptions options, const std::string& source = "<recording>");

struct EnrolmentReport {
  int utterances = 0;      ///< used for the estimate
  double seconds = 0.0;    ///< of speech in them
  std::vector<std::string> skipped;  ///< "sentence: why" (words the dictionary lacks)
};

/// Estimates the transform from `utterances` and writes it to `out_path` (a text MLLR file,
/// PocketSphinx's -mllr format). The file is replaced only when the estimate succeeded. Throws
/// VoiceError when a tool is missing (naming the Debian package) or fails (with its log), and
/// InputError when fewer than 10 utterances or 15 s of speech remain to estimate from.
EnrolmentReport estimate_adaptation(const std::vector<EnrolmentUtterance>& utterances, const std::string& out_path,
                                    const std::string& model_dir = "");

/// Reads an MLLR file and checks it fits the en-us model (one or more classes, 3 feature
/// streams of 13 dimensions, finite numbers). Throws InputError naming the file, line and value.
void check_adaptation(const std::string& path);

/// Expands PocketSphinx's compressed mixture weights (`sendump`: 8-bit negative log weights,
/// stream by codeword by senone) into a Sphinx-3 binary `mixture_weights` file (senone by stream
/// by codeword, float32), the form the trainer reads. Throws InputError on a malformed file.
void write_mixture_weights(const std::string& sendump_path, const std::string& out_path);

}  // namespace semcage::voice
