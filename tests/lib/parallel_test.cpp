// The one parallel-for (synmov/base/parallel.h): every index runs once on a worker below the
// thread count, and an exception thrown on any worker reaches the caller.
#include <doctest/doctest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "synmov/base.h"

TEST_SUITE("lib") {
  TEST_CASE("parallel_for runs every index once on a worker below the thread count") {
    synmov::ThreadPool pool;
    for (int threads : {1, 2, 3, 8})
      for (std::size_t chunk : {synmov::ThreadPool::kAutoChunk, std::size_t(1), std::size_t(7)})
        for (std::size_t n : {0, 1, 5, 31, 32, 1000, 4099}) {
          std::vector<std::atomic<int>> hits(n);
          std::atomic<bool> bad_worker{false};
          pool.run(
              threads, n,
              [&](std::size_t b, std::size_t e, int w) {
                if (w < 0 || w >= threads || b >= e || e > n) bad_worker = true;
                for (std::size_t i = b; i < e; ++i) hits[i].fetch_add(1);
              },
              chunk);
          CHECK_FALSE(bad_worker.load());
          for (std::size_t i = 0; i < n; ++i) REQUIRE(hits[i].load() == 1);
        }
  }

  TEST_CASE("an exception thrown on a worker thread is rethrown to the caller") {
    synmov::ThreadPool pool;
    for (int threads : {2, 3, 8}) {
      CAPTURE(threads);
      // The caller holds its first chunk until another worker has taken one, so a non-caller
      // worker surely runs (and throws from) some chunk.
      std::atomic<bool> other_ran{false};
      auto throwing = [&](std::size_t b, std::size_t, int w) {
        if (w != 0) {
          other_ran = true;
          throw std::runtime_error("worker " + std::to_string(w) + " chunk " + std::to_string(b));
        }
        const auto t0 = std::chrono::steady_clock::now();
        while (!other_ran && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(10))
          std::this_thread::yield();
      };
      CHECK_THROWS_WITH_AS(pool.run(threads, 64, throwing, 1), doctest::Contains("worker"),
                           std::runtime_error);
      CHECK(other_ran.load());
      // Every chunk throws: the lowest chunk's exception is the one that comes back.
      CHECK_THROWS_WITH_AS(pool.run(
                               threads, 64,
                               [](std::size_t b, std::size_t, int) {
                                 throw std::runtime_error("chunk " + std::to_string(b));
                               },
                               1),
                           "chunk 0", std::runtime_error);
      // The pool is still usable and reports no stale error.
      std::atomic<std::size_t> sum{0};
      pool.run(
          threads, 100, [&](std::size_t b, std::size_t e, int) { sum += e - b; }, 1);
      CHECK(sum.load() == 100);
    }
    // One-shot form: the same contract.
    CHECK_THROWS_AS(synmov::parallel_for(
                        4, 16, [](std::size_t, std::size_t, int) { throw synmov::Error("x"); }, 1),
                    synmov::Error);
  }

  TEST_CASE("fnv1a is FNV-1a and stream purposes keep their frozen values") {
    // Published FNV-1a 64 test vectors.
    static_assert(synmov::fnv1a("") == 0xcbf29ce484222325ull);
    static_assert(synmov::fnv1a("a") == 0xaf63dc4c8601ec8cull);
    static_assert(synmov::fnv1a("foobar") == 0x85944171f73967e8ull);
    using P = synmov::StreamPurpose;
    static_assert(std::uint64_t(P::SpawnJitter) == 1);
    static_assert(std::uint64_t(P::LeaderTaste) == 0x1eade5);
    static_assert(std::uint64_t(P::PaintingTexture) == 0x50544558);
    static_assert(std::uint64_t(P::PersonParams) == 0x70657273);
    static_assert(std::uint64_t(P::StandingSpot) == 0x73706f74);
    synmov::RandomStream a(42, 7, P::PersonParams), b(42, 7, 0x70657273);
    CHECK(a.next_u64() == b.next_u64());
  }
}
