// `ancfit fit FIT.toml -o DIR [--force | --resume] [--profile-likelihood] [--quiet]`
//
// DIR/journal.jsonl keeps every finished start of a multistart (resume.hpp):
// one record {"start": i, "values", "objective", "converged", "iterations",
// "message", "failed_evaluations"} per start, doubles as exact text.
//
// Under mpirun with several processes (a build with ANCFIT_WITH_MPI) the
// starts are spread over the ranks (fit_ranks.hpp); rank 0 journals them,
// runs everything after the starts and writes, the other ranks only solve.
#include <atomic>
#include <chrono>
#include <optional>
#include <cmath>
#include <functional>
#include <cstdio>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "ancfit/general/errors.hpp"
#include "ancfit/fit/fit.hpp"
#include "ancfit/fit/fit_report.hpp"
#include "ancfit/problem/fit_spec.hpp"
#include "ancfit/general/file_hash.hpp"
#include "ancfit/general/journal.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "fit_ranks.hpp"
#include "processes.hpp"
#include "resume.hpp"

namespace ancfit::cli {
namespace {

namespace po = boost::program_options;

// What the starts read: the fit file, every case's files and tank run.
nlohmann::json fit_journal_header(const FitProblem& problem) {
  nlohmann::json header = journal_header("fit");
  header["fit file"] = file_hash(problem.spec().source);
  for (std::size_t k = 0; k < problem.cases().size(); ++k) {
    const std::string role = "case " + std::to_string(k + 1);
    add_case_files(header, role, problem.spec().cases[k].file, problem.cases()[k].model->base());
    header[role + " data"] = problem.cases()[k].data_hash;
  }
  // Keys only with [[material_test]]: a journal without them is what it was.
  for (std::size_t t = 0; t < problem.spec().material_tests.size(); ++t)
    header["material test " + std::to_string(t + 1) + " data"] = problem.material_tests()[t].data_hash;
  header["starts"] = fit_start_count(problem);
  header["seed"] = problem.spec().solver.seed;
  return header;
}

std::map<int, FinishedStart> read_starts(const RunJournal& journal, const std::vector<nlohmann::json>& records,
                                         const FitProblem& problem) {
  std::map<int, FinishedStart> starts;
  for (const nlohmann::json& r : records) {
    JournalRecord record(journal.path(), r);
    auto [start, s] = read_finished_start(record, fit_start_count(problem), problem.num_parameters());
    if (!starts.emplace(start, s).second) throw InputError(record.where() + ": recorded twice");
  }
  return starts;
}

po::options_description fit_options() {
  po::options_description visible(
      "Usage: ancfit fit FIT.toml -o DIR [options]\n"
      "Calibrates the cases of a fit file against their tank runs; writes DIR/result.json,\n"
      "DIR/profiles.csv, DIR/calibrated/*.toml, DIR/report.md and DIR/plots/.\n"
      "Ctrl-C stops the optimizer and writes the best point so far.  Each finished start is\n"
      "kept in DIR/journal.jsonl: a run killed or stopped resumes with --resume and ends as\n"
      "the uninterrupted one would.  Under mpirun (a build with MPI) the starts are spread\n"
      "over the processes and rank 0 writes the same files as one process.\n\nOptions");
  add_help_option(visible);
  visible.add_options()("output,o", po::value<std::string>()->value_name("DIR"), "result directory (required)")(
      "force", "overwrite an existing result in DIR (and start a new journal)")(
      "profile-likelihood", "also compute profile-likelihood intervals (slow)")("no-plots", "do not draw the plots")(
      "quiet,q", "no progress on stderr");
  add_resume_option(visible, "starts");
  return visible;
}

int fit_command(int argc, char** argv, const Processes& processes) {
  const po::options_description visible = fit_options();
  const bool root = processes.rank() == 0, spread = processes.size() > 1;
  std::optional<po::variables_map> parsed;
  std::filesystem::path directory;
  std::optional<FitSpec> spec;
  std::optional<FitProblem> problem;
  std::optional<RunJournal> journal;
  std::map<int, FinishedStart> finished;
  FitOptions options;
  // Ctrl-C, SIGTERM: stop, write the best point so far; set as the journal is made (a run with one says so).
  std::optional<InterruptGuard> interrupt_guard;
  // Everything that can fail before the starts, on every rank; the ranks
  // agree on it before any of them begins (one failing rank stops them all).
  const auto prepare = [&] {
    parsed = parse_command_line(argc, argv, visible, "fit");
    if (!parsed) return;
    const po::variables_map& args = *parsed;
    directory = journaled_output_directory(args, "fit", "result.json", root);
    const bool force = args.count("force") > 0, resume = args.count("resume") > 0;
    spec.emplace(read_fit_spec(args["fit"].as<std::string>()));
    problem.emplace(*spec);
    options.quiet = args.count("quiet") > 0;
    options.profile_likelihood = args.count("profile-likelihood") > 0;
    options.interrupt = &interrupted();
    if (!root) return;  // rank 0 alone keeps the journal
    std::vector<nlohmann::json> records;
    interrupt_guard.emplace();
    journal.emplace(open_journal(directory, fit_journal_header(*problem), resume, force, records));
    finished = read_starts(*journal, records, *problem);
    if (resume && !options.quiet) say_resumed(*journal, finished.size(), fit_start_count(*problem), "starts");
  };
  if (const int status = processes.agree("fit", prepare); status != kExitOk) return status;
  if (!parsed) return kExitOk;  // --help
  const po::variables_map& args = *parsed;
  const std::function<void(int, const FinishedStart&)> append = [&journal](int start, const FinishedStart& s) {
    journal->append(journal_record(start, s));
  };
  if (!interrupt_guard) interrupt_guard.emplace();  // the other ranks
  const auto began = std::chrono::steady_clock::now();
  FitResult result;
  if (!spread) {
    options.finished_starts = &finished;
    options.on_start = append;
    result = run_fit(*problem, options);
  } else {
    // The starts on every rank; then rank 0 alone does what one process does
    // after its last start (all starts known to run_fit, none solved again).
    const std::map<int, FinishedStart> starts =
        spread_starts(*problem, options, finished, processes, append, interrupted());
    if (!root) return kExitOk;
    options.finished_starts = &starts;
    result = run_fit(*problem, options);
    result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  }
  interrupt_guard.reset();  // a signal while writing ends the process (the writes are atomic)
  write_fit_outputs(*problem, result, directory, true, args.count("no-plots") == 0);
  if (!result.interrupted) journal->finish();  // a finished run: its journal says so

  const UncertaintyResult& u = result.uncertainty;
  std::printf("fit '%s': %s, objective %.6g over %d data (sigma %s), %.3g s%s\n", spec->name.c_str(),
              result.interrupted      ? "INTERRUPTED (best point so far written)"
              : result.best.converged ? "converged"
                                      : "NOT converged",
              result.best.objective, u.n, problem->sigma_given() ? "given" : "estimated", result.wall_time_s,
              spread ? (", starts on " + std::to_string(processes.size()) + " MPI ranks").c_str() : "");
  for (const auto& statement : result.adequacy.statements) std::printf("  %s\n", statement.c_str());
  for (int i = 0; i < problem->num_parameters(); ++i) {
    const std::string& unit = problem->parameters()[i].unit;
    const std::string in_unit = unit.empty() ? "" : " " + unit;
    if (result.at_bound[i] != AtBound::None)
      std::printf("  %-40s %12.6g%s  at its %s bound (held there; no interval)\n",
                  problem->parameters()[i].label.c_str(), result.best.values[i], in_unit.c_str(),
                  to_string(result.at_bound[i]));
    else if (std::isfinite(u.std_error(i)))
      std::printf("  %-40s %12.6g  +- %-10.3g 95%% [%.6g, %.6g]%s\n", problem->parameters()[i].label.c_str(),
                  result.best.values[i], u.std_error(i), u.ci95[i][0], u.ci95[i][1], in_unit.c_str());
    else
      std::printf("  %-40s %12.6g%s  not identifiable\n", problem->parameters()[i].label.c_str(), result.best.values[i],
                  in_unit.c_str());
  }
  for (const auto& statement : result.discrepancy.statements) std::printf("  %s\n", statement.c_str());
  for (const auto& statement : u.statements) std::printf("  - %s\n", statement.c_str());
  for (const auto& line : profile_likelihood_statements(*problem, result)) std::printf("  - %s\n", line.c_str());
  for (const auto& line : mesh_error_statements(*problem, result)) std::printf("  - %s\n", line.c_str());
  std::printf("report: %s\n", (directory / "report.md").string().c_str());
  if (result.interrupted) say_how_to_resume("fit", directory / kJournalName, "starts");
  return result.interrupted ? kExitSolverFailed : kExitOk;
}

}  // namespace

int run_fit(int argc, char** argv) {
  const Processes processes;
  return run_guarded("fit", [&] { return fit_command(argc, argv, processes); });
}

}  // namespace ancfit::cli
