// Host-side error types; main turns them into exit codes (2: bad input, 1: anything else).
#pragma once

#include <stdexcept>
#include <string>

namespace odeatlas {

/// Bad input from the user (command line, job file, parameter values): exit code 2.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace odeatlas
