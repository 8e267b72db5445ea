// `mpirun -np N ancfit posterior`: the walkers of each half-step spread over
// the MPI processes (processes.hpp).  Every rank runs the same sampler on the
// same state: the proposals come from per-(iteration, walker) streams
// (ensemble_sampler.hpp), so each rank evaluates its block of them and all
// gather the values, the doubles' bits unchanged.  The chain is therefore the
// one-process chain, bit for bit; rank 0 alone journals and writes.
#pragma once

#include <atomic>
#include <string>

#include "ancfit/fit/ensemble_sampler.hpp"
#include "processes.hpp"

namespace ancfit::cli {

// Collective per call, on every rank alike (size > 1): rank r evaluates rows
// [r n / N, (r + 1) n / N) of the n points on its `threads` threads, then
// every rank has all n values.  In the same exchange the ranks agree on
// stopping: when `signalled` (the signal flag) is set on any rank, `stop` is
// set on every rank, so all end after the same iteration.  They also check
// that they were given the same points (a rank whose state drifted would
// make the chain wrong silently) and stop every process if not
// (Processes::abort), as they do when an evaluation throws.  `evaluated`
// counts the rows this rank evaluated.
BatchEvaluator spread_walkers(const Processes& processes, const std::atomic<bool>& signalled, std::atomic<bool>& stop,
                              long& evaluated);

// Collective: rank 0's `text` to every rank.
void broadcast_text(const Processes& processes, std::string& text);

}  // namespace ancfit::cli
