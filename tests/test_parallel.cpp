// The one thread pool (include/ancfit/general/parallel.hpp): every index
// once, the calling thread a worker, exceptions carried to the caller.
#include <catch2/catch.hpp>

#include <atomic>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "ancfit/general/parallel.hpp"

using ancfit::parallel_for;

TEST_CASE("parallel_for runs every index once and carries an exception to the caller", "[parallel]") {
  for (int threads : {0, 1, 2, 4, 64}) {
    const long count = 1000;
    std::vector<std::atomic<int>> runs(static_cast<std::size_t>(count));
    std::atomic<int> highest_worker{0};
    parallel_for(count, threads, [&](int worker, long i) {
      ++runs[static_cast<std::size_t>(i)];
      int seen = highest_worker.load();
      while (worker > seen && !highest_worker.compare_exchange_weak(seen, worker)) {}
    });
    for (const auto& r : runs) CHECK(r.load() == 1);
    CHECK(highest_worker.load() < std::max(1, threads));
  }
  int calls = 0;
  parallel_for(0, 4, [&](int, int) { ++calls; });
  CHECK(calls == 0);
  // One index alone runs on the calling thread.
  std::thread::id where;
  parallel_for(1, 8, [&](int, int) { where = std::this_thread::get_id(); });
  CHECK(where == std::this_thread::get_id());

  // Thrown on another worker or on the caller, it reaches the caller after
  // every thread joined (how many indices ran after it depends on timing).
  for (int failing : {0, 150, 199})
    CHECK_THROWS_WITH(parallel_for(200, 3,
                                   [&](int, int i) {
                                     if (i == failing) throw std::runtime_error("index failed");
                                   }),
                      "index failed");
}
