// The one parallel loop of geomloss' CPU work outside LibTorch (rendering, visibility, 7-Scenes
// geometry, the localizer's map): items handed out one at a time to a pool of std::threads.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace geomloss::util {

// The thread count a `threads` option means: itself when positive; <= 0 means every core
// (std::thread::hardware_concurrency(), or 1 where that is unknown).
inline int resolve_threads(int threads) {
  if (threads > 0) return threads;
  const unsigned cores = std::thread::hardware_concurrency();
  return cores == 0 ? 1 : static_cast<int>(cores);
}

// Runs fn(i) for every i in [0, n) exactly once, on up to resolve_threads(threads) threads
// (the calling thread is one of them). Items are independent of the thread that runs them, so
// results that depend only on i do not depend on the thread count. After an item throws, no
// new item starts; the first exception is rethrown once every thread has finished.
template <typename Fn>
void parallel_for(std::size_t n, int threads, Fn&& fn) {
  const std::size_t workers = std::min<std::size_t>(static_cast<std::size_t>(resolve_threads(threads)), n);
  if (workers <= 1) {
    for (std::size_t i = 0; i < n; ++i) fn(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&] {
    for (std::size_t i = next.fetch_add(1); i < n; i = next.fetch_add(1)) {
      try {
        fn(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next.store(n);
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(workers - 1);
  for (std::size_t t = 1; t < workers; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace geomloss::util
