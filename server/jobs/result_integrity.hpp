// result.h5's checksum: taken once when its job ends SUCCEEDED (Scheduler::Settle stores it in
// the job store) and compared with the file before every download, gRPC or dashboard, so that a
// result damaged on disk is refused (and logged) instead of served with a checksum that matches
// the damage.
#pragma once

#include <filesystem>
#include <string>

#include "crater/v1/service.pb.h"

namespace craterd {

// One line on craterd's standard error (the journal under systemd).
void LogProblem(const std::string& message);

// The file's hex SHA-256; "" (logged) when it is missing or unreadable, so a job whose result
// vanished still ends, and its download says the file is missing.
std::string ResultChecksum(const std::filesystem::path& result_h5);

// Why job's result.h5 with this SHA-256 must not be served ("" when it may): another checksum
// than the one stored when the job ended. A job stored without one (it ended before craterd kept
// them; `settled` false: its row is being settled right now) is served unverified, and that is
// logged.
std::string ResultDamage(const crater::v1::Job& job, const std::string& actual_sha256,
                         bool settled);

}  // namespace craterd
