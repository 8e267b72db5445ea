// Posterior samples for `ancfit design --posterior DIR` (docs/calibration.md,
// "Designing the next run"): the chains `ancfit posterior` writes,
// DIR/chains.csv, with the burn-in dropped and evenly thinned.
//
// chains.csv: '#' lines and blank lines are skipped; the first other line is
// the header, exactly `iteration,walker,log_posterior,<label1>,...` with the
// fit's parameter labels in the fit's order (FreeParameter::label:
// `name`, or `name[case]` per case); then one row per iteration and walker,
// parameter values in parameter units.  iteration and walker are integers
// >= 0, every cell a finite number (log_posterior may be -inf), a
// log-transformed parameter positive, no (iteration, walker) twice.
//
// Burn-in: the first `burn_in` distinct iterations are dropped, with
// burn_in the integer of that name at the top level of DIR/posterior.json
// when the file is there and has it, else half the distinct iterations
// (rounded down).  Of the rows left, in (iteration, walker) order, `count`
// evenly spaced ones are taken (row floor(i M / count) for i = 0..count-1 of
// M rows; all M when M <= count).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace ancfit {

struct PosteriorSamples {
  std::filesystem::path chains;  // the file read
  int iterations = 0;            // distinct iterations in the file
  // Rows kept: iteration >= burn_in when DIR/posterior.json gives burn_in
  // (`ancfit posterior` writes only those, numbered from it), else the
  // later half of the distinct iterations in the file.
  int burn_in = 0;
  std::string burn_in_source;  // "DIR/posterior.json" or "half the iterations"
  // The iterations of the chain burn_in counts in: with posterior.json's
  // burn_in the chain ran to the file's last iteration (+1, from 0), the
  // burn-in not in the file; else the file's own `iterations`.
  long chain_length = 0;
  // From DIR/posterior.json when it says: the sampler's verdict on the
  // chain, and the fit file it sampled (as the posterior was given it).
  std::optional<bool> trusted;
  std::string fit_file;
  long rows_after_burn_in = 0;
  long outside_support = 0;                 // rows with log_posterior = -inf, skipped
  std::vector<std::vector<double>> values;  // the samples taken, parameter units, label order
  std::vector<int> lines;                   // line in chains.csv of each sample
};

// Throws InputError "<file>:<line>: ..." naming what was expected: a
// missing file, a header other than the one above (quoting both), a row of
// the wrong length, a non-number, nothing left after the burn-in.
// `positive[j]`: parameter j is log-transformed (its samples must be > 0).
PosteriorSamples read_posterior_samples(const std::filesystem::path& directory, const std::vector<std::string>& labels,
                                        const std::vector<bool>& positive, int count);

}  // namespace ancfit
