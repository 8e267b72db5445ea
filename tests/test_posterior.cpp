// `ancfit posterior` (posterior.hpp, issue 11 part 1) through the real
// binary on small pipe twins: a short chain's 95 % credible intervals cover
// the truth and it says it is too short to trust; a long enough chain on a
// cheap twin is trusted and its mean and sd are the linearization's within
// Monte-Carlo error; the chain is bitwise the same on 1
// and 2 threads and after a SIGKILL and --resume; bad priors, missing files,
// a changed seed on resume and an existing result are refused with exit 2
// naming the file and key; under `mpirun -np 2` the walkers are spread over
// the ranks and the chain (fresh and resumed) is the one-process chain.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ancfit/general/journal.hpp"
#include "fixtures.hpp"
#include "ancfit/problem/fit_spec.hpp"
#include "ancfit/general/errors.hpp"
#include "run_ancfit.hpp"
#include "temp_dir.hpp"
#include "twin_runs.hpp"

using namespace ancfit;
using namespace ancfit::test;
namespace fs = std::filesystem;

using ancfit::RunJournal;

namespace {

using ancfit::test::kSource;

// The 250 rpm tank case synthesized on 48 elements with fy_scale 1.75 and
// damping ratio 0.03, 2 mm noise; fitted on 12 (mesh error a few percent of
// sigma: no inverse crime, no visible bias).  `parameters` the
// [[parameter]] tables.
fs::path pipe_twin(const TempDir& dir, const std::string& parameters) {
  const std::string tank = kSource + "/experiments/osaka/table52_250rpm.toml";
  const fs::path data = dir.path() / "twin.csv";
  const Run run = run_ancfit(dir, "synth " + shell_quoted(tank) + " -o " + shell_quoted(data.string()) +
                                      " --noise 0.002 --seed 5 --set mesh.elements=48"
                                      " --set hydro.fy_scale=1.75 --set damping.ratio=0.03");
  INFO(run.err);
  REQUIRE(run.status == 0);
  return dir.write("twin.toml", "name = \"posterior-twin\"\n[[case]]\nfile = \"" + tank +
                                    "\"\ndata = \"twin.csv\"\nset = [\"mesh.elements=12\"]\n" + parameters);
}

const char* kPosteriorFyScale = R"(
[[parameter]]
name = "hydro.fy_scale"
initial = 1.2
lower = 0.5
upper = 3.0
)";
const char* kDamping = R"(
[[parameter]]
name = "damping.ratio"
initial = 0.01
lower = 0.001
upper = 0.2
transform = "log"
)";

Run posterior(const TempDir& dir, const fs::path& fit, const fs::path& out, const std::string& options) {
  return run_ancfit(dir, "posterior " + shell_quoted(fit.string()) + " -o " + shell_quoted(out.string()) +
                             " --no-plots --quiet " + options);
}

}  // namespace

TEST_CASE(
    "ancfit posterior on a pipe twin: a short chain's 95 % credible intervals cover the truth and it is not trusted",
    "[posterior][twin][unsanitized]") {
  const TempDir dir;
  const fs::path fit = pipe_twin(dir, std::string(kPosteriorFyScale) + kDamping);
  const fs::path out = dir.path() / "out";
  // A short chain (250 iterations of 6 walkers, ~10 tau: the suite's budget).
  const Run run = posterior(dir, fit, out, "--walkers 6 --steps 250 --burn-in 50 --predictive-samples 12");
  INFO(run.out << run.err);
  REQUIRE(run.status == 0);
  CHECK_THAT(run.out, Catch::Contains("posterior 'posterior-twin'"));
  const auto result = nlohmann::json::parse(read_text(out / "posterior.json"));
  CHECK(result["walkers"] == 6);
  CHECK(result["burn_in"] == 50);
  CHECK(result["samples"] == 6 * 200);
  // ... and it says so: N < 50 tau (200 iterations kept, ~13 tau).
  CHECK(result["trusted"] == false);
  CHECK(result["verdict"] == "too short to trust");
  CHECK_THAT(result["warnings"][0].get<std::string>(),
             Catch::StartsWith("too short to trust: hydro.fy_scale: 200 iterations after burn-in < 50 tau = "));
  CHECK_THAT(run.out, Catch::Contains("TOO SHORT TO TRUST"));
  CHECK(result["sigma_convention"] == "given");
  const double acceptance = result["acceptance"];
  CHECK(acceptance > 0.2);
  CHECK(acceptance < 0.8);
  const double truth[] = {1.75, 0.03};
  for (int j = 0; j < 2; ++j) {
    const auto& p = result["parameters"][j];
    const double mean = p["mean"], sd = p["sd"], lo = p["credible95"][0], hi = p["credible95"][1];
    const double se = p["linearized"]["std_error"];
    INFO(p.dump());
    // Measured: fy_scale mean 1.7695 (estimate 1.7701), sd 0.0124 vs SE 0.0118,
    // 95 % [1.7439, 1.7957] (linearized [1.7469, 1.7934]); damping.ratio mean
    // 0.03038 (0.03026), sd 0.000918 vs SE 0.000937, 95 % [0.02846, 0.03191];
    // acceptance 0.69, tau 15, ESS 82, R-hat 1.19-1.20 (hence "too short").
    // A chain too short to trust gives no Monte-Carlo error to hold its mean
    // and sd to (its tau and ESS are underestimates): the next test does that
    // on a trusted chain.  Here the truth inside the 95 % interval, and the
    // report's sd/SE its own.
    CHECK(lo < truth[j]);
    CHECK(truth[j] < hi);
    CHECK(p["linearized"]["sd_over_se"].get<double>() == Approx(sd / se));
  }
  // chains.csv: the agreed header and the samples after burn-in.
  const std::string chains = read_text(out / "chains.csv");
  CHECK(chains.substr(0, chains.find('\n')) == "iteration,walker,log_posterior,hydro.fy_scale,damping.ratio");
  CHECK(std::count(chains.begin(), chains.end(), '\n') == 1 + 6 * 200);
  CHECK(chains.find("\n50,0,") != std::string::npos);
  CHECK(chains.find("\n49,") == std::string::npos);
  // The bands: one row per marker, the model's 95 % inside the predictive one.
  const std::string bands = read_text(out / "predictive.csv");
  CHECK(bands.rfind("case,z,x_measured,y_measured,sigma_x,sigma_y,x_model_q025", 0) == 0);
  CHECK(std::count(bands.begin(), bands.end(), '\n') > 20);
  CHECK(fs::exists(out / "report.md"));
  CHECK_THAT(read_text(out / "report.md"), Catch::Contains("95 % credible"));
}

TEST_CASE(
    "ancfit posterior: a long enough chain is trusted and its mean and sd are the linearization's within Monte-Carlo "
    "error",
    "[posterior][twin][trusted][unsanitized]") {
  // A cheap posterior that is trusted: fy_scale alone at 250 rpm (nearly
  // linear), fitted on 10 elements, the truth 1.75 on 80 (synthesize_twin),
  // 2 mm noise.  10 walkers: R-hat over 2 groups of 5, R-hat - 1 ~ (tau -
  // 1)/(5 N), 0.004 at N = 50 tau (the default 8 in 4 groups: 0.01; 16
  // walkers gave the same tau per iteration).  2000 iterations after a
  // burn-in of 400: 20000 forward solves, 17 s of CPU (49 s wall at load 8).
  const TempDir dir;
  const std::vector<std::string> truth = {"hydro.fy_scale=1.75"};
  std::vector<std::string> on_fit_mesh = truth;
  on_fit_mesh.push_back("mesh.elements=10");
  write_tank_run(synthesize_twin(read_case(kTankCase, on_fit_mesh), 0.002, 3, truth), dir.path() / "cheap.csv");
  const fs::path fit =
      dir.write("cheap.toml", "name = \"cheap-twin\"\n[[case]]\nfile = \"" + kTankCase +
                                  "\"\ndata = \"cheap.csv\"\nset = [\"mesh.elements=10\"]\n" + kPosteriorFyScale);
  const fs::path out = dir.path() / "out";
  const Run run = posterior(dir, fit, out, "--walkers 10 --steps 2000 --burn-in 400 --predictive-samples 4");
  INFO(run.out << run.err);
  REQUIRE(run.status == 0);
  CHECK_THAT(run.out, Catch::StartsWith("posterior 'cheap-twin': trusted;"));
  const auto result = nlohmann::json::parse(read_text(out / "posterior.json"));
  CHECK(result["trusted"] == true);
  CHECK_THAT(result["verdict"].get<std::string>(), Catch::StartsWith("trusted"));
  CHECK_FALSE(result.contains("suggested_steps"));
  for (const auto& w : result["warnings"]) CHECK_THAT(w.get<std::string>(), !Catch::Contains("too short"));
  const auto& p = result["parameters"][0];
  INFO(p.dump());
  const double mean = p["mean"], sd = p["sd"], mcse = p["mcse"], ess = p["ess"], tau = p["tau"], rhat = p["rhat"];
  const double estimate = p["linearized"]["estimate"], se = p["linearized"]["std_error"];
  // Measured: tau 23.9 (1600 kept = 67 tau), ESS 670, R-hat 1.0026 (for
  // stationary chains 1 + (tau - 1)/(2n), n = 800 x 5: 1.0029); mean
  // 1.76064 against the estimate 1.76104 (1.3 MCSE), sd/SE 1.001.
  CHECK(1600 >= 50.0 * tau);
  CHECK(400 >= 3.0 * tau);
  CHECK(rhat <= 1.01);
  // The linearization's Gaussian is the posterior here: the mean within 4
  // MCSE of the estimate, the sd within 4 of its Monte-Carlo error
  // (~1/sqrt(2 ESS) relative: 2.7 %) of the SE.
  CHECK(std::abs(mean - estimate) < 4.0 * mcse);
  CHECK(std::abs(sd / se - 1.0) < 4.0 / std::sqrt(2.0 * ess));
  // And the report says so (shift < 0.25 SE, sd/SE within 15 %: ~6 of these
  // Monte-Carlo errors); the truth is inside the 95 % credible interval.
  CHECK(p["linearized"]["agrees"] == true);
  CHECK(p["credible95"][0].get<double>() < 1.75);
  CHECK(1.75 < p["credible95"][1].get<double>());
}

TEST_CASE("ancfit posterior: bitwise the same chain on 1 and 2 threads and after a SIGKILL and --resume",
          "[posterior][resume]") {
  const TempDir dir;
  const fs::path fit = pipe_twin(dir, kPosteriorFyScale);
  const std::string common = "--walkers 6 --steps 24 --burn-in 4 --predictive-samples 4";
  const fs::path one = dir.path() / "one", two = dir.path() / "two", killed = dir.path() / "killed";
  Run run = posterior(dir, fit, one, common + " --threads 1");
  INFO(run.out << run.err);
  REQUIRE(run.status == 0);
  run = posterior(dir, fit, two, common + " --threads 2");
  REQUIRE(run.status == 0);
  CHECK(read_text(one / "chains.csv") == read_text(two / "chains.csv"));
  CHECK(read_text(one / "predictive.csv") == read_text(two / "predictive.csv"));

  const std::string arguments = "posterior " + shell_quoted(fit.string()) + " -o " + shell_quoted(killed.string()) +
                                " --no-plots --quiet --threads 2 " + common;
  CHECK(kill_after_records(dir, arguments, 10) == 137);  // SIGKILL after the 10th iteration
  CHECK_FALSE(fs::exists(killed / "posterior.json"));
  // Without --resume (or --force) the unfinished chain is not thrown away.
  run = run_ancfit(dir, arguments);
  CHECK(run.status == 2);
  CHECK_THAT(run.err, Catch::Contains("journal.jsonl") && Catch::Contains("--resume"));
  // A resume with another seed is refused, naming the journal and the field.
  run = run_ancfit(dir, arguments + " --resume --seed 2");
  CHECK(run.status == 2);
  CHECK_THAT(run.err, Catch::Contains("journal.jsonl") && Catch::Contains("seed"));
  run = run_ancfit(dir, arguments + " --resume");
  INFO(run.err);
  REQUIRE(run.status == 0);
  CHECK(read_text(killed / "chains.csv") == read_text(one / "chains.csv"));
  CHECK(read_text(killed / "predictive.csv") == read_text(one / "predictive.csv"));
  auto a = nlohmann::json::parse(read_text(one / "posterior.json"));
  auto b = nlohmann::json::parse(read_text(killed / "posterior.json"));
  CHECK(b["resumed_iterations"] == 10);
  for (auto* j : {&a, &b}) j->erase("wall_time_s"), j->erase("resumed_iterations");
  CHECK(a == b);
  // A finished result is not overwritten without --force.
  run = posterior(dir, fit, one, common);
  CHECK(run.status == 2);
  CHECK_THAT(run.err, Catch::Contains("posterior.json") && Catch::Contains("--force"));

  // --resume --steps N extends the finished 24-iteration chain to 36: bitwise
  // the chain of a 36-iteration run from the start (the proposals depend on
  // the iteration, not on the length); a shorter --steps is refused.
  const std::string longer = "--walkers 6 --steps 36 --burn-in 4 --predictive-samples 4";
  const fs::path whole = dir.path() / "whole";
  run = posterior(dir, fit, whole, longer);
  REQUIRE(run.status == 0);
  run = posterior(dir, fit, one, longer + " --resume");
  INFO(run.err);
  REQUIRE(run.status == 0);
  CHECK(read_text(one / "chains.csv") == read_text(whole / "chains.csv"));
  CHECK(read_text(one / "predictive.csv") == read_text(whole / "predictive.csv"));
  a = nlohmann::json::parse(read_text(whole / "posterior.json"));
  b = nlohmann::json::parse(read_text(one / "posterior.json"));
  CHECK(b["resumed_iterations"] == 24);
  for (auto* j : {&a, &b}) j->erase("wall_time_s"), j->erase("resumed_iterations");
  CHECK(a == b);
  CHECK(RunJournal::finished_at(one / "journal.jsonl"));
  run = posterior(dir, fit, one, "--walkers 6 --steps 30 --burn-in 4 --resume");
  CHECK(run.status == 2);
  CHECK_THAT(run.err, Catch::Contains("has 36 iterations already; give --steps at least that"));
}

TEST_CASE("ancfit posterior: a chain too short to trust says how long would do", "[posterior][cli]") {
  const TempDir dir;
  const fs::path fit = pipe_twin(dir, kPosteriorFyScale);
  const fs::path out = dir.path() / "out";
  const Run run = posterior(dir, fit, out, "--walkers 6 --steps 40 --burn-in 10 --predictive-samples 4");
  INFO(run.out << run.err);
  REQUIRE(run.status == 0);
  const auto result = nlohmann::json::parse(read_text(out / "posterior.json"));
  REQUIRE(result["trusted"] == false);
  // 50 tau after a burn-in of the same share (30 of 40 kept), half again for tau's growth, in hundreds.
  double tau = 0.0;
  for (const auto& p : result["parameters"]) tau = std::max(tau, p["tau"].get<double>());
  const long expected = static_cast<long>(std::ceil(std::max(1.5 * 50.0 * tau / 0.75, 140.0) / 100.0)) * 100;
  CHECK(result["suggested_steps"].get<long>() >= expected);
  CHECK_THAT(read_text(out / "report.md"), Catch::Contains("ancfit posterior --resume --steps " +
                                                           std::to_string(result["suggested_steps"].get<long>())));
}

TEST_CASE("ancfit posterior: bad priors and missing files exit 2 naming the file and the key", "[posterior][cli]") {
  const TempDir dir;
  const std::string tank = kSource + "/experiments/osaka/table52_250rpm.toml";
  const std::string data = kSource + "/experiments/osaka/runs/synthetic_250rpm.csv";
  const auto fit_with = [&](const std::string& name, const std::string& prior) {
    return dir.write(name, "[[case]]\nfile = \"" + tank + "\"\ndata = \"" + data +
                               "\"\n[[parameter]]\nname = \"hydro.fy_scale\"\ninitial = 1.2\nlower = 0.5\n"
                               "upper = 3.0\n" +
                               prior);
  };
  const struct {
    const char* prior;
    const char* key;
    const char* expected;
  } bad[] = {{"prior = \"cauchy\"\n", "parameter.0.prior", "expected one of"},
             {"prior = \"normal\"\nprior_mean = 1.7\n", "parameter.0.prior_sd", "missing"},
             {"prior = \"normal\"\nprior_mean = 1.7\nprior_sd = 0\n", "parameter.0.prior_sd", "> 0"},
             {"prior_mean = 1.7\n", "parameter.0.prior_mean", "only with prior = \"normal\""},
             {"prior = \"normal\"\nprior_mean = \"a\"\nprior_sd = 1\n", "parameter.0.prior_mean", "expected a number"},
             {"prior_scale = 1\n", "parameter.0.prior_scale", "unknown key"}};
  int i = 0;
  for (const auto& b : bad) {
    const fs::path fit = fit_with("bad" + std::to_string(i++) + ".toml", b.prior);
    const Run run = posterior(dir, fit, dir.path() / "out", "");
    INFO(b.prior << run.err);
    CHECK(run.status == 2);
    CHECK_THAT(run.err, Catch::Contains(fit.string()) && Catch::Contains(b.key) && Catch::Contains(b.expected));
    CHECK_FALSE(fs::exists(dir.path() / "out" / "posterior.json"));
  }
  // The reader keeps a good normal prior.
  const FitSpec spec = read_fit_spec(fit_with("good.toml", "prior = \"normal\"\nprior_mean = 1.7\nprior_sd = 0.2\n"));
  CHECK(spec.parameters[0].prior == ParameterPrior::Normal);
  CHECK(spec.parameters[0].prior_mean == 1.7);
  CHECK(spec.parameters[0].prior_sd == 0.2);
  CHECK(read_fit_spec(fit_with("plain.toml", "")).parameters[0].prior == ParameterPrior::Uniform);

  Run run = posterior(dir, dir.path() / "missing.toml", dir.path() / "out", "");
  CHECK(run.status == 2);
  CHECK_THAT(run.err, Catch::Contains("missing.toml"));
  run = posterior(dir, fit_with("odd.toml", ""), dir.path() / "out", "--walkers 5");
  CHECK(run.status == 2);
  CHECK_THAT(run.err, Catch::Contains("--walkers"));
  run = posterior(dir, fit_with("burn.toml", ""), dir.path() / "out", "--steps 10 --burn-in 10");
  CHECK(run.status == 2);
  CHECK_THAT(run.err, Catch::Contains("--burn-in"));
  run = posterior(dir, fit_with("resume.toml", ""), dir.path() / "nothing", "--resume");
  CHECK(run.status == 2);
  CHECK_THAT(run.err, Catch::Contains("journal.jsonl"));
  // The help: the command listed, its options documented.
  run = run_ancfit(dir, "--help");
  CHECK_THAT(run.out, Catch::Contains("posterior FIT.toml -o DIR"));
  run = run_ancfit(dir, "posterior --help");
  CHECK(run.status == 0);
  for (const char* option : {"--walkers", "--steps", "--burn-in", "--seed", "--threads", "--resume", "--force"})
    CHECK_THAT(run.out, Catch::Contains(option));
}

TEST_CASE("ancfit posterior: a normal prior pulls the posterior as the conjugate formula says",
          "[posterior][prior][unsanitized]") {
  // fy_scale alone, nearly linear: a normal prior N(m0, s0) combines with
  // the likelihood N(estimate, SE) into precision 1/SE^2 + 1/s0^2.  With
  // s0 = SE and m0 = estimate + 2 SE the sd shrinks by sqrt(2) and the mean
  // moves halfway, to estimate + SE.  The estimate and SE from `ancfit fit`
  // (which ignores priors).
  const TempDir dir;
  const fs::path flat = pipe_twin(dir, kPosteriorFyScale);
  Run run = run_ancfit(dir, "fit " + shell_quoted(flat.string()) + " -o " +
                                shell_quoted((dir.path() / "fit").string()) + " --no-plots --quiet");
  INFO(run.out << run.err);
  REQUIRE(run.status == 0);
  const auto fitted = nlohmann::json::parse(read_text(dir.path() / "fit" / "result.json"))["parameters"][0];
  const double estimate = fitted["estimate"], se = fitted["std_error"];
  std::ostringstream prior;
  prior.precision(17);
  prior << kPosteriorFyScale << "prior = \"normal\"\nprior_mean = " << estimate + 2.0 * se << "\nprior_sd = " << se
        << "\n";
  const std::string text = read_text(flat);
  const fs::path informed = dir.write("informed.toml", text.substr(0, text.find("\n[[parameter]]")) + prior.str());
  const fs::path out = dir.path() / "informed";
  run = posterior(dir, informed, out, "--walkers 6 --steps 250 --burn-in 50 --predictive-samples 0");
  INFO(run.out << run.err);
  REQUIRE(run.status == 0);
  const auto p = nlohmann::json::parse(read_text(out / "posterior.json"))["parameters"][0];
  const double mean = p["mean"], sd = p["sd"], ess = p["ess"];
  INFO(p.dump());
  CHECK(p["prior"]["kind"] == "normal");
  CHECK(p["linearized"]["estimate"] == estimate);  // the fit's, prior or not
  // Measured: ESS 77; the mean moved 1.04 SE (expected 1), the sd 0.92 of SE/sqrt(2).
  CHECK(std::abs((mean - estimate) / se - 1.0) < 4.0 * (sd / se) / std::sqrt(ess) + 0.05);
  CHECK(std::abs(sd / (se / std::sqrt(2.0)) - 1.0) < 4.0 / std::sqrt(2.0 * ess) + 0.05);
}

TEST_CASE("mpirun -np 2 ancfit posterior spreads the walkers and writes the one-process chain",
          "[posterior][cli][mpi][resume]") {
  require_mpi();
  const TempDir dir;
  const fs::path fit = pipe_twin(dir, std::string(kPosteriorFyScale) + kDamping);
  // 8 walkers: each half-step's 4 proposals, 2 on each rank.
  const std::string common = "--walkers 8 --steps 16 --burn-in 4 --predictive-samples 4 --threads 1 --no-plots";
  const fs::path one = dir.path() / "one", spread = dir.path() / "spread", resumed = dir.path() / "resumed";
  const Run run = run_ancfit(
      dir, "posterior " + shell_quoted(fit.string()) + " -o " + shell_quoted(one.string()) + " --quiet " + common);
  INFO(run.out << run.err);
  REQUIRE(run.status == 0);
  std::string log;
  const std::string arguments = "posterior " + shell_quoted(fit.string()) + " " + common + " -o ";
  int status = run_ancfit_mpi(dir, arguments + shell_quoted(spread.string()), log);
  INFO(log);
  REQUIRE(status == 0);
  // Each rank evaluated half of the start (8) and of every half-step (16 x 8):
  // 68 each; one summary, from rank 0.
  CHECK(log.find("posterior: rank 0 of 2 evaluated 68 walker positions") != std::string::npos);
  CHECK(log.find("posterior: rank 1 of 2 evaluated 68 walker positions") != std::string::npos);
  CHECK(log.find("walkers on 2 MPI ranks") != std::string::npos);
  CHECK(log.find("report: ") == log.rfind("report: "));
  const auto same_outputs = [&](const fs::path& other) {
    CHECK(read_text(other / "chains.csv") == read_text(one / "chains.csv"));
    CHECK(read_text(other / "predictive.csv") == read_text(one / "predictive.csv"));
    auto a = nlohmann::json::parse(read_text(one / "posterior.json"));
    auto b = nlohmann::json::parse(read_text(other / "posterior.json"));
    for (auto* j : {&a, &b}) j->erase("wall_time_s"), j->erase("resumed_iterations");
    CHECK(a == b);
  };
  same_outputs(spread);
  const std::string journal = read_text(one / "journal.jsonl");
  CHECK(read_text(spread / "journal.jsonl") == journal);

  // Resumed under mpirun from a journal cut after 6 iterations: the other
  // ranks get the journal's state from rank 0 and go on from it.
  std::size_t cut = 0;
  for (int line = 0; line < 7; ++line) cut = journal.find('\n', cut) + 1;
  fs::create_directories(resumed);
  dir.write("resumed/journal.jsonl", journal.substr(0, cut));
  status = run_ancfit_mpi(dir, arguments + shell_quoted(resumed.string()) + " --resume", log);
  INFO(log);
  REQUIRE(status == 0);
  CHECK(log.find("resumed: 6 of 16 iterations") != std::string::npos);
  CHECK(log.find("posterior: rank 1 of 2 evaluated 40 walker positions") != std::string::npos);  // 10 x 4
  same_outputs(resumed);
  CHECK(nlohmann::json::parse(read_text(resumed / "posterior.json"))["resumed_iterations"] == 6);

  // Bad input under mpirun: exit 2, the message once.
  status = run_ancfit_mpi(dir,
                          "posterior " + shell_quoted((dir.path() / "missing.toml").string()) + " -o " +
                              shell_quoted((dir.path() / "bad").string()),
                          log);
  CHECK(status == 2);
  CHECK(log.find("missing.toml") != std::string::npos);
  CHECK(log.find("missing.toml") == log.rfind("missing.toml"));
}
