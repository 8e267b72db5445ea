#include "common.hpp"

#include <iostream>

#include "ancfit/general/errors.hpp"

namespace ancfit::cli {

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
  po::store(po::command_line_parser(argc, argv).options(all).positional(positional).run(),
            values);
  po::notify(values);
  return values;
}

}  // namespace ancfit::cli
