#include "semcage/voice/audio_source.h"

#include <chrono>
#include <cmath>

#include "semcage/voice/audio_device.h"

namespace semcage::voice {

namespace {
constexpr std::size_t kBlock = 320;  // 20 ms at 16 kHz, as the microphone delivers it
}

AudioSource::AudioSource(AudioSourceOptions options, Sink deliver, std::function<void()> on_end) {
  Sink sink = [this, deliver = std::move(deliver)](const std::int16_t* s, std::size_t n) {
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) sum += double(s[i]) * s[i];
    level_ = n ? 10.0 * std::log10(sum / double(n) / (32768.0 * 32768.0) + 1e-20) : -200.0;
    deliver(s, n);
  };
  if (options.microphone) {
    MicrophoneOptions mo;
    mo.device = options.device;
    microphone_ = std::make_unique<Microphone>(std::move(sink), mo);
    name_ = microphone_->device_name() + " at " + std::to_string(microphone_->device_rate()) + " Hz";
    return;
  }
  wav_ = options.wav.samples.empty() ? read_wav_16k(options.wav_path) : std::move(options.wav);
  name_ = options.wav_path;
  feeder_ = std::thread([this, sink = std::move(sink), on_end = std::move(on_end), realtime = options.realtime] {
    const auto start = std::chrono::steady_clock::now();
    const auto& s = wav_.samples;
    for (std::size_t i = 0; i < s.size() && !stopping_; i += kBlock) {
      if (realtime)  // block i is due when its first sample would have been spoken
        std::this_thread::sleep_until(start +
                                      std::chrono::microseconds(static_cast<long long>(i) * 1000000 / kSampleRate));
      sink(s.data() + i, std::min(kBlock, s.size() - i));
    }
    if (!stopping_ && on_end) on_end();
  });
}

AudioSource::~AudioSource() { stop(); }

void AudioSource::stop() {
  std::lock_guard lock(stop_mutex_);
  stopping_ = true;
  if (microphone_) microphone_->stop();
  if (feeder_.joinable() && feeder_.get_id() != std::this_thread::get_id()) feeder_.join();
}

std::string AudioSource::error() const { return microphone_ ? microphone_->error() : std::string(); }

}  // namespace semcage::voice
