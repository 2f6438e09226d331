// crater-spec-admit: the daemon's admission path as a filter, for the spec fuzzer
// (tests/py_spec_fuzz.py). Reads one case a line from stdin, "spec <SceneSpec JSON>" or
// "study <StudyDefinition JSON>" (the JSON on one line), and prints one verdict a line:
//   accept <grains> <bed hash or member count>
//   refuse <gRPC status code> <message, newlines as \n>
//   error <what>        (an exception the daemon would turn into INTERNAL: always a bug)
// Specs go through craterd::AdmitSpec (the solver's scene_from_json and resolve plus the
// service's limits), studies through the CLI's JSON reading and craterd::AdmitStudy, with the
// limits of a default user, so that 10^4 cases run in seconds without a daemon.
#include <google/protobuf/util/json_util.h>

#include <exception>
#include <iostream>
#include <string>

#include "server/jobs/request_validation.hpp"
#include "server/studies/study_admission.hpp"

namespace {

constexpr std::int32_t kMaxSpecBytes = 1 << 20;  // the config's default max_spec_bytes

std::string OneLine(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else {
      out += c;
    }
  }
  return out;
}

crater::server::User DefaultUser() {
  crater::server::User user;
  user.set_name("fuzz");
  user.set_max_grains_per_job(2000000);
  user.set_max_study_members(64);
  user.set_max_study_grain_steps(1e18);
  return user;
}

std::string AdmitSpecLine(const std::string& json, const crater::server::User& user) {
  craterd::AdmittedSpec admitted;
  const grpc::Status status = craterd::AdmitSpec(json, user, kMaxSpecBytes, &admitted);
  if (!status.ok()) {
    return "refuse " + std::to_string(status.error_code()) + " " + status.error_message();
  }
  return "accept " + std::to_string(admitted.grains) + " " + admitted.bed_hash;
}

std::string AdmitStudyLine(const std::string& json, const crater::server::User& user) {
  crater::v1::StudyDefinition study;
  const auto parsed = google::protobuf::util::JsonStringToMessage(json, &study);
  if (!parsed.ok()) return "refuse 3 study: not a study file: " + std::string(parsed.message());
  const craterd::StudyLimits limits{user.name(), user.max_study_members(),
                                    user.max_grains_per_job(), user.max_study_grain_steps(),
                                    kMaxSpecBytes};
  try {
    const craterd::AdmittedStudy admitted = craterd::AdmitStudy(study, limits);
    return "accept " + std::to_string(admitted.members.size()) + " " +
           std::to_string(admitted.bed_hashes.size());
  } catch (const craterd::StudyError& e) {
    return std::string("refuse 3 ") + e.what();
  }
}

}  // namespace

int main() {
  std::ios::sync_with_stdio(false);
  const crater::server::User user = DefaultUser();
  std::string line;
  while (std::getline(std::cin, line)) {
    const auto space = line.find(' ');
    const std::string kind = line.substr(0, space);
    const std::string json = space == std::string::npos ? "" : line.substr(space + 1);
    std::string verdict;
    try {
      if (kind == "spec") {
        verdict = AdmitSpecLine(json, user);
      } else if (kind == "study") {
        verdict = AdmitStudyLine(json, user);
      } else {
        verdict = "error unknown case kind \"" + kind + "\"";
      }
    } catch (const std::exception& e) {
      verdict = std::string("error ") + e.what();
    }
    std::cout << OneLine(verdict) << std::endl;
  }
  return 0;
}
