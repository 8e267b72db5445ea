// A design evaluated with warm starts: each run starts its Newton solve from
// the solution of a nearby run (its parent) instead of the straight pipe,
// which costs a fraction of a cold solve (docs/performance.md, "Studies").
//
//   WarmStartPlan plan = plan_warm_starts(design);            // from the design alone
//   auto outputs = run_samples_warm(model, design, plan, run_options);
//
// Determinism.  "The nearest run already solved" would depend on which thread
// finished first.  The plan therefore fixes every row's parent from the
// design alone, before anything runs: the rows go in waves of doubling size
// in design order, wave 0 = rows [0, 4) (cold starts), wave w = rows
// [4 * 2^(w-1), 4 * 2^w), and a row's parent is the nearest row of an earlier
// wave in the design's coordinates scaled by each column's span (Euclidean;
// ties go to the lower row).  The waves run one after the other, the rows of
// one wave on the pool.  A run's outputs are thus a pure function of its
// parameters and its parent's state, and its parent's state of the parent's
// parameters and the grandparent's, ..., down to a cold start: the same design
// gives bitwise the same outputs for any thread count, for a resumed run and
// for a slice of the rows (MPI).
//
// Rows whose state is needed but not at hand (a parent finished in an earlier
// run of a resumed study, or outside this slice) are solved again first, in
// their own waves: the same inputs, so bitwise the same state.  Their outputs
// are not reported again (on_run is not called for them); the progress line
// counts only the rows asked for.  Keeping states in the journal instead
// would make a line of a 30-element study 372 numbers long.
//
// A run whose parent failed starts cold (the parent failed deterministically,
// so this is deterministic too); the model function itself falls back to a
// cold start when a warm one fails (SensitivityStudy::outputs).
//
// No structure of the design is assumed: in Saltelli's design (sobol.hpp)
// an AB_i row gets its A row (they differ in one coordinate) only where that
// is the nearest, about a third of them at N = 32, k = 3.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "ancfit/sensitivity/sample_runner.hpp"

namespace ancfit {

struct WarmStartPlan {
  std::vector<Eigen::Index> parent;  // per row: the row to start from, -1 = cold start
  std::vector<int> wave;             // per row; a parent's wave is below its child's
  int waves = 0;
};

// Rows in wave 0, which all start cold.
inline constexpr Eigen::Index kColdStartRows = 4;

// The plan of a design (rows x parameters, any coordinates: each column is
// scaled by its span max - min; a constant column does not count).
WarmStartPlan plan_warm_starts(const Eigen::MatrixXd& design);

// A model function that starts from `start` (null: a cold start) and, when
// `state` is not null, puts there the state its children may start from
// (e.g. the nodal coordinates of the solution).  Thread-safe, may throw (the
// run failed), as ModelFunction.
using WarmModelFunction = std::function<std::vector<double>(const std::vector<double>& parameters,
                                                            const Eigen::VectorXd* start, Eigen::VectorXd* state)>;

// As run_samples (the same options, results, failure handling, journal
// callbacks and progress line) for the rows [begin, end), each warm-started
// by `plan`.  The outputs equal those of a serial run of all rows in design
// order with the same plan, bitwise, whatever options.threads and
// options.finished are.
std::vector<std::vector<double>> run_samples_warm(const WarmModelFunction& f, const Eigen::MatrixXd& samples,
                                                  const WarmStartPlan& plan, Eigen::Index begin, Eigen::Index end,
                                                  const SampleRunOptions& options = {}, int* failed = nullptr);

}  // namespace ancfit
