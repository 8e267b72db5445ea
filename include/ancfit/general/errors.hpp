// Exceptions that carry a message a user can act on.
//
// InputError: a file or command-line value is wrong.  The message names the
// file, the line or key, and what was expected ("case.toml: pipe.length:
// expected a number > 0, got -1").  The CLI prints it and exits with 2.
// SolverError: a forward solve failed (no convergence after continuation,
// singular Jacobian).  The CLI prints it and exits with 3; a fit treats it as
// a rejected step.
#pragma once

#include <stdexcept>
#include <string>

namespace ancfit {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class SolverError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace ancfit
