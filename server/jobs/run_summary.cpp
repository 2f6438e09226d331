#include "server/jobs/run_summary.hpp"

#include <google/protobuf/util/json_util.h>

#include <fstream>
#include <sstream>

namespace craterd {

std::optional<crater::v1::RunSummary> ReadRunSummary(const std::filesystem::path& path) {
  std::ifstream file(path);
  if (!file) return std::nullopt;
  std::ostringstream text;
  text << file.rdbuf();
  crater::v1::RunSummary summary;
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = true;  // a newer solver may report more
  if (!google::protobuf::util::JsonStringToMessage(text.str(), &summary, options).ok())
    return std::nullopt;
  return summary;
}

}  // namespace craterd
