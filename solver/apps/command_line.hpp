// The command lines of crater's executables: one parser, so that every program answers --help,
// -h and --version alike and at once (before MPI or any other work starts), and refuses an
// option it does not know instead of ignoring it.
//   crater::apps::CommandLine cli("crater-insert", "--spec SCENE.json --out INSERTION.h5",
//                                 "options and exit codes ...");
//   cli.value("--spec", &spec);
//   if (auto code = cli.parse(argc, argv)) return *code;
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace crater::apps {

// The project's version (CMake's project(VERSION)), which every executable reports.
const char* version();

// A usage mistake: the program prints it with its usage line and exits 2.
struct UsageError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

class CommandLine {
 public:
  // synopsis: what follows the program's name on the usage line; help: the text --help adds
  // (what it does, the options, the exit codes).
  CommandLine(std::string program, std::string synopsis, std::string help);

  void value(const std::string& name, std::string* target);  // --name VALUE
  void flag(const std::string& name, bool* target);          // --name
  // Positional arguments (none allowed unless given a target).
  void positionals(std::vector<std::string>* target) { positionals_ = target; }
  // Only this process speaks (the first rank of an MPI launch): the others stay quiet.
  void set_quiet(bool quiet) { quiet_ = quiet; }

  // Reads argv. Returns the exit code when the program is to stop now: 0 after printing the
  // help or the version, 2 after a usage mistake (printed with the usage line on stderr).
  // std::nullopt: go on.
  std::optional<int> parse(int argc, char** argv) const;
  // Prints a mistake found after parsing (a required option missing) and returns 2.
  int usage_error(const std::string& problem) const;
  std::string usage() const { return "usage: " + program_ + " " + synopsis_ + "\n"; }

 private:
  struct Option {
    std::string name;
    std::string* value = nullptr;
    bool* flag = nullptr;
  };
  std::string program_, synopsis_, help_;
  std::vector<Option> options_;
  std::vector<std::string>* positionals_ = nullptr;
  bool quiet_ = false;
};

// A number given to an option, refused with the option's name and what it takes.
double number_option(const std::string& name, const std::string& text);
long long integer_option(const std::string& name, const std::string& text, long long minimum);

// True unless the launcher (mpirun, srun) says this process is not the first rank: decides who
// prints help and usage mistakes, before MPI is initialised.
bool first_rank_of_launch();

}  // namespace crater::apps
