// `ancfit CMD ...`: dispatch to the subcommand; the commands do the work.
// Compiled twice (CMakeLists.txt): into `ancfit`, which runs simulate, check,
// average and synth itself and hands fit, compare, design, posterior, validate
// and sensitivity to `ancfit-calibrate` (exec_calibration.hpp), and with
// ANCFIT_ALL_COMMANDS into `ancfit-calibrate`, which runs every command.
#include <cstring>
#include <iostream>
#include <string>

#include "ancfit/version.hpp"
#include "commands.hpp"
#include "common.hpp"
#ifndef ANCFIT_ALL_COMMANDS
#include "exec_calibration.hpp"
#endif

namespace {

void print_usage(std::ostream& out) {
  out << "Usage: ancfit COMMAND [options]\n"
         "\n"
         "Commands:\n"
         "  simulate CASE.toml -o PROFILE.csv   forward solve; writes the deformed centreline\n"
         "  check FILE                          validate a case file or tank run and say what is wrong\n"
         "  average TRACKS.csv -o PROFILE.csv   average raw marker tracks into a tank-run profile\n"
         "  fit FIT.toml -o DIR [--force]       calibrate: estimates, uncertainty, identifiability, report\n"
         "  compare FIT.toml --law LIST -o DIR  which material law the data support (AICc, BIC, LRT)\n"
         "  compare FIT.toml --variant OTHER.toml -o DIR   which variant (free parameters, scopes) the data support\n"
         "  validate FIT.toml -o DIR            each case held out, predicted from the others with its band\n"
         "  design FIT.toml --candidate KEY=lo:hi:step -o DIR   which tank run to do next (D/A-optimal)\n"
         "  posterior FIT.toml -o DIR           Bayesian calibration by MCMC: posterior, credible intervals\n"
         "  synth CASE.toml -o RUN.csv --noise SIGMA --seed N   synthetic tank run from the model\n"
         "  sensitivity (CASE.toml | FIT.toml) --method local|oat|morris|sobol -o DIR   sensitivity report\n"
         "\n"
         "Options:\n"
         "  -h, --help      show this help\n"
         "  --version       print the version\n"
         "\n"
         "'ancfit COMMAND --help' lists the options of a command.\n";
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ancfit::cli;
  if (argc < 2) {
    print_usage(std::cerr);
    return kExitBadInput;
  }
  const std::string command = argv[1];
  if (command == "--help" || command == "-h" || command == "help") {
    print_usage(std::cout);
    return kExitOk;
  }
  if (command == "--version") {
    std::cout << "ancfit " << ancfit::kVersion << "\n";
    return kExitOk;
  }
  if (command == "simulate") return run_simulate(argc - 1, argv + 1);
  if (command == "check") return run_check(argc - 1, argv + 1);
  if (command == "average") return run_average(argc - 1, argv + 1);
  if (command == "synth") return run_synth(argc - 1, argv + 1);
#ifdef ANCFIT_ALL_COMMANDS
  if (command == "fit") return run_fit(argc - 1, argv + 1);
  if (command == "compare") return run_compare(argc - 1, argv + 1);
  if (command == "design") return run_design(argc - 1, argv + 1);
  if (command == "validate") return run_validate(argc - 1, argv + 1);
  if (command == "posterior") return run_posterior(argc - 1, argv + 1);
  if (command == "sensitivity") return run_sensitivity(argc - 1, argv + 1);
#else
  if (is_calibration_command(command)) return exec_calibration_program(command, argv);
#endif
  print_error("unknown command '" + command + "' (try 'ancfit --help')");
  return kExitBadInput;
}
