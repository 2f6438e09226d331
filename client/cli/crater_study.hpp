// `crater study ...`: the command-line side of crater.v1.StudyService.
//   study submit STUDY.json [--request-id ID] [--watch]   expand, validate and queue a study
//   study watch STUDY     follow it live: members' state changes, rows as they land, counts
//   study get STUDY       its state, counts and members
//   study list            your studies, newest first
//   study cancel STUDY    cancel every member still queued or running
//   study table STUDY [--csv] [--points]   the runs (or, with --points, the aggregated rows)
//   study fetch STUDY [-o FILE]   one HDF5 file: the table and every member's projectile series
// Exit codes as crater's: 0 ok, 2 usage, 3 invalid input, 4 not authenticated, 5 no such study,
// 6 not allowed, 7 server unreachable, 8 the study FAILED, 9 it was CANCELLED, 1 other.
#pragma once

#include <grpcpp/channel.h>

#include <memory>
#include <string>
#include <vector>

namespace crater_cli {

// args: what follows "study". Prints errors itself ("crater: ...") and returns the exit code.
int run_study_command(const std::vector<std::string>& args,
                      const std::shared_ptr<grpc::Channel>& channel, const std::string& token);

}  // namespace crater_cli
