#include "cli/usage_error.hpp"

#include <regex>
#include <vector>

namespace pipeflow {

namespace {

/// "pipeflow plot radial": the chain of subcommands CLI11 had entered when the error came.
std::string command_of(const CLI::App& app) {
  std::string chain = "pipeflow";
  const CLI::App* at = &app;
  for (;;) {
    const auto subs = at->get_subcommands();
    if (subs.empty()) break;
    at = subs.front();
    chain += " " + at->get_name();
  }
  return chain;
}

const CLI::App* deepest(const CLI::App& app) {
  const CLI::App* at = &app;
  while (!at->get_subcommands().empty()) at = at->get_subcommands().front();
  return at;
}

std::string subcommand_names(const CLI::App* at) {
  std::string names;
  for (const CLI::App* s : at->get_subcommands([](const CLI::App*) { return true; }))
    names += (names.empty() ? "" : ", ") + s->get_name();
  return names;
}

}  // namespace

std::string usage_error_text(const CLI::App& app, const CLI::ParseError& e) {
  const std::string command = command_of(app), help = " (see " + command + " --help)";
  const std::string what = e.what();
  std::smatch m;
  if (what == "A subcommand is required") {
    const CLI::App* at = deepest(app);
    const std::vector<std::string> left = at->remaining();
    if (!left.empty())  // a word that names no command of `at`
      return left.front() + " = (unknown): not a command of " + command + "; its commands: " + subcommand_names(at) + help;
    return "(command) = (missing): " + command + " needs a command: " + subcommand_names(at) + help;
  }
  if (std::regex_match(what, m, std::regex("(.+) is required")))
    return m[1].str() + " = (missing): required by " + command + help;
  if (std::regex_match(what, m, std::regex("The following arguments? (?:was|were) not expected: (.+)")))
    return m[1].str() + " = (unknown): not an argument of " + command + help;
  if (std::regex_match(what, m, std::regex("(\\S+): Value (.+) not in range (\\S+) to (\\S+)"))) {
    const double lo = std::stod(m[3].str()), hi = std::stod(m[4].str());
    const std::string range = hi > 1e300 ? (lo == 0 ? "a number >= 0" : "a number >= " + m[3].str())
                                         : "a number in [" + m[3].str() + ", " + m[4].str() + "]";
    return m[1].str() + " = " + m[2].str() + ": must be " + range + help;
  }
  if (std::regex_match(what, m, std::regex("(\\S+): (.+) not in \\{(.*)\\}")))
    return m[1].str() + " = " + m[2].str() + ": must be one of " + std::regex_replace(m[3].str(), std::regex(","), ", ") + help;
  if (std::regex_match(what, m, std::regex("Could not convert: (\\S+) = (.+)")))
    return m[1].str() + " = " + m[2].str() + ": not a value of the expected type" + help;
  if (std::regex_match(what, m, std::regex("(\\S+): (\\d+) required (\\S+) missing")))
    return m[1].str() + " = (missing): needs a value (" + m[3].str() + ")" + help;
  if (std::regex_match(what, m, std::regex("(\\S+): (.+)")))
    return m[1].str() + " = (given): " + m[2].str() + help;
  return command + ": " + what + help;
}

}  // namespace pipeflow
