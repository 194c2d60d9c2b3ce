#pragma once
// A minimal parallel loop over an index range on std::thread: contiguous blocks, one per thread,
// so each thread writes its own slice of the output. No dependency beyond the standard library.

#include <algorithm>
#include <cstddef>
#include <thread>
#include <vector>

namespace semcage {

/// Number of worker threads to use: `requested` if > 0, else the hardware concurrency.
inline unsigned thread_count(unsigned requested = 0) {
  if (requested > 0) return requested;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : hw;
}

/// Calls body(begin, end) on disjoint blocks covering [0, n). Runs inline for one thread or
/// fewer than `min_per_thread` items per thread. `body` must be safe to run concurrently.
template <class Body>
void parallel_for_blocks(std::ptrdiff_t n, Body&& body, unsigned threads = 0, std::ptrdiff_t min_per_thread = 64) {
  if (n <= 0) return;
  const std::ptrdiff_t t = std::min<std::ptrdiff_t>(
      thread_count(threads), std::max<std::ptrdiff_t>(1, n / std::max<std::ptrdiff_t>(1, min_per_thread)));
  if (t <= 1) {
    body(std::ptrdiff_t{0}, n);
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(t - 1));
  const std::ptrdiff_t chunk = (n + t - 1) / t;
  for (std::ptrdiff_t k = 1; k < t; ++k) {
    const std::ptrdiff_t b = k * chunk, e = std::min(n, b + chunk);
    if (b < e) pool.emplace_back([&body, b, e] { body(b, e); });
  }
  body(std::ptrdiff_t{0}, std::min(n, chunk));
  for (auto& th : pool) th.join();
}

}  // namespace semcage
