// `mpirun -np N ancfit fit`: the starts of a multistart spread over the MPI
// processes (processes.hpp).  Everything after the starts is rank 0's: it
// hands the gathered starts to run_fit as finished_starts, which then does
// exactly what one process does after its last start.
#pragma once

#include <atomic>
#include <functional>
#include <map>

#include "ancfit/fit/fit_solve.hpp"
#include "processes.hpp"

namespace ancfit::cli {

// Collective over `processes` (size > 1).  `finished` (rank 0's: the starts
// of the journal; ignored on the other ranks) are not run again; rank 0 tells
// every rank which they are, and the k-th of the other starts (in index
// order) is solved on rank k mod N by solve_fit_start.  Each rank prints
// "start I of S on rank R" on stderr as it begins one (not with
// options.quiet); only rank 0 prints the optimizer's iterations.  Each start's
// FinishedStart (values, objective, converged, iterations, message, rejected
// solves) goes to rank 0 as raw bytes, the doubles' bits unchanged, as soon as
// it ends; rank 0 picks up the arrived ones between its own starts and calls
// `on_finished` (the journal) for every start finished now.
//
// `interrupt` (the signal flag): a rank stops its current start at the next
// iteration and begins no other; that start is returned (as run_fit keeps the
// start it was in) but not passed to `on_finished`, and on rank 0 `interrupt`
// is set when any rank was stopped.  An exception in a start, or in
// `on_finished`, stops every process (Processes::abort) with its message.
//
// Returns on rank 0 every start it has, `finished` included; elsewhere an
// empty map.
std::map<int, FinishedStart> spread_starts(const FitProblem& problem, const FitOptions& options,
                                           const std::map<int, FinishedStart>& finished, const Processes& processes,
                                           const std::function<void(int, const FinishedStart&)>& on_finished,
                                           std::atomic<bool>& interrupt);

}  // namespace ancfit::cli
