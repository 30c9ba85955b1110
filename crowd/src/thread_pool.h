// Private: a small persistent pool that runs one function over chunks of an index range. The
// caller's thread works too. Which worker runs which chunk never affects results in crowd/,
// because every index writes only its own agent's slot (per-worker scratch holds temporaries
// and integer counters only).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace synmov::crowd {

class ThreadPool {
 public:
  using Job = std::function<void(std::size_t begin, std::size_t end, int worker)>;
  ThreadPool() = default;
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  /// Runs job over [0, n) in contiguous chunks taken in turn by `threads` workers (worker 0 is
  /// the caller; worker indices < threads); returns when all chunks are done. Exceptions are
  /// rethrown (the one of the lowest chunk).
  void run(int threads, std::size_t n, const Job& job);

 private:
  void worker_loop(int index);
  // Takes chunks until none is left; `worker` names the scratch slot.
  void drain(int worker);
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_cv_;
  // Set under mutex_ (so a worker going to sleep cannot miss it), read by spinning workers.
  std::atomic<std::uint64_t> generation_{0};
  bool stop_ = false;
  // The current job; written before generation_ is bumped, read after it is seen.
  const Job* job_ = nullptr;
  std::size_t n_ = 0, chunk_ = 1;
  int parts_ = 1;
  std::atomic<std::size_t> next_chunk_{0};
  std::atomic<int> busy_{0};  // workers (not the caller) still inside the current job
  std::mutex error_mutex_;
  std::vector<std::pair<std::size_t, std::exception_ptr>> errors_;
};

}  // namespace synmov::crowd
