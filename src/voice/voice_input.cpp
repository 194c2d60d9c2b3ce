// The voice front-end service: audio source thread -> audio queue -> recogniser thread ->
// command queue -> the UI thread's poll(). Queues are the only channel between the threads
// (house style); the few values the UI reads (level, speech light, last phrase, error) are
// atomics or behind one mutex.

#include "semcage/voice/voice_input.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>

#include "semcage/core/error.h"
#include "semcage/core/parts.h"
#include "semcage/voice/audio_device.h"
#include "semcage/voice/audio_source.h"
#include "semcage/voice/command_queue.h"
#include "semcage/voice/earcon.h"
#include "semcage/voice/grammar.h"
#include "semcage/voice/recognizer.h"
#include "semcage/voice/wav.h"

namespace semcage::voice {
namespace {

struct AudioItem {
  enum Kind { Samples, Unheard, EndOfUtterance, EndOfSource } kind = Samples;  // Unheard: the key is up
  std::vector<std::int16_t> samples;
};

std::string describe(const Recognition& r) {
  if (r.accepted) return r.phrase;
  if (r.phrase.empty()) return "(nothing recognised)";
  if (r.phrase.rfind("ph_", 0) == 0 || r.phrase.find(" ph_") != std::string::npos) return "(not a command)";
  // A whole command, rejected for the speech around its words ("stop it now").
  if (!std::isnan(r.speech_outside_words_s)) return "(not a command: '" + r.phrase + "' with more speech around it)";
  return "(incomplete: " + r.phrase + ")";
}

}  // namespace

struct VoiceInput::Impl {
  VoiceInputOptions options;
  std::unique_ptr<Recognizer> recognizer;
  CommandQueue commands{64};
  BlockingQueue<AudioItem> audio{500};  // 10 s: a stalled recogniser drops the oldest live audio
  bool fast_file = false;               // a WAV read as fast as it is decoded: nothing dropped
  std::unique_ptr<AudioSource> source;
  std::unique_ptr<SoundPlayer> player;
  Pcm earcon;
  std::thread worker;

  std::atomic<bool> stopping{false}, ptt_mode{false}, held{false}, finished{false}, speech{false}, failed{false};

  mutable std::mutex mutex;  // guards the members below
  std::string error, last_phrase, source_name;
  std::unique_ptr<Grammar> pending_grammar;

  bool listening() const { return !ptt_mode || held; }

  void fail(const std::string& message) {
    std::lock_guard lock(mutex);
    if (error.empty()) error = message;
    failed = true;
  }

  // The source side of push-to-talk: a block captured before the key came up is still decoded,
  // and none captured after it; those go to the recogniser as unheard, for its noise floor.
  void captured(const std::int16_t* s, std::size_t n) {
    AudioItem block{listening() ? AudioItem::Samples : AudioItem::Unheard, std::vector<std::int16_t>(s, s + n)};
    // A WAV fed as fast as it is decoded waits for the recogniser: dropping the oldest audio
    // lost every command but the last 10 s of a longer file. Live audio (the microphone, a WAV
    // at real-time pace) must not block its thread: a stalled recogniser loses the oldest.
    if (fast_file)
      audio.push_waiting(std::move(block));
    else
      audio.push(std::move(block));
  }

  void run() {
    try {
      while (true) {
        {
          std::unique_ptr<Grammar> g;
          {
            std::lock_guard lock(mutex);
            g = std::move(pending_grammar);
          }
          if (g) recognizer->set_grammar(*g);
        }
        auto item = audio.pop_for(std::chrono::milliseconds(50));
        if (!item) {
          if (audio.closed()) break;
          continue;
        }
        switch (item->kind) {
          case AudioItem::Samples:
          case AudioItem::Unheard:
            if (recognizer->listening() != (item->kind == AudioItem::Samples))
              recognizer->set_listening(item->kind == AudioItem::Samples);
            recognizer->feed(item->samples.data(), item->samples.size());
            break;
          case AudioItem::EndOfUtterance:
            recognizer->flush();
            break;
          case AudioItem::EndOfSource:
            recognizer->flush();
            finished = true;
            break;
        }
        speech = recognizer->in_speech();
      }
    } catch (const std::exception& e) {
      fail(e.what());
    }
    speech = false;
  }
};

VoiceInput::VoiceInput(VoiceInputOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.options = std::move(options);
  m.ptt_mode = m.options.push_to_talk;
  try {
    // The cheap checks first, so that the message is about what the user gave.
    const bool from_wav = m.options.source == VoiceInputOptions::Source::WavFile;
    if (from_wav && m.options.wav_path.empty()) throw VoiceError("no WAV file given for voice input");
    AudioSourceOptions so;
    if (from_wav) so.wav = read_wav_16k(m.options.wav_path);  // before the model loads
    RecognizerOptions ropt;
    ropt.model_dir = m.options.model_dir;
    ropt.adaptation = m.options.adaptation;
    m.recognizer = std::make_unique<Recognizer>(ropt);
    GrammarOptions gopt;
    gopt.save_path = m.options.save_path;
    m.recognizer->set_grammar(build_grammar(m.recognizer->dictionary(), m.options.parts, gopt));
    m.options.parts = nullptr;  // not kept: the caller's hierarchy may go away
    m.recognizer->attach_queue(&m.commands);
    m.recognizer->on_result = [&m](const Recognition& r) {
      {
        std::lock_guard lock(m.mutex);
        m.last_phrase = describe(r);
      }
      if (r.accepted && m.player) m.player->play(m.earcon);
    };
    if (m.options.earcon) {
      m.player = std::make_unique<SoundPlayer>();
      if (m.player->available())
        m.earcon = make_earcon();
      else
        m.player.reset();  // no output device: the text alone says "heard you"
    }
    m.worker = std::thread([&m] { m.run(); });
    so.microphone = !from_wav;
    so.wav_path = m.options.wav_path;
    so.realtime = m.options.realtime;
    m.fast_file = from_wav && !m.options.realtime;
    so.device = m.options.device;
    m.source = std::make_unique<AudioSource>(
        std::move(so), [&m](const std::int16_t* s, std::size_t n) { m.captured(s, n); },
        [&m] {
          if (m.fast_file)
            m.audio.push_waiting({AudioItem::EndOfSource, {}});
          else
            m.audio.push({AudioItem::EndOfSource, {}});
        });
    std::lock_guard lock(m.mutex);
    m.source_name = m.source->name();
  } catch (const std::exception& e) {  // VoiceError, InputError: one message, no voice
    m.source.reset();
    m.audio.close();
    if (m.worker.joinable()) m.worker.join();
    m.recognizer.reset();
    m.fail(e.what());
  }
}

VoiceInput::~VoiceInput() {
  Impl& m = *impl_;
  m.stopping = true;
  m.audio.close();                 // first: a feeder waiting for room in it returns
  if (m.source) m.source->stop();  // no more captured() calls after this
  if (m.worker.joinable()) m.worker.join();
}

bool VoiceInput::ok() const {
  if (impl_->failed) return false;
  if (impl_->source && !impl_->source->error().empty()) return false;
  return true;
}

std::string VoiceInput::error() const {
  std::lock_guard lock(impl_->mutex);
  if (!impl_->error.empty()) return impl_->error;
  if (impl_->source) return impl_->source->error();
  return {};
}

std::string VoiceInput::source_name() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->source_name;
}

std::vector<std::string> VoiceInput::set_model(const PartHierarchy* parts, const std::string& save_path) {
  std::vector<std::string> messages;
  if (!impl_->recognizer) return messages;
  GrammarOptions gopt;
  gopt.save_path = save_path;
  // The dictionary is immutable once loaded, so the grammar is built here, on the caller's thread.
  auto grammar = std::make_unique<Grammar>(build_grammar(impl_->recognizer->dictionary(), parts, gopt));
  for (const auto& u : grammar->unspeakable) {
    std::string line = "part '" + u.tag + "' cannot be said: ";
    if (u.missing_words.empty()) {
      line += "its name has no letters or digits";
    } else {
      line += "not in the pronouncing dictionary:";
      for (const auto& w : u.missing_words) line += " '" + w + "'";
    }
    messages.push_back(line);
  }
  for (const auto& n : grammar->notes) messages.push_back(n);
  std::lock_guard lock(impl_->mutex);
  impl_->pending_grammar = std::move(grammar);
  return messages;
}

std::optional<std::string> VoiceInput::poll() {
  if (auto c = impl_->commands.try_pop()) return std::move(c->text);
  return std::nullopt;
}

void VoiceInput::set_push_to_talk(bool held) {
  Impl& m = *impl_;
  const bool was = m.held.exchange(held);
  // Released: whatever was said is complete. Queued behind the audio captured while held.
  if (was && !held && m.ptt_mode) m.audio.push({AudioItem::EndOfUtterance, {}});
}

void VoiceInput::set_push_to_talk_mode(bool push_to_talk) {
  Impl& m = *impl_;
  const bool was = m.ptt_mode.exchange(push_to_talk);
  if (!was && push_to_talk && !m.held) m.audio.push({AudioItem::EndOfUtterance, {}});
}

bool VoiceInput::push_to_talk_mode() const { return impl_->ptt_mode; }
double VoiceInput::input_level_db() const { return impl_->source ? impl_->source->level_db() : -200.0; }
bool VoiceInput::in_speech() const { return impl_->speech; }
bool VoiceInput::finished() const { return impl_->finished; }

std::string VoiceInput::last_phrase() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->last_phrase;
}

}  // namespace semcage::voice
