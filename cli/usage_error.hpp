// Command-line usage errors (a missing, unknown or malformed argument) in the project's own words:
// one line `PATH = VALUE: reason` naming the argument, the command and where its --help is, so that
// a usage error reads and exits (2) like every other bad input (docs/bad-input.md), instead of in
// CLI11's words and exit codes.
#pragma once
#include <string>

#include <CLI/CLI.hpp>

namespace pipeflow {

/// The message of a parse error of `app` (the root command), without "error: ".
std::string usage_error_text(const CLI::App& app, const CLI::ParseError& e);

}  // namespace pipeflow
