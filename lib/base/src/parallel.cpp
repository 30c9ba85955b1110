#include "synmov/base/parallel.h"

#include <algorithm>
#include <chrono>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define SYNMOV_CPU_PAUSE() _mm_pause()
#else
#define SYNMOV_CPU_PAUSE() std::this_thread::yield()
#endif

namespace synmov {

namespace {
// A worker spins this long for the next job before it sleeps: a crowd step is a few hundred
// microseconds, so waking a sleeping thread each step would cost a good share of it, while a
// caller doing other work between jobs (rendering a frame) loses at most this much of a core.
// The caller waits as long for the last chunks before it yields. Scheduling only: results never
// depend on it.
constexpr auto kSpin = std::chrono::microseconds(50);
// Pause rounds between clock reads while spinning.
constexpr int kPausesPerClockRead = 32;

// Spins until done() or kSpin has passed; returns done().
template <class Done>
bool spin_until(Done&& done) {
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    for (int k = 0; k < kPausesPerClockRead; ++k) {
      if (done()) return true;
      SYNMOV_CPU_PAUSE();
    }
    if (std::chrono::steady_clock::now() - t0 > kSpin) return done();
  }
}
// kAutoChunk: chunks per worker small enough to balance dense and sparse parts of a crowd, large
// enough that taking one (an atomic add) is noise.
constexpr std::size_t kChunksPerWorker = 8;
constexpr std::size_t kMinChunk = 16;
}  // namespace

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    generation_.fetch_add(1, std::memory_order_release);
  }
  start_cv_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPool::drain(int worker) {
  for (;;) {
    const std::size_t c = next_chunk_.fetch_add(1, std::memory_order_relaxed);
    const std::size_t b = c * chunk_;
    if (b >= n_) return;
    const std::size_t e = std::min(n_, b + chunk_);
    try {
      (*job_)(b, e, worker);
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex_);
      errors_.emplace_back(b, std::current_exception());
    }
  }
}

void ThreadPool::worker_loop(int index) {
  std::uint64_t seen = 0;
  for (;;) {
    std::uint64_t g = seen;
    spin_until([&] { return (g = generation_.load(std::memory_order_acquire)) != seen; });
    if (g == seen) {
      std::unique_lock<std::mutex> lock(mutex_);
      start_cv_.wait(lock, [&] { return generation_.load(std::memory_order_acquire) != seen; });
      g = generation_.load(std::memory_order_acquire);
    }
    seen = g;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stop_) return;
    }
    // Workers beyond this job's thread count sit it out.
    if (index + 1 < parts_) drain(index + 1);
    busy_.fetch_sub(1, std::memory_order_acq_rel);
  }
}

void ThreadPool::run(int threads, std::size_t n, const Job& job, std::size_t chunk) {
  if (n == 0) return;
  if (threads < 1) threads = 1;
  if (chunk == kAutoChunk)
    chunk =
        n < 2 * kMinChunk ? n : std::max(kMinChunk, n / (std::size_t(threads) * kChunksPerWorker));
  // No more workers than chunks; worker indices stay < threads.
  const std::size_t n_chunks = (n + chunk - 1) / chunk;
  if (std::size_t(threads) > n_chunks) threads = int(n_chunks);
  if (threads == 1) {
    job(0, n, 0);
    return;
  }
  while (int(workers_.size()) < threads - 1) {
    const int index = int(workers_.size());
    workers_.emplace_back([this, index] { worker_loop(index); });
  }
  job_ = &job;
  n_ = n;
  parts_ = threads;
  chunk_ = chunk;
  errors_.clear();
  next_chunk_.store(0, std::memory_order_relaxed);
  busy_.store(int(workers_.size()), std::memory_order_relaxed);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    generation_.fetch_add(1, std::memory_order_release);
  }
  start_cv_.notify_all();
  drain(0);
  // The remaining chunks are in flight on workers: wait for them (short), yielding once the
  // wait is long (a worker descheduled on a busy machine needs the core).
  auto idle = [&] { return busy_.load(std::memory_order_acquire) == 0; };
  if (!spin_until(idle))
    while (!idle()) std::this_thread::yield();
  if (!errors_.empty()) {
    std::sort(errors_.begin(), errors_.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    const std::exception_ptr first = errors_.front().second;
    errors_.clear();
    std::rethrow_exception(first);
  }
}

void parallel_for(int threads, std::size_t n, const ThreadPool::Job& job, std::size_t chunk) {
  ThreadPool pool;
  pool.run(threads, n, job, chunk);
}

}  // namespace synmov
