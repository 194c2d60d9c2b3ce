#pragma once
// The one channel between the voice thread and a front end (house style: "a queue is the only
// channel between threads"). Many producers, many consumers; bounded so a stalled consumer
// cannot make a recogniser grow without end (the oldest item is dropped and counted).

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>
#include <string>

#include "semcage/core/command.h"

namespace semcage::voice {

/// A bounded FIFO of T for any number of producer and consumer threads.
template <class T>
class BlockingQueue {
public:
  /// At most `capacity` items (0 counts as 1).
  explicit BlockingQueue(std::size_t capacity = 256) : capacity_(capacity ? capacity : 1) {}

  /// Adds an item; false (and nothing added) once closed. When full, the oldest item goes.
  bool push(T item) {
    {
      std::lock_guard lock(mutex_);
      if (closed_) return false;
      if (items_.size() >= capacity_) {
        items_.pop_front();
        ++dropped_;
      }
      items_.push_back(std::move(item));
    }
    ready_.notify_one();
    return true;
  }

  /// Adds an item, waiting while the queue is full: for a producer that must lose nothing and
  /// may wait (a file read faster than it is decoded). False (nothing added) once closed.
  bool push_waiting(T item) {
    {
      std::unique_lock lock(mutex_);
      space_.wait(lock, [&] { return closed_ || items_.size() < capacity_; });
      if (closed_) return false;
      items_.push_back(std::move(item));
    }
    ready_.notify_one();
    return true;
  }

  /// The next item if there is one now (a render loop polls this once per frame).
  std::optional<T> try_pop() {
    std::lock_guard lock(mutex_);
    if (items_.empty()) return std::nullopt;
    return take();
  }

  /// Waits up to `timeout` for an item; nullopt on timeout or when closed and drained.
  template <class Rep, class Period>
  std::optional<T> pop_for(std::chrono::duration<Rep, Period> timeout) {
    std::unique_lock lock(mutex_);
    if (!ready_.wait_for(lock, timeout, [&] { return !items_.empty() || closed_; })) return std::nullopt;
    if (items_.empty()) return std::nullopt;
    return take();
  }

  /// Waits for an item; nullopt only when closed and drained.
  std::optional<T> pop() {
    std::unique_lock lock(mutex_);
    ready_.wait(lock, [&] { return !items_.empty() || closed_; });
    if (items_.empty()) return std::nullopt;
    return take();
  }

  /// Wakes every waiter; later pushes fail, what is queued can still be popped.
  void close() {
    {
      std::lock_guard lock(mutex_);
      closed_ = true;
    }
    ready_.notify_all();
    space_.notify_all();
  }

  /// Whether close() was called, the items queued now, and how many push() dropped when full.
  bool closed() const {
    std::lock_guard lock(mutex_);
    return closed_;
  }
  std::size_t size() const {
    std::lock_guard lock(mutex_);
    return items_.size();
  }
  std::size_t dropped() const {
    std::lock_guard lock(mutex_);
    return dropped_;
  }

private:
  T take() {  // the mutex held, not empty
    T item = std::move(items_.front());
    items_.pop_front();
    space_.notify_one();
    return item;
  }

  mutable std::mutex mutex_;
  std::condition_variable ready_, space_;
  std::deque<T> items_;
  std::size_t capacity_;
  std::size_t dropped_ = 0;
  bool closed_ = false;
};

/// What the voice front end hands the editor: the command as parse_command text (the same
/// channel typed commands use), what was heard, and when.
struct VoiceCommand {
  std::string text;      ///< parse_command-compatible: `select part "Index finger"`
  std::string phrase;    ///< the words heard: "select part index finger"
  double start_s = 0.0;  ///< stream time of the utterance
  double end_s = 0.0;
  double decode_ms = 0.0;  ///< end of utterance (endpoint) to this command
};

using CommandQueue = BlockingQueue<VoiceCommand>;

}  // namespace semcage::voice
