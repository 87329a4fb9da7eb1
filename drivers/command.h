// Command registry of the hexflow CLI. Each command lives in cmd_<name>.cpp and registers a setup
// function with HEXFLOW_COMMAND(order, setup): setup(app) adds its subcommand to the root app and
// sets a callback that does the work. Callbacks throw; main() maps exceptions to exit codes:
//   0 success, 1 the work failed (hexflow::Error), 2 bad usage or bad input
//   (CLI11 parse errors, UsageError, ParseError, MeshError, OptionsError, IoError on input).
#pragma once
#include <CLI/CLI.hpp>
#include <functional>
#include <stdexcept>
#include <string>

#include "mesh/errors.h"

namespace hexflow::cli {

// Bad usage detected by a command itself (wrong combination of options, unknown format...).
class UsageError : public hexflow::Error {
 public:
  using hexflow::Error::Error;
};

// The work ran but did not succeed (exit code 1), e.g. a guarantee was violated.
class WorkFailed : public hexflow::Error {
 public:
  using hexflow::Error::Error;
};

using SetupFn = std::function<void(CLI::App& root)>;
bool register_command(int order, SetupFn setup);

}  // namespace hexflow::cli

#define HEXFLOW_CONCAT2(a, b) a##b
#define HEXFLOW_CONCAT(a, b) HEXFLOW_CONCAT2(a, b)
#define HEXFLOW_COMMAND(order, setup) \
  static const bool HEXFLOW_CONCAT(hexflow_registered_, __LINE__) = \
      ::hexflow::cli::register_command(order, setup)
