// The one thread pool of the library: every parallel loop (the assembly's
// elements, a fit's cases, the design's items, the sampler's walkers, the
// sensitivity runners' rows) is a parallel_for.
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <thread>
#include <vector>

namespace ancfit {

// Runs work(worker, index) for every index in [0, count) on up to `threads`
// threads, the calling thread being worker 0; indices are claimed once each,
// in increasing order.  Results must not depend on which worker ran an index
// (write them by index).  An exception thrown by work stops the claims (items
// in flight finish) and is rethrown once every thread has joined; with
// several, the one of the lowest worker.  threads <= 1 or count <= 1 runs
// in the calling thread.
template <class Index, class Work>
void parallel_for(Index count, int threads, const Work& work) {
  const int used =
      static_cast<int>(std::max<Index>(1, std::min<Index>(static_cast<Index>(std::max(threads, 1)), count)));
  if (used == 1) {
    for (Index i = 0; i < count; ++i) work(0, i);
    return;
  }
  std::atomic<Index> next{0};
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(used));
  auto body = [&](int worker) {
    try {
      for (Index i = next++; i < count; i = next++) work(worker, i);
    } catch (...) {
      errors[static_cast<std::size_t>(worker)] = std::current_exception();
      next = count;  // the others stop at their next claim
    }
  };
  {
    std::vector<std::jthread> pool;  // joined on every way out
    pool.reserve(static_cast<std::size_t>(used - 1));
    for (int t = 1; t < used; ++t) pool.emplace_back(body, t);
    body(0);
  }
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace ancfit
