#include "command_line.hpp"

#include <cerrno>
#include <cstdio>
#include <cstdlib>

namespace crater::apps {

const char* version() { return CRATER_VERSION; }

CommandLine::CommandLine(std::string program, std::string synopsis, std::string help)
    : program_(std::move(program)), synopsis_(std::move(synopsis)), help_(std::move(help)) {}

void CommandLine::value(const std::string& name, std::string* target) {
  options_.push_back({name, target, nullptr});
}

void CommandLine::flag(const std::string& name, bool* target) {
  options_.push_back({name, nullptr, target});
}

std::optional<int> CommandLine::parse(int argc, char** argv) const {
  // --help and --version win wherever they stand, so that they never start any work.
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word == "--help" || word == "-h") {
      if (!quiet_) std::printf("%s\n%s", usage().c_str(), help_.c_str());
      return 0;
    }
    if (word == "--version") {
      if (!quiet_) std::printf("%s %s\n", program_.c_str(), version());
      return 0;
    }
  }
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string word = argv[i];
      const Option* option = nullptr;
      for (const Option& o : options_) {
        if (o.name == word) option = &o;
      }
      if (option == nullptr && word.size() > 1 && word[0] == '-') {
        throw UsageError("unknown option " + word);
      }
      if (option == nullptr) {
        if (positionals_ == nullptr) throw UsageError("unexpected argument " + word);
        positionals_->push_back(word);
      } else if (option->flag != nullptr) {
        *option->flag = true;
      } else {
        if (i + 1 >= argc) throw UsageError(word + " needs a value");
        *option->value = argv[++i];
      }
    }
  } catch (const UsageError& e) {
    return usage_error(e.what());
  }
  return std::nullopt;
}

int CommandLine::usage_error(const std::string& problem) const {
  if (!quiet_) {
    std::fprintf(stderr, "%s: %s\n%s(%s --help for more)\n", program_.c_str(), problem.c_str(),
                 usage().c_str(), program_.c_str());
  }
  return 2;
}

double number_option(const std::string& name, const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno == ERANGE) {
    throw UsageError(name + " takes a number, got \"" + text + "\"");
  }
  return v;
}

long long integer_option(const std::string& name, const std::string& text, long long minimum) {
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno == ERANGE || v < minimum) {
    throw UsageError(name + " takes an integer >= " + std::to_string(minimum) + ", got \"" + text +
                     "\"");
  }
  return v;
}

bool first_rank_of_launch() {
  for (const char* name : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK", "SLURM_PROCID"}) {
    if (const char* rank = std::getenv(name)) return std::string(rank) == "0";
  }
  return true;
}

}  // namespace crater::apps
