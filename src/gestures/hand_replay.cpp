#include "semcage/gestures/hand_replay.h"

#include <algorithm>
#include <utility>

#include "semcage/core/error.h"
#include "semcage/gestures/hand_stream.h"

namespace semcage::gestures {

HandReplay::HandReplay(std::vector<TrackingFrame> frames, std::string source)
    : frames_(std::move(frames)), source_(std::move(source)) {}

HandReplay HandReplay::load(const std::string& path) { return HandReplay(read_hand_stream(path), path); }

void HandReplay::attach(EditSession& session, double pick_radius) {
  session_ = &session;
  View first;
  for (const TrackingFrame& f : frames_)
    if (f.view.valid) {
      first = f.view;
      break;
    }
  driver_.place(session, first);
  driver_.pick_radius = pick_radius;
  restart();
}

double HandReplay::duration() const { return frames_.empty() ? 0.0 : frames_.back().t - frames_.front().t; }

void HandReplay::restart() {
  driver_.reset();
  next_ = 0;
  clock_ = 0.0;
  flash_until_ = -1.0;
}

HandDriver::Step HandReplay::advance(double dt) {
  if (!playing || dt <= 0.0) return {};
  HandDriver::Step s = play_until(clock_ + dt * speed);
  if (finished() && loop && !frames_.empty()) restart();
  return s;
}

HandDriver::Step HandReplay::seek(double t) {
  if (t < clock_) restart();
  return play_until(t);
}

HandDriver::Step HandReplay::play_until(double t) {
  HandDriver::Step all;
  if (session_ == nullptr || frames_.empty()) return all;
  const double t0 = frames_.front().t;
  while (next_ < frames_.size() && frames_[next_].t - t0 <= t) {
    HandDriver::Step s = driver_.step(frames_[next_], *session_);
    if (s.acknowledge) {
      flash_until_ = frames_[next_].t - t0 + 0.25;
      all.acknowledge_times.push_back(frames_[next_].t - t0);
    }
    all.changed |= s.changed;
    all.acknowledge |= s.acknowledge;
    for (auto& r : s.results) all.results.push_back(std::move(r));
    ++next_;
  }
  clock_ = t;
  if (finished()) {  // the stream ended: so does any gesture it left open
    HandDriver::Step s = driver_.stop(*session_);
    all.changed |= s.changed;
    for (auto& r : s.results) all.results.push_back(std::move(r));
  }
  return all;
}

std::vector<view::Capsule> HandReplay::capsules() const {
  std::vector<view::Capsule> out;
  const TrackingFrame* f = current();
  if (f == nullptr) return out;
  const GestureRecognizer& r = driver_.recognizer();
  const ModelPlacement& p = driver_.placement();
  const bool flash = f->t - frames_.front().t < flash_until_;
  for (const Side side : {Side::Left, Side::Right}) {
    const HandFrame& hand = f->hand(side);
    if (!hand.active) continue;
    const bool engaged = r.active() && (r.active_two_handed() || r.active_hand() == side);
    Rgb color = side == Side::Left ? Rgb{110, 160, 255} : Rgb{255, 165, 90};
    if (engaged) color = flash ? Rgb{255, 255, 255} : Rgb{90, 230, 120};
    auto joint = [&](int k) -> const JointLocation& { return hand.joints[static_cast<std::size_t>(k)]; };
    auto model = [&](int k) { return p.to_model(joint(k).position).cast<float>().eval(); };
    auto radius = [&](int k) { return static_cast<float>(joint(k).radius / p.scale); };
    for (int k = 1; k < kJointCount; ++k) {  // the palm joint sits inside the hand: not drawn
      if (!joint(k).position_valid()) continue;
      const Eigen::Vector3f c = model(k);
      out.push_back({c, c, radius(k), color});
    }
    for (const Bone& b : kHandBones) {
      if (!joint(b.from).position_valid() || !joint(b.to).position_valid()) continue;
      out.push_back({model(b.from), model(b.to), 0.8f * std::min(radius(b.from), radius(b.to)), color});
    }
  }
  return out;
}

}  // namespace semcage::gestures
