// Earcons: M. Blattner, D. Sumikawa, R. Greenberg, "Earcons and icons: their structure and
// common design principles", Human-Computer Interaction 4(1), 1989 -- short, abstract, pitched
// motifs; a rising one for confirmation.

#include "semcage/voice/earcon.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace semcage::voice {
namespace {

void tone(std::vector<std::int16_t>& out, int rate, double hz, std::size_t n, double amplitude) {
  const std::size_t fade = std::min<std::size_t>(n / 4, static_cast<std::size_t>(rate / 200));  // 5 ms
  for (std::size_t i = 0; i < n; ++i) {
    double env = 1.0;
    if (i < fade) env = 0.5 - 0.5 * std::cos(std::numbers::pi * double(i) / double(fade));
    if (i + fade >= n) env = std::min(env, 0.5 - 0.5 * std::cos(std::numbers::pi * double(n - 1 - i) / double(fade)));
    const double v = amplitude * env * std::sin(2.0 * std::numbers::pi * hz * double(i) / rate);
    out.push_back(static_cast<std::int16_t>(std::lround(v * 32767.0)));
  }
}

}  // namespace

Pcm make_earcon(const EarconOptions& o) {
  Pcm p;
  p.sample_rate = o.sample_rate;
  const auto n = static_cast<std::size_t>(std::lround(o.duration_s * o.sample_rate));
  tone(p.samples, o.sample_rate, o.first_hz, n / 2, o.amplitude);
  tone(p.samples, o.sample_rate, o.second_hz, n - n / 2, o.amplitude);
  return p;
}

Pcm make_reject_earcon(const EarconOptions& o) {
  Pcm p;
  p.sample_rate = o.sample_rate;
  tone(p.samples, o.sample_rate, 330.0, static_cast<std::size_t>(std::lround(o.duration_s * o.sample_rate)),
       o.amplitude);
  return p;
}

}  // namespace semcage::voice
