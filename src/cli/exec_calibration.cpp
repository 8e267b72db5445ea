#include "exec_calibration.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>

#include "common.hpp"

#ifndef ANCFIT_CALIBRATION_PROGRAM
#define ANCFIT_CALIBRATION_PROGRAM "ancfit-calibrate"
#endif

namespace ancfit::cli {

bool is_calibration_command(const std::string& command) {
  return command == "fit" || command == "compare" || command == "design" || command == "posterior" ||
         command == "sensitivity" || command == "validate";
}

int exec_calibration_program(const std::string& command, char** argv) {
  const std::string advice =
      "; fit, compare, design, posterior, validate and sensitivity are in that program, which is built and "
      "installed beside ancfit";
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) {
    print_error(command + ": cannot find " + ANCFIT_CALIBRATION_PROGRAM +
                " (the directory of this program: /proc/self/exe: " + error.message() + ")" + advice);
    return kExitInternal;
  }
  const std::filesystem::path program = self.parent_path() / ANCFIT_CALIBRATION_PROGRAM;
  ::execv(program.c_str(), argv);
  const int reason = errno;
  print_error(command + ": cannot run " + program.string() + " (" + std::strerror(reason) + ")" + advice);
  return kExitInternal;
}

}  // namespace ancfit::cli
