// Spectral Wiener filtering with the decision-directed a-priori SNR (Ephraim & Malah, IEEE
// TASSP 32(6), 1984) and a minimum-statistics noise estimate (Martin, IEEE TSAP 9(5), 2001):
// sqrt-Hann windows at 50 % overlap, so analysis times synthesis sums to one and a gain of 1
// everywhere gives back the input exactly (delayed).

#include "semcage/voice/denoise.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

namespace semcage::voice {
namespace {

// In-place iterative radix-2 FFT; `inverse` conjugates the twiddles and divides by n.
void fft(std::vector<std::complex<double>>& a, bool inverse) {
  const std::size_t n = a.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const double ang = 2.0 * std::numbers::pi / double(len) * (inverse ? 1.0 : -1.0);
    const std::complex<double> wl(std::cos(ang), std::sin(ang));
    for (std::size_t i = 0; i < n; i += len) {
      std::complex<double> w(1.0, 0.0);
      for (std::size_t k = 0; k < len / 2; ++k) {
        const auto u = a[i + k], v = a[i + k + len / 2] * w;
        a[i + k] = u + v;
        a[i + k + len / 2] = u - v;
        w *= wl;
      }
    }
  }
  if (inverse)
    for (auto& x : a) x /= double(n);
}

constexpr int kSubWindows = 8;  // Martin's U: the minimum window is kept as U sub-window minima

}  // namespace

Denoiser::Denoiser(DenoiseOptions options) : options_(options) {
  assert(options_.frame >= 16 && (options_.frame & (options_.frame - 1)) == 0);
  hop_ = options_.frame / 2;
  window_.resize(static_cast<std::size_t>(options_.frame));
  for (int i = 0; i < options_.frame; ++i)
    window_[static_cast<std::size_t>(i)] =
        std::sqrt(0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * i / options_.frame));  // periodic Hann
  reset();
}

void Denoiser::reset() {
  const auto n = static_cast<std::size_t>(options_.frame), bins = n / 2 + 1;
  input_.assign(n, 0.0f);
  overlap_.assign(n, 0.0);
  spectrum_.assign(n, {0.0, 0.0});
  smoothed_.assign(bins, 0.0);
  noise_.assign(bins, 0.0);
  last_gain2_snr_.assign(bins, 0.0);
  current_min_.assign(bins, 0.0);
  minima_.clear();
  pending_ = 0;
  sub_count_ = 0;
  frames_ = 0;
  primed_ = false;
}

void Denoiser::process(const std::int16_t* in, std::size_t n, std::vector<std::int16_t>& out) {
  const auto h = static_cast<std::size_t>(hop_);
  const std::size_t base = input_.size() - h;  // where the current hop's samples go
  for (std::size_t i = 0; i < n; ++i) {
    input_[base + static_cast<std::size_t>(pending_)] = float(in[i]);
    if (static_cast<std::size_t>(++pending_) == h) {
      frame(out);
      std::copy(input_.begin() + static_cast<std::ptrdiff_t>(h), input_.end(), input_.begin());
      pending_ = 0;
    }
  }
}

void Denoiser::flush(std::vector<std::int16_t>& out) {
  // Enough silence to push every held sample through: the delay, then up to a hop boundary.
  const std::vector<std::int16_t> zeros(static_cast<std::size_t>(latency() + (pending_ ? hop_ - pending_ : 0)), 0);
  process(zeros.data(), zeros.size(), out);
}

void Denoiser::frame(std::vector<std::int16_t>& out) {
  const auto n = static_cast<std::size_t>(options_.frame), bins = n / 2 + 1, h = static_cast<std::size_t>(hop_);
  for (std::size_t i = 0; i < n; ++i) spectrum_[i] = {double(input_[i]) * window_[i], 0.0};
  fft(spectrum_, false);

  // Noise: a sliding minimum of the smoothed periodogram, kept as kSubWindows sub-window minima.
  const int sub_len = std::max(1, options_.window_frames / kSubWindows);
  for (std::size_t k = 0; k < bins; ++k) {
    const double p = std::norm(spectrum_[k]);
    smoothed_[k] = primed_ ? options_.smoothing * smoothed_[k] + (1.0 - options_.smoothing) * p : p;
    current_min_[k] = sub_count_ == 0 ? smoothed_[k] : std::min(current_min_[k], smoothed_[k]);
  }
  primed_ = true;
  if (++sub_count_ == sub_len) {
    minima_.push_back(current_min_);
    if (minima_.size() > kSubWindows) minima_.pop_front();
    sub_count_ = 0;
  }
  for (std::size_t k = 0; k < bins; ++k) {
    double m = sub_count_ ? current_min_[k] : minima_.back()[k];
    for (const auto& sub : minima_) m = std::min(m, sub[k]);
    noise_[k] = options_.bias * m;
  }
  ++frames_;

  // Gains: Wiener on the decision-directed a-priori SNR; no noise, no change.
  for (std::size_t k = 0; k < bins; ++k) {
    const double lambda = options_.over_subtraction * noise_[k];
    double gain = 1.0;
    if (lambda > 1e-3) {
      const double post = std::norm(spectrum_[k]) / lambda;  // a-posteriori SNR
      const double prio = options_.decision_directed * last_gain2_snr_[k] +
                          (1.0 - options_.decision_directed) * std::max(post - 1.0, 0.0);
      gain = std::max(prio / (1.0 + prio), options_.min_gain);
      last_gain2_snr_[k] = gain * gain * post;
    } else {
      last_gain2_snr_[k] = 0.0;
    }
    spectrum_[k] *= gain;
    if (k > 0 && k < n / 2) spectrum_[n - k] = std::conj(spectrum_[k]);  // keep the output real
  }
  fft(spectrum_, true);

  for (std::size_t i = 0; i < n; ++i) overlap_[i] += spectrum_[i].real() * window_[i];
  for (std::size_t i = 0; i < h; ++i)
    out.push_back(static_cast<std::int16_t>(std::clamp(std::lround(overlap_[i]), -32768L, 32767L)));
  std::copy(overlap_.begin() + static_cast<std::ptrdiff_t>(h), overlap_.end(), overlap_.begin());
  std::fill(overlap_.end() - static_cast<std::ptrdiff_t>(h), overlap_.end(), 0.0);
}

}  // namespace semcage::voice
