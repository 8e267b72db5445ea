// `ancfit sensitivity (CASE.toml | FIT.toml) --method local|oat|morris|sobol -o DIR [options]`
//
// Built with ANCFIT_WITH_MPI (CMake found MPI) and started by mpirun, the runs
// of morris and sobol are split over the processes: every rank makes the same
// design, rank r evaluates the contiguous rows [N r / size, N (r + 1) / size)
// on its --threads, rank 0 gathers the rows in order, analyses and writes (the
// same numbers as a serial run with the same seed).  local and oat run on
// rank 0 alone.
//
// On one process, oat, morris and sobol keep DIR/journal.jsonl (resume.hpp):
// one record per finished run, {"run": row, "outputs": [...]} or {"run": row,
// "failed": reason}, doubles as exact text; --resume continues from it.
// local keeps none (its 2k + 2 solves take seconds) and refuses --resume, as
// does a run under mpirun with several processes.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <thread>

#include "ancfit/general/errors.hpp"
#include "ancfit/general/file_hash.hpp"
#include "ancfit/general/journal.hpp"
#include "ancfit/sensitivity/sensitivity_study.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "processes.hpp"
#include "record_bytes.hpp"
#include "resume.hpp"

namespace ancfit::cli {
namespace {

// Evaluates `result.design` over the processes and gathers outputs and
// failures on rank 0 (on one process: all rows here).
void evaluate_spread(const SensitivityStudy& study, GlobalStudy& result, const StudyRunOptions& run,
                     const Processes& processes) {
  const Eigen::Index rows = result.design.rows();
  result.runs = static_cast<int>(rows);
  result.ranks = processes.size();
  if (processes.size() == 1) {
    result.outputs = evaluate_design(study, result.design, 0, rows, run, &result.failures);
    return;
  }
  const int size = processes.size(), rank = processes.rank();
  auto first_row = [&](int r) { return static_cast<Eigen::Index>(rows * r / size); };
  const Eigen::Index begin = first_row(rank), end = first_row(rank + 1);
  StudyRunOptions local = run;
  local.progress = run.progress && rank == 0;
  std::vector<FailedRun> failures;
  std::vector<std::vector<double>> mine;
  try {
    mine = evaluate_design(study, result.design, begin, end, local, &failures);
  } catch (const std::exception& error) {
    processes.abort(std::string("rank ") + std::to_string(rank) + ": " + error.what(), kExitInternal);
  }
  // One record per rank: its rows' outputs (none for a failed run), then its
  // failures (row and reason).
  RecordWriter record;
  for (const auto& y : mine) record.put_doubles(y);
  record.put<std::uint64_t>(failures.size());
  for (const FailedRun& f : failures) record.put<std::int64_t>(f.row).put_text(f.reason);
  const std::vector<std::string> records = processes.gather(record.bytes(), "sensitivity: a rank's runs");
  if (rank != 0) return;
  result.outputs.assign(static_cast<std::size_t>(rows), {});
  for (int r = 0; r < size; ++r) {  // ranks in order, rows in order within each: row order
    RecordReader in(records[static_cast<std::size_t>(r)], "sensitivity: the runs of rank " + std::to_string(r));
    for (Eigen::Index row = first_row(r); row < first_row(r + 1); ++row)
      result.outputs[static_cast<std::size_t>(row)] = in.take_doubles();
    const auto failed = in.take<std::uint64_t>();
    for (std::uint64_t k = 0; k < failed; ++k) {
      FailedRun f;
      f.row = in.take<std::int64_t>();
      f.reason = in.take_text();
      std::vector<double> sampling(static_cast<std::size_t>(result.design.cols()));
      for (Eigen::Index c = 0; c < result.design.cols(); ++c)
        sampling[static_cast<std::size_t>(c)] = result.design(f.row, c);
      f.values = study.physical(sampling);
      result.failures.push_back(f);
    }
    in.finish();
  }
}

template <typename Result>
Result run_spread(const SensitivityStudy& study, const decltype(Result::options)& options, Eigen::MatrixXd design,
                  const StudyRunOptions& run, const Processes& processes) {
  const auto start = std::chrono::steady_clock::now();
  Result result;
  result.options = options;
  result.seed = options.seed;
  result.design = std::move(design);
  evaluate_spread(study, result, run, processes);
  result.warm_start = run.warm_start;
  result.threads = run.threads > 0 ? run.threads : static_cast<int>(std::thread::hardware_concurrency());
  if (processes.rank() != 0) return result;
  analyse_study(study, result);
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

namespace po = boost::program_options;

po::options_description sensitivity_options() {
  po::options_description visible(
      "Usage: ancfit sensitivity (CASE.toml | FIT.toml) --method METHOD -o DIR [options]\n"
      "Which parameter moves which part of the profile, and how much.  Methods:\n"
      "  local   scaled sensitivities (p/sigma) dy/dp per marker from the exact derivatives,\n"
      "          composite scaled sensitivity per parameter, (p/|y|) dy/dp of the outputs\n"
      "  oat     one parameter at a time over --sweep ranges: profile families\n"
      "  morris  Morris elementary effects: mu, mu*, sigma, bootstrap interval of mu*\n"
      "  sobol   Sobol first-order and total indices (Saltelli design), bootstrap intervals\n"
      "Outputs: max_abs_x, max_abs_y, s_at_max_abs_x, s_at_max_abs_y, bottom_z, top_force_x,\n"
      "top_force_y, top_force_z and misfit (with data).  Parameters and ranges from --param\n"
      "or, for a fit file, from its [[parameter]] bounds; the fit file's first case is the base\n"
      "case and its data file gives the misfit.  Writes DIR/sensitivity.json, CSV tables,\n"
      "DIR/report.md and DIR/plots/.  Under mpirun (a build with MPI) morris and sobol split\n"
      "their runs over the processes (same results as one process for the same seed).\n"
      "On one process oat, morris and sobol keep each finished run in DIR/journal.jsonl: a study\n"
      "killed halfway resumes with --resume and ends as the uninterrupted one would.\n\nOptions");
  add_help_option(visible);
  visible.add_options()("method,m", po::value<std::string>()->value_name("METHOD"),
                        "local | oat | morris | sobol (required)")(
      "output,o", po::value<std::string>()->value_name("DIR"), "result directory (required)")(
      "param", po::value<std::vector<std::string>>()->value_name("NAME=LO:HI[:log]")->composing(),
      "a parameter and its range (repeatable; replaces a fit file's parameters); local needs no range: "
      "NAME alone")("sweep", po::value<std::vector<std::string>>()->value_name("NAME=LO:HI:STEP")->composing(),
                    "oat: sweep NAME over LO, LO+STEP, ..., HI, or NAME=V1,V2,... (repeatable)");
  add_set_option(visible, "override a key of the base case (repeatable)");
  visible.add_options()("data", po::value<std::string>()->value_name("RUN.csv"),
                        "tank run for the misfit output (and the markers of local)")(
      "trajectories", po::value<int>()->value_name("N")->default_value(20), "morris: trajectories")(
      "levels", po::value<int>()->value_name("L"),
      "morris: grid levels (even, default 4); oat: points per parameter range when no --sweep (default 5)")(
      "samples", po::value<int>()->value_name("N")->default_value(256),
      "sobol: base samples N (a power of 2; N (k + 2) runs)")(
      "bootstrap", po::value<int>()->value_name("B")->default_value(500), "morris/sobol: bootstrap resamples")(
      "seed", po::value<unsigned>()->value_name("S")->default_value(1), "morris/sobol: seed")(
      "sigma", po::value<double>()->value_name("M")->default_value(1e-3, "0.001"),
      "local: sigma (m) of every marker when the data give none")(
      "ds", po::value<double>()->value_name("M")->default_value(0.02, "0.02"), "oat: profile spacing in s (m)")(
      "threads,j", po::value<int>()->value_name("T")->default_value(0), "worker threads (0 = all cores)")(
      "cold-start", "morris/sobol: solve every run from the straight pipe (default: from a nearby run's solution)")(
      "force", "overwrite an existing DIR/sensitivity.json (and start a new journal)")(
      "no-plots", "do not draw the plots")("quiet,q", "no progress on stderr");
  add_resume_option(visible, "runs");
  return visible;
}

// --param NAME=LO:HI[:log] (local: NAME alone is enough).
std::vector<StudyParameter> given_parameters(const po::variables_map& args) {
  std::vector<StudyParameter> params;
  for (const std::string& text : values_of(args, "param")) {
    if (text.find('=') == std::string::npos) {
      StudyParameter p;
      p.name = text;
      params.push_back(p);
    } else {
      params.push_back(parse_parameter_range(text));
    }
  }
  return params;
}

// oat: the swept parameters are the study's parameters; ranges given
// alongside are kept (for the JSON).
std::vector<StudyParameter> swept_parameters(const std::vector<Sweep>& sweeps,
                                             const std::vector<StudyParameter>& params) {
  std::vector<StudyParameter> swept;
  for (const Sweep& s : sweeps) {
    bool seen = false;
    for (const auto& p : swept) seen |= p.name == s.parameter;
    if (!seen) swept.push_back({s.parameter, 0.0, 0.0, false, false});
  }
  for (const auto& p : params)
    for (auto& q : swept)
      if (q.name == p.name) q = p;
  return swept;
}

// What every method's run reports on its last line.
struct RunCounts {
  int runs = 0, failed = 0, threads = 1;
  double wall_time_s = 0.0;
};

template <typename Result>
RunCounts counts_of(const Result& r) {
  return {r.runs, static_cast<int>(r.failures.size()), r.threads, r.wall_time_s};
}

// The parts of the command line every method reads.
struct MethodContext {
  const po::variables_map& args;
  const SensitivityStudy& study;
  const std::filesystem::path& directory;
  const StudyRunOptions& run;
  const StudyWriteOptions& write;
  const Processes& processes;
  const nlohmann::json& header;  // the journal header's fields common to all methods
  bool resume, force;
};

// The journal of a study's runs (one process): the rows it holds are not run
// again, each new one is appended as it finishes.
class StudyJournal {
 public:
  // `outputs`: the number of outputs of a run (0: any, as for oat's profiles).
  StudyJournal(const MethodContext& m, const nlohmann::json& header, Eigen::Index rows, std::size_t outputs) {
    if (m.processes.size() > 1) return;  // rows on several processes: no journal (documented)
    // SIGINT/SIGTERM: no run starts after the next one ends; the runs still
    // in flight then are not journaled (the runners skip on_run after it
    // throws) and are solved again by --resume.
    interrupt_guard_.emplace();
    std::vector<nlohmann::json> records;
    journal_.emplace(open_journal(m.directory, header, m.resume, m.force, records));
    for (const nlohmann::json& r : records) {
      JournalRecord record(journal_->path(), r);
      auto [row, outcome] = read_sample_outcome(record, rows, outputs);
      if (!finished_.emplace(row, std::move(outcome)).second) throw InputError(record.where() + ": recorded twice");
    }
    if (m.resume && m.run.progress) say_resumed(*journal_, finished_.size(), static_cast<std::size_t>(rows), "runs");
  }

  // `run` with the finished rows and the journal's append.
  StudyRunOptions options(const StudyRunOptions& run) {
    StudyRunOptions out = run;
    if (!journal_) return out;
    out.finished = &finished_;
    RunJournal* journal = &*journal_;
    out.on_run = [journal](Eigen::Index row, const SampleOutcome& outcome) {
      journal->append(journal_record(row, outcome));
      // No run starts after this throw (see the guard above).
      if (interrupted().load())
        throw SolverError("sensitivity: interrupted: the finished runs are kept in " + journal->path().string() +
                          "; run the same command with --resume to continue (--force would start over)");
    };
    return out;
  }

  // Every output is written: the journal ends with its end record.
  void finish() {
    if (journal_) journal_->finish();
  }

 private:
  std::optional<InterruptGuard> interrupt_guard_;
  std::optional<RunJournal> journal_;
  std::map<Eigen::Index, SampleOutcome> finished_;
};

// The design's exact bits, for the journal header (morris, sobol).
std::string design_hash(const Eigen::MatrixXd& design) {
  std::string text;
  for (Eigen::Index r = 0; r < design.rows(); ++r)
    for (Eigen::Index c = 0; c < design.cols(); ++c) text += exact_double(design(r, c)) + ",";
  return text_hash(text);
}

RunCounts run_local_method(const MethodContext& m) {
  LocalOptions options;
  options.default_sigma = m.args["sigma"].as<double>();
  options.run = m.run;
  const LocalResult r = run_local(m.study, options);
  write_study_outputs(m.directory, m.study, r, m.write);
  std::printf("local sensitivities of '%s' at %zu markers (sigma: %s):\n", m.study.base().name.c_str(),
              r.marker_z.size(), r.sigma_source.c_str());
  for (std::size_t p = 0; p < r.values.size(); ++p)
    std::printf("  %-32s value %-12.6g css %.4g\n", m.study.parameters()[p].name.c_str(), r.values[p],
                r.css(static_cast<Eigen::Index>(p)));
  return counts_of(r);
}

RunCounts run_oat_method(const MethodContext& m, std::vector<Sweep> sweeps) {
  if (sweeps.empty()) {
    const int points = m.args.count("levels") ? m.args["levels"].as<int>() : 5;
    for (const auto& p : m.study.parameters()) sweeps.push_back(sweep_over_range(p, points));
  }
  nlohmann::json header = m.header;
  nlohmann::json swept = nlohmann::json::array();
  std::size_t rows = 0;
  for (const Sweep& sweep : sweeps) {
    swept.push_back({{"parameter", sweep.parameter}, {"values", exact_doubles(sweep.values)}});
    rows += sweep.values.size();
  }
  header["sweeps"] = swept;
  header["ds"] = exact_double(m.args["ds"].as<double>());
  header["runs"] = rows;
  StudyJournal journal(m, header, static_cast<Eigen::Index>(rows), 0);
  const OatResult r = run_oat(m.study, sweeps, journal.options(m.run), m.args["ds"].as<double>());
  write_study_outputs(m.directory, m.study, r, m.write);
  journal.finish();
  std::printf("one-at-a-time sweeps of '%s':\n", m.study.base().name.c_str());
  for (const SweepResult& s : r.sweeps) {
    std::printf("  %s:", s.parameter.c_str());
    for (const SweepRun& sr : s.runs)
      if (sr.ok)
        std::printf(" %g -> max|y| %.4g m;", sr.value, sr.outputs[1]);
      else
        std::printf(" %g -> failed;", sr.value);
    std::printf("\n");
  }
  return counts_of(r);
}

// Morris and Sobol: the rows spread over the processes; rank 0 writes the
// files (nothing on the other ranks, which only evaluate rows).
// `header`: the method's own fields for the journal (the design's size and
// hash are added here; the bootstrap only enters the analysis).
template <typename Result>
std::optional<Result> spread_and_write(const MethodContext& m, decltype(Result::options) options,
                                       nlohmann::json header) {
  options.bootstrap = m.args["bootstrap"].as<int>();
  options.seed = m.args["seed"].as<unsigned>();
  Eigen::MatrixXd design = study_design(m.study, options);
  header["seed"] = options.seed;
  header["starts"] = m.run.warm_start ? "warm" : "cold";  // the outputs differ at solver tolerance
  header["runs"] = design.rows();
  header["design"] = design_hash(design);
  StudyJournal journal(m, header, design.rows(), m.study.output_names().size());
  Result r = run_spread<Result>(m.study, options, std::move(design), journal.options(m.run), m.processes);
  if (m.processes.rank() != 0) return std::nullopt;
  write_study_outputs(m.directory, m.study, r, m.write);
  journal.finish();
  return r;
}

std::optional<RunCounts> run_morris_method(const MethodContext& m) {
  MorrisOptions options;
  options.trajectories = m.args["trajectories"].as<int>();
  options.levels = m.args.count("levels") ? m.args["levels"].as<int>() : 4;
  nlohmann::json header = m.header;
  header["trajectories"] = options.trajectories;
  header["levels"] = options.levels;
  const std::optional<MorrisStudy> r = spread_and_write<MorrisStudy>(m, options, header);
  if (!r) return std::nullopt;
  const MorrisResult& indices = r->indices;
  std::printf("morris: %d trajectories (%d used), mu* of max |y|:\n", options.trajectories, indices.used);
  for (std::size_t p = 0; p < m.study.parameters().size(); ++p)
    std::printf("  %-32s %.4g +- %.2g m\n", m.study.parameters()[p].name.c_str(),
                indices.mu_star(1, static_cast<Eigen::Index>(p)),
                indices.mu_star_conf(1, static_cast<Eigen::Index>(p)));
  return counts_of(*r);
}

std::optional<RunCounts> run_sobol_method(const MethodContext& m) {
  SobolOptions options;
  options.base_samples = m.args["samples"].as<int>();
  if (options.base_samples < 2)
    throw InputError("--samples: expected a number >= 2, got " + std::to_string(options.base_samples));
  if ((options.base_samples & (options.base_samples - 1)) != 0 && m.processes.rank() == 0)
    std::fprintf(stderr, "ancfit: warning: --samples %d is not a power of 2; the Sobol points are not balanced\n",
                 options.base_samples);
  nlohmann::json header = m.header;
  header["samples"] = options.base_samples;
  const std::optional<SobolStudy> r = spread_and_write<SobolStudy>(m, options, header);
  if (!r) return std::nullopt;
  const SobolResult& indices = r->indices;
  std::printf("sobol: N = %d (%d used), indices of max |y|:\n", options.base_samples, indices.used);
  for (std::size_t p = 0; p < m.study.parameters().size(); ++p) {
    const auto c = static_cast<Eigen::Index>(p);
    std::printf("  %-32s S1 %.3f +- %.3f   ST %.3f +- %.3f\n", m.study.parameters()[p].name.c_str(), indices.S1(1, c),
                indices.S1_conf(1, c), indices.ST(1, c), indices.ST_conf(1, c));
  }
  return counts_of(*r);
}

int sensitivity_command(int argc, char** argv, const Processes& processes) {
  namespace fs = std::filesystem;
  const po::options_description visible = sensitivity_options();
  const auto parsed = parse_command_line(argc, argv, visible, "file");
  if (!parsed) return kExitOk;
  const po::variables_map& args = *parsed;
  require(args, "file", "sensitivity", "CASE.toml or FIT.toml");
  require(args, "method", "sensitivity", "--method local|oat|morris|sobol");
  require(args, "output", "sensitivity", "-o DIR");
  const std::string method = args["method"].as<std::string>();
  if (method != "local" && method != "oat" && method != "morris" && method != "sobol")
    throw UsageError("sensitivity: --method: expected local, oat, morris or sobol, got '" + method + "'");
  const fs::path directory = args["output"].as<std::string>();
  const bool force = args.count("force") > 0, resume = args.count("resume") > 0;
  check_resume_or_force(resume, force);
  if (resume && method == "local")
    throw UsageError(
        "sensitivity: --resume: --method local keeps no journal (its 2k + 2 solves take seconds); "
        "run it again with --force");
  if (resume && processes.size() > 1)
    throw UsageError("sensitivity: --resume: a run on several MPI processes keeps no journal");
  refuse_other_command_outputs(directory, "sensitivity", force);
  if (!resume) refuse_overwrite(directory / "sensitivity.json", force, kOverwriteResult);
  const int threads = args["threads"].as<int>();
  if (threads < 0) throw InputError("--threads: expected a number >= 0, got " + std::to_string(threads));

  std::vector<StudyParameter> params = given_parameters(args);
  std::vector<Sweep> sweeps;
  for (const std::string& text : values_of(args, "sweep")) sweeps.push_back(parse_sweep(text));
  if (!sweeps.empty() && method != "oat") throw UsageError("sensitivity: --sweep is for --method oat");
  if (method == "oat" && !sweeps.empty()) params = swept_parameters(sweeps, params);
  const fs::path data = args.count("data") ? args["data"].as<std::string>() : std::string();
  StudySource source;
  const SensitivityStudy study =
      make_study(args["file"].as<std::string>(), values_of(args, "set"), params, data, &source);
  if (study.parameters().empty())
    throw UsageError("sensitivity: no parameters: give --param NAME=LO:HI (or a fit file)");

  StudyRunOptions run;
  run.threads = threads;
  run.progress = args.count("quiet") == 0;
  run.warm_start = args.count("cold-start") == 0;
  StudyWriteOptions write;
  write.force = force || resume;
  write.plots = args.count("no-plots") == 0;
  write.source = source.file.string();
  const bool spread = method == "morris" || method == "sobol";
  if (processes.rank() != 0 && !spread) return kExitOk;  // local and oat: rank 0 alone
  if (processes.size() > 1 && processes.rank() == 0 && !spread && run.progress)
    std::fprintf(stderr, "ancfit: --method %s runs on rank 0 only\n", method.c_str());
  // What every run reads, for the journal (oat, morris, sobol).
  nlohmann::json header = journal_header("sensitivity");
  header["method"] = method;
  header["study file"] = file_hash(source.file);
  if (source.is_fit)
    add_case_files(header, "case", source.case_file, study.base());
  else if (study.base().hydro.model == HydroModel::Table)
    header["case table"] = file_hash(study.base().hydro.table);
  if (!source.data.empty()) header["data file"] = file_hash(source.data);
  header["set"] = values_of(args, "set");
  header["param"] = values_of(args, "param");
  const MethodContext context{args, study, directory, run, write, processes, header, resume, force};
  const std::optional<RunCounts> counts = method == "local"    ? run_local_method(context)
                                          : method == "oat"    ? run_oat_method(context, sweeps)
                                          : method == "morris" ? run_morris_method(context)
                                                               : run_sobol_method(context);
  if (!counts) return kExitOk;
  std::printf("%d runs, %d failed, %.3g s on %d thread(s)%s; report: %s\n", counts->runs, counts->failed,
              counts->wall_time_s, counts->threads,
              processes.size() > 1 && spread ? (" x " + std::to_string(processes.size()) + " MPI ranks").c_str() : "",
              (directory / "report.md").string().c_str());
  return kExitOk;
}

}  // namespace

int run_sensitivity(int argc, char** argv) {
  const Processes processes;
  return run_guarded("sensitivity", [&] { return sensitivity_command(argc, argv, processes); });
}

}  // namespace ancfit::cli
