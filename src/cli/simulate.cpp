// `ancfit simulate CASE.toml -o PROFILE.csv [--summary S.json] [--ds DS] [--set K=V ...] [--force]`
#include <complex>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <sstream>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ancfit/general/atomic_file.hpp"
#include "ancfit/case/case_io.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/general/format.hpp"
#include "ancfit/data/profile.hpp"
#include "ancfit/solvers/simulate.hpp"
#include "ancfit/solvers/summary.hpp"
#include "commands.hpp"
#include "common.hpp"

namespace ancfit::cli {
namespace {

namespace po = boost::program_options;

// A few lines for a person; the JSON summary is the complete record.
void print_summary(const SimulationSummary& s) {
  std::printf("case '%s': %s after %d Newton iterations (%.3g s)\n", s.name.c_str(),
              s.converged ? "converged" : "NOT converged", s.iterations, s.wall_time_s);
  std::printf("  max |x| = %.6g m at s = %.6g m\n", s.max_abs_x, s.s_at_max_abs_x);
  std::printf("  max |y| = %.6g m at s = %.6g m\n", s.max_abs_y, s.s_at_max_abs_y);
  std::printf("  bottom z = %.6g m\n", s.bottom_z);
  const Vec3& force = s.reactions.top_force;
  std::printf("  top force = (%.6g, %.6g, %.6g) N\n", force[0], force[1], force[2]);
  std::printf("  damping: omega_b = %.6g rad/s, gamma_d = %.6g s, gamma_s = %.6g s\n", s.damping.omega_b,
              s.damping.gamma_d, s.damping.gamma_s);
  if (s.path_points > 0)
    std::printf("  damping path: %d arclength points, %d turning points\n", s.path_points, s.turning_points);
  if (s.method == "transient")
    std::printf("  transient: %s after %.4g s simulated\n", s.settled ? "settled" : "NOT settled", s.simulated_time_s);
  if (s.mesh_error)
    std::printf("  mesh error: about %.3g m (%.3g of the peak) on %d elements%s, against %d\n", s.mesh_error->profile,
                s.mesh_error->relative(), s.elements, s.elements_auto ? " (chosen by mesh.elements = \"auto\")" : "",
                s.mesh_error->coarse_elements);
  else if (!s.mesh_error_note.empty())
    std::printf("  mesh error: %s\n", s.mesh_error_note.c_str());
  if (s.stability.checked) {
    const StabilityReport& st = s.stability;
    const ModalStability& roots = st.eigenvalues;
    if (roots.computed && !roots.rightmost.empty()) {
      const std::string by =
          roots.all_roots ? "all " + std::to_string(roots.roots) + " eigenvalues"
                          : "the " + std::to_string(roots.roots) +
                                " slowest eigenvalues (|lambda| <= " + format_significant(roots.coverage, 3) + " 1/s)";
      const std::complex<double> rightmost = roots.rightmost.front();
      std::printf("  stability: %s by %s: %d with Re > 0; rightmost %.4g %c %.4gi 1/s\n", roots.verdict.c_str(),
                  by.c_str(), roots.unstable_eigenvalues, rightmost.real(), rightmost.imag() < 0.0 ? '-' : '+',
                  std::abs(rightmost.imag()));
      // Internal damping whirls the modes below the spin: say when some were not looked at.
      if (!roots.covers_spin)
        std::printf(
            "  stability: the roots above %.3g 1/s, among them modes below the spin (%.4g rad/s) "
            "that can whirl, were not computed (more with --stability-roots): the verdict is "
            "the transient's\n",
            roots.coverage, std::abs(s.rpm) * std::numbers::pi / 30.0);
    } else if (roots.computed) {
      std::printf("  stability: %s by eigenvalues: %s\n", roots.verdict.c_str(), roots.reason.c_str());
    } else {
      std::printf("  stability: %s by the transient (eigenvalues not computed: %s)\n", st.verdict.c_str(),
                  roots.reason.c_str());
    }
    if (st.transient_note.empty())
      std::printf("  stability transient: %s (perturbation amplified x%.3g over %.3g s)\n",
                  st.transient_verdict.c_str(), st.amplification, st.duration);
    else
      std::printf("  stability transient: %s: %s\n", st.transient_verdict.c_str(), st.transient_note.c_str());
    if (st.method != "transient" || st.verdict != st.transient_verdict)
      std::printf("  stability verdict: %s (by %s)\n", st.verdict.c_str(), st.method.c_str());
  }
}

// Fails before a long solve, not after it, when an output cannot be placed,
// would overwrite a file without --force, or is named twice (the second
// write would replace the first: -o s.csv --summary s.csv lost the profile).
void check_outputs(const std::vector<std::pair<std::string, std::optional<std::string>>>& outputs, bool force) {
  std::vector<std::pair<std::string, std::filesystem::path>> seen;
  for (const auto& [option, path] : outputs) {
    if (!path) continue;  // not given
    if (path->empty()) throw InputError(option + ": expected a file name, got an empty one");
    require_directory_of(*path);
    refuse_overwrite(*path, force, " (use --force to overwrite it)");
    std::error_code error;
    std::filesystem::path resolved = std::filesystem::weakly_canonical(*path, error);
    if (error) resolved = std::filesystem::absolute(*path).lexically_normal();
    for (const auto& [other_option, other] : seen)
      if (resolved == other)
        throw InputError(option + " " + *path + ": the same file as " + other_option +
                         "; give each output its own file");
    seen.emplace_back(option, resolved);
  }
}

}  // namespace

int run_simulate(int argc, char** argv) {
  return run_guarded("simulate", [&] {
    po::options_description visible(
        "Usage: ancfit simulate CASE.toml -o PROFILE.csv [options]\n"
        "Forward solve of a case; writes the deformed centreline (s,x,y,z).\n\nOptions");
    add_help_option(visible);
    visible.add_options()("output,o", po::value<std::string>()->value_name("PROFILE.csv"),
                          "profile CSV to write (required)")(
        "summary", po::value<std::string>()->value_name("SUMMARY.json"), "also write the summary JSON")(
        "ds", po::value<double>()->value_name("DS")->default_value(0.0, "0"),
        "arc-length spacing of the profile rows in m (0: one row per mesh node)");
    add_set_option(visible, "override a case key by its dotted path (repeatable), e.g. drive.rpm=300");
    visible.add_options()("history", po::value<std::string>()->value_name("FILE.csv"),
                          "transient: write marker time histories (t,marker,s,x,y,z)")(
        "check-stability",
        "steady: check whether the state is dynamically stable, by the "
        "eigenvalues of its linearized motion and by a short perturbed "
        "transient (reported in the summary)")(
        "stability-roots", po::value<int>()->default_value(0),
        "with --check-stability on a mesh above the dense limit (800 free coordinates): how "
        "many of the slowest eigenvalues to compute (0: as many as reach past the spin, up to 500)")(
        "no-mesh-error",
        "with --summary: skip the second, coarser solve that estimates the "
        "profile's discretization error")("force", "overwrite outputs that exist")("quiet,q", "no progress on stderr");
    const auto parsed = parse_command_line(argc, argv, visible, "case");
    if (!parsed) return kExitOk;
    const po::variables_map& args = *parsed;
    require(args, "case", "simulate", "CASE.toml");
    require(args, "output", "simulate", "-o PROFILE.csv");
    const double ds = args["ds"].as<double>();
    if (!(ds >= 0.0)) {
      std::ostringstream got;
      got << ds;
      throw InputError("--ds: expected a spacing >= 0 m, got " + got.str());
    }
    const std::string profile_path = args["output"].as<std::string>();
    const std::string summary_path = args.count("summary") ? args["summary"].as<std::string>() : "";
    const std::string history_path = args.count("history") ? args["history"].as<std::string>() : "";
    const auto given = [&](const char* name) {
      return args.count(name) ? std::optional<std::string>(args[name].as<std::string>()) : std::nullopt;
    };
    check_outputs({{"-o", given("output")}, {"--summary", given("summary")}, {"--history", given("history")}},
                  args.count("force") > 0);
    const Case c = read_case(args["case"].as<std::string>(), values_of(args, "set"));
    SimulateOptions options;
    options.quiet = args.count("quiet") > 0;
    options.record_history = !history_path.empty();
    options.check_stability = args.count("check-stability") > 0;
    options.stability_roots = args["stability-roots"].as<int>();
    if (options.stability_roots < 0)
      throw InputError("--stability-roots: expected a count >= 0 (0: enough to reach past the spin), got " +
                       std::to_string(options.stability_roots));
    options.estimate_mesh_error = !summary_path.empty() && args.count("no-mesh-error") == 0;
    if (options.record_history && c.solver.method != SolverMethod::Transient)
      throw InputError(
          "--history: needs solver.method = \"transient\" (set it with --set "
          "solver.method=transient)");
    const SimulationResult result = simulate(c, options);
    if (!history_path.empty()) write_history_csv(result.history, history_path);

    write_profile_csv(result_profile(result, ds), profile_path);
    const SimulationSummary summary = summarize(result);
    if (!summary_path.empty()) write_file_atomically(summary_path, summary_json(summary).dump(2) + "\n");
    print_summary(summary);

    if (!result.converged) {
      print_error(c.source.string() + ": the solve did not converge (outputs written anyway)");
      return kExitSolverFailed;
    }
    return kExitOk;
  });
}

}  // namespace ancfit::cli
