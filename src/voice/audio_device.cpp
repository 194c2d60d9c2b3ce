// PortAudio (R. Bencina and P. Burk, "PortAudio -- an open source cross platform audio API",
// ICMC 2001) for the microphone and the earcon.

#include "semcage/voice/audio_device.h"

#include <dlfcn.h>
#include <portaudio.h>

#include <cstdlib>
#include <mutex>

#include "semcage/voice/command_queue.h"
#include "semcage/voice/recognizer.h"

#if __has_include(<alsa/asoundlib.h>)
#include <alsa/asoundlib.h>
#define SEMCAGE_HAVE_ALSA 1
#endif

// Every PortAudio call that can fail: the message names the call, PortAudio's reason and the
// place.
#define SEMCAGE_PA_CHECK(call, what)                                                                       \
  do {                                                                                                     \
    const PaError semcage_pa_err = (call);                                                                 \
    if (semcage_pa_err < 0)                                                                                \
      throw ::semcage::voice::VoiceError(std::string(what) + ": " + Pa_GetErrorText(semcage_pa_err) +      \
                                         " (" #call " at " __FILE__ ":" + std::to_string(__LINE__) + ")"); \
  } while (0)

namespace semcage::voice {
namespace {

#ifdef SEMCAGE_HAVE_ALSA
// ALSA prints a paragraph to stderr for every virtual device PortAudio probes on a machine
// without sound hardware; the useful part is PortAudio's own answer.
void quiet_alsa(const char*, int, const char*, int, const char*, ...) {}
#endif

// PortAudio's JACK host probes for a JACK server at every start; without one, libjack prints five
// lines to stderr ("Cannot connect to server socket", "jack server is not running or cannot be
// started", ...) before anything semcage says, which users read as failures. libjack is loaded
// with PortAudio (not linked by semcage): its message callbacks are set through dlsym when it is
// there, and no server is started on its behalf.
void quiet_jack(const char*) {}

void quieten_jack() {
  ::setenv("JACK_NO_START_SERVER", "1", 0);
  void* jack = ::dlopen("libjack.so.0", RTLD_NOW | RTLD_NOLOAD);
  if (!jack) return;
  using SetFunction = void (*)(void (*)(const char*));
  for (const char* setter : {"jack_set_error_function", "jack_set_info_function"})
    if (void* f = ::dlsym(jack, setter)) reinterpret_cast<SetFunction>(f)(&quiet_jack);
  ::dlclose(jack);
}

/// One Pa_Initialize per user, matched by Pa_Terminate (PortAudio counts them itself).
class PortAudioSession {
public:
  PortAudioSession() {
#ifdef SEMCAGE_HAVE_ALSA
    static std::once_flag once;
    std::call_once(once, [] { snd_lib_error_set_handler(&quiet_alsa); });
#endif
    static std::once_flag jack_once;
    std::call_once(jack_once, quieten_jack);
    err_ = Pa_Initialize();
  }
  ~PortAudioSession() {
    if (err_ == paNoError) Pa_Terminate();
  }
  bool ok() const { return err_ == paNoError; }
  std::string error() const { return Pa_GetErrorText(err_); }

private:
  PaError err_;
};

std::string device_label(PaDeviceIndex i) {
  const PaDeviceInfo* d = Pa_GetDeviceInfo(i);
  if (!d) return "#" + std::to_string(i);
  const PaHostApiInfo* h = Pa_GetHostApiInfo(d->hostApi);
  return "#" + std::to_string(i) + " " + d->name + (h ? std::string(" (") + h->name + ")" : "");
}

}  // namespace

AudioDevices list_audio_devices() {
  AudioDevices out;
  PortAudioSession pa;
  if (!pa.ok()) {
    out.error = "PortAudio could not start: " + pa.error();
    return out;
  }
  out.ok = true;
  if (const PaDeviceIndex i = Pa_GetDefaultInputDevice(); i != paNoDevice) out.default_input = device_label(i);
  if (const PaDeviceIndex o = Pa_GetDefaultOutputDevice(); o != paNoDevice) out.default_output = device_label(o);
  const PaDeviceIndex n = Pa_GetDeviceCount();
  for (PaDeviceIndex i = 0; i < n; ++i)
    if (const PaDeviceInfo* d = Pa_GetDeviceInfo(i); d && d->maxInputChannels > 0)
      out.inputs.push_back(device_label(i));
  return out;
}

// ---- microphone ----

struct Microphone::Impl {
  PortAudioSession pa;
  PaStream* stream = nullptr;
  std::unique_ptr<StreamResampler> resampler;
  mutable std::mutex mutex;
  std::string error;
};

Microphone::Microphone(Sink sink, MicrophoneOptions options)
    : impl_(std::make_unique<Impl>()), sink_(std::move(sink)), options_(options) {
  if (!impl_->pa.ok()) throw VoiceError("no microphone: PortAudio could not start: " + impl_->pa.error());
  const PaDeviceIndex dev = options_.device >= 0 ? options_.device : Pa_GetDefaultInputDevice();
  if (dev == paNoDevice || dev >= Pa_GetDeviceCount())
    throw VoiceError(options_.device >= 0
                         ? "no microphone: there is no audio device #" + std::to_string(options_.device)
                         : std::string("no microphone: PortAudio finds no input device "
                                       "(is one plugged in, and is this user allowed to use it?)"));
  const PaDeviceInfo* info = Pa_GetDeviceInfo(dev);
  if (!info || info->maxInputChannels < 1)
    throw VoiceError("no microphone: " + device_label(dev) + " has no input channels");
  device_name_ = device_label(dev);

  PaStreamParameters in{};
  in.device = dev;
  in.channelCount = 1;
  in.sampleFormat = paInt16;
  in.suggestedLatency = info->defaultLowInputLatency;
  // 16 kHz when the device (or ALSA's plug layer) offers it; its own rate otherwise.
  double rate = kSampleRate;
  if (Pa_IsFormatSupported(&in, nullptr, rate) != paFormatIsSupported) rate = info->defaultSampleRate;
  device_rate_ = static_cast<int>(rate);
  if (device_rate_ != kSampleRate) impl_->resampler = std::make_unique<StreamResampler>(device_rate_, kSampleRate);
  const auto frames = static_cast<unsigned long>(options_.block * static_cast<std::size_t>(device_rate_) / kSampleRate);
  SEMCAGE_PA_CHECK(Pa_OpenStream(&impl_->stream, &in, nullptr, rate, frames, paClipOff, nullptr, nullptr),
                   "no microphone: cannot open " + device_name_);
  const PaError started = Pa_StartStream(impl_->stream);
  if (started < 0) {
    Pa_CloseStream(impl_->stream);
    impl_->stream = nullptr;
    SEMCAGE_PA_CHECK(started, "no microphone: cannot start " + device_name_);
  }
  running_ = true;
  thread_ = std::thread([this] { run(); });
}

void Microphone::run() {
  const auto frames = options_.block * static_cast<std::size_t>(device_rate_) / kSampleRate;
  std::vector<std::int16_t> buf(frames), out;
  while (running_) {
    const PaError e = Pa_ReadStream(impl_->stream, buf.data(), static_cast<unsigned long>(frames));
    if (e < 0 && e != paInputOverflowed) {  // an overflow loses samples but the stream goes on
      std::lock_guard lock(impl_->mutex);
      impl_->error = std::string("microphone stopped: ") + Pa_GetErrorText(e);
      running_ = false;
      break;
    }
    if (impl_->resampler) {
      out.clear();
      impl_->resampler->process(buf.data(), buf.size(), out);
      if (!out.empty()) sink_(out.data(), out.size());
    } else {
      sink_(buf.data(), buf.size());
    }
  }
}

std::string Microphone::error() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->error;
}

void Microphone::stop() {
  running_ = false;
  if (thread_.joinable()) thread_.join();
  if (impl_->stream) {
    Pa_StopStream(impl_->stream);
    Pa_CloseStream(impl_->stream);
    impl_->stream = nullptr;
  }
}

Microphone::~Microphone() { stop(); }

// ---- output ----

struct SoundPlayer::Impl {
  PortAudioSession pa;
  BlockingQueue<Pcm> sounds{8};
  std::thread worker;
};

SoundPlayer::SoundPlayer() : impl_(std::make_unique<Impl>()) {
  if (!impl_->pa.ok()) {
    why_ = "no sound output: PortAudio could not start: " + impl_->pa.error();
    return;
  }
  if (Pa_GetDefaultOutputDevice() == paNoDevice) {
    why_ = "no sound output device: acknowledgements are shown as text only";
    return;
  }
  available_ = true;
  impl_->worker = std::thread([this] {
    while (auto s = impl_->sounds.pop()) {
      PaStream* stream = nullptr;
      if (Pa_OpenDefaultStream(&stream, 0, 1, paInt16, s->sample_rate, paFramesPerBufferUnspecified, nullptr, nullptr) <
          0)
        continue;  // a busy device: this acknowledgement is lost, the next may play
      if (Pa_StartStream(stream) >= 0)
        Pa_WriteStream(stream, s->samples.data(), static_cast<unsigned long>(s->samples.size()));
      Pa_StopStream(stream);
      Pa_CloseStream(stream);
    }
  });
}

void SoundPlayer::play(const Pcm& sound) {
  if (available_) impl_->sounds.push(sound);
}

SoundPlayer::~SoundPlayer() {
  impl_->sounds.close();
  if (impl_->worker.joinable()) impl_->worker.join();
}

}  // namespace semcage::voice
