// `ancfit` without Ceres and MPI: the commands that need them (fit, compare,
// design, posterior, sensitivity) are in the program ancfit-calibrate beside
// it, which `ancfit` becomes by execv (docs/performance.md, "Start-up").
#pragma once

#include <string>

namespace ancfit::cli {

// fit, compare, design, posterior or sensitivity.
bool is_calibration_command(const std::string& command);

// Replaces this process by ancfit-calibrate from the directory of this
// program (/proc/self/exe) with the same argv (argv[0] "ancfit", argv[1] the
// command): the same process id, environment (mpirun's), signal
// dispositions and open files.  Returns only when that fails, after printing
// "ancfit: COMMAND: cannot run FILE (reason) ...": kExitInternal.
int exec_calibration_program(const std::string& command, char** argv);

}  // namespace ancfit::cli
