// The words after a `crater` command: each command names its positional arguments, its
// options with a value and its flags, so that --help prints that command's usage and a word it
// does not know is an error (exit 2) instead of being ignored.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace crater_cli {

struct CommandSpec {
  std::string name;                      // "submit", or "study submit"
  std::vector<std::string> positionals;  // their names (all required), e.g. "SPEC.json"
  std::vector<std::string> values;       // options taking a value ("--state STATE")
  std::vector<std::string> flags;        // options without one ("--watch")
  std::string summary;                   // what the command does, one line
};

struct CommandArgs {
  std::vector<std::string> positional;
  std::map<std::string, std::string> values;  // option name → value (without the metavariable)
  std::set<std::string> flags;
  bool has(const std::string& flag) const { return flags.count(flag) > 0; }
  std::string value(const std::string& name) const {
    const auto it = values.find(name);
    return it == values.end() ? "" : it->second;
  }
};

// "crater submit SPEC.json [--request-id ID] [--watch]"
std::string synopsis(const CommandSpec& spec);
// Parses the words after the command's name. std::nullopt after printing the command's help
// (--help, -h); throws CliError{2, ...} with the usage line for a word it does not know or a
// missing argument.
std::optional<CommandArgs> parse_command(const CommandSpec& spec,
                                         const std::vector<std::string>& words);
// The command of that name in `table`, or nullptr.
const CommandSpec* find_command(const std::vector<CommandSpec>& table, const std::string& name);
// One line per command: its synopsis and summary.
std::string command_list(const std::vector<CommandSpec>& table);

}  // namespace crater_cli
