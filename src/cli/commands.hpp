// The subcommands of `ancfit`.  Each takes the arguments after "ancfit"
// (argv[0] is the command name) and returns the process exit status.
#pragma once

namespace ancfit::cli {

int run_simulate(int argc, char** argv);
int run_check(int argc, char** argv);
int run_average(int argc, char** argv);
int run_fit(int argc, char** argv);
int run_synth(int argc, char** argv);
int run_sensitivity(int argc, char** argv);
int run_compare(int argc, char** argv);
int run_design(int argc, char** argv);
int run_posterior(int argc, char** argv);
int run_validate(int argc, char** argv);

}  // namespace ancfit::cli
