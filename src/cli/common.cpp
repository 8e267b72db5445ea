#include "common.hpp"

#include <csignal>
#include <iostream>

#include "ancfit/general/errors.hpp"

namespace ancfit::cli {
namespace {

std::atomic<bool> interrupt_flag{false};

extern "C" void on_interrupt(int signal_number) {
  interrupt_flag = true;
  std::signal(signal_number, SIG_DFL);
}

}  // namespace

std::atomic<bool>& interrupted() { return interrupt_flag; }

InterruptGuard::InterruptGuard() {
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
}

InterruptGuard::~InterruptGuard() {
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

namespace po = boost::program_options;

void print_error(const std::string& message) { std::cerr << "ancfit: " << message << "\n"; }

int run_guarded(const std::string& command, const std::function<int()>& body) {
  const std::string hint = "try 'ancfit " + command + " --help'";
  try {
    return body();
  } catch (const UsageError& error) {
    print_error(std::string(error.what()) + " (" + hint + ")");
    return kExitBadInput;
  } catch (const po::error& error) {
    print_error(command + ": " + error.what() + " (" + hint + ")");
    return kExitBadInput;
  } catch (const InputError& error) {
    print_error(error.what());
    return kExitBadInput;
  } catch (const SolverError& error) {
    print_error(error.what());
    return kExitSolverFailed;
  } catch (const std::exception& error) {
    print_error(std::string("internal error: ") + error.what());
    return kExitInternal;
  } catch (...) {
    print_error("internal error: unknown exception");
    return kExitInternal;
  }
}

po::variables_map parse_arguments(int argc, char** argv, const po::options_description& visible,
                                  const po::options_description& hidden,
                                  const po::positional_options_description& positional) {
  po::options_description all;
  all.add(visible).add(hidden);
  po::variables_map values;
  po::store(po::command_line_parser(argc, argv).options(all).positional(positional).run(), values);
  po::notify(values);
  return values;
}

std::optional<po::variables_map> parse_command_line(int argc, char** argv, const po::options_description& visible,
                                                    const char* positional) {
  po::options_description hidden;
  hidden.add_options()(positional, po::value<std::string>());
  po::positional_options_description positions;
  positions.add(positional, 1);
  po::variables_map args = parse_arguments(argc, argv, visible, hidden, positions);
  if (args.count("help")) {
    std::cout << visible << "\n";
    return std::nullopt;
  }
  return args;
}

void add_help_option(po::options_description& visible) { visible.add_options()("help,h", "show this help"); }

void add_set_option(po::options_description& visible, const char* description) {
  visible.add_options()("set", po::value<std::vector<std::string>>()->value_name("KEY=VALUE")->composing(),
                        description);
}

void require(const po::variables_map& args, const char* key, const std::string& command, const std::string& what) {
  if (!args.count(key)) throw UsageError(command + ": missing " + what);
}

std::vector<std::string> values_of(const po::variables_map& args, const char* key) {
  return args.count(key) ? args[key].as<std::vector<std::string>>() : std::vector<std::string>{};
}

void refuse_overwrite(const std::filesystem::path& file, bool force, const std::string& advice) {
  std::error_code error;
  if (!force && std::filesystem::exists(file, error)) throw InputError(file.string() + ": exists" + advice);
}

void refuse_other_command_outputs(const std::filesystem::path& directory, const std::string& command, bool force) {
  // The file each directory-writing command always writes (interfaces.md).
  // (compare writes comparison.json and comparison.md only: no name it shares.)
  static constexpr std::pair<const char*, const char*> kResults[] = {{"fit", "result.json"},
                                                                     {"posterior", "posterior.json"},
                                                                     {"sensitivity", "sensitivity.json"},
                                                                     {"design", "design.json"},
                                                                     {"validate", "validation.json"}};
  if (force) return;
  std::error_code error;
  for (const auto& [other, file] : kResults)
    if (command != other && std::filesystem::exists(directory / file, error))
      throw InputError(directory.string() + ": holds the outputs of 'ancfit " + other + "' (" + file +
                       "), which 'ancfit " + command +
                       "' would partly replace (their report.md and plots/, and fit's, posterior's and sensitivity's "
                       "journal.jsonl); write to another -o DIR, or use --force to write there anyway");
}

void require_directory_of(const std::filesystem::path& path) {
  if (path.empty()) return;
  const std::filesystem::path parent = path.parent_path();
  std::error_code error;
  if (!parent.empty() && !std::filesystem::is_directory(parent, error))
    throw InputError(path.string() + ": cannot write (no directory " + parent.string() + ")");
}

void require_creatable_directory(const std::filesystem::path& directory) {
  std::error_code error;
  std::filesystem::path existing = std::filesystem::absolute(directory, error);
  if (error) return;  // left to the writing
  while (!existing.empty() && !std::filesystem::exists(existing, error)) {
    if (existing == existing.parent_path()) return;
    existing = existing.parent_path();
  }
  if (!existing.empty() && !std::filesystem::is_directory(existing, error))
    throw InputError(directory.string() + ": cannot create (" + existing.string() + " is not a directory)");
}

}  // namespace ancfit::cli
