// Runs the built `ancfit` binary from a test, capturing exit status and both streams.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "temp_dir.hpp"

namespace ancfit::test {

struct Run {
  int status = -1;
  std::string out, err;
};

inline std::string shell_quoted(const std::string& text) {
  std::string quoted = "'";
  for (char ch : text) quoted += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return quoted + "'";
}

// Runs `PROGRAM ARGS` (ARGS already shell-quoted where needed) through the
// shell, after `prefix` (shell commands such as "ulimit -f 2; ", or empty).
inline Run run_program(const TempDir& dir, const std::filesystem::path& program, const std::string& arguments,
                       const std::string& prefix = "") {
  const auto out = dir.path() / "stdout.txt";
  const auto err = dir.path() / "stderr.txt";
  const std::string command = prefix + shell_quoted(program.string()) + " " + arguments + " >" +
                              shell_quoted(out.string()) + " 2>" + shell_quoted(err.string());
  const int raw = std::system(command.c_str());
  Run run;
  run.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  run.out = read_text(out);
  run.err = read_text(err);
  return run;
}

// Runs the built `ancfit ARGS`.
inline Run run_ancfit(const TempDir& dir, const std::string& arguments) {
  return run_program(dir, ANCFIT_BINARY, arguments);
}

// Fails the test when the build has no MPI launcher: make test installs
// Open MPI, so a build without it is a broken build, not a skipped test.
inline void require_mpi() {
  const std::string mpiexec = ANCFIT_MPIEXEC;
  if (mpiexec.empty() || !std::filesystem::exists(mpiexec))
    FAIL("built without MPI (ANCFIT_MPIEXEC empty): the mpirun drivers of ancfit are not tested");
}

// `mpirun -np 2 ancfit ARGS` (the MPI launcher CMake found), stdout and
// stderr together in `log`.  Returns the exit status (-1 if not exited).
inline int run_ancfit_mpi(const TempDir& dir, const std::string& arguments, std::string& log) {
  const std::string mpiexec = ANCFIT_MPIEXEC;
  // Open MPI refuses root unless told; --oversubscribe for a one-core machine.
  const auto file = dir.path() / "mpi.txt";
  const std::string command = shell_quoted(mpiexec) + (geteuid() == 0 ? " --allow-run-as-root" : "") +
                              " --oversubscribe -np 2 " + shell_quoted(ANCFIT_BINARY) + " " + arguments + " >" +
                              shell_quoted(file.string()) + " 2>&1";
  const int raw = std::system(command.c_str());
  log = read_text(file);
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

// Runs `ancfit ARGS` until it has written `records` journal records, where
// it SIGKILLs itself (the ANCFIT_KILL_AFTER_RECORDS hook, docs/journal.md: a
// real kill at a known point, not a race with a poll).  Returns the exit
// status the shell saw (137 for the kill, 0 if it finished first); its
// stderr is in dir/killed-stderr.txt.
inline int kill_after_records(const TempDir& dir, const std::string& arguments, int records) {
  const auto status = dir.path() / "kill-status.txt";
  const std::string script = "ANCFIT_KILL_AFTER_RECORDS=" + std::to_string(records) + " " +
                             shell_quoted(ANCFIT_BINARY) + " " + arguments + " > /dev/null 2> " +
                             shell_quoted((dir.path() / "killed-stderr.txt").string()) + "; echo $? > " +
                             shell_quoted(status.string());
  std::system(("sh -c " + shell_quoted(script) + " 2>/dev/null").c_str());
  return std::stoi(read_text(status));
}

}  // namespace ancfit::test
