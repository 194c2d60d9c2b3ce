#pragma once
// Speaker and room adaptation ("enrolment"): the user reads a few sentences where they will
// use the headset, and the acoustic model's Gaussians (means, variances) and mixture weights
// are re-estimated from them by maximum a posteriori adaptation -- J.-L. Gauvain and C.-H. Lee,
// "Maximum a posteriori estimation for multivariate Gaussian mixture observations of Markov
// chains", IEEE Transactions on Speech and Audio Processing 2(2), 1994: each parameter moves
// towards what the user's speech says in proportion to how much of it that parameter saw, and
// stays the speaker-independent one where it saw none. The result is a model directory of the
// user's own, which the decoder loads instead of the stock one (RecognizerOptions::adaptation).
// It fits this voice, this microphone and this room's noise at once; enrol again when one of
// them changes. (A global MLLR transform of the means was measured first and gained two thirds
// as much under noise; docs/voice.md.)
//
// The statistics are gathered and the parameters re-estimated by CMU's own trainer (Debian
// package sphinxtrain: bw, map_adapt), on features made by sphinx_fe (sphinxbase-utils) with the
// model's feat.params, from exactly the samples the decoder hears (denoised, with its noise
// floor: Recognition::audio). The PTM model's mixture weights ship only in the decoder's
// compressed form (sendump), which the trainer cannot read; write_mixture_weights expands it.
//
//   auto utts = voice::enrolment_utterances(recording, voice::enrolment_prompts(), ropt);
//   voice::estimate_adaptation(utts, "me.enrolment", ropt.model_dir);   // a few seconds
//   ropt.adaptation = "me.enrolment";                                    // every recogniser after

#include <cstdint>
#include <string>
#include <vector>

#include "semcage/voice/recognizer.h"
#include "semcage/voice/wav.h"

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

/// Pieces of one read sentence less than this apart (a stop closure or a breath under the VAD's
/// threshold) are one sentence: the reader is asked to pause for a second between sentences.
inline constexpr double kEnrolmentJoinSeconds = 0.4;

/// `options` as they are for cutting enrolment sentences: each utterance's samples kept, and no
/// early end after a pause that follows what sounds like a command ("stop the car").
RecognizerOptions enrolment_options(RecognizerOptions options);

/// The utterances of `recording` (the prompts read in order, with a pause between them), cut by
/// the recogniser's VAD and taken as its decoder hears them (`options` as for recognition, so
/// the denoiser and the noise floor match). Pieces less than 0.4 s apart are one sentence.
/// Throws InputError naming `source` when the number
/// of utterances found is not the number of prompts (a sentence split by a long pause, or one
/// left out), with the times of those found.
std::vector<EnrolmentUtterance> enrolment_utterances(const Pcm& recording, const std::vector<std::string>& prompts,
                                                     RecognizerOptions options,
                                                     const std::string& source = "<recording>");

/// What estimate_adaptation used, and what it skipped.
struct EnrolmentReport {
  int utterances = 0;                ///< used for the estimate
  double seconds = 0.0;              ///< of speech in them
  std::vector<std::string> skipped;  ///< "sentence: why" (words the dictionary lacks)
};

/// Adapts the model to `utterances` and writes the adapted model to the directory `out_dir`
/// (about 12 MB: the adapted means, variances and mixture weights, and copies of the stock
/// model's other files). A directory there from an earlier enrolment is replaced only when the
/// new one is complete. Throws VoiceError when a tool is missing (naming the Debian package) or
/// fails (with its log, which is kept), and InputError when fewer than 10 utterances or 15 s of
/// speech remain to adapt from.
EnrolmentReport estimate_adaptation(const std::vector<EnrolmentUtterance>& utterances, const std::string& out_dir,
                                    const std::string& model_dir = "");

/// Checks that `dir` is an enrolment of the en-us model in `model_dir` (default_model_dir() when
/// empty): every file the decoder loads is there, and the means, variances and mixture weights
/// have the stock model's shape. Throws InputError naming the file and what is wrong.
void check_adaptation(const std::string& dir, const std::string& model_dir = "");

/// True when `dir` holds an enrolment that check_adaptation accepts (false when it does not
/// exist). For front ends that look for the user's enrolment where it is usually kept.
bool is_enrolment(const std::string& dir, const std::string& model_dir = "");

/// Expands PocketSphinx's compressed mixture weights (`sendump`: 8-bit negative log weights,
/// stream by codeword by senone) into a Sphinx-3 binary `mixture_weights` file (senone by stream
/// by codeword, float32), the form the trainer reads. Throws InputError on a malformed file.
void write_mixture_weights(const std::string& sendump_path, const std::string& out_path);

}  // namespace semcage::voice
