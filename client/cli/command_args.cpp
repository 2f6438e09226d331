#include "command_args.hpp"

#include <cstdio>

#include "session.hpp"

namespace crater_cli {
namespace {

// "--state STATE" → "--state"
std::string option_name(const std::string& value_option) {
  return value_option.substr(0, value_option.find(' '));
}

}  // namespace

std::string synopsis(const CommandSpec& spec) {
  std::string text = "crater " + spec.name;
  for (const auto& p : spec.positionals) text += " " + p;
  for (const auto& v : spec.values) text += " [" + v + "]";
  for (const auto& f : spec.flags) text += " [" + f + "]";
  return text;
}

std::optional<CommandArgs> parse_command(const CommandSpec& spec,
                                         const std::vector<std::string>& words) {
  const std::string usage = "usage: " + synopsis(spec);
  auto mistake = [&](const std::string& problem) {
    return CliError{2, spec.name + ": " + problem + "\n" + usage};
  };
  CommandArgs args;
  for (std::size_t k = 0; k < words.size(); ++k) {
    const std::string& word = words[k];
    if (word == "--help" || word == "-h") {
      std::printf("%s\n%s\n", usage.c_str(), spec.summary.c_str());
      return std::nullopt;
    }
    bool known = false;
    for (const auto& v : spec.values) {
      if (option_name(v) != word) continue;
      if (k + 1 >= words.size()) throw mistake(word + " needs a value");
      args.values[word] = words[++k];
      known = true;
    }
    for (const auto& f : spec.flags) {
      if (f != word) continue;
      args.flags.insert(word);
      known = true;
    }
    if (known) continue;
    if (word.size() > 1 && word[0] == '-') throw mistake("unknown option " + word);
    if (args.positional.size() == spec.positionals.size()) {
      throw mistake("unexpected argument " + word);
    }
    args.positional.push_back(word);
  }
  if (args.positional.size() < spec.positionals.size()) {
    throw mistake("missing " + spec.positionals[args.positional.size()]);
  }
  return args;
}

const CommandSpec* find_command(const std::vector<CommandSpec>& table, const std::string& name) {
  for (const auto& spec : table) {
    if (spec.name == name) return &spec;
  }
  return nullptr;
}

std::string command_list(const std::vector<CommandSpec>& table) {
  std::string text;
  for (const auto& spec : table) {
    text += "  " + synopsis(spec) + "\n      " + spec.summary + "\n";
  }
  return text;
}

}  // namespace crater_cli
