// Plumbing shared by the subcommands: option parsing and the mapping from
// exceptions to the exit statuses of interfaces.md.
#pragma once

#include <boost/program_options.hpp>
#include <functional>
#include <stdexcept>
#include <string>

namespace ancfit::cli {

// Exit statuses.
inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 2;     // InputError, bad command line
inline constexpr int kExitSolverFailed = 3; // SolverError, no convergence
inline constexpr int kExitInternal = 4;     // anything else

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

// "ancfit: <message>" on stderr.
void print_error(const std::string& message);

}  // namespace ancfit::cli
