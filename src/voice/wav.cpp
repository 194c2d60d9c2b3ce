// WAV reading and writing; windowed-sinc resampling after J. O. Smith, "Digital Audio
// Resampling Home Page" (CCRMA, Stanford, 2002), with a Kaiser window (Kaiser & Schafer 1980).

#include "semcage/voice/wav.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "semcage/core/error.h"

namespace semcage::voice {
namespace {

std::uint32_t u32(const unsigned char* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}
std::uint16_t u16(const unsigned char* p) { return std::uint16_t(p[0] | p[1] << 8); }

std::string format_name(int tag) {
  switch (tag) {
    case 0x0002:
      return "Microsoft ADPCM";
    case 0x0006:
      return "A-law";
    case 0x0007:
      return "mu-law";
    case 0x0011:
      return "IMA ADPCM";
    case 0x0031:
      return "GSM 6.10";
    case 0x0055:
      return "MP3";
    default: {
      std::ostringstream s;
      s << "format tag 0x" << std::hex << tag;
      return s.str();
    }
  }
}

constexpr const char* kConvertHint = "; convert it with: sox in.wav -r 16000 -c 1 -b 16 -e signed-integer out.wav";

// Modified Bessel function of the first kind, order 0, by its power series (converges fast for
// the beta used here).
double bessel_i0(double x) {
  double sum = 1.0, term = 1.0;
  for (int k = 1; k < 50; ++k) {
    term *= (x / (2.0 * k)) * (x / (2.0 * k));
    sum += term;
    if (term < 1e-12 * sum) break;
  }
  return sum;
}

}  // namespace

Pcm read_wav(std::istream& in, const std::string& source, WavInfo* info) {
  auto fail = [&](const std::string& what) -> void { throw InputError(source, what); };
  unsigned char head[12];
  if (!in.read(reinterpret_cast<char*>(head), 12)) fail("not a WAV file: shorter than a RIFF header (12 bytes)");
  if (std::memcmp(head, "RIFF", 4) != 0 || std::memcmp(head + 8, "WAVE", 4) != 0)
    fail("not a WAV file: it does not start with RIFF....WAVE" + std::string(kConvertHint));

  WavInfo wi;
  bool have_fmt = false;
  int block_align = 0;
  for (;;) {
    unsigned char ch[8];
    if (!in.read(reinterpret_cast<char*>(ch), 8)) {
      fail(have_fmt ? "no 'data' chunk: the file holds no samples" : "no 'fmt ' chunk before the end of the file");
    }
    const std::string id(reinterpret_cast<char*>(ch), 4);
    const std::uint32_t size = u32(ch + 4);
    if (id == "fmt ") {
      if (size < 16) fail("'fmt ' chunk too short (" + std::to_string(size) + " bytes, need 16)");
      std::vector<unsigned char> f(size);
      if (!in.read(reinterpret_cast<char*>(f.data()), size)) fail("'fmt ' chunk cut short");
      if (size & 1u) in.ignore(1);
      wi.format = u16(&f[0]);
      wi.channels = u16(&f[2]);
      wi.sample_rate = static_cast<int>(u32(&f[4]));
      block_align = u16(&f[12]);
      wi.bits_per_sample = u16(&f[14]);
      if (wi.format == 0xFFFE) {
        if (size < 40) fail("WAVE_FORMAT_EXTENSIBLE 'fmt ' chunk too short");
        wi.format = u16(&f[24]);  // the first two bytes of the sub-format GUID are the tag
      }
      if (wi.format != 1 && wi.format != 3) fail("unsupported WAV encoding: " + format_name(wi.format) + kConvertHint);
      if (wi.channels < 1) fail("WAV header gives 0 channels");
      if (wi.sample_rate < 1000 || wi.sample_rate > 768000)
        fail("WAV header gives an implausible sample rate of " + std::to_string(wi.sample_rate) + " Hz");
      const bool ok_bits = wi.format == 1 ? (wi.bits_per_sample == 8 || wi.bits_per_sample == 16 ||
                                             wi.bits_per_sample == 24 || wi.bits_per_sample == 32)
                                          : (wi.bits_per_sample == 32 || wi.bits_per_sample == 64);
      if (!ok_bits)
        fail("unsupported WAV sample size: " + std::to_string(wi.bits_per_sample) + " bits " +
             (wi.format == 1 ? "integer" : "float") + kConvertHint);
      if (block_align != wi.channels * wi.bits_per_sample / 8)
        fail("WAV header is inconsistent: block align " + std::to_string(block_align) + " for " +
             std::to_string(wi.channels) + " channels of " + std::to_string(wi.bits_per_sample) + " bits");
      have_fmt = true;
    } else if (id == "data") {
      if (!have_fmt) fail("'data' chunk before the 'fmt ' chunk");
      // A size of 0 or 0xFFFFFFFF is what streaming writers leave: read to the end.
      std::vector<unsigned char> bytes;
      if (size == 0 || size == 0xFFFFFFFFu) {
        bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
      } else {
        bytes.resize(size);
        in.read(reinterpret_cast<char*>(bytes.data()), size);
        bytes.resize(static_cast<std::size_t>(in.gcount()));
      }
      const std::size_t frames = bytes.size() / static_cast<std::size_t>(block_align);
      wi.frames = frames;
      Pcm out;
      out.sample_rate = wi.sample_rate;
      out.samples.resize(frames);
      const int bps = wi.bits_per_sample / 8;
      for (std::size_t i = 0; i < frames; ++i) {
        double acc = 0.0;
        for (int c = 0; c < wi.channels; ++c) {
          const unsigned char* p = &bytes[(i * wi.channels + c) * bps];
          double v = 0.0;  // in [-1, 1)
          if (wi.format == 1) {
            switch (bps) {
              case 1:
                v = (int(p[0]) - 128) / 128.0;
                break;
              case 2:
                v = std::int16_t(u16(p)) / 32768.0;
                break;
              case 3:  // three bytes only: reading four would run past the last sample
                v = (std::int32_t(std::uint32_t(p[0]) << 8 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[2]) << 24) >>
                     8) /
                    8388608.0;
                break;
              default:
                v = std::int32_t(u32(p)) / 2147483648.0;
                break;
            }
          } else if (bps == 4) {
            float f;
            const std::uint32_t bits = u32(p);
            std::memcpy(&f, &bits, 4);
            v = f;
          } else {
            const std::uint64_t bits = std::uint64_t(u32(p)) | std::uint64_t(u32(p + 4)) << 32;
            double d;
            std::memcpy(&d, &bits, 8);
            v = d;
          }
          if (!std::isfinite(v)) v = 0.0;
          acc += v;
        }
        // Scaled by 32768 so 16-bit input comes back bit-exact.
        const double m = std::clamp(std::lround(acc / wi.channels * 32768.0), -32768L, 32767L);
        out.samples[i] = static_cast<std::int16_t>(m);
      }
      if (info) *info = wi;
      return out;
    } else {
      // LIST, fact, cue ...: skip (chunks are padded to even sizes).
      in.ignore(static_cast<std::streamsize>(size) + (size & 1u));
      if (!in) fail("chunk '" + id + "' runs past the end of the file");
    }
  }
}

Pcm read_wav(const std::string& path, WavInfo* info) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path, std::string("cannot open: ") + std::strerror(errno));
  return read_wav(f, path, info);
}

Pcm read_wav_16k(const std::string& path, WavInfo* info) {
  Pcm p = read_wav(path, info);
  return p.sample_rate == kSampleRate ? p : resample(p, kSampleRate);
}

Pcm read_raw_s16le(std::istream& in, int sample_rate) {
  Pcm out;
  out.sample_rate = sample_rate;
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  out.samples.resize(bytes.size() / 2);
  for (std::size_t i = 0; i < out.samples.size(); ++i) out.samples[i] = std::int16_t(u16(&bytes[2 * i]));
  return out;
}

void write_wav(std::ostream& out, const Pcm& pcm) {
  auto put32 = [&](std::uint32_t v) {
    const char b[4] = {char(v), char(v >> 8), char(v >> 16), char(v >> 24)};
    out.write(b, 4);
  };
  auto put16 = [&](std::uint16_t v) {
    const char b[2] = {char(v), char(v >> 8)};
    out.write(b, 2);
  };
  const auto data_bytes = static_cast<std::uint32_t>(pcm.samples.size() * 2);
  out.write("RIFF", 4);
  put32(36 + data_bytes);
  out.write("WAVEfmt ", 8);
  put32(16);
  put16(1);
  put16(1);
  put32(static_cast<std::uint32_t>(pcm.sample_rate));
  put32(static_cast<std::uint32_t>(pcm.sample_rate * 2));
  put16(2);
  put16(16);
  out.write("data", 4);
  put32(data_bytes);
  for (const std::int16_t s : pcm.samples) put16(static_cast<std::uint16_t>(s));
}

void write_wav(const std::string& path, const Pcm& pcm) {
  std::ofstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
  write_wav(f, pcm);
  if (!f) throw std::runtime_error(path + ": write failed");
}

// ---- resampling ----

StreamResampler::StreamResampler(int from_rate, int to_rate) : from_(from_rate), to_(to_rate) {
  if (from_rate <= 0 || to_rate <= 0) throw std::invalid_argument("sample rates must be positive");
  // Below the lower Nyquist, with a little room for the transition band.
  cutoff_ = std::min(1.0, double(to_rate) / from_rate) * 0.95;
  half_ = static_cast<int>(std::ceil(16.0 / cutoff_));
  constexpr int kTable = 4096;
  constexpr double kBeta = 8.0;
  table_.resize(kTable + 1);
  const double norm = bessel_i0(kBeta);
  for (int i = 0; i <= kTable; ++i) {
    const double x = double(i) / kTable;  // |u| / half
    table_[static_cast<std::size_t>(i)] =
        static_cast<float>(bessel_i0(kBeta * std::sqrt(std::max(0.0, 1.0 - x * x))) / norm);
  }
  // Start with half_ zeros of history so the first outputs see a silent past.
  history_.assign(static_cast<std::size_t>(half_), 0.0f);
  base_ = -half_;
}

void StreamResampler::process(const std::int16_t* in, std::size_t n, std::vector<std::int16_t>& out) {
  for (std::size_t i = 0; i < n; ++i) history_.push_back(in[i]);
  const double step = double(from_) / to_;
  const double end = base_ + double(history_.size());  // one past the last input position held
  const int kTable = static_cast<int>(table_.size()) - 1;
  while (std::floor(next_) + half_ < end) {
    const double t = next_;
    const long lo = static_cast<long>(std::floor(t)) - half_ + 1;
    const long hi = static_cast<long>(std::floor(t)) + half_;
    double acc = 0.0;
    for (long k = lo; k <= hi; ++k) {
      const double u = t - double(k);
      const double au = std::abs(u);
      if (au >= half_) continue;
      const double x = cutoff_ * u;
      const double sinc = x == 0.0 ? 1.0 : std::sin(std::numbers::pi * x) / (std::numbers::pi * x);
      const double wpos = au / half_ * kTable;
      const int wi = static_cast<int>(wpos);
      const double wf = wpos - wi;
      const double w = table_[static_cast<std::size_t>(wi)] * (1.0 - wf) +
                       table_[static_cast<std::size_t>(std::min(wi + 1, kTable))] * wf;
      const long idx = k - static_cast<long>(base_);
      const double xv =
          idx >= 0 && idx < static_cast<long>(history_.size()) ? history_[static_cast<std::size_t>(idx)] : 0.0;
      acc += xv * cutoff_ * sinc * w;
    }
    out.push_back(static_cast<std::int16_t>(std::clamp(std::lround(acc), -32768L, 32767L)));
    next_ += step;
  }
  // Drop what no later output can reach.
  const long keep_from = static_cast<long>(std::floor(next_)) - half_;
  const long drop = keep_from - static_cast<long>(base_);
  if (drop > 0) {
    history_.erase(history_.begin(), history_.begin() + std::min<long>(drop, static_cast<long>(history_.size())));
    base_ += double(drop);
  }
}

Pcm resample(const Pcm& in, int target_rate) {
  Pcm out;
  out.sample_rate = target_rate;
  if (in.sample_rate == target_rate) {
    out.samples = in.samples;
    return out;
  }
  StreamResampler r(in.sample_rate, target_rate);
  r.process(in.samples.data(), in.samples.size(), out.samples);
  // Flush the kernel's tail with silence, then cut to the exact length.
  const std::vector<std::int16_t> zeros(static_cast<std::size_t>(4 * (in.sample_rate / target_rate + 1) * 64), 0);
  r.process(zeros.data(), zeros.size(), out.samples);
  const auto want = static_cast<std::size_t>(std::llround(double(in.samples.size()) * target_rate / in.sample_rate));
  out.samples.resize(want);
  return out;
}

}  // namespace semcage::voice
