#include "server/jobs/result_integrity.hpp"

#include <cstdio>
#include <exception>

#include "crater/files/file_sha256.hpp"

namespace craterd {

void LogProblem(const std::string& message) {
  std::fprintf(stderr, "craterd: %s\n", message.c_str());
  std::fflush(stderr);
}

std::string ResultChecksum(const std::filesystem::path& result_h5) {
  try {
    return crater::io::file_sha256(result_h5);
  } catch (const std::exception& e) {
    LogProblem(std::string("cannot take the SHA-256 of a result: ") + e.what());
    return "";
  }
}

std::string ResultDamage(const crater::v1::Job& job, const std::string& actual_sha256,
                         bool settled) {
  const std::string& stored = job.result_sha256();
  if (stored.empty()) {
    if (settled) {
      LogProblem("result.h5 of job " + job.id() +
                 " has no stored checksum (the job ended before craterd stored them): served "
                 "unverified");
    }
    return "";
  }
  if (stored == actual_sha256) return "";
  const std::string why =
      "result.h5 of job " + job.id() + " is damaged: its SHA-256 is " + actual_sha256 + ", but " +
      stored +
      " was stored when the job ended; it is not served. Restore the job's directory from a "
      "backup (docs/operations.md, \"Backups\") or submit its spec again";
  LogProblem(why);
  return why;
}

}  // namespace craterd
