#include "server/studies/study_pack.hpp"

#include <fcntl.h>
#include <google/protobuf/util/json_util.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <fstream>
#include <sstream>
#include <vector>

extern char** environ;

namespace craterd {
namespace {

namespace fs = std::filesystem;

void WriteJson(const fs::path& path, const google::protobuf::Message& m) {
  std::string text;
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  (void)google::protobuf::util::MessageToJsonString(m, &text, options);
  std::ofstream file(path, std::ios::binary);
  file << text;
  if (!file) throw std::runtime_error("cannot write " + path.string());
}

// Runs argv with stdout and stderr into `log`; its exit code, or -1 when it could not start.
int Run(std::vector<std::string> argv, const fs::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<char*> args;
  for (auto& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

bool PackStudy(const fs::path& packer, const JobLayout& layout, const crater::v1::Study& study,
               const crater::v1::StudyTable& table, std::string* error) {
  const fs::path dir = layout.study_dir(study.id());
  fs::create_directories(dir);
  WriteJson(dir / "study.json", study);
  WriteJson(dir / "table.json", table);
  const int code = Run({packer.string(), "--study", (dir / "study.json").string(), "--table",
                        (dir / "table.json").string(), "--jobs", layout.jobs_dir().string(),
                        "--out", layout.study_h5(study.id()).string()},
                       dir / "pack.log");
  if (code == 0 && fs::exists(layout.study_h5(study.id()))) return true;
  std::ifstream log(dir / "pack.log");
  std::ostringstream text;
  text << log.rdbuf();
  *error = code < 0 ? "cannot run " + packer.string() : text.str();
  return false;
}

}  // namespace craterd
