// synmov base: the program's one parallel-for. A persistent pool runs one function over chunks of
// an index range taken in turn from an atomic counter; the caller's thread is worker 0 and works
// too. Which worker runs which chunk must never change a result: every index writes only its own
// output (a tile, a row, an agent's slot); per-worker scratch (indexed by the worker argument)
// holds temporaries only. An exception thrown by the job reaches the caller.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

namespace synmov {

class ThreadPool {
 public:
  /// Runs indices [begin, end) on the worker numbered `worker` (0 <= worker < threads).
  using Job = std::function<void(std::size_t begin, std::size_t end, int worker)>;
  /// Chunk size chosen by run(): about 8 chunks a worker, at least 16 indices each (for cheap,
  /// even work such as one agent or one vertex an index).
  static constexpr std::size_t kAutoChunk = 0;

  ThreadPool() = default;
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  /// Runs job over [0, n) in contiguous chunks of `chunk` indices (kAutoChunk: chosen as above)
  /// taken in turn by `threads` workers (threads < 1 counts as 1; worker 0 is the caller);
  /// returns when all chunks are done. Threads are started on first need and kept. If chunks
  /// throw, the remaining chunks still run and the exception of the lowest chunk is rethrown
  /// here; the pool stays usable. Not reentrant: a job must not call run() on the same pool, and
  /// one pool serves one calling thread at a time.
  void run(int threads, std::size_t n, const Job& job, std::size_t chunk = kAutoChunk);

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

/// ThreadPool::run on a pool of its own (threads started and joined in the call): for callers
/// that fan out once per frame or less and hold no pool.
void parallel_for(int threads, std::size_t n, const ThreadPool::Job& job,
                  std::size_t chunk = ThreadPool::kAutoChunk);

}  // namespace synmov
