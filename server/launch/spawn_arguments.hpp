// What posix_spawn needs from a launcher: the daemon's environment with some variables set or
// replaced, and NUL-terminated pointer arrays over owned strings. Shared by the local launcher
// and the Slurm command runner.
#pragma once

#include <map>
#include <string>
#include <vector>

extern char** environ;

namespace craterd {

// The daemon's environment, with `extra` replacing or adding variables.
inline std::vector<std::string> EnvironmentWith(const std::map<std::string, std::string>& extra) {
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e) {
    const std::string entry(*e);
    if (!extra.count(entry.substr(0, entry.find('=')))) env.push_back(entry);
  }
  for (const auto& [key, value] : extra) env.push_back(key + "=" + value);
  return env;
}

// argv/envp over `strings`, which must outlive the result.
inline std::vector<char*> Pointers(std::vector<std::string>& strings) {
  std::vector<char*> p;
  for (auto& s : strings) p.push_back(s.data());
  p.push_back(nullptr);
  return p;
}

}  // namespace craterd
