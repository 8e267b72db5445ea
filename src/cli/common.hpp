// Plumbing shared by the subcommands: option parsing, the options every
// command spells the same way, the checks before a command writes, and the
// mapping from exceptions to the exit statuses of interfaces.md.
#pragma once

#include <boost/program_options.hpp>
#include <atomic>
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ancfit::cli {

// Exit statuses.
inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 2;      // InputError, bad command line
inline constexpr int kExitSolverFailed = 3;  // SolverError, no convergence
inline constexpr int kExitInternal = 4;      // anything else

// Ctrl-C or a batch system's SIGTERM while a guard lives sets interrupted():
// the command stops and writes what it has.  A second signal ends the
// process (the first one's writing may take a while, and a batch system's
// SIGKILL follows SIGTERM anyway).  The default actions return with the
// guard's end.
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
};
std::atomic<bool>& interrupted();

// A command line that cannot be acted on; reported with a hint to --help.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Runs `body`, printing "ancfit: <message>" on stderr for any exception and
// returning the exit status for its kind.  `command` names the help to hint at.
int run_guarded(const std::string& command, const std::function<int()>& body);

// Parses `argv` (argv[0] is the command name) against the visible and hidden
// options and the positional arguments.
boost::program_options::variables_map parse_arguments(
    int argc, char** argv, const boost::program_options::options_description& visible,
    const boost::program_options::options_description& hidden,
    const boost::program_options::positional_options_description& positional);

// The same for a command with one positional argument named `positional`;
// with --help, prints `visible` on stdout and returns nothing (the command
// then exits with kExitOk).
std::optional<boost::program_options::variables_map> parse_command_line(
    int argc, char** argv, const boost::program_options::options_description& visible, const char* positional);

// The options whose spelling every command shares.  `description` is the
// command's own help line for it.
void add_help_option(boost::program_options::options_description& visible);
void add_set_option(boost::program_options::options_description& visible, const char* description);

// UsageError "<command>: missing <what>" unless `key` was given.
void require(const boost::program_options::variables_map& args, const char* key, const std::string& command,
             const std::string& what);

// The values of a repeatable option (empty when not given), e.g. --set.
std::vector<std::string> values_of(const boost::program_options::variables_map& args, const char* key);

// InputError "<file>: exists<advice>" when `file` exists and not `force`:
// a command refuses to overwrite an earlier result unless told to.
void refuse_overwrite(const std::filesystem::path& file, bool force, const std::string& advice);
inline constexpr const char* kOverwriteResult = "; use --force to overwrite an earlier result";
// InputError when `directory` holds another command's result (fit's
// result.json, posterior's posterior.json, sensitivity's sensitivity.json,
// design's design.json, validate's validation.json) and not `force`: they
// share file names (report.md, plots/; fit, posterior and sensitivity
// journal.jsonl), so one would replace the other's.  compare shares none.
// The message names the command and file found.
void refuse_other_command_outputs(const std::filesystem::path& directory, const std::string& command, bool force);

// InputError when the directory `path` is to be written in does not exist,
// checked before a long run rather than after it.  An empty path passes.
void require_directory_of(const std::filesystem::path& path);

// InputError "<directory>: cannot create (<ancestor> is not a directory)"
// when the directory a command is to make cannot be made because the
// nearest existing part of its path is a file; checked before a long run.
void require_creatable_directory(const std::filesystem::path& directory);

// "ancfit: <message>" on stderr.
void print_error(const std::string& message);

}  // namespace ancfit::cli
