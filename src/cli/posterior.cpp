// `ancfit posterior FIT.toml -o DIR [--walkers K] [--steps N] [--burn-in B] [--seed S] [--threads T]
//                   [--force | --resume] [--no-plots] [--quiet]`
//
// Bayesian calibration by MCMC (posterior.hpp).  DIR/journal.jsonl is the
// chain: one record {"iteration": i, "positions": [...], "log_density":
// [...], "accepted": [...], "failed": n} per iteration (positions walker by
// walker in the sampler's coordinates, doubles as exact text), so --resume
// continues a killed run bitwise as the uninterrupted one would have gone.
// Under mpirun with several processes the walkers of each half-step are
// spread over the ranks (posterior_ranks.hpp); rank 0 journals and writes.
#include <atomic>
#include <cstdio>
#include <optional>
#include <nlohmann/json.hpp>

#include "ancfit/problem/fit_spec.hpp"
#include "ancfit/fit/posterior.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/general/file_hash.hpp"
#include "ancfit/general/journal.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "posterior_ranks.hpp"
#include "processes.hpp"
#include "resume.hpp"

namespace ancfit::cli {
namespace {

namespace po = boost::program_options;

// What the chain depends on: the fit file (its priors too), every case's
// files and tank run, the ensemble's size, length and seed.  Not --threads
// (bitwise irrelevant), --burn-in, --no-plots, --quiet (outputs only).
nlohmann::json posterior_journal_header(const FitProblem& problem, int walkers, long steps, unsigned long long seed) {
  nlohmann::json header = journal_header("posterior");
  header["fit file"] = file_hash(problem.spec().source);
  for (std::size_t k = 0; k < problem.cases().size(); ++k) {
    const std::string role = "case " + std::to_string(k + 1);
    add_case_files(header, role, problem.spec().cases[k].file, problem.cases()[k].model->base());
    header[role + " data"] = problem.cases()[k].data_hash;
  }
  header["walkers"] = walkers;
  header["steps"] = steps;
  header["seed"] = seed;
  return header;
}

void read_iterations(const std::filesystem::path& journal, const std::vector<nlohmann::json>& records, int walkers,
                     int parameters, long steps, PosteriorOptions& options) {
  for (const nlohmann::json& r : records) {
    JournalRecord record(journal, r);
    long failed = 0;
    options.recorded.push_back(
        read_ensemble_state(record, static_cast<long>(options.recorded.size()), steps, walkers, parameters, failed));
    options.recorded_failures.push_back(failed);
  }
}

po::options_description posterior_options() {
  po::options_description visible(
      "Usage: ancfit posterior FIT.toml -o DIR [options]\n"
      "Bayesian calibration by MCMC: fits FIT.toml, then samples the posterior of its free parameters\n"
      "(Gaussian likelihood of the fit, priors from [[parameter]] prior = \"uniform\" | \"normal\") with an\n"
      "affine-invariant ensemble sampler started about the optimum.  Writes DIR/chains.csv,\n"
      "DIR/posterior.json, DIR/predictive.csv, DIR/report.md and DIR/plots/.  Every iteration is kept in\n"
      "DIR/journal.jsonl: a run killed or stopped (Ctrl-C) continues with --resume, bitwise, and\n"
      "--resume --steps N extends a chain to N iterations, as a run of N from the start would be.  Under\n"
      "mpirun (a build with MPI) each half-step's walkers are spread over the processes, each on\n"
      "--threads threads; rank 0 writes, and the chain is the one-process chain.\n\nOptions");
  add_help_option(visible);
  visible.add_options()("output,o", po::value<std::string>()->value_name("DIR"), "result directory (required)")(
      "walkers", po::value<int>()->value_name("K")->default_value(0),
      "walkers of the ensemble (even, >= 2 x parameters; 0: max(8, 4 x parameters))")(
      "steps", po::value<long>()->value_name("N")->default_value(5000), "iterations of the ensemble")(
      "burn-in", po::value<long>()->value_name("B")->default_value(-1),
      "iterations left out of the estimates (-1: steps / 4)")(
      "seed", po::value<unsigned long long>()->value_name("S")->default_value(1), "seed of the sampler")(
      "threads", po::value<int>()->value_name("T")->default_value(0),
      "walkers evaluated concurrently (0: [solver] threads of the fit file); the chain does not depend on it")(
      "predictive-samples", po::value<int>()->value_name("M")->default_value(100),
      "posterior samples the predictive bands are evaluated at")(
      "force", "overwrite an existing result in DIR (and start a new chain)")("no-plots", "do not draw the plots")(
      "quiet,q", "no progress on stderr");
  add_resume_option(visible, "iterations");
  return visible;
}

// The terminal's summary: the verdict, the table of parameters, lack of fit and warnings.
void print_posterior(const FitSpec& spec, const PosteriorResult& result, const std::filesystem::path& directory,
                     const Processes& processes) {
  const bool spread = processes.size() > 1;
  std::printf("posterior '%s': %s; %d walkers x %ld iterations (burn-in %ld), acceptance %.3g, sigma %s, %.3g s%s\n",
              spec.name.c_str(),
              result.interrupted ? "INTERRUPTED (the chain so far written)"
              : result.trusted   ? "trusted"
                                 : "TOO SHORT TO TRUST",
              result.walkers, result.completed, result.burn_in, result.acceptance, result.sigma_convention.c_str(),
              result.wall_time_s,
              spread ? (", walkers on " + std::to_string(processes.size()) + " MPI ranks").c_str() : "");
  std::printf("  %-36s %13s %11s %27s %13s %11s %8s %8s %7s\n", "parameter", "mean", "sd", "95% credible", "estimate",
              "SE", "tau", "ESS", "R-hat");
  for (const PosteriorParameter& s : result.parameters)
    std::printf("  %-36s %13.6g %11.4g [%12.6g, %12.6g] %13.6g %11.4g %8.3g %8.4g %7.4f\n", s.label.c_str(), s.mean,
                s.sd, s.credible95[0], s.credible95[1], s.estimate, s.std_error, s.tau, s.ess, s.rhat);
  for (const std::string& line : result.fit.adequacy.statements) std::printf("  %s\n", line.c_str());
  for (const std::string& w : result.warnings) std::printf("  - %s\n", w.c_str());
  std::printf("report: %s\n", (directory / "report.md").string().c_str());
}

// Long by design: what every rank prepares and agrees on, the journal's
// broadcast and the run, in the order the ranks go through them together.
int posterior_command(int argc, char** argv, const Processes& processes) {
  const po::options_description visible = posterior_options();
  const bool root = processes.rank() == 0, spread = processes.size() > 1;
  std::optional<po::variables_map> parsed;
  std::filesystem::path directory;
  std::optional<FitSpec> spec;
  std::optional<FitProblem> problem;
  std::optional<RunJournal> journal;
  std::string journal_records;  // rank 0's records as a JSON array, for the other ranks
  PosteriorOptions options;
  // Ctrl-C, SIGTERM: stop, write the chain so far; set as the journal is made (a run with one says so).
  std::optional<InterruptGuard> interrupt_guard;
  // Everything that can fail before the sampling, on every rank; the ranks
  // agree on it before any of them goes on (one failing rank stops them all).
  const auto prepare = [&] {
    parsed = parse_command_line(argc, argv, visible, "fit");
    if (!parsed) return;
    const po::variables_map& args = *parsed;
    directory = journaled_output_directory(args, "posterior", "posterior.json", root);
    const bool force = args.count("force") > 0, resume = args.count("resume") > 0;
    if (args["steps"].as<long>() < 1) throw UsageError("--steps: expected an integer >= 1");
    if (args["walkers"].as<int>() < 0) throw UsageError("--walkers: expected an integer >= 0");
    if (args["threads"].as<int>() < 0) throw UsageError("--threads: expected an integer >= 0");
    if (args["predictive-samples"].as<int>() < 0) throw UsageError("--predictive-samples: expected an integer >= 0");

    spec.emplace(read_fit_spec(args["fit"].as<std::string>()));
    problem.emplace(*spec);
    options.walkers =
        args["walkers"].as<int>() > 0 ? args["walkers"].as<int>() : default_walkers(problem->num_parameters());
    options.steps = args["steps"].as<long>();
    options.burn_in = args["burn-in"].as<long>();
    options.seed = args["seed"].as<unsigned long long>();
    options.threads = args["threads"].as<int>() > 0 ? args["threads"].as<int>() : spec->solver.threads;
    // The bands are rank 0's: the other ranks end after the sampling.
    options.predictive_samples = root ? args["predictive-samples"].as<int>() : 0;
    options.quiet = args.count("quiet") > 0 || !root;
    options.interrupt = &interrupted();
    const int walkers = options.walkers;
    if (walkers % 2 != 0 || walkers < std::max(4, 2 * problem->num_parameters()))
      throw UsageError("--walkers: expected an even number >= " +
                       std::to_string(std::max(4, 2 * problem->num_parameters())) + ", got " + std::to_string(walkers));
    if (options.burn_in >= options.steps)
      throw UsageError("--burn-in: expected fewer iterations than --steps (" + std::to_string(options.steps) + ")");
    if (!root) return;  // rank 0 alone keeps the journal
    std::vector<nlohmann::json> records;
    // A --steps given with --resume may differ from the journal's: it extends
    // the chain (the proposals depend on the iteration, not on the length),
    // never shortens it.  Without --steps a resume continues the same length.
    const bool extend = resume && !args["steps"].defaulted();
    interrupt_guard.emplace();
    journal.emplace(open_journal(directory, posterior_journal_header(*problem, walkers, options.steps, options.seed),
                                 resume, force, records,
                                 extend ? std::vector<std::string>{"steps"} : std::vector<std::string>{}));
    if (static_cast<long>(records.size()) > options.steps)
      throw UsageError("--steps " + std::to_string(options.steps) + ": the chain in " + journal->path().string() +
                       " has " + std::to_string(records.size()) +
                       " iterations already; give --steps at least that to extend it, or --force to start over");
    read_iterations(journal->path(), records, walkers, problem->num_parameters(), options.steps, options);
    if (resume && !options.quiet) say_resumed(*journal, options.recorded.size(), options.steps, "iterations");
    if (spread) journal_records = nlohmann::json(records).dump();
  };
  if (const int status = processes.agree("posterior", prepare); status != kExitOk) return status;
  if (!parsed) return kExitOk;  // --help
  const po::variables_map& args = *parsed;

  // Under mpirun: the journal's iterations to every rank (they resume from
  // the same state), the walkers over the ranks, and a stop agreed by all.
  std::atomic<bool> stop{false};
  long evaluated = 0;
  if (spread) {
    broadcast_text(processes, journal_records);
    if (!root)
      read_iterations(directory / "journal.jsonl",
                      nlohmann::json::parse(journal_records).get<std::vector<nlohmann::json>>(), options.walkers,
                      problem->num_parameters(), options.steps, options);
    options.evaluate_batch = spread_walkers(processes, interrupted(), stop, evaluated);
    options.interrupt = &stop;
  }
  // Every rank agreed: only now may a finished chain's journal take more
  // iterations (its end record cut off).
  if (root && journal->finished() && static_cast<long>(options.recorded.size()) < options.steps) journal->reopen();
  if (root)
    options.on_iteration = [&journal](const EnsembleState& s, long failed) {
      journal->append(journal_record(s, failed));
    };

  if (!interrupt_guard) interrupt_guard.emplace();  // the other ranks
  PosteriorResult result;
  try {
    result = ancfit::run_posterior(*problem, options);
  } catch (const std::exception& error) {
    // Under mpirun the other ranks would wait in the next half-step's
    // exchange for a rank that left (rank 0's journal write failing, say):
    // stop them all.
    if (!spread) throw;
    processes.abort("posterior: rank " + std::to_string(processes.rank()) + ": " + error.what(), exit_status_of(error));
  }
  interrupt_guard.reset();  // a signal while writing ends the process (the writes are atomic)
  if (spread && !args.count("quiet")) {
    std::fprintf(stderr, "posterior: rank %d of %d evaluated %ld walker positions\n", processes.rank(),
                 processes.size(), evaluated);
    std::fflush(stderr);
  }
  if (!root) return result.interrupted ? kExitSolverFailed : kExitOk;
  write_posterior_outputs(*problem, result, directory, args.count("no-plots") == 0);
  if (!result.interrupted) journal->finish();

  print_posterior(*spec, result, directory, processes);
  if (result.interrupted) say_how_to_resume("posterior", directory / kJournalName, "iterations");
  return result.interrupted ? kExitSolverFailed : kExitOk;
}

}  // namespace

int run_posterior(int argc, char** argv) {
  const Processes processes;
  return run_guarded("posterior", [&] { return posterior_command(argc, argv, processes); });
}

}  // namespace ancfit::cli
